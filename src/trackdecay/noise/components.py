"""The CNOSSOS-EU rolling-noise components of a vehicle on a track without treatment,
:func:`rolling_noise` / :class:`RollingNoise`: what every treatment of the same track and
vehicle shares, computed once, then the change of one treatment (:meth:`RollingNoise.change`)
or the A-weighted energies a design compares many treatments with
(:meth:`RollingNoise.weights` / :class:`TreatmentWeights`). Layer 2; the arithmetic is in
:mod:`trackdecay.noise.rolling`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.bands import third_octave_bands
from trackdecay.decay_result import DecayRate
from trackdecay.noise import cnossos_tables as tables
from trackdecay.noise import rail as rail_noise
from trackdecay.noise import rolling
from trackdecay.noise.change import NoiseChange
from trackdecay.noise.settings import (
    PassBySettings,
    contact_filter_code,
    diameter_code,
    table_roughness,
)
from trackdecay.standards import a_weighting

#: The bands of every result: nominal 50 Hz - 10 kHz (IEC 61260-1 base 10).
BANDS = third_octave_bands(50, 10000)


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
    """Indices of the nominal bands ``nominal`` [Hz] in :data:`BANDS`, shape (n,), increasing."""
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


def paired_rates(
    tdr_without: DecayRate | ArrayLike, tdr_with: DecayRate | ArrayLike, band: ArrayLike | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(nominal bands [Hz], rates without, rates with [dB/m]), each shape (n,), checked: same
    bands, CNOSSOS-EU bands, rates > 0."""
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
            "wheel_diameter_m": float(diameter_code(s.wheel_diameter)) / 1000,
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
        nominal, rate_without, rate_with = paired_rates(tdr_without, tdr_with, band)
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
        lam, lv, rail_label = table_roughness(
            s.rail_roughness, tables.RAIL_ROUGHNESS, "rail_roughness"
        )
        rail = rolling.roughness_at_frequency(lv, lam, s.speed, frequency, s.interpolation)
        lam, lv, wheel_label = table_roughness(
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
        rough, tables.VEHICLE_TRANSFER.column(diameter_code(s.wheel_diameter)), s.axles_per_metre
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
