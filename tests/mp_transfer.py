"""The cell transfer matrix in mpmath (high precision), independent of the solvers.

``exp(A l)`` of the beam's first-order equations (periodic.py module docstring) by mpmath's
own matrix exponential, and the attachments' jumps ``Q += k w``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from trackdecay.timoshenko import RailProperties


def cell_transfer_eigenvalues(
    rail: RailProperties,
    frequency: float,
    positions: NDArray[np.float64],
    stiffness: NDArray[np.complex128],
    period: float,
) -> list[complex]:
    """Eigenvalues of ``T_cell`` at ``frequency`` [Hz] (attachments at ``positions`` [m] of
    stiffness ``stiffness`` [N/m], shape (n_att,)), at the current ``mpmath.mp.dps``,
    sorted by modulus."""
    import mpmath as mp

    om = 2 * mp.pi * mp.mpf(frequency)
    loss = 1 + 1j * mp.mpf(rail.loss_factor)
    ei = mp.mpf(rail.youngs_modulus) * mp.mpf(rail.second_moment) * loss
    kgs = mp.mpf(rail.shear_coefficient) * mp.mpf(rail.shear_modulus) * mp.mpf(rail.area) * loss
    rho_s = mp.mpf(rail.density) * mp.mpf(rail.area)
    rho_i = mp.mpf(rail.density) * mp.mpf(rail.second_moment)
    a = mp.matrix(
        [
            [0, 1, 0, 1 / kgs],
            [0, 0, 1 / ei, 0],
            [0, -rho_i * om**2, 0, -1],
            [-rho_s * om**2, 0, 0, 0],
        ]
    )
    edges = [0.0, *positions, period]
    t: Any = mp.expm(a * mp.mpf(edges[1] - edges[0]))
    for j in range(len(positions)):
        jump = mp.eye(4)
        jump[3, 0] = mp.mpc(stiffness[j].real, stiffness[j].imag)
        t = mp.expm(a * mp.mpf(edges[j + 2] - edges[j + 1])) * jump * t
    return sorted((complex(v) for v in mp.eig(t, left=False, right=False)), key=abs)
