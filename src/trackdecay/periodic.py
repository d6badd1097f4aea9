"""Exact solution of the infinite periodic track: Floquet waves (spec/periodic.md).

State vector and sign convention (written once, used everywhere in this module)
-------------------------------------------------------------------------------
At a rail section the state is ``s = [w, theta, M, Q]``:

* ``w`` displacement [m], positive along the applied force;
* ``theta`` cross-section rotation [rad];
* ``M = E I theta'`` bending moment [N m];
* ``Q = kappa G S (w' - theta)`` shear force [N].

With the beam equations of :mod:`trackdecay.timoshenko` the free rail obeys ``s' = A s``::

    w'     = theta + Q / (kappa G S)
    theta' = M / (E I)
    M'     = -Q - rho I omega^2 theta
    Q'     = -rho S omega^2 w - q

so a point load ``P`` in the ``+w`` direction makes ``Q`` jump by ``-P`` (``w, theta, M``
continuous). An attachment of dynamic stiffness ``k`` pushes back with ``-k w``: ``Q`` jumps by
``+k w``. The time-averaged power flowing towards ``+x`` is
``-omega/2 Im(Q conj(w) + M conj(theta))``.

Free waves
----------
The four free waves are ``exp(eps x)`` with ``eps`` in ``[-beta1, -i beta2, +beta1, +i beta2]``
(the first two decay / travel towards ``+x``). Each is normalised to ``w = 1``; its state is
``[1, r, E I eps r, kappa G S (eps - r)]`` with ``r = eps + rho omega^2 / (kappa G eps)``
(:func:`trackdecay.timoshenko.wave_rotation_factor`). The free-rail Green's function is
``g_T(r) = C1 exp(-beta1 |r|) + C2 exp(-i beta2 |r|)``: a point force radiates the amplitudes
``(C1, C2)`` per newton into both directions.

Two formulations
----------------
1. Transfer matrices on the state vector (:func:`segment_transfer`, :func:`attachment_jump`,
   :func:`cell_transfer`). Exact, but a segment of length ``l`` carries ``exp(+beta1 l)``:
   over long periods the small Floquet multipliers lose relative accuracy. Kept as the
   textbook form and an independent check.
2. The wave basis (used by the solver). Inside a cell the field is an incoming free-rail
   solution (right-going amplitudes ``a`` at the cell's left end, left-going ``d`` at its
   right end) plus the waves radiated by the attachments, exactly as in the truncated
   solver (model.md §5) but over one cell only. Every exponential is ``exp(-gamma r)`` with
   ``r >= 0``: nothing grows. The cell's scattering matrix ``S`` and the Floquet condition
   give a pencil ``A u = lambda B u`` on the port amplitudes ``u = [a, b]``; the Moebius
   transform ``M = (A + B)^-1 B`` has eigenvalues ``nu = 1 / (lambda + 1)``, which come in
   pairs ``nu, 1 - nu`` (``lambda, 1/lambda``). ``N = M - I/2`` therefore has eigenvalues
   ``+-s`` with ``lambda = (1 - 2 s) / (1 + 2 s)``: ``Re s > 0`` is a wave decaying towards
   ``+x``. The two ``s^2`` follow in closed form from ``tr N^2`` and ``det N`` and the
   eigenvectors from the adjugate (Faddeev-LeVerrier), all vectorised over frequency: no
   per-frequency LAPACK ``eig`` call. Multipliers come out with an absolute error of about
   1e-12 at most (a 6 m period at 2.5 kHz: principal wave to 1e-14 relative against 60-digit
   mpmath, where the raw ``T_cell`` loses the small multiplier entirely; an 11-bay cell with
   stiff pads and dampers at 300 Hz: 1.8e-12 absolute). Multipliers below about 1e-10
   therefore have only a few correct digits, which changes their ``mu`` by less than 1e-4
   relative and the field by less than 1e-8 (multi-bay cells against the one-bay cell).

Everything is vectorised over frequency (leading axis ``n_freq``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.timoshenko import RailProperties, green_coefficients, wave_rotation_factor

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]

#: ``|ln|lambda||`` below which a Floquet wave counts as undamped (direction from power flow).
PROPAGATING_TOLERANCE = 1e-9
#: ``|s|`` above which the Moebius shift ``-1`` is swapped for ``+1`` (``lambda`` near -1).
SHIFT_LIMIT = 1e3
#: Frequencies per block in :func:`field` (bounds the memory of the work arrays).
FIELD_BLOCK = 64


# --------------------------------------------------------------------------------------------
# Layer 1a: state-vector transfer matrices (textbook form)
# --------------------------------------------------------------------------------------------


def wave_exponents(rail: RailProperties, omega: ArrayLike) -> ComplexArray:
    """Exponents ``eps`` of the free waves ``exp(eps x)``.

    Returns
    -------
    ndarray of complex, shape (n_freq, 4) [1/m]
        ``[-beta1, -i beta2, +beta1, +i beta2]``: the first two decay towards ``+x``.
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    _, _, beta1, beta2 = green_coefficients(rail, w)
    gamma = np.stack([beta1, 1j * beta2], axis=-1)
    return np.concatenate([-gamma, gamma], axis=-1)


def wave_states(rail: RailProperties, omega: ArrayLike, exponents: ArrayLike) -> ComplexArray:
    """State vectors ``[w, theta, M, Q]`` of free waves ``exp(eps x)`` normalised to ``w = 1``.

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s].
    exponents : array_like, shape (n_freq, n)
        Wave exponents ``eps`` [1/m].

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, n)
        Column ``j`` is the state of wave ``j`` [m, rad, N m, N per m of displacement].
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    eps = np.asarray(exponents, dtype=np.complex128)
    # theta = (eps + rho omega^2 / (kappa G eps)) w   (model.md §2)
    r = wave_rotation_factor(rail, w[:, None], eps)
    return np.stack(
        [np.ones_like(eps), r, rail.bending_stiffness * eps * r, rail.shear_stiffness * (eps - r)],
        axis=1,
    )


def free_wave_basis(rail: RailProperties, omega: ArrayLike) -> tuple[ComplexArray, ComplexArray]:
    """Exponents and state matrix of the four free waves.

    Returns
    -------
    exponents : ndarray of complex, shape (n_freq, 4) [1/m]
    states : ndarray of complex, shape (n_freq, 4, 4)
        ``states[:, :, j]`` is the state of wave ``j`` (``w = 1``).
    """
    eps = wave_exponents(rail, omega)
    return eps, wave_states(rail, omega, eps)


def segment_transfer(rail: RailProperties, omega: ArrayLike, length: float) -> ComplexArray:
    """Transfer matrix of a free rail segment: ``s(x + l) = T s(x)`` (periodic.md).

    ``T = Phi diag(exp(eps l)) Phi^-1`` from the four free waves (not a matrix exponential).
    Entries grow like ``exp(beta1 l)``.

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, 4)
    """
    eps, phi = free_wave_basis(rail, omega)
    scaled = phi * np.exp(eps * float(length))[:, None, :]
    # T = (Phi E) Phi^-1, i.e. T^T = Phi^-T (Phi E)^T
    return np.swapaxes(np.linalg.solve(np.swapaxes(phi, 1, 2), np.swapaxes(scaled, 1, 2)), 1, 2)


def attachment_jump(stiffness: ArrayLike) -> ComplexArray:
    """Jump matrix of a point attachment: ``s+ = J s-``, ``Q+ = Q- + k w`` (periodic.md).

    Parameters
    ----------
    stiffness : array_like, shape (n_freq,)
        Dynamic stiffness ``k`` [N/m].

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, 4)
    """
    k = np.atleast_1d(np.asarray(stiffness, dtype=np.complex128))
    jump = np.broadcast_to(np.eye(4, dtype=np.complex128), (k.size, 4, 4)).copy()
    jump[:, 3, 0] = k
    return jump


def _check_cell(
    positions: ArrayLike, stiffness: ArrayLike, period: float, n_freq: int
) -> tuple[FloatArray, ComplexArray]:
    p = np.atleast_1d(np.asarray(positions, dtype=np.float64))
    k = np.asarray(stiffness, dtype=np.complex128)
    if k.ndim == 1:
        k = k[:, None]
    if p.ndim != 1 or k.shape != (n_freq, p.size):
        raise ValueError(
            f"positions (n_att,) and stiffness (n_freq, n_att) = {(n_freq, p.size)} expected, "
            f"got {p.shape} and {k.shape}"
        )
    if not period > 0 or np.any(p < 0) or np.any(p >= period) or np.any(np.diff(p) < 0):
        raise ValueError(f"positions must be sorted and within [0, {period:g}) m, got {p}")
    return p, k


def cell_transfer(
    rail: RailProperties,
    omega: ArrayLike,
    positions: ArrayLike,
    stiffness: ArrayLike,
    period: float,
) -> ComplexArray:
    """Transfer matrix of one period from ``x = 0`` to ``x = period`` (periodic.md).

    ``T_cell = T_b(P - p_n) J_n ... T_b(p_2 - p_1) J_1 T_b(p_1)`` for attachments at sorted
    positions ``p_j`` in ``[0, P)`` (an attachment at 0 acts just after the left end).

    Parameters
    ----------
    positions : array_like, shape (n_att,)
        Attachment positions within the cell [m].
    stiffness : array_like, shape (n_freq, n_att)
        Their dynamic stiffnesses [N/m].
    period : float
        Cell length [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, 4)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    p, k = _check_cell(positions, stiffness, period, w.size)
    edges = np.concatenate([[0.0], p, [period]])
    total = segment_transfer(rail, w, edges[1] - edges[0])
    for j in range(p.size):
        total = attachment_jump(k[:, j]) @ total
        total = segment_transfer(rail, w, edges[j + 2] - edges[j + 1]) @ total
    return total


def power_flow(omega: ArrayLike, states: ArrayLike) -> FloatArray:
    """Time-averaged power towards ``+x`` of states ``[w, theta, M, Q]`` [W per unit^2].

    ``P = -omega/2 Im(Q conj(w) + M conj(theta))`` (derived in the module docstring).

    Parameters
    ----------
    omega : array_like, shape (n_freq,)
    states : array_like, shape (n_freq, 4, n)

    Returns
    -------
    ndarray of float, shape (n_freq, n)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    s = np.asarray(states, dtype=np.complex128)
    flux = -0.5 * w[:, None] * np.imag(s[:, 3] * np.conj(s[:, 0]) + s[:, 2] * np.conj(s[:, 1]))
    return np.asarray(flux, dtype=np.float64)


# --------------------------------------------------------------------------------------------
# Layer 1b: wave-basis (scattering) formulation of one cell
# --------------------------------------------------------------------------------------------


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
    p, k = _check_cell(positions, stiffness, float(period), w.size)
    c1, c2, beta1, beta2 = green_coefficients(rail, w)
    gamma = np.stack([beta1, 1j * beta2], axis=-1)  # (n_freq, 2)
    radiation = np.stack([c1, c2], axis=-1)
    n_att = p.size
    # g_T(p_i - p_j) = sum_m C_m exp(-gamma_m |p_i - p_j|)   (model.md §2)
    dist = np.abs(p[:, None] - p[None, :])
    green = np.einsum("fm,fijm->fij", radiation, np.exp(-gamma[:, None, None, :] * dist[..., None]))
    eye = np.eye(n_att, dtype=np.complex128)
    # Y = (I + K G)^-1 K: forces on the rail F = -Y u_inc  (model.md §5 within one cell)
    admittance = np.asarray(
        np.linalg.solve(eye + k[:, :, None] * green, k[:, :, None] * eye), dtype=np.complex128
    )
    to_left = np.exp(-gamma[:, None, :] * p[None, :, None])
    to_right = np.exp(-gamma[:, None, :] * (period - p)[None, :, None])
    decay = np.exp(-gamma * period)  # (n_freq, 2)
    # outgoing amplitudes: a(P) = E a + C UP^T F,  b(0) = E d + C U0^T F,  F = -Y (U0 a + UP d)
    # [a(P); b(0)] = diag(E, E) [a; d] - diag(C, C) [UP^T; U0^T] Y [U0, UP] [a; d]
    ports = np.concatenate([to_left, to_right], axis=-1)  # [U0, UP], (n_freq, n_att, 4)
    outgoing = np.concatenate([to_right, to_left], axis=-1)  # [UP, U0]
    s = np.swapaxes(outgoing, 1, 2) @ (admittance @ ports)  # (n_freq, 4, 4)
    s *= -np.concatenate([radiation, radiation], axis=-1)[:, :, None]
    idx = np.arange(4)
    s[:, idx, idx] += np.concatenate([decay, decay], axis=-1)
    return Cell(w, float(period), p, k, gamma, radiation, admittance, to_left, to_right, s)


def _pencil(scattering: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Floquet pencil ``A u = lambda B u`` on port amplitudes ``u = [a(0); b(0)]``.

    With ``a(P) = lambda a(0)`` and ``b(P) = lambda b(0)``:
    ``S11 a + lambda S12 b = lambda a`` and ``S21 a + lambda S22 b = b``.
    """
    n = scattering.shape[0]
    eye = np.eye(2, dtype=np.complex128)
    a = np.zeros((n, 4, 4), dtype=np.complex128)
    b = np.zeros((n, 4, 4), dtype=np.complex128)
    a[:, :2, :2] = scattering[:, :2, :2]
    a[:, 2:, :2] = scattering[:, 2:, :2]
    a[:, 2:, 2:] = -eye
    b[:, :2, :2] = eye
    b[:, :2, 2:] = -scattering[:, :2, 2:]
    b[:, 2:, 2:] = -scattering[:, 2:, 2:]
    return a, b


def _trace(x: ComplexArray) -> ComplexArray:
    idx = np.arange(x.shape[-1])
    return np.asarray(x[..., idx, idx].sum(axis=-1), dtype=np.complex128)


def _det4(x: ComplexArray) -> ComplexArray:
    """Determinant of a stack of 4x4 matrices by Laplace expansion on the first two rows."""

    def minor(r: int, i: int, j: int) -> ComplexArray:
        return np.asarray(x[:, r, i] * x[:, r + 1, j] - x[:, r, j] * x[:, r + 1, i])

    return (
        minor(0, 0, 1) * minor(2, 2, 3)
        - minor(0, 0, 2) * minor(2, 1, 3)
        + minor(0, 0, 3) * minor(2, 1, 2)
        + minor(0, 1, 2) * minor(2, 0, 3)
        - minor(0, 1, 3) * minor(2, 0, 2)
        + minor(0, 2, 3) * minor(2, 0, 1)
    )


def _symmetric_eig(n_mat: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """Eigenvalues ``[s1, s2, -s1, -s2]`` (``Re s >= 0``) and eigenvectors of ``N``.

    ``N`` (shape (n, 4, 4)) has eigenvalues in pairs ``+-s``. Characteristic polynomial
    ``x^4 - e1 x^3 + e2 x^2 - e3 x + e4`` (``e1 = e3 = 0`` in exact arithmetic), so
    ``s^2`` solves ``y^2 + e2 y + e4 = 0``. Eigenvectors are columns of
    ``adj(s I - N) = s^3 I + s^2 B2 + s B1 + B0`` (Faddeev-LeVerrier).
    """
    n2 = n_mat @ n_mat
    n3 = n2 @ n_mat
    p1, p2, p3 = _trace(n_mat), _trace(n2), _trace(n3)
    e1 = p1
    e2 = (p1 * p1 - p2) / 2
    e3 = (p1**3 - 3 * p1 * p2 + 2 * p3) / 6
    e4 = _det4(n_mat)
    root = np.sqrt(e2 * e2 - 4 * e4)
    root = np.where((np.conj(e2) * root).real < 0, -root, root)
    q = -(e2 + root) / 2
    safe = np.abs(q) > 0
    y1 = q
    y2 = np.where(safe, e4 / np.where(safe, q, 1), 0)
    s = np.sqrt(np.stack([y1, y2], axis=-1))  # principal root: Re s >= 0
    values = np.concatenate([s, -s], axis=-1)  # (n, 4)
    eye = np.eye(4, dtype=np.complex128)
    b2 = n_mat - e1[:, None, None] * eye
    b1 = n2 - e1[:, None, None] * n_mat + e2[:, None, None] * eye
    b0 = n3 - e1[:, None, None] * n2 + e2[:, None, None] * n_mat - e3[:, None, None] * eye
    v = values[:, :, None, None]
    adj = v * eye + b2[:, None]  # Horner: ((s I + B2) s + B1) s + B0, shape (n, 4, 4, 4)
    adj = adj * v + b1[:, None]
    adj = adj * v + b0[:, None]
    norms = np.sum(adj.real**2 + adj.imag**2, axis=-2)  # column norms, (n, 4 eig, 4 col)
    best = np.argmax(norms, axis=-1)
    vectors = np.take_along_axis(adj, best[:, :, None, None], axis=-1)[..., 0]  # (n, 4, 4)
    vectors = vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)
    return values, np.swapaxes(vectors, 1, 2)


@dataclass(frozen=True)
class FloquetWaves:
    """The four Floquet waves of a cell, columns ``[right 1, right 2, left 1, left 2]``.

    Right waves decay (or carry power) towards ``+x``; they are sorted by ``Re(mu)``, and
    left wave ``j`` is the partner of right wave ``j`` (``lambda_left = 1 / lambda_right``).
    """

    multipliers: ComplexArray
    """``lambda`` per cell, ``u(x + P) = lambda u(x)``, shape (n_freq, 4)."""
    amplitudes: ComplexArray
    """Port wave amplitudes ``[a1, a2, b1, b2]`` of each wave (columns), shape (n_freq, 4, 4)."""

    @property
    def propagation_constants(self) -> ComplexArray:
        """``mu = -ln(lambda)`` per cell of the two right waves, shape (n_freq, 2).

        ``Im(mu)`` is in ``(-pi, pi]`` (first Brillouin zone).
        """
        lam = self.multipliers[:, :2]
        tiny = np.finfo(float).tiny
        return np.asarray(
            -(np.log(np.maximum(np.abs(lam), tiny)) + 1j * np.angle(lam)), dtype=np.complex128
        )


def floquet_waves(rail: RailProperties, cell: Cell) -> FloquetWaves:
    """Floquet multipliers and waves of a cell (wave-basis formulation, periodic.md).

    Returns
    -------
    FloquetWaves
        ``multipliers`` shape (n_freq, 4), ``amplitudes`` shape (n_freq, 4, 4).
    """
    a_mat, b_mat = _pencil(cell.scattering)
    n_freq = a_mat.shape[0]
    eye = np.eye(4, dtype=np.complex128)
    # Moebius shift sigma = -1 first; where a multiplier lies near -1 (|s| large, M nearly
    # singular) retry with sigma = +1, i.e. the shift -1 applied to the pencil (A, -B) whose
    # multipliers are -lambda. ``sign`` records which was used per frequency.
    sign = np.ones(n_freq)
    values = np.empty((n_freq, 4), dtype=np.complex128)
    vectors = np.empty((n_freq, 4, 4), dtype=np.complex128)
    todo = np.arange(n_freq)
    for attempt in (1.0, -1.0):
        # pencil A u = lam' B' u with B' = attempt B, lam = attempt lam'; Moebius shift -1:
        # M = (A + B')^-1 B' has eigenvalues 1 / (lam' + 1) in pairs nu, 1 - nu.
        bb = attempt * b_mat[todo]
        m_mat = np.linalg.solve(a_mat[todo] + bb, bb)
        vals, vecs = _symmetric_eig(m_mat - 0.5 * eye)
        values[todo], vectors[todo], sign[todo] = vals, vecs, attempt
        big = np.max(np.abs(vals), axis=-1) > SHIFT_LIMIT
        if attempt < 0 or not big.any():
            break
        todo = todo[big]
    # lambda' = (1 - 2 s) / (1 + 2 s)
    lam = sign[:, None] * (1 - 2 * values) / (1 + 2 * values)
    # undamped propagating pairs: direction from the power flow of the first member
    ln_mod = np.log(np.maximum(np.abs(lam[:, :2]), np.finfo(float).tiny))
    undamped = np.abs(ln_mod) < PROPAGATING_TOLERANCE
    if undamped.any():
        _, phi = free_wave_basis(rail, cell.omega)
        flux = power_flow(cell.omega, phi @ vectors[:, :, :2])
        swap = undamped & (flux < 0)
        for j in range(2):
            rows = np.flatnonzero(swap[:, j])
            lam[rows, j], lam[rows, j + 2] = lam[rows, j + 2], lam[rows, j].copy()
            col_r = vectors[rows, :, j].copy()
            vectors[rows, :, j] = vectors[rows, :, j + 2]
            vectors[rows, :, j + 2] = col_r
    # principal (least attenuated) right wave first
    order = np.argsort(-np.abs(lam[:, :2]), axis=-1, kind="stable")
    order = np.concatenate([order, order + 2], axis=-1)
    lam = np.take_along_axis(lam, order, axis=-1)
    vectors = np.take_along_axis(vectors, order[:, None, :], axis=-1)
    return FloquetWaves(lam, vectors)


def floquet_states(rail: RailProperties, omega: ArrayLike, waves: FloquetWaves) -> ComplexArray:
    """State vectors ``[w, theta, M, Q]`` of the Floquet waves at the cell's left port.

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, 4)
        Column ``j`` is the state of wave ``j`` (same order as ``waves.multipliers``).
    """
    _, phi = free_wave_basis(rail, omega)
    return np.asarray(phi @ waves.amplitudes, dtype=np.complex128)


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
    """Response of the infinite periodic track to a unit force at the cell's left port.

    The cell here starts at the force: attachments are measured from ``x_F``.
    """

    cell: Cell
    waves: FloquetWaves
    coefficients: ComplexArray
    """Amplitude of each Floquet wave [m/N per unit amplitude], shape (n_freq, 4):
    right waves for ``x >= x_F``, left waves for ``x < x_F``."""

    @property
    def receptance(self) -> ComplexArray:
        """Point receptance ``w(x_F) / F`` [m/N], shape (n_freq,)."""
        u = self.waves.amplitudes[:, :, :2] @ self.coefficients[:, :2, None]
        return np.asarray(np.sum(u[:, :, 0], axis=-1), dtype=np.complex128)

    @cached_property
    def segments(self) -> tuple[ComplexArray, ComplexArray]:
        """Segment amplitudes of the unit Floquet waves, computed on first use.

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
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    p = np.atleast_1d(np.asarray(positions, dtype=np.float64))
    k = np.asarray(stiffness, dtype=np.complex128)
    if k.ndim == 1:
        k = k[:, None]
    period = float(period)
    # the cell starts at the force: offsets in [0, P); an attachment under the force sits at 0
    rel = np.mod(p - float(force_position), period)
    rel = np.where(rel >= period * (1 - 1e-12), 0.0, rel)
    order = np.argsort(rel, kind="stable")
    cell = build_cell(rail, w, rel[order], k[:, order], period)
    waves = floquet_waves(rail, cell)
    vec = waves.amplitudes
    # jump at the force: a(x_F+) = a(x_F-) + C, b(x_F-) = b(x_F+) + C  (radiated waves)
    # u+ = V_R c_R, u- = V_L c_L:  [V_R, -V_L] [c_R; c_L] = [C; -C]
    jump = np.concatenate([cell.radiation, -cell.radiation], axis=-1)
    system = vec.copy()
    system[:, :, 2:] *= -1
    coefficients = np.asarray(np.linalg.solve(system, jump[..., None])[..., 0], np.complex128)
    return PointResponse(cell, waves, coefficients)


def field(response: PointResponse, distance: ArrayLike) -> ComplexArray:
    """Rail displacement per unit force at ``x = x_F + distance`` (periodic.md).

    The cell index ``n = floor(distance / P)`` enters only through ``lambda^n``: the cost
    does not depend on the distance.

    Parameters
    ----------
    response : PointResponse
    distance : array_like, shape (n_x,)
        Signed distance from the force [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, n_x) [m/N]
    """
    cell = response.cell
    d = np.atleast_1d(np.asarray(distance, dtype=np.float64))
    period = cell.period
    n_cell = np.floor(d / period)
    xi = d - n_cell * period
    xi = np.clip(xi, 0.0, period)
    n_cell = n_cell.astype(np.int64)
    seg = np.searchsorted(cell.positions, xi, side="right")
    edges = np.concatenate([[0.0], cell.positions, [period]])
    from_left = xi - edges[seg]
    from_right = np.maximum(edges[seg + 1] - xi, 0.0)
    ahead = n_cell >= 0
    # Right waves in cell n >= 0: lambda^n; left waves in cell n <= -1: lambda^(n + 1)
    power = np.where(ahead, n_cell, n_cell + 1)
    keys = np.stack([power, seg, ahead.astype(np.int64)], axis=-1)
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    lam = response.waves.multipliers
    right_segments, left_segments = response.segments
    log_lam = np.log(np.maximum(np.abs(lam), np.finfo(float).tiny)) + 1j * np.angle(lam)
    out = np.empty((lam.shape[0], d.size), dtype=np.complex128)
    u_pow, u_seg, u_ahead = uniq[:, 0], uniq[:, 1], uniq[:, 2].astype(bool)
    used = np.where(u_ahead[:, None], [True, True, False, False], [False, False, True, True])
    for start in range(0, lam.shape[0], FIELD_BLOCK):
        b = slice(start, min(start + FIELD_BLOCK, lam.shape[0]))
        coef = response.coefficients[b]  # (nb, 4)
        # weight of each wave at each unique (power, segment, side): c_k lambda_k^n
        # only the right waves (0, 1) ahead of the force and the left waves (2, 3) behind it
        # are used: the others would grow with |n| and overflow far from the force
        expo = np.where(
            used[None] & (u_pow[None, :, None] != 0),
            u_pow[None, :, None] * log_lam[b][:, None],
            0,
        )
        weight = coef[:, None, :] * np.exp(expo)  # (nb, n_u, 4)
        seg_r = right_segments[b][:, u_seg]  # (nb, n_u, 4 amp, 2 wave)
        seg_l = left_segments[b][:, u_seg]
        table = np.where(
            u_ahead[None, :, None],
            np.einsum("fuaw,fuw->fua", seg_r, weight[:, :, :2]),
            np.einsum("fuaw,fuw->fua", seg_l, weight[:, :, 2:]),
        )  # (nb, n_u, 4): [right-going m=1,2 at left end; left-going m=1,2 at right end]
        g = cell.gamma[b]
        t = table[:, inverse]  # (nb, n_x, 4)
        out[b] = (
            t[:, :, 0] * np.exp(-g[:, 0, None] * from_left)
            + t[:, :, 1] * np.exp(-g[:, 1, None] * from_left)
            + t[:, :, 2] * np.exp(-g[:, 0, None] * from_right)
            + t[:, :, 3] * np.exp(-g[:, 1, None] * from_right)
        )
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
