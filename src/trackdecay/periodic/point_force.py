"""The infinite periodic track under a unit point force (periodic.md, point-force response).

The force at ``x_F`` excites each Floquet pair with ``c_Rj = -w_Lj(x_F) / N_j`` and
``c_Lj = -w_Rj(x_F) / N_j``, ``N_j = Omega(L_j, R_j)`` (:mod:`trackdecay.periodic`,
"Reciprocity form and the force response"): no linear system per force position.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import transfer
from trackdecay.periodic.cell import Cell, build_cell
from trackdecay.periodic.floquet import FloquetWaves, _abs2
from trackdecay.periodic.solution import FloquetSolution, reduce_position, solve_floquet
from trackdecay.periodic.tables import _wave_amplitudes
from trackdecay.timoshenko import RailProperties

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Largest growth ``|lambda|^(-d / P)`` between a wave's normalisation point and the force
#: accepted when a force inside the cell is answered from the cell's waves; beyond it (a
#: strongly attenuated wave in a long cell) the cell is solved again starting at the force.
TRANSPORT_LIMIT = 1e3


def _segments(cell: Cell, incoming: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Segment amplitudes of the field inside a cell for given incoming waves.

    Parameters
    ----------
    incoming : ndarray of complex, shape (n_freq, 4, n_wave)
        ``[a(0); d(P)]``: right-going at the left port, left-going at the right port.

    Returns
    -------
    right, left : ndarray of complex, shape (n_freq, n_att + 1, 2, n_wave)
        Segment ``s`` spans ``[p_{s-1}, p_s]`` (``p_{-1} = 0``, ``p_n = P``); ``right`` is the
        right-going amplitude at its left end, ``left`` the left-going one at its right end.
    """
    a, d = incoming[:, :2], incoming[:, 2:]
    p = cell.positions
    # u_inc(p_j) = U0 a + UP d;  F = -Y u_inc
    u_inc = cell.to_left @ a + cell.to_right @ d  # (n_freq, n_att, n_wave)
    force = -(cell.admittance @ u_inc)
    edges = np.concatenate([[0.0], p, [cell.period]])
    n_seg = p.size + 1
    g = cell.gamma[:, :, None]  # (n_freq, 2, 1)
    c = cell.radiation[:, :, None]
    right = np.empty((a.shape[0], n_seg, 2, a.shape[2]), dtype=np.complex128)
    left = np.empty_like(right)
    for s in range(n_seg):
        lo, hi = edges[s], edges[s + 1]
        r = a * np.exp(-g * lo)
        for j in range(s):
            r = r + c * np.exp(-g * (lo - p[j])) * force[:, j, None, :]
        ell = d * np.exp(-g * (cell.period - hi))
        for j in range(s, p.size):
            ell = ell + c * np.exp(-g * (p[j] - hi)) * force[:, j, None, :]
        right[:, s], left[:, s] = r, ell
    return right, left


@dataclass(frozen=True)
class PointResponse:
    """Response of the infinite periodic track to a unit force (:func:`point_response`)."""

    solution: FloquetSolution
    force_offset: float
    """Force position reduced to the cell, ``x_F mod P`` in ``[0, P)`` [m]."""
    coefficients: ComplexArray
    """Amplitude of each unit Floquet wave [m/N per unit amplitude], shape (n_freq, 4):
    right waves for ``x >= x_F``, left waves for ``x < x_F``."""
    receptance: ComplexArray
    """Point receptance ``w(x_F) / F`` [m/N], shape (n_freq,)."""
    left_cell: NDArray[np.int64]
    """Cell whose right end normalises the left waves, shape (n_freq,): 0 (the solution's
    convention) or -1 (a force at the cell's origin: the left waves are normalised at it)."""
    shifted: PointResponse | None
    """The frequencies re-solved in a cell starting at the force (see :data:`TRANSPORT_LIMIT`),
    or ``None``."""
    shifted_rows: IntArray
    """Rows of those frequencies, shape (n_shifted,)."""

    @property
    def multipliers(self) -> ComplexArray:
        """``lambda`` per period of the four waves, shape (n_freq, 4)."""
        return self.solution.multipliers

    @property
    def waves(self) -> FloquetWaves:
        """The four Floquet waves: multipliers, and wave-basis port vectors of cell 0 (right
        waves at ``x = 0``, left waves at ``x = P``; ``nan`` at the state-basis frequencies),
        as :func:`floquet_waves` gives them."""
        amplitudes = np.full((self.solution.omega.size, 4, 4), np.nan, dtype=np.complex128)
        amplitudes[self.solution.wave.rows] = np.moveaxis(self.solution.ports, -1, 0)
        return FloquetWaves(self.solution.multipliers, amplitudes)

    @property
    def cell(self) -> Cell:
        """The wave-basis :class:`Cell` of the layout (cell 0 of the positions' axis)."""
        s = self.solution
        return build_cell(s.rail, s.omega, s.positions, s.stiffness, s.period)

    @cached_property
    def segments(self) -> tuple[ComplexArray, ComplexArray]:
        """Segment amplitudes of the unit Floquet waves, computed on first use
        (a force at the cell's origin, every frequency in the wave basis: the
        embedding of an irregular zone, :mod:`trackdecay.irregular.physics`).

        Returns
        -------
        right, left : ndarray of complex, shape (n_freq, n_att + 1, 4, 2)
            Right waves in cell 0 (``x_F <= x < x_F + P``) and left waves in cell -1; axis 2
            holds ``[right-going m = 1, 2 at the segment's left end, left-going m = 1, 2 at
            its right end]``, axis 3 the wave.
        """
        vec, lam = self.waves.amplitudes, self.waves.multipliers
        # incoming waves of cell 0 for right waves: a(0) = a, d(P) = lambda b;
        # of cell -1 for left waves: a(-P) = a / lambda, d(0) = b
        inc_right = np.concatenate([vec[:, :2, :2], lam[:, None, :2] * vec[:, 2:, :2]], axis=1)
        inc_left = np.concatenate([vec[:, :2, 2:] / lam[:, None, 2:], vec[:, 2:, 2:]], axis=1)
        right = np.concatenate(_segments(self.cell, inc_right), axis=2)
        left = np.concatenate(_segments(self.cell, inc_left), axis=2)
        return right, left


def _take(solution: FloquetSolution, rows: IntArray) -> tuple[FloatArray, ComplexArray]:
    return solution.omega[rows], solution.stiffness[rows]


def point_response(solution: FloquetSolution, force_position: float) -> PointResponse:
    """The track of ``solution`` under a unit harmonic force at ``force_position``.

    ``c_Rj = -w_Lj(x_F) / N_j`` and ``c_Lj = -w_Rj(x_F) / N_j`` (:mod:`trackdecay.periodic`), with
    ``N_j = Omega(L_j, R_j)`` of the two waves at the force. At the cell's origin these come
    straight from the port vectors; inside the cell from the waves' local amplitudes there,
    unless a wave grows by more than :data:`TRANSPORT_LIMIT` between its normalisation point
    and the force (then those frequencies are solved again in a cell starting at the force).

    Parameters
    ----------
    force_position : float
        On the axis of the solution's positions [m]; reduced modulo the period.

    Returns
    -------
    PointResponse
    """
    xi = float(reduce_position(float(force_position), solution.period))
    n = solution.omega.size
    at = np.empty((n, 4), dtype=np.complex128)
    norms = np.empty((n, 2), dtype=np.complex128)
    left_cell = np.zeros(n, dtype=np.int64)
    wave = solution.wave
    if wave.rows.size:
        if xi == 0:  # the port vectors are the waves at the force: left waves from cell -1
            a, b = solution.ports[:2], solution.ports[2:]
            left_cell[wave.rows] = -1
        else:
            a, b = _wave_amplitudes(wave, solution.period, solution.positions, xi)
        rows_w = wave.rows if wave.rows.size < n else slice(None)  # a slice copies faster
        at[rows_w] = np.sum(a + b, axis=0).T
        norms[rows_w] = _wave_norms(wave.radiation, a, b).T
    if solution.state_rows.size:
        states = transfer.state_wave_states(solution.state, solution.positions, np.array([xi]))
        states = states[:, 0]  # (n_s, 4 components, 4 waves)
        at[solution.state_rows] = states[:, 0, :]
        left, right = np.swapaxes(states[:, :, 2:], 1, 2), np.swapaxes(states[:, :, :2], 1, 2)
        norms[solution.state_rows] = transfer.reciprocity_form(left, right)
    coefficients = np.empty((n, 4), dtype=np.complex128)
    scale = -1 / norms
    np.multiply(at[:, 2:], scale, out=coefficients[:, :2])  # c_R = -w_L / N
    np.multiply(at[:, :2], scale, out=coefficients[:, 2:])  # c_L = -w_R / N
    receptance = coefficients[:, 0] * at[:, 0] + coefficients[:, 1] * at[:, 1]
    shifted, rows = None, np.zeros(0, dtype=np.intp)
    if xi != 0:
        # growth of the most attenuated wave from its normalisation point to the force
        fraction = max(xi, solution.period - xi) / solution.period
        # |lambda|^-fraction > TRANSPORT_LIMIT  <=>  |lambda|^2 < TRANSPORT_LIMIT^(-2 / fraction)
        smallest = np.min(_abs2(solution.multipliers[:, :2]), axis=-1)
        rows = np.flatnonzero(smallest < TRANSPORT_LIMIT ** (-2 / fraction))
        if rows.size:
            omega, stiffness = _take(solution, rows)
            local = solve_floquet(
                solution.rail, omega, solution.positions - xi, stiffness, solution.period,
                solution.state_basis_limit,
            )  # fmt: skip
            shifted = point_response(local, 0.0)
            receptance[rows] = shifted.receptance
            coefficients[rows] = shifted.coefficients
    return PointResponse(
        solution, xi, np.asarray(coefficients, np.complex128), receptance, left_cell, shifted, rows
    )


def _wave_norms(radiation: ComplexArray, a: ComplexArray, b: ComplexArray) -> ComplexArray:
    """``N_j = Omega(L_j, R_j) = sum_m (a_Lm b_Rm - b_Lm a_Rm) / C_m`` from local amplitudes
    (2 modes, 4 waves, n), shape (2, n). A mode with ``C_m = 0`` takes no part; a pair made
    of it (non-zero content) is not excited: ``N = inf``."""
    cross = a[:, 2:] * b[:, :2] - b[:, 2:] * a[:, :2]  # (2 modes, 2 pairs, n)
    c = radiation[:, None, :]
    silent = c == 0
    if not silent.any():
        return np.asarray(cross[0] / c[0] + cross[1] / c[1], dtype=np.complex128)
    terms = np.where(silent, 0, cross / np.where(silent, 1, c))
    size = np.sqrt(np.sum(np.abs(a) ** 2 + np.abs(b) ** 2, axis=0))  # (4 waves, n)
    scale = size[:2] * size[2:]
    carried = np.any(silent & (np.abs(cross) > 1e-8 * scale[None]), axis=0)
    return np.asarray(np.where(carried, np.inf, np.sum(terms, axis=0)), dtype=np.complex128)


def receptance(solution: FloquetSolution, force_position: float) -> ComplexArray:
    """Point receptance ``w(x_F) / F`` [m/N] of the track of ``solution``, shape (n_freq,)."""
    return point_response(solution, force_position).receptance


def solve_point_force(
    rail: RailProperties,
    omega: ArrayLike,
    positions: ArrayLike,
    stiffness: ArrayLike,
    period: float,
    force_position: float,
) -> PointResponse:
    """Infinite periodic track under a unit harmonic force at ``force_position``.

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s].
    positions : array_like, shape (n_att,)
        Attachment positions of one period, ``[0, period)`` [m] (any origin).
    stiffness : array_like, shape (n_freq, n_att)
        Their dynamic stiffnesses [N/m].
    period : float
        Period of the layout [m].
    force_position : float
        Where the unit force acts, on the same axis as ``positions`` [m].

    Returns
    -------
    PointResponse
    """
    solution = solve_floquet(rail, omega, positions, stiffness, period)
    return point_response(solution, force_position)
