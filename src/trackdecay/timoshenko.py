"""Free infinite Timoshenko rail: wavenumbers and Green's functions (spec/model.md §1-2).

Conventions (used throughout the package)
-----------------------------------------
* Time dependence ``exp(+i omega t)``; every field is a complex amplitude.
* ``w`` is the vertical rail displacement, positive in the direction of the force.
* Hysteretic damping by complex moduli: ``E (1 + i eta)``, ``G (1 + i eta)``.
* A passive point receptance has ``Im(w / F) <= 0``.
* SI units everywhere.

The rail equations (model.md §2) for displacement ``w`` and rotation ``theta`` under a load
``q`` in the ``+w`` direction::

    kappa G S (w'' - theta') + omega^2 rho S w = -q
    E I theta'' + kappa G S (w' - theta) + omega^2 rho I theta = 0

Free waves are ``exp(-beta1 |x|)`` (evanescent below the cut-off) and ``exp(-i beta2 |x|)``
(propagating).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class RailProperties:
    """Rail section data in the form the equations use (all SI).

    Layer-1 functions take this small record instead of six loose arguments; the layer-2
    :class:`trackdecay.model.Rail` converts itself with ``Rail.properties``.
    """

    youngs_modulus: float
    """Young's modulus E [Pa]."""
    shear_modulus: float
    """Shear modulus G [Pa]."""
    density: float
    """Density rho [kg/m^3]."""
    area: float
    """Cross-section area S [m^2]."""
    second_moment: float
    """Second moment of area I [m^4]."""
    shear_coefficient: float
    """Timoshenko shear coefficient kappa [-]."""
    loss_factor: float = 0.0
    """Rail loss factor eta [-], applied to both moduli."""
    mass_per_length: float | None = None
    """Translational inertia m [kg/m]; ``None``: rho S. The rotary inertia is always rho I."""

    @property
    def complex_youngs(self) -> complex:
        """E (1 + i eta) [Pa]."""
        return self.youngs_modulus * (1 + 1j * self.loss_factor)

    @property
    def complex_shear(self) -> complex:
        """G (1 + i eta) [Pa]."""
        return self.shear_modulus * (1 + 1j * self.loss_factor)

    @property
    def bending_stiffness(self) -> complex:
        """E I (1 + i eta) [N m^2]."""
        return self.complex_youngs * self.second_moment

    @property
    def shear_stiffness(self) -> complex:
        """kappa G S (1 + i eta) [N]."""
        return self.shear_coefficient * self.complex_shear * self.area

    @property
    def translational_mass(self) -> float:
        """Mass per length m [kg/m] of the ``omega^2 m w`` term: ``mass_per_length`` or rho S."""
        return self.density * self.area if self.mass_per_length is None else self.mass_per_length

    @property
    def mass_ratio(self) -> float:
        """``m / (rho S)`` [-]; exactly 1.0 when ``mass_per_length`` is not given."""
        if self.mass_per_length is None:
            return 1.0
        return self.mass_per_length / (self.density * self.area)

    @property
    def cutoff_frequency(self) -> float:
        """Timoshenko cut-off f_c = sqrt(kappa G S / (rho I)) / (2 pi) [Hz]."""
        return float(
            np.sqrt(
                self.shear_coefficient
                * self.shear_modulus
                * self.area
                / (self.density * self.second_moment)
            )
            / (2 * np.pi)
        )


def decaying_root(square: ArrayLike) -> ComplexArray:
    """Square root ``b`` of ``square`` with ``exp(-b r)`` decaying or outgoing for ``r > 0``.

    Picks ``Re b > 0``; where ``Re b`` vanishes (undamped propagating wave) it picks
    ``Im b > 0`` so that ``exp(-b r) = exp(-i |Im b| r)`` travels outwards under the
    ``exp(+i omega t)`` convention.
    """
    root = np.sqrt(np.asarray(square, dtype=np.complex128))
    scale = np.abs(root)
    tie = np.abs(root.real) <= 1e-12 * scale
    flip = np.where(tie, root.imag < 0, root.real < 0)
    return np.where(flip, -root, root)


def wavenumbers(rail: RailProperties, omega: ArrayLike) -> tuple[ComplexArray, ComplexArray]:
    """Timoshenko wavenumbers ``beta1, beta2`` of the free rail (model.md §2).

    ``beta1`` belongs to the wave ``exp(-beta1 |x|)`` (evanescent below the cut-off, a second
    propagating wave above it) and ``beta2`` to ``exp(-i beta2 |x|)`` (propagating).
    Branches: ``Re beta1 >= 0`` and ``Im beta2 <= 0`` (decay away from the source), ties
    broken towards outgoing waves.

    The roots ``s = lambda^2`` of ``E I s^2 + w^2 (rho I + m E/kG) s + m w^2 (rho I w^2/kGS
    - 1) = 0`` (``m`` the translational mass per length, ``rho S`` unless given) are
    ``s+ = beta1^2`` and ``s- = -beta2^2``; ``s-`` is formed without
    cancellation and ``s+ = c / s-`` from the product of the roots, which keeps ``beta1``
    accurate near the cut-off and at very low frequency.

    Parameters
    ----------
    rail : RailProperties
    omega : array_like
        Angular frequency [rad/s], any shape, > 0.

    Returns
    -------
    beta1, beta2 : ndarray of complex, shape of ``omega`` [1/m]
    """
    w = np.asarray(omega, dtype=np.float64)
    e_mod = rail.complex_youngs
    mu = rail.mass_ratio  # m / (rho S), 1.0 unless the mass per length is given apart
    ratio = mu * e_mod / (rail.shear_coefficient * rail.complex_shear)  # m E / (rho S kappa G)
    rho = rail.density
    # Eq. (model.md §2), translational mass m = mu rho S, rotary rho I:
    # beta^2 = rho w^2 / (2E) [sqrt((mu E/kG - 1)^2 + 4 mu S E / (rho I w^2)) -+ (mu E/kG + 1)]
    disc = np.sqrt(
        (ratio - 1) ** 2 + 4 * mu * rail.area * e_mod / (rho * rail.second_moment * w**2)
    )
    disc = np.where((disc * np.conj(ratio + 1)).real < 0, -disc, disc)
    s_minus = rho * w**2 / (2 * e_mod) * (-(ratio + 1) - disc)
    product = (
        mu
        * rho
        * w**2
        * (
            rho * rail.second_moment * w**2 / (rail.shear_coefficient * rail.complex_shear)
            - rail.area
        )
        / (e_mod * rail.second_moment)
    )
    s_plus = product / s_minus
    beta1 = decaying_root(s_plus)
    # s- = -beta2^2; exp(-i beta2 r) = exp(-b r) with b = decaying_root(s-), so beta2 = -i b.
    beta2 = -1j * decaying_root(s_minus)
    return beta1, beta2


def green_coefficients(
    rail: RailProperties, omega: ArrayLike
) -> tuple[ComplexArray, ComplexArray, ComplexArray, ComplexArray]:
    """Coefficients of ``g_T(r) = C1 exp(-beta1 r) + C2 exp(-i beta2 r)`` (model.md §2).

    From ``g_T = (rho I w^2/(kGS) - 1) g + (EI/(kGS)) d^2g/dxi^2`` with
    ``g = [beta2 exp(-beta1 r) + i beta1 exp(-i beta2 r)]
    / [2 beta1 beta2 (beta1^2 + beta2^2) EI]``.

    Returns
    -------
    c1, c2, beta1, beta2 : ndarray of complex, shape of ``omega``
        ``c1, c2`` [m/N], ``beta1, beta2`` [1/m].
    """
    w = np.asarray(omega, dtype=np.float64)
    beta1, beta2 = wavenumbers(rail, w)
    ei = rail.bending_stiffness
    kgs = rail.shear_stiffness
    base = rail.density * rail.second_moment * w**2 / kgs - 1
    total = beta1**2 + beta2**2
    # The closed form divides (base + EI beta1^2 / kGS) by beta1, and both vanish at the
    # cut-off. With beta1^2 = m w^2 base / (EI s-), s- = -beta2^2 (see wavenumbers),
    # base = -beta1^2 EI beta2^2 / (m w^2), which cancels beta1 exactly:
    c1 = beta1 * (1 / kgs - beta2**2 / (rail.translational_mass * w**2)) / (2 * total)
    c2 = 1j * (base - ei * beta2**2 / kgs) / (2 * beta2 * total * ei)
    return c1, c2, beta1, beta2


def green(rail: RailProperties, omega: ArrayLike, distance: ArrayLike) -> ComplexArray:
    """Free-rail Green's function ``g_T(r, omega)``: displacement at distance ``r`` per unit force.

    Parameters
    ----------
    rail : RailProperties
    omega : array_like, shape (n_freq,)
        Angular frequency [rad/s].
    distance : array_like, any shape ``s``
        Distance ``|x - xi|`` [m] (the sign is ignored: ``g_T`` is even).

    Returns
    -------
    ndarray of complex, shape ``(n_freq, *s)`` [m/N]
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    r = np.abs(np.asarray(distance, dtype=np.float64))
    c1, c2, beta1, beta2 = green_coefficients(rail, w)
    expand = (slice(None),) + (None,) * r.ndim
    return c1[expand] * np.exp(-beta1[expand] * r) + c2[expand] * np.exp(-1j * beta2[expand] * r)


def euler_bernoulli_green(
    bending_stiffness: complex, mass_per_length: float, omega: ArrayLike, distance: ArrayLike
) -> ComplexArray:
    """Euler-Bernoulli free-beam Green's function (model.md §2, limit check).

    ``-(exp(-k r) + i exp(-i k r)) / (4 E I k^3)``, ``k^4 = rho S omega^2 / (E I)``, with
    ``k`` the fourth root whose waves decay (``Re k > 0`` for a lossy beam).

    Returns
    -------
    ndarray of complex, shape ``(n_freq, *distance.shape)`` [m/N]
    """
    w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
    r = np.abs(np.asarray(distance, dtype=np.float64))
    # principal fourth root: Re k > 0 and Im k <= 0 when E I has a positive imaginary part,
    # so both exp(-k r) and exp(-i k r) decay.
    k = np.sqrt(np.sqrt(mass_per_length * w**2 / bending_stiffness + 0j))
    expand = (slice(None),) + (None,) * r.ndim
    kk = k[expand]
    return -(np.exp(-kk * r) + 1j * np.exp(-1j * kk * r)) / (4 * bending_stiffness * kk**3)


def wave_rotation_factor(
    rail: RailProperties, omega: ArrayLike, exponent: ArrayLike
) -> ComplexArray:
    """Rotation per unit displacement of a free wave ``exp(lambda x)``: ``theta / w``.

    ``theta = (lambda + m omega^2 / (kappa G S lambda)) w`` (model.md §2), from the first beam
    equation with no load (``m = mu rho S``).
    """
    w = np.asarray(omega, dtype=np.float64)
    lam = np.asarray(exponent, dtype=np.complex128)
    mu = rail.mass_ratio
    return lam + mu * rail.density * w**2 / (rail.shear_coefficient * rail.complex_shear * lam)
