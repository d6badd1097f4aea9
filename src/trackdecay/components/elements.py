"""Frequency-dependent resilient elements for pads and ballast (layer 2).

Each class is a :class:`~trackdecay.model.ResilientElement`: use it as ``Support.pad`` or
``Support.ballast`` beside the hysteretic :class:`~trackdecay.model.RailPad` and
:class:`~trackdecay.model.Ballast`. All are frozen and hashable (tables are tuples), have a
plain dict form (:meth:`as_dict`, rebuilt by
:func:`trackdecay.components.library.element_from_dict`)
and delegate the arithmetic to :mod:`trackdecay.viscoelastic`.

Light-damping limit (model.md §9, the main frequencies): the element whose dynamic stiffness
is the storage stiffness ``Re K(omega)``, frequency by frequency. For :class:`Viscous` that is
the spring ``k`` (dashpot removed), for :class:`StiffnessTable` the same table with zero loss
factors, for :class:`FractionalZener` its storage part (``storage_only=True``): the pad keeps
its stiffening with frequency and loses its damping. The nominal ``stiffness`` of each element
(labels, grid coordinates) is its low-frequency stiffness.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import units, viscoelastic
from trackdecay.components import tables
from trackdecay.model import MAX_LOSS_FACTOR, check_positive, set_field

#: Default WLF constants for ``T_ref`` about 50 K above the glass transition
#: (Williams, Landel, Ferry 1955: C1 = 8.86, C2 = 101.6 K).
WLF_C1 = 8.86
WLF_C2 = 101.6


@dataclass(frozen=True)
class Viscous:
    """Spring and dashpot in parallel: ``K = k + i omega c``."""

    stiffness: float
    """Stiffness k [N/m]."""
    damping: float = 0.0
    """Viscous damping coefficient c [N s/m], >= 0."""
    name: str = ""
    """Free label."""

    def __post_init__(self) -> None:
        set_field(self, "stiffness", check_positive("Viscous", "stiffness", self.stiffness, "N/m"))
        c = units.to_si(self.damping, "N*s/m", "Viscous.damping", "damping coefficient")
        if not math.isfinite(c) or c < 0:
            raise ValueError(f"Viscous.damping must be a finite number >= 0, got {self.damping!r}")
        set_field(self, "damping", c)

    def dynamic_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``k + i omega c`` [N/m], shape of ``omega``."""
        return viscoelastic.viscous(omega, self.stiffness, self.damping)

    def loss_factor(self, frequency: ArrayLike) -> NDArray[np.float64]:
        """``omega c / k`` [-] at ``frequency`` [Hz], its shape."""
        w = 2 * np.pi * np.asarray(frequency, dtype=np.float64)
        return np.asarray(w * self.damping / self.stiffness, dtype=np.float64)

    def light_damping(self) -> Viscous:
        """The spring alone (``c = 0``)."""
        return dataclasses.replace(self, damping=0.0)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "model": "viscous",
            "stiffness": self.stiffness,
            "damping": self.damping,
        }
        if self.name:
            out["name"] = self.name
        return out


@dataclass(frozen=True)
class FractionalZener:
    """Fractional Zener element ``K = k0 (1 + a (i w tau)^alpha) / (1 + (i w tau)^alpha)``.

    Static stiffness ``k0`` (``omega -> 0``), ``a k0`` at high frequency, a loss peak near
    ``omega tau = a^(-1/(2 alpha))`` (:mod:`trackdecay.viscoelastic`). With ``temperature``
    given, ``tau`` is shifted by the WLF factor from ``reference_temperature``: a colder pad
    is stiffer and its loss peak moves down in frequency.
    """

    static_stiffness: float
    """k0 [N/m]."""
    stiffness_ratio: float
    """a >= 1: high- over low-frequency stiffness [-]."""
    relaxation_time: float
    """tau [s] at the reference temperature."""
    order: float
    """alpha in (0, 1] [-] (1: the classical Zener solid)."""
    temperature: float | None = None
    """Pad temperature [degC]; ``None``: no shift (``tau`` as given)."""
    reference_temperature: float | None = None
    """Temperature at which ``tau`` holds [degC]; required with ``temperature``."""
    wlf_c1: float = WLF_C1
    """WLF constant C1 [-]."""
    wlf_c2: float = WLF_C2
    """WLF constant C2 [K]."""
    storage_only: bool = False
    """``True``: only ``Re K`` (the light-damping limit)."""
    name: str = ""
    """Free label."""

    def __post_init__(self) -> None:
        own = "FractionalZener"
        set_field(
            self,
            "static_stiffness",
            check_positive(own, "static_stiffness", self.static_stiffness, "N/m"),
        )
        set_field(
            self, "stiffness_ratio", check_positive(own, "stiffness_ratio", self.stiffness_ratio)
        )
        if self.stiffness_ratio < 1:
            raise ValueError(
                f"{own}.stiffness_ratio must be >= 1 (stiffer at high frequency), "
                f"got {self.stiffness_ratio!r}"
            )
        set_field(
            self,
            "relaxation_time",
            check_positive(own, "relaxation_time", self.relaxation_time, "s"),
        )
        set_field(self, "order", check_positive(own, "order", self.order))
        if self.order > 1:
            raise ValueError(f"{own}.order must be in (0, 1], got {self.order!r}")
        set_field(self, "wlf_c1", check_positive(own, "wlf_c1", self.wlf_c1))
        set_field(self, "wlf_c2", check_positive(own, "wlf_c2", self.wlf_c2))
        if (self.temperature is None) != (self.reference_temperature is None):
            raise ValueError(
                f"{own}.temperature and .reference_temperature must be given together, got "
                f"{self.temperature!r} and {self.reference_temperature!r}"
            )
        if self.temperature is not None:
            for f in ("temperature", "reference_temperature"):
                value = getattr(self, f)
                try:
                    number = float(value)
                except (TypeError, ValueError):
                    raise ValueError(f"{own}.{f} must be a number in degC, got {value!r}") from None
                if not math.isfinite(number) or number < -273.15:
                    raise ValueError(f"{own}.{f} must be a temperature in degC, got {value!r}")
                set_field(self, f, number)
            assert self.reference_temperature is not None
            if self.wlf_c2 + self.temperature - self.reference_temperature <= 0:
                raise ValueError(
                    f"{own}.temperature = {self.temperature:g} degC is too far below the "
                    f"reference {self.reference_temperature:g} degC for WLF: C2 + T - T_ref must "
                    f"be > 0 (C2 = {self.wlf_c2:g} K)"
                )
        set_field(self, "storage_only", bool(self.storage_only))

    @property
    def stiffness(self) -> float:
        """Nominal stiffness: the static stiffness k0 [N/m]."""
        return self.static_stiffness

    @property
    def high_frequency_stiffness(self) -> float:
        """``a k0`` [N/m], the limit ``omega -> inf``."""
        return self.stiffness_ratio * self.static_stiffness

    @property
    def shift_factor(self) -> float:
        """WLF factor ``a_T`` [-]; 1 without a temperature."""
        if self.temperature is None or self.reference_temperature is None:
            return 1.0
        return viscoelastic.wlf_shift(
            self.temperature, self.reference_temperature, self.wlf_c1, self.wlf_c2
        )

    @property
    def effective_relaxation_time(self) -> float:
        """``a_T tau`` [s] at the element's temperature."""
        return self.shift_factor * self.relaxation_time

    def dynamic_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``K(omega)`` [N/m] (its real part with ``storage_only``), shape of ``omega``."""
        k = viscoelastic.fractional_zener(
            omega,
            self.static_stiffness,
            self.stiffness_ratio,
            self.effective_relaxation_time,
            self.order,
        )
        return np.asarray(k.real, dtype=np.complex128) if self.storage_only else k

    def loss_peak_frequency(self) -> float:
        """Frequency of the largest loss factor [Hz] at the element's temperature."""
        w = viscoelastic.zener_loss_peak(
            self.stiffness_ratio, self.effective_relaxation_time, self.order
        )
        return w / (2 * math.pi)

    def light_damping(self) -> FractionalZener:
        """The storage part only (``storage_only=True``)."""
        return dataclasses.replace(self, storage_only=True)

    def as_dict(self) -> dict[str, Any]:
        out = {"model": "zener", **dataclasses.asdict(self)}
        return {k: v for k, v in out.items() if v is not None and v != ""}


def _floats(owner: str, name: str, values: object) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in np.atleast_1d(np.asarray(values, dtype=np.float64)))
    except (TypeError, ValueError):
        raise ValueError(f"{owner}.{name} must be a sequence of numbers, got {values!r}") from None
    return out


@dataclass(frozen=True)
class StiffnessTable:
    """A measured (or computed) stiffness table: ``k(f) (1 + i eta(f))``.

    Storage stiffness and loss factor are interpolated linearly in ``log(f)``; outside the
    table a ``ValueError`` names the frequency unless ``extrapolate`` holds the end values.
    A one-row table is a constant hysteretic element.
    """

    frequency: tuple[float, ...]
    """Frequencies [Hz], strictly ascending, > 0."""
    storage_stiffness: tuple[float, ...]
    """Storage stiffness k [N/m] at each frequency, > 0."""
    loss_factor: tuple[float, ...] | float = 0.0
    """Loss factor eta [-] at each frequency (or one value for all)."""
    extrapolate: bool = False
    """``True``: hold the end values outside the table; ``False``: raise."""
    name: str = ""
    """Free label (e.g. the pad product and the test)."""

    def __post_init__(self) -> None:
        own = "StiffnessTable"
        f = _floats(own, "frequency", self.frequency)
        tables.check_frequencies(np.asarray(f), f"{own}.frequency")
        k = _floats(own, "storage_stiffness", self.storage_stiffness)
        eta = _floats(own, "loss_factor", self.loss_factor)
        if len(eta) == 1 and len(f) > 1:
            eta = eta * len(f)
        if not len(k) == len(eta) == len(f):
            raise ValueError(
                f"{own}: frequency, storage_stiffness and loss_factor must have the same "
                f"length, got {len(f)}, {len(k)} and {len(eta)}"
            )
        for value in k:
            if not math.isfinite(value) or value <= 0:
                raise ValueError(f"{own}.storage_stiffness must be finite and > 0, got {value!r}")
        units.plausibility(f"{own}.storage_stiffness", min(k), stacklevel=3)
        units.plausibility(f"{own}.storage_stiffness", max(k), stacklevel=3)
        for value in eta:
            if not math.isfinite(value) or not 0 <= value <= MAX_LOSS_FACTOR:
                raise ValueError(
                    f"{own}.loss_factor must be in [0, {MAX_LOSS_FACTOR}], got {value!r}"
                )
        set_field(self, "frequency", f)
        set_field(self, "storage_stiffness", k)
        set_field(self, "loss_factor", eta)
        set_field(self, "extrapolate", bool(self.extrapolate))

    @classmethod
    def from_csv(
        cls, path: str | os.PathLike[str], extrapolate: bool = False, name: str = ""
    ) -> StiffnessTable:
        """Read a ``frequency_hz,stiffness_n_per_m,loss_factor`` table (:mod:`.tables`)."""
        f, k, eta = tables.read_stiffness_table(path)
        return cls(tuple(f), tuple(k), tuple(eta), extrapolate, name or os.fspath(path))

    @classmethod
    def from_element(
        cls, element: Any, frequency: Sequence[float], extrapolate: bool = False, name: str = ""
    ) -> StiffnessTable:
        """Tabulate an element at ``frequency`` [Hz]: ``k = Re K``, ``eta = Im K / Re K``."""
        f = np.asarray(frequency, dtype=np.float64)
        k = element.dynamic_stiffness(2 * np.pi * f)
        return cls(tuple(f), tuple(k.real), tuple(k.imag / k.real), extrapolate, name)

    @property
    def stiffness(self) -> float:
        """Nominal stiffness: the storage stiffness at the lowest tabulated frequency [N/m]."""
        return self.storage_stiffness[0]

    def dynamic_stiffness(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """``k(f) (1 + i eta(f))`` [N/m], shape of ``omega``; ``ValueError`` outside the table
        unless ``extrapolate``."""
        try:
            return viscoelastic.tabulated(
                omega, self.frequency, self.storage_stiffness, self.loss_factor, self.extrapolate
            )
        except ValueError as exc:
            label = f" {self.name!r}" if self.name else ""
            raise ValueError(f"StiffnessTable{label}: {exc}") from None

    def light_damping(self) -> StiffnessTable:
        """The same storage stiffness with zero loss factors."""
        return dataclasses.replace(self, loss_factor=(0.0,) * len(self.frequency))

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "model": "table",
            "frequency": list(self.frequency),
            "storage_stiffness": list(self.storage_stiffness),
            "loss_factor": list(self.loss_factor),  # type: ignore[arg-type]
            "extrapolate": self.extrapolate,
        }
        if self.name:
            out["name"] = self.name
        return out
