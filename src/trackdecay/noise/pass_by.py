"""Pass-by noise change of a track treatment: :func:`pass_by_change` and its result
:class:`NoiseChange` (layer 2; the arithmetic is in :mod:`trackdecay.noise.rolling`, the
tables in :mod:`trackdecay.noise.cnossos_tables`).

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

import math
from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.bands import third_octave_bands
from trackdecay.decay_result import DecayRate
from trackdecay.noise import cnossos_tables as tables
from trackdecay.noise import rail as rail_noise
from trackdecay.noise import rolling
from trackdecay.noise.defaults import (
    DEFAULT_AXLES_PER_METRE,
    DEFAULT_RAIL_ROUGHNESS,
    DEFAULT_SPEED,
    DEFAULT_TRACK_CLASS,
    DEFAULT_WHEEL_DIAMETER,
    DEFAULT_WHEEL_LOAD,
    DEFAULT_WHEEL_ROUGHNESS,
)
from trackdecay.standards import a_weighting

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    import xarray as xr
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Highest accepted speed [m/s] (540 km/h).
MAX_SPEED = 150.0
#: Accepted tolerance when matching a wheel diameter [m] or load [N] to a table column.
_DIAMETER_TOLERANCE = 0.5e-3
_LOAD_TOLERANCE = 1.0

AWeightedOver = Literal["all", "treated"]
A_WEIGHTED_OVER: tuple[AWeightedOver, ...] = ("all", "treated")

#: Spelling aliases of the track classes (``"MH"`` for ``"M/H"``).
_TRACK_ALIASES = {code.replace("/", ""): code for code in tables.TRACK_TRANSFER.codes}

#: The bands of every result: nominal 50 Hz - 10 kHz (IEC 61260-1 base 10).
BANDS = third_octave_bands(50, 10000)

#: Printed beside every result.
VALIDITY = (
    "CNOSSOS-EU rolling noise (track + vehicle terms); the treatment changes the rail's share "
    "of the track term by 10 lg(TDR_without/TDR_with); wheel term unchanged"
)


@dataclass(frozen=True)
class RoughnessSpectrum:
    """A roughness spectrum over wavelength, as EN 15610 presents a measured one.

    Attributes
    ----------
    wavelength : ndarray of float, shape (n,)
        One-third-octave band-centre wavelengths [m], > 0, distinct.
    level : ndarray of float, shape (n,)
        Roughness level [dB re 1 um].
    label : str
        What it is (a file name, "combined, measured", ...).
    """

    wavelength: NDArray[np.float64]
    level: NDArray[np.float64]
    label: str = "measured"

    def __post_init__(self) -> None:
        lam = np.asarray(self.wavelength, dtype=np.float64)
        lv = np.asarray(self.level, dtype=np.float64)
        if lam.ndim != 1 or lam.shape != lv.shape or lam.size < 2:
            raise ValueError(
                "RoughnessSpectrum.wavelength and level must be 1-D of the same length >= 2, "
                f"got {lam.shape} and {lv.shape}"
            )
        if np.any(~np.isfinite(lam)) or np.any(lam <= 0) or np.unique(lam).size != lam.size:
            raise ValueError("RoughnessSpectrum.wavelength must be finite, > 0 m and distinct")
        if np.any(~np.isfinite(lv)):
            raise ValueError("RoughnessSpectrum.level must be finite [dB re 1 um]")
        object.__setattr__(self, "wavelength", lam)
        object.__setattr__(self, "level", lv)


Roughness = str | RoughnessSpectrum


def track_class_code(track_class: str) -> str:
    """The Table G-3 column code of ``track_class`` (``"M/H"``, also ``"MH"``)."""
    code = _TRACK_ALIASES.get(track_class, track_class)
    tables.TRACK_TRANSFER.column(code)  # ValueError naming the accepted codes
    return code


def _diameter_code(wheel_diameter: float) -> str:
    for code in tables.VEHICLE_TRANSFER.codes:
        if abs(wheel_diameter - float(code) / 1000) <= _DIAMETER_TOLERANCE:
            return code
    accepted = ", ".join(f"{float(c) / 1000:g} m" for c in tables.VEHICLE_TRANSFER.codes)
    raise ValueError(
        f"wheel_diameter = {wheel_diameter!r} m has no vehicle transfer function in "
        f"{tables.VEHICLE_TRANSFER.name}; accepted: {accepted}"
    )


def contact_filter_code(wheel_diameter: float, wheel_load: float) -> str:
    """The Table G-2 column of a wheel: its size class (< 0.5 m, 0.5-0.8 m, > 0.8 m) and load.

    Raises
    ------
    ValueError
        If the table has no column for the load in that size class.
    """
    loads: tuple[int, ...]
    if wheel_diameter < 0.5:
        diameter, loads = 360, (50,)
    elif wheel_diameter <= 0.8:
        diameter, loads = 680, (50,)
    else:
        diameter, loads = 920, (25, 50, 100)
    for kn in loads:
        if abs(wheel_load - kn * 1e3) <= _LOAD_TOLERANCE:
            return f"{kn}kN/{diameter}mm"
    raise ValueError(
        f"wheel_load = {wheel_load!r} N has no contact filter for a {wheel_diameter:g} m wheel "
        f"in {tables.CONTACT_FILTER.name}; accepted: {', '.join(f'{k * 1e3:g}' for k in loads)} N"
    )


def _table_roughness(
    value: Roughness, table: tables.SpectrumTable, what: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], str]:
    """(wavelength [m], level [dB], label) of a class code or a spectrum."""
    if isinstance(value, RoughnessSpectrum):
        return value.wavelength, value.level, value.label
    if not isinstance(value, str):
        raise ValueError(f"{what} must be a class code or a RoughnessSpectrum, got {value!r}")
    try:
        level = table.column(value)
    except ValueError as exc:
        raise ValueError(f"{what}: {exc}") from None
    wavelength = np.asarray(table.axis_values, dtype=np.float64) / 1000.0
    return wavelength, level, f"{value} ({table.descriptions[value]})"


def _rates(
    value: DecayRate | ArrayLike, band: ArrayLike | None, name: str
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(nominal bands [Hz], decay rates [dB/m]) of a DecayRate, an EN15461Result-like object
    (``.band``, ``.decay_rate``) or an array with ``band``."""
    given: Any
    if isinstance(value, DecayRate):
        given = (value.band, value.values)
    elif hasattr(value, "band") and hasattr(value, "decay_rate"):
        given = (value.band, value.decay_rate)
    else:
        if band is None:
            raise ValueError(f"{name} is an array: give its nominal band centres as band=[Hz]")
        given = (band, value)
    nominal = np.asarray(given[0], dtype=np.float64)
    rate = np.asarray(given[1], dtype=np.float64)
    if nominal.ndim != 1 or rate.shape != nominal.shape or nominal.size == 0:
        raise ValueError(
            f"{name}: decay rates and bands must be 1-D of the same length, got {rate.shape} "
            f"and {nominal.shape}"
        )
    return nominal, rate


def _band_positions(nominal: NDArray[np.float64], name: str) -> NDArray[np.intp]:
    known = np.asarray(tables.FREQUENCY_BANDS, dtype=np.float64)
    index = np.empty(nominal.size, dtype=np.intp)
    for i, b in enumerate(nominal):
        hit = np.flatnonzero(np.isclose(known, b, rtol=1e-6, atol=0))
        if hit.size == 0:
            raise ValueError(
                f"{name}: band {b:g} Hz is not a CNOSSOS-EU band; accepted: the nominal "
                "one-third-octave bands 50-10000 Hz"
            )
        index[i] = hit[0]
    if np.any(np.diff(index) <= 0):
        raise ValueError(f"{name}: bands must increase without repeats")
    return index


@dataclass(frozen=True)
class NoiseChange:
    """Rolling-noise components and the pass-by change of a track treatment.

    Every per-band array has shape (n_band,) = (24,): the nominal bands 50 Hz - 10 kHz. Levels
    are sound power per metre of train [dB re 1 pW/m]; changes [dB], negative = quieter.

    Attributes
    ----------
    band, centre : ndarray of float
        Nominal and exact mid-band frequencies [Hz].
    treated : ndarray of bool
        Bands with decay rates; elsewhere the treatment is taken to change nothing.
    tdr_without, tdr_with : ndarray of float
        Decay rates [dB/m]; NaN outside ``treated``.
    rail_roughness, wheel_roughness : ndarray of float
        Roughness at ``lambda = v/f`` [dB re 1 um]; for a combined spectrum the combined
        roughness is ``rail_roughness`` and ``wheel_roughness`` is ``-inf``.
    contact_filter, effective_roughness : ndarray of float
        ``A_3`` [dB] and ``L_R,TOT`` [dB re 1 um] (CNOSSOS-EU Eq. (2.3.7)).
    track_level, vehicle_level, superstructure_level : ndarray of float
        The components without treatment (Eqs. (2.3.8)-(2.3.10)); the superstructure is
        ``-inf`` unless asked for.
    track_level_with : ndarray of float
        The track term with the treatment.
    total_level, total_level_with : ndarray of float
        Energy sum of the components without and with the treatment.
    rail_change : ndarray of float
        RAIL-ONLY change ``10 lg(TDR_without / TDR_with)``: the rail-radiated sound alone.
    track_change : ndarray of float
        Change of the track term (rail and sleepers) with the rail share of ``settings``.
    total_change : ndarray of float
        Change of the total rolling noise (track + vehicle): the pass-by change.
    total_change_limit : ndarray of float
        The total change if the track were silenced, ``-10 lg(1 + 10^((L_TR - L_VEH)/10))``:
        no track treatment goes below it.
    a_weighted_rail_change, a_weighted_total_change : float
        A-weighted single numbers of ``rail_change`` (weighted by the rail's level) and of
        ``total_change`` [dB].
    a_weighted_total_level, a_weighted_total_level_with : float
        A-weighted total rolling noise without and with [dB(A) re 1 pW/m].
    settings : dict
        Every input that shaped the result (speed, classes, tables, split, sum range).
    label : str
    """

    band: NDArray[np.float64]
    centre: NDArray[np.float64]
    treated: NDArray[np.bool_]
    tdr_without: NDArray[np.float64]
    tdr_with: NDArray[np.float64]
    rail_roughness: NDArray[np.float64]
    wheel_roughness: NDArray[np.float64]
    contact_filter: NDArray[np.float64]
    effective_roughness: NDArray[np.float64]
    track_level: NDArray[np.float64]
    vehicle_level: NDArray[np.float64]
    superstructure_level: NDArray[np.float64]
    track_level_with: NDArray[np.float64]
    total_level: NDArray[np.float64]
    total_level_with: NDArray[np.float64]
    rail_change: NDArray[np.float64]
    track_change: NDArray[np.float64]
    total_change: NDArray[np.float64]
    total_change_limit: NDArray[np.float64]
    a_weighted_rail_change: float
    a_weighted_total_change: float
    a_weighted_total_level: float
    a_weighted_total_level_with: float
    settings: dict[str, Any] = field(default_factory=dict)
    label: str = ""

    #: Per-band arrays, in the column order of :meth:`to_xarray` and the CSV output.
    PER_BAND = (
        "tdr_without",
        "tdr_with",
        "rail_roughness",
        "wheel_roughness",
        "contact_filter",
        "effective_roughness",
        "track_level",
        "vehicle_level",
        "superstructure_level",
        "total_level",
        "track_level_with",
        "total_level_with",
        "rail_change",
        "track_change",
        "total_change",
        "total_change_limit",
    )

    def __post_init__(self) -> None:
        n = self.band.shape
        for name in ("centre", "treated", *self.PER_BAND):
            if getattr(self, name).shape != n:
                raise ValueError(
                    f"NoiseChange.{name} must have the shape {n} of band, got "
                    f"{getattr(self, name).shape}"
                )

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Component levels per band without and with the treatment; returns the axes."""
        from trackdecay.noise import plot as plotting_noise

        return plotting_noise.plot_pass_by_levels(self, ax=ax, **kwargs)

    def plot_change(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Rail-only and total change per band with the limit; returns the axes."""
        from trackdecay.noise import plot as plotting_noise

        return plotting_noise.plot_pass_by_change(self, ax=ax, **kwargs)

    def figure(self) -> Figure:
        """Both panels, levels above and changes below, in a new figure."""
        from trackdecay.noise import plot as plotting_noise

        return plotting_noise.pass_by_figure(self)

    def summary(self) -> dict[str, Any]:
        """The single numbers and settings as plain JSON-ready data (NaN/inf as None)."""
        treated = self.band[self.treated]

        def number(value: float) -> float | None:
            return float(value) if math.isfinite(value) else None

        return {
            "a_weighted_total_change_db": number(self.a_weighted_total_change),
            "a_weighted_rail_change_db": number(self.a_weighted_rail_change),
            "a_weighted_total_level_without_db": number(self.a_weighted_total_level),
            "a_weighted_total_level_with_db": number(self.a_weighted_total_level_with),
            "sign": "negative = quieter",
            "rail_change_is": "rail-radiated sound only, 10 lg(TDR_without/TDR_with)",
            "total_change_is": "total rolling noise (track + vehicle terms, CNOSSOS-EU)",
            "treated_bands_hz": [float(treated[0]), float(treated[-1])],
            **self.settings,
            "validity": VALIDITY,
        }

    def to_xarray(self) -> xr.Dataset:
        """Every per-band array as a variable over ``band_hz``, the single numbers and
        settings as attributes."""
        import xarray as xr

        units = {"tdr_without": "dB/m", "tdr_with": "dB/m"}
        data = {
            name: (("band_hz",), getattr(self, name), {"units": units.get(name, "dB")})
            for name in self.PER_BAND
        }
        data["treated"] = (("band_hz",), self.treated.astype(np.int8), {})
        attrs = {
            k: (v if isinstance(v, (int, float, str)) else str(v))
            for k, v in self.summary().items()
            if v is not None
        }
        return xr.Dataset(
            data,
            coords={
                "band_hz": ("band_hz", self.band, {"units": "Hz", "long_name": "nominal band"}),
                "centre_hz": ("band_hz", self.centre, {"units": "Hz"}),
            },
            attrs=attrs,
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per band: index ``band_hz``; ``centre_hz``, ``treated`` and every
        per-band array (:attr:`PER_BAND`)."""
        import pandas as pd

        frame = pd.DataFrame(
            {"centre_hz": self.centre, "treated": self.treated},
            index=pd.Index(self.band, name="band_hz"),
        )
        for name in self.PER_BAND:
            frame[name] = getattr(self, name)
        return frame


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
    nominal, rate_without, rate_with = _paired_rates(tdr_without, tdr_with, band)
    settings = PassBySettings(
        speed=speed,
        track_class=track_class,
        wheel_diameter=wheel_diameter,
        roughness=roughness,
        rail_roughness=rail_roughness,
        wheel_roughness=wheel_roughness,
        wheel_load=wheel_load,
        rail_share=_share_value(rail_share),
        axles_per_metre=axles_per_metre,
        superstructure=superstructure,
        interpolation=interpolation,
        a_weighted_over=a_weighted_over,
    )
    return settings.rolling_noise().change(rate_without, rate_with, band=nominal, label=label)


def _share_value(rail_share: float | ArrayLike) -> float | tuple[float, ...]:
    share = np.asarray(rail_share, dtype=np.float64)
    if share.ndim == 0:
        return float(share)
    if share.ndim != 1:
        raise ValueError(f"rail_share must be a number or 1-D per band, got shape {share.shape}")
    return tuple(float(s) for s in share)


def _paired_rates(
    tdr_without: DecayRate | ArrayLike, tdr_with: DecayRate | ArrayLike, band: ArrayLike | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(nominal bands [Hz], rates without, rates with [dB/m]) checked: same bands, CNOSSOS-EU
    bands, rates > 0."""
    nominal_without, rate_without = _rates(tdr_without, band, "tdr_without")
    nominal_with, rate_with = _rates(tdr_with, band, "tdr_with")
    if nominal_without.shape != nominal_with.shape or not np.allclose(
        nominal_without, nominal_with, rtol=1e-9, atol=0
    ):
        raise ValueError(
            f"tdr_without and tdr_with must have the same bands, got {nominal_without.size} "
            f"and {nominal_with.size} bands ({_span(nominal_without)} and {_span(nominal_with)})"
        )
    _band_positions(nominal_without, "tdr_without")
    rail_noise.level_change(rate_without, rate_with)  # ValueError if <= 0
    return nominal_without, rate_without, rate_with


@dataclass(frozen=True)
class PassBySettings:
    """Everything of a pass-by change that does not depend on the treatment: the vehicle,
    the track class, the roughness and the model choices (the keywords of
    :func:`pass_by_change`; see there for the accepted values).

    Validated on construction (``ValueError`` naming the field, the value and what is
    accepted); ``track_class`` is stored as its Table G-3 code.
    """

    speed: float = DEFAULT_SPEED
    """Train speed [m/s], in (0, 150]."""
    track_class: str = DEFAULT_TRACK_CLASS
    """Table G-3 track class (``"M/M"``, ...)."""
    wheel_diameter: float = DEFAULT_WHEEL_DIAMETER
    """Wheel diameter [m]: 0.68, 0.84, 0.92 or 1.2."""
    roughness: RoughnessSpectrum | None = None
    """Measured combined roughness (replaces the two classes), or ``None``."""
    rail_roughness: Roughness = DEFAULT_RAIL_ROUGHNESS
    """Table G-1 rail class (``"E"``, ``"M"``) or a measured rail spectrum."""
    wheel_roughness: Roughness = DEFAULT_WHEEL_ROUGHNESS
    """Table G-1 wheel brake type (``"c"``, ``"k"``, ``"n"``) or a measured spectrum."""
    wheel_load: float = DEFAULT_WHEEL_LOAD
    """Wheel load [N] (selects the Table G-2 contact filter)."""
    rail_share: float | tuple[float, ...] = 1.0
    """The rail's fraction of the track term's sound power, in (0, 1]: one number, or one per
    treated band."""
    axles_per_metre: float = DEFAULT_AXLES_PER_METRE
    """Axles per metre of train [1/m], in (0, 10]."""
    superstructure: bool = False
    """Add the freight-wagon superstructure term."""
    interpolation: rolling.Interpolation = "energy"
    """Wavelength-to-frequency reading of the spectra."""
    a_weighted_over: AWeightedOver = "all"
    """A-weighted sums over all 24 bands or over the treated bands only."""

    def __post_init__(self) -> None:
        speed = self.speed
        if not (math.isfinite(speed) and 0 < speed <= MAX_SPEED):
            raise ValueError(
                f"speed = {speed!r} m/s is out of range; accepted: (0, {MAX_SPEED:g}] m/s"
            )
        apm = self.axles_per_metre
        if not (math.isfinite(apm) and 0 < apm <= 10):
            raise ValueError(f"axles_per_metre = {apm!r} is out of range; accepted: (0, 10] per m")
        if self.interpolation not in rolling.INTERPOLATIONS:
            raise ValueError(
                f"interpolation must be 'energy' or 'level', got {self.interpolation!r}"
            )
        if self.a_weighted_over not in A_WEIGHTED_OVER:
            raise ValueError(
                f"a_weighted_over must be 'all' or 'treated', got {self.a_weighted_over!r}"
            )
        share = np.asarray(self.rail_share, dtype=np.float64)
        if (
            share.ndim > 1
            or share.size == 0
            or np.any(~np.isfinite(share))
            or np.any(share <= 0)
            or np.any(share > 1)
        ):
            raise ValueError(f"rail_share must be in (0, 1] in every band, got {self.rail_share!r}")
        if share.ndim == 1:
            object.__setattr__(self, "rail_share", tuple(float(s) for s in share))
        object.__setattr__(self, "track_class", track_class_code(self.track_class))
        _diameter_code(self.wheel_diameter)
        contact_filter_code(self.wheel_diameter, self.wheel_load)
        if self.roughness is not None:
            if not isinstance(self.roughness, RoughnessSpectrum):
                raise ValueError(f"roughness must be a RoughnessSpectrum, got {self.roughness!r}")
        else:
            _table_roughness(self.rail_roughness, tables.RAIL_ROUGHNESS, "rail_roughness")
            _table_roughness(self.wheel_roughness, tables.WHEEL_ROUGHNESS, "wheel_roughness")

    def keywords(self) -> dict[str, Any]:
        """The fields as keyword arguments of :func:`pass_by_change`."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def rolling_noise(self) -> RollingNoise:
        """The component levels without treatment (:func:`rolling_noise`)."""
        return rolling_noise(self)


@dataclass(frozen=True)
class RollingNoise:
    """The rolling-noise components of :class:`PassBySettings` without treatment, per band
    50 Hz - 10 kHz: what every treatment of the same track and vehicle shares, computed once
    (:func:`rolling_noise`).

    Attributes
    ----------
    settings : PassBySettings
    rail_roughness, wheel_roughness, contact_filter, effective_roughness : ndarray of float
        Shape (24,), as in :class:`NoiseChange` [dB re 1 um], [dB].
    track_level, vehicle_level, superstructure_level : ndarray of float
        Shape (24,), the components [dB re 1 pW/m]; ``-inf``: absent.
    rail_label, wheel_label : str
        What the roughness inputs are.
    """

    settings: PassBySettings
    rail_roughness: NDArray[np.float64]
    wheel_roughness: NDArray[np.float64]
    contact_filter: NDArray[np.float64]
    effective_roughness: NDArray[np.float64]
    track_level: NDArray[np.float64]
    vehicle_level: NDArray[np.float64]
    superstructure_level: NDArray[np.float64]
    rail_label: str
    wheel_label: str

    @property
    def other_levels(self) -> list[NDArray[np.float64]]:
        """The terms a track treatment leaves unchanged (vehicle, superstructure if asked)."""
        if self.settings.superstructure:
            return [self.vehicle_level, self.superstructure_level]
        return [self.vehicle_level]

    def _share(self, n_band: int) -> NDArray[np.float64]:
        share = np.asarray(self.settings.rail_share, dtype=np.float64)
        if share.ndim == 1 and share.size != n_band:
            raise ValueError(
                f"rail_share has {share.size} values; the decay rates have {n_band} bands "
                "(give one number or one per band)"
            )
        return np.broadcast_to(share, (n_band,)).copy()

    def describe(self, rail_share: ArrayLike | None = None) -> dict[str, Any]:
        """The settings as plain JSON-ready data (``NoiseChange.settings``); ``rail_share``:
        the per-band shares used (default the settings' own)."""
        s = self.settings
        share = np.atleast_1d(
            np.asarray(s.rail_share if rail_share is None else rail_share, dtype=np.float64)
        )
        code = s.track_class
        return {
            "tables": tables.EDITION,
            "speed_m_per_s": float(s.speed),
            "speed_km_per_h": round(float(s.speed * 3.6), 9),
            "track_class": code,
            "track_class_description": tables.TRACK_TRANSFER.descriptions[code],
            "wheel_diameter_m": float(_diameter_code(s.wheel_diameter)) / 1000,
            "contact_filter": tables.CONTACT_FILTER.descriptions[
                contact_filter_code(s.wheel_diameter, s.wheel_load)
            ],
            "rail_roughness": self.rail_label,
            "wheel_roughness": self.wheel_label,
            "axles_per_metre": float(s.axles_per_metre),
            "superstructure": bool(s.superstructure),
            "rail_share": "1 (change applied to the whole track term)"
            if np.all(share == 1)
            else [float(v) for v in share],
            "interpolation": s.interpolation,
            "a_weighted_over": "all bands 50-10000 Hz (untreated bands unchanged)"
            if s.a_weighted_over == "all"
            else "treated bands only",
        }

    def change(
        self,
        tdr_without: DecayRate | ArrayLike,
        tdr_with: DecayRate | ArrayLike,
        *,
        band: ArrayLike | None = None,
        label: str = "",
    ) -> NoiseChange:
        """The pass-by change of a treatment with these decay rates (:func:`pass_by_change`).

        Returns
        -------
        NoiseChange
        """
        nominal, rate_without, rate_with = _paired_rates(tdr_without, tdr_with, band)
        index = _band_positions(nominal, "tdr_without")
        share = self._share(index.size)
        s = self.settings
        frequency = BANDS.centre
        n = frequency.size
        track = self.track_level
        others = self.other_levels
        treated = np.zeros(n, dtype=bool)
        treated[index] = True
        without = np.full(n, np.nan)
        with_ = np.full(n, np.nan)
        without[index], with_[index] = rate_without, rate_with
        rail_change = np.zeros(n)
        rail_change[index] = rail_noise.level_change(rate_without, rate_with)
        track_change = np.zeros(n)
        track_change[index] = rolling.track_level_change(rate_without, rate_with, share)
        total_change = rolling.pass_by_level_change(track, others, track_change)
        total = rolling.energy_sum([track, *others])
        total_with = total + total_change
        rail_level = track.copy()
        rail_level[index] += 10.0 * np.log10(share)

        keep = treated if s.a_weighted_over == "treated" else np.ones(n, dtype=bool)
        centre = frequency[keep]
        settings = self.describe(share)
        return NoiseChange(
            band=BANDS.nominal.copy(),
            centre=frequency.copy(),
            treated=treated,
            tdr_without=without,
            tdr_with=with_,
            rail_roughness=self.rail_roughness.copy(),
            wheel_roughness=self.wheel_roughness.copy(),
            contact_filter=self.contact_filter.copy(),
            effective_roughness=self.effective_roughness.copy(),
            track_level=track.copy(),
            vehicle_level=self.vehicle_level.copy(),
            superstructure_level=self.superstructure_level.copy(),
            track_level_with=track + track_change,
            total_level=total,
            total_level_with=total_with,
            rail_change=rail_change,
            track_change=track_change,
            total_change=total_change,
            total_change_limit=rolling.total_change_limit(track, others),
            a_weighted_rail_change=rolling.a_weighted_change(
                rail_level[keep], rail_change[keep], centre
            ),
            a_weighted_total_change=rolling.a_weighted_change(
                total[keep], total_change[keep], centre
            ),
            a_weighted_total_level=rolling.a_weighted_level(total[keep], centre),
            a_weighted_total_level_with=rolling.a_weighted_level(total_with[keep], centre),
            settings=settings,
            label=label,
        )

    def weights(self, band: ArrayLike) -> TreatmentWeights:
        """The A-weighted energies a treatment of the nominal bands ``band`` [Hz] changes:
        computed once, then :meth:`TreatmentWeights.changes` gives the two A-weighted single
        numbers of any decay rates over those bands in a few array operations."""
        nominal = np.atleast_1d(np.asarray(band, dtype=np.float64))
        if nominal.ndim != 1 or nominal.size == 0:
            raise ValueError("band must be a non-empty 1-D array of band centres [Hz]")
        index = _band_positions(nominal, "band")
        share = self._share(index.size)
        treated = np.zeros(BANDS.centre.size, dtype=bool)
        treated[index] = True
        keep = treated if self.settings.a_weighted_over == "treated" else np.ones_like(treated)
        total = rolling.energy_sum([self.track_level, *self.other_levels])
        reference = float(np.max(total + a_weighting(BANDS.centre)))
        track_energy = rolling.a_weighted_energy(self.track_level, BANDS.centre, reference)
        total_energy = rolling.a_weighted_energy(total, BANDS.centre, reference)
        rail_weight = track_energy[index] * share  # the rail's A-weighted energy per band
        return TreatmentWeights(
            band=nominal.copy(),
            rail_weight=rail_weight,
            total_rest=float(np.sum(total_energy[keep]) - np.sum(rail_weight)),
            rail_rest=float(np.sum(track_energy[keep & ~treated])),
        )


@dataclass(frozen=True)
class TreatmentWeights:
    """What the A-weighted pass-by and rail-only changes of a treatment over fixed bands
    need, from :meth:`RollingNoise.weights` (energies relative to one reference).

    The rail's A-weighted energy ``w_b`` in each treated band scales by
    ``rho_b = TDR_without / TDR_with``; everything else stays. The total change is
    ``10 lg((R_tot + sum w rho) / (R_tot + sum w))`` and the rail-only one
    ``10 lg((R_rail + sum w rho) / (R_rail + sum w))`` (:func:`rolling.scaled_sum_change`),
    equal to ``NoiseChange.a_weighted_total_change`` and ``a_weighted_rail_change``.

    Attributes
    ----------
    band : ndarray of float, shape (n_band,)
        Nominal treated bands [Hz].
    rail_weight : ndarray of float, shape (n_band,)
        ``w_b``, the rail's share of the track term, A-weighted [relative energy].
    total_rest : float
        ``R_tot``: the A-weighted energy of the rolling noise not scaled by the treatment.
    rail_rest : float
        ``R_rail``: the A-weighted track energy of the untreated bands in the sum.
    """

    band: NDArray[np.float64]
    rail_weight: NDArray[np.float64]
    total_rest: float
    rail_rest: float

    def changes(self, tdr_without: ArrayLike, tdr_with: ArrayLike) -> tuple[float, float]:
        """(A-weighted total pass-by change, A-weighted rail-only change) [dB] of decay rates
        over ``band``, each shape (n_band,) [dB/m], > 0."""
        ratio = 10.0 ** (rail_noise.level_change(tdr_without, tdr_with) / 10)
        if ratio.shape != self.rail_weight.shape:
            raise ValueError(
                f"the decay rates have shape {ratio.shape}; the weights are for "
                f"{self.band.size} bands"
            )
        return (
            rolling.scaled_sum_change(self.rail_weight, ratio, self.total_rest),
            rolling.scaled_sum_change(self.rail_weight, ratio, self.rail_rest),
        )


def rolling_noise(settings: PassBySettings) -> RollingNoise:
    """The CNOSSOS-EU rolling-noise components of ``settings`` per band 50 Hz - 10 kHz
    (Eqs. (2.3.7)-(2.3.10); :mod:`trackdecay.noise.rolling`).

    Returns
    -------
    RollingNoise
    """
    s = settings
    frequency = BANDS.centre
    n = frequency.size
    if s.roughness is not None:
        lam, lv, rail_label = s.roughness.wavelength, s.roughness.level, s.roughness.label
        rail = rolling.roughness_at_frequency(lv, lam, s.speed, frequency, s.interpolation)
        wheel = np.full(n, -np.inf)
        wheel_label = "included in the combined roughness"
    else:
        lam, lv, rail_label = _table_roughness(
            s.rail_roughness, tables.RAIL_ROUGHNESS, "rail_roughness"
        )
        rail = rolling.roughness_at_frequency(lv, lam, s.speed, frequency, s.interpolation)
        lam, lv, wheel_label = _table_roughness(
            s.wheel_roughness, tables.WHEEL_ROUGHNESS, "wheel_roughness"
        )
        wheel = rolling.roughness_at_frequency(lv, lam, s.speed, frequency, s.interpolation)
    filter_lambda = np.asarray(tables.CONTACT_FILTER.axis_values, dtype=np.float64) / 1000.0
    filter_code = contact_filter_code(s.wheel_diameter, s.wheel_load)
    a3 = rolling.roughness_at_frequency(
        tables.CONTACT_FILTER.column(filter_code),
        filter_lambda,
        s.speed,
        frequency,
        s.interpolation,
    )
    rough = rolling.effective_roughness(rail, wheel, a3)  # Eq. (2.3.7)
    track = rolling.component_level(
        rough, tables.TRACK_TRANSFER.column(s.track_class), s.axles_per_metre
    )  # Eq. (2.3.8)
    vehicle = rolling.component_level(
        rough, tables.VEHICLE_TRANSFER.column(_diameter_code(s.wheel_diameter)), s.axles_per_metre
    )  # Eq. (2.3.9)
    sup = (
        rolling.component_level(
            rough, tables.SUPERSTRUCTURE_TRANSFER.column("EU standard"), s.axles_per_metre
        )  # Eq. (2.3.10)
        if s.superstructure
        else np.full(n, -np.inf)
    )
    return RollingNoise(
        settings=s,
        rail_roughness=rail,
        wheel_roughness=wheel,
        contact_filter=a3,
        effective_roughness=rough,
        track_level=track,
        vehicle_level=vehicle,
        superstructure_level=sup,
        rail_label=rail_label,
        wheel_label=wheel_label,
    )


def _span(nominal: NDArray[np.float64]) -> str:
    return f"{nominal[0]:g}-{nominal[-1]:g} Hz" if nominal.size else "none"
