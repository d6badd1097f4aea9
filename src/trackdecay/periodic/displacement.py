"""Rail displacement of the periodic track anywhere: ``w(x)`` and transfer receptances
(periodic.md, point-force response).

A point in cell ``n`` is a power ``lambda^n`` of the unit waves in cell 0 (only the waves
that decay away from the force): no truncation, no reflections, a cost independent of the
distance.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import transfer
from trackdecay.periodic.exponentials import _decays
from trackdecay.periodic.point_force import PointResponse, point_response, solve_point_force
from trackdecay.periodic.solution import FloquetSolution
from trackdecay.periodic.tables import _source_positions, _WaveTables
from trackdecay.timoshenko import RailProperties

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Frequencies per block in :func:`field` (bounds the memory of the work arrays).
FIELD_BLOCK = 64


def field(response: PointResponse, distance: ArrayLike) -> ComplexArray:
    """Rail displacement per unit force at ``x = x_F + distance`` (periodic.md).

    The cell index ``n`` enters only through ``lambda^n``: the cost does not depend on the
    distance. Only the waves that decay away from the force are evaluated (the others would
    overflow far from it). The waves are summed into four free-wave amplitudes per segment,
    cell power and side first; each point then costs four exponentials.

    Parameters
    ----------
    response : PointResponse
    distance : array_like, shape (n_x,)
        Signed distance from the force [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, n_x) [m/N]
    """
    d = np.atleast_1d(np.asarray(distance, dtype=np.float64))
    solution = response.solution
    x = response.force_offset + d
    n_cell = np.floor(x / solution.period)
    eta = np.clip(x - n_cell * solution.period, 0.0, solution.period)
    ahead = d >= 0
    out = np.empty((solution.omega.size, d.size), dtype=np.complex128)
    wave = solution.wave
    if wave.rows.size:
        left_cell = int(response.left_cell[wave.rows[0]])
        out[wave.rows] = _wave_field(response, wave, n_cell, eta, ahead, left_cell)
    if solution.state_rows.size:
        rows = solution.state_rows
        key = np.round(eta * 1e12).astype(np.int64)
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        table = transfer.state_wave_displacement(solution.state, solution.positions, eta[first])[
            :, inverse.reshape(-1)
        ]  # (n_s, n_x, 4)
        lam = solution.multipliers[rows, :2]
        # right waves in cell n >= 0: lambda_R^n times cell 0; left waves in cell n <= 0:
        # lambda_R^(-n) times cell 0 (1 / lambda_L = lambda_R of the partner)
        factor = lam[:, None, :] ** np.where(ahead, n_cell, -n_cell)[None, :, None]
        coef = response.coefficients[rows]
        right = np.sum(coef[:, None, :2] * table[:, :, :2] * factor, axis=-1)
        left = np.sum(coef[:, None, 2:] * table[:, :, 2:] * factor, axis=-1)
        out[rows] = np.where(ahead[None, :], right, left)
    if response.shifted is not None:
        out[response.shifted_rows] = field(response.shifted, d)
    return out


def _segment_amplitudes(tables: _WaveTables, period: float, positions: FloatArray) -> ComplexArray:
    """Free-wave amplitudes of the unit waves per segment of cell 0: right-going at the
    segment's left end, left-going at its right end, shape (n_seg, 4 amps, 4 waves, n_w)."""
    src = _source_positions(period, positions)
    edges = np.concatenate([[0.0], positions, [period]])
    n_seg = edges.size - 1
    out = np.zeros((n_seg, 4, 4, tables.gamma.shape[-1]), dtype=np.complex128)
    for seg in range(n_seg):
        lo, hi = edges[seg], edges[seg + 1]
        # right-going at lo: the x = 0 source and the attachments at or left of lo;
        # left-going at hi: the x = P source and the attachments at or right of hi
        right = [k for k in range(src.size) if k == 0 or (k >= 2 and src[k] <= lo)]
        left = [k for k in range(src.size) if k == 1 or (k >= 2 and src[k] >= hi)]
        if seg == n_seg - 1:
            left = [1]  # an attachment at P does not exist (positions < P)
        dist = [lo - src[k] for k in right] + [src[k] - hi for k in left]
        decay = _decays(tables.gamma, np.maximum(np.asarray(dist), 0.0), tables.decays)
        for i, k in enumerate(right):
            for m in range(2):
                out[seg, m] += decay[i, m] * tables.sources[k, m]
        for i, k in enumerate(left):
            for m in range(2):
                out[seg, 2 + m] += decay[len(right) + i, m] * tables.sources[k, m]
    return out


def _wave_field(
    response: PointResponse,
    tables: _WaveTables,
    n_cell: FloatArray,
    eta: FloatArray,
    ahead: BoolArray,
    left_cell: int,
) -> ComplexArray:
    """:func:`field` at the wave-basis rows, shape (n_w, n_x)."""
    solution = response.solution
    rows = tables.rows
    positions = solution.positions
    seg, from_left, from_right = transfer.segment_of(positions, solution.period, eta)
    # right waves in cell n >= 0: lambda_R^n times cell 0; left waves in cell n, normalised at
    # the right end of cell c (0, or -1 for a force at the origin): lambda_R^(c - n)
    power = np.where(ahead, n_cell, left_cell - n_cell).astype(np.int64)
    keys = np.stack([power, seg, ahead.astype(np.int64)], axis=-1)
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    segments = _segment_amplitudes(tables, solution.period, positions)  # (n_seg, 4, 4, n)
    lam = solution.multipliers[rows, :2]
    log_lam = np.log(np.maximum(np.abs(lam), np.finfo(float).tiny)) + 1j * np.angle(lam)
    coef = response.coefficients[rows]  # (n, 4)
    n = rows.size
    out = np.empty((n, eta.size), dtype=np.complex128)
    for start in range(0, n, FIELD_BLOCK):
        b = slice(start, min(start + FIELD_BLOCK, n))
        # per key: the used waves' weights c_k lambda^power, summed into segment amplitudes
        amps = np.zeros((uniq.shape[0], 4, b.stop - b.start), dtype=np.complex128)
        for u, (pw, sg, up) in enumerate(uniq):
            waves = (0, 1) if up else (2, 3)
            for k in waves:
                weight = coef[b, k] * (np.exp(pw * log_lam[b, k % 2]) if pw else 1.0)
                amps[u] += segments[sg, :, k, b] * weight
        g = tables.gamma[:, b]  # (2, nb)
        a = amps[inverse]  # (n_x, 4, nb)
        w = a[:, 0] * np.exp(-from_left[:, None] * g[0]) + a[:, 1] * np.exp(
            -from_left[:, None] * g[1]
        )
        w += a[:, 2] * np.exp(-from_right[:, None] * g[0]) + a[:, 3] * np.exp(
            -from_right[:, None] * g[1]
        )
        out[b] = w.T
    return out


def transfer_receptance(
    solution: FloquetSolution, response_positions: ArrayLike, force_positions: ArrayLike
) -> ComplexArray:
    """Transfer receptances ``G(x_i, xi_j) = w(x_i) / F(xi_j)`` [m/N] (:mod:`trackdecay.periodic`).

    ``G(x, xi) = -sum_j w_Rj(max) w_Lj(min) / N_j``: symmetric, one evaluation of the unit
    waves per point and no solve.

    Parameters
    ----------
    response_positions : array_like, shape (n_x,)
    force_positions : array_like, shape (n_xi,)
        On the axis of the solution's positions [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, n_x, n_xi)
    """
    xr = np.atleast_1d(np.asarray(response_positions, dtype=np.float64))
    xf = np.atleast_1d(np.asarray(force_positions, dtype=np.float64))
    out = np.empty((solution.omega.size, xr.size, xf.size), dtype=np.complex128)
    for j, x_force in enumerate(xf):
        out[:, :, j] = field(point_response(solution, float(x_force)), xr - x_force)
    return out


def solve(
    rail: RailProperties,
    omega: ArrayLike,
    positions: ArrayLike,
    stiffness: ArrayLike,
    period: float,
    force_position: float,
    response_positions: ArrayLike,
) -> ComplexArray:
    """Rail displacement per unit force on the infinite periodic track.

    Same arguments as :func:`trackdecay.truncated.solve` plus the ``period``; ``positions``
    and ``stiffness`` describe one period only.

    Returns
    -------
    ndarray of complex, shape (n_freq, n_resp) [m/N]
    """
    response = solve_point_force(rail, omega, positions, stiffness, period, force_position)
    xr = np.atleast_1d(np.asarray(response_positions, dtype=np.float64))
    if np.all(xr == float(force_position)):
        return np.repeat(response.receptance[:, None], xr.size, axis=1)
    return field(response, xr - float(force_position))
