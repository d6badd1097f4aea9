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
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.timoshenko import RailProperties


def element_stiffness(rail: RailProperties, length: float) -> NDArray[np.complex128]:
    """Exact static stiffness of a Timoshenko element, dofs ``[w1, theta1, w2, theta2]``."""
    ei = rail.bending_stiffness
    phi = 12 * ei / (rail.shear_stiffness * length**2)
    ell = length
    k = np.array(
        [
            [12, 6 * ell, -12, 6 * ell],
            [6 * ell, (4 + phi) * ell**2, -6 * ell, (2 - phi) * ell**2],
            [-12, -6 * ell, 12, -6 * ell],
            [6 * ell, (2 - phi) * ell**2, -6 * ell, (4 + phi) * ell**2],
        ],
        dtype=np.complex128,
    )
    return np.asarray(ei / ((1 + phi) * ell**3) * k, dtype=np.complex128)


def static_displacement(
    rail: RailProperties,
    support_stiffness: complex,
    sleeper_bay: float,
    force_position: float,
    response_positions: ArrayLike,
    n_bays: int = 80,
) -> NDArray[np.complex128]:
    """Static rail displacement per unit force [m/N] at ``response_positions``.

    Supports ``k`` [N/m] at ``j * sleeper_bay`` for ``|j| <= n_bays`` around the force.

    Returns
    -------
    ndarray of complex, shape (n_resp,)
    """
    xr = np.atleast_1d(np.asarray(response_positions, dtype=np.float64))
    centre = np.round(force_position / sleeper_bay)
    supports = (centre + np.arange(-n_bays, n_bays + 1)) * sleeper_bay
    nodes = np.unique(np.round(np.concatenate([supports, [force_position], xr]), 12))
    n_dof = 2 * nodes.size
    k_global = np.zeros((n_dof, n_dof), dtype=np.complex128)
    for e in range(nodes.size - 1):
        dofs = np.arange(2 * e, 2 * e + 4)
        k_global[np.ix_(dofs, dofs)] += element_stiffness(rail, nodes[e + 1] - nodes[e])
    index = {float(x): i for i, x in enumerate(nodes)}
    for x in np.round(supports, 12):
        k_global[2 * index[float(x)], 2 * index[float(x)]] += support_stiffness
    load = np.zeros(n_dof, dtype=np.complex128)
    load[2 * index[float(np.round(force_position, 12))]] = 1.0
    u = np.linalg.solve(k_global, load)
    return np.asarray([u[2 * index[float(np.round(x, 12))]] for x in xr], dtype=np.complex128)
