"""Track parameters named by their study-file path, read and replaced on the frozen tree.

A free parameter is named as in the ``[track]`` table of a study file: ``pad.stiffness``,
``pad.loss_factor``, ``ballast.stiffness``, ``ballast.loss_factor``, ``sleeper.mass``,
``rail.loss_factor``, ``damper.stage1.mass`` (stages counted from 1, the name the study's grid
axes use; ``damper.stages[0].mass`` with the 0-based list index is accepted too), ``bay``.

The name is resolved *generically* on the tree of frozen dataclasses below a
:class:`~trackdecay.model.Track`: each part is an attribute (``pad``, ``sleeper`` and
``ballast`` are shorthands of ``support.pad`` ... and ``bay`` of ``sleeper_bay``, as in the
study file), ``stageN`` or ``stages[i]`` an item of a tuple of dataclasses, and the last part a
real-number field. A new value is put in with :func:`dataclasses.replace` from the leaf up to
the track, so every component class (its ``__post_init__`` checks included) becomes fittable
without changes here: a pad class with fields ``k0``, ``tau``, ``alpha`` gives ``pad.k0``, ...

One rule is specific to the track: when ``bay`` changes, the damper positions keep their
fraction of the period (a damper at mid-bay stays at mid-bay).

Units come from the leaf's name (``stiffness`` N/m, ``mass`` kg, ``loss_factor`` -, ...; the
config's quantity kinds); a field of unknown name takes plain SI numbers.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from trackdecay.model import Track

#: Study-file shorthands of paths below the track (study-file name -> attribute path).
ALIASES: dict[str, tuple[str, ...]] = {
    "pad": ("support", "pad"),
    "sleeper": ("support", "sleeper"),
    "ballast": ("support", "ballast"),
    "bay": ("sleeper_bay",),
}
_REVERSE = {path: name for name, path in ALIASES.items()}

_STAGE = re.compile(r"stage([1-9][0-9]*)")
_INDEXED = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\[([0-9]+)\]")

Step = str | int
"""One step down the tree: an attribute name, or an index into a tuple."""


def _steps(name: str) -> tuple[Step, ...]:
    """Attribute/index steps of a study-file name (not yet checked against a track)."""
    if not isinstance(name, str) or not name.strip():
        raise ValueError(f"a parameter name must be a non-empty string, got {name!r}")
    parts = name.strip().split(".")
    out: list[Step] = []
    for j, part in enumerate(parts):
        if j == 0 and part in ALIASES:
            out += ALIASES[part]
            continue
        stage = _STAGE.fullmatch(part)
        indexed = _INDEXED.fullmatch(part)
        if stage:
            out += ["stages", int(stage.group(1)) - 1]
        elif indexed:
            out += [indexed.group(1), int(indexed.group(2))]
        elif re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", part):
            out.append(part)
        else:
            raise ValueError(f"parameter {name!r}: {part!r} is not a field name")
    return tuple(out)


def _name(steps: tuple[Step, ...]) -> str:
    """The canonical study-file name of a path of steps."""
    parts: list[str] = []
    rest = steps
    for path, alias in _REVERSE.items():
        if steps[: len(path)] == path:
            parts.append(alias)
            rest = steps[len(path) :]
            break
    i = 0
    while i < len(rest):
        step = rest[i]
        if step == "stages" and i + 1 < len(rest) and isinstance(rest[i + 1], int):
            parts.append(f"stage{int(rest[i + 1]) + 1}")
            i += 2
            continue
        if i + 1 < len(rest) and isinstance(rest[i + 1], int):
            parts.append(f"{step}[{rest[i + 1]}]")
            i += 2
            continue
        parts.append(str(step))
        i += 1
    return ".".join(parts)


def _is_number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _leaves(obj: Any, steps: tuple[Step, ...] = ()) -> Iterator[tuple[Step, ...]]:
    """Paths of every real-valued field (floats; integers such as counts are not free)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            yield from _leaves(getattr(obj, f.name), (*steps, f.name))
    elif isinstance(obj, tuple) and obj and all(dataclasses.is_dataclass(o) for o in obj):
        for i, item in enumerate(obj):
            yield from _leaves(item, (*steps, i))
    elif isinstance(obj, float):
        yield steps


def fittable(track: Track) -> list[str]:
    """Names of every parameter of ``track`` that can be fitted, in tree order."""
    return [_name(s) for s in _leaves(track) if s != ("damper_positions",)]


@dataclass(frozen=True)
class ParameterPath:
    """A parameter of a track named by its study-file path."""

    name: str
    """Canonical study-file name, e.g. ``"pad.stiffness"``, ``"damper.stage1.mass"``."""
    steps: tuple[Step, ...]
    """Attribute names and tuple indices from the track down to the field."""

    @property
    def leaf(self) -> str:
        """Name of the field itself (``"stiffness"``)."""
        return str(self.steps[-1])


def resolve(name: str, track: Track) -> ParameterPath:
    """The path of ``name`` on ``track``, checked to end at a real-number field.

    Raises
    ------
    ValueError
        Naming the parameter and, for a near miss, the closest fittable name.
    """
    steps = _steps(name)
    obj: Any = track
    for j, step in enumerate(steps):
        if isinstance(step, int):
            if not isinstance(obj, tuple) or not 0 <= step < len(obj):
                size = len(obj) if isinstance(obj, tuple) else 0
                raise ValueError(
                    f"parameter {name!r}: item {step + 1} does not exist (the track has {size})"
                )
            obj = obj[step]
            continue
        if not dataclasses.is_dataclass(obj) or step not in {
            f.name for f in dataclasses.fields(obj)
        }:
            raise ValueError(_unknown(name, track, steps[:j]))
        obj = getattr(obj, step)
    if not _is_number(obj) or not isinstance(obj, float):
        raise ValueError(_unknown(name, track, steps))
    return ParameterPath(_name(steps), steps)


def _unknown(name: str, track: Track, reached: tuple[Step, ...]) -> str:
    names = fittable(track)
    close = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
    guess = f"did you mean {close[0]!r}? " if close else ""
    if reached[:1] == ("damper",) and track.damper is None:
        return f"parameter {name!r}: the track has no damper; {guess}fittable: {', '.join(names)}"
    return f"unknown parameter {name!r}; {guess}fittable: {', '.join(names)}"


def has(track: Track, path: ParameterPath) -> bool:
    """Whether ``track`` has the parameter (a track without damper has no damper stages)."""
    try:
        resolve(path.name, track)
    except ValueError:
        return False
    return True


def value_of(track: Track, path: ParameterPath) -> float:
    """The parameter's value on ``track`` [its SI unit]."""
    obj: Any = track
    for step in path.steps:
        obj = obj[step] if isinstance(step, int) else getattr(obj, step)
    return float(obj)


def _replaced(obj: Any, steps: tuple[Step, ...], value: float) -> Any:
    head, rest = steps[0], steps[1:]
    if isinstance(head, int):
        items = list(obj)
        items[head] = _replaced(items[head], rest, value) if rest else value
        return tuple(items)
    new = _replaced(getattr(obj, head), rest, value) if rest else value
    return dataclasses.replace(obj, **{head: new})


def with_values(track: Track, values: dict[ParameterPath, float]) -> Track:
    """A copy of ``track`` with the given parameters replaced (SI values).

    Raises
    ------
    ValueError
        From the component's own checks when a value is not allowed.
    """
    out = track
    for path, value in values.items():
        number = float(value)
        if not math.isfinite(number):
            raise ValueError(f"{path.name} must be finite, got {value!r}")
        if path.steps == ("sleeper_bay",) and out.damper_positions:
            scale = number / out.sleeper_bay  # dampers keep their fraction of the period
            positions = tuple(a * scale for a in out.damper_positions)
            out = dataclasses.replace(out, sleeper_bay=number, damper_positions=positions)
            continue
        out = _replaced(out, path.steps, number)
    return out


@dataclass(frozen=True)
class Unit:
    """What a parameter's value is measured in."""

    symbol: str
    """SI unit (pint spelling), ``""`` for dimensionless or unknown."""
    kind: Any
    """The :class:`trackdecay.config.Kind` used to read bounds given as strings."""


def unit_of(path: ParameterPath) -> Unit:
    """Unit of a parameter from its field name (``stiffness`` N/m, ``mass`` kg, ...)."""
    from trackdecay import config

    # every component field the study files know (pad.static_stiffness, ...), and the bay
    kinds = {**config.FIELD_KINDS, "sleeper_bay": config.LENGTH}
    kind = kinds.get(path.leaf)
    if kind is None:  # a field this module does not know: plain SI numbers, any sign
        kind = config.Kind("", path.leaf, "1.0", -math.inf)
    return Unit(kind.unit, kind)
