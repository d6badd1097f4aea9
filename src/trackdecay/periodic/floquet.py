"""Floquet waves of a cell in the wave basis: the palindromic quartic and its waves
(periodic.md, Floquet waves).

The cell's scattering matrix (:mod:`trackdecay.periodic.cell`) and the Floquet condition
give a pencil whose determinant is a palindromic quartic in the multiplier ``lambda``
(coefficients: principal minors of ``S``); ``z = lambda + 1/lambda`` solves a quadratic and
each wave follows from a 2x2 Schur complement, vectorised over frequency, with LAPACK's QZ
where the closed form is in doubt (:mod:`trackdecay.periodic`, "Two bases").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import transfer
from trackdecay.periodic.cell import Cell, _WaveCell
from trackdecay.periodic.free_waves import free_wave_basis
from trackdecay.timoshenko import RailProperties
from trackdecay.transfer import power_flow

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: ``|ln|lambda||`` below which a Floquet wave counts as undamped (direction from power flow).
PROPAGATING_TOLERANCE = transfer.PROPAGATING_TOLERANCE


@dataclass(frozen=True)
class FloquetWaves:
    """The four Floquet waves of a cell, columns ``[right 1, right 2, left 1, left 2]``.

    Right waves decay (or carry power) towards ``+x``; they are sorted by ``Re(mu)``, and
    left wave ``j`` is the partner of right wave ``j`` (``lambda_left = 1 / lambda_right``).
    """

    multipliers: ComplexArray
    """``lambda`` per cell, ``u(x + P) = lambda u(x)``, shape (n_freq, 4)."""
    amplitudes: ComplexArray
    """Port wave amplitudes ``[a1, a2, b1, b2]`` of each wave (columns) at ``x = 0``, unit
    norm, shape (n_freq, 4, 4)."""

    @property
    def propagation_constants(self) -> ComplexArray:
        """``mu = -ln(lambda)`` per cell of the two right waves, shape (n_freq, 2).

        ``Im(mu)`` is in ``(-pi, pi]`` (first Brillouin zone).
        """
        return _propagation_constants(self.multipliers)


def _propagation_constants(multipliers: ComplexArray) -> ComplexArray:
    lam = multipliers[:, :2]
    tiny = np.finfo(float).tiny
    return np.asarray(
        -(np.log(np.maximum(np.abs(lam), tiny)) + 1j * np.angle(lam)), dtype=np.complex128
    )


def _quartic(s: ComplexArray) -> tuple[ComplexArray, ...]:
    """Coefficients ``p0 .. p4`` of ``det Q(lambda) = sum_k p_k lambda^k`` (:func:`_wave_eig`).

    ``Q = Q0 + lambda Q1`` where every column of ``Q0`` or ``Q1`` is either a column of ``S``
    or a unit column ``-e_c`` in its own place ``c``: expanding the determinant column by
    column leaves ``sum_V (-1)^|V| lambda^(2 - |V n {0,1}| + |V n {2,3}|) det S_V`` over the
    principal minors ``S_V`` (``det S_{}`` = 1).
    """

    def m2(i: int, j: int) -> ComplexArray:
        return np.asarray(s[i, i] * s[j, j] - s[i, j] * s[j, i])

    def m3(i: int, j: int, k: int) -> ComplexArray:
        return np.asarray(
            s[i, i] * m2(j, k)
            - s[i, j] * (s[j, i] * s[k, k] - s[j, k] * s[k, i])
            + s[i, k] * (s[j, i] * s[k, j] - s[j, j] * s[k, i])
        )

    # the 2x2 minors on rows (0, 1) and on rows (2, 3), each once
    pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]
    top = {(i, j): s[0, i] * s[1, j] - s[0, j] * s[1, i] for i, j in pairs}
    bottom = {(i, j): s[2, i] * s[3, j] - s[2, j] * s[3, i] for i, j in pairs}
    det = (
        top[0, 1] * bottom[2, 3]
        - top[0, 2] * bottom[1, 3]
        + top[0, 3] * bottom[1, 2]
        + top[1, 2] * bottom[0, 3]
        - top[1, 3] * bottom[0, 2]
        + top[2, 3] * bottom[0, 1]
    )
    # the 3x3 principal minors on rows 0, 2, 3 and 1, 2, 3 from the minors on rows 2, 3
    m023 = s[0, 0] * bottom[2, 3] - s[0, 2] * bottom[0, 3] + s[0, 3] * bottom[0, 2]
    m123 = s[1, 1] * bottom[2, 3] - s[1, 2] * bottom[1, 3] + s[1, 3] * bottom[1, 2]
    p0 = top[0, 1]
    p1 = -(s[0, 0] + s[1, 1]) - m3(0, 1, 2) - m3(0, 1, 3)
    p2 = 1 + m2(0, 2) + m2(0, 3) + m2(1, 2) + m2(1, 3) + det
    p3 = -(s[2, 2] + s[3, 3]) - m023 - m123
    p4 = bottom[2, 3]
    return p0, p1, p2, p3, p4


def _wave_vectors(
    s: ComplexArray, lam_r: ComplexArray, radiation: ComplexArray
) -> tuple[ComplexArray, BoolArray]:
    """Port vectors of the four waves of the two pairs ``lambda_j, 1 / lambda_j``
    (``lam_r`` (2, n), ``|lambda_j| <= 1``), shape (4 components, 4 waves, n), and the pairs
    where they are doubtful, shape (2, n).

    For ``lam`` a right multiplier, ``lam a = S11 a + lam S12 b`` and ``b = S21 a + lam S22 b``:
    with ``D = I - lam S22``, ``b = D^-1 S21 a`` and ``R a = 0``,
    ``R = det D (lam I - S11) - lam S12 adj(D) S21``, a singular 2x2 system whose larger row
    gives ``a``; scaled by ``det D`` so nothing is divided. The ``b`` equations then hold by
    construction and the ``a`` equations to the extent that ``R`` is singular: doubtful
    where ``|det R| > RESIDUAL_TOLERANCE |R|^2`` (which a vanishing ``R``, a double
    multiplier, fails too: its rounding noise has ``|det R| ~ |R|^2``) or where ``D`` is
    singular (a wave that passes the cell unscattered).

    The partner wave (``1 / lam``) follows from the left null vector ``y_a`` of the same
    ``R`` (its larger column) by reciprocity. With ``K = [[0, C^-1], [C^-1, 0]]``
    (``C = diag(C1, C2)``) the conserved form ``Omega`` (:mod:`trackdecay.periodic`) makes ``K S``
    symmetric, so the left null vector ``y`` of the pencil at ``lam`` gives the right one
    at ``1 / lam``: ``u' = diag(1 / lam, 1) K^-1 y``. With
    ``y_b = lam adj(D)^T S12^T y_a / det D`` that is, scaled by ``det D``,
    ``u' = [C adj(D)^T S12^T y_a; det D C y_a]``: no second system. Where a mode radiates
    nothing (``C_m = 0``) the partner is solved instead in the cell seen from the other side
    (``a <-> b``), as the right wave.
    """
    n = s.shape[-1]
    vec = np.empty((4, 4, n), dtype=np.complex128)
    bad = np.empty((2, n), dtype=bool)
    silent = np.flatnonzero(np.any(radiation == 0, axis=0))
    for pair in range(2):
        bad[pair] = _pair_vectors(s, lam_r[pair], radiation, vec[:, pair], vec[:, 2 + pair])
        if silent.size:
            # the partner in the mirrored cell: the right wave of a <-> b
            mirror = [2, 3, 0, 1]
            s_m = s[np.ix_(mirror, mirror)][:, :, silent]
            partner = np.empty((4, silent.size), dtype=np.complex128)
            unused = np.empty_like(partner)
            doubt_m = _pair_vectors(s_m, lam_r[pair, silent], radiation[:, silent], partner, unused)
            vec[:, 2 + pair, silent] = partner[mirror]
            bad[pair, silent] |= doubt_m
    return vec, bad


def _pair_vectors(
    s: ComplexArray,
    lam: ComplexArray,
    radiation: ComplexArray,
    right: ComplexArray,
    left: ComplexArray,
) -> BoolArray:
    """Port vectors of the right wave of multiplier ``lam`` (n,) and of its partner, written
    to ``right`` and ``left`` (4, n); returns where they are doubtful (n,)
    (:func:`_wave_vectors`). Work arrays are dropped as soon as they are used (peak memory)."""
    d00 = 1 - lam * s[2, 2]
    d01 = -lam * s[2, 3]
    d10 = -lam * s[3, 2]
    d11 = 1 - lam * s[3, 3]
    det_d = d00 * d11 - d01 * d10
    # adj(D) S21
    m00 = d11 * s[2, 0] - d01 * s[3, 0]
    m01 = d11 * s[2, 1] - d01 * s[3, 1]
    m10 = d00 * s[3, 0] - d10 * s[2, 0]
    m11 = d00 * s[3, 1] - d10 * s[2, 1]
    r00 = det_d * (lam - s[0, 0]) - lam * (s[0, 2] * m00 + s[0, 3] * m10)
    r01 = -det_d * s[0, 1] - lam * (s[0, 2] * m01 + s[0, 3] * m11)
    r10 = -det_d * s[1, 0] - lam * (s[1, 2] * m00 + s[1, 3] * m10)
    r11 = det_d * (lam - s[1, 1]) - lam * (s[1, 2] * m01 + s[1, 3] * m11)
    abs00, abs01, abs10, abs11 = _abs2(r00), _abs2(r01), _abs2(r10), _abs2(r11)
    row0 = abs00 + abs01
    row1 = abs10 + abs11
    first = row0 >= row1
    a0 = np.where(first, r01, r11)
    a1 = -np.where(first, r00, r10)
    # R singular to working precision (a vanishing R, e.g. a double multiplier, is not:
    # its rounding noise has |det R| ~ |R|^2), and D regular
    size_r = row0 + row1
    doubt = ~(_abs2(r00 * r11 - r01 * r10) <= transfer.RESIDUAL_TOLERANCE**2 * size_r * size_r)
    doubt |= ~(_abs2(det_d) > 1e-16)
    del row0, row1, first, size_r
    np.multiply(det_d, a0, out=right[0])
    np.multiply(det_d, a1, out=right[1])
    np.add(m00 * a0, m01 * a1, out=right[2])
    np.add(m10 * a0, m11 * a1, out=right[3])
    del m00, m01, m10, m11, a0, a1
    # the left null vector y_a of R from its larger column, then the partner (docstring)
    column0 = abs00 + abs10 >= abs01 + abs11
    y0 = np.where(column0, r10, r11)
    y1 = -np.where(column0, r00, r01)
    del r00, r01, r10, r11, abs00, abs01, abs10, abs11, column0
    t0 = s[0, 2] * y0 + s[1, 2] * y1  # S12^T y_a
    t1 = s[0, 3] * y0 + s[1, 3] * y1
    np.multiply(radiation[0], d11 * t0 - d10 * t1, out=left[0])  # C adj(D)^T S12^T y_a
    np.multiply(radiation[1], d00 * t1 - d01 * t0, out=left[1])
    np.multiply(det_d, radiation[0] * y0, out=left[2])
    np.multiply(det_d, radiation[1] * y1, out=left[3])
    return np.asarray(doubt)


def _abs2(x: ComplexArray) -> FloatArray:
    return np.asarray(x.real**2 + x.imag**2, dtype=np.float64)


def _wave_power(
    rail: RailProperties, cell: _WaveCell, rows: IntArray, vec: ComplexArray
) -> FloatArray:
    """Power towards ``+x`` of port vectors (n_rows, 4, n_wave); modes with ``C_m = 0`` left
    out (they carry none in the limit and have no finite state)."""
    omega = cell.omega[rows]
    _, phi = free_wave_basis(rail, omega)
    coupled = np.concatenate([cell.radiation[:, rows], cell.radiation[:, rows]]).T != 0
    phi = np.where(coupled[:, None, :], phi, 0)
    return power_flow(omega, phi @ np.where(coupled[:, :, None], vec, 0))


def _wave_eig(rail: RailProperties, cell: _WaveCell) -> tuple[ComplexArray, ComplexArray]:
    """Floquet waves of a cell in the wave basis.

    With ``a(P) = lambda a(0)`` and ``b(P) = lambda b(0)`` the scattering matrix gives the
    pencil ``Q(lambda) = [[S11 - lambda I, lambda S12], [S21, lambda S22 - I]]``. Reciprocity
    makes ``det Q`` palindromic (``p0 = p4``, ``p1 = p3``: :func:`_quartic`), so
    ``z = lambda + 1/lambda`` solves ``p0 z^2 + p1 z + p2 - 2 p0 = 0``; each ``z`` gives a pair
    ``lambda, 1/lambda`` and :func:`_wave_vectors` its two waves.

    Returns
    -------
    multipliers : ndarray of complex, shape (4, n)
    vectors : ndarray of complex, shape (4, 4, n)
        Unit port vectors ``[a1, a2, b1, b2]`` (axis 0) of the waves ``[right 1, right 2,
        left 1, left 2]`` (axis 1), the least attenuated pair first.
    """
    s = cell.scattering
    n = s.shape[-1]
    p0, p1, p2, p3, p4 = _quartic(s)
    a0 = (p0 + p4) / 2
    z = transfer.quadratic_roots(a0, (p1 + p3) / 2, p2 - 2 * a0)  # (n, 2)
    lam_r = transfer.outgoing_root(z.T)  # (2, n), |lambda| <= 1
    # the least attenuated pair first
    lam_r = np.where(_abs2(lam_r[1]) > _abs2(lam_r[0]), lam_r[::-1], lam_r)
    lam = np.concatenate([lam_r, 1 / lam_r])  # (4, n)
    vec, doubtful = _wave_vectors(s, lam_r, cell.radiation)  # (4, 4 waves, n), (2 pairs, n)
    # unit columns, the four waves at once
    size2 = np.sum(_abs2(vec), axis=0)  # (4 waves, n)
    vec *= 1 / np.sqrt(np.where(size2 > 0, size2, 1.0))

    # a mode that radiates nothing (C_m = 0: beta1 at the cut-off of a lossless rail) keeps
    # its free waves as a Floquet pair, with multipliers exp(-+gamma_m P)
    decoupled = np.zeros((2, n), dtype=bool)
    silent = cell.radiation == 0  # (2 modes, n)
    for i in np.flatnonzero(silent.any(axis=0)):
        for m in np.flatnonzero(silent[:, i]):
            free = np.exp(-cell.gamma[m, i] * cell.period)
            j = int(np.argmin(np.abs(lam[:2, i] - free)))
            lam[j, i], lam[j + 2, i] = free, 1 / free
            vec[:, j, i] = np.eye(4)[m]
            vec[:, j + 2, i] = np.eye(4)[m + 2]
            decoupled[j, i] = True
            doubtful[j, i] = False

    # | |lambda| - 1 | < PROPAGATING_TOLERANCE, on |lambda|^2 (no square root)
    modulus2 = _abs2(lam[:2])
    near = (modulus2 > (1 - PROPAGATING_TOLERANCE) ** 2) & (
        modulus2 < (1 + PROPAGATING_TOLERANCE) ** 2
    )
    undamped = near & ~decoupled
    if undamped.any():
        rows = np.flatnonzero(undamped.any(axis=0))
        flux = _wave_power(rail, cell, rows, np.moveaxis(vec[:, :2, rows], -1, 0))  # (r, 2)
        for j in range(2):
            r = rows[undamped[j, rows] & (flux[:, j] < 0)]
            lam[j, r], lam[j + 2, r] = lam[j + 2, r], lam[j, r].copy()
            right = vec[:, j, r].copy()
            vec[:, j, r] = vec[:, j + 2, r]
            vec[:, j + 2, r] = right

    bad = np.any(doubtful, axis=0) | ~np.all(np.isfinite(vec), axis=(0, 1))
    if bad.any():
        rows = np.flatnonzero(bad)
        lam_b, vec_b = _wave_eig_lapack(rail, cell, rows)
        lam[:, rows], vec[:, :, rows] = lam_b.T, np.moveaxis(vec_b, 0, -1)
    # the least attenuated pair first (again: a swap for power flow or a redone frequency)
    swap = np.flatnonzero(_abs2(lam[1]) > _abs2(lam[0]))
    if swap.size:
        for j, k in ((0, 1), (2, 3)):
            lam[j, swap], lam[k, swap] = lam[k, swap], lam[j, swap].copy()
            first = vec[:, j, swap].copy()
            vec[:, j, swap] = vec[:, k, swap]
            vec[:, k, swap] = first
    return lam, vec


def _wave_eig_lapack(
    rail: RailProperties, cell: _WaveCell, rows: IntArray
) -> tuple[ComplexArray, ComplexArray]:
    """The pencil ``Q0 u = -lambda Q1 u`` by QZ (LAPACK), frequency by frequency."""
    import scipy.linalg  # imported here: the command line starts faster

    eye = np.eye(2, dtype=np.complex128)
    lam = np.empty((rows.size, 4), dtype=np.complex128)
    vec = np.empty((rows.size, 4, 4), dtype=np.complex128)
    for i, row in enumerate(rows):
        s = cell.scattering[:, :, row]
        q0 = np.zeros((4, 4), dtype=np.complex128)
        q1 = np.zeros((4, 4), dtype=np.complex128)
        q0[:2, :2], q0[2:, :2], q0[2:, 2:] = s[:2, :2], s[2:, :2], -eye
        q1[:2, :2], q1[:2, 2:], q1[2:, 2:] = -eye, s[:2, 2:], s[2:, 2:]
        lam[i], vec[i] = scipy.linalg.eig(q0, -q1)
    vec = transfer.normalise_columns(vec)
    return transfer.classify(lam, vec, _wave_power(rail, cell, rows, vec))


def floquet_waves(rail: RailProperties, cell: Cell) -> FloquetWaves:
    """Floquet multipliers and waves of a cell (wave-basis formulation, periodic.md).

    Accurate where the wave basis is (:mod:`trackdecay.periodic`); :func:`solve_floquet` switches to
    the state basis below :data:`STATE_BASIS_LIMIT`.

    Returns
    -------
    FloquetWaves
        ``multipliers`` shape (n_freq, 4), ``amplitudes`` shape (n_freq, 4, 4).
    """
    fast = _WaveCell(
        cell.omega,
        cell.period,
        cell.positions,
        np.ascontiguousarray(cell.gamma.T),
        np.ascontiguousarray(cell.radiation.T),
        np.moveaxis(cell.admittance, 0, -1),
        np.moveaxis(cell.to_left, 0, -1),
        np.moveaxis(cell.to_right, 0, -1),
        np.ascontiguousarray(np.moveaxis(cell.scattering, 0, -1)),
    )
    lam, vec = _wave_eig(rail, fast)
    return FloquetWaves(np.ascontiguousarray(lam.T), np.ascontiguousarray(np.moveaxis(vec, -1, 0)))


def floquet_states(rail: RailProperties, omega: ArrayLike, waves: FloquetWaves) -> ComplexArray:
    """State vectors ``[w, theta, M, Q]`` of wave-basis Floquet waves at the cell's left port.

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, 4)
        Column ``j`` is the state of wave ``j`` (same order as ``waves.multipliers``).
    """
    _, phi = free_wave_basis(rail, omega)
    return np.asarray(phi @ waves.amplitudes, dtype=np.complex128)
