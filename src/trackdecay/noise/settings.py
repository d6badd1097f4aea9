"""What a pass-by change depends on besides the treatment: the vehicle, the track class, the
roughness and the model choices, :class:`PassBySettings`, and their CNOSSOS-EU table columns
(layer 2; the tables are in :mod:`trackdecay.noise.cnossos_tables`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from trackdecay.noise import cnossos_tables as tables
from trackdecay.noise import rolling
from trackdecay.noise.defaults import (
    DEFAULT_AXLES_PER_METRE,
    DEFAULT_RAIL_ROUGHNESS,
    DEFAULT_SPEED,
    DEFAULT_TRACK_CLASS,
    DEFAULT_WHEEL_DIAMETER,
    DEFAULT_WHEEL_LOAD,
    DEFAULT_WHEEL_ROUGHNESS,
)

if TYPE_CHECKING:
    from trackdecay.noise.components import RollingNoise

#: Highest accepted speed [m/s] (540 km/h).
MAX_SPEED = 150.0
#: Accepted tolerance when matching a wheel diameter [m] or load [N] to a table column.
_DIAMETER_TOLERANCE = 0.5e-3
_LOAD_TOLERANCE = 1.0

AWeightedOver = Literal["all", "treated"]
A_WEIGHTED_OVER: tuple[AWeightedOver, ...] = ("all", "treated")

#: Spelling aliases of the track classes (``"MH"`` for ``"M/H"``).
_TRACK_ALIASES = {code.replace("/", ""): code for code in tables.TRACK_TRANSFER.codes}


@dataclass(frozen=True)
class RoughnessSpectrum:
    """A roughness spectrum over wavelength, as EN 15610 presents a measured one.

    Attributes
    ----------
    wavelength : ndarray of float, shape (n,)
        One-third-octave band-centre wavelengths [m], > 0, distinct.
    level : ndarray of float, shape (n,)
        Roughness level [dB re 1 um].
    label : str
        What it is (a file name, "combined, measured", ...).
    """

    wavelength: NDArray[np.float64]
    level: NDArray[np.float64]
    label: str = "measured"

    def __post_init__(self) -> None:
        lam = np.asarray(self.wavelength, dtype=np.float64)
        lv = np.asarray(self.level, dtype=np.float64)
        if lam.ndim != 1 or lam.shape != lv.shape or lam.size < 2:
            raise ValueError(
                "RoughnessSpectrum.wavelength and level must be 1-D of the same length >= 2, "
                f"got {lam.shape} and {lv.shape}"
            )
        if np.any(~np.isfinite(lam)) or np.any(lam <= 0) or np.unique(lam).size != lam.size:
            raise ValueError("RoughnessSpectrum.wavelength must be finite, > 0 m and distinct")
        if np.any(~np.isfinite(lv)):
            raise ValueError("RoughnessSpectrum.level must be finite [dB re 1 um]")
        object.__setattr__(self, "wavelength", lam)
        object.__setattr__(self, "level", lv)


Roughness = str | RoughnessSpectrum


def track_class_code(track_class: str) -> str:
    """The Table G-3 column code of ``track_class`` (``"M/H"``, also ``"MH"``)."""
    code = _TRACK_ALIASES.get(track_class, track_class)
    tables.TRACK_TRANSFER.column(code)  # ValueError naming the accepted codes
    return code


def diameter_code(wheel_diameter: float) -> str:
    """The Table G-3 vehicle transfer column of a wheel of ``wheel_diameter`` [m]."""
    for code in tables.VEHICLE_TRANSFER.codes:
        if abs(wheel_diameter - float(code) / 1000) <= _DIAMETER_TOLERANCE:
            return code
    accepted = ", ".join(f"{float(c) / 1000:g} m" for c in tables.VEHICLE_TRANSFER.codes)
    raise ValueError(
        f"wheel_diameter = {wheel_diameter!r} m has no vehicle transfer function in "
        f"{tables.VEHICLE_TRANSFER.name}; accepted: {accepted}"
    )


def contact_filter_code(wheel_diameter: float, wheel_load: float) -> str:
    """The Table G-2 column of a wheel: its size class (< 0.5 m, 0.5-0.8 m, > 0.8 m) and load.

    Raises
    ------
    ValueError
        If the table has no column for the load in that size class.
    """
    loads: tuple[int, ...]
    if wheel_diameter < 0.5:
        diameter, loads = 360, (50,)
    elif wheel_diameter <= 0.8:
        diameter, loads = 680, (50,)
    else:
        diameter, loads = 920, (25, 50, 100)
    for kn in loads:
        if abs(wheel_load - kn * 1e3) <= _LOAD_TOLERANCE:
            return f"{kn}kN/{diameter}mm"
    raise ValueError(
        f"wheel_load = {wheel_load!r} N has no contact filter for a {wheel_diameter:g} m wheel "
        f"in {tables.CONTACT_FILTER.name}; accepted: {', '.join(f'{k * 1e3:g}' for k in loads)} N"
    )


def table_roughness(
    value: Roughness, table: tables.SpectrumTable, what: str
) -> tuple[NDArray[np.float64], NDArray[np.float64], str]:
    """(wavelength [m], level [dB re 1 um], label) of a class code of ``table`` or a spectrum;
    the arrays have shape (n,)."""
    if isinstance(value, RoughnessSpectrum):
        return value.wavelength, value.level, value.label
    if not isinstance(value, str):
        raise ValueError(f"{what} must be a class code or a RoughnessSpectrum, got {value!r}")
    try:
        level = table.column(value)
    except ValueError as exc:
        raise ValueError(f"{what}: {exc}") from None
    wavelength = np.asarray(table.axis_values, dtype=np.float64) / 1000.0
    return wavelength, level, f"{value} ({table.descriptions[value]})"


@dataclass(frozen=True)
class PassBySettings:
    """Everything of a pass-by change that does not depend on the treatment: the vehicle,
    the track class, the roughness and the model choices (the keywords of
    :func:`pass_by_change`; see there for the accepted values).

    Validated on construction (``ValueError`` naming the field, the value and what is
    accepted); ``track_class`` is stored as its Table G-3 code.
    """

    speed: float = DEFAULT_SPEED
    """Train speed [m/s], in (0, 150]."""
    track_class: str = DEFAULT_TRACK_CLASS
    """Table G-3 track class (``"M/M"``, ...)."""
    wheel_diameter: float = DEFAULT_WHEEL_DIAMETER
    """Wheel diameter [m]: 0.68, 0.84, 0.92 or 1.2."""
    roughness: RoughnessSpectrum | None = None
    """Measured combined roughness (replaces the two classes), or ``None``."""
    rail_roughness: Roughness = DEFAULT_RAIL_ROUGHNESS
    """Table G-1 rail class (``"E"``, ``"M"``) or a measured rail spectrum."""
    wheel_roughness: Roughness = DEFAULT_WHEEL_ROUGHNESS
    """Table G-1 wheel brake type (``"c"``, ``"k"``, ``"n"``) or a measured spectrum."""
    wheel_load: float = DEFAULT_WHEEL_LOAD
    """Wheel load [N] (selects the Table G-2 contact filter)."""
    rail_share: float | tuple[float, ...] = 1.0
    """The rail's fraction of the track term's sound power, in (0, 1]: one number, or one per
    treated band (any array-like; stored as a float or a tuple)."""
    axles_per_metre: float = DEFAULT_AXLES_PER_METRE
    """Axles per metre of train [1/m], in (0, 10]."""
    superstructure: bool = False
    """Add the freight-wagon superstructure term."""
    interpolation: rolling.Interpolation = "energy"
    """Wavelength-to-frequency reading of the spectra."""
    a_weighted_over: AWeightedOver = "all"
    """A-weighted sums over all 24 bands or over the treated bands only."""

    def __post_init__(self) -> None:
        speed = self.speed
        if not (math.isfinite(speed) and 0 < speed <= MAX_SPEED):
            raise ValueError(
                f"speed = {speed!r} m/s is out of range; accepted: (0, {MAX_SPEED:g}] m/s"
            )
        apm = self.axles_per_metre
        if not (math.isfinite(apm) and 0 < apm <= 10):
            raise ValueError(f"axles_per_metre = {apm!r} is out of range; accepted: (0, 10] per m")
        if self.interpolation not in rolling.INTERPOLATIONS:
            raise ValueError(
                f"interpolation must be 'energy' or 'level', got {self.interpolation!r}"
            )
        if self.a_weighted_over not in A_WEIGHTED_OVER:
            raise ValueError(
                f"a_weighted_over must be 'all' or 'treated', got {self.a_weighted_over!r}"
            )
        share = np.asarray(self.rail_share, dtype=np.float64)
        if share.ndim > 1:
            raise ValueError(
                f"rail_share must be a number or 1-D per band, got shape {share.shape}"
            )
        if (
            share.size == 0
            or np.any(~np.isfinite(share))
            or np.any(share <= 0)
            or np.any(share > 1)
        ):
            raise ValueError(f"rail_share must be in (0, 1] in every band, got {self.rail_share!r}")
        shares = float(share) if share.ndim == 0 else tuple(float(s) for s in share)
        object.__setattr__(self, "rail_share", shares)
        object.__setattr__(self, "track_class", track_class_code(self.track_class))
        diameter_code(self.wheel_diameter)
        contact_filter_code(self.wheel_diameter, self.wheel_load)
        if self.roughness is not None:
            if not isinstance(self.roughness, RoughnessSpectrum):
                raise ValueError(f"roughness must be a RoughnessSpectrum, got {self.roughness!r}")
        else:
            table_roughness(self.rail_roughness, tables.RAIL_ROUGHNESS, "rail_roughness")
            table_roughness(self.wheel_roughness, tables.WHEEL_ROUGHNESS, "wheel_roughness")

    def keywords(self) -> dict[str, Any]:
        """The fields as keyword arguments of :func:`pass_by_change`."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def rolling_noise(self) -> RollingNoise:
        """The component levels without treatment (:func:`rolling_noise`)."""
        from trackdecay.noise.components import rolling_noise  # it imports this module

        return rolling_noise(self)
