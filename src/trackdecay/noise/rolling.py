"""Rolling-noise components in the CNOSSOS-EU form and the pass-by change of a track
treatment (layer 1: numbers in, numbers out).

CNOSSOS-EU (Directive (EU) 2015/996 Annex II §2.3.2, as amended by (EU) 2021/1226) splits the
rolling noise of a vehicle into a track part and a vehicle (wheel) part, both excited by the
same effective roughness::

    L_R,TOT,i  = 10 lg(10^(L_r,TR,i / 10) + 10^(L_r,VEH,i / 10)) + A_3,i          (2.3.7)
    L_W,TR,i   = L_R,TOT,i + L_H,TR,i  + 10 lg N                                   (2.3.8)
    L_W,VEH,i  = L_R,TOT,i + L_H,VEH,i + 10 lg N                                   (2.3.9)
    L_W,SUP,i  = L_R,TOT,i + L_H,VEH,SUP,i + 10 lg N        (freight only)         (2.3.10)

with the roughness spectra read at the wavelength ``lambda = v / f`` (``v`` in m/s, as the 2018
corrigendum of 2015/996 states) and ``N`` the number of axles: per vehicle in CNOSSOS, per
metre of train here (:func:`component_level`), which gives the sound power per metre of the
passing train. Every band is one-third octave, 50 Hz - 10 kHz
(:data:`trackdecay.noise.cnossos_tables.FREQUENCY_BANDS`).

A track treatment (rail dampers, another pad) changes the **rail's** share of the track
term by ``10 lg(TDR_without / TDR_with)`` (:func:`trackdecay.noise.rail.level_change`, Thompson,
*Railway Noise and Vibration*, 2009, §3.6): the sleepers' share is left unchanged. CNOSSOS's
``L_H,TR`` is one term for rail and sleepers together, with no split, so the split is an
input, ``rail_share`` = the rail's fraction of the track's sound power per band
(:func:`track_level_change`). ``rail_share = 1`` (the default of the API) applies the change to
the whole track term: it overstates the benefit where the sleepers radiate (below about
500 Hz) and is exact where the rail dominates the track term. The wheel and superstructure
parts are unchanged, so in a band the total can fall by at most
``10 lg(1 + 10^((L_W,TR - L_W,VEH) / 10))`` (:func:`total_change_limit`), however much the
decay rate rises.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.noise import rail as rail_noise
from trackdecay.standards import a_weighting

Interpolation = Literal["energy", "level"]
INTERPOLATIONS: tuple[Interpolation, ...] = ("energy", "level")


def _array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(value, dtype=np.float64)
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {a.shape}")
    if np.any(np.isnan(a)) or np.any(np.isposinf(a)):
        raise ValueError(f"{name} must be finite (or -inf for an absent term)")
    return a


def roughness_at_frequency(
    level: ArrayLike,
    wavelength: ArrayLike,
    speed: float,
    frequency: ArrayLike,
    interpolation: Interpolation = "energy",
) -> NDArray[np.float64]:
    """A roughness (or contact-filter) spectrum over wavelength read at ``lambda = v / f``.

    CNOSSOS-EU §2.3.2: the frequency band ``f_i`` sees the wavelengths ``v / f`` of its edges,
    which straddle two wavelength bands; they "shall be averaged energetically and
    proportionally". On one-third-octave grids in both domains the proportion of the band
    that falls in each neighbour is the distance on the log-wavelength axis, so this is a
    linear interpolation in ``log(lambda)`` of ``10^(L/10)`` (``"energy"``, default) or of
    ``L`` itself (``"level"``, as some implementations read it; up to ~1 dB apart on a steep
    spectrum). Beyond the ends of the table the end value is held.

    Parameters
    ----------
    level : array_like, shape (n_wavelength,)
        Levels [dB] at ``wavelength``.
    wavelength : array_like, shape (n_wavelength,)
        Band-centre wavelengths [m], > 0, in any monotonic order.
    speed : float
        Train speed [m/s], > 0.
    frequency : array_like, shape (n_band,)
        Band-centre frequencies [Hz], > 0.
    interpolation : {"energy", "level"}

    Returns
    -------
    ndarray of float, shape (n_band,)
        Levels [dB] per frequency band.
    """
    lv = _array("level", level)
    lam = _array("wavelength", wavelength)
    f = _array("frequency", frequency)
    if lv.shape != lam.shape:
        raise ValueError(
            f"level and wavelength must have the same shape, got {lv.shape} and {lam.shape}"
        )
    if np.any(~np.isfinite(lv)):
        raise ValueError("level must be finite in every wavelength band")
    if np.any(lam <= 0) or np.any(f <= 0):
        raise ValueError("wavelength and frequency must be > 0")
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed must be a finite speed > 0 m/s, got {speed!r}")
    if interpolation not in INTERPOLATIONS:
        raise ValueError(f"interpolation must be 'energy' or 'level', got {interpolation!r}")
    order = np.argsort(lam)
    x = np.log(lam[order])
    if np.any(np.diff(x) <= 0):
        raise ValueError("wavelength must not repeat")
    wanted = np.log(speed / f)  # lambda = v / f (v in m/s; 2018 corrigendum of 2015/996)
    if interpolation == "level":
        return np.asarray(np.interp(wanted, x, lv[order]), dtype=np.float64)
    peak = float(np.max(lv))
    energy = np.interp(wanted, x, 10.0 ** ((lv[order] - peak) / 10))
    return np.asarray(peak + 10.0 * np.log10(energy), dtype=np.float64)


def energy_sum(levels: Sequence[ArrayLike]) -> NDArray[np.float64]:
    """``10 lg(sum_k 10^(L_k / 10))`` of levels of the same shape [dB]; ``-inf`` terms add
    nothing.

    Returns
    -------
    ndarray of float, shape of one level
    """
    stacked = np.asarray([np.asarray(v, dtype=np.float64) for v in levels], dtype=np.float64)
    if stacked.size == 0 or stacked.ndim < 2:
        raise ValueError("energy_sum needs at least one level array")
    if np.any(np.isnan(stacked)) or np.any(np.isposinf(stacked)):
        raise ValueError("levels must be finite or -inf")
    peak = np.max(stacked, axis=0)
    safe = np.where(np.isfinite(peak), peak, 0.0)
    with np.errstate(divide="ignore"):
        total = safe + 10.0 * np.log10(np.sum(10.0 ** ((stacked - safe) / 10), axis=0))
    return np.asarray(np.where(np.isfinite(peak), total, -np.inf), dtype=np.float64)


def effective_roughness(
    rail_roughness: ArrayLike, wheel_roughness: ArrayLike, contact_filter: ArrayLike
) -> NDArray[np.float64]:
    """Total effective roughness ``L_R,TOT,i`` [dB re 1 um], CNOSSOS-EU Eq. (2.3.7).

    ``10 lg(10^(L_r,TR / 10) + 10^(L_r,VEH / 10)) + A_3`` per band. For a measured combined
    (wheel + rail) roughness pass it as ``rail_roughness`` and ``-inf`` as
    ``wheel_roughness``.

    Parameters
    ----------
    rail_roughness, wheel_roughness, contact_filter : array_like, shape (n_band,)
        Levels per frequency band [dB re 1 um] and the contact filter [dB].

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    rail = _array("rail_roughness", rail_roughness)
    wheel = _array("wheel_roughness", wheel_roughness)
    a3 = _array("contact_filter", contact_filter)
    if not rail.shape == wheel.shape == a3.shape:
        raise ValueError(
            f"rail_roughness, wheel_roughness and contact_filter must have the same shape, "
            f"got {rail.shape}, {wheel.shape} and {a3.shape}"
        )
    combined = energy_sum([rail, wheel])  # Eq. (2.3.7)
    if np.any(~np.isfinite(combined)) or np.any(~np.isfinite(a3)):
        raise ValueError("the combined roughness and the contact filter must be finite")
    return np.asarray(combined + a3, dtype=np.float64)


def component_level(
    effective_roughness: ArrayLike, transfer: ArrayLike, axles_per_metre: float
) -> NDArray[np.float64]:
    """Sound power level per metre of train of one rolling-noise component [dB re 1 pW/m].

    CNOSSOS-EU Eqs. (2.3.8)-(2.3.10), ``L_R,TOT + L_H + 10 lg N``, with ``N`` the number of
    axles per metre of train (CNOSSOS uses the axles per vehicle for the power per vehicle).

    Parameters
    ----------
    effective_roughness, transfer : array_like, shape (n_band,)
        ``L_R,TOT,i`` [dB re 1 um] and the transfer function ``L_H,i`` [dB per axle].
    axles_per_metre : float
        Axles per metre of train [1/m], > 0.

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    rough = _array("effective_roughness", effective_roughness)
    h = _array("transfer", transfer)
    if rough.shape != h.shape:
        raise ValueError(
            "effective_roughness and transfer must have the same shape, got "
            f"{rough.shape} and {h.shape}"
        )
    if not (np.isfinite(axles_per_metre) and axles_per_metre > 0):
        raise ValueError(f"axles_per_metre must be > 0 per m, got {axles_per_metre!r}")
    return np.asarray(rough + h + 10.0 * np.log10(axles_per_metre), dtype=np.float64)


def track_level_change(
    tdr_without: ArrayLike, tdr_with: ArrayLike, rail_share: ArrayLike = 1.0
) -> NDArray[np.float64]:
    """Change of the track's sound power level per band when only the rail's part changes.

    ``10 lg(s TDR_without / TDR_with + 1 - s)`` [dB] with ``s`` the rail's share of the track
    sound power without treatment; the sleepers' share ``1 - s`` is unchanged. ``s = 1`` gives
    :func:`trackdecay.noise.rail.level_change`.

    Parameters
    ----------
    tdr_without, tdr_with : array_like, shape (n_band,)
        Decay rates [dB/m], > 0.
    rail_share : float or array_like, shape (n_band,)
        The rail's fraction of the track's sound power, in (0, 1].

    Returns
    -------
    ndarray of float, shape (n_band,)
        Negative where the treatment raises the decay rate (quieter).
    """
    rail = rail_noise.level_change(tdr_without, tdr_with)
    share = np.broadcast_to(np.asarray(rail_share, dtype=np.float64), rail.shape)
    if np.any(~np.isfinite(share)) or np.any(share <= 0) or np.any(share > 1):
        raise ValueError("rail_share must be in (0, 1] in every band")
    return np.asarray(10.0 * np.log10(share * 10.0 ** (rail / 10) + 1.0 - share), dtype=np.float64)


def pass_by_level_change(
    track_level: ArrayLike, other_levels: Sequence[ArrayLike], track_change: ArrayLike
) -> NDArray[np.float64]:
    """Change of the total rolling-noise level per band when only the track term changes.

    ``10 lg((10^((L_TR + dL_TR)/10) + sum_k 10^(L_k/10)) / (10^(L_TR/10) + sum_k 10^(L_k/10)))``
    [dB]; with no other term it is ``dL_TR`` itself.

    Parameters
    ----------
    track_level : array_like, shape (n_band,)
        ``L_W,TR`` without treatment [dB].
    other_levels : sequence of array_like, each shape (n_band,)
        The unchanged terms (vehicle, superstructure) [dB]; may be empty.
    track_change : array_like, shape (n_band,)
        ``dL_TR`` [dB].

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    track = _array("track_level", track_level)
    change = _array("track_change", track_change)
    if track.shape != change.shape or np.any(~np.isfinite(track)) or np.any(~np.isfinite(change)):
        raise ValueError("track_level and track_change must be finite and of the same shape")
    others = [_array("other_levels", o) for o in other_levels]
    if any(o.shape != track.shape for o in others):
        raise ValueError(f"every other level must have the shape {track.shape}")
    before = energy_sum([track, *others])
    after = energy_sum([track + change, *others])
    return np.asarray(after - before, dtype=np.float64)


def total_change_limit(
    track_level: ArrayLike, other_levels: Sequence[ArrayLike]
) -> NDArray[np.float64]:
    """Largest possible change of the total per band: the track term silenced [dB, <= 0].

    ``-10 lg(1 + 10^((L_TR - L_other) / 10))`` with ``L_other`` the energy sum of the
    unchanged terms; ``-inf`` where there is none.

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    track = _array("track_level", track_level)
    others = [_array("other_levels", o) for o in other_levels]
    if not others:
        return np.full(track.shape, -np.inf)
    rest = energy_sum(others)
    with np.errstate(divide="ignore"):
        return np.asarray(rest - energy_sum([track, rest]), dtype=np.float64)


def a_weighted_level(level: ArrayLike, band_centre: ArrayLike) -> float:
    """A-weighted overall level ``10 lg sum 10^((L_b + A(f_b)) / 10)`` [dB(A)].

    Parameters
    ----------
    level : array_like, shape (n_band,)
        Band levels [dB].
    band_centre : array_like, shape (n_band,)
        Exact mid-band frequencies [Hz].

    Returns
    -------
    float
    """
    lv = _array("level", level)
    fc = _array("band_centre", band_centre)
    if lv.shape != fc.shape:
        raise ValueError(
            f"level and band_centre must have the same shape, got {lv.shape} and {fc.shape}"
        )
    if np.any(~np.isfinite(lv)):
        raise ValueError("level must be finite in every band")
    weighted = lv + a_weighting(fc)
    peak = float(np.max(weighted))  # subtract the largest level: no overflow in 10**(L/10)
    return peak + float(10.0 * np.log10(np.sum(10.0 ** ((weighted - peak) / 10))))


def a_weighted_change(level: ArrayLike, change: ArrayLike, band_centre: ArrayLike) -> float:
    """A-weighted single-number change [dB] of a spectrum ``level`` changed by ``change``.

    ``10 lg(sum 10^((L_b + dL_b + A_b)/10) / sum 10^((L_b + A_b)/10))``: the computation of
    :func:`trackdecay.noise.rail.a_weighted_change` with ``level`` as the spectrum.

    Returns
    -------
    float
    """
    return rail_noise.a_weighted_change(change, band_centre, rail_vibration_level=level)


def a_weighted_energy(
    level: ArrayLike, band_centre: ArrayLike, reference: float
) -> NDArray[np.float64]:
    """A-weighted band energies ``10^((L_b + A(f_b) - reference) / 10)`` [relative to
    ``reference``, dB(A)]; ``-inf`` levels give 0.

    Parameters
    ----------
    level : array_like, shape (n_band,)
        Band levels [dB], finite or ``-inf``.
    band_centre : array_like, shape (n_band,)
        Exact mid-band frequencies [Hz].
    reference : float
        The level [dB(A)] that maps to 1 (e.g. the largest A-weighted band level: no overflow).

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    lv = _array("level", level)
    fc = _array("band_centre", band_centre)
    if lv.shape != fc.shape:
        raise ValueError(
            f"level and band_centre must have the same shape, got {lv.shape} and {fc.shape}"
        )
    if not np.isfinite(reference):
        raise ValueError(f"reference must be a finite level [dB], got {reference!r}")
    return np.asarray(10.0 ** ((lv + a_weighting(fc) - reference) / 10), dtype=np.float64)


def scaled_sum_change(weight: ArrayLike, ratio: ArrayLike, rest: float) -> float:
    """Change [dB] of an energy sum when the parts ``w_b`` scale by ``rho_b`` and ``rest``
    stays: ``10 lg((rest + sum w_b rho_b) / (rest + sum w_b))``.

    The A-weighted single numbers of :func:`a_weighted_change` for a treatment that scales
    the rail's energy in some bands by ``rho_b = TDR_without / TDR_with``
    (:func:`trackdecay.noise.rail.level_change`): ``rest`` is the A-weighted energy the
    treatment leaves unchanged (the wheel, the sleepers, the untreated bands). With
    ``rest = 0`` it is the change of the ``w``-weighted sum alone.

    Parameters
    ----------
    weight : array_like, shape (n_band,)
        Energies ``w_b`` >= 0 [relative], not all 0.
    ratio : array_like, shape (n_band,)
        Factors ``rho_b`` > 0.
    rest : float
        Unchanged energy >= 0 [same reference].

    Returns
    -------
    float
    """
    w = np.asarray(weight, dtype=np.float64)
    rho = np.asarray(ratio, dtype=np.float64)
    before = rest + float(np.sum(w))
    if not (rest >= 0 and before > 0):
        raise ValueError(f"the energies must be >= 0 and not all 0, got rest = {rest!r}")
    return float(10.0 * np.log10((rest + float(np.dot(w, rho))) / before))
