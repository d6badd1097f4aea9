"""Study files as a whole: load and parse them into a :class:`Study`, and dump one back.

A file has two tables, both optional: ``[track]`` (:mod:`trackdecay.config.tracks`, its grid
lists :mod:`trackdecay.config.grid`) and ``[study]`` (:mod:`trackdecay.config.settings`).
"""

from __future__ import annotations

import tomllib
import unicodedata
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from trackdecay.config.components import check_coverage
from trackdecay.config.grid import (
    MISSING,
    Axis,
    Scenario,
    build_grid,
    dataset_dims,
    lookup,
    substitute,
)
from trackdecay.config.quantities import as_table, check_keys
from trackdecay.config.settings import STUDY_KEYS, evaluated_spans, parse_study, study_to_table
from trackdecay.config.tracks import TRACK_KEYS
from trackdecay.errors import UserError
from trackdecay.model import Track
from trackdecay.study.settings import StudySettings

#: The UTF-8 byte-order mark as text (some Windows editors start files with it).
BOM = "\ufeff"


@dataclass(frozen=True)
class Study:
    """A parsed, validated study: the scenario grid and what to compute.

    Attributes
    ----------
    name : str
        The study's name (``study.name``; may be empty).
    track : mapping
        The ``[track]`` table as given (with presets and grid lists).
    axes : tuple of Axis
        The grid axes, in the order of the file.
    scenarios : tuple of Scenario
        Every combination of the axes, in C order.
    settings : StudySettings
        What to compute and how finely: the ``[study]`` table.
    """

    name: str
    track: Mapping[str, Any] = field(repr=False, compare=False)
    axes: tuple[Axis, ...]
    scenarios: tuple[Scenario, ...]
    settings: StudySettings

    @property
    def shape(self) -> tuple[int, ...]:
        """Number of values per axis."""
        return tuple(len(a.labels) for a in self.axes)

    def coordinates(self) -> dict[str, list[Any]]:
        """Axis name -> coordinates, in grid order."""
        return {a.name: list(a.labels) for a in self.axes}

    def dataset_dims(self) -> tuple[tuple[str, ...], list[tuple[Any, ...]]]:
        """The study Dataset's dims and each scenario's coordinates along them
        (:func:`trackdecay.config.grid.dataset_dims`)."""
        return dataset_dims(self.axes, self.scenarios)

    def grid_shape(self, dims: Sequence[str]) -> tuple[int, ...]:
        """Shape of the Dataset's grid ``dims``: the axes, then the added length-one dims."""
        return (*self.shape, *([1] * (len(dims) - len(self.axes))))

    def single_track(self, where: str = "track") -> Track:
        """The one track of a study without grid axes."""
        if self.axes:
            desc = ", ".join(f"{a.name} ({len(a.labels)} values)" for a in self.axes)
            raise UserError(
                f"{where} has grid axes {desc}; a single computation needs one track "
                "(give single values, or use 'trackdecay run' for a grid)"
            )
        return self.scenarios[0].track


def parse(data: Mapping[str, Any], source: str = "", base: str | Path | None = None) -> Study:
    """Validate a configuration mapping (what ``tomllib`` returns) and build the study.

    Parameters
    ----------
    data : mapping
        ``{"track": {...}, "study": {...}}``, both optional.
    source : str
        File name put in front of every message.
    base : path, optional
        The folder that table files (``pad = { table = "pad.csv" }``) are relative to;
        default: the folder of ``source`` when it names a file, else the working directory.

    Returns
    -------
    Study

    Raises
    ------
    UserError
        For anything the file gets wrong, naming the field, its value and what is accepted.
    """
    prefix = f"{source}: " if source else ""
    if base is None and source and Path(source).is_file():
        base = Path(source).parent
    try:
        return _parse(data, None if base is None else Path(base))
    except UserError as exc:  # one line, whatever the input held
        message = str(exc).replace("\r", "\\r").replace("\n", "\\n")
        raise UserError(f"{prefix}{message}") from None
    except RecursionError:
        raise UserError(f"{prefix}the configuration is nested too deeply") from None


def _printable(value: object, where: str) -> None:
    """Refuse a control character (NUL, escape, ...) in any key or string of the file: names
    and labels become file contents, coordinates and report text."""
    if isinstance(value, str):
        bad = next((ch for ch in value if ch != "\t" and unicodedata.category(ch) == "Cc"), None)
        if bad is not None:
            raise UserError(
                f"{where} = {value!r} contains the control character U+{ord(bad):04X}; names, "
                "labels and other strings must be printable text"
            )
    elif isinstance(value, Mapping):
        for key, item in value.items():
            here = f"{where}.{key}" if where else str(key)
            _printable(key, f"a key of {where or 'the configuration'}")
            _printable(item, here)
    elif isinstance(value, list):
        for j, item in enumerate(value):
            _printable(item, f"{where}[{j}]")


def _parse(data: Mapping[str, Any], base: Path | None) -> Study:
    data = as_table(data, "the configuration", "a table")
    _printable(data, "")
    check_keys(data, ["track", "study", "design"], "")  # [design]: trackdecay design
    track_table = as_table(data.get("track", {}), "track", "a table ([track])")
    study_table = as_table(data.get("study", {}), "study", "a table ([study])")
    check_keys(track_table, TRACK_KEYS, "track")
    check_keys(study_table, STUDY_KEYS, "study")
    axes, scenarios = build_grid(track_table, base)
    name, settings = parse_study(study_table, scenarios)
    spans = evaluated_spans(settings)
    for scenario in scenarios:  # a table that does not cover what the study evaluates
        support = scenario.track.support
        parts = {"track.pad": support.pad, "track.sleeper": support.sleeper}
        parts["track.ballast"] = support.ballast
        for low, high, needed_by in spans:
            check_coverage(parts, low, high, needed_by)
    return Study(name, dict(track_table), axes, scenarios, settings)


def loads(text: str, source: str = "<string>", base: str | Path | None = None) -> Study:
    """Parse TOML text; malformed TOML is reported with its line and column. ``base``: the
    folder table files are relative to (see :func:`parse`). A leading UTF-8 byte-order mark
    (as some editors write) is skipped."""
    text = text.removeprefix(BOM)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{source}: malformed TOML: {exc}") from None
    except RecursionError:
        raise UserError(f"{source}: malformed TOML: nested too deeply") from None
    return parse(data, source, base)


def load(path: str | Path) -> Study:
    """Read and parse a study file."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise UserError(f"config file {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise UserError(f"config file {str(p)!r} is a directory") from None
    except OSError as exc:
        raise UserError(f"config file {str(p)!r} cannot be read: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8-sig")  # a byte-order mark is skipped
    except UnicodeDecodeError as exc:
        raise UserError(f"{p}: not UTF-8 text (byte {exc.start}); TOML files are UTF-8") from None
    return loads(text, str(p), p.parent)


def load_track(path: str | Path) -> Track:
    """The single track of a config file (no grid axes allowed)."""
    return load(path).single_track(f"{path}: track")


def study_to_config(study: Study) -> dict[str, Any]:
    """Plain data that :func:`parse` turns back into an equal study.

    The track is written in full SI form. Each grid axis is written as the list of its
    values: SI numbers, preset names for named scalars (``bay = ["short", "long"]``), full
    tables with a ``label`` for named components, so the coordinates survive.
    """
    track: Any = dict(study.scenarios[0].resolved)
    for axis in study.axes:
        entries = []
        path = axis.path
        if lookup(study.scenarios[0].resolved, path) is MISSING:
            path = path[:1]  # a way of writing a component: the list of its resolved tables
        for j, label in enumerate(axis.labels):
            index = [dict(s.coords)[axis.name] == label for s in study.scenarios].index(True)
            entry = lookup(study.scenarios[index].resolved, path)
            if isinstance(entry, Mapping):
                entry = {**entry, "label": str(label)}
            elif isinstance(entry, list) and entry and isinstance(entry[0], Mapping):
                entry = [dict(e) for e in entry]  # a stages axis: labels are generated
            elif isinstance(label, str) and not isinstance(entry, list):
                entry = axis.values[j] if isinstance(axis.values[j], str) else label
            entries.append(entry)
        track = substitute(track, path, entries)
    study_out = study_to_table(study.name, study.settings)
    return {"track": track, "study": study_out}


def dumps(study: Study) -> str:
    """TOML text of :func:`study_to_config`."""
    import tomli_w

    return tomli_w.dumps(study_to_config(study))
