"""Library of rail sections with their sources (layer 2).

``RAILS["60E1"]`` or ``trackdecay.rail("60E1")`` (aliases ``"UIC60"``, ``"S49"``, ...).

Section data (area S, vertical second moment I about the horizontal axis, lateral second moment
I_z about the vertical axis, nominal mass per length m) are those of EN 13674-1:2011,
Annex A, for the profiles 49E1, 54E1, 60E1 and 60E2; EN 13674-1 computes the nominal mass as
``S x 7850 kg/m^3`` (within 0.02 % for all four, checked in the tests). Transcription:

* 54E1, 60E1, 60E2: British Steel, "Rail profiles and grades" datasheet (EN 13674-1 profiles),
  as tabulated in the XC finite-element package (``bs_en_13674-1_rail_sections.json``);
  60E1 with the four-digit I = 3038.3 cm^4 and I_z = 512.3 cm^4 of EN 13674-1, as also used by
  the Rolland package (TU Berlin) for its UIC60;
* 49E1: EN 13674-1 Annex A (S = 62.92 cm^2, I = 1816 cm^4, I_z = 319 cm^4, 49.39 kg/m); the
  area and I are those of the reference study's 49 kg/m rail.

What could be checked against public text (2025): the 54E1, 60E1 and 60E2 rows equal the XC
package's British Steel table (S, I, I_z and mass; 60E1 there with the three-digit
I = 3038 cm^4); the 49E1 (S49) mass 49.39 kg/m equals a track builder's profile table. The
49E1 lateral I_z = 319 cm^4 could NOT be confirmed from a public source (it is stored only,
no computation uses it). The attribution of kappa = 0.4 and eta = 0.02 to Thompson (2009)
could not be checked against the book itself; both are the values of the Rolland package and
of the reference study (kappa).

Material and beam constants, the same for every profile (EN 13674-1 gives none):

* E = 210 GPa, G = 81 GPa, rho = 7850 kg/m^3: the reference study (Fologea et al. 2024,
  Table 1) and Rolland's UIC60 test rail;
* kappa = 0.4, the shear coefficient of a rail in *vertical* bending, with the shear stiffness
  written ``kappa G S`` (model.md §2): Thompson, *Railway Noise and Vibration* (Elsevier 2009),
  §3.2, used by the reference study (0.40) and by Rolland (``kapz = 0.4``; its lateral
  ``kapy = 0.54`` is not used by a vertical model);
* eta = 0.02, the rail loss factor of TWINS-type rolling-noise models (Thompson 2009, ch. 3;
  Rolland's UIC60).

``mass_per_length`` is the profile's nominal mass, so the translational inertia is m and the
rotary inertia rho I (:class:`~trackdecay.model.Rail`).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from trackdecay.model import Rail

#: Young's modulus of rail steel [Pa].
STEEL_YOUNGS_MODULUS = 210e9
#: Shear modulus of rail steel [Pa].
STEEL_SHEAR_MODULUS = 81e9
#: Density of rail steel [kg/m^3] (EN 13674-1's nominal masses use it).
STEEL_DENSITY = 7850.0
#: Shear coefficient for vertical bending of a rail [-].
VERTICAL_SHEAR_COEFFICIENT = 0.4
#: Default rail loss factor [-].
RAIL_LOSS_FACTOR = 0.02

#: Profile data in SI (written as cm^2 and cm^4 literals): area [m^2], I [m^4], I_z [m^4],
#: nominal mass [kg/m], source.
PROFILES: Mapping[str, tuple[float, float, float, float, str]] = MappingProxyType(
    {
        "49E1": (62.92e-4, 1816.0e-8, 319.0e-8, 49.39, "EN 13674-1:2011 Annex A"),
        "54E1": (69.77e-4, 2338.0e-8, 419.2e-8, 54.77, "EN 13674-1:2011 A. via British Steel"),
        "60E1": (76.70e-4, 3038.3e-8, 512.3e-8, 60.21, "EN 13674-1:2011 A. via British Steel"),
        "60E2": (76.48e-4, 3022.0e-8, 510.5e-8, 60.03, "EN 13674-1:2011 A. via British Steel"),
    }
)

#: Other names of the profiles.
ALIASES: Mapping[str, str] = MappingProxyType({"S49": "49E1", "UIC60": "60E1", "UIC 60": "60E1"})


def _build(name: str) -> Rail:
    area, second, lateral, mass, _ = PROFILES[name]
    return Rail(
        youngs_modulus=STEEL_YOUNGS_MODULUS,
        shear_modulus=STEEL_SHEAR_MODULUS,
        density=STEEL_DENSITY,
        area=area,
        second_moment=second,
        shear_coefficient=VERTICAL_SHEAR_COEFFICIENT,
        loss_factor=RAIL_LOSS_FACTOR,
        name=name,
        mass_per_length=mass,
        lateral_second_moment=lateral,
    )


#: The rail library, by EN 13674-1 name.
RAILS: Mapping[str, Rail] = MappingProxyType({name: _build(name) for name in PROFILES})


def rail(name: str) -> Rail:
    """The library rail ``name`` (``"49E1"``, ``"54E1"``, ``"60E1"``, ``"60E2"`` or an alias
    such as ``"UIC60"``).

    Raises
    ------
    ValueError
        Naming the accepted names.
    """
    key = ALIASES.get(name, name)
    if key not in RAILS:
        names = ", ".join(map(repr, [*RAILS, *ALIASES]))
        raise ValueError(f"rail must be one of {names}, got {name!r}")
    return RAILS[key]
