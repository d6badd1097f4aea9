"""Track parameters as typed, frozen, validated objects (layer 2).

Each class holds the data of one component with its unit in the field docstring and checks
it in ``__post_init__``: a bad value raises ``ValueError`` naming the field, the value and the
accepted range (:data:`trackdecay.units.PLAUSIBLE`); a valid value that looks like a unit
slip gives a :class:`~trackdecay.units.PlausibilityWarning`. Every numeric field takes a plain
SI number, a string with units (``"150 MN/m"``) or a pint quantity (:mod:`trackdecay.units`). The
classes add no algorithm of their own: they call the layer-1 functions of
:mod:`trackdecay.supports`, :mod:`trackdecay.viscoelastic`, :mod:`trackdecay.dampers` and
:mod:`trackdecay.timoshenko`.

A :class:`Support` is a pad, a sleeper and the ballast in series. Pads and ballast are
*resilient elements* (:class:`ResilientElement`: ``dynamic_stiffness(omega)``,
``light_damping()``, a nominal ``stiffness``): the hysteretic :class:`RailPad` and
:class:`Ballast` here, the frequency-dependent laws in
:mod:`trackdecay.components.elements`. Sleepers
are :class:`SleeperModel` objects (``seat_stiffness(omega, ballast_stiffness)``): the rigid
:class:`Sleeper` here, flexible ones in :mod:`trackdecay.components.flexible_sleepers`.

Light-damping limit (model.md §9, used for the main frequencies): every component's dynamic
stiffness is replaced by its storage (real) part, frequency by frequency: loss factors and
dashpots go to zero, a frequency-dependent pad keeps its stiffening.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import dampers, supports, units, viscoelastic
from trackdecay.timoshenko import RailProperties

#: Largest loss factor accepted [-]; beyond it a hysteretic model means nothing physical.
MAX_LOSS_FACTOR = 2.0
#: Smallest distance between a damper and a support, or between two attachments [m].
MIN_SEPARATION = 1e-6


def check_positive(owner: str, name: str, value: object, unit: str = "") -> float:
    """``value`` (SI number, string with units or pint quantity) in SI as a float; finite,
    > 0 and inside the valid range of ``units.PLAUSIBLE["owner.name"]``, else ``ValueError``.
    Warns (:class:`~trackdecay.units.PlausibilityWarning`) when outside its plausible range."""
    where = f"{owner}.{name}"
    number = units.to_si(value, unit, where, name.replace("_", " "))
    if not math.isfinite(number) or number <= 0:
        raise ValueError(f"{where} must be a finite number > 0, got {value!r}")
    units.check_range(where, number, stacklevel=4)
    return number


def check_loss_factor(owner: str, name: str, value: object) -> float:
    """Return ``value`` if finite and in ``[0, MAX_LOSS_FACTOR]``, else raise ``ValueError``."""
    number = units.to_si(value, "", f"{owner}.{name}", "loss factor", "0.25")
    if not math.isfinite(number) or not 0 <= number <= MAX_LOSS_FACTOR:
        raise ValueError(
            f"{owner}.{name} must be a loss factor in [0, {MAX_LOSS_FACTOR}], got {value!r}"
        )
    return number


def set_field(obj: object, name: str, value: object) -> None:
    """Set ``obj.name = value`` on a frozen dataclass (its ``__post_init__`` normalising)."""
    object.__setattr__(obj, name, value)


#: SI unit of every numeric field of the rail.
RAIL_UNITS = {
    "youngs_modulus": "Pa",
    "shear_modulus": "Pa",
    "density": "kg/m^3",
    "area": "m^2",
    "second_moment": "m^4",
    "shear_coefficient": "",
}


@dataclass(frozen=True)
class Rail:
    """Timoshenko rail section (model.md §2)."""

    youngs_modulus: float
    """Young's modulus E [Pa]."""
    shear_modulus: float
    """Shear modulus G [Pa]."""
    density: float
    """Density rho [kg/m^3]; the rotary inertia per length is rho I."""
    area: float
    """Cross-section area S [m^2]."""
    second_moment: float
    """Second moment of area I [m^4] (vertical bending, about the horizontal axis)."""
    shear_coefficient: float
    """Timoshenko shear coefficient kappa [-], in (0, 1]; the shear stiffness is kappa G S."""
    loss_factor: float = 0.0
    """Loss factor eta [-], acting on both moduli."""
    name: str = ""
    """Free label, e.g. ``"49E1"``."""
    mass_per_length: float | None = None
    """Translational inertia m [kg/m]; ``None``: rho S. Codes that carry the mass per length
    apart from rho S (a profile's nominal mass) give it here; rho I stays the rotary one."""
    lateral_second_moment: float | None = None
    """Second moment about the vertical axis I_z [m^4] (lateral bending; stored, not used)."""

    def __post_init__(self) -> None:
        for f, unit in RAIL_UNITS.items():
            set_field(self, f, check_positive("Rail", f, getattr(self, f), unit))
        if self.shear_coefficient > 1:
            raise ValueError(
                f"Rail.shear_coefficient must be in (0, 1], got {self.shear_coefficient!r}"
            )
        set_field(self, "loss_factor", check_loss_factor("Rail", "loss_factor", self.loss_factor))
        for f, unit in (("mass_per_length", "kg/m"), ("lateral_second_moment", "m^4")):
            if getattr(self, f) is not None:
                set_field(self, f, check_positive("Rail", f, getattr(self, f), unit))

    @property
    def translational_mass(self) -> float:
        """Mass per length m [kg/m]: ``mass_per_length``, or rho S when not given."""
        return self.properties.translational_mass

    @property
    def rotary_inertia(self) -> float:
        """Rotary inertia per length rho I [kg m]."""
        return self.density * self.second_moment

    @property
    def properties(self) -> RailProperties:
        """The layer-1 record of this rail."""
        return RailProperties(
            self.youngs_modulus,
            self.shear_modulus,
            self.density,
            self.area,
            self.second_moment,
            self.shear_coefficient,
            self.loss_factor,
            self.mass_per_length,
        )

    def as_dict(self) -> dict[str, Any]:
        """Plain SI numbers (and the name); ``Rail(**rail.as_dict())`` rebuilds it."""
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


@runtime_checkable
class ResilientElement(Protocol):
    """A rail pad, the ballast or any spring-like element: a dynamic stiffness [N/m]."""

    @property
    def stiffness(self) -> float:
        """Nominal (static or reference) stiffness [N/m], for labels and grid coordinates."""
        ...

    def dynamic_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Complex stiffness ``K(omega)`` [N/m], shape of ``omega``, ``Im K >= 0``."""
        ...

    def light_damping(self) -> ResilientElement:
        """The element whose dynamic stiffness is ``Re K(omega)``: the light-damping limit."""
        ...

    def as_dict(self) -> dict[str, Any]:
        """Plain SI numbers with the law's name under ``"model"``."""
        ...


@runtime_checkable
class SleeperModel(Protocol):
    """What lies between the pad and the ballast: a rail-seat dynamic stiffness."""

    @property
    def mass(self) -> float:
        """Mass of the half sleeper under one rail [kg]."""
        ...

    def seat_stiffness(
        self, omega: ArrayLike, ballast_stiffness: ArrayLike
    ) -> NDArray[np.complex128]:
        """Rail-seat dynamic stiffness on ballast ``ballast_stiffness`` [N/m], shape of omega."""
        ...

    def light_damping(self) -> SleeperModel:
        """The sleeper in its light-damping limit."""
        ...

    def as_dict(self) -> dict[str, Any]:
        """Plain SI numbers with the model's name under ``"model"``."""
        ...


@dataclass(frozen=True)
class _Hysteretic:
    """A hysteretic spring ``k (1 + i eta)`` (model.md §1, §3)."""

    stiffness: float
    """Stiffness k [N/m]."""
    loss_factor: float = 0.0
    """Loss factor eta [-]."""

    def __post_init__(self) -> None:
        owner = type(self).__name__
        set_field(self, "stiffness", check_positive(owner, "stiffness", self.stiffness, "N/m"))
        set_field(self, "loss_factor", check_loss_factor(owner, "loss_factor", self.loss_factor))

    @property
    def complex_stiffness(self) -> complex:
        """k (1 + i eta) [N/m]."""
        return supports.complex_stiffness(self.stiffness, self.loss_factor)

    def dynamic_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``k (1 + i eta)`` [N/m] at every frequency, shape of ``omega``."""
        return viscoelastic.hysteretic(omega, self.stiffness, self.loss_factor)

    def as_dict(self) -> dict[str, Any]:
        return {"model": "hysteretic", "stiffness": self.stiffness, "loss_factor": self.loss_factor}


@dataclass(frozen=True)
class RailPad(_Hysteretic):
    """Rail pad (per rail seat), hysteretic: ``k_p (1 + i eta_p)``."""

    def light_damping(self) -> RailPad:
        """The same pad with zero loss factor."""
        return RailPad(self.stiffness, 0.0)


@dataclass(frozen=True)
class Ballast(_Hysteretic):
    """Ballast under one half sleeper, hysteretic: ``k_b (1 + i eta_b)``."""

    def light_damping(self) -> Ballast:
        """The same ballast with zero loss factor."""
        return Ballast(self.stiffness, 0.0)


@dataclass(frozen=True)
class Sleeper:
    """The half sleeper under one rail, a rigid mass."""

    mass: float
    """Half-sleeper mass M_t [kg]."""

    def __post_init__(self) -> None:
        set_field(self, "mass", check_positive("Sleeper", "mass", self.mass, "kg"))

    def seat_stiffness(
        self, omega: ArrayLike, ballast_stiffness: ArrayLike
    ) -> NDArray[np.complex128]:
        """``k_b - omega^2 M_t`` [N/m], shape of ``omega`` (model.md §3)."""
        return supports.rigid_seat_stiffness(omega, self.mass, ballast_stiffness)

    def light_damping(self) -> Sleeper:
        """A rigid mass has no damping: itself."""
        return self

    def as_dict(self) -> dict[str, Any]:
        return {"model": "rigid", "mass": self.mass}


PadT = TypeVar("PadT", bound=ResilientElement)
SleeperT = TypeVar("SleeperT", bound=SleeperModel)
BallastT = TypeVar("BallastT", bound=ResilientElement)


@dataclass(frozen=True)
class Support(Generic[PadT, SleeperT, BallastT]):
    """One discrete support: pad, sleeper and ballast in series (model.md §3).

    Generic in its parts' types: ``Support(RailPad(...), Sleeper(...), Ballast(...))`` is a
    ``Support[RailPad, Sleeper, Ballast]``, the reference study's kind.
    """

    pad: PadT
    sleeper: SleeperT
    ballast: BallastT

    def __post_init__(self) -> None:
        for name, kind in (
            ("pad", ResilientElement),
            ("sleeper", SleeperModel),
            ("ballast", ResilientElement),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(
                    f"Support.{name} must be a {kind.__name__} (e.g. "
                    f"{'Sleeper' if kind is SleeperModel else 'RailPad, Ballast'}), "
                    f"got {getattr(self, name)!r}"
                )

    def dynamic_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``k_t(omega)`` [N/m], shape of ``omega`` (model.md §3)."""
        return supports.series_stiffness(
            self.pad.dynamic_stiffness(omega), self.seat_stiffness(omega)
        )

    def seat_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Rail-seat dynamic stiffness of the sleeper on its ballast ``K_s`` [N/m]."""
        return self.sleeper.seat_stiffness(omega, self.ballast.dynamic_stiffness(omega))

    def sleeper_transfer(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Sleeper (rail-seat) displacement per rail displacement ``z_t / w`` [-], shape of
        ``omega``."""
        return supports.seat_transfer(self.pad.dynamic_stiffness(omega), self.seat_stiffness(omega))

    def undamped(self) -> Support[Any, Any, Any]:
        """The support in its light-damping limit: every part's storage stiffness."""
        return Support(
            self.pad.light_damping(), self.sleeper.light_damping(), self.ballast.light_damping()
        )

    def as_dict(self) -> dict[str, Any]:
        return {
            "pad": self.pad.as_dict(),
            "sleeper": self.sleeper.as_dict(),
            "ballast": self.ballast.as_dict(),
        }


@dataclass(frozen=True)
class DamperStage:
    """One stage of a chain absorber: a spring (towards the rail) and the mass behind it."""

    mass: float
    """Mass M_j [kg] (for a pair of bodies, one each side of the web, their total)."""
    stiffness: float
    """Stiffness k_j of the elastic element above the mass [N/m]."""
    loss_factor: float = 0.0
    """Loss factor eta_j of that element [-]."""

    def __post_init__(self) -> None:
        set_field(self, "mass", check_positive("DamperStage", "mass", self.mass, "kg"))
        set_field(
            self, "stiffness", check_positive("DamperStage", "stiffness", self.stiffness, "N/m")
        )
        object.__setattr__(
            self, "loss_factor", check_loss_factor("DamperStage", "loss_factor", self.loss_factor)
        )


@dataclass(frozen=True)
class Damper:
    """A rail damper: chain of stages ``rail -> k1 -> M1 -> k2 -> M2 -> ...`` (model.md §4).

    A multi-resonant damper (several independently tuned absorbers on one clamp) has further
    chains in ``parallel``, attached at the same point: the rail feels the sum of the chains'
    dynamic stiffnesses. Masses, transfer functions and natural frequencies run over the chains
    in order (``stages`` first).
    """

    stages: tuple[DamperStage, ...]
    """Stages, rail side first; at least one."""
    name: str = ""
    """Free label."""
    parallel: tuple[tuple[DamperStage, ...], ...] = ()
    """Further chains at the same attachment point, each rail side first (default none)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "stages", _chain("Damper.stages", self.stages))
        if not isinstance(self.parallel, (tuple, list)):
            raise ValueError(
                f"Damper.parallel must be a sequence of chains (each a sequence of "
                f"DamperStage objects), got {self.parallel!r}"
            )
        parallel = tuple(
            _chain(f"Damper.parallel[{j}]", chain) for j, chain in enumerate(self.parallel)
        )
        object.__setattr__(self, "parallel", parallel)

    @property
    def chains(self) -> tuple[tuple[DamperStage, ...], ...]:
        """Every chain, ``stages`` first."""
        return (self.stages, *self.parallel)

    @property
    def masses(self) -> list[float]:
        """Every mass [kg], chain by chain, rail side first."""
        return [s.mass for chain in self.chains for s in chain]

    @property
    def total_mass(self) -> float:
        """Sum of all masses [kg]."""
        return float(sum(self.masses))

    def _chain_data(self, damped: bool = True) -> list[tuple[list[float], list[complex]]]:
        return [
            (
                [s.mass for s in chain],
                [
                    supports.complex_stiffness(s.stiffness, s.loss_factor if damped else 0.0)
                    for s in chain
                ],
            )
            for chain in self.chains
        ]

    def dynamic_stiffness(self, omega: ArrayLike, damped: bool = True) -> NDArray[np.complex128]:
        """``k_d(omega)`` at the attachment [N/m], shape of ``omega``."""
        return dampers.parallel_stiffness(omega, self._chain_data(damped))

    def transfer_functions(self, omega: ArrayLike, damped: bool = True) -> NDArray[np.complex128]:
        """``H_j = z_j / w`` of every mass, shape ``(n_masses, *omega.shape)``, order of
        ``masses``."""
        rows = [dampers.absorber_transfer(omega, m, k) for m, k in self._chain_data(damped)]
        return rows[0] if len(rows) == 1 else np.concatenate(rows, axis=0)

    def natural_frequencies(self) -> NDArray[np.float64]:
        """Undamped resonances of the absorber on a blocked rail [Hz], ascending, one per
        mass (the chains of a blocked rail are independent)."""
        found = [
            dampers.natural_frequencies([s.mass for s in c], [s.stiffness for s in c])
            for c in self.chains
        ]
        return found[0] if len(found) == 1 else np.sort(np.concatenate(found))

    def antiresonance_frequencies(self) -> NDArray[np.float64]:
        """Undamped anti-resonances of the first mass (``H1 = 0``) [Hz]; they depend on the
        first chain only."""
        return dampers.antiresonance_frequencies(
            self.masses[: len(self.stages)], [s.stiffness for s in self.stages]
        )

    def undamped(self) -> Damper:
        """The same damper with every loss factor zero."""
        return Damper(
            tuple(DamperStage(s.mass, s.stiffness, 0.0) for s in self.stages),
            self.name,
            tuple(tuple(DamperStage(s.mass, s.stiffness, 0.0) for s in c) for c in self.parallel),
        )


def _chain(where: str, stages: Iterable[DamperStage]) -> tuple[DamperStage, ...]:
    """``stages`` as a non-empty tuple of :class:`DamperStage`, else ``ValueError``."""
    try:
        chain = tuple(stages)
    except TypeError:
        raise ValueError(
            f"{where} must be a sequence of DamperStage objects, got {stages!r}"
        ) from None
    if not chain:
        raise ValueError(f"{where} must hold at least one DamperStage, got none")
    for s in chain:
        if not isinstance(s, DamperStage):
            raise ValueError(f"{where} must hold DamperStage objects, got {s!r}")
    return chain


@dataclass(frozen=True)
class Track:
    """A periodically supported rail, optionally with rail dampers.

    Supports sit at ``x = k * sleeper_bay`` for every integer ``k``. The layout repeats every
    ``bays_per_period`` bays; ``damper_positions`` are the damper locations within one period,
    measured from a support [m] (``0 < a < period``, not on a support). With the default
    ``damper_positions=None`` and a damper given, one damper sits at the middle of every bay.
    """

    rail: Rail
    support: Support
    sleeper_bay: float
    """Support spacing L [m]."""
    damper: Damper | None = None
    """The damper design, or ``None`` for a track without dampers."""
    damper_positions: tuple[float, ...] | None = None
    """Damper positions within one period from its first support [m]; ``None``: mid-bay."""
    bays_per_period: int = 1
    """Number of sleeper bays in one period of the layout."""
    name: str = field(default="", compare=True)
    """Free label."""

    def __post_init__(self) -> None:
        set_field(
            self, "sleeper_bay", check_positive("Track", "sleeper_bay", self.sleeper_bay, "m")
        )
        if (
            isinstance(self.bays_per_period, bool)
            or not isinstance(self.bays_per_period, int)
            or self.bays_per_period < 1
        ):
            raise ValueError(
                f"Track.bays_per_period must be an integer >= 1, got {self.bays_per_period!r}"
            )
        if self.damper is None:
            if self.damper_positions:
                raise ValueError("Track.damper_positions given but Track.damper is None")
            object.__setattr__(self, "damper_positions", ())
            return
        if self.damper_positions is None:
            positions = tuple((k + 0.5) * self.sleeper_bay for k in range(self.bays_per_period))
        else:
            positions = tuple(
                sorted(
                    units.to_si(a, "m", "Track.damper_positions", "length")
                    for a in self.damper_positions
                )
            )
        period = self.period
        for a in positions:
            if not math.isfinite(a) or not 0 < a < period:
                raise ValueError(
                    f"Track.damper_positions: {a!r} m is outside the period "
                    f"(0, {period:g}) m measured from a support"
                )
            nearest = round(a / self.sleeper_bay) * self.sleeper_bay
            if abs(a - nearest) < MIN_SEPARATION:
                raise ValueError(
                    f"Track.damper_positions: {a!r} m is on a support "
                    f"(supports every {self.sleeper_bay:g} m)"
                )
        for a, b in itertools.pairwise(positions):
            if b - a < MIN_SEPARATION:
                raise ValueError(f"Track.damper_positions: two dampers at {a!r} m")
        object.__setattr__(self, "damper_positions", positions)

    @property
    def period(self) -> float:
        """Length of one period of the layout [m]."""
        return self.bays_per_period * self.sleeper_bay

    @property
    def has_dampers(self) -> bool:
        return self.damper is not None and bool(self.damper_positions)

    def without_dampers(self) -> Track:
        """The same track with the dampers removed."""
        return Track(self.rail, self.support, self.sleeper_bay, None, None, 1, self.name)

    def light_damping(self, rail_loss_factor: float | None = None) -> Track:
        """The track in its light-damping limit (model.md §9): every support part replaced by
        its storage stiffness (loss factors and dashpots zero), damper loss factors zero, the
        rail's loss factor kept, or replaced by ``rail_loss_factor``."""
        rail = self.rail
        if rail_loss_factor is not None:
            rail = dataclasses.replace(rail, loss_factor=rail_loss_factor)
        damper = self.damper.undamped() if self.damper is not None else None
        return Track(
            rail,
            self.support.undamped(),
            self.sleeper_bay,
            damper,
            self.damper_positions if damper else None,
            self.bays_per_period,
            self.name,
        )

    def cell_attachments(
        self, omega: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.complex128]]:
        """Attachments of one period ``[0, period)``, ordered along the rail.

        Returns
        -------
        positions : ndarray of float, shape (n_att,)
            From the period's first support [m]; supports at ``k L``, then dampers.
        stiffness : ndarray of complex, shape (n_freq, n_att)
            Dynamic stiffness of each attachment [N/m].
        """
        w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
        kt = self.support.dynamic_stiffness(w)
        pos = [k * self.sleeper_bay for k in range(self.bays_per_period)]
        cols = [kt] * self.bays_per_period
        if self.has_dampers:
            assert self.damper is not None
            assert self.damper_positions is not None
            kd = self.damper.dynamic_stiffness(w)
            pos += list(self.damper_positions)
            cols += [kd] * len(self.damper_positions)
        order = np.argsort(pos)
        return (np.asarray(pos, dtype=np.float64)[order], np.stack(cols, axis=-1)[:, order])

    def truncated_attachments(
        self, omega: ArrayLike, n_supports: int, force_position: float
    ) -> tuple[NDArray[np.float64], NDArray[np.complex128], NDArray[np.bool_]]:
        """Attachments of the truncated model: ``n_supports`` supports around the force and
        the dampers between the outermost ones (model.md §5).

        The supports are as central as whole bays allow: above a sleeper with odd N, or at
        mid-span with even N, the zone is symmetric about the force; otherwise (e.g. mid-span
        with odd N, as in the paper) one side has one bay more than the other.

        Returns
        -------
        positions : ndarray of float, shape (n,)
        stiffness : ndarray of complex, shape (n_freq, n)
        is_support : ndarray of bool, shape (n,)
        """
        w = np.atleast_1d(np.asarray(omega, dtype=np.float64))
        bay = self.sleeper_bay
        first = math.ceil(force_position / bay - n_supports / 2)
        support_pos = (first + np.arange(n_supports)) * bay
        pos = [support_pos]
        kinds = [np.ones(n_supports, dtype=bool)]
        if self.has_dampers and n_supports > 1:
            assert self.damper_positions is not None
            lo, hi = support_pos[0], support_pos[-1]
            periods = np.arange(math.floor(lo / self.period), math.ceil(hi / self.period) + 1)
            dampers = (
                periods[:, None] * self.period + np.asarray(self.damper_positions)[None, :]
            ).ravel()
            dampers = dampers[(dampers > lo) & (dampers < hi)]
            pos.append(dampers)
            kinds.append(np.zeros(dampers.size, dtype=bool))
        positions = np.concatenate(pos)
        is_support = np.concatenate(kinds)
        order = np.argsort(positions, kind="stable")
        positions, is_support = positions[order], is_support[order]
        stiffness = np.empty((w.size, positions.size), dtype=np.complex128)
        stiffness[:, is_support] = self.support.dynamic_stiffness(w)[:, None]
        if not is_support.all():
            assert self.damper is not None
            stiffness[:, ~is_support] = self.damper.dynamic_stiffness(w)[:, None]
        return positions, stiffness, is_support
