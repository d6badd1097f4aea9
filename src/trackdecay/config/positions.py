"""A force or response position in a study file: a named position or a distance (layer 3).

``[study] positions``, ``[design] force_positions`` and ``[fit] position`` take the same
values, checked here with one message (and the command line's ``--position`` too, through
:func:`parse_position_text`):

* a name of :data:`trackdecay.positions.NAMED_POSITIONS` (``"midspan"``, ``"above_sleeper"``),
  spelt as there (a near miss, ``"mid-span"`` or ``"Midspan"``, gets a "did you mean");
* a distance from a support [m]: a plain number in m, or a string with its unit (``"136 mm"``,
  parsed by :func:`trackdecay.units.parse_text`), within
  :data:`trackdecay.positions.POSITION_LIMIT` of the origin (the engine's own limit). It is not
  checked against the bay: every track is periodic, and a distance beyond the bay is the same
  point as one inside it.

A bad value raises :class:`~trackdecay.errors.UserError` in one format: the key path as the file
wrote it, the value, the problem, and what is accepted (:data:`ACCEPTED`)::

    study.positions[1] = 'mid-span' is not a named position; did you mean 'midspan'? accepted:
    'midspan', 'above_sleeper' or a distance from a support in [-1e+06, 1e+06] m, such as 0.136
    or "136 mm"

Without a key path (``where=""``, the command line's parser names the option itself) the
message starts with the value.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, cast

from trackdecay import units
from trackdecay.config.quantities import shown
from trackdecay.errors import UserError
from trackdecay.positions import NAMED_POSITIONS, POSITION_LIMIT
from trackdecay.study.settings import coordinate_label

if TYPE_CHECKING:
    from trackdecay.response import Position

#: What a position of a study file may be, for messages.
ACCEPTED = (
    f"{', '.join(map(repr, NAMED_POSITIONS))} or a distance from a support in "
    f'[{-POSITION_LIMIT:g}, {POSITION_LIMIT:g}] m, such as 0.136 or "136 mm"'
)
_WHAT = "distance from a support"


def _refused(head: str, guess: str = "") -> UserError:
    """``head`` (``"<key> = <value> <problem>"``) followed by what is accepted."""
    return UserError(f"{head}; {guess}accepted: {ACCEPTED}")


def parse_position(value: object, where: str) -> Position:
    """A named position, or a distance from a support [m], from a study file.

    Parameters
    ----------
    value : object
        As the file gives it: a name, a number in m, or a string with a length unit.
    where : str
        The key path the file wrote (``"study.positions[0]"``), for messages; ``""``: none
        (the message starts with the value).

    Returns
    -------
    str or float
        The name, or the distance from a support [m] (finite, within ``POSITION_LIMIT``).

    Raises
    ------
    UserError
        In the format of the module docstring.
    """
    return _position(value, where, shown(value))


def parse_position_text(text: str, where: str = "") -> Position:
    """A position written as text, as on the command line (``--position 136mm``).

    The rule of :func:`parse_position`, but for a plain number written as text, which is
    taken in m (on a command line every value is text: there are no quotes to tell a number
    from a string, as a file has).

    Parameters
    ----------
    text : str
        A name, a plain number in m, or a distance with its unit (``"136 mm"``).
    where : str
        The option or key the text was given for, for messages; ``""``: none (argparse names
        the option itself).

    Returns
    -------
    str or float
        The name, or the distance from a support [m].

    Raises
    ------
    UserError
        In the format of the module docstring, showing ``text`` as written.
    """
    try:
        number = float(text)
    except ValueError:
        return _position(text, where, repr(text))
    return _position(number, where, repr(text))


def _position(value: object, where: str, written: str) -> Position:
    """:func:`parse_position` of ``value``, shown in messages as ``written``."""
    head = f"{where} = {written}" if where else written
    if isinstance(value, str) and value in NAMED_POSITIONS:
        return cast("Position", value)
    if isinstance(value, str) and not any(ch.isdigit() for ch in value):
        close = difflib.get_close_matches(value.lower(), NAMED_POSITIONS, n=1, cutoff=0.6)
        guess = f"did you mean {close[0]!r}? " if close else ""
        raise _refused(f"{head} is not a named position", guess)
    if isinstance(value, str):
        try:  # the one parser of quantities; its message is "<where> = <value> <problem>; <how
            # to write one>": the problem is kept, after this message's own head
            distance = units.parse_text(value, "m", where, _WHAT, '"136 mm"')
        except ValueError as exc:
            problem = str(exc).rpartition("; ")[0].removeprefix(f"{where} = {value!r}")
            raise _refused(head + problem) from None
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        try:
            distance = float(value)
        except OverflowError:  # an integer beyond any double: out of range below
            distance = math.inf
        if math.isnan(distance):
            raise _refused(f"{head} is not finite")
    else:
        raise _refused(f"{head} is neither a name nor a distance")
    if not abs(distance) <= POSITION_LIMIT:
        raise _refused(f"{head} is out of range")
    return distance + 0.0  # -0.0 is 0.0


def parse_positions(value: object, where: str, most: int | None = None) -> tuple[Position, ...]:
    """One position or a list of them (:func:`parse_position`), none given twice.

    Parameters
    ----------
    value : object
        One position, or a list of them.
    where : str
        The key path the file wrote (``"design.force_positions"``), for messages; an item of
        a list is named with its index.
    most : int, optional
        Most positions accepted (default: no limit).

    Returns
    -------
    tuple of str or float
        Names and distances from a support [m], in the file's order.

    Raises
    ------
    UserError
        For an empty or too long list, a bad item, or an item that repeats another (two
        distances that read alike to 6 significant digits, ``"136 mm"`` and ``0.136``).
    """
    items: Sequence[object] = value if isinstance(value, list) else [value]
    if not items:
        raise UserError(f"{where} is empty; accepted: a list of positions, each {ACCEPTED}")
    if most is not None and len(items) > most:
        raise UserError(f"{where} lists {len(items)} positions; accepted: at most {most}")
    listed = isinstance(value, list)
    out = tuple(
        parse_position(item, f"{where}[{j}]" if listed else where) for j, item in enumerate(items)
    )
    seen: dict[str, int] = {}
    for j, position in enumerate(out):
        label = coordinate_label(position)
        if label in seen:
            i = seen[label]
            raise UserError(
                f"{where}[{j}] = {shown(items[j])} repeats {where}[{i}] = {shown(items[i])}; "
                "accepted: each position once"
            )
        seen[label] = j
    return out
