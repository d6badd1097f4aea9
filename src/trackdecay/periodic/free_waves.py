"""The four free waves of the rail as state vectors (periodic.md, ingredients).

``exp(eps x)`` with ``eps`` in ``[-beta1, -i beta2, +beta1, +i beta2]`` (the first two decay
or travel towards ``+x``), each normalised to ``w = 1``; the state ``[w, theta, M, Q]`` and its
sign convention are those of :mod:`trackdecay.periodic`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.timoshenko import RailProperties, green_coefficients, wave_rotation_factor

ComplexArray = NDArray[np.complex128]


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
