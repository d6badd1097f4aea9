"""Track decay rate from transfer functions per EN 15461:2008+A1:2010 (spec/standards.md).

Layer 1: numbers in, numbers out. The measurement: a transfer function ``A(x_n)``
(mobility, receptance or accelerance: only ratios at one frequency matter, so the three give
the same decay rate) from a force at ``x_n`` to the response transducer at ``x_0`` (or, by
reciprocity, from a force at ``x_0`` to ``x_n``), at 29 positions ``x_n`` from ``x_0``; its
one-third-octave band levels; and per band::

    DR = 4.343 / sum_n ( |A(x_n)|^2 / |A(x_0)|^2 ) dx_n          [dB/m]     (EN 15461 Eq. (1))

``4.343 = 10 lg(e)``; the exact value is used here (the standard prints it rounded).

Axis order: frequency (or band) first, position second, as everywhere in the package.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.bands import Bands, band_of

#: ``10 lg(e)`` [dB per neper of power]; EN 15461 writes 4.343.
DB_PER_NEPER = 10.0 / math.log(10.0)

#: EN 15461 measurement positions, in sleeper bays from the response point ``x_0``.
POSITIONS_IN_BAYS: tuple[float, ...] = (
    0,
    0.25,
    0.5,
    0.75,
    1,
    1.25,
    1.5,
    1.75,
    2,
    2.25,
    2.5,
    3,
    3.5,
    4,
    5,
    6,
    7,
    8,
    10,
    12,
    16,
    20,
    24,
    30,
    36,
    42,
    48,
    54,
    66,
)

#: Bay [m] used for a rail without periodic supports (EN 15461).
UNSUPPORTED_BAY = 0.6

#: Least drop [dB] of the band level from ``x_0`` to the farthest point (EN 15461).
FAR_FIELD_DROP = 10.0

#: A band is suitable only when its decay rate is at least this multiple of ``DR_min``.
FLOOR_FACTOR = 2.0


def position_grid(sleeper_bay: float = UNSUPPORTED_BAY) -> NDArray[np.float64]:
    """The 29 EN 15461 positions [m] from the response point for a bay ``sleeper_bay`` [m].

    Returns
    -------
    ndarray of float, shape (29,)
    """
    bay = float(sleeper_bay)
    if not math.isfinite(bay) or bay <= 0:
        raise ValueError(f"sleeper_bay must be a finite length > 0 m, got {sleeper_bay!r}")
    return np.asarray(POSITIONS_IN_BAYS, dtype=np.float64) * bay


def check_positions(positions: ArrayLike) -> NDArray[np.float64]:
    """Validated positions [m]: 1-D, finite, starting at 0, strictly increasing, >= 2 points.

    Returns
    -------
    ndarray of float, shape (n_pos,)
    """
    x = np.asarray(positions, dtype=np.float64)
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"positions must be a 1-D array of at least 2 points, got {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("positions must be finite")
    if x[0] != 0:
        raise ValueError(f"positions must start at 0 m (the response point), got {x[0]:g} m")
    if np.any(np.diff(x) <= 0):
        raise ValueError("positions must be strictly increasing")
    return x


def position_weights(positions: ArrayLike) -> NDArray[np.float64]:
    """The intervals ``dx_n`` [m] of EN 15461 Eq. (1).

    ``dx_n`` runs from half way to the previous point to half way to the next:
    ``dx_0 = x_1 / 2``, ``dx_n = (x_{n+1} - x_{n-1}) / 2``, and the last interval is symmetric
    about the last point, ``dx_last = x_last - x_prev``.

    Parameters
    ----------
    positions : array_like, shape (n_pos,)
        Distances from the response point [m], from 0, increasing.

    Returns
    -------
    ndarray of float, shape (n_pos,)
    """
    x = check_positions(positions)
    dx = np.empty_like(x)
    dx[0] = 0.5 * (x[1] - x[0])
    dx[1:-1] = 0.5 * (x[2:] - x[:-2])
    dx[-1] = x[-1] - x[-2]
    return dx


def decay_rate_floor(positions: ArrayLike) -> float:
    """``DR_min = 4.343 / x_max`` [dB/m], the least decay rate the grid can resolve."""
    x = check_positions(positions)
    return DB_PER_NEPER / float(x[-1])


def line_weights(frequency: ArrayLike, bands: Bands) -> NDArray[np.float64]:
    """Frequency width [Hz] each line stands for in the band integral of its band.

    A line's width runs half way to its neighbours in the same band (the first and last line
    of a band: as far out as in); a band's mean square is then the integral of the lines'
    power over the band divided by its width. On equally spaced lines (an FFT analyser) every
    line of a band has the same width, the plain mean; on a non-uniform axis (zoom ranges
    joined, lines thinned) each line counts for the band width it covers.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Increasing line frequencies [Hz].
    bands : Bands

    Returns
    -------
    ndarray of float, shape (n_freq,)
        0 for a line outside every band; 1 for a band's only line.
    """
    f = np.asarray(frequency, dtype=np.float64)
    index = band_of(f, bands)
    weights = np.zeros(f.size)
    for b in range(len(bands)):
        inside = np.flatnonzero(index == b)
        if inside.size == 1:
            weights[inside] = 1.0
        elif inside.size > 1:
            step = np.diff(f[inside])
            w = np.empty(inside.size)
            w[0], w[-1] = step[0], step[-1]
            w[1:-1] = 0.5 * (step[:-1] + step[1:])
            weights[inside] = w
    return weights


def band_mean_square(
    frequency: ArrayLike, transfer: ArrayLike, bands: Bands
) -> NDArray[np.float64]:
    """Band level: energy mean ``<|A|^2>`` of the lines inside each band.

    The lines with ``lower <= frequency < upper`` are averaged, each weighted by the band
    width it covers (:func:`line_weights`): equal weights on uniform narrow-band lines, as
    from an FFT analyser.

    Parameters
    ----------
    frequency : array_like, shape (n_freq,)
        Increasing line frequencies [Hz].
    transfer : array_like, shape (n_freq, n_pos)
        Complex (or real) transfer function at each line and position [any unit].
    bands : Bands
        ``n_band`` one-third-octave bands.

    Returns
    -------
    ndarray of float, shape (n_band, n_pos)
        ``<|A|^2>`` in the unit of ``A`` squared; NaN for a band holding no line.
    """
    f = np.asarray(frequency, dtype=np.float64)
    a = np.asarray(transfer)
    if a.ndim == 1:
        a = a[:, None]
    if f.ndim != 1 or a.ndim != 2 or a.shape[0] != f.size:
        raise ValueError(
            f"transfer must have shape (n_freq, n_pos) with n_freq = {f.size}, got {a.shape}"
        )
    power = np.abs(a) ** 2
    index = band_of(f, bands)
    weights = line_weights(f, bands)
    out = np.full((len(bands), a.shape[1]), np.nan)
    for b in range(len(bands)):
        inside = index == b
        if inside.any():
            w = weights[inside]
            out[b] = (w @ power[inside]) / np.sum(w)
    return out


def decay_rate(mean_square: ArrayLike, positions: ArrayLike) -> NDArray[np.float64]:
    """Decay rate per band, EN 15461 Eq. (1) [dB/m].

    Parameters
    ----------
    mean_square : array_like, shape (n_band, n_pos)
        Band level ``<|A(x_n)|^2>`` at each position (any unit, > 0).
    positions : array_like, shape (n_pos,)
        Distances from the response point [m], from 0, increasing.

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    ms = np.atleast_2d(np.asarray(mean_square, dtype=np.float64))
    dx = position_weights(positions)
    if ms.shape[-1] != dx.size:
        raise ValueError(
            f"mean_square must have {dx.size} positions on its last axis, got {ms.shape}"
        )
    if np.any(~(ms > 0)):
        raise ValueError("band levels must be finite and > 0")
    ratio = ms / ms[:, :1]
    # EN 15461 Eq. (1): DR = 4.343 / sum (|A(x_n)|^2 / |A(x_0)|^2) dx_n
    return np.asarray(DB_PER_NEPER / (ratio @ dx), dtype=np.float64)


def above_floor(rate: ArrayLike, positions: ArrayLike) -> NDArray[np.bool_]:
    """``DR >= 2 DR_min`` per band (below it the value is only an upper bound).

    Returns
    -------
    ndarray of bool, shape of ``rate``
    """
    return np.asarray(
        np.asarray(rate, dtype=np.float64) >= FLOOR_FACTOR * decay_rate_floor(positions)
    )


def far_field_drop(mean_square: ArrayLike) -> NDArray[np.float64]:
    """Drop [dB] of the band level from the response point to the farthest position.

    ``10 lg( <|A(x_0)|^2> / <|A(x_last)|^2> )``; EN 15461 asks for at least 10 dB.

    Parameters
    ----------
    mean_square : array_like, shape (n_band, n_pos)

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    ms = np.atleast_2d(np.asarray(mean_square, dtype=np.float64))
    return np.asarray(10.0 * np.log10(ms[:, 0] / ms[:, -1]), dtype=np.float64)


def far_field_ok(drop: ArrayLike) -> NDArray[np.bool_]:
    """``drop >= 10 dB`` per band (EN 15461 far-field check).

    Returns
    -------
    ndarray of bool, shape of ``drop``
    """
    return np.asarray(np.asarray(drop, dtype=np.float64) >= FAR_FIELD_DROP)


def single_wave_decay_rate(attenuation: ArrayLike) -> NDArray[np.float64]:
    """Decay rate [dB/m] of one wave ``exp(-i k x)`` with ``|Im k| = attenuation`` [1/m].

    ``20 lg(e) |Im k| = 8.686 |Im k|`` (spec/standards.md, single-wave decay).

    Returns
    -------
    ndarray of float, shape of ``attenuation``
    """
    return np.asarray(2.0 * DB_PER_NEPER * np.abs(np.asarray(attenuation)), dtype=np.float64)
