"""Pass-by noise change of a track treatment: :func:`pass_by_change` (layer 2). Its result
:class:`NoiseChange` is in :mod:`trackdecay.noise.change`, the settings in
:mod:`trackdecay.noise.settings`, the components without treatment in
:mod:`trackdecay.noise.components`; this module also exports their names. The arithmetic is
in :mod:`trackdecay.noise.rolling`, the tables in :mod:`trackdecay.noise.cnossos_tables`.

The decay rates without and with a treatment (measured, or computed by trackdecay) change the
track term of the CNOSSOS-EU rolling noise; the wheel (vehicle) term is unchanged. The result
holds, per one-third-octave band 50 Hz - 10 kHz, the component levels, the **rail-only
change** ``10 lg(TDR_without / TDR_with)`` (what :mod:`trackdecay.noise.rail` reports: the change
of the rail-radiated sound alone) and the **total change** of the rolling noise, and the
A-weighted single numbers of both (negative = quieter).

Bands without a decay rate are taken as unchanged by the treatment; ``a_weighted_over`` says
whether the A-weighted numbers sum all 24 bands (default: the whole rolling-noise spectrum,
the conservative choice) or only the bands with decay rates.
"""

from __future__ import annotations

from typing import cast

from numpy.typing import ArrayLike

from trackdecay.decay_result import DecayRate
from trackdecay.noise import rolling
from trackdecay.noise.change import VALIDITY, NoiseChange
from trackdecay.noise.components import (
    BANDS,
    RollingNoise,
    TreatmentWeights,
    paired_rates,
    rolling_noise,
)
from trackdecay.noise.defaults import (
    DEFAULT_AXLES_PER_METRE,
    DEFAULT_RAIL_ROUGHNESS,
    DEFAULT_SPEED,
    DEFAULT_TRACK_CLASS,
    DEFAULT_WHEEL_DIAMETER,
    DEFAULT_WHEEL_LOAD,
    DEFAULT_WHEEL_ROUGHNESS,
)
from trackdecay.noise.settings import (
    A_WEIGHTED_OVER,
    MAX_SPEED,
    AWeightedOver,
    PassBySettings,
    Roughness,
    RoughnessSpectrum,
    contact_filter_code,
    track_class_code,
)

__all__ = [
    "A_WEIGHTED_OVER",
    "BANDS",
    "MAX_SPEED",
    "VALIDITY",
    "AWeightedOver",
    "NoiseChange",
    "PassBySettings",
    "RollingNoise",
    "Roughness",
    "RoughnessSpectrum",
    "TreatmentWeights",
    "contact_filter_code",
    "pass_by_change",
    "rolling_noise",
    "track_class_code",
]


def pass_by_change(
    tdr_without: DecayRate | ArrayLike,
    tdr_with: DecayRate | ArrayLike,
    speed: float = DEFAULT_SPEED,
    track_class: str = DEFAULT_TRACK_CLASS,
    wheel_diameter: float = DEFAULT_WHEEL_DIAMETER,
    roughness: RoughnessSpectrum | None = None,
    *,
    band: ArrayLike | None = None,
    rail_roughness: Roughness = DEFAULT_RAIL_ROUGHNESS,
    wheel_roughness: Roughness = DEFAULT_WHEEL_ROUGHNESS,
    wheel_load: float = DEFAULT_WHEEL_LOAD,
    rail_share: float | ArrayLike = 1.0,
    axles_per_metre: float = DEFAULT_AXLES_PER_METRE,
    superstructure: bool = False,
    interpolation: rolling.Interpolation = "energy",
    a_weighted_over: AWeightedOver = "all",
    label: str = "",
) -> NoiseChange:
    """Pass-by rolling-noise change of a track treatment, beside the rail-only change.

    ``PassBySettings(speed, ...).rolling_noise().change(tdr_without, tdr_with, band=band)``:
    the keywords other than the decay rates, ``band`` and ``label`` are the fields of
    :class:`PassBySettings`.

    Parameters
    ----------
    tdr_without, tdr_with : DecayRate, EN15461Result or array_like, shape (n,)
        Decay rates without and with the treatment [dB/m], > 0, over the same nominal bands
        (a subset of the one-third octaves 50 Hz - 10 kHz). Arrays need ``band``.
    speed : float
        Train speed [m/s], in (0, 150]. Default 130 km/h.
    track_class : str
        Column of Table G-3 (track transfer): ``"M/S"``, ``"M/M"``, ``"M/H"`` (mono-block
        concrete sleeper, soft/medium/hard pad), ``"B/S"``, ``"B/M"``, ``"B/H"`` (bi-block),
        ``"W"`` (wooden), ``"D"`` (direct fastening on bridges); ``"MH"`` etc. also accepted.
    wheel_diameter : float
        [m]: 0.68, 0.84, 0.92 or 1.2 (the Table G-3 vehicle transfer functions).
    roughness : RoughnessSpectrum, optional
        A measured combined (wheel + rail) roughness; replaces ``rail_roughness`` and
        ``wheel_roughness``.
    band : array_like, shape (n,), optional
        Nominal band centres [Hz] of array decay rates.
    rail_roughness : str or RoughnessSpectrum
        Table G-1 rail class ``"E"`` (EN ISO 3095) or ``"M"`` (average network), or a
        measured rail spectrum.
    wheel_roughness : str or RoughnessSpectrum
        Table G-1 brake type ``"c"`` (cast iron), ``"k"`` (composite), ``"n"`` (disc), or a
        measured wheel spectrum.
    wheel_load : float
        [N], selects the Table G-2 contact filter: 25, 50 or 100 kN for wheels above 0.8 m,
        50 kN otherwise.
    rail_share : float or array_like, shape (n,)
        The rail's fraction of the track term's sound power per treated band, in (0, 1];
        the rest (sleepers) is unchanged. Default 1: CNOSSOS-EU gives no rail/sleeper
        split, and the change is applied to the whole track term (an upper bound on the
        benefit where the sleepers radiate, below about 500 Hz).
    axles_per_metre : float
        [1/m]; shifts every level alike (no change depends on it).
    superstructure : bool
        Add the freight-wagon superstructure term (Table G-3, 0 dB transfer).
    interpolation : {"energy", "level"}
        Wavelength-to-frequency reading (:func:`trackdecay.noise.rolling.roughness_at_frequency`).
    a_weighted_over : {"all", "treated"}
        Sum the A-weighted numbers over all 24 bands (bands without decay rates unchanged)
        or only over the bands with decay rates.
    label : str

    Returns
    -------
    NoiseChange
    """
    nominal, rate_without, rate_with = paired_rates(tdr_without, tdr_with, band)
    settings = PassBySettings(
        speed=speed,
        track_class=track_class,
        wheel_diameter=wheel_diameter,
        roughness=roughness,
        rail_roughness=rail_roughness,
        wheel_roughness=wheel_roughness,
        wheel_load=wheel_load,
        rail_share=cast("float | tuple[float, ...]", rail_share),  # PassBySettings checks it
        axles_per_metre=axles_per_metre,
        superstructure=superstructure,
        interpolation=interpolation,
        a_weighted_over=a_weighted_over,
    )
    return settings.rolling_noise().change(rate_without, rate_with, band=nominal, label=label)
