"""One period of the track in the wave basis: its scattering matrix (periodic.md,
ingredients; basis 1 of :mod:`trackdecay.periodic`).

Inside a cell the field is an incoming free-rail solution (right-going amplitudes ``a`` at
the cell's left end, left-going ``d`` at its right end) plus the waves the attachments
radiate, as in the truncated solver (model.md §5) over one cell only:
``[a(P); b(0)] = S [a(0); b(P)]`` with ``b(P) = d``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import transfer
from trackdecay.periodic.exponentials import _decay_table, _DecayTable, _distance_keys
from trackdecay.timoshenko import RailProperties, green_coefficients

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Cell:
    """One period in the wave basis, built by :func:`build_cell`.

    ``gamma`` are the decay exponents ``[beta1, i beta2]`` (waves ``exp(-gamma |r|)``) and
    ``radiation`` the Green's function amplitudes ``[C1, C2]``.
    """

    omega: FloatArray
    """Angular frequency [rad/s], shape (n_freq,)."""
    period: float
    """Cell length P [m]."""
    positions: FloatArray
    """Attachment positions in ``[0, P)`` [m], shape (n_att,), sorted."""
    stiffness: ComplexArray
    """Attachment stiffness [N/m], shape (n_freq, n_att)."""
    gamma: ComplexArray
    """Decay exponents [1/m], shape (n_freq, 2)."""
    radiation: ComplexArray
    """Amplitudes ``[C1, C2]`` radiated per unit point force [m/N], shape (n_freq, 2)."""
    admittance: ComplexArray
    """``Y = K (I + G K)^-1``: attachment forces ``F = -Y u_inc`` [N/m], (n_freq, n_att, n_att)."""
    to_left: ComplexArray
    """``exp(-gamma p_j)``, shape (n_freq, n_att, 2)."""
    to_right: ComplexArray
    """``exp(-gamma (P - p_j))``, shape (n_freq, n_att, 2)."""
    scattering: ComplexArray
    """``S``: ``[a(P); b(0)] = S [a(0); b(P)]``, shape (n_freq, 4, 4)."""


@dataclass(frozen=True)
class _WaveCell:
    """:class:`Cell` with the frequency as last axis (the closed forms' layout)."""

    omega: FloatArray
    period: float
    positions: FloatArray
    gamma: ComplexArray  # (2, n)
    radiation: ComplexArray  # (2, n)
    admittance: ComplexArray  # (n_att, n_att, n)
    to_left: ComplexArray  # (n_att, 2, n)
    to_right: ComplexArray  # (n_att, 2, n)
    scattering: ComplexArray  # (4, 4, n)
    decays: _DecayTable | None = None

    def public(self, stiffness: ComplexArray) -> Cell:
        return Cell(
            self.omega,
            self.period,
            self.positions,
            stiffness,
            self.gamma.T,
            self.radiation.T,
            np.moveaxis(self.admittance, -1, 0),
            np.moveaxis(self.to_left, -1, 0),
            np.moveaxis(self.to_right, -1, 0),
            np.moveaxis(self.scattering, -1, 0),
        )


def _admittance(green: ComplexArray, k: ComplexArray) -> ComplexArray:
    """``Y = (I + K G)^-1 K`` (n_att, n_att, n) from ``G`` (n_att, n_att, n), ``k`` (n_att, n)."""
    n_att = k.shape[0]
    if n_att == 1:
        return np.asarray((k / (1 + k * green[0]))[None], dtype=np.complex128)
    if n_att == 2:
        # I + K G = [[1 + k0 g00, k0 g01], [k1 g10, 1 + k1 g11]]
        a = 1 + k[0] * green[0, 0]
        b = k[0] * green[0, 1]
        c = k[1] * green[1, 0]
        d = 1 + k[1] * green[1, 1]
        inv_det = 1 / (a * d - b * c)
        return np.asarray(
            [[d * k[0] * inv_det, -b * k[1] * inv_det], [-c * k[0] * inv_det, a * k[1] * inv_det]],
            dtype=np.complex128,
        )
    system = np.eye(n_att)[:, :, None] + k[:, None, :] * green
    rhs = np.eye(n_att)[:, :, None] * k[None, :, :]
    solved = np.linalg.solve(np.moveaxis(system, -1, 0), np.moveaxis(rhs, -1, 0))
    return np.asarray(np.moveaxis(solved, 0, -1), dtype=np.complex128)


def _wave_cell(
    omega: FloatArray,
    positions: FloatArray,
    stiffness: ComplexArray,
    period: float,
    coefficients: tuple[ComplexArray, ComplexArray, ComplexArray, ComplexArray],
) -> _WaveCell:
    """The scattering matrix of one cell (see :func:`build_cell`), frequency last."""
    c1, c2, beta1, beta2 = coefficients
    gamma = np.stack([beta1, 1j * beta2])  # (2, n)
    radiation = np.stack([c1, c2])
    p = positions
    n_att = p.size
    dist = np.concatenate([np.abs(p[:, None] - p[None, :]).ravel(), p, period - p, [period]])
    decays = _decay_table(gamma, dist)
    # each distance's row of the table of distinct ones (views: nothing is copied)
    at = np.searchsorted(decays.keys, _distance_keys(dist))
    sq = n_att * n_att
    # g_T(p_i - p_j) = sum_m C_m exp(-gamma_m |p_i - p_j|)   (model.md §2)
    green = np.empty((n_att, n_att, gamma.shape[-1]), dtype=np.complex128)
    for i in range(n_att):
        for j in range(n_att):
            e = decays.values[at[i * n_att + j]]
            np.multiply(c1, e[0], out=green[i, j])
            green[i, j] += c2 * e[1]
    # Y = (I + K G)^-1 K: forces on the rail F = -Y u_inc  (model.md §5 within one cell)
    admittance = _admittance(green, stiffness.T)
    to_left = decays.values[at[sq : sq + n_att]]  # exp(-gamma p_j), (n_att, 2, n)
    to_right = decays.values[at[sq + n_att : sq + 2 * n_att]]  # exp(-gamma (P - p_j))
    decay = decays.values[at[-1]]  # exp(-gamma P), (2, n)
    # a(P) = E a + C UP^T F, b(0) = E d + C U0^T F, F = -Y (U0 a + UP d):
    # S = diag(E, E) - diag(C, C) [UP^T; U0^T] Y [U0, UP]
    ports = [to_left[:, 0], to_left[:, 1], to_right[:, 0], to_right[:, 1]]  # (n_att, n) each
    outgoing = [to_right[:, 0], to_right[:, 1], to_left[:, 0], to_left[:, 1]]
    outward = [-c1, -c2, -c1, -c2]
    s = np.empty((4, 4, gamma.shape[-1]), dtype=np.complex128)
    for k in range(4):
        # (Y [U0, UP])_jk, then S_ik = delta_ik E - C_i sum_j outgoing_ij (Y ports)_jk
        y_port = []
        for j in range(n_att):
            y = admittance[j, 0] * ports[k][0]
            for m in range(1, n_att):
                y += admittance[j, m] * ports[k][m]
            y_port.append(y)
        for i in range(4):
            acc = outgoing[i][0] * y_port[0]
            for j in range(1, n_att):
                acc += outgoing[i][j] * y_port[j]
            acc *= outward[i]
            if i == k:
                acc += decay[i % 2]
            s[i, k] = acc
    return _WaveCell(omega, period, p, gamma, radiation, admittance, to_left, to_right, s, decays)


def build_cell(
    rail: RailProperties,
    omega: ArrayLike,
    positions: ArrayLike,
    stiffness: ArrayLike,
    period: float,
) -> Cell:
    """Scattering description of one period with attachments at ``positions``.

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s].
    positions : array_like, shape (n_att,)
        Sorted attachment positions in ``[0, period)`` [m]; an attachment at 0 sits just
        right of the cell's left port.
    stiffness : array_like, shape (n_freq, n_att)
        Dynamic stiffnesses [N/m].
    period : float
        Cell length [m].

    Returns
    -------
    Cell
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    p, k = transfer.check_cell(positions, stiffness, float(period), w.size)
    cell = _wave_cell(w, p, k, float(period), green_coefficients(rail, w))
    return cell.public(k)
