"""Track decay rate from a rail displacement field (spec/model.md §7, standards.md).

Layer 1: numbers in, numbers out. The reference study defines, per one-third-octave band
with edges ``omega_l, omega_u``, on a partition ``x_i = x_0 + i dx`` starting at the force::

    TDR(x_0, band) = 4.343 / ( sum_{i=0}^{S-1} (<w^2(x_i)> / <w^2(x_0)>) dx )    [dB/m]
    <w^2(x)>       = 1 / (2 delta_omega) * integral_{omega_l}^{omega_u} |w(x, omega)|^2 d omega

with the integral done by the trapezoid rule over ``N_f`` sub-intervals.

One side of the force
---------------------
The partition runs to one side of the force only, as the paper writes it. That is the right
reading: for a single decaying wave ``|w|^2 = exp(-2 beta x)`` the one-sided sum tends to
``1 / (2 beta)`` and the TDR to ``8.686 beta`` dB/m, the decay rate of the wave; a sum over both
sides would halve it. Both force positions of the study (mid-span, above a sleeper) are
symmetry points of the track, so the two sides give the same sum. EN 15461 also sums one side.

Weights
-------
``weights="paper"`` (default) uses ``dx`` for every point, the paper's left Riemann sum: for a
single wave it gives ``8.686 beta / (1 + beta dx + ...)``, i.e. low by ``beta dx`` (about 1 %
for 5 dB/m at dx = 0.544/32 m). ``weights="trapezoid"`` halves the weight of ``x_0`` (EN 15461's
``dx_0 = x_1 / 2``) and removes that bias to second order.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: 10 log10(e): converts a decay of ``|w|^2`` in nepers to dB (model.md §7).
DB_PER_NEPER_POWER = 10.0 * np.log10(np.e)  # 4.343
#: 20 log10(e): decay of a wave exp(-beta x) is 8.686 beta dB/m (standards.md).
DB_PER_NEPER = 20.0 * np.log10(np.e)  # 8.686

Weights = Literal["paper", "trapezoid"]


def partition(force_position: float, step: float, n_points: int) -> FloatArray:
    """The partition ``x_i = x_0 + i dx``, ``i = 0 … n_points - 1`` (model.md §7).

    Parameters
    ----------
    force_position : float
        ``x_0`` [m].
    step : float
        ``dx`` [m], > 0.
    n_points : int
        ``S``, the number of points summed, >= 2.

    Returns
    -------
    ndarray of float, shape (n_points,) [m]
    """
    if not step > 0:
        raise ValueError(f"step must be > 0 m, got {step!r}")
    if int(n_points) < 2:
        raise ValueError(f"n_points must be >= 2, got {n_points!r}")
    return np.asarray(force_position + step * np.arange(int(n_points)), dtype=np.float64)


def band_nodes(lower: ArrayLike, upper: ArrayLike, intervals: int) -> FloatArray:
    """Trapezoid-rule nodes of every band: ``intervals + 1`` equally spaced frequencies from
    the lower to the upper edge, both included.

    Parameters
    ----------
    lower, upper : array_like, shape (n_band,)
        Band edges [Hz].
    intervals : int
        ``N_f``, sub-intervals per band, >= 1.

    Returns
    -------
    ndarray of float, shape (n_band, intervals + 1) [Hz]
    """
    lo = np.atleast_1d(np.asarray(lower, dtype=np.float64))
    hi = np.atleast_1d(np.asarray(upper, dtype=np.float64))
    if int(intervals) < 1:
        raise ValueError(f"intervals (points per band) must be >= 1, got {intervals!r}")
    if lo.shape != hi.shape or np.any(hi <= lo):
        raise ValueError("band edges must have the same shape with upper > lower")
    t = np.linspace(0.0, 1.0, int(intervals) + 1)
    return np.asarray(lo[:, None] + (hi - lo)[:, None] * t[None, :], dtype=np.float64)


def unique_nodes(nodes: ArrayLike) -> tuple[FloatArray, NDArray[np.intp]]:
    """Distinct frequencies of a node table, so shared band edges are solved once.

    Returns
    -------
    frequency : ndarray of float, shape (n_unique,) [Hz], ascending
    index : ndarray of int, shape of ``nodes``; ``frequency[index] == nodes`` (to 1e-6 Hz)
    """
    table = np.asarray(nodes, dtype=np.float64)
    key = np.round(table * 1e6).astype(np.int64)
    uniq, inverse = np.unique(key, return_inverse=True)
    first = np.zeros(uniq.size, dtype=np.intp)
    first[inverse.ravel()] = np.arange(table.size)
    return table.ravel()[first], inverse.reshape(table.shape)


def band_mean_square(
    frequency: ArrayLike, field: ArrayLike, lower: ArrayLike, upper: ArrayLike
) -> FloatArray:
    """Band average ``<w^2(x)>`` of a field by the trapezoid rule (model.md §7).

    ``<w^2> = 1/(2 delta_omega) * integral |w|^2 d omega`` over the nodes of ``frequency``
    that lie in ``[lower, upper]`` (edges included, 1e-9 relative slack). The ``1 / 2``
    and the band width cancel in the TDR; they are kept so the value is a mean square.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Frequencies of the field [Hz], ascending.
    field : array_like, shape (n_freq, n_x)
        Complex displacement ``w`` [m or m/N].
    lower, upper : array_like, shape (n_band,)
        Band edges [Hz].

    Returns
    -------
    ndarray of float, shape (n_band, n_x) [same unit as ``|w|^2``]
    """
    f = np.asarray(frequency, dtype=np.float64)
    w = np.asarray(field)
    if w.ndim != 2 or w.shape[0] != f.size:
        raise ValueError(f"field must have shape (n_freq, n_x) with n_freq = {f.size}")
    if np.any(np.diff(f) <= 0):
        raise ValueError("frequency must be strictly ascending")
    lo = np.atleast_1d(np.asarray(lower, dtype=np.float64))
    hi = np.atleast_1d(np.asarray(upper, dtype=np.float64))
    power = w.real**2 + w.imag**2 if np.iscomplexobj(w) else np.asarray(w, np.float64) ** 2
    # nodes in [lower, upper] (1e-9 relative slack): indices first .. last
    first = np.searchsorted(f, lo * (1 - 1e-9), side="left")
    last = np.searchsorted(f, hi * (1 + 1e-9), side="right") - 1
    few = last - first < 1
    if few.any():
        b = int(np.argmax(few))
        raise ValueError(
            f"band {lo[b]:g}-{hi[b]:g} Hz holds fewer than 2 frequencies of the field; "
            "refine the frequency grid"
        )
    omega = 2 * np.pi * f
    # trapezoid rule: the pieces between neighbouring nodes, summed band by band (pieces
    # first .. last - 1; the odd sums of reduceat, between bands, are not used)
    pieces = np.zeros_like(power)
    pieces[:-1] = 0.5 * np.diff(omega)[:, None] * (power[1:] + power[:-1])
    bounds = np.stack([first, last], axis=1).ravel()
    integral = np.add.reduceat(pieces, bounds, axis=0)[::2]
    width = omega[last] - omega[first]
    return np.asarray(integral / (2 * width[:, None]), dtype=np.float64)


def decay_rate_from_levels(
    levels: ArrayLike, step: float, weights: Weights = "paper"
) -> FloatArray:
    """TDR from band-averaged squared displacements on a partition (model.md §7).

    Parameters
    ----------
    levels : array_like, shape (n_band, n_x)
        ``<w^2(x_i)>``, ``x_i = x_0 + i step``; column 0 is the force point.
    step : float
        ``dx`` [m].
    weights : {"paper", "trapezoid"}
        ``dx`` for every point (the paper), or ``dx / 2`` for ``x_0`` (EN 15461).

    Returns
    -------
    ndarray of float, shape (n_band,) [dB/m]
    """
    p = np.asarray(levels, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] < 2:
        raise ValueError("levels must have shape (n_band, n_x) with n_x >= 2")
    if weights not in ("paper", "trapezoid"):
        raise ValueError(f"weights must be 'paper' or 'trapezoid', got {weights!r}")
    weight = np.full(p.shape[1], float(step))
    if weights == "trapezoid":
        weight[0] *= 0.5
    ratio = p / p[:, :1]
    # Eq. (model.md §7): TDR = 4.343 / sum_i (<w^2(x_i)> / <w^2(x_0)>) dx
    return np.asarray(DB_PER_NEPER_POWER / (ratio @ weight), dtype=np.float64)


def decay_rate(
    frequency: ArrayLike,
    field: ArrayLike,
    step: float,
    lower: ArrayLike,
    upper: ArrayLike,
    weights: Weights = "paper",
) -> FloatArray:
    """Track decay rate per band of any rail field on a partition (model.md §7).

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Frequencies [Hz], ascending; each band uses the nodes within its edges (build them
        with :func:`band_nodes` for ``N_f`` sub-intervals per band).
    field : array_like, shape (n_freq, n_x)
        ``w(x_i)`` on the partition ``x_i = x_0 + i step``; column 0 at the force.
        Any scale (receptance, displacement): only ratios matter.
    step : float
        Partition step ``dx`` [m].
    lower, upper : array_like, shape (n_band,)
        Band edges [Hz].
    weights : {"paper", "trapezoid"}
        See :func:`decay_rate_from_levels`.

    Returns
    -------
    ndarray of float, shape (n_band,) [dB/m]
    """
    return decay_rate_from_levels(band_mean_square(frequency, field, lower, upper), step, weights)


def floor_decay_rate(extent: float) -> float:
    """Smallest TDR a partition of length ``extent`` can show, ``4.343 / extent`` [dB/m]
    (EN 15461's ``DR_min``): a field that does not decay at all gives this value."""
    return float(DB_PER_NEPER_POWER / extent)


def wave_decay_rate(attenuation: ArrayLike) -> FloatArray:
    """Decay of a single wave ``exp(-beta x)`` (``beta = |Im k|`` [1/m]): ``8.686 beta`` [dB/m].

    Returns
    -------
    ndarray of float, shape of ``attenuation``
    """
    return np.asarray(DB_PER_NEPER * np.abs(np.asarray(attenuation, dtype=np.float64)))


def geometric_sum(log_ratio: ArrayLike, n_terms: int) -> NDArray[np.complex128]:
    """``sum_{m=0}^{N-1} q^m = (q^N - 1) / (q - 1)`` from ``log q``, without cancellation as
    ``q -> 1`` (``expm1``); ``N`` where ``q = 1``.

    Parameters
    ----------
    log_ratio : array_like of float or complex
        ``ln q`` with ``Re ln q <= 0`` (a decaying or undamped ratio); real is cheaper.
    n_terms : int
        ``N >= 1``.

    Returns
    -------
    ndarray of complex, shape of ``log_ratio``
    """
    z = np.asarray(log_ratio)
    z = z.astype(np.float64) if np.isrealobj(z) else z.astype(np.complex128)
    n = int(n_terms)
    one = z == 0
    safe = np.where(one, 1.0, z)
    return np.asarray(np.where(one, n, _expm1(n * safe) / _expm1(safe)), np.complex128)


def _expm1(z: NDArray[np.float64] | NDArray[np.complex128]) -> NDArray[Any]:
    """``exp(z) - 1`` without cancellation as ``z -> 0``; a complex ``z`` from real ufuncs,
    ``expm1(x) cos y - 2 sin^2(y / 2) + i e^x sin y`` (numpy's own formula, whole arrays
    at a time: several times faster than its complex ``expm1``)."""
    if not np.iscomplexobj(z):
        return np.expm1(z)
    x, y = z.real, z.imag
    out = np.empty_like(z)
    em = np.expm1(x)
    half = np.sin(0.5 * y)
    out.real = em * np.cos(y) - 2 * half * half
    out.imag = (em + 1) * np.sin(y)
    return out


def floquet_partition_power(
    amplitudes: ArrayLike, multipliers: ArrayLike, n_periods: int
) -> FloatArray:
    """``sum_i |w(x_i)|^2`` over a partition of ``n_periods`` whole periods of Floquet waves.

    On the infinite periodic track the field ahead of the force is a sum of the two Floquet
    waves that decay away from it (periodic.md): ``w(x_j + n P) = sum_k A_jk lambda_k^n``
    (:func:`trackdecay.periodic.partition_amplitudes`). The sum over ``n < N`` and the
    points ``j`` of one period is, with ``H_kl = sum_j A_jk conj(A_jl)``::

        sum |w|^2 = sum_kl H_kl G(lambda_k conj(lambda_l)),  G(q) = (1 - q^N) / (1 - q)

    Parameters
    ----------
    amplitudes : array_like, shape (n_freq, n_per, 2)
        ``A_jk`` of the points of one period.
    multipliers : array_like, shape (n_freq, 2)
        Floquet multipliers ``lambda = exp(-mu)`` of the two waves, ``|lambda| <= 1``.
    n_periods : int
        Number of periods ``N`` the partition spans.

    Returns
    -------
    ndarray of float, shape (n_freq,)
    """
    a = np.asarray(amplitudes, dtype=np.complex128)
    lam = np.asarray(multipliers, dtype=np.complex128)
    if a.ndim != 3 or a.shape[2] != 2 or lam.shape != (a.shape[0], 2):
        raise ValueError("amplitudes must be (n_freq, n_per, 2) and multipliers (n_freq, 2)")
    # ln(lambda) from ln|lambda| and the angle (a real logarithm: far cheaper than the complex
    # one, and the same value to rounding)
    modulus = np.abs(lam)
    log_modulus = np.log(modulus, out=modulus)
    angle = np.angle(lam)
    h00, h11, h01 = _gram(a)
    g = [
        geometric_sum(2 * log_modulus[:, 0], n_periods).real,
        geometric_sum(2 * log_modulus[:, 1], n_periods).real,
        geometric_sum(
            (log_modulus[:, 0] + log_modulus[:, 1]) + 1j * (angle[:, 0] - angle[:, 1]), n_periods
        ),
    ]
    total = h00 * g[0].real + h11 * g[1].real + 2 * np.real(h01 * g[2])
    return np.asarray(total, dtype=np.float64)


def _gram(a: NDArray[np.complex128]) -> tuple[FloatArray, FloatArray, NDArray[np.complex128]]:
    """``H_kl = sum_j a_jk conj(a_jl)`` of ``a`` (n_freq, n_per, 2): ``H_00``, ``H_11`` and
    ``H_01``, each shape (n_freq,), by real dot products on views (no temporary of ``a``'s
    size: a fresh one would cost its page faults on every call)."""
    x, y = np.moveaxis(a[:, :, 0], 0, -1), np.moveaxis(a[:, :, 1], 0, -1)  # (n_per, n_freq)
    xr, xi, yr, yi = x.real, x.imag, y.real, y.imag
    h01 = np.empty(a.shape[0], dtype=np.complex128)
    h01.imag = np.einsum("jf,jf->f", xi, yr) - np.einsum("jf,jf->f", xr, yi)
    frequency_last = np.moveaxis(a, 0, -1)  # (n_per, 2, n_freq)
    if frequency_last.flags.c_contiguous:
        # (as partition_amplitudes returns them) real and imaginary parts side by side:
        # Re(u conj(v)) = ur vr + ui vi in one contiguous dot product per frequency
        pairs = frequency_last.view(np.float64)  # (n_per, 2, 2 n_freq)
        u, v = pairs[:, 0], pairs[:, 1]
        d00, d11, d01 = (np.einsum("jf,jf->f", *p) for p in ((u, u), (v, v), (u, v)))
        h00, h11, h01.real = d00[0::2] + d00[1::2], d11[0::2] + d11[1::2], d01[0::2] + d01[1::2]
    else:
        h00 = np.einsum("jf,jf->f", xr, xr) + np.einsum("jf,jf->f", xi, xi)
        h11 = np.einsum("jf,jf->f", yr, yr) + np.einsum("jf,jf->f", yi, yi)
        h01.real = np.einsum("jf,jf->f", xr, yr) + np.einsum("jf,jf->f", xi, yi)
    return h00, h11, h01


def partition_power_from_periods(
    periods: ArrayLike, multipliers: ArrayLike, n_periods: int, tolerance: float = 1e-6
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """``sum_n |w(x_j + n P)|^2`` over ``n = 0 … n_periods - 1`` from three periods of field.

    On the infinite periodic track the field on the loaded side of the force is a sum of the
    two Floquet waves that decay away from it (periodic.md): for every ``x`` at or beyond the
    force, ``w(x + n P) = a(x) lambda1^n + b(x) lambda2^n``. From the first two periods,
    ``b = (w_1 - lambda1 w_0) / (lambda2 - lambda1)``, ``a = w_0 - b``, and the partition sum
    is a geometric series in closed form::

        sum_n |w|^2 = |a|^2 G(|l1|^2) + |b|^2 G(|l2|^2) + 2 Re(a conj(b) G(l1 conj(l2)))
        G(q) = (1 - q^N) / (1 - q)

    The third period checks the decomposition; frequencies where it fails (nearly equal
    multipliers) are flagged so the caller can sum the field directly.

    Parameters
    ----------
    periods : array_like, shape (n_freq, 3, n_per)
        ``w`` at ``x_j + m P``, ``m = 0, 1, 2``, ``j = 0 .. n_per - 1``.
    multipliers : array_like, shape (n_freq, 2)
        Floquet multipliers ``lambda = exp(-mu)`` of the two waves decaying away from the force.
    n_periods : int
        Number of periods ``N`` the partition spans.
    tolerance : float
        Largest accepted relative misfit of the third period.

    Returns
    -------
    power : ndarray of float, shape (n_freq, n_per)
    ok : ndarray of bool, shape (n_freq,)
    """
    w = np.asarray(periods, dtype=np.complex128)
    lam = np.asarray(multipliers, dtype=np.complex128)
    if w.ndim != 3 or w.shape[1] != 3 or lam.shape != (w.shape[0], 2):
        raise ValueError("periods must be (n_freq, 3, n_per) and multipliers (n_freq, 2)")
    n = int(n_periods)
    l1, l2 = lam[:, :1], lam[:, 1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        b = (w[:, 1] - l1 * w[:, 0]) / (l2 - l1)
        a = w[:, 0] - b
        predicted = a * l1**2 + b * l2**2
        scale = np.max(np.abs(w[:, 2]), axis=1) + np.finfo(float).tiny
        misfit = np.max(np.abs(predicted - w[:, 2]), axis=1) / scale

        def series(q: NDArray[np.complex128]) -> NDArray[np.complex128]:
            near = np.abs(1 - q) < 1e-12
            safe = np.where(near, 0.5, q)
            return np.where(near, n + 0j, (1 - safe**n) / (1 - safe))

        power = (
            np.abs(a) ** 2 * series(np.abs(l1) ** 2 + 0j).real
            + np.abs(b) ** 2 * series(np.abs(l2) ** 2 + 0j).real
            + 2 * np.real(a * np.conj(b) * series(l1 * np.conj(l2)))
        )
    ok = np.isfinite(misfit) & (misfit <= tolerance) & np.all(np.isfinite(power), axis=1)
    return np.asarray(np.where(ok[:, None], power, np.nan), dtype=np.float64), np.asarray(ok)


def decay_rate_from_power(
    frequency: ArrayLike,
    total_power: ArrayLike,
    force_power: ArrayLike,
    step: float,
    lower: ArrayLike,
    upper: ArrayLike,
    weights: Weights = "paper",
) -> FloatArray:
    """TDR from per-frequency partition sums (model.md §7, rearranged).

    ``sum_i <w^2(x_i)> / <w^2(x_0)> = <sum_i |w(x_i)|^2> / <|w(x_0)|^2>``: the band average is
    linear, so the partition may be summed first.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
    total_power : array_like, shape (n_freq,)
        ``sum_i |w(x_i)|^2`` over the whole partition.
    force_power : array_like, shape (n_freq,)
        ``|w(x_0)|^2``.
    step, lower, upper, weights
        As for :func:`decay_rate`.

    Returns
    -------
    ndarray of float, shape (n_band,) [dB/m]
    """
    total = np.asarray(total_power, dtype=np.float64)
    first = np.asarray(force_power, dtype=np.float64)
    if weights == "trapezoid":
        total = total - 0.5 * first
    elif weights != "paper":
        raise ValueError(f"weights must be 'paper' or 'trapezoid', got {weights!r}")
    levels = band_mean_square(frequency, np.sqrt(np.stack([first, total], axis=1)), lower, upper)
    # Eq. (model.md §7): TDR = 4.343 / (dx * <sum_i w_i^2> / <w_0^2>)
    return np.asarray(DB_PER_NEPER_POWER * levels[:, 0] / (step * levels[:, 1]), dtype=np.float64)
