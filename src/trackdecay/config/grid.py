"""Grid axes: track parameters given as lists, and the scenarios they span (layer 3).

Any parameter of ``[track]`` given as a list is an :class:`Axis` of the scenario grid, named
by its path in the track table (``ballast``, ``pad.stiffness``, ``damper.stage1.mass``);
lists that are values by nature (``damper.positions``, ``damper.stages``) are axes when
given as a list of lists. :func:`build_grid` resolves every combination to a
:class:`Scenario`; :func:`dataset_dims` names the study Dataset's dims after the reference
study's where it can.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path, PurePath
from typing import Any

from trackdecay.config.components import BALLAST_PRESETS, PAD_PRESETS, describe, value_lists
from trackdecay.config.quantities import short
from trackdecay.config.tracks import NO_DAMPER, build_track, resolve_track
from trackdecay.errors import UserError
from trackdecay.model import Track
from trackdecay.study.grid import PAPER_DIMS

#: Largest number of scenarios a grid may have.
MAX_SCENARIOS = 4096


@dataclass(frozen=True)
class Axis:
    """One axis of the scenario grid: a track parameter given as a list."""

    name: str
    """Dimension name: the parameter's path in ``[track]`` (``"pad"``, ``"pad.stiffness"``)."""
    path: tuple[str | int, ...]
    """Keys from the track table down to the parameter."""
    values: tuple[Any, ...] = field(compare=False)
    """The entries of the list as written (preset names, numbers, strings, tables)."""
    labels: tuple[Any, ...]
    """Coordinate of each entry: a name (str) or an SI number (float)."""


def _path_name(path: Sequence[str | int]) -> str:
    parts: list[str] = []
    for p in path:
        if isinstance(p, int):
            parts.append(f"stage{p + 1}")
        elif p != "stages":
            parts.append(p)
    return ".".join(parts)


#: Keys whose lists are values wherever they appear (damper stages and positions); the
#: components add their own (:func:`trackdecay.config.components.value_lists`).
VALUE_LISTS = ("stages", "positions")


def _natural(table: Mapping[str, Any]) -> tuple[str, ...]:
    """Keys of ``table`` whose lists are values by nature, not grid axes."""
    return (*VALUE_LISTS, *value_lists(table))


def _find_axes(table: Mapping[str, Any], path: tuple[str | int, ...] = ()) -> list[Axis]:
    axes: list[Axis] = []
    natural = _natural(table)
    for key, value in table.items():
        here = (*path, key)
        where = "track." + ".".join(str(p) for p in here)
        if key == "stages" and isinstance(value, list):
            if value and all(isinstance(v, list) for v in value):
                axes.append(_axis(here, value, where, natural=True))
                continue
            for j, stage in enumerate(value):
                if isinstance(stage, Mapping):
                    axes += _find_axes(stage, (*here, j))
            continue
        if key in natural:  # a value; a list of such values is an axis
            if isinstance(value, list) and value and all(isinstance(v, list) for v in value):
                axes.append(_axis(here, value, where, natural=True))
            continue
        if key == "parallel":  # chains of a multi-resonant damper: values, never an axis
            continue
        if isinstance(value, list):
            axes.append(_axis(here, value, where))
        elif isinstance(value, Mapping):
            axes += _find_axes(value, here)
    return axes


def _contains_list(value: object, natural: bool = False) -> bool:
    if isinstance(value, list):
        return not natural or any(_contains_list(v) for v in value)
    if isinstance(value, Mapping):
        keys = _natural(value)
        return any(
            _contains_list(v, k in keys)
            if k != "parallel"
            else isinstance(v, list) and any(_contains_list(c, True) for c in v)
            for k, v in value.items()
        )
    return False


def _table_label(value: Mapping[str, Any]) -> object:
    """The coordinate a table names itself by: its label, name or preset, the stem of its
    file, or its law."""
    for key in ("label", "name", "preset"):
        if key in value:
            return value[key]
    for key in ("table", "receptance"):
        if isinstance(value.get(key), str):
            return PurePath(value[key]).stem
    return value.get("model")


def _axis(
    path: tuple[str | int, ...], values: list[Any], where: str, natural: bool = False
) -> Axis:
    """The axis of the list ``values`` at ``path``; ``natural``: each value is itself a list
    (damper positions, a table's column)."""
    if not values:
        raise UserError(f"{where} = [] is an empty grid axis; give at least one value")
    if len(values) > MAX_SCENARIOS:
        raise UserError(f"{where} has {len(values)} values; at most {MAX_SCENARIOS}")
    for v in values:
        if _contains_list(v, natural) or (natural and not isinstance(v, list)):
            raise UserError(
                f"{where} mixes lists and values or nests grid axes; give one flat list of "
                "values per parameter"
            )
    name = _path_name(path)
    labels: list[Any] = []
    for j, v in enumerate(values):
        if v is False:
            labels.append(NO_DAMPER)
        elif isinstance(v, Mapping):
            label = _table_label(v)
            labels.append(str(label) if isinstance(label, str) else f"{name} {j + 1}")
        elif isinstance(v, (int, float, str)) and not isinstance(v, bool):
            labels.append(v)
        else:
            labels.append(f"{name} {j + 1}")
    # quantities are replaced by their SI values once resolved, repeats are found on the
    # resolved values and derived labels made distinct there (see _parse)
    quantities = all(_is_quantity(lab) for lab in labels)
    coords: list[Any] = labels if quantities else [str(lab) for lab in labels]
    return Axis(name, path, tuple(values), tuple(coords))


def _explicit_label(value: object) -> bool:
    """Whether a grid entry names itself (a string or number, or a table with label/name)."""
    if isinstance(value, Mapping):
        return isinstance(value.get("label", value.get("name")), str)
    return True


def _difference_text(value: Any) -> str:
    """A short label of a resolved grid entry's given fields (e.g. its damper positions)."""
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int, float)):
        return f"{value:g}"
    if isinstance(value, str):
        return value
    if isinstance(value, list):
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            return " ".join(f"{v:g} m" for v in value) if value else "[]"
        return f"{len(value)} items"
    return "table"


def _distinct_labels(axis: Axis, entries: Sequence[Any], where: str) -> tuple[Any, ...]:
    """The axis labels, those derived (not given) made distinct by what their entries set."""
    labels = list(axis.labels)
    explicit = [_explicit_label(v) for v in axis.values]
    repeated = {label for label in labels if labels.count(label) > 1}
    for j, label in enumerate(labels):
        if explicit[j] or label not in repeated:
            continue
        given = axis.values[j]
        resolved = entries[j]
        parts = []
        if isinstance(given, Mapping) and isinstance(resolved, Mapping):
            for key in given:
                if key in ("preset", "label", "name", "model") or key not in resolved:
                    continue
                shown = "stages" if key == "stages" else key
                parts.append(f"{shown}={_difference_text(resolved[key])}")
        labels[j] = f"{label} ({', '.join(parts)})" if parts else f"{label} {j + 1}"
    for j, label in enumerate(labels):  # still the same (e.g. two given alike): number them
        if not explicit[j] and labels.count(label) > 1:
            labels[j] = f"{label} #{j + 1}"
    if len({repr(lab) for lab in labels}) != len(labels):
        twice = next(lab for lab in labels if labels.count(lab) > 1)
        raise UserError(
            f"{where} gives two values the same label {twice!r}; give each grid value a "
            "distinct label"
        )
    return tuple(labels)


def _is_quantity(value: object) -> bool:
    """A number, or a string that spells one (has a digit): not a preset name."""
    if isinstance(value, bool):
        return False
    if isinstance(value, (int, float)):
        return True
    return isinstance(value, str) and any(c.isdigit() for c in value)


def substitute(table: Any, path: Sequence[str | int], value: Any) -> Any:
    """A copy of ``table`` with the entry at ``path`` replaced by ``value``."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(table, list):
        copy_list = list(table)
        copy_list[int(head)] = substitute(copy_list[int(head)], rest, value)
        return copy_list
    copy = dict(table)
    copy[head] = substitute(copy[head], rest, value)
    return copy


def _without_label(value: Any) -> Any:
    """A grid entry without its ``label`` (a table's coordinate on its axis)."""
    if isinstance(value, Mapping) and "label" in value:
        label = value["label"]
        if not isinstance(label, str):
            raise UserError(f"a grid entry's label = {label!r} must be a string")
        return {k: v for k, v in value.items() if k != "label"}
    return value


def label_text(value: object) -> str:
    """A coordinate as text: numbers with ``%g``."""
    return f"{value:g}" if isinstance(value, float) else str(value)


#: What :func:`lookup` returns for a path the resolved table does not have (an axis over a
#: way of writing a component, e.g. its table file, rather than over one of its fields).
MISSING = object()


def lookup(table: Any, path: Sequence[str | int]) -> Any:
    """The entry of a (resolved) track table at an axis path, or :data:`MISSING`."""
    for p in path:
        try:
            if isinstance(p, int):
                table = table["stages"][p] if isinstance(table, Mapping) else table[p]
            elif p == "stages":
                continue
            else:
                table = table[p]
        except (KeyError, IndexError, TypeError):
            return MISSING
    return table


@dataclass(frozen=True)
class Scenario:
    """One point of the grid: its coordinates and its track."""

    coords: tuple[tuple[str, Any], ...]
    """``(axis name, coordinate)`` pairs, in axis order."""
    track: Track
    resolved: Mapping[str, Any] = field(compare=False, repr=False)
    """The full SI table of the track (what the cache key is computed from)."""

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={label_text(v)}" for k, v in self.coords) or self.track.name


def build_grid(
    track_table: Mapping[str, Any], base: Path | None = None
) -> tuple[tuple[Axis, ...], tuple[Scenario, ...]]:
    """The axes of ``[track]`` and every scenario of their grid, in C order of the axes.

    ``base``: the folder table files are relative to (the study file's).

    Repeats are found on what the values resolve to (the tracks they build), not on how they
    are written; labels derived from tables are made distinct; every track of a grid is named
    after its coordinates.

    Returns
    -------
    axes : tuple of Axis
    scenarios : tuple of Scenario
    """
    axes = _find_axes(track_table)
    size = math.prod(len(a.values) for a in axes)
    if size > MAX_SCENARIOS:
        raise UserError(
            f"the grid has {size} scenarios ({' x '.join(str(len(a.values)) for a in axes)}); "
            f"at most {MAX_SCENARIOS} are accepted"
        )
    scenarios = []
    by_combo: dict[tuple[int, ...], tuple[Track, dict[str, Any]]] = {}
    for combo in itertools.product(*(range(len(a.values)) for a in axes)):
        table: Any = track_table
        for axis, j in zip(axes, combo, strict=True):
            table = substitute(table, axis.path, _without_label(axis.values[j]))
        resolved = resolve_track(table, base=base)
        track = build_track(resolved)
        scenarios.append((combo, track, resolved))
        by_combo[combo] = (track, resolved)
    final_axes = []
    for i, axis in enumerate(axes):
        where = f"track.{axis.name}"
        # each value of the axis, the others at their first: repeats are found on what the
        # values resolve to (the tracks they build), not on how they are written
        firsts = [
            by_combo[tuple(j if k == i else 0 for k in range(len(axes)))]
            for j in range(len(axis.values))
        ]
        entries = [lookup(resolved, axis.path) for _, resolved in firsts]
        if any(e is MISSING for e in entries):  # written, not a field: labels as written
            entries = list(axis.values)
            others = [a for a in axes if a is not axis and a.path[0] == axis.path[0]]
            if others:
                raise UserError(
                    f"{where} is a grid list of how track.{axis.path[0]} is written (its "
                    f"table resolves otherwise) beside another list in it "
                    f"(track.{others[0].name}); give a list of whole {axis.path[0]} tables "
                    "instead"
                )
        seen: dict[Track, int] = {}
        for j, (track, _) in enumerate(firsts):
            k = seen.setdefault(track, j)
            if k != j:
                raise UserError(
                    f"{where} repeats a value: entries {k + 1} ({short(axis.values[k])}) and "
                    f"{j + 1} ({short(axis.values[j])}) give the same track; each grid value "
                    "must differ"
                )
        numbers = all(isinstance(e, (int, float)) and not isinstance(e, bool) for e in entries)
        if _is_quantity(axis.values[0]) and numbers:  # quantities: SI values as coordinates
            axis = Axis(axis.name, axis.path, axis.values, tuple(float(e) for e in entries))
        else:
            texts = Axis(axis.name, axis.path, axis.values, tuple(str(v) for v in axis.labels))
            axis = Axis(axis.name, axis.path, axis.values, _distinct_labels(texts, entries, where))
        final_axes.append(axis)
    grid_list = []
    for combo, track, resolved in scenarios:
        coords = tuple((a.name, a.labels[j]) for a, j in zip(final_axes, combo, strict=True))
        if coords:  # every track of a grid gets a distinct name: its coordinates
            label = ", ".join(f"{k}={label_text(v)}" for k, v in coords)
            named = f"{resolved['name']} ({label})" if resolved.get("name") else label
            track = dataclasses.replace(track, name=named)
        grid_list.append(Scenario(coords, track, resolved))
    return tuple(final_axes), tuple(grid_list)


def _component(track: Track, dim: str) -> Any:
    """What a reference-study dim fixes in a track (pad, ballast, bay [m], has dampers)."""
    if dim == "pad":
        return track.support.pad
    if dim == "ballast":
        return track.support.ballast
    if dim == "bay":
        return float(track.sleeper_bay)
    return track.has_dampers


def _single_label(scenario: Scenario, dim: str) -> Any:
    """Coordinate of a parameter that does not vary over the grid: a preset's name, the
    component's label, or its law and nominal stiffness."""
    track = scenario.track
    if dim == "bay":
        return float(track.sleeper_bay)
    if dim == "dampers":
        return "with" if track.has_dampers else "without"
    table = scenario.resolved[dim]
    if "label" in table:
        return table["label"]
    presets = PAD_PRESETS if dim == "pad" else BALLAST_PRESETS
    value = _component(track, dim)
    name = next((k for k, v in presets.items() if v == value), None)
    return name or describe(table, value)


def dataset_dims(
    axes: Sequence[Axis], scenarios: Sequence[Scenario]
) -> tuple[tuple[str, ...], list[tuple[Any, ...]]]:
    """Dimension names of the Dataset and each scenario's coordinates along them.

    The report draws the reference study's figures over the dims ``pad``, ``ballast``,
    ``bay`` [m] and ``dampers`` (``"without"`` / ``"with"``). So the one axis that varies a
    component is named after it (``pad.stiffness`` becomes ``pad``; ``damper`` with ``"none"``
    and one design becomes ``dampers``; ``bay`` holds metres), and a component that does not
    vary gets a dim of length one. Other axes keep their config names.

    Returns
    -------
    dims : tuple of str
        The config's axes (renamed), then the added length-one dims.
    coords : list of tuple
        One per scenario, in the order of ``scenarios``.
    """
    tracks = [s.track for s in scenarios]
    names = [a.name for a in axes]
    columns: list[list[Any]] = [[s.coords[i][1] for s in scenarios] for i in range(len(names))]
    for dim, key in (("pad", "pad"), ("ballast", "ballast"), ("bay", "bay")):
        touching = [i for i, a in enumerate(axes) if str(a.path[0]) == key]
        if len(touching) == 1 and (names[touching[0]] == dim or dim not in names):
            i = touching[0]
            names[i] = dim
            if dim == "bay":
                metres = [float(t.sleeper_bay) for t in tracks]
                if len(set(metres)) == len(axes[i].labels):
                    columns[i] = metres
    damper_axes = [i for i, a in enumerate(axes) if str(a.path[0]) == "damper"]
    if len(damper_axes) == 1 and "dampers" not in names:
        i = damper_axes[0]
        axis = axes[i]
        if axis.name == "damper" and len(axis.labels) == 2 and NO_DAMPER in axis.labels:
            names[i] = "dampers"
            columns[i] = ["without" if v == NO_DAMPER else "with" for v in columns[i]]
    for dim in PAPER_DIMS:
        if dim in names:
            continue
        values = [_component(t, dim) for t in tracks]
        if all(v == values[0] for v in values):
            names.append(dim)
            columns.append([_single_label(scenarios[0], dim)] * len(tracks))
    per_scenario = [tuple(c[j] for c in columns) for j in range(len(tracks))]
    return tuple(names), per_scenario
