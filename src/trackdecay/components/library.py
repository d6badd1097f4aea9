"""Named components and their plain dict forms (layer 2).

* :data:`SLEEPERS` / :func:`sleeper`: half-sleeper presets, rigid and flexible, with sources;
* :data:`PAD_CLASSES` / :func:`pad_class` / :func:`classify_pad`: the CNOSSOS-EU rail-pad
  stiffness classes;

Sources, and how far each value could be checked (public pages, 2025):

* B70 mass 280 kg: the plant maker's report on RAIL.ONE's B70 line (Weckenmann, "RAIL.ONE
  increases its concrete sleeper production capacity", 2018: "it weighs just 280
  kilograms"); a secondary source, the DB data sheet (DBS 918 143) could not be consulted.
  Vendors' pages give 270-340 kg for standard-gauge monoblocks. Length 2.60 m.
* The B70 beam's concrete: E of C50/60 (EN 1992-1-1 Table 3.1) and 2500 kg/m^3, and a
  uniform equivalent rectangle of the same mass (the real B70 tapers towards its centre).
* Timber sleeper: UIC 863 type I B dimensions; 750 kg/m^3, E = 12 GPa and G = E/16 along
  the grain are assumptions (not confirmed from a source): the density of a timber sleeper
  ranges over about 600-1000 kg/m^3 with species and impregnation.
* CNOSSOS-EU pad classes: Commission Directive (EU) 2015/996, Annex II, Table [2.3.b],
  as amended by Commission Delegated Directive (EU) 2021/1226 (which calls the quantity
  *dynamic* stiffness and the stiffest class "Hard (800-1 000 MN/m)"); checked against an
  independent transcription of the amended table (soft 150-250, medium 250 to 800, hard
  800-1 000 MN/m). The Directive gives no loss factor: 0.25 for the classes' typical pads
  is an assumption (a mid value of rubber-like pads).
* B91 (a wider DB sleeper) is not included: no source with its mass and section was found.
* :func:`element_from_dict`, :func:`sleeper_from_dict`, :func:`rail_from_dict`: rebuild a
  component from the plain SI dict its ``as_dict()`` gives (the form a study file will carry;
  a ``"csv"`` key reads a table file instead of inline numbers).

The rails are in :mod:`trackdecay.components.rails`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from trackdecay.components.elements import FractionalZener, StiffnessTable, Viscous
from trackdecay.components.flexible_sleepers import BeamSleeper, SleeperReceptance, SleeperSegment
from trackdecay.model import Ballast, Rail, RailPad, ResilientElement, Sleeper, SleeperModel
from trackdecay.presets import HALF_SLEEPER

# --------------------------------------------------------------------------------------------
# Sleepers

#: Concrete of prestressed monobloc sleepers: E of C50/60 (EN 1992-1-1, Table 3.1: 37 GPa;
#: C55/67: 38 GPa) and the density of reinforced concrete [Pa], [kg/m^3].
CONCRETE_YOUNGS_MODULUS = 38e9
CONCRETE_DENSITY = 2500.0
#: B70 monobloc (Deutsche Bahn): 2.60 m long, 280 kg (see the module docstring).
B70_LENGTH = 2.60
B70_MASS = 280.0
#: Timber sleeper, UIC 863 type I B: 2.60 m x 0.26 m x 0.15 m; density of air-dry beech or
#: oak (an assumption: the mass of a timber sleeper depends on species and impregnation).
TIMBER_LENGTH, TIMBER_WIDTH, TIMBER_HEIGHT = 2.60, 0.26, 0.15
TIMBER_DENSITY = 750.0
TIMBER_YOUNGS_MODULUS = 12e9
#: Rail-seat distance from the sleeper's centre for standard gauge [m] (rail centres about
#: 1.50 m apart: 1435 mm gauge plus a head width).
STANDARD_RAIL_SEAT = 0.75

_B70_AREA = B70_MASS / (CONCRETE_DENSITY * B70_LENGTH)
_B70_HEIGHT = 0.185  # mean height of the equivalent rectangle [m]
_B70_WIDTH = _B70_AREA / _B70_HEIGHT

#: Half-sleeper presets: rigid masses, and beam models of the same sleepers.
SLEEPERS: Mapping[str, SleeperModel] = MappingProxyType(
    {
        "reference": HALF_SLEEPER,
        "B70": Sleeper(B70_MASS / 2),
        "timber": Sleeper(TIMBER_LENGTH * TIMBER_WIDTH * TIMBER_HEIGHT * TIMBER_DENSITY / 2),
        "B70-beam": BeamSleeper.uniform(
            B70_LENGTH,
            _B70_AREA,
            _B70_WIDTH * _B70_HEIGHT**3 / 12,
            CONCRETE_YOUNGS_MODULUS,
            CONCRETE_DENSITY,
            STANDARD_RAIL_SEAT,
            name="B70, uniform-section approximation",
        ),
        "timber-beam": BeamSleeper.uniform(
            TIMBER_LENGTH,
            TIMBER_WIDTH * TIMBER_HEIGHT,
            TIMBER_WIDTH * TIMBER_HEIGHT**3 / 12,
            TIMBER_YOUNGS_MODULUS,
            TIMBER_DENSITY,
            STANDARD_RAIL_SEAT,
            shear_modulus=TIMBER_YOUNGS_MODULUS / 16,
            name="timber, UIC 863 type I B",
        ),
    }
)

#: Where each sleeper preset comes from.
SLEEPER_SOURCES: Mapping[str, str] = MappingProxyType(
    {
        "reference": "Fologea et al. 2024, Table 1: half sleeper 131 kg",
        "B70": "DB monobloc B70: 2.60 m, 280 kg (RAIL.ONE / Weckenmann 2018); half of it",
        "timber": "UIC 863 type I B 2600 x 260 x 150 mm, 750 kg/m^3 assumed; half of it",
        "B70-beam": (
            "B70 as a uniform beam of the same length and mass: rho = 2500 kg/m^3, "
            "E = 38 GPa (EN 1992-1-1 Table 3.1), a 0.185 m high equivalent rectangle"
        ),
        "timber-beam": "UIC 863 type I B, E = 12 GPa and G = E/16 along the grain (assumed)",
    }
)


def sleeper(name: str) -> SleeperModel:
    """The half-sleeper preset ``name`` (:data:`SLEEPERS`)."""
    if name not in SLEEPERS:
        raise ValueError(f"sleeper must be one of {', '.join(map(repr, SLEEPERS))}, got {name!r}")
    return SLEEPERS[name]


# --------------------------------------------------------------------------------------------
# Rail-pad classes


#: Loss factor of a class's typical pad [-] (an assumption: the Directive gives none).
PAD_CLASS_LOSS_FACTOR = 0.25


@dataclass(frozen=True)
class PadClass:
    """A rail-pad stiffness class: dynamic stiffness range [N/m]."""

    name: str
    low: float
    """Lower bound [N/m] (inclusive) of :func:`classify_pad`."""
    high: float
    """Upper bound [N/m] (exclusive, ``inf`` for the stiffest class) of :func:`classify_pad`."""
    nominal: tuple[float, float]
    """The range as the source states it [N/m]."""

    @property
    def typical_stiffness(self) -> float:
        """Geometric middle of the nominal range [N/m]."""
        return math.sqrt(self.nominal[0] * self.nominal[1])

    def typical(self, loss_factor: float = PAD_CLASS_LOSS_FACTOR) -> RailPad:
        """A hysteretic pad of :attr:`typical_stiffness` and ``loss_factor``."""
        return RailPad(self.typical_stiffness, loss_factor)


#: CNOSSOS-EU rail-pad classes (Commission Directive (EU) 2015/996, Annex II, §2.3.2,
#: Table [2.3.b], the pad codes S/M/H of the track transfer function): soft 150-250 MN/m,
#: medium 250-800 MN/m, hard 800-1000 MN/m (dynamic stiffness). The classes here close the
#: gaps: below 250 MN/m soft, from 800 MN/m hard.
#: Nominal ranges as the source states them [N/m].
PAD_CLASS_RANGES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"soft": (150e6, 250e6), "medium": (250e6, 800e6), "hard": (800e6, 1000e6)}
)
PAD_CLASSES: Mapping[str, PadClass] = MappingProxyType(
    {
        "soft": PadClass("soft", 0.0, 250e6, PAD_CLASS_RANGES["soft"]),
        "medium": PadClass("medium", 250e6, 800e6, PAD_CLASS_RANGES["medium"]),
        "hard": PadClass("hard", 800e6, math.inf, PAD_CLASS_RANGES["hard"]),
    }
)


def pad_class(name: str) -> PadClass:
    """The CNOSSOS-EU pad class ``name`` (``"soft"``, ``"medium"``, ``"hard"``)."""
    if name not in PAD_CLASSES:
        raise ValueError(
            f"pad class must be one of {', '.join(map(repr, PAD_CLASSES))}, got {name!r}"
        )
    return PAD_CLASSES[name]


def classify_pad(stiffness: float) -> str:
    """The CNOSSOS-EU class of a pad of (nominal) stiffness ``stiffness`` [N/m]."""
    for c in PAD_CLASSES.values():
        if c.low <= stiffness < c.high:
            return c.name
    raise ValueError(f"pad stiffness must be > 0 N/m, got {stiffness!r}")


# --------------------------------------------------------------------------------------------
# Plain dict forms


def _table_path(data: Mapping[str, Any], where: str) -> str | None:
    path = data.get("csv")
    if path is None:
        return None
    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"{where}.csv must be a file path, got {path!r}")
    return os.fspath(path)


def element_from_dict(data: Mapping[str, Any], role: str = "pad") -> ResilientElement:
    """A pad or ballast element from its dict form (``as_dict()``).

    ``model``: ``"hysteretic"`` (default; a :class:`RailPad` or :class:`Ballast` by ``role``),
    ``"viscous"``, ``"zener"`` or ``"table"`` (inline lists, or ``csv`` = a file path).
    """
    if role not in ("pad", "ballast"):
        raise ValueError(f"role must be 'pad' or 'ballast', got {role!r}")
    fields = dict(data)
    model = fields.pop("model", "hysteretic")
    if model == "hysteretic":
        return (RailPad if role == "pad" else Ballast)(**fields)
    if model == "viscous":
        return Viscous(**fields)
    if model == "zener":
        return FractionalZener(**fields)
    if model == "table":
        path = _table_path(fields, role)
        if path is not None:
            fields.pop("csv")
            return StiffnessTable.from_csv(path, **fields)
        return StiffnessTable(**fields)
    raise ValueError(
        f"{role}.model must be 'hysteretic', 'viscous', 'zener' or 'table', got {model!r}"
    )


def sleeper_from_dict(data: Mapping[str, Any]) -> SleeperModel:
    """A sleeper from its dict form: ``model`` ``"rigid"`` (default), ``"beam"`` or
    ``"receptance"`` (inline ``frequency``, ``real``, ``imag``, or ``csv`` = a file path)."""
    fields = dict(data)
    model = fields.pop("model", "rigid")
    if model == "rigid":
        return Sleeper(**fields)
    if model == "beam":
        segments = tuple(SleeperSegment(**s) for s in fields.pop("segments", ()))
        return BeamSleeper(segments, **fields)
    if model == "receptance":
        path = _table_path(fields, "sleeper")
        if path is not None:
            fields.pop("csv")
            storage = fields.pop("storage_only", False)
            table = SleeperReceptance.from_csv(path, **fields)
            return table.light_damping() if storage else table
        real, imag = fields.pop("real"), fields.pop("imag")
        receptance = tuple(complex(r, i) for r, i in zip(real, imag, strict=True))
        return SleeperReceptance(fields.pop("frequency"), receptance, **fields)
    raise ValueError(f"sleeper.model must be 'rigid', 'beam' or 'receptance', got {model!r}")


def rail_from_dict(data: Mapping[str, Any]) -> Rail:
    """A rail from its dict form (``Rail.as_dict()``)."""
    return Rail(**data)
