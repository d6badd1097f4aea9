"""Main frequencies and wave regimes of a supported rail (spec/model.md §9-10). Layer 1.

Main frequencies are read off the point receptance at mid-span and above a sleeper:

* low resonance - the first dominant peak (rail and sleepers bouncing on the ballast);
* anti-resonance - the deepest minimum between the low and the high resonance, one per
  position (the sleeper acting as a dynamic absorber);
* high resonance - the second dominant peak (the rail bouncing on the pads);
* pinned-pinned - the most prominent mid-span peak above the high resonance (bending
  wavelength = two bays; a dip above the sleeper) that is not also a peak above the sleeper
  (a mode of the supports, e.g. a flexible sleeper's bending mode, peaks at both positions;
  the pinned-pinned mode has its nodes at the supports), near the simply supported span's
  frequency when it is given.

:func:`main_frequencies` applies these rules to light-damping curves, where the extrema are
sharp; :func:`damped_extrema` then looks for the corresponding extremum of the damped curve
near each light-damping value and returns NaN where damping has smoothed it away.

Wave regimes (model.md §10) come from the Floquet propagation constant ``mu`` of the undamped
point-supported rail, from the scalar dispersion relation (periodic.md)::

    1 + k_t sum_j A_j i sin(k_j L) / (cos(k_j L) - cosh mu) = 0

with the free-rail Green's function ``g_T(r) = sum_j A_j exp(-i k_j r)`` (``A_1 = C1,
k_1 = -i beta1``; ``A_2 = C2, k_2 = beta2``). Clearing denominators gives a quadratic in
``cosh mu``. A real root with ``|cosh mu| <= 1`` is a pass band (propagating waves), otherwise a
stop band (attenuated standing waves). :func:`regime_from_field` gives the same flags
independently, from the decay of a lightly damped rail field ``w(x)`` (tested to agree).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.timoshenko import RailProperties, green_coefficients

FloatArray = NDArray[np.float64]

#: Names of the light-damping main frequencies (the columns of the main-frequency table).
FEATURES = (
    "low_resonance",
    "antiresonance_midspan",
    "antiresonance_above_sleeper",
    "high_resonance",
    "pinned_pinned",
)
#: Names of the extrema looked for on a damped curve (one curve per position).
DAMPED_FEATURES = ("low_resonance", "antiresonance", "high_resonance", "pinned_pinned")
#: Smallest prominence of a light-damping extremum [dB] (ripples are far smaller).
LIGHT_PROMINENCE_DB = 3.0
#: Smallest prominence of a damped-curve extremum [dB].
DAMPED_PROMINENCE_DB = 0.05
#: Relative window around a light-damping frequency where its damped extremum is sought.
DAMPED_WINDOW = 0.25


def simply_supported_frequency(rail: RailProperties, span: float, mode: int = 1) -> float:
    """Natural frequency of a simply supported Timoshenko span [Hz] (model.md §9 check).

    With ``w = W sin(k x)``, ``theta = Theta cos(k x)``, ``k = mode pi / span``, the rail
    equations (model.md §2, no load, real moduli) give
    ``(m w^2 - kGS k^2)(rho I w^2 - EI k^2 - kGS) - (kGS k)^2 = 0``, a quadratic in
    ``w^2``; the lower root is the bending mode.

    Returns
    -------
    float [Hz]
    """
    k = mode * np.pi / span
    mass, rotary = rail.translational_mass, rail.density * rail.second_moment
    kgs = rail.shear_coefficient * rail.shear_modulus * rail.area
    ei = rail.youngs_modulus * rail.second_moment
    # a s^2 + b s + c = 0 with s = omega^2 (m = rho S unless the rail gives its mass apart)
    a = mass * rail.density * rail.second_moment  # m rho I
    b = -(mass * (ei * k**2 + kgs) + rotary * kgs * k**2)
    c = kgs * k**2 * (ei * k**2 + kgs) - (kgs * k) ** 2
    upper = (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)
    s = c / (a * upper)  # the lower root, without cancellation
    return float(np.sqrt(s) / (2 * np.pi))


def _local_maxima(signal: FloatArray) -> NDArray[np.intp]:
    """Indices of the local maxima of ``signal``, shape (n_peaks,): samples higher than both
    neighbours, a flat top counted once at its middle sample (the left one of two); none at
    the ends. The rule of ``scipy.signal.find_peaks``."""
    n = signal.size
    if n < 3:
        return np.zeros(0, dtype=np.intp)
    # runs of equal samples (NaN never equals, so each NaN is a run of its own)
    starts = np.flatnonzero(np.concatenate(([True], signal[1:] != signal[:-1])))
    ends = np.concatenate((starts[1:], [n])) - 1
    level = signal[starts]
    peak = np.zeros(starts.size, dtype=bool)
    peak[1:-1] = (level[1:-1] > level[:-2]) & (level[1:-1] > level[2:])
    return np.asarray((starts[peak] + ends[peak]) // 2, dtype=np.intp)


def _prominences(signal: FloatArray, peaks: NDArray[np.intp]) -> FloatArray:
    """Prominence of each peak, shape (n_peaks,): its height above the higher of the two
    lowest points on either side before the signal rises above the peak (or ends, or is
    NaN). The rule of ``scipy.signal.peak_prominences`` without a window."""
    out = np.empty(peaks.size, dtype=np.float64)
    for k, i in enumerate(peaks.tolist()):
        top = signal[i]
        left = signal[: i + 1]
        stop = np.flatnonzero(~(left <= top))  # not (<=): NaN stops the search too
        left_min = left[stop[-1] + 1 :].min() if stop.size else left.min()
        right = signal[i:]
        stop = np.flatnonzero(~(right <= top))
        right_min = right[: stop[0]].min() if stop.size else right.min()
        out[k] = top - max(left_min, right_min)
    return out


def _extrema(
    frequency: FloatArray, level_db: FloatArray, prominence: float, kind: str
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Frequencies [Hz], levels [dB] and prominences [dB] of peaks (``kind="max"``) or dips
    with at least ``prominence`` [dB], refined by a parabola through the three points around
    each sample extremum. The peaks are those of ``scipy.signal.find_peaks(signal,
    prominence=prominence)`` (tested to agree), found here without importing scipy.signal
    (over a second of start-up)."""
    signal = np.asarray(level_db if kind == "max" else -level_db, dtype=np.float64)
    idx = _local_maxima(signal)
    prominences = _prominences(signal, idx)
    keep = prominences >= prominence
    idx, prominences = idx[keep], prominences[keep]
    f = frequency[idx].astype(np.float64)
    level = level_db[idx].astype(np.float64)
    inner = (idx > 0) & (idx < frequency.size - 1)
    for j in np.flatnonzero(inner):
        i = idx[j]
        y0, y1, y2 = signal[i - 1], signal[i], signal[i + 1]
        denom = y0 - 2 * y1 + y2
        if denom < 0:
            shift = 0.5 * (y0 - y2) / denom
            h = 0.5 * (frequency[i + 1] - frequency[i - 1])
            f[j] = frequency[i] + shift * h
    return f, level, prominences


def _level_db(values: ArrayLike) -> FloatArray:
    mag = np.abs(np.asarray(values))
    return np.asarray(20 * np.log10(np.maximum(mag, np.finfo(float).tiny)), dtype=np.float64)


@dataclass(frozen=True)
class MainFrequencies:
    """Main frequencies of a track [Hz] (NaN where not found)."""

    low_resonance: float
    antiresonance_midspan: float
    antiresonance_above_sleeper: float
    high_resonance: float
    pinned_pinned: float

    def as_array(self) -> FloatArray:
        """Values in :data:`FEATURES` order, shape (5,) [Hz]."""
        return np.array([getattr(self, name) for name in FEATURES], dtype=np.float64)


#: A mid-span peak with an above-sleeper peak within this relative distance is a mode of the
#: supports, not the pinned-pinned one [-] (both peaks of a sleeper mode lie within 0.3 %).
SUPPORT_MODE_TOLERANCE = 0.005
#: With the simply supported span's frequency f_ss given, the pinned-pinned peak is sought
#: within f_ss / PINNED_WINDOW ... f_ss * PINNED_WINDOW.
PINNED_WINDOW = 1.25


def main_frequencies(
    frequency: ArrayLike,
    midspan: ArrayLike,
    above_sleeper: ArrayLike,
    prominence_db: float = LIGHT_PROMINENCE_DB,
    span_frequency: float | None = None,
) -> MainFrequencies:
    """Main frequencies from light-damping point receptances (model.md §9).

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Ascending frequencies [Hz]; fine enough to resolve the peaks (1 Hz is).
    midspan, above_sleeper : array_like, shape (n_freq,)
        Point receptance at mid-span and above a sleeper [m/N] (complex or magnitude).
    prominence_db : float
        Smallest prominence of an extremum [dB].
    span_frequency : float, optional
        The simply supported span's frequency [Hz] (:func:`simply_supported_frequency` of
        the rail over one bay): the pinned-pinned peak is sought within a factor
        :data:`PINNED_WINDOW` of it (a flexible sleeper's modes can be more prominent).

    Returns
    -------
    MainFrequencies
    """
    f = np.asarray(frequency, dtype=np.float64)
    mid = _level_db(midspan)
    above = _level_db(above_sleeper)
    nan = float("nan")
    fp, lp, pp = _extrema(f, mid, prominence_db, "max")
    if fp.size < 2:
        return MainFrequencies(nan, nan, nan, nan, nan)
    # The two resonances are the two highest mid-span peaks; the pinned-pinned one lies above
    # both and is the most prominent peak there.
    order = np.argsort(lp)[::-1]
    low, high = sorted(fp[order[:2]])
    candidate = fp > high
    if span_frequency is not None and np.isfinite(span_frequency):
        near = (fp > span_frequency / PINNED_WINDOW) & (fp < span_frequency * PINNED_WINDOW)
        if (candidate & near).any():
            candidate &= near
    fa, _, _ = _extrema(f, above, prominence_db, "max")
    support_mode = np.array(
        [fa.size > 0 and np.min(np.abs(fa - x)) <= SUPPORT_MODE_TOLERANCE * x for x in fp],
        dtype=bool,
    )
    if (candidate & ~support_mode).any():
        candidate &= ~support_mode
    pinned = float(fp[candidate][np.argmax(pp[candidate])]) if candidate.any() else nan

    def deepest(level: FloatArray) -> float:
        fd, ld, _ = _extrema(f, level, prominence_db, "min")
        inside = (fd > low) & (fd < high)
        return float(fd[inside][np.argmin(ld[inside])]) if inside.any() else nan

    return MainFrequencies(float(low), deepest(mid), deepest(above), float(high), pinned)


def damped_extrema(
    frequency: ArrayLike,
    values: ArrayLike,
    light: MainFrequencies,
    position: str,
    prominence_db: float = DAMPED_PROMINENCE_DB,
    window: float = DAMPED_WINDOW,
) -> FloatArray:
    """Extrema of a damped receptance curve next to the light-damping main frequencies.

    For each of :data:`DAMPED_FEATURES` the nearest peak (resonances, and pinned-pinned at
    mid-span) or dip (anti-resonance, and pinned-pinned above a sleeper) within
    ``window * f_light`` of the light-damping value; NaN where the damping removed it.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
    values : array_like, shape (n_freq,)
        Damped point receptance [m/N].
    light : MainFrequencies
        Light-damping values of the same track.
    position : {"midspan", "above_sleeper"}
        Which curve this is (selects its anti-resonance and the pinned-pinned extremum).

    Returns
    -------
    ndarray of float, shape (4,) [Hz], in :data:`DAMPED_FEATURES` order
    """
    f = np.asarray(frequency, dtype=np.float64)
    level = _level_db(values)
    peaks, _, _ = _extrema(f, level, prominence_db, "max")
    dips, _, _ = _extrema(f, level, prominence_db, "min")
    anti = (
        light.antiresonance_midspan if position == "midspan" else light.antiresonance_above_sleeper
    )
    pinned_kind = peaks if position == "midspan" else dips
    targets = (
        (light.low_resonance, peaks),
        (anti, dips),
        (light.high_resonance, peaks),
        (light.pinned_pinned, pinned_kind),
    )
    out = np.full(len(targets), np.nan)
    for j, (target, candidates) in enumerate(targets):
        if not np.isfinite(target) or candidates.size == 0:
            continue
        near = np.abs(candidates - target) <= window * target
        if near.any():
            c = candidates[near]
            out[j] = c[np.argmin(np.abs(c - target))]
    return out


def point_support_floquet(
    rail: RailProperties,
    omega: ArrayLike,
    support_stiffness: ArrayLike,
    sleeper_bay: float,
) -> NDArray[np.complex128]:
    """Floquet propagation constants ``mu`` of a rail on point supports (periodic.md).

    Roots of ``1 + k_t sum_j A_j i sin(k_j L) / (cos(k_j L) - cosh mu) = 0`` written as the
    quadratic ``c^2 - (a1 + a2 + k s1 + k s2) c + a1 a2 + k (s1 a2 + s2 a1) = 0`` in
    ``c = cosh mu`` (``a_j = cos k_j L``, ``s_j = i A_j sin k_j L``); ``mu = arccosh c`` with
    ``Re mu >= 0`` (the wave ``exp(-mu n)`` per bay decays towards +x).

    Parameters
    ----------
    rail : RailProperties
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s].
    support_stiffness : array_like, shape (n_freq,)
        Dynamic stiffness of one support ``k_t`` [N/m].
    sleeper_bay : float
        Support spacing L [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, 2)
        Both propagation constants per bay [-], least attenuated first.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    k = np.broadcast_to(np.asarray(support_stiffness, dtype=np.complex128), w.shape)
    c1, c2, beta1, beta2 = green_coefficients(rail, w)
    length = sleeper_bay
    k1 = -1j * beta1
    a1, a2 = np.cos(k1 * length), np.cos(beta2 * length)
    s1, s2 = 1j * c1 * np.sin(k1 * length), 1j * c2 * np.sin(beta2 * length)
    # Eq. (periodic.md, point supports), cleared of denominators
    b = -(a1 + a2 + k * (s1 + s2))
    c = a1 * a2 + k * (s1 * a2 + s2 * a1)
    disc = np.sqrt(b * b - 4 * c)
    roots = np.stack([(-b + disc) / 2, (-b - disc) / 2], axis=-1)
    mu = np.arccosh(roots.astype(np.complex128))
    mu = np.where(mu.real < 0, -mu, mu)
    order = np.argsort(mu.real, axis=-1)
    return np.asarray(np.take_along_axis(mu, order, axis=-1), dtype=np.complex128)


def propagating(mu: ArrayLike, tolerance: float = 1e-6) -> NDArray[np.bool_]:
    """Pass-band flag of undamped Floquet constants: some ``|Re mu| <= tolerance``.

    Parameters
    ----------
    mu : array_like, shape (n_freq, n_wave)

    Returns
    -------
    ndarray of bool, shape (n_freq,)
    """
    m = np.asarray(mu, dtype=np.complex128)
    return np.asarray(np.any(np.abs(m.real) <= tolerance, axis=-1))


def regime_from_field(
    field: ArrayLike, x: ArrayLike, sleeper_bay: float, threshold: float = 0.05
) -> NDArray[np.bool_]:
    """Propagative flag from a lightly damped ``w(x)`` along the rail (model.md §10).

    Independent of the Floquet analysis: in a pass band the wave travels on with little loss
    (light damping), in a stop band it dies out within a few bays however light the damping.
    The attenuation per bay is the slope of ``ln|w|`` fitted over the part of the field within
    120 dB of its maximum; the flag is ``True`` where it is below ``threshold`` [Np per bay].

    Parameters
    ----------
    field : array_like, shape (n_freq, n_x)
        Complex ``w(x)`` of a track with (almost) no damping, on ``x`` [m] ascending from
        the force outwards, several bays long.
    x : array_like, shape (n_x,)
    sleeper_bay : float
        [m]
    threshold : float
        [Np per bay].

    Returns
    -------
    ndarray of bool, shape (n_freq,)
    """
    w = np.abs(np.asarray(field, dtype=np.complex128))
    xs = np.asarray(x, dtype=np.float64)
    out = np.empty(w.shape[0], dtype=bool)
    for i, row in enumerate(w):
        level = np.log(np.maximum(row, np.finfo(float).tiny))
        keep = level > level.max() - 120 / 8.686
        slope = np.polyfit(xs[keep], level[keep], 1)[0] if keep.sum() > 2 else -np.inf
        out[i] = -slope * sleeper_bay < threshold
    return out


def regime_intervals(frequency: ArrayLike, flag: ArrayLike) -> list[tuple[float, float, bool]]:
    """Contiguous frequency ranges of equal regime.

    Returns
    -------
    list of (start [Hz], end [Hz], propagative)
    """
    f = np.asarray(frequency, dtype=np.float64)
    flags = np.asarray(flag, dtype=bool)
    if f.size == 0:
        return []
    edges = np.flatnonzero(np.diff(flags.astype(np.int8))) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [f.size]])
    out = []
    for s, e in zip(starts, ends, strict=True):
        lo = f[s] if s == 0 else 0.5 * (f[s - 1] + f[s])
        hi = f[e - 1] if e == f.size else 0.5 * (f[e - 1] + f[e])
        out.append((float(lo), float(hi), bool(flags[s])))
    return out
