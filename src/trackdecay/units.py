"""Quantities with units and unit-slip warnings for the Python API (layer 2).

Every numeric parameter of the track objects is SI. A constructor also accepts

* a string with units, ``"150 MN/m"``, ``"544 mm"``, ``"1816 cm^4"``, parsed with pint;
* a pint ``Quantity`` (from any registry), converted with its own registry.

A plain number is taken in SI, as always; a number in quotes (``"150"``) is refused, because
which unit was meant is unknown. :func:`to_si` holds the parsing core (the rules of the study
files, :mod:`trackdecay.config`, raising ``ValueError`` instead of ``UserError``).

:data:`PLAUSIBLE` is the one table of values that are valid but look like a unit slip
(a pad of 150 N/m meant as 150 MN/m, a bay of 600 m meant as 600 mm); a value outside its
range gives a :class:`PlausibilityWarning` naming the field, the value, the range and the
reason. The objects are still built: a warning, not an error, because a deliberate study
(a continuous-support limit with a 1 cm bay, a very stiff pad) may need such values. Silence
it for a block with ``warnings.simplefilter("ignore", PlausibilityWarning)``.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from functools import cache
from typing import Any

#: Longest string accepted as a quantity.
MAX_QUANTITY_TEXT = 80

_EXPONENT = re.compile(r"(\*\*|\^)\s*\(?\s*([-+]?[0-9.]*)")
#: A number followed by a unit, ``"20 degC"``.
_NUMBER_UNIT = re.compile(
    r"\s*([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)\s*([^\s0-9].*)"
)


class PlausibilityWarning(UserWarning):
    """A value is valid but outside the range real tracks have: probably a unit slip."""


@dataclass(frozen=True)
class Plausible:
    """The range of values real track components have, and why."""

    low: float
    """Smallest plausible value [SI unit]."""
    high: float
    """Largest plausible value [SI unit]."""
    unit: str
    """SI unit of the field (pint spelling)."""
    reason: str
    """What a value outside the range probably is."""


#: Plausible ranges per field, ``"Owner.field"``. Outside them a PlausibilityWarning is given.
PLAUSIBLE: dict[str, Plausible] = {
    "Rail.youngs_modulus": Plausible(1e10, 1e12, "Pa", "rail steel has E = 200-215 GPa"),
    "Rail.shear_modulus": Plausible(1e10, 5e11, "Pa", "rail steel has G = 77-82 GPa"),
    "Rail.density": Plausible(1e3, 3e4, "kg/m^3", "rail steel has 7850 kg/m^3"),
    "Rail.area": Plausible(1e-3, 2e-2, "m^2", "rails have 40-100 cm^2 (cm^2 given as m^2?)"),
    "Rail.second_moment": Plausible(
        1e-6, 1e-3, "m^4", "rails have 1000-5000 cm^4 = 1e-5-5e-5 m^4 (cm^4 or mm^4 as m^4?)"
    ),
    "Rail.mass_per_length": Plausible(10.0, 200.0, "kg/m", "rails have 40-80 kg/m"),
    "Rail.lateral_second_moment": Plausible(
        1e-7, 1e-3, "m^4", "rails have 300-1000 cm^4 laterally (cm^4 or mm^4 as m^4?)"
    ),
    "RailPad.stiffness": Plausible(
        1e6, 1e10, "N/m", "rail pads have 20-2000 MN/m (MN/m given as N/m?)"
    ),
    "Viscous.stiffness": Plausible(
        1e6, 1e10, "N/m", "pads and ballast have 10-2000 MN/m (MN/m given as N/m?)"
    ),
    "FractionalZener.static_stiffness": Plausible(
        1e6, 1e10, "N/m", "pads and ballast have 10-2000 MN/m (MN/m given as N/m?)"
    ),
    "StiffnessTable.storage_stiffness": Plausible(
        1e6, 1e10, "N/m", "pads and ballast have 10-2000 MN/m (MN/m given as N/m?)"
    ),
    "Ballast.stiffness": Plausible(
        1e6, 1e10, "N/m", "ballast under a half sleeper has 10-500 MN/m (MN/m given as N/m?)"
    ),
    "Sleeper.mass": Plausible(
        5.0, 1000.0, "kg", "a half sleeper has 30-250 kg (a whole slab or grams?)"
    ),
    "Track.sleeper_bay": Plausible(0.1, 2.0, "m", "sleeper bays are 0.5-0.75 m (mm given as m?)"),
    "DamperStage.mass": Plausible(0.01, 200.0, "kg", "rail damper masses are 0.5-30 kg"),
    "DamperStage.stiffness": Plausible(
        1e3, 1e10, "N/m", "rail damper springs have 1-500 MN/m (MN/m given as N/m?)"
    ),
}


def plausibility(key: str, value: float, stacklevel: int = 3) -> None:
    """Warn with :class:`PlausibilityWarning` if ``value`` is outside ``PLAUSIBLE[key]``.

    ``stacklevel`` as for ``warnings.warn`` but counted from the caller of this function:
    1 points at the caller's line, 2 at its caller's, and so on.
    """
    rule = PLAUSIBLE.get(key)
    if rule is None or rule.low <= value <= rule.high:
        return
    warnings.warn(
        f"{key} = {value:g} {rule.unit} is outside the plausible range "
        f"[{rule.low:g}, {rule.high:g}] {rule.unit}: {rule.reason}",
        PlausibilityWarning,
        stacklevel=stacklevel + 1,
    )


@cache
def registry() -> Any:
    """The package's pint unit registry (created on first use)."""
    import pint

    return pint.UnitRegistry()


def _is_quantity(value: object) -> bool:
    return all(hasattr(value, name) for name in ("magnitude", "units", "dimensionality", "to"))


def to_si(value: object, unit: str, where: str, what: str = "", example: str = "") -> float:
    """``value`` in the SI ``unit``: a number (taken as SI), a string with units or a pint
    quantity.

    The one parser of quantities: the Python API calls it, and the study files
    (:func:`trackdecay.config.parse_quantity`) call it and re-raise its ``ValueError`` as
    a :class:`~trackdecay.errors.UserError` with the same one-line message.

    Parameters
    ----------
    value : float, int, str or pint.Quantity
    unit : str
        Target unit in pint spelling (``"N/m"``, ``"m^4"``, ``"degC"``); ``""`` for
        dimensionless (a number, or a percentage ``"25 %"``).
    where : str
        Name of the parameter for messages, e.g. ``"RailPad.stiffness"``.
    what, example : str
        Human name of the quantity and an example value, for messages.

    Returns
    -------
    float
        Not range-checked (a plain number may even be ``nan``): the caller checks the range.

    Raises
    ------
    ValueError
        One line naming ``where``, the value and what is accepted.
    """
    what = what or "quantity"
    accepted = f"a {what}" + (f" in {unit}" if unit else "")
    hint = f"give {accepted}" + (f", e.g. {example}" if example else "")
    if isinstance(value, bool):
        raise ValueError(f"{where} must be a number, got {value!r}; {hint}")
    if isinstance(value, str):
        return parse_text(value, unit, where, what, example)
    if _is_quantity(value):
        return _convert(value, unit, where, repr(value), what, hint)
    try:
        return float(value)  # type: ignore[arg-type]
    except OverflowError:
        raise ValueError(f"{where} = {value!r} is too large; {hint}") from None
    except (TypeError, ValueError):
        raise ValueError(f"{where} must be a number, got {value!r}; {hint}") from None


def parse_text(text: str, unit: str, where: str, what: str = "", example: str = "") -> float:
    """A string with units (``"150 MN/m"``) in ``unit``; a dimensionless one may be a plain
    number or a percentage. See :func:`to_si` for the arguments; raises ``ValueError``."""
    what = what or "quantity"
    accepted = f"a {what}" + (f" in {unit}" if unit else "")
    hint = f"give {accepted}" + (f", e.g. {example}" if example else "")
    stripped = text.strip()
    if not stripped or len(stripped) > MAX_QUANTITY_TEXT:
        raise ValueError(f"{where} = {text!r} is not a quantity; {hint}")
    if not unit:  # dimensionless: a plain number, or a percentage
        try:
            if stripped.endswith("%"):
                return float(stripped[:-1]) / 100.0
            return float(stripped)
        except ValueError:
            raise ValueError(f"{where} = {text!r} is not a number; {hint}") from None
    if "," in stripped:
        raise ValueError(f"{where} = {text!r}: use a decimal point, not a comma; {hint}")
    for match in _EXPONENT.finditer(stripped):
        before = stripped[: match.start()].rstrip()
        after = stripped[match.end() :].lstrip()
        try:
            small = abs(float(match.group(2))) <= 12
        except ValueError:
            small = False
        chained = after.startswith(("**", "^"))
        if not small or chained or not before or not (before[-1].isalpha() or before[-1] == ")"):
            raise ValueError(
                f"{where} = {text!r}: only units may carry a (small) exponent, as in "
                f"'kg/m^3'; {hint}"
            )
    try:
        float(stripped)
    except ValueError:
        pass
    else:  # a number in quotes: which unit was meant is unknown (mm? MN/m?)
        raise ValueError(
            f"{where} = {text!r} has no unit; a {what} given as a string needs a unit (a "
            f"plain number without quotes is taken in {unit}); {hint}"
        )
    try:
        quantity = _quantity(stripped)
    except Exception:  # pint raises many kinds of errors on bad text
        raise ValueError(f"{where} = {text!r} is not a quantity with known units; {hint}") from None
    return _convert(quantity, unit, where, repr(text), what, hint)


def _decimal_scaled(quantity: Any, unit: str) -> float | None:
    """``quantity`` in ``unit`` rounded once, when the units differ by a whole factor (a
    decimal prefix: ``"100 us"`` is 1e-4 s, not 100 x 1e-6 = 9.999999999999999e-05);
    ``None`` otherwise (offset units such as degC, other factors: pint's conversion)."""
    ureg = quantity._REGISTRY
    target = unit or "dimensionless"
    if "[temperature]" in str(quantity.dimensionality):
        return None
    magnitude = float(quantity.magnitude)
    factor = float(ureg.Quantity(1.0, quantity.units).to(target).magnitude)
    for scale, divide in ((factor, False), (1.0 / factor if factor else 0.0, True)):
        whole = round(scale)
        if 1 <= whole < 2**53 and abs(scale - whole) <= 1e-9 * whole:
            return magnitude / whole if divide else magnitude * whole
    return None


def _quantity(text: str) -> Any:
    """pint's quantity of ``text``; "number unit" is parsed as such first, so that offset
    units (``"20 degC"``, which pint's expression parser refuses) work too."""
    ureg = registry()
    match = _NUMBER_UNIT.fullmatch(text)
    if match:
        try:
            return ureg.Quantity(float(match.group(1)), match.group(2).strip())
        except Exception:  # not a plain unit (e.g. "2 * 3 m"): the expression parser below
            pass
    return ureg.Quantity(text)


def _convert(quantity: Any, unit: str, where: str, shown: str, what: str, hint: str) -> float:
    accepted = f"a {what}" + (f" in {unit}" if unit else "")
    try:
        root = str(quantity._REGISTRY.get_root_units(quantity.units)[1])
    except Exception:
        root = ""
    if "radian" in root:
        # pint takes the radian as dimensionless: "6283 rad/s" would become 6283 Hz
        if unit == "Hz":
            raise ValueError(
                f"{where} = {shown} is an angular frequency; give a frequency in Hz, not an "
                f"angular frequency (rad/s, rpm, deg/s; f = omega / 2 pi); {hint}"
            )
        raise ValueError(
            f"{where} = {shown} has an angle unit (rad, deg, rpm), which {accepted} does not "
            f"take; {hint}"
        )
    try:
        converted = quantity.to(unit) if unit else quantity.to("dimensionless")
        number = _decimal_scaled(quantity, unit) or float(converted.magnitude)
    except Exception:
        raise ValueError(
            f"{where} = {shown} has dimension {quantity.dimensionality}, but {accepted} is "
            f"needed; {hint}"
        ) from None
    if not math.isfinite(number):
        raise ValueError(f"{where} = {shown} is not finite; {hint}")
    return number
