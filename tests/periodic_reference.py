"""The simple path of the periodic solver, kept as the reference for its fast paths.

Same wave basis (:func:`trackdecay.periodic.build_cell`), but every step done the plain way:
LAPACK's QZ on the Floquet pencil frequency by frequency, right/left waves by the modulus of
the multiplier (undamped: by power flow), the force jump ``[V_R, -V_L] c = [C; -C]`` solved
as a 4x4 system, and the field summed from the cell's free waves and attachment forces at
every point. Nothing is shared with the closed forms, the bi-orthogonal coefficients, the
cached solutions or the partition sums it checks.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from trackdecay import periodic
from trackdecay.timoshenko import RailProperties

ComplexArray = NDArray[np.complex128]


def _waves(rail: RailProperties, cell: periodic.Cell) -> tuple[ComplexArray, ComplexArray]:
    """Multipliers (n, 4) and port vectors (n, 4, 4), ``[right 1, right 2, left 1, left 2]``."""
    n = cell.omega.size
    lam = np.empty((n, 4), dtype=np.complex128)
    vec = np.empty((n, 4, 4), dtype=np.complex128)
    _, phi = periodic.free_wave_basis(rail, cell.omega)
    eye = np.eye(2)
    for i in range(n):
        s = cell.scattering[i]
        # a(P) = lambda a(0), b(P) = lambda b(0) in [a(P); b(0)] = S [a(0); b(P)]
        q0 = np.block([[s[:2, :2], np.zeros((2, 2))], [s[2:, :2], -eye]])
        q1 = np.block([[-eye, s[:2, 2:]], [np.zeros((2, 2)), s[2:, 2:]]])
        values, vectors = scipy.linalg.eig(q0, -q1)
        flux = periodic.power_flow(cell.omega[i : i + 1], (phi[i] @ vectors)[None])[0]
        undamped = np.abs(np.abs(values) - 1) < 1e-9
        towards_plus = np.where(undamped, flux > 0, np.abs(values) < 1)
        right = np.flatnonzero(towards_plus)
        left = np.flatnonzero(~towards_plus)
        assert right.size == 2, values
        right = right[np.argsort(-np.abs(values[right]))]
        # partner of right wave j: the left wave with multiplier 1 / lambda_j
        left = np.array([left[np.argmin(np.abs(values[left] * values[j] - 1))] for j in right])
        order = np.concatenate([right, left])
        lam[i], vec[i] = values[order], vectors[:, order]
    return lam, vec


def _field_in_cell(
    cell: periodic.Cell, incoming: ComplexArray, eta: NDArray[np.float64]
) -> ComplexArray:
    """``w`` at ``eta`` (n_x,) in ``[0, P]`` of the fields with incoming waves ``[a(0); d(P)]``
    (n, 4, n_wave): free waves plus the waves radiated by the attachment forces."""
    a, d = incoming[:, :2], incoming[:, 2:]
    gamma = cell.gamma[:, :, None, None]  # (n, 2, 1, 1)
    u_inc = cell.to_left @ a + cell.to_right @ d  # (n, n_att, n_wave)
    force = -(cell.admittance @ u_inc)
    out = np.einsum("fmw,fmx->fxw", a, np.exp(-cell.gamma[:, :, None] * eta[None, None, :]))
    out += np.einsum(
        "fmw,fmx->fxw", d, np.exp(-cell.gamma[:, :, None] * (cell.period - eta)[None, None, :])
    )
    dist = np.abs(eta[:, None] - cell.positions[None, :])  # (n_x, n_att)
    green = np.sum(cell.radiation[:, :, None, None] * np.exp(-gamma * dist[None, None]), axis=1)
    out += np.einsum("fxj,fjw->fxw", green, force)
    return np.asarray(out, dtype=np.complex128)


def solve(
    rail: RailProperties,
    omega: NDArray[np.float64],
    positions: NDArray[np.float64],
    stiffness: ComplexArray,
    period: float,
    force_position: float,
    response_positions: NDArray[np.float64],
) -> ComplexArray:
    """Rail displacement per unit force (n_freq, n_resp) [m/N], the simple way.

    The cell starts at the force (attachments measured from ``x_F``).
    """
    rel = np.mod(np.asarray(positions) - force_position, period)
    rel = np.where(rel >= period * (1 - 1e-12), 0.0, rel)
    order = np.argsort(rel, kind="stable")
    cell = periodic.build_cell(rail, omega, rel[order], stiffness[:, order], period)
    lam, vec = _waves(rail, cell)
    jump = np.concatenate([cell.radiation, -cell.radiation], axis=-1)
    system = vec.copy()
    system[:, :, 2:] *= -1
    coefficients = np.linalg.solve(system, jump[..., None])[..., 0]
    d = np.asarray(response_positions, dtype=np.float64) - force_position
    n_cell = np.floor(d / period).astype(int)
    eta = np.clip(d - n_cell * period, 0.0, period)
    # right waves in cell n >= 0: lambda^n times cell 0 (a(0) = a, d(P) = lambda b)
    inc_right = np.concatenate([vec[:, :2, :2], lam[:, None, :2] * vec[:, 2:, :2]], axis=1)
    # left waves in cell n < 0: lambda^(n + 1) times cell -1 (a(-P) = a / lambda, d(0) = b)
    inc_left = np.concatenate([vec[:, :2, 2:] / lam[:, None, 2:], vec[:, 2:, 2:]], axis=1)
    right = _field_in_cell(cell, inc_right, eta)  # (n, n_x, 2)
    left = _field_in_cell(cell, inc_left, eta)
    out = np.empty((omega.size, d.size), dtype=np.complex128)
    for x in range(d.size):
        if d[x] >= 0:
            w = right[:, x] * lam[:, :2] ** n_cell[x]
            out[:, x] = np.sum(coefficients[:, :2] * w, axis=-1)
        else:
            w = left[:, x] * lam[:, 2:] ** (n_cell[x] + 1)
            out[:, x] = np.sum(coefficients[:, 2:] * w, axis=-1)
    return out
