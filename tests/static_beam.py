"""Independent static solution: a Timoshenko beam on equally spaced elastic supports.

The exact stiffness matrix of a shear-deformable beam element (J. S. Przemieniecki, *Theory
of Matrix Structural Analysis*, McGraw-Hill, 1968, beam element including shear deformation),
dofs ``[w1, theta1, w2, theta2]`` with ``theta ~ w'``::

    K = EI / ((1 + Phi) l^3) [[ 12,   6l,          -12,  6l        ],
                              [ 6l,   (4 + Phi) l^2, -6l, (2 - Phi) l^2],
                              [-12,  -6l,           12, -6l        ],
                              [ 6l,   (2 - Phi) l^2, -6l, (4 + Phi) l^2]],
    Phi = 12 EI / (kappa G S l^2)

is exact for loads at the nodes (the unloaded static Timoshenko beam has a cubic ``w`` and a
quadratic ``theta``, which its shape functions reproduce). A chain of these elements with
nodes at every support, at the force and at the response points, springs at the supports and
the rail's complex moduli is therefore the exact static solution of the supported rail, up to
the free ends of the chain, whose influence decays by about ``exp(-n_bays)``. Nothing here is
shared with the transfer matrices or Green's functions of the solvers under test.

The chain is assembled and solved in mpmath at :data:`DIGITS` digits (one block-tridiagonal
elimination, 2x2 blocks per node). In double precision a node a distance ``d`` from a support
(a force ``1e-11`` of a bay from a sleeper) makes an element of stiffness ``~ kappa G S / d``
beside supports of ``k``: the elimination loses about ``kappa G S / (k d)`` times the machine
epsilon (1e-4 of the receptance at ``d = 5e-12`` m, 3e-7 at ``5e-9`` m on a 20 MN/m track),
which the solvers under test do not.
"""

from __future__ import annotations

from typing import Any

import mpmath as mp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.timoshenko import RailProperties

#: Working precision of the static solution [decimal digits].
DIGITS = 40


def element_stiffness(ei: Any, kgs: Any, length: Any) -> list[list[Any]]:
    """Exact static stiffness of a Timoshenko element, dofs ``[w1, theta1, w2, theta2]``
    (mpmath numbers: bending and shear stiffness [N m^2], [N], length [m])."""
    ell = length
    phi = 12 * ei / (kgs * ell**2)
    c = ei / ((1 + phi) * ell**3)
    k = [
        [12, 6 * ell, -12, 6 * ell],
        [6 * ell, (4 + phi) * ell**2, -6 * ell, (2 - phi) * ell**2],
        [-12, -6 * ell, 12, -6 * ell],
        [6 * ell, (2 - phi) * ell**2, -6 * ell, (4 + phi) * ell**2],
    ]
    return [[c * v for v in row] for row in k]


def _inverse2(a: list[list[Any]]) -> list[list[Any]]:
    det = a[0][0] * a[1][1] - a[0][1] * a[1][0]
    return [[a[1][1] / det, -a[0][1] / det], [-a[1][0] / det, a[0][0] / det]]


def _product2(a: list[list[Any]], b: list[list[Any]]) -> list[list[Any]]:
    return [[a[i][0] * b[0][j] + a[i][1] * b[1][j] for j in range(2)] for i in range(2)]


def static_displacement(
    rail: RailProperties,
    support_stiffness: complex,
    sleeper_bay: float,
    force_position: float,
    response_positions: ArrayLike,
    n_bays: int = 80,
    digits: int = DIGITS,
) -> NDArray[np.complex128]:
    """Static rail displacement per unit force [m/N] at ``response_positions``.

    Supports ``k`` [N/m] at ``j * sleeper_bay`` for ``|j| <= n_bays`` around the force;
    ``digits`` the working precision (15: about double precision).

    Returns
    -------
    ndarray of complex, shape (n_resp,)
    """
    xr = np.atleast_1d(np.asarray(response_positions, dtype=np.float64))
    centre = np.round(force_position / sleeper_bay)
    supports = (centre + np.arange(-n_bays, n_bays + 1)) * sleeper_bay
    nodes = np.unique(np.round(np.concatenate([supports, [force_position], xr]), 12))
    index = {float(x): i for i, x in enumerate(nodes)}
    with mp.workdps(digits):
        ei = mp.mpc(complex(rail.bending_stiffness).real, complex(rail.bending_stiffness).imag)
        kgs = mp.mpc(complex(rail.shear_stiffness).real, complex(rail.shear_stiffness).imag)
        # block-tridiagonal K: diagonal blocks diag[i], upper blocks upper[i] (i, i + 1)
        zero = mp.mpc(0)
        diag = [[[zero, zero], [zero, zero]] for _ in nodes]
        upper = []
        elements: dict[Any, list[list[Any]]] = {}  # by length: most are one bay
        for e in range(nodes.size - 1):
            length = mp.mpf(nodes[e + 1]) - mp.mpf(nodes[e])  # exact at DIGITS
            if length not in elements:
                elements[length] = element_stiffness(ei, kgs, length)
            k = elements[length]
            for i in range(2):
                for j in range(2):
                    diag[e][i][j] += k[i][j]
                    diag[e + 1][i][j] += k[2 + i][2 + j]
            upper.append([[k[0][2], k[0][3]], [k[1][2], k[1][3]]])
        spring = mp.mpc(complex(support_stiffness).real, complex(support_stiffness).imag)
        for x in np.round(supports, 12):
            diag[index[float(x)]][0][0] += spring
        load = [[zero, zero] for _ in nodes]
        load[index[float(np.round(force_position, 12))]][0] = mp.mpc(1)
        # elimination from the left (K symmetric: the lower blocks are upper^T)
        for i in range(1, nodes.size):
            up = upper[i - 1]
            lower = [[up[0][0], up[1][0]], [up[0][1], up[1][1]]]
            factor = _product2(lower, _inverse2(diag[i - 1]))
            shift = _product2(factor, up)
            for r in range(2):
                load[i][r] -= factor[r][0] * load[i - 1][0] + factor[r][1] * load[i - 1][1]
                for c in range(2):
                    diag[i][r][c] -= shift[r][c]
        # back substitution
        u: list[list[Any]] = [[zero, zero] for _ in nodes]
        for i in range(nodes.size - 1, -1, -1):
            rhs = list(load[i])
            if i < nodes.size - 1:
                for r in range(2):
                    rhs[r] -= upper[i][r][0] * u[i + 1][0] + upper[i][r][1] * u[i + 1][1]
            inv = _inverse2(diag[i])
            u[i] = [inv[r][0] * rhs[0] + inv[r][1] * rhs[1] for r in range(2)]
        values = [complex(u[index[float(np.round(x, 12))]][0]) for x in xr]
    return np.asarray(values, dtype=np.complex128)
