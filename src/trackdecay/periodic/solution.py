"""The Floquet waves of a periodic track on a frequency grid, in either basis.

:func:`solve_floquet` chooses per frequency between the wave basis (cell scattering matrix,
:mod:`trackdecay.periodic.floquet`) and the state basis (:mod:`trackdecay.transfer`) by
:func:`state_basis_size`, and returns a :class:`FloquetSolution` that serves every force
position (:mod:`trackdecay.periodic`, "Two bases and the switch between them").
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import transfer
from trackdecay.periodic.cell import _wave_cell
from trackdecay.periodic.exponentials import _decays
from trackdecay.periodic.floquet import _propagation_constants, _wave_eig
from trackdecay.periodic.tables import (
    _source_positions,
    _wave_tables,
    _wave_values,
    _WaveTables,
)
from trackdecay.timoshenko import RailProperties, green_coefficients

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: Scale of ``max(|beta1|, |beta2|) * period`` at or below which the state basis is used
#: (:func:`state_basis_size`).
STATE_BASIS_LIMIT = 0.25
#: Stands for a dropped scattering matrix in a cell that no longer needs it.
_NO_SCATTERING = np.empty((4, 4, 0), dtype=np.complex128)


@dataclass(frozen=True)
class FloquetSolution:
    """The Floquet waves of a periodic track on a frequency grid (:func:`solve_floquet`).

    They do not depend on the force: :func:`point_response` answers force positions from
    them. Waves ``[right 1, right 2, left 1, left 2]``: right waves decay (or carry power)
    towards ``+x``, the principal (least attenuated) pair first, left wave ``j`` the partner
    of right wave ``j``. Cell 0 is ``[0, P)`` of the positions' axis; a right wave is
    normalised at its left end, a left wave at its right end, so no wave is large in it.
    """

    rail: RailProperties
    omega: FloatArray
    """Angular frequency [rad/s], shape (n_freq,)."""
    period: float
    """Period P [m]."""
    positions: FloatArray
    """Attachment positions in ``[0, P)`` [m], sorted, shape (n_att,)."""
    stiffness: ComplexArray
    """Their dynamic stiffness [N/m], shape (n_freq, n_att)."""
    multipliers: ComplexArray
    """``lambda`` per period of each wave, shape (n_freq, 4)."""
    state_basis: BoolArray
    """Frequencies solved in the state basis, shape (n_freq,)."""
    wave: _WaveTables
    ports: ComplexArray
    """Wave-basis port vectors ``[a; b]`` at ``x = 0`` (right waves) and ``x = P`` (left
    waves) of the wave-basis rows, shape (4, 4 waves, n_w)."""
    state: transfer.StateWaves
    state_rows: IntArray
    state_basis_limit: float

    @property
    def propagation_constants(self) -> ComplexArray:
        """``mu = -ln(lambda)`` per period of the two right waves, shape (n_freq, 2).

        ``Im(mu)`` is in ``(-pi, pi]`` (first Brillouin zone).
        """
        return _propagation_constants(self.multipliers)


def reduce_position(x: ArrayLike, period: float) -> FloatArray:
    """``x mod period`` in ``[0, period)`` [m], exactly (``fmod`` is exact in floating point).

    A value within 1e-12 of a period below the next multiple counts as that multiple (an
    attachment or force given at ``k P`` up to round-off sits at 0).

    Returns
    -------
    ndarray of float, shape of ``x``
    """
    v = np.fmod(np.asarray(x, dtype=np.float64), period)
    v = np.where(v < 0, v + period, v)
    return np.asarray(np.where(v >= period * (1 - 1e-12), 0.0, v), dtype=np.float64)


def _natural_cell(
    positions: ArrayLike, stiffness: ArrayLike, period: float, n_freq: int
) -> tuple[FloatArray, ComplexArray]:
    """Attachment positions reduced to ``[0, P)`` and sorted, with their stiffness columns."""
    if not (period > 0 and np.isfinite(period)):
        raise ValueError(f"period must be finite and > 0 m, got {period!r}")
    p, k = transfer.attachment_columns(positions, stiffness, n_freq)
    rel = reduce_position(p, period)
    order = np.argsort(rel, kind="stable")
    return rel[order], k[:, order]


def state_basis_size(n_attachments: int, limit: float = STATE_BASIS_LIMIT) -> float:
    """``max(|beta1|, |beta2|) P`` at or below which a cell of ``n_attachments`` is solved
    in the state basis: ``limit * (n_att - 1)``, ``n_att - 1`` clipped to 1 ... 8.

    The wave basis loses accuracy at low frequency the faster the more attachments share a
    period (their radiated waves cancel), the state basis at high frequency the faster the
    longer the period (``exp(2 |beta| P)`` and the attenuation between its supports).
    Measured against one-bay cells of the same track (``benchmarks/periodic_bases.py``):
    the switch at 0.25 (one bay, with or without a damper) ... 2 (nine attachments and
    more) keeps both bases below 3e-11 for cells of up to 5 bays with dampers (below 1e-13
    for one bay); a 10-bay cell, where neither basis does better below about 2, keeps 2e-8
    there and 1e-13 above.
    """
    return float(limit * min(max(n_attachments - 1, 1), 8))


def solve_floquet(
    rail: RailProperties,
    omega: ArrayLike,
    positions: ArrayLike,
    stiffness: ArrayLike,
    period: float,
    state_basis_limit: float = STATE_BASIS_LIMIT,
) -> FloquetSolution:
    """Floquet waves of the infinite periodic track at every frequency (periodic.md).

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s], > 0.
    positions : array_like, shape (n_att,)
        Attachment positions of one period [m] (any origin: reduced modulo the period).
    stiffness : array_like, shape (n_freq, n_att)
        Their dynamic stiffnesses [N/m].
    period : float
        Period of the layout [m].
    state_basis_limit : float
        Scale of the switch between the bases (:func:`state_basis_size`): ``0`` forces the
        wave basis, ``inf`` the state basis.

    Returns
    -------
    FloquetSolution
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    period = float(period)
    p, k = _natural_cell(positions, stiffness, period, w.size)
    c1, c2, beta1, beta2 = green_coefficients(rail, w)
    size = np.maximum(np.abs(beta1), np.abs(beta2)) * period
    low = size <= state_basis_size(p.size, state_basis_limit)
    lam = np.empty((w.size, 4), dtype=np.complex128)
    rows = np.flatnonzero(~low)
    if rows.size == w.size:
        coefficients = (c1, c2, beta1, beta2)
        k_w = k
    else:
        coefficients = (c1[rows], c2[rows], beta1[rows], beta2[rows])
        k_w = k[rows]
    cell = _wave_cell(w[rows], p, k_w, period, coefficients)
    lam_w, vec = _wave_eig(rail, cell)  # (4, n_w), (4, 4, n_w)
    lam[rows] = lam_w.T
    # the scattering matrix is not needed any more: dropped before the tables (peak memory)
    cell = replace(cell, scattering=_NO_SCATTERING)
    wave = _wave_tables(cell, lam_w, vec, rows)
    rows_s = np.flatnonzero(low)
    state = transfer.state_floquet(rail, w[rows_s], p, k[rows_s], period)
    if rows_s.size:
        lam[rows_s] = state.multipliers
    return FloquetSolution(
        rail, w, period, p, k, lam, low, wave, vec, state, rows_s, float(state_basis_limit)
    )


def unit_waves(solution: FloquetSolution, offsets: ArrayLike) -> ComplexArray:
    """Displacement of the four unit Floquet waves at offsets within cell 0.

    Parameters
    ----------
    offsets : array_like, shape (n_x,)
        ``eta`` in ``[0, P]`` [m] (continuous at an attachment).

    Returns
    -------
    ndarray of complex, shape (n_freq, n_x, 4) [m per unit amplitude]
    """
    eta = np.clip(np.atleast_1d(np.asarray(offsets, dtype=np.float64)), 0.0, solution.period)
    out = np.empty((solution.omega.size, eta.size, 4), dtype=np.complex128)
    wave = solution.wave
    if wave.rows.size:
        sources = _source_positions(solution.period, solution.positions)
        decays = _decays(wave.gamma, np.abs(eta[None, :] - sources[:, None]), wave.decays)
        out[wave.rows] = _wave_values(wave, decays)
    if solution.state_rows.size:
        out[solution.state_rows] = transfer.state_wave_displacement(
            solution.state, solution.positions, eta
        )
    return out
