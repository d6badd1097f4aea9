"""State-vector transfer matrices of the Timoshenko rail and their Floquet waves
(spec/periodic.md, "Ingredients"; the sign convention is written once in
:mod:`trackdecay.periodic`).

The state ``s = [w, theta, M, Q]`` obeys ``s' = A s`` on a free rail segment. This module
builds ``exp(A l)`` exactly at every frequency, from the two double eigenvalues
``beta1^2, -beta2^2`` of ``A^2`` (Cayley-Hamilton, :func:`exp_coefficients`) rather than from
the four free waves, whose state matrix is singular as ``omega -> 0`` (all four exponents
tend to 0) and at the Timoshenko cut-off (``beta1 = 0``). Entries of a cell's transfer matrix
grow like ``exp(|beta| P)``: :func:`trackdecay.periodic.solve_floquet` uses this basis at low
frequencies only (:data:`trackdecay.periodic.STATE_BASIS_LIMIT`), where it tends to the static
beam and stays conditioned, and the wave basis elsewhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.timoshenko import RailProperties, wavenumbers

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]

#: ``|x|`` up to which the entire functions of :func:`exp_coefficients` are summed as series.
SERIES_LIMIT = 4.0
#: Terms of those series: the remainder is below 1e-18 for ``|x| <= SERIES_LIMIT``.
SERIES_TERMS = 16
#: ``|ln|lambda||`` below which a Floquet wave counts as undamped (direction from power flow).
PROPAGATING_TOLERANCE = 1e-9
#: Largest relative residual ``|T v - lambda v|`` accepted from the closed forms; a frequency
#: above it is redone with LAPACK.
RESIDUAL_TOLERANCE = 1e-9

_INVERSE_FACTORIAL = np.array([1.0 / math.factorial(k) for k in range(2 * SERIES_TERMS + 6)])


def _series_even(x_sq: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """``cosh(x)`` and ``sinh(x) / x`` as power series in ``x^2`` (any branch of ``x``)."""
    ch = np.zeros_like(x_sq)
    sh = np.zeros_like(x_sq)
    power = np.ones_like(x_sq)
    for n in range(SERIES_TERMS):
        ch += power * _INVERSE_FACTORIAL[2 * n]
        sh += power * _INVERSE_FACTORIAL[2 * n + 1]
        power = power * x_sq
    return ch, sh


def _even_functions(x_sq: ComplexArray) -> tuple[ComplexArray, ComplexArray]:
    """``cosh(sqrt X)`` and ``sinh(sqrt X) / sqrt X``: series for small ``|X|``, else direct."""
    ch = np.empty_like(x_sq)
    sh = np.empty_like(x_sq)
    small = np.abs(x_sq) <= SERIES_LIMIT**2
    if small.any():
        ch[small], sh[small] = _series_even(x_sq[small])
    if (~small).any():
        root = np.sqrt(x_sq[~small])
        ch[~small] = np.cosh(root)
        sh[~small] = np.sinh(root) / root
    return ch, sh


def exp_coefficients(
    x_sq: ArrayLike, y_sq: ArrayLike
) -> tuple[ComplexArray, ComplexArray, ComplexArray, ComplexArray]:
    """Coefficients of ``exp(B) = c0 I + c1 B^2 + d0 B + d1 B^3`` for a 4x4 ``B`` whose square
    has the two double eigenvalues ``X = x_sq`` and ``Y = y_sq`` (``X != Y``).

    Cayley-Hamilton: ``exp(B) = cosh(B) + sinh(B)`` with ``cosh(B) = ch(B^2)``,
    ``sinh(B) = B sh(B^2)``, ``ch(X) = cosh(sqrt X)``, ``sh(X) = sinh(sqrt X) / sqrt X``
    (entire in ``X``) and ``h(B^2) = h(Y) I + h[X, Y] (B^2 - Y I)`` with the divided difference
    ``h[X, Y] = (h(X) - h(Y)) / (X - Y)``. For ``|X|, |Y| <= SERIES_LIMIT^2`` each coefficient
    is a series in the complete symmetric polynomials ``H_m = sum_j X^j Y^(m-j)``, with no
    cancellation as both tend to 0::

        c1 = sum_m H_m / (2m+2)!        c0 = 1 - X Y sum_m H_m / (2m+4)!
        d1 = sum_m H_m / (2m+3)!        d0 = 1 - X Y sum_m H_m / (2m+5)!

    Larger arguments use the divided differences directly (``X`` and ``Y`` of the Timoshenko
    rail differ by at least 0.85 of the larger, so nothing cancels).

    Returns
    -------
    c0, c1, d0, d1 : ndarray of complex, broadcast shape of the inputs
    """
    x, y = np.broadcast_arrays(
        np.asarray(x_sq, dtype=np.complex128), np.asarray(y_sq, dtype=np.complex128)
    )
    c0 = np.empty(x.shape, dtype=np.complex128)
    c1 = np.empty_like(c0)
    d0 = np.empty_like(c0)
    d1 = np.empty_like(c0)
    small = np.maximum(np.abs(x), np.abs(y)) <= SERIES_LIMIT**2
    if small.any():
        xs, ys = x[small], y[small]
        h = np.ones_like(xs)
        y_power = np.ones_like(xs)
        s_c1 = np.zeros_like(xs)
        s_d1 = np.zeros_like(xs)
        s_c0 = np.zeros_like(xs)
        s_d0 = np.zeros_like(xs)
        for m in range(SERIES_TERMS):
            s_c1 += h * _INVERSE_FACTORIAL[2 * m + 2]
            s_d1 += h * _INVERSE_FACTORIAL[2 * m + 3]
            s_c0 += h * _INVERSE_FACTORIAL[2 * m + 4]
            s_d0 += h * _INVERSE_FACTORIAL[2 * m + 5]
            y_power = y_power * ys
            h = xs * h + y_power  # H_{m+1} = X H_m + Y^(m+1)
        xy = xs * ys
        c0[small], c1[small] = 1 - xy * s_c0, s_c1
        d0[small], d1[small] = 1 - xy * s_d0, s_d1
    big = ~small
    if big.any():
        xb, yb = x[big], y[big]
        ch_x, sh_x = _even_functions(xb)
        ch_y, sh_y = _even_functions(yb)
        diff = xb - yb
        c1[big] = (ch_x - ch_y) / diff
        d1[big] = (sh_x - sh_y) / diff
        c0[big] = (xb * ch_y - yb * ch_x) / diff
        d0[big] = (xb * sh_y - yb * sh_x) / diff
    return c0, c1, d0, d1


@dataclass(frozen=True)
class ScaledRail:
    """The state equations in units of a length ``l``: ``s~ = D s``,
    ``D = [1, l, l^2 / EI, l^3 / EI]``, ``ds~/d(x/l) = B s~`` with::

        B = [[0, 1, 0, phi], [0, 0, 1, 0], [0, -r, 0, -1], [-q, 0, 0, 0]]

    ``phi = EI / (kappa G S l^2)``, ``r = rho I omega^2 l^2 / EI``, ``q = rho S omega^2 l^4 / EI``.
    ``B^2`` has the double eigenvalues ``X = beta1^2 l^2`` and ``Y = -beta2^2 l^2``; an
    attachment ``k`` becomes ``k l^3 / EI``. Arrays have shape (n_freq,).
    """

    length: float
    phi: ComplexArray
    r: ComplexArray
    q: ComplexArray
    x_sq: ComplexArray
    y_sq: ComplexArray
    scale: ComplexArray
    """``D``, shape (4,)."""

    def take(self, rows: IntArray) -> ScaledRail:
        """The same equations at a subset of the frequencies."""
        return ScaledRail(
            self.length,
            self.phi[rows],
            self.r[rows],
            self.q[rows],
            self.x_sq[rows],
            self.y_sq[rows],
            self.scale,
        )


def scaled_rail(rail: RailProperties, omega: FloatArray, length: float) -> ScaledRail:
    """:class:`ScaledRail` of ``rail`` at ``omega`` [rad/s] in units of ``length`` [m]."""
    ei = rail.bending_stiffness
    l2 = length * length
    scale = np.array([1.0, length, l2 / ei, l2 * length / ei], dtype=np.complex128)
    if omega.size == 0:  # no frequency (every one in the wave basis): nothing to compute
        empty = np.empty(omega.shape, dtype=np.complex128)
        return ScaledRail(length, empty, empty, empty, empty, empty, scale)
    beta1, beta2 = wavenumbers(rail, omega)
    return ScaledRail(
        length=length,
        phi=np.full(omega.shape, ei / (rail.shear_stiffness * l2), dtype=np.complex128),
        r=np.asarray(rail.density * rail.second_moment * omega**2 * l2 / ei, np.complex128),
        q=np.asarray(rail.translational_mass * omega**2 * l2 * l2 / ei, np.complex128),
        x_sq=np.asarray(beta1 * beta1 * l2, np.complex128),
        y_sq=np.asarray(-(beta2 * beta2) * l2, np.complex128),
        scale=scale,
    )


def _coefficients(
    sc: ScaledRail, fraction: ArrayLike
) -> tuple[tuple[ComplexArray, ...], tuple[ComplexArray, ...]]:
    t = np.asarray(fraction, dtype=np.float64)
    expand = (slice(None),) + (None,) * (t.ndim - 1)
    t2 = t * t
    c0, c1, d0, d1 = exp_coefficients(sc.x_sq[expand] * t2, sc.y_sq[expand] * t2)
    # exp(B t) = c0 I + c1 (B t)^2 + d0 (B t) + d1 (B t)^3
    return (sc.phi[expand], sc.r[expand], sc.q[expand]), (c0, c1 * t2, d0 * t, d1 * t2 * t)


def scaled_transfer(sc: ScaledRail, fraction: ArrayLike) -> ComplexArray:
    """``exp(B t)`` of the scaled state equations over ``t = fraction`` of ``sc.length``.

    Parameters
    ----------
    fraction : array_like, shape (n_freq,) or (n_freq, n)
        Segment lengths in units of ``sc.length``.

    Returns
    -------
    ndarray of complex, shape (*fraction.shape, 4, 4)
    """
    (phi, r, q), (c0, c1, d0, d1) = _coefficients(sc, fraction)
    out = np.empty((*c0.shape, 4, 4), dtype=np.complex128)
    # entries of c0 I + c1 B^2 + d0 B + d1 B^3 for the B of ScaledRail
    out[..., 0, 0] = c0 - phi * q * c1
    out[..., 0, 1] = d0 - (r + phi * q) * d1
    out[..., 0, 2] = c1
    out[..., 0, 3] = phi * d0 - (1 + phi * phi * q) * d1
    out[..., 1, 0] = q * d1
    out[..., 1, 1] = c0 - r * c1
    out[..., 1, 2] = d0 - r * d1
    out[..., 1, 3] = -c1
    out[..., 2, 0] = q * c1
    out[..., 2, 1] = -r * d0 + (r * r + q) * d1
    out[..., 2, 2] = c0 - r * c1
    out[..., 2, 3] = -d0 + (r + q * phi) * d1
    out[..., 3, 0] = -q * d0 + phi * q * q * d1
    out[..., 3, 1] = -q * c1
    out[..., 3, 2] = -q * d1
    out[..., 3, 3] = c0 - phi * q * c1
    return out


def scaled_displacement_row(sc: ScaledRail, fraction: ArrayLike) -> ComplexArray:
    """First row of :func:`scaled_transfer` (``w`` from the state at the segment start),
    shape (*fraction.shape, 4)."""
    (phi, r, q), (c0, c1, d0, d1) = _coefficients(sc, fraction)
    return np.stack(
        [c0 - phi * q * c1, d0 - (r + phi * q) * d1, c1, phi * d0 - (1 + phi * phi * q) * d1],
        axis=-1,
    )


def segment_transfer(rail: RailProperties, omega: ArrayLike, length: float) -> ComplexArray:
    """Transfer matrix of a free rail segment: ``s(x + l) = T s(x)`` (periodic.md).

    ``T = exp(A l)`` by Cayley-Hamilton (:func:`exp_coefficients`): exact at every
    frequency, including ``omega -> 0`` and the Timoshenko cut-off. Entries grow like
    ``exp(beta1 l)``.

    Returns
    -------
    ndarray of complex, shape (n_freq, 4, 4)
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    length = float(length)
    if length == 0:
        return np.broadcast_to(np.eye(4, dtype=np.complex128), (w.size, 4, 4)).copy()
    sc = scaled_rail(rail, w, length)
    scaled = scaled_transfer(sc, np.ones(w.size))
    # s~ = D s:  T = D^-1 T~ D
    return np.asarray(scaled * sc.scale[None, None, :] / sc.scale[None, :, None], np.complex128)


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


def attachment_columns(
    positions: ArrayLike, stiffness: ArrayLike, n_freq: int
) -> tuple[FloatArray, ComplexArray]:
    """Attachment positions (n_att,) [m] and their stiffness as columns (n_freq, n_att)
    [N/m], shapes checked (a 1-D stiffness is one attachment)."""
    p = np.atleast_1d(np.asarray(positions, dtype=np.float64))
    k = np.asarray(stiffness, dtype=np.complex128)
    if k.ndim == 1:
        k = k[:, None]
    if p.ndim != 1 or k.shape != (n_freq, p.size) or not np.all(np.isfinite(p)):
        raise ValueError(
            f"positions (n_att,) finite and stiffness (n_freq, n_att) = {(n_freq, p.size)} "
            f"expected, got {p.shape} and {k.shape}"
        )
    return p, k


def check_cell(
    positions: ArrayLike, stiffness: ArrayLike, period: float, n_freq: int
) -> tuple[FloatArray, ComplexArray]:
    """Validated attachment positions (sorted, in ``[0, period)``) and stiffness (n_freq, n)."""
    p, k = attachment_columns(positions, stiffness, n_freq)
    if not period > 0 or np.any(p < 0) or np.any(p >= period) or np.any(np.diff(p) < 0):
        raise ValueError(f"positions must be sorted and within [0, {period:g}) m, got {p}")
    return p, k


def segment_of(
    positions: FloatArray, period: float, offsets: FloatArray
) -> tuple[IntArray, FloatArray, FloatArray]:
    """Segment of each offset ``eta`` in ``[0, P]`` of a cell (the one starting at an
    attachment there), and the distances to its ends [m].

    Segment ``s`` spans ``[p_(s-1), p_s]`` with ``p_(-1) = 0`` and ``p_n = P``.

    Returns
    -------
    segment : ndarray of int, shape of ``offsets``
    from_left, from_right : ndarray of float, shape of ``offsets`` [m], >= 0
    """
    edges = np.concatenate([[0.0], positions, [period]])
    seg = np.minimum(np.searchsorted(positions, offsets, side="right"), edges.size - 2)
    return (
        np.asarray(seg, dtype=np.intp),
        np.maximum(offsets - edges[seg], 0.0),
        np.maximum(edges[seg + 1] - offsets, 0.0),
    )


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
    p, k = check_cell(positions, stiffness, period, w.size)
    edges = np.concatenate([[0.0], p, [period]])
    total = segment_transfer(rail, w, edges[1] - edges[0])
    for j in range(p.size):
        total = attachment_jump(k[:, j]) @ total
        total = segment_transfer(rail, w, edges[j + 2] - edges[j + 1]) @ total
    return total


def power_flow(omega: ArrayLike, states: ArrayLike) -> FloatArray:
    """Time-averaged power towards ``+x`` of states ``[w, theta, M, Q]`` [W per unit^2].

    ``P = -omega/2 Im(Q conj(w) + M conj(theta))`` (:mod:`trackdecay.periodic`).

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


def reciprocity_form(s: ArrayLike, t: ArrayLike) -> ComplexArray:
    """``Omega(s, t) = w_s Q_t - Q_s w_t + theta_s M_t - M_s theta_t`` (conserved along the
    rail and across attachments: :mod:`trackdecay.periodic`).

    Parameters
    ----------
    s, t : array_like, shape (..., 4)
        States ``[w, theta, M, Q]``.

    Returns
    -------
    ndarray of complex, shape (...) [N m]
    """
    a = np.asarray(s, dtype=np.complex128)
    b = np.asarray(t, dtype=np.complex128)
    return np.asarray(
        a[..., 0] * b[..., 3]
        - a[..., 3] * b[..., 0]
        + a[..., 1] * b[..., 2]
        - a[..., 2] * b[..., 1],
        dtype=np.complex128,
    )


# --------------------------------------------------------------------------------------------
# Floquet waves of the cell transfer matrix
# --------------------------------------------------------------------------------------------


def outgoing_root(z: ComplexArray) -> ComplexArray:
    """The root ``lambda`` of ``lambda^2 - z lambda + 1 = 0`` with ``|lambda| <= 1``."""
    root = np.sqrt(z * z - 4)
    root = np.where((np.conj(z) * root).real < 0, -root, root)
    return np.asarray(2 / (z + root), dtype=np.complex128)


def quadratic_roots(a: ComplexArray, b: ComplexArray, c: ComplexArray) -> ComplexArray:
    """Both roots of ``a z^2 + b z + c = 0`` without cancellation, shape (n, 2)."""
    root = np.sqrt(b * b - 4 * a * c)
    root = np.where((np.conj(b) * root).real < 0, -root, root)
    q = -(b + root) / 2
    return np.stack([q / a, c / q], axis=-1)


def normalise_columns(vec: ComplexArray) -> ComplexArray:
    """Columns of (..., m, n) scaled to unit 2-norm (zero columns stay zero)."""
    size = np.sqrt(np.sum(np.abs(vec) ** 2, axis=-2, keepdims=True))
    return np.asarray(vec / np.where(size > 0, size, 1.0), dtype=np.complex128)


def classify(
    multipliers: ComplexArray, vectors: ComplexArray, flux: FloatArray
) -> tuple[ComplexArray, ComplexArray]:
    """Order four Floquet waves (any order in) as ``[right 1, right 2, left 1, left 2]``.

    Right waves have ``|lambda| < 1`` or, undamped, carry power towards ``+x``; left wave
    ``j`` is the one whose multiplier is closest to ``1 / lambda_Rj``.

    Parameters
    ----------
    multipliers : ndarray of complex, shape (n, 4)
    vectors : ndarray of complex, shape (n, m, 4)
    flux : ndarray of float, shape (n, 4)
        Power of each wave towards ``+x``.
    """
    lam = multipliers
    ln_mod = np.log(np.maximum(np.abs(lam), np.finfo(float).tiny))
    undamped = np.abs(ln_mod) < PROPAGATING_TOLERANCE
    score = np.where(undamped, np.sign(flux) * np.inf, -ln_mod)  # > 0: towards +x
    out_lam = np.empty_like(lam)
    out_vec = np.empty_like(vectors)
    for i in range(lam.shape[0]):
        order = np.argsort(-score[i], kind="stable")
        right, left = order[:2], order[2:]
        match = np.abs(lam[i, right][:, None] * lam[i, left][None, :] - 1)
        if match[0, 0] + match[1, 1] > match[0, 1] + match[1, 0]:
            left = left[::-1]
        cols = np.concatenate([right, left])
        out_lam[i], out_vec[i] = lam[i, cols], vectors[i][:, cols]
    return out_lam, out_vec


def sort_principal(
    multipliers: ComplexArray, vectors: ComplexArray
) -> tuple[ComplexArray, ComplexArray]:
    """Pairs reordered so that the least attenuated right wave comes first.

    ``multipliers`` (n, 4), ``vectors`` (n, m, 4) in the order of :func:`classify`.
    """
    order = np.argsort(-np.abs(multipliers[:, :2]), axis=-1, kind="stable")
    order = np.concatenate([order, order + 2], axis=-1)
    return (
        np.take_along_axis(multipliers, order, axis=-1),
        np.take_along_axis(vectors, order[:, None, :], axis=-1),
    )


def _det3(x: ComplexArray) -> ComplexArray:
    return np.asarray(
        x[..., 0, 0] * (x[..., 1, 1] * x[..., 2, 2] - x[..., 1, 2] * x[..., 2, 1])
        - x[..., 0, 1] * (x[..., 1, 0] * x[..., 2, 2] - x[..., 1, 2] * x[..., 2, 0])
        + x[..., 0, 2] * (x[..., 1, 0] * x[..., 2, 1] - x[..., 1, 1] * x[..., 2, 0]),
        dtype=np.complex128,
    )


def null_vectors(x: ComplexArray) -> ComplexArray:
    """Null vectors of singular 4x4 matrices (..., 4, 4): the adjugate's largest column,
    shape (..., 4)."""
    cof = np.empty(x.shape, dtype=np.complex128)
    for i in range(4):
        rows = [r for r in range(4) if r != i]
        for j in range(4):
            cols = [c for c in range(4) if c != j]
            cof[..., i, j] = (-1) ** (i + j) * _det3(x[..., rows, :][..., cols])
    # column i of adj(X) is row i of the cofactor matrix
    best = np.argmax(np.sum(np.abs(cof) ** 2, axis=-1), axis=-1)
    return np.asarray(np.take_along_axis(cof, best[..., None, None], axis=-2)[..., 0, :])


@dataclass(frozen=True)
class StateWaves:
    """Floquet waves of a cell in the scaled state basis (:func:`state_floquet`).

    Every wave is described inside cell 0 ``[0, P]``: a right wave normalised at ``x = 0``
    (it decays towards ``+x``), a left wave at ``x = P`` (it decays towards ``-x``), so that
    no wave is large anywhere in the cell.
    """

    scaled: ScaledRail
    """The scaled equations (length = period)."""
    multipliers: ComplexArray
    """``lambda`` per period, ``[right 1, right 2, left 1, left 2]``, shape (n_freq, 4)."""
    starts: ComplexArray
    """Scaled state of wave ``k`` at the start of segment ``s`` (just right of the
    attachment there), shape (n_freq, n_seg, 4, 4 waves)."""


def state_floquet(
    rail: RailProperties,
    omega: FloatArray,
    positions: FloatArray,
    stiffness: ComplexArray,
    period: float,
) -> StateWaves:
    """Floquet waves from the cell transfer matrix of the scaled state.

    ``T_cell`` has eigenvalues in pairs ``lambda, 1/lambda`` (symplectic):
    ``z = lambda + 1/lambda`` solves ``z^2 - tr(T) z + (m2 - 2) = 0``, ``m2`` the sum of its
    principal 2x2 minors; the waves are null vectors of ``T - lambda I`` (adjugate). A
    frequency whose residual exceeds :data:`RESIDUAL_TOLERANCE` is redone with LAPACK.

    Parameters
    ----------
    omega : ndarray, shape (n_freq,)
    positions : ndarray, shape (n_att,)
        Sorted, in ``[0, period)`` [m].
    stiffness : ndarray of complex, shape (n_freq, n_att) [N/m]
    period : float [m]

    Returns
    -------
    StateWaves
    """
    sc = scaled_rail(rail, omega, period)
    n = omega.size
    edges = np.concatenate([[0.0], positions, [period]])
    n_seg = edges.size - 1
    if n == 0:
        return StateWaves(sc, np.empty((0, 4), np.complex128), np.empty((0, n_seg, 4, 4), complex))
    segment = scaled_transfer(sc, np.broadcast_to(np.diff(edges) / period, (n, n_seg)))
    k_scaled = stiffness * (period**3 / rail.bending_stiffness)
    starts = np.empty((n, n_seg, 4, 4), dtype=np.complex128)
    starts[:, 0] = np.eye(4)
    for s in range(1, n_seg):
        state = segment[:, s - 1] @ starts[:, s - 1]
        state[:, 3] += k_scaled[:, s - 1, None] * state[:, 0]  # Q~ += k~ w~ (attachment)
        starts[:, s] = state
    t_cell = segment[:, -1] @ starts[:, -1]

    trace = np.trace(t_cell, axis1=1, axis2=2)
    minors = np.zeros(n, dtype=np.complex128)
    for i in range(4):
        for j in range(i + 1, 4):
            minors += t_cell[:, i, i] * t_cell[:, j, j] - t_cell[:, i, j] * t_cell[:, j, i]
    z = quadratic_roots(np.ones(n, dtype=np.complex128), -trace, minors - 2)
    lam_r = outgoing_root(z)
    lam = np.concatenate([lam_r, 1 / lam_r], axis=-1)
    eye = np.eye(4, dtype=np.complex128)
    vec = normalise_columns(
        np.swapaxes(null_vectors(t_cell[:, None] - lam[:, :, None, None] * eye), 1, 2)
    )
    undamped = np.abs(np.abs(lam_r) - 1) < PROPAGATING_TOLERANCE
    if undamped.any():
        flux = power_flow(omega, vec[:, :, :2] / sc.scale[None, :, None])
        for j in range(2):
            r = np.flatnonzero(undamped[:, j] & (flux[:, j] < 0))
            lam[r, j], lam[r, j + 2] = lam[r, j + 2], lam[r, j].copy()
            right = vec[r, :, j].copy()
            vec[r, :, j] = vec[r, :, j + 2]
            vec[r, :, j + 2] = right
    mapped = t_cell @ vec - lam[:, None, :] * vec
    size = 1 + np.sqrt(np.sum(np.abs(t_cell) ** 2, axis=(1, 2)))
    residual = np.sqrt(np.sum(np.abs(mapped) ** 2, axis=1)) / (size[:, None] * (1 + np.abs(lam)))
    bad = ~np.all(residual <= RESIDUAL_TOLERANCE, axis=1)  # nan counts as bad
    if bad.any():
        r = np.flatnonzero(bad)
        values, vectors = np.linalg.eig(t_cell[r])
        vectors = normalise_columns(np.asarray(vectors, dtype=np.complex128))
        flux = power_flow(omega[r], vectors / sc.scale[None, :, None])
        lam[r], vec[r] = classify(np.asarray(values, np.complex128), vectors, flux)
    lam, vec = sort_principal(lam, vec)
    at_zero = vec.copy()
    at_zero[:, :, 2:] /= lam[:, None, 2:]  # left waves: unit at x = P, 1/lambda of it at 0
    return StateWaves(sc, lam, starts @ at_zero[:, None])


def state_wave_states(
    waves: StateWaves, positions: FloatArray, offsets: FloatArray
) -> ComplexArray:
    """Physical states ``[w, theta, M, Q]`` of the unit waves at offsets ``eta`` in
    ``[0, P]`` of cell 0 (just right of an attachment there).

    Returns
    -------
    ndarray of complex, shape (n_freq, n_x, 4 components, 4 waves)
    """
    seg, from_left, _ = segment_of(positions, waves.scaled.length, offsets)
    fraction = np.broadcast_to(from_left / waves.scaled.length, (waves.starts.shape[0], seg.size))
    local = scaled_transfer(waves.scaled, fraction)
    scaled = local @ waves.starts[:, seg]  # (n, n_x, 4, 4)
    return np.asarray(scaled / waves.scaled.scale[None, None, :, None], dtype=np.complex128)


def state_wave_displacement(
    waves: StateWaves, positions: FloatArray, offsets: FloatArray
) -> ComplexArray:
    """Displacement of the unit waves at offsets ``eta`` in ``[0, P]`` of cell 0.

    Returns
    -------
    ndarray of complex, shape (n_freq, n_x, 4) [m per unit amplitude]
    """
    seg, from_left, _ = segment_of(positions, waves.scaled.length, offsets)
    fraction = np.broadcast_to(from_left / waves.scaled.length, (waves.starts.shape[0], seg.size))
    row = scaled_displacement_row(waves.scaled, fraction)
    return np.asarray(np.einsum("fxc,fxck->fxk", row, waves.starts[:, seg]), np.complex128)
