"""Quantities with units and unit-slip warnings for the Python API (layer 2).

Every numeric parameter of the track objects is SI. A constructor also accepts

* a string with units, ``"150 MN/m"``, ``"544 mm"``, ``"1816 cm^4"``, parsed with pint;
* a pint ``Quantity`` (from any registry), converted with its own registry.

A plain number is taken in SI, as always; a number in quotes (``"150"``) is refused, because
which unit was meant is unknown. :func:`to_si` holds the parsing core (the rules of the study
files, :mod:`trackdecay.config`, raising ``ValueError`` instead of ``UserError``).

:data:`PLAUSIBLE` is the one table of the ranges every numeric field obeys, each with two
bounds and their reasons:

* the **valid** range (``valid_low`` .. ``valid_high``): outside it the object is refused with
  a ``ValueError`` naming the field, the value, the range and why (no rail has a Young's
  modulus of 1e-300 Pa or a density of 1e308 kg/m^3; such values would only give NaN);
* the **plausible** range (``low`` .. ``high``), inside the valid one: outside it the value
  is valid but looks like a unit slip (a pad of 150 N/m meant as 150 MN/m), and a
  :class:`PlausibilityWarning` names the field, the value, the range and the reason. The
  object is still built: a deliberate study (a continuous-support limit with a 1 cm bay, a
  very stiff pad) may need such values. Silence it for a block with
  ``warnings.simplefilter("ignore", PlausibilityWarning)``.

:func:`check_range` applies both; the study files (:mod:`trackdecay.config`) refuse values
outside the valid ranges before any object is built.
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
    """The ranges of one field: valid (else an error) and plausible (else a warning)."""

    low: float
    """Smallest plausible value [SI unit]."""
    high: float
    """Largest plausible value [SI unit]."""
    unit: str
    """SI unit of the field (pint spelling)."""
    reason: str
    """What a value outside the plausible range probably is."""
    valid_low: float
    """Smallest valid value [SI unit]; below it the object is refused."""
    valid_high: float
    """Largest valid value [SI unit]; above it the object is refused."""
    valid_reason: str
    """Why values beyond the valid range mean nothing."""


# The valid ranges, by kind of quantity: wide (every real or deliberately idealised track
# lies far inside), but bounded, so that no product in the equations over- or underflows.
_STIFFNESS = (1.0, 1e13, "from a free rail (1 N/m) to a rigid seat (1000 x the stiffest pads)")
_MODULUS = (1e8, 1e13, "from polymers (0.1 GPa) to beyond diamond (1200 GPa)")
_SHEAR = (4e7, 5e12, "from polymers (0.04 GPa) to beyond diamond (500 GPa)")
_RIGID_MODULUS = (1e6, 1e21, "from rubber to the rigid limit (1e8 x the stiffness of concrete)")
_DENSITY = (100.0, 1e5, "no solid is lighter than foams (100 kg/m^3) or denser than 1e5 kg/m^3")
_AREA = (1e-5, 1.0, "sections between 0.1 cm^2 and 1 m^2")
_SECOND_MOMENT = (1e-10, 0.1, "sections between 0.01 cm^4 and 0.1 m^4")
_LENGTH = (1e-3, 10.0, "lengths between 1 mm and 10 m")
_SHEAR_COEFFICIENT = (1e-3, 10.0, "shear coefficients are 0.3-0.9 (and at most 1)")
_CONSTANT = (1e-3, 1e4, "a material constant between 1e-3 and 1e4")

#: Valid and plausible ranges per field, ``"Owner.field"`` (see the module docstring).
PLAUSIBLE: dict[str, Plausible] = {
    "Rail.youngs_modulus": Plausible(1e10, 1e12, "Pa", "rail steel has E = 200-215 GPa", *_MODULUS),
    "Rail.shear_modulus": Plausible(1e10, 5e11, "Pa", "rail steel has G = 77-82 GPa", *_SHEAR),
    "Rail.density": Plausible(1e3, 3e4, "kg/m^3", "rail steel has 7850 kg/m^3", *_DENSITY),
    "Rail.area": Plausible(
        1e-3, 2e-2, "m^2", "rails have 40-100 cm^2 (cm^2 given as m^2?)", *_AREA
    ),
    "Rail.second_moment": Plausible(
        1e-6,
        1e-3,
        "m^4",
        "rails have 1000-5000 cm^4 = 1e-5-5e-5 m^4 (cm^4 or mm^4 as m^4?)",
        *_SECOND_MOMENT,
    ),
    "Rail.shear_coefficient": Plausible(
        0.1, 10.0, "", "rail sections have 0.3-0.5", *_SHEAR_COEFFICIENT
    ),
    "Rail.mass_per_length": Plausible(
        10.0, 200.0, "kg/m", "rails have 40-80 kg/m", 1.0, 1e4, "between 1 and 1e4 kg/m"
    ),
    "Rail.lateral_second_moment": Plausible(
        1e-7,
        1e-3,
        "m^4",
        "rails have 300-1000 cm^4 laterally (cm^4 or mm^4 as m^4?)",
        *_SECOND_MOMENT,
    ),
    "RailPad.stiffness": Plausible(
        1e6, 1e10, "N/m", "rail pads have 20-2000 MN/m (MN/m given as N/m?)", *_STIFFNESS
    ),
    "Viscous.stiffness": Plausible(
        1e6, 1e10, "N/m", "pads and ballast have 10-2000 MN/m (MN/m given as N/m?)", *_STIFFNESS
    ),
    "FractionalZener.static_stiffness": Plausible(
        1e6, 1e10, "N/m", "pads and ballast have 10-2000 MN/m (MN/m given as N/m?)", *_STIFFNESS
    ),
    "FractionalZener.stiffness_ratio": Plausible(
        1e-3, 100.0, "", "pads stiffen 1.5-10 times", 1e-3, 1e4, "at most 1e4 (and >= 1)"
    ),
    "FractionalZener.relaxation_time": Plausible(
        1e-9,
        10.0,
        "s",
        "loss peaks lie between 0.02 Hz and 200 MHz",
        1e-15,
        1e6,
        "between 1e-15 s and 1e6 s",
    ),
    "FractionalZener.wlf_c1": Plausible(1.0, 100.0, "", "WLF C1 is about 8.86", *_CONSTANT),
    "FractionalZener.wlf_c2": Plausible(10.0, 1000.0, "K", "WLF C2 is about 101.6 K", *_CONSTANT),
    "StiffnessTable.storage_stiffness": Plausible(
        1e6, 1e10, "N/m", "pads and ballast have 10-2000 MN/m (MN/m given as N/m?)", *_STIFFNESS
    ),
    "Ballast.stiffness": Plausible(
        1e6,
        1e10,
        "N/m",
        "ballast under a half sleeper has 10-500 MN/m (MN/m given as N/m?)",
        *_STIFFNESS,
    ),
    "Sleeper.mass": Plausible(
        5.0,
        1000.0,
        "kg",
        "a half sleeper has 30-250 kg (a whole slab or grams?)",
        1e-2,
        1e6,
        "between 10 g and 1000 t",
    ),
    "SleeperSegment.length": Plausible(
        0.01, 2.0, "m", "a half sleeper is 1-1.5 m long (mm given as m?)", *_LENGTH
    ),
    "SleeperSegment.youngs_modulus": Plausible(
        1e9,
        1e21,
        "Pa",
        "concrete has 30-45 GPa, wood 10-15 GPa (MPa given as Pa?)",
        *_RIGID_MODULUS,
    ),
    "SleeperSegment.shear_modulus": Plausible(
        4e8,
        1e21,
        "Pa",
        "concrete has 12-19 GPa, wood 0.5-1 GPa (MPa given as Pa?)",
        *_RIGID_MODULUS,
    ),
    "SleeperSegment.second_moment": Plausible(
        1e-7, 1e-2, "m^4", "sleepers have 1e-5-1e-3 m^4 (cm^4 as m^4?)", *_SECOND_MOMENT
    ),
    "SleeperSegment.area": Plausible(
        1e-3, 0.5, "m^2", "sleepers have 0.02-0.1 m^2 (cm^2 as m^2?)", *_AREA
    ),
    "SleeperSegment.density": Plausible(
        300.0, 1e4, "kg/m^3", "concrete has 2400-2600 kg/m^3, wood 600-1000", *_DENSITY
    ),
    "SleeperSegment.shear_coefficient": Plausible(
        0.1, 10.0, "", "sections have 0.4-0.9", *_SHEAR_COEFFICIENT
    ),
    "BeamSleeper.rail_seat": Plausible(
        0.1, 2.0, "m", "rail seats are about 0.75 m from the centre (mm given as m?)", *_LENGTH
    ),
    "Track.sleeper_bay": Plausible(
        0.1, 2.0, "m", "sleeper bays are 0.5-0.75 m (mm given as m?)", *_LENGTH
    ),
    "DamperStage.mass": Plausible(
        0.01,
        200.0,
        "kg",
        "rail damper masses are 0.5-30 kg",
        1e-4,
        1e4,
        "between 0.1 g and 10 t",
    ),
    "DamperStage.stiffness": Plausible(
        1e3, 1e10, "N/m", "rail damper springs have 1-500 MN/m (MN/m given as N/m?)", *_STIFFNESS
    ),
}


def check_range(key: str, value: float, stacklevel: int = 3) -> None:
    """Refuse ``value`` outside the valid range of ``PLAUSIBLE[key]``; warn outside its
    plausible range.

    Parameters
    ----------
    key : str
        ``"Owner.field"``; a key without a rule is not checked.
    value : float
        In the rule's SI unit.
    stacklevel : int
        As for ``warnings.warn`` but counted from the caller of this function: 1 points at
        the caller's line, 2 at its caller's, and so on.

    Raises
    ------
    ValueError
        Outside the valid range, naming the field, the value, the range and why.
    """
    rule = PLAUSIBLE.get(key)
    if rule is None:
        return
    unit = f" {rule.unit}" if rule.unit else ""
    if not rule.valid_low <= value <= rule.valid_high:
        raise ValueError(
            f"{key} = {value:g}{unit} is out of range; accepted: "
            f"[{rule.valid_low:g}, {rule.valid_high:g}]{unit} ({rule.valid_reason})"
        )
    if rule.low <= value <= rule.high:
        return
    warnings.warn(
        f"{key} = {value:g}{unit} is outside the plausible range "
        f"[{rule.low:g}, {rule.high:g}]{unit}: {rule.reason}",
        PlausibilityWarning,
        stacklevel=stacklevel + 1,
    )


def plausibility(key: str, value: float, stacklevel: int = 3) -> None:
    """:func:`check_range` (the earlier name; it also refuses values outside the valid range)."""
    check_range(key, value, stacklevel + 1)


def valid_range(*keys: str) -> tuple[float, float]:
    """The valid range ``(low, high)`` covering the rules of ``keys`` [their SI unit]."""
    rules = [PLAUSIBLE[k] for k in keys]
    return min(r.valid_low for r in rules), max(r.valid_high for r in rules)


@cache
def registry() -> Any:
    """The package's pint unit registry (created on first use: it takes about half a second,
    so the common units of :data:`DECIMAL_UNITS` are converted without it)."""
    import pint

    return pint.UnitRegistry()


_PREFIX = {"G": 9, "M": 6, "k": 3, "": 0, "c": -2, "m": -3, "u": -6}


def _decimal_units() -> dict[tuple[str, str], int]:
    """``(SI unit, unit as written) -> n``: the unit is ``10^n`` SI units (see
    :data:`DECIMAL_UNITS`)."""
    p = _PREFIX
    table: dict[tuple[str, str], int] = {}
    for force in ("G", "M", "k", ""):
        for length in ("", "c", "m"):
            table["N/m", f"{force}N/{length}m"] = p[force] - p[length]
            table["Pa", f"{force}N/{length}m^2"] = p[force] - 2 * p[length]
        table["Pa", f"{force}Pa"] = p[force]
        table["N", f"{force}N"] = p[force]
        table["N*s/m", f"{force}N*s/m"] = p[force]
    for length in ("k", "", "c", "m", "u"):
        table["m", f"{length}m"] = p[length]
        table["m^2", f"{length}m^2"] = 2 * p[length]
        table["m^4", f"{length}m^4"] = 4 * p[length]
    table.update({("kg", "kg"): 0, ("kg", "g"): -3, ("kg/m", "kg/m"): 0})
    table.update({("kg/m^3", "kg/m^3"): 0, ("kg/m^3", "g/cm^3"): 3})
    table.update({("Hz", "Hz"): 0, ("Hz", "kHz"): 3})
    table.update({("s", "s"): 0, ("s", "ms"): -3, ("s", "us"): -6})
    # beyond 2^53 the factor is no whole float: pint's conversion, not a decimal scaling
    return {k: n for k, n in table.items() if 10 ** abs(n) < 2**53}


#: Units converted without pint: ``(SI unit, unit as written) -> n``, the unit being
#: ``10^n`` SI units (``("N/m", "MN/m") -> 6``). The value is the one pint's conversion
#: gives (the magnitude multiplied or divided once by the whole factor ``10^|n|``, as in
#: :func:`_decimal_scaled`); any other unit goes through pint.
DECIMAL_UNITS = _decimal_units()
_OPERATOR_SPACES = re.compile(r"\s*(\*\*|[/*^])\s*")


def _decimal_unit(number: str, unit_text: str, unit: str) -> float | None:
    """``number unit_text`` in ``unit`` when the unit is one of :data:`DECIMAL_UNITS`, else
    ``None`` (pint decides)."""
    written = _OPERATOR_SPACES.sub(lambda m: "^" if m.group(1) == "**" else m.group(1), unit_text)
    power = DECIMAL_UNITS.get((unit, written))
    if power is None:
        return None
    magnitude = float(number)
    return magnitude / 10 ** (-power) if power < 0 else magnitude * 10**power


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
    plain = _NUMBER_UNIT.fullmatch(stripped)
    number = _decimal_unit(plain.group(1), plain.group(2).strip(), unit) if plain else None
    if number is not None:
        if not math.isfinite(number):
            raise ValueError(f"{where} = {text!r} is not finite; {hint}")
        return number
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
