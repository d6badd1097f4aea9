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

Reciprocity form and the force response
---------------------------------------
For any two solutions ``s, t`` with no force between the sections compared::

    Omega(s, t) = w_s Q_t - Q_s w_t + theta_s M_t - M_s theta_t

does not depend on ``x``: ``d Omega / dx = 0`` follows from ``s' = A s`` term by term, and an
attachment adds ``k (w_s w_t - w_s w_t) = 0``. There is no complex conjugate, so it holds with
lossy moduli and stiffnesses (the cell transfer matrix is symplectic). Two Floquet waves with
multipliers ``lambda_i lambda_j != 1`` are therefore ``Omega``-orthogonal, and a unit force at
``xi``, ``s(xi+) - s(xi-) = [0, 0, 0, -1]``, excites the pair ``j`` (right wave ``R_j``, its
partner left wave ``L_j`` with ``lambda_Lj = 1 / lambda_Rj``) with the amplitudes
``c_Rj = -w_Lj(xi) / N_j`` and ``c_Lj = -w_Rj(xi) / N_j``, ``N_j = Omega(L_j, R_j)``. The
transfer receptance is::

    G(x, xi) = -sum_j w_Rj(max(x, xi)) w_Lj(min(x, xi)) / N_j

symmetric in ``x, xi`` (reciprocity by construction), with no linear system per force
position: the Floquet waves of a track on a frequency grid are solved once
(:func:`solve_floquet`) and serve every force position (:func:`point_response`). This is the
symplectic orthogonality of the waves of repetitive structures (W. X. Zhong and
F. W. Williams, J. Sound Vib. 181 (1995) 485-501); the derivation above is self-contained.

Free waves
----------
The four free waves are ``exp(eps x)`` with ``eps`` in ``[-beta1, -i beta2, +beta1, +i beta2]``
(the first two decay / travel towards ``+x``). Each is normalised to ``w = 1``; its state is
``[1, r, E I eps r, kappa G S (eps - r)]`` with ``r = eps + rho omega^2 / (kappa G eps)``
(:func:`trackdecay.timoshenko.wave_rotation_factor`). The free-rail Green's function is
``g_T(r) = C1 exp(-beta1 |r|) + C2 exp(-i beta2 |r|)``: a point force radiates the amplitudes
``(C1, C2)`` per newton into both directions. In these amplitudes
``Omega(u, u') = sum_m (a_m b'_m - b_m a'_m) / C_m`` (``a`` the ``+x``, ``b`` the ``-x`` wave of
mode ``m``).

Two bases and the switch between them
-------------------------------------
1. The wave basis (:func:`build_cell`, :func:`floquet_waves`). Inside a cell the field is an
   incoming free-rail solution (right-going amplitudes ``a`` at the cell's left end,
   left-going ``d`` at its right end) plus the waves radiated by the attachments, exactly as
   in the truncated solver (model.md §5) but over one cell only. Every exponential is
   ``exp(-gamma r)`` with ``r >= 0``: nothing grows, however long the period or high the
   frequency. The cell's scattering matrix ``S`` and the Floquet condition give a pencil
   ``Q(lambda) u = 0`` on the port amplitudes ``u = [a, b]``; ``det Q`` is a palindromic
   quartic whose coefficients are principal minors of ``S``, so ``z = lambda + 1/lambda``
   solves a quadratic, and each wave follows from a 2x2 Schur complement: closed forms,
   vectorised over frequency (a frequency where the reduced 2x2 system is not singular to
   :data:`trackdecay.transfer.RESIDUAL_TOLERANCE`, or a wave passes a cell unscattered, is
   redone by LAPACK's QZ). Against 60-digit mpmath on a 6 m period (three 2 m bays with
   dampers) at 1 and 2.5 kHz, where the raw ``T_cell`` loses the small multiplier
   entirely: principal multiplier to 1e-14 relative, the secondary one (1e-11 ... 1e-14) to
   1e-21 absolute. As ``omega -> 0`` this basis degenerates: the four exponents tend to 0
   together, ``C ~ omega^-3/2``, and the field becomes a small difference of large wave
   amplitudes (on one bay 3e-12 at ``max|beta| P = 0.05``, about ``(max|beta| P)^-3``
   times 1e-16; the more attachments a period holds, the faster it grows).
2. The state basis (:mod:`trackdecay.transfer`): ``exp(A l)`` by Cayley-Hamilton from the
   double eigenvalues ``beta1^2, -beta2^2`` of ``A^2``, series of entire functions for small
   arguments: exact and conditioned as ``omega -> 0``, where it tends to the static beam
   (1e-4 Hz: the exact static beam on springs to 4e-12), but a cell's transfer matrix spans
   ``exp(|beta| P)`` and the attenuation between its supports.

:func:`solve_floquet` uses the state basis where ``max(|beta1|, |beta2|) P`` is at most
:func:`state_basis_size` (0.25 for one bay, up to 2 for nine attachments or more) and the
wave basis elsewhere; ``benchmarks/periodic_bases.py`` measures both against the one-bay
description of the same track: 3e-11 or better at every frequency for cells of up to 5
bays with dampers, and the two agree to 1e-11 around the switch
(``tests/test_periodic_static.py``). A 10-bay cell keeps 2e-8 below ``max|beta| P = 2``,
where neither basis does better.

Evaluating a strongly attenuated wave far from where it is normalised is a small
difference of large terms too (the propagating parts radiated by many attachments cancel):
each wave is normalised where it is largest in cell 0, a force at the cell's origin uses the
waves' port vectors directly, and a force inside the cell whose waves would grow by more
than :data:`TRANSPORT_LIMIT` on the way (a long cell at high frequency) is answered by
solving the cell again starting at the force.

Timoshenko cut-off
------------------
At ``f_c`` with a lossless rail ``beta1 = 0`` and ``C1 = 0``: the ``beta1`` waves neither
radiate from the force nor scatter into themselves at the attachments. Their Floquet pair has
``lambda = 1`` twice and ``N = inf``, so it carries no response, which is the limit
``f -> f_c`` of the general case (the response is continuous, with a square-root cusp: the
``beta1`` amplitude ``C1`` grows as ``sqrt(|f - f_c|)``). The ``C_m = 0`` terms of ``Omega``
are dropped for the other waves, whose ``beta1`` content is zero.

Array layout: the public arrays have the frequency as leading axis; internally the wave basis
keeps it last (contiguous per-frequency scalars for the closed forms).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import transfer
from trackdecay.timoshenko import RailProperties, green_coefficients, wave_rotation_factor
from trackdecay.transfer import (
    attachment_jump,
    cell_transfer,
    power_flow,
    reciprocity_form,
    segment_transfer,
)

__all__ = [
    "STATE_BASIS_LIMIT",
    "TRANSPORT_LIMIT",
    "Cell",
    "FloquetSolution",
    "FloquetWaves",
    "PointResponse",
    "attachment_jump",
    "build_cell",
    "cell_transfer",
    "field",
    "floquet_states",
    "floquet_waves",
    "free_wave_basis",
    "partition_amplitudes",
    "point_response",
    "power_flow",
    "receptance",
    "reciprocity_form",
    "reduce_position",
    "segment_transfer",
    "solve",
    "solve_floquet",
    "solve_point_force",
    "state_basis_size",
    "transfer_receptance",
    "unit_waves",
    "wave_exponents",
    "wave_states",
]

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]

#: ``|ln|lambda||`` below which a Floquet wave counts as undamped (direction from power flow).
PROPAGATING_TOLERANCE = transfer.PROPAGATING_TOLERANCE
#: Scale of ``max(|beta1|, |beta2|) * period`` at or below which the state basis is used
#: (:func:`state_basis_size`).
STATE_BASIS_LIMIT = 0.25
#: Frequencies per block in :func:`field` (bounds the memory of the work arrays).
FIELD_BLOCK = 64
#: Stands for a dropped scattering matrix in a cell that no longer needs it.
_NO_SCATTERING = np.empty((4, 4, 0), dtype=np.complex128)


# --------------------------------------------------------------------------------------------
# Free waves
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

    A wave with ``eps = 0`` (``beta1`` at the cut-off of a lossless rail) has no such state
    (its rotation per unit displacement is unbounded): its column is ``nan``.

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
    zero = eps == 0
    # theta = (eps + rho omega^2 / (kappa G eps)) w   (model.md §2)
    r = np.where(zero, np.nan, wave_rotation_factor(rail, w[:, None], np.where(zero, 1.0, eps)))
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


# --------------------------------------------------------------------------------------------
# Wave basis: one cell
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


@dataclass(frozen=True)
class _DecayTable:
    """``exp(-gamma_m d)`` for a set of distances, kept for reuse (frequency last)."""

    keys: NDArray[np.int64]
    """Distinct distances in units of 1e-12 m, ascending, shape (n_d,)."""
    values: ComplexArray
    """Shape (n_d, 2, n_freq)."""


def _distance_keys(distances: FloatArray) -> NDArray[np.int64]:
    return np.asarray(np.round(distances * 1e12).astype(np.int64))


def _decays(
    gamma: ComplexArray,
    distances: ArrayLike,
    known: _DecayTable | None = None,
    extra: dict[int, ComplexArray] | None = None,
) -> ComplexArray:
    """``exp(-gamma_m d)`` for a list of distances, each distinct one (to 1e-12 m) once, and
    none that ``known`` (or ``extra``: key of :func:`_distance_keys` -> value (2, n_freq))
    already holds.

    Of a few distances (at most 8) each is looked up in turn, and one that is the sum of
    two already at hand (held or computed here) is their product, as in
    :func:`_decay_table`: an exponential only for a distance that is neither.

    Parameters
    ----------
    gamma : ndarray of complex, shape (2, n_freq)
    distances : array_like, any shape ``s`` [m], >= 0
    known : _DecayTable, optional
    extra : dict, optional

    Returns
    -------
    ndarray of complex, shape (*s, 2, n_freq)
    """
    d = np.asarray(distances, dtype=np.float64)
    flat = d.ravel()
    key = _distance_keys(flat)
    if key.size <= 8:
        return _few_decays(gamma, d, key.tolist(), known, extra)
    uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    found = np.zeros(uniq.size, dtype=bool)
    at = np.zeros(uniq.size, dtype=np.intp)
    if known is not None and known.keys.size:
        at = np.minimum(np.searchsorted(known.keys, uniq), known.keys.size - 1)
        found = known.keys[at] == uniq
    if uniq.size > 8:  # many distances: one vectorised exponential, then a gather
        table = np.exp(-flat[first][:, None, None] * gamma[None])
        if found.any():
            table[found] = known.values[at[found]]  # type: ignore[union-attr]
        return np.asarray(table[inverse].reshape(*d.shape, *gamma.shape), np.complex128)
    out = np.empty((d.size, *gamma.shape), dtype=np.complex128)
    for u in range(uniq.size):  # one exponential per distinct distance, none if known
        if found[u]:
            value = known.values[at[u]]  # type: ignore[union-attr]
        elif uniq[u] == 0:
            value = np.ones(gamma.shape, dtype=np.complex128)
        else:
            value = np.exp(-flat[first[u]] * gamma)
        out[inverse == u] = value
    return out.reshape(*d.shape, *gamma.shape)


def _few_decays(
    gamma: ComplexArray,
    d: FloatArray,
    keys: list[int],
    known: _DecayTable | None,
    extra: dict[int, ComplexArray] | None,
) -> ComplexArray:
    """:func:`_decays` of a few distinct distances ``d`` with keys ``keys``."""
    held: dict[int, ComplexArray] = {}  # values at hand: known, extra, computed here
    if known is not None:
        held.update(zip(known.keys.tolist(), known.values, strict=True))
    if extra:
        held.update(extra)
    out = np.empty((len(keys), *gamma.shape), dtype=np.complex128)
    done: dict[int, int] = {}  # key -> first row of out that holds it
    for row, key in enumerate(keys):
        if key in done:
            out[row] = out[done[key]]
        elif key in held:
            out[row] = held[key]
        elif key == 0:
            out[row] = 1
        else:
            part = next((k for k in held if k and key - k in held), None)
            if part is None:
                np.exp(-float(d.flat[row]) * gamma, out=out[row])
            else:
                np.multiply(held[part], held[key - part], out=out[row])
            held[key] = out[row]
        done.setdefault(key, row)
    return out.reshape(*d.shape, *gamma.shape)


def _decay_table(gamma: ComplexArray, distances: FloatArray) -> _DecayTable:
    """The :class:`_DecayTable` of some distances [m].

    A distance that is the sum of two others computed by the exponential (to the 1e-12 m of
    the keys, e.g. the period of a cell with an attachment at mid-bay) is their product: one
    complex exponential fewer, two roundings at most.
    """
    keys = np.unique(_distance_keys(np.asarray(distances, dtype=np.float64)))
    values = np.empty((keys.size, *gamma.shape), dtype=np.complex128)
    direct: dict[int, int] = {}  # key -> row, for the keys computed by the exponential
    for i, key in enumerate(keys.tolist()):
        if key == 0:
            values[i] = 1
            continue
        part = next((k for k in direct if key - k in direct), None)
        if part is None:
            values[i] = np.exp(-(key * 1e-12) * gamma)
            direct[key] = i
        else:
            np.multiply(values[direct[part]], values[direct[key - part]], out=values[i])
    return _DecayTable(keys, values)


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


# --------------------------------------------------------------------------------------------
# Wave basis: Floquet waves
# --------------------------------------------------------------------------------------------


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
    (``C = diag(C1, C2)``) the conserved form ``Omega`` (module docstring) makes ``K S``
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
    ``lambda, 1/lambda`` and :func:`_wave_vector` its two waves.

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

    Accurate where the wave basis is (module docstring); :func:`solve_floquet` switches to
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


@dataclass(frozen=True)
class _WaveTables:
    """Unit Floquet waves in the wave basis, each as a field inside cell 0: incoming free
    waves plus the waves radiated by the attachments (frequency last).

    A right wave is normalised at ``x = 0`` (it decays towards ``+x``), a left wave at
    ``x = P`` (it decays towards ``-x``): no wave is large anywhere in the cell, and no
    multiplier enters the field near the force (a small multiplier has only absolute
    accuracy, so ``1 / lambda`` of it none).

    ``w_k(eta) = sum_m a_mk exp(-gamma_m eta) + d_mk exp(-gamma_m (P - eta))
    + sum_j sum_m radiated_jmk exp(-gamma_m |eta - p_j|)``.
    """

    rows: IntArray
    """Frequency rows of the solution, shape (n_w,)."""
    gamma: ComplexArray
    """Decay exponents ``[beta1, i beta2]`` [1/m], shape (2, n_w)."""
    radiation: ComplexArray
    """``[C1, C2]`` [m/N], shape (2, n_w)."""
    sources: ComplexArray
    """Amplitudes at the sources ``[x = 0, x = P, p_0, ..., p_(n-1)]``: ``a``, ``d`` and
    ``C_m F_j``, shape (n_att + 2, 2 modes, 4 waves, n_w)."""
    decays: _DecayTable | None
    """``exp(-gamma d)`` of the cell's own distances (reused for points on them)."""


def _wave_tables(
    cell: _WaveCell, lam: ComplexArray, vec: ComplexArray, rows: IntArray
) -> _WaveTables:
    """Source amplitudes of the unit waves (``vec`` (4, 4, n), ``lam`` (4, n)) in cell 0:
    right waves ``a(0) = a``, ``d(P) = lambda b``; left waves, whose port vector is taken at
    ``x = P``: ``a(0) = a / lambda_L = lambda_R a``, ``d(P) = b``."""
    n_att = cell.positions.size
    n = lam.shape[-1]
    sources = np.empty((n_att + 2, 2, 4, n), dtype=np.complex128)
    a, d = sources[0], sources[1]
    a[...] = vec[:2]
    d[...] = vec[2:]
    for w in range(2):
        a[:, 2 + w] *= lam[w]  # 1 / lambda_L = lambda_R of the partner, |lambda_R| <= 1
        d[:, w] *= lam[w]
    # incident displacement at the attachments, then their forces F = -Y u_inc (the four
    # waves at once: (4 waves, n) arrays)
    u_inc = []
    for j in range(n_att):
        u = cell.to_left[j, 0] * a[0]
        u += cell.to_left[j, 1] * a[1]
        u += cell.to_right[j, 0] * d[0]
        u += cell.to_right[j, 1] * d[1]
        u_inc.append(u)
    outward = -cell.radiation  # (2, n)
    for j in range(n_att):
        force = cell.admittance[j, 0] * u_inc[0]
        for k in range(1, n_att):
            force += cell.admittance[j, k] * u_inc[k]
        np.multiply(outward[0], force, out=sources[2 + j, 0])  # C_m F_j
        np.multiply(outward[1], force, out=sources[2 + j, 1])
    return _WaveTables(rows, cell.gamma, cell.radiation, sources, cell.decays)


def _wave_values(tables: _WaveTables, decays: ComplexArray) -> ComplexArray:
    """``w`` of the unit waves from ``exp(-gamma |eta - source|)`` (n_src, n_x, 2, n_w),
    shape (n_w, n_x, 4)."""
    out = np.zeros((decays.shape[1], 4, decays.shape[-1]), dtype=np.complex128)
    for src in range(decays.shape[0]):
        for m in range(2):
            out += decays[src, :, m, None, :] * tables.sources[src, m, None, :, :]
    return np.moveaxis(out, -1, 0)


def _wave_amplitudes(
    tables: _WaveTables, period: float, positions: FloatArray, eta: float
) -> tuple[ComplexArray, ComplexArray]:
    """Local free-wave amplitudes of the unit waves at ``eta`` (just right of an attachment
    there): right-going ``a`` from the sources at or left of ``eta``, left-going ``b`` from
    those right of it. Shapes (2 modes, 4 waves, n_w) each."""
    src = _source_positions(period, positions)
    left_of = src <= eta
    left_of[1] = False  # x = P feeds only the left-going wave (d)
    left_of[0] = True  # x = 0 feeds only the right-going wave (a)
    decays = _decays(tables.gamma, np.abs(eta - src), tables.decays)  # (n_src, 2, n)
    n = tables.gamma.shape[-1]
    a = np.zeros((2, 4, n), dtype=np.complex128)
    b = np.zeros((2, 4, n), dtype=np.complex128)
    for k in range(src.size):
        target = a if left_of[k] else b
        target += decays[k][:, None, :] * tables.sources[k]  # (2 modes, 4 waves, n)
    return a, b


def _source_positions(period: float, positions: FloatArray) -> FloatArray:
    return np.concatenate([[0.0, period], positions])


# --------------------------------------------------------------------------------------------
# The solved periodic track
# --------------------------------------------------------------------------------------------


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

    ``c_Rj = -w_Lj(x_F) / N_j`` and ``c_Lj = -w_Rj(x_F) / N_j`` (module docstring), with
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


def transfer_receptance(
    solution: FloquetSolution, response_positions: ArrayLike, force_positions: ArrayLike
) -> ComplexArray:
    """Transfer receptances ``G(x_i, xi_j) = w(x_i) / F(xi_j)`` [m/N] (module docstring).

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
