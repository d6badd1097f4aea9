"""The two right Floquet waves on a partition ahead of the force: what the track decay rate
sums (model.md §7; :func:`trackdecay.decay.floquet_partition_power`).

With ``count * step = P`` one period of the partition gives every period after it
(``w(x_F + i step + m P) = sum_j A_ij lambda_j^m``); along a run of points the wave basis
steps the free-wave amplitudes by ``exp(-gamma step)``, nothing growing.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from trackdecay import transfer
from trackdecay.periodic.exponentials import _decays, _distance_keys
from trackdecay.periodic.point_force import PointResponse
from trackdecay.periodic.tables import _source_positions, _WaveTables

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]


def partition_amplitudes(response: PointResponse, step: float, count: int) -> ComplexArray:
    """Amplitudes of the two right waves on one period of a partition ahead of the force.

    With ``count * step = P``, ``w(x_F + i step + m P) = sum_j A[:, i, j] lambda_j^m`` for
    every ``m >= 0`` (Floquet): the whole partition follows from one period.

    Parameters
    ----------
    step : float
        Partition step [m], > 0.
    count : int
        Points per period.

    Returns
    -------
    ndarray of complex, shape (n_freq, count, 2) [m/N]
    """
    solution = response.solution
    period = solution.period
    xi = response.force_offset
    offsets = xi + step * np.arange(count)
    wrap = int(np.searchsorted(offsets, period * (1 - 1e-12), side="left"))  # first in cell 1
    n = solution.omega.size
    # frequency last: each point's values contiguous (also what floquet_partition_power reads)
    values = np.empty((count, 2, n), dtype=np.complex128)
    wave = solution.wave
    if wave.rows.size:
        runs = [(0, wrap, xi), (wrap, count, max(xi + step * wrap - period, 0.0))]
        grid = [
            (lo, np.asarray(start + step * np.arange(hi - lo), dtype=np.float64))
            for lo, hi, start in runs
            if hi > lo
        ]
        # each run's weights: the coefficients, times lambda in cell 1 (lambda times cell 0),
        # applied to the few injected amplitudes rather than to every point
        coef = response.coefficients[wave.rows, :2].T  # (2 waves, n_w)
        weights = [coef * solution.multipliers[wave.rows, :2].T if lo else coef for lo, _ in grid]
        if wave.rows.size == n:
            _grid_values(wave, solution.period, solution.positions, step, grid, values, weights)
        else:
            part = np.empty((count, 2, wave.rows.size), dtype=np.complex128)
            _grid_values(wave, solution.period, solution.positions, step, grid, part, weights)
            values[:, :, wave.rows] = part
    if solution.state_rows.size:
        rows = solution.state_rows
        eta = np.clip(np.where(np.arange(count) < wrap, offsets, offsets - period), 0.0, period)
        state = transfer.state_wave_displacement(solution.state, solution.positions, eta)
        state_values = np.moveaxis(state[:, :, :2], 0, -1)  # (count, 2, n_s)
        if wrap < count:
            state_values[wrap:] *= solution.multipliers[rows, :2].T  # cell 1: lambda times cell 0
        values[:, :, rows] = state_values * response.coefficients[rows, :2].T
    out = np.moveaxis(values, -1, 0)  # (n, count, 2), a view
    if response.shifted is not None:
        out[response.shifted_rows] = partition_amplitudes(response.shifted, step, count)
    return np.asarray(out, dtype=np.complex128)


def _grid_values(
    tables: _WaveTables,
    period: float,
    positions: FloatArray,
    step: float,
    grid: list[tuple[int, FloatArray]],
    out: ComplexArray,
    weights: list[ComplexArray],
) -> None:
    """``w`` of the two right waves on runs of equally spaced points (wave basis), each run's
    unit waves times its ``weights`` (2 waves, n_w), written to ``out`` (n_points, 2, n_w).

    Along a run ``t_i = t_0 + i step`` the right-going amplitude of mode ``m`` (sources at or
    left of ``t_i``) obeys ``A_i = q A_(i-1) + (sources passed)`` and the left-going one
    ``B_i = q B_(i+1) + (sources passed)``, ``q = exp(-gamma_m step)``: one product per point
    and direction, an exponential only where a source enters, and every factor ``|q| <= 1``
    (nothing grows). The work arrays stay small (two waves, two modes).

    Parameters
    ----------
    grid : list of (first index, points [m] in ``[0, P]``, ascending)

    """
    src = _source_positions(period, positions)
    coef = tables.sources[:, :, :2]  # (n_src, 2 modes, 2 waves, n)
    right_going = np.ones(src.size, dtype=bool)
    right_going[1] = False  # x = P: the incoming left-going wave only
    left_going = np.ones(src.size, dtype=bool)
    left_going[0] = False  # x = 0: the incoming right-going wave only
    n_w = tables.gamma.shape[-1]
    # exp(-gamma_m step) for both waves, (2 modes, 2 waves, n): a full-shaped factor keeps
    # the step per point on numpy's fast path (a broadcast one doubles its cost)
    step_decay = np.exp(-tables.gamma * step)  # (2 modes, n)
    q = np.repeat(step_decay[:, None, :], 2, axis=1)
    # the step's decay also serves (alone or in a sum) the distances of the entering sources
    held = {int(_distance_keys(np.array([step]))[0]): step_decay}
    points = out
    row = 0
    for (_, t), weight in zip(grid, weights, strict=True):
        split = np.searchsorted(t, src, side="left")  # first point at or beyond each source
        # right-going: source c enters at the first point t_i >= c, after (t_i - c)
        enter_r = [(c, int(split[c])) for c in np.flatnonzero(right_going) if split[c] < t.size]
        # left-going: source c enters at the last point t_i < c, after (c - t_i)
        enter_l = [(c, int(split[c]) - 1) for c in np.flatnonzero(left_going) if split[c] > 0]
        dist = [t[i] - src[c] for c, i in enter_r] + [src[c] - t[i] for c, i in enter_l]
        dist_array = np.maximum(np.asarray(dist, dtype=np.float64), 0.0)
        decay = _decays(tables.gamma, dist_array, tables.decays, held)
        inject_r: dict[int, ComplexArray] = {}
        for k, (c, i) in enumerate(enter_r):
            inject_r[i] = inject_r.get(i, 0) + decay[k][:, None, :] * coef[c]
        inject_l: dict[int, ComplexArray] = {}
        for k, (c, i) in enumerate(enter_l):
            inject_l[i] = inject_l.get(i, 0) + decay[len(enter_r) + k][:, None, :] * coef[c]
        for inject in (inject_r, inject_l):
            for i in inject:
                inject[i] = inject[i] * weight  # (2 modes, 2 waves, n) times (2 waves, n)
        amp = np.zeros((2, 2, n_w), dtype=np.complex128)
        for i in range(t.size):
            if i:
                amp *= q
            if i in inject_r:
                amp += inject_r[i]
            np.add(amp[0], amp[1], out=points[row + i])
        amp = np.zeros((2, 2, n_w), dtype=np.complex128)
        for i in range(t.size - 1, -1, -1):
            if i < t.size - 1:
                amp *= q
            if i in inject_l:
                amp += inject_l[i]
            points[row + i] += amp[0]
            points[row + i] += amp[1]
        row += t.size
