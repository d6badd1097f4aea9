"""An irregular zone embedded exactly in the infinite periodic track (spec/irregular.md).

Layer 1: numbers in, numbers out.

The background: the periodic track's transfer receptance in rank-2 form
-----------------------------------------------------------------------
Let ``phi_k^+`` (``k = 1, 2``) be the Floquet waves of the regular track that decay towards
``+x`` and ``phi_k^-`` their partners decaying towards ``-x`` (``lambda_k`` and
``1 / lambda_k`` per period ``P``, periodic.md). Both are solutions of the unloaded track
everywhere. The field of a unit force at ``xi`` is ``sum_k a_k phi_k^+`` right of ``xi`` and
``sum_k b_k phi_k^-`` left of it, with ``w, theta, M`` continuous and ``Q`` jumping by ``-1``.
The bilinear form of two states ``s = [w, theta, M, Q]`` (periodic.py's convention)::

    Omega(s, t) = w_s Q_t - Q_s w_t + theta_s M_t - M_s theta_t

does not change along the rail for two solutions of the same frequency (``s' = A s`` and the
jumps ``Q+ = Q- + k w`` of the attachments both keep it), and across one period it picks up the
product of the two multipliers, so it vanishes between any two Floquet waves that are not
partners. Applying ``Omega(phi_j^-, .)`` and ``Omega(phi_j^+, .)`` to the jump at ``xi`` gives
``a_j = -phi_j^-(xi) / Omega_j``, ``b_j = -phi_j^+(xi) / Omega_j``, ``Omega_j = Omega(phi_j^-,
phi_j^+)``, hence for every ``x >= xi``::

    G(x, xi) = -sum_k phi_k^+(x) phi_k^-(xi) / Omega_k,      G(x, xi) = G(xi, x)          (G)

the regular track's transfer receptance, exactly, for any two points: it is semiseparable of
rank 2 (:mod:`trackdecay.semiseparable`). With the cell index ``n = floor(x / P)`` and the
offset ``x~ = x - n P``, ``phi^+(x) = lambda^n psi^+(x~)`` (``psi^+`` the right wave in cell 0)
and ``phi^-(x) = lambda^-(n+1) psi^-(x~ - P)`` (``psi^-`` the left wave in cell -1), so::

    G(x, xi) = sum_k U_k(x) V_k(xi) lambda_k^(n_x - n_xi),
    U = psi^+(x~),   V = -psi^-(xi~ - P) / (Omega lambda)                                 (G')

Only the shapes at the offsets ``x~`` and powers of ``lambda`` enter: one periodic solve per
track and frequency grid (:func:`trackdecay.periodic.solve_point_force`, force at the cell
origin) serves every force and response position, and the shapes at an offset are shared by
every point at that offset (``G(x + P, xi + P) = G(x, xi)``). The shapes are evaluated from the
periodic solution's segment amplitudes (``PointResponse.segments``): the free waves
``exp(-gamma r)``, ``0 <= r <= l``, from both ends of the point's segment (length ``l``), two
exponentials per point and frequency and the other two as ``exp(-gamma l) / exp(-gamma r)``
(a quotient bounded by ``exp(30)``; beyond that, exponentials too).

Accuracy: all shapes are normalised at the cell origin, so a wave that decays by ``|lambda|``
over one period is known far from the origin only to about ``eps / |lambda|`` of its size
there (the small values come out of cancellation in the cell's scattering). Measured against
the periodic solver (force cell at the force): the reference tracks (one bay,
``|lambda_2| >= 0.044`` from 10 Hz to 5 kHz) to 4e-15 of the largest value; a 4-bay period
(``|lambda_2| >= 1e-5``) to 4e-13; an 11-bay period (``|lambda_2|`` down to 3e-14) only to
1e-3. :attr:`PeriodicGreen.error_bound` is ``eps / |lambda_2|`` per frequency, and
:func:`periodic_green` warns (:class:`AccuracyWarning`) where it exceeds
:data:`ACCURACY_LIMIT`; use the truncated solver with the zone's layout for such tracks.

The embedding (irregular.md)
----------------------------
At the zone's points ``x_1 .. x_K`` the track changes by the point stiffnesses ``dK_j``; with
the forces ``-dK_j w(x_j)`` on the regular track::

    w(x) = G(x, x_F) - sum_j G(x, x_j) dK_j w(x_j)                                        (1)
    (I + G_zz dK) w_z = g_F,   G_zz[i, j] = G(x_i, x_j),   g_F[i] = G(x_i, x_F)             (2)

:func:`solve_dense` is Eq. (2) and (1) as written, one K x K LU per frequency. :func:`solve`
solves the same equations in O(K) per frequency: the force points join the zone points in one
sorted chain (unit forces, no stiffness; several force positions are several load cases) and
the two-sweep recursion of :mod:`trackdecay.semiseparable` runs on the kernel (G'), with the
transition ``lambda^(n_{i+1} - n_i)`` between neighbours (``|lambda| <= 1``: nothing grows).
Frequencies where a pivot of the recursion is too small are solved by :func:`solve_dense`.
Points where ``dK = 0`` change nothing (they may be left out or kept).

Everything is vectorised over frequency (leading axis ``n_freq``).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import periodic, semiseparable
from trackdecay.timoshenko import RailProperties

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: Offsets closer than this share one set of wave shapes [m].
OFFSET_RESOLUTION = 1e-12
#: Frequencies per block of the observer evaluation (bounds its work arrays).
OBSERVER_BLOCK_BYTES = 64 * 2**20

#: ``Re(gamma) l`` below which ``exp(-gamma (l - r))`` within a segment of length ``l`` is
#: taken as the quotient ``exp(-gamma l) / exp(-gamma r)`` (at most ``exp(30)`` apart).
QUOTIENT_LIMIT = 30.0
#: ``eps / |lambda_2|`` above which :func:`periodic_green` warns.
ACCURACY_LIMIT = 1e-6

Method = Literal["sweep", "dense"]
#: A source of generators at positions (``generators`` bound to a background, or a cache).
GeneratorSource = Callable[[NDArray[np.float64]], "Generators"]


@dataclass(frozen=True)
class PeriodicGreen:
    """The regular track's transfer receptance ``G(x, xi)`` in the rank-2 form (G').

    Built by :func:`periodic_green`; positions are on the axis of the cell, whose origin is
    the periodic solution's cell origin (the period's first attachment position is relative
    to it).
    """

    omega: FloatArray
    """Angular frequency [rad/s], shape (n_freq,)."""
    period: float
    """Period ``P`` of the regular track [m]."""
    edges: FloatArray
    """Segment edges of cell 0, ``[0, p_1, .., p_n, P]`` [m], shape (n_att + 2,)."""
    gamma: ComplexArray
    """Free-wave exponents ``[beta1, i beta2]`` [1/m], shape (n_freq, 2)."""
    multipliers: ComplexArray
    """``lambda_k`` of the two waves decaying towards ``+x`` [-], shape (n_freq, 2)."""
    norm: ComplexArray
    """``Omega_k lambda_k`` [N m per unit wave amplitude^2], shape (n_freq, 2)."""
    right_segments: ComplexArray
    """Free-wave amplitudes of ``psi^+`` per segment of cell 0, shape (n_freq, n_seg, 4, 2)."""
    left_segments: ComplexArray
    """The same for ``psi^-`` in cell -1, shape (n_freq, n_seg, 4, 2)."""

    @property
    def n_freq(self) -> int:
        return int(self.omega.size)

    @property
    def error_bound(self) -> FloatArray:
        """``eps / |lambda_2|``: relative accuracy to expect of ``G`` [-], shape (n_freq,)."""
        smallest = np.maximum(np.abs(self.multipliers[:, 1]), np.finfo(float).tiny)
        return np.asarray(np.finfo(float).eps / smallest, dtype=np.float64)


class AccuracyWarning(UserWarning):
    """The period is so long that ``G`` in the rank-2 form loses digits (module docstring)."""


def symplectic_form(first: ArrayLike, second: ArrayLike) -> ComplexArray:
    """``Omega(s, t) = w_s Q_t - Q_s w_t + theta_s M_t - M_s theta_t`` (module docstring).

    Parameters
    ----------
    first, second : array_like, shape (..., 4)
        States ``[w, theta, M, Q]`` [m, rad, N m, N].

    Returns
    -------
    ndarray of complex, shape (...) [N m]
    """
    s = np.asarray(first, dtype=np.complex128)
    t = np.asarray(second, dtype=np.complex128)
    return np.asarray(
        s[..., 0] * t[..., 3]
        - s[..., 3] * t[..., 0]
        + s[..., 1] * t[..., 2]
        - s[..., 2] * t[..., 1],
        dtype=np.complex128,
    )


def periodic_green(
    rail: RailProperties,
    omega: ArrayLike,
    positions: ArrayLike,
    stiffness: ArrayLike,
    period: float,
) -> PeriodicGreen:
    """Prepare ``G(x, xi)`` of the regular periodic track (module docstring, Eq. (G')).

    Parameters
    ----------
    rail : RailProperties
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s].
    positions : array_like, shape (n_att,)
        Attachment positions of one period in ``[0, period)`` [m], from the cell origin.
    stiffness : array_like, shape (n_freq, n_att)
        Their dynamic stiffnesses [N/m].
    period : float
        Period of the layout [m].

    Returns
    -------
    PeriodicGreen
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    # the embedding works on the waves' port vectors: the wave basis at every frequency
    solution = periodic.solve_floquet(rail, w, positions, stiffness, period, state_basis_limit=0)
    response = periodic.point_response(solution, 0.0)
    waves = response.waves
    states = periodic.floquet_states(rail, w, waves)  # (n_freq, 4 state, 4 wave)
    lam = np.asarray(waves.multipliers[:, :2], dtype=np.complex128)
    # Omega_k = Omega(phi_k^-, phi_k^+) at the cell origin; left wave k is right wave k's partner
    omega_k = symplectic_form(
        np.swapaxes(states[:, :, 2:], 1, 2), np.swapaxes(states[:, :, :2], 1, 2)
    )
    right, left = response.segments
    cell = response.cell
    edges = np.concatenate([[0.0], cell.positions, [cell.period]])
    green = PeriodicGreen(
        omega=w,
        period=float(cell.period),
        edges=edges,
        gamma=np.asarray(cell.gamma, dtype=np.complex128),
        multipliers=lam,
        norm=np.asarray(omega_k * lam, dtype=np.complex128),
        right_segments=np.asarray(right, dtype=np.complex128),
        left_segments=np.asarray(left, dtype=np.complex128),
    )
    worst = float(np.max(green.error_bound))
    if worst > ACCURACY_LIMIT:
        at = float(w[int(np.argmax(green.error_bound))] / (2 * np.pi))
        warnings.warn(
            f"period {green.period:g} m: the second Floquet wave decays by "
            f"{np.finfo(float).eps / worst:.1e} per period at {at:.0f} Hz, so the irregular "
            f"zone's background is good to only about {worst:.0e}; use the truncated solver "
            "with the zone's layout",
            AccuracyWarning,
            stacklevel=2,
        )
    return green


def cell_coordinates(green: PeriodicGreen, x: ArrayLike) -> tuple[IntArray, FloatArray]:
    """Cell index ``n = floor(x / P)`` and offset ``x~ = x - n P`` in ``[0, P)``.

    Returns
    -------
    cell : ndarray of int, shape (m,)
    offset : ndarray of float, shape (m,) [m]
    """
    xs = np.atleast_1d(np.asarray(x, dtype=np.float64))
    period = green.period
    cell = np.floor(xs / period)
    offset = xs - cell * period
    # round-off may put x~ at P: that is offset 0 of the next cell
    wrap = offset >= period * (1 - 1e-15)
    cell = np.where(wrap, cell + 1, cell)
    offset = np.where(wrap, 0.0, np.maximum(offset, 0.0))
    return cell.astype(np.intp), offset


def wave_shapes(green: PeriodicGreen, offset: ArrayLike) -> tuple[ComplexArray, ComplexArray]:
    """Displacement of the Floquet waves at offsets ``x~`` of a cell.

    Parameters
    ----------
    offset : array_like, shape (m,)
        ``x~`` in ``[0, P]`` [m].

    Returns
    -------
    right : ndarray of complex, shape (n_freq, m, 2)
        ``psi_k^+(x~)``: the ``+x``-decaying waves in cell 0 [m per unit amplitude].
    left : ndarray of complex, shape (n_freq, m, 2)
        ``psi_k^-(x~ - P)``: their partners in cell -1.
    """
    xt = np.atleast_1d(np.asarray(offset, dtype=np.float64))
    edges = green.edges
    seg = np.clip(np.searchsorted(edges[1:-1], xt, side="right"), 0, edges.size - 2)
    g = green.gamma[:, None, :]  # (n_freq, 1, 2)
    # both families share the free waves exp(-gamma r), r >= 0: right-going from the
    # segment's left end, left-going from its right end (periodic.py's segment convention)
    amplitudes = np.concatenate([green.right_segments, green.left_segments], axis=-1)
    out = np.empty((green.n_freq, xt.size, 4), dtype=np.complex128)
    for s in np.unique(seg):
        at = np.flatnonzero(seg == s)
        length = edges[s + 1] - edges[s]
        from_left = np.clip(xt[at] - edges[s], 0.0, length)[None, :, None]
        expo = np.empty((green.n_freq, at.size, 4), dtype=np.complex128)
        expo[:, :, :2] = np.exp(-g * from_left)
        if np.max(g.real) * length < QUOTIENT_LIMIT:
            # exp(-gamma (l - r)) = exp(-gamma l) / exp(-gamma r): a bounded quotient
            expo[:, :, 2:] = np.exp(-g * length) / expo[:, :, :2]
        else:
            expo[:, :, 2:] = np.exp(-g * (length - from_left))
        out[:, at] = expo @ amplitudes[:, s]  # (n_freq, m_s, 4) @ (n_freq, 4, 4)
    return out[:, :, :2], out[:, :, 2:]


@dataclass(frozen=True)
class Generators:
    """``U``, ``V`` and the cell index of points, Eq. (G')."""

    cell: IntArray
    """Cell index ``n`` of each point, shape (m,)."""
    upper: ComplexArray
    """``U = psi^+(x~)``, shape (n_freq, m, 2)."""
    lower: ComplexArray
    """``V = -psi^-(x~ - P) / (Omega lambda)`` [m/N per unit amplitude], shape (n_freq, m, 2)."""

    def take(self, index: ArrayLike) -> Generators:
        """The generators of a subset (or a reordering) of the points."""
        i = np.asarray(index, dtype=np.intp)
        return Generators(self.cell[i], self.upper[:, i], self.lower[:, i])


def generators(green: PeriodicGreen, x: ArrayLike) -> Generators:
    """Generators of Eq. (G') at positions ``x`` (shapes computed once per distinct offset).

    Parameters
    ----------
    x : array_like, shape (m,)
        Positions along the rail [m].

    Returns
    -------
    Generators
    """
    cell, offset = cell_coordinates(green, x)
    if cell.size == 0:
        empty = np.zeros((green.n_freq, 0, 2), dtype=np.complex128)
        return Generators(cell, empty, empty.copy())
    key = np.round(offset / OFFSET_RESOLUTION).astype(np.int64)
    _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    right, left = wave_shapes(green, offset[first])
    inverse = inverse.reshape(-1)
    return Generators(cell, right[:, inverse], (-left / green.norm[:, None, :])[:, inverse])


def cell_power(green: PeriodicGreen, steps: ArrayLike) -> ComplexArray:
    """``lambda_k^m`` for whole numbers of cells ``m >= 0``.

    Parameters
    ----------
    steps : array_like of int, shape (s,)

    Returns
    -------
    ndarray of complex, shape (n_freq, s, 2)
    """
    m = np.atleast_1d(np.asarray(steps, dtype=np.intp))
    if np.any(m < 0):
        raise ValueError("cell steps must be >= 0 (waves decay in their direction of travel)")
    return np.asarray(green.multipliers[:, None, :] ** m[None, :, None], dtype=np.complex128)


def transfer_receptance(green: PeriodicGreen, x: ArrayLike, xi: ArrayLike) -> ComplexArray:
    """``G(x, xi)`` of the regular track for every pair, Eq. (G) [m/N].

    Parameters
    ----------
    x : array_like, shape (m,)
        Response positions [m].
    xi : array_like, shape (l,)
        Force positions [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, m, l)
    """
    xs = np.atleast_1d(np.asarray(x, dtype=np.float64))
    xis = np.atleast_1d(np.asarray(xi, dtype=np.float64))
    gx, gxi = generators(green, xs), generators(green, xis)
    ahead = xs[:, None] >= xis[None, :]
    # G(x, xi) = U(max) . V(min) lambda^(n_max - n_min)
    steps = np.abs(gx.cell[:, None] - gxi.cell[None, :])
    uniq, inverse = np.unique(steps, return_inverse=True)
    power = cell_power(green, uniq)[:, inverse.reshape(steps.shape)]  # (n_freq, m, l, 2)
    right = np.einsum("fxk,fyk->fxyk", gx.upper, gxi.lower)  # x ahead of xi
    left = np.einsum("fxk,fyk->fxyk", gx.lower, gxi.upper)  # xi ahead of x
    pairs = np.where(ahead[None, :, :, None], right, left)
    return np.asarray(np.sum(pairs * power, axis=-1), dtype=np.complex128)


@dataclass(frozen=True)
class ZoneSolution:
    """The rail response of an irregular track, per unit force at each force position.

    Attributes
    ----------
    zone : ndarray of complex, shape (n_freq, K, n_force)
        ``w`` at the zone's points [m/N].
    point : ndarray of complex, shape (n_freq, n_force)
        Point receptance ``w(x_F) / F`` at each force position [m/N].
    response : ndarray of complex, shape (n_freq, m, n_force)
        ``w`` at the response positions [m/N].
    dense : ndarray of bool, shape (n_freq,)
        Frequencies solved by the dense Eq. (2) (all with ``method="dense"``; with
        ``"sweep"``, those where a pivot of the recursion was too small).
    """

    zone: ComplexArray
    point: ComplexArray
    response: ComplexArray
    dense: NDArray[np.bool_]


def _check(
    green: PeriodicGreen, points: ArrayLike, delta_stiffness: ArrayLike, forces: ArrayLike
) -> tuple[FloatArray, ComplexArray, FloatArray]:
    z = np.atleast_1d(np.asarray(points, dtype=np.float64))
    dk = np.asarray(delta_stiffness, dtype=np.complex128)
    xf = np.atleast_1d(np.asarray(forces, dtype=np.float64))
    if dk.ndim == 1 and z.size == 1:
        dk = dk[:, None]
    if z.ndim != 1 or dk.shape != (green.n_freq, z.size):
        raise ValueError(
            f"points (K,) and delta_stiffness (n_freq, K) = {(green.n_freq, z.size)} expected, "
            f"got {z.shape} and {dk.shape}"
        )
    if not (np.all(np.isfinite(z)) and np.all(np.isfinite(xf)) and xf.size):
        raise ValueError("points and force positions must be finite; give at least one force")
    return z, dk, xf


def solve_dense(
    green: PeriodicGreen,
    points: ArrayLike,
    delta_stiffness: ArrayLike,
    force_positions: ArrayLike,
    response_positions: ArrayLike = (),
) -> ZoneSolution:
    """Eq. (2) and (1) as written: one ``K x K`` LU per frequency (the reference).

    Same arguments and result as :func:`solve`.
    """
    z, dk, xf = _check(green, points, delta_stiffness, force_positions)
    xr = np.atleast_1d(np.asarray(response_positions, dtype=np.float64))
    k = z.size
    zone = np.empty((green.n_freq, k, xf.size), dtype=np.complex128)
    point = np.empty((green.n_freq, xf.size), dtype=np.complex128)
    response = np.empty((green.n_freq, xr.size, xf.size), dtype=np.complex128)
    # frequency blocks bound the (n_freq, m, l, 2) work arrays of transfer_receptance
    per = max(1, OBSERVER_BLOCK_BYTES // (64 * (k + xf.size + xr.size) ** 2 + 1))
    for start in range(0, green.n_freq, per):
        b = np.arange(start, min(start + per, green.n_freq))
        part = at_frequencies(green, b)
        g_zz = transfer_receptance(part, z, z)  # (n_freq, K, K)
        g_f = transfer_receptance(part, z, xf)  # g_F, (n_freq, K, n_force)
        system = g_zz * dk[b, None, :]
        diag = np.arange(k)
        system[:, diag, diag] += 1  # I + G_zz dK
        w_z = np.asarray(np.linalg.solve(system, g_f) if k else g_f, np.complex128)  # Eq. (2)

        zone[b] = w_z
        point[b] = np.diagonal(_field(part, xf, z, xf, dk[b], w_z), axis1=1, axis2=2)
        if xr.size:
            response[b] = _field(part, xr, z, xf, dk[b], w_z)
    return ZoneSolution(zone, point, response, np.ones(green.n_freq, dtype=bool))


def _field(
    green: PeriodicGreen,
    x: FloatArray,
    points: FloatArray,
    forces: FloatArray,
    delta: ComplexArray,
    w_z: ComplexArray,
) -> ComplexArray:
    """Eq. (1): ``w(x) = G(x, x_F) - sum_j G(x, x_j) dK_j w_j``, shape (n_freq, m, n_force)."""
    g_x = transfer_receptance(green, x, points)  # (n_freq, m, K)
    return np.asarray(
        transfer_receptance(green, x, forces) - g_x @ (delta[:, :, None] * w_z), np.complex128
    )


def _kernel(green: PeriodicGreen, gen: Generators) -> semiseparable.Kernel:
    """Kernel (G') on sorted points: transitions ``lambda^(n_{i+1} - n_i)``."""
    steps = np.diff(gen.cell)
    uniq, index = np.unique(steps, return_inverse=True)
    return semiseparable.kernel(
        gen.upper, gen.lower, cell_power(green, uniq), transition_index=index.reshape(-1)
    )


def solve(
    green: PeriodicGreen,
    points: ArrayLike,
    delta_stiffness: ArrayLike,
    force_positions: ArrayLike,
    response_positions: ArrayLike = (),
    method: Method = "sweep",
    shapes: GeneratorSource | None = None,
    zone_displacement: bool = True,
) -> ZoneSolution:
    """The irregular track's response to a unit force at each force position (Eq. (1), (2)).

    Parameters
    ----------
    green : PeriodicGreen
        The regular track (:func:`periodic_green`).
    points : array_like, shape (K,)
        Positions of the zone's changes [m] (any order; distinct).
    delta_stiffness : array_like, shape (n_freq, K)
        ``dK_j = K_new - K_regular`` at each point [N/m].
    force_positions : array_like, shape (n_force,)
        Positions of the unit force, one load case each [m].
    response_positions : array_like, shape (m,)
        Where else the displacement is wanted [m].
    method : {"sweep", "dense"}
        The O(K) recursion (default) or the dense Eq. (2).
    shapes : callable, optional
        ``x -> Generators`` (:func:`generators` of ``green`` by default): a caller that
        keeps the wave shapes of the offsets it has met between calls passes its cache.
    zone_displacement : bool
        Return ``w`` at the zone's points (``False``: ``zone`` has K = 0 columns, which
        spares the work when only the force points and response positions are wanted).

    Returns
    -------
    ZoneSolution
        ``zone`` (n_freq, K, n_force), ``point`` (n_freq, n_force), ``response``
        (n_freq, m, n_force).
    """
    if method == "dense":
        return solve_dense(green, points, delta_stiffness, force_positions, response_positions)
    if method != "sweep":
        raise ValueError(f"method must be 'sweep' or 'dense', got {method!r}")
    z, dk, xf = _check(green, points, delta_stiffness, force_positions)
    xr = np.atleast_1d(np.asarray(response_positions, dtype=np.float64))
    k, n_force = z.size, xf.size
    source = shapes if shapes is not None else (lambda x: generators(green, x))
    chain = np.concatenate([z, xf])
    order = np.argsort(chain, kind="stable")
    where = np.empty(k + n_force, dtype=np.intp)
    where[order] = np.arange(k + n_force)
    gen = source(chain[order])
    stiffness = np.zeros((green.n_freq, k + n_force), dtype=np.complex128)
    stiffness[:, where[:k]] = dk
    forces = np.zeros((k + n_force, n_force))
    forces[where[k:], np.arange(n_force)] = 1.0
    wanted = where if zone_displacement else where[k:]
    sol = semiseparable.solve(
        _kernel(green, gen), stiffness, forces, amplitudes=xr.size > 0, wanted=wanted
    )
    w = sol.displacement
    k_out = k if zone_displacement else 0
    zone = np.asarray(w[:, :k_out], dtype=np.complex128)
    point = np.asarray(w[:, k_out:][:, np.arange(n_force), np.arange(n_force)], np.complex128)
    response = np.empty((green.n_freq, xr.size, n_force), dtype=np.complex128)
    if xr.size:
        response[:] = _observe(green, sol, chain[order], gen.cell, xr, source(xr))
    dense = ~sol.ok
    if dense.any():
        bad = np.flatnonzero(dense)
        sub = solve_dense(at_frequencies(green, bad), z, dk[bad], xf, xr)
        zone[bad], point[bad], response[bad] = sub.zone[:, :k_out], sub.point, sub.response
    return ZoneSolution(zone, point, response, dense)


def at_frequencies(green: PeriodicGreen, index: ArrayLike) -> PeriodicGreen:
    """``green`` at a subset of its frequencies (``index`` into ``green.omega``)."""
    index = np.asarray(index, dtype=np.intp)
    return PeriodicGreen(
        green.omega[index],
        green.period,
        green.edges,
        green.gamma[index],
        green.multipliers[index],
        green.norm[index],
        green.right_segments[index],
        green.left_segments[index],
    )


def _observe(
    green: PeriodicGreen,
    sol: semiseparable.ChainSolution,
    chain_x: FloatArray,
    chain_cell: IntArray,
    x: FloatArray,
    gen: Generators,
) -> ComplexArray:
    """``w`` at observers ``x`` (generators ``gen``) from the chain's wave amplitudes."""
    n = chain_x.size
    interval = np.searchsorted(chain_x, x, side="right") - 1
    # A(x) = U(x) lambda^(n_x - n_i),  B(x) = V(x) lambda^(n_{i+1} - n_x)
    to_x = np.where(interval >= 0, gen.cell - chain_cell[np.maximum(interval, 0)], 0)
    from_x = np.where(interval < n - 1, chain_cell[np.minimum(interval + 1, n - 1)] - gen.cell, 0)
    steps = np.concatenate([to_x, from_x])
    uniq, inverse = np.unique(np.maximum(steps, 0), return_inverse=True)
    inverse = inverse.reshape(-1)
    out = np.empty((green.n_freq, x.size, sol.displacement.shape[2]), dtype=np.complex128)
    per = max(1, OBSERVER_BLOCK_BYTES // (16 * (12 * x.size + 2 * uniq.size)))
    for start in range(0, green.n_freq, per):
        b = slice(start, min(start + per, green.n_freq))
        power = green.multipliers[b, None, :] ** uniq[None, :, None]
        a = gen.upper[b] * power[:, inverse[: x.size]]
        e = gen.lower[b] * power[:, inverse[x.size :]]
        part = semiseparable.ChainSolution(
            sol.displacement[b],
            sol.force[b],
            None if sol.right is None else sol.right[b],
            None if sol.left is None else sol.left[b],
            sol.ok[b],
        )
        out[b] = semiseparable.evaluate(part, interval, a, e)
    return out
