"""Quantities with units and the small checks every table of a study file needs (layer 3).

A numeric field is a plain SI number or a string with its unit (``"60 MN/m"``, ``"544 mm"``),
parsed by :func:`trackdecay.units.parse_text` (the one parser of quantities, shared with the
Python API) and checked for its range here (:class:`Kind`, :func:`parse_quantity`). Every
problem raises :class:`~trackdecay.errors.UserError` naming the field, the value and what is
accepted.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from trackdecay import units
from trackdecay.bands import NOMINAL
from trackdecay.errors import UserError
from trackdecay.model import MAX_LOSS_FACTOR
from trackdecay.study.settings import MAX_FREQUENCY
from trackdecay.units import valid_range

#: Longest string accepted as a quantity.
MAX_QUANTITY_TEXT = units.MAX_QUANTITY_TEXT


@dataclass(frozen=True)
class Kind:
    """What a numeric field accepts."""

    unit: str
    """SI unit the value is converted to (pint spelling); ``""`` for dimensionless."""
    what: str
    """Human name of the quantity, for messages."""
    example: str
    """An example value, for messages."""
    low: float = 0.0
    """Lower bound [unit]."""
    high: float = math.inf
    """Upper bound [unit]."""
    low_open: bool = True
    """``True``: the lower bound itself is excluded."""


# The valid ranges are those of the model's fields (trackdecay.units.PLAUSIBLE): a file is
# refused with its own key before any object is built.
STIFFNESS = Kind(
    "N/m",
    "stiffness",
    '"60 MN/m"',
    *valid_range("RailPad.stiffness", "Ballast.stiffness", "DamperStage.stiffness"),
    low_open=False,
)
MODULUS = Kind(
    "Pa",
    "modulus",
    '"210 GPa"',
    *valid_range("Rail.youngs_modulus", "Rail.shear_modulus"),
    low_open=False,
)
DENSITY = Kind("kg/m^3", "density", '"7850 kg/m^3"', *valid_range("Rail.density"), low_open=False)
AREA = Kind("m^2", "area", '"62.92 cm^2"', *valid_range("Rail.area"), low_open=False)
SECOND_MOMENT = Kind(
    "m^4", "second moment of area", '"1816 cm^4"', *valid_range("Rail.second_moment"), False
)
MASS = Kind("kg", "mass", '"131 kg"', *valid_range("Sleeper.mass", "DamperStage.mass"), False)
LENGTH = Kind("m", "length", '"544 mm"')
FREQUENCY = Kind("Hz", "frequency", '"100 Hz"', high=MAX_FREQUENCY)
LOSS = Kind("", "loss factor", "0.35", 0.0, MAX_LOSS_FACTOR, False)
SHEAR_COEFFICIENT = Kind(
    "", "shear coefficient", "0.4", valid_range("Rail.shear_coefficient")[0], 1.0, False
)


def shown(value: object) -> str:
    """A value as the file wrote it, for messages (strings quoted)."""
    return repr(value) if isinstance(value, str) else f"{value!r}"


def parse_quantity(value: object, where: str, kind: Kind) -> float:
    """A number or a string with units converted to ``kind.unit`` and range-checked.

    Raises
    ------
    UserError
        Naming ``where``, the value and what is accepted.
    """
    accepted = f"a {kind.what}" + (f" in {kind.unit}" if kind.unit else "")
    hint = f"give {accepted}, e.g. {kind.example}"
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise UserError(f"{where} = {shown(value)} is not a number; {hint}")
    if isinstance(value, str):
        try:  # the one parser of quantities (units.py); its messages are one line
            number = units.parse_text(value, kind.unit, where, kind.what, kind.example)
        except ValueError as exc:
            raise UserError(str(exc)) from None
    else:
        try:
            number = float(value)
        except OverflowError:
            raise UserError(f"{where} = {value!r} is too large; {hint}") from None
    if not math.isfinite(number):
        raise UserError(f"{where} = {shown(value)} is not finite; {hint}")
    below = number <= kind.low if kind.low_open else number < kind.low
    if below or number > kind.high:
        lo = "(" if kind.low_open else "["
        unit = f" {kind.unit}" if kind.unit else ""
        high = "inf" if math.isinf(kind.high) else f"{kind.high:g}"
        raise UserError(
            f"{where} = {shown(value)} is out of range; accepted: a {kind.what} in "
            f"{lo}{kind.low:g}, {high}{')' if math.isinf(kind.high) else ']'}{unit}"
        )
    return number


def nominal_band(
    value: object, where: str, low: float = NOMINAL[0], high: float = NOMINAL[-1]
) -> float:
    """A nominal one-third-octave band centre [Hz] of :data:`trackdecay.bands.NOMINAL` in
    ``[low, high]``: the first or last band of a range of bands.

    Parameters
    ----------
    value : object
        A frequency as the file gives it (:data:`FREQUENCY`: a number in Hz or a string with
        its unit); within 1e-9 relative of a nominal centre, it is that centre.
    where : str
        The key path the file wrote, for messages.
    low, high : float
        The nominal centres accepted [Hz] (default: all of them).

    Returns
    -------
    float
        The nominal centre [Hz].

    Raises
    ------
    UserError
        Naming ``where``, the value, and the centres accepted.
    """
    frequency = parse_quantity(value, where, FREQUENCY)
    nominal = min(NOMINAL, key=lambda n: abs(n - frequency))
    allowed = ", ".join(f"{n:g}" for n in NOMINAL if low <= n <= high)
    if abs(nominal - frequency) > 1e-9 * nominal:
        raise UserError(
            f"{where} = {shown(value)} is not a nominal one-third-octave band centre; "
            f"accepted: {allowed} Hz"
        )
    if not low <= nominal <= high:
        raise UserError(
            f"{where} = {shown(value)} is out of range; accepted: the nominal one-third-octave "
            f"band centres {allowed} Hz"
        )
    return float(nominal)


# --------------------------------------------------------------------------------------------
# Tables, keys, strings and integers


def check_keys(table: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    """Refuse a key of ``table`` not in ``allowed``, suggesting the closest one."""
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), list(allowed), n=1, cutoff=0.6)
            guess = f"did you mean {close[0]!r}? " if close else ""
            plain = isinstance(key, str) and re.fullmatch(r"[A-Za-z0-9_-]+", key)
            shown = str(key) if plain else repr(key)
            name = f"{where}.{shown}" if where else shown
            raise UserError(f"unknown key {name}; {guess}accepted: {', '.join(allowed)}")


def as_table(value: object, where: str, what: str) -> Mapping[str, Any]:
    """``value`` as a table with string keys; else an error saying it must be ``what``."""
    if not isinstance(value, Mapping):
        raise UserError(f"{where} = {shown(value)} must be {what}")
    for key in value:
        if not isinstance(key, str):
            raise UserError(f"{where} has a key {key!r} that is not a string")
    return value


def as_string(value: object, where: str, choices: Sequence[str] | None = None) -> str:
    """``value`` as a string, one of ``choices`` when given (with a "did you mean")."""
    if not isinstance(value, str):
        what = f"one of {', '.join(map(repr, choices))}" if choices else "a string"
        raise UserError(f"{where} = {shown(value)} must be {what}")
    if choices is not None and value not in choices:
        close = difflib.get_close_matches(value, list(choices), n=1, cutoff=0.6)
        guess = f"did you mean {close[0]!r}? " if close else ""
        raise UserError(
            f"{where} = {value!r} is not accepted; {guess}accepted: {', '.join(map(repr, choices))}"
        )
    return value


def as_integer(value: object, where: str, low: int, high: int) -> int:
    """``value`` as an integer in ``[low, high]`` (a float only when it is whole)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise UserError(f"{where} = {shown(value)} must be an integer in [{low}, {high}]")
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise UserError(f"{where} = {value!r} must be an integer in [{low}, {high}]")
    number = int(value)
    if not low <= number <= high:
        raise UserError(f"{where} = {value!r} is out of range; an integer in [{low}, {high}]")
    return number


def short(value: object, limit: int = 120) -> str:
    """``repr`` of a table entry, cut to ``limit`` characters for a one-line message."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
