"""The components of ``[track]``: rail, pad, sleeper and ballast, by name or by table (layer 3).

Every component is a preset name, a preset partly overridden (``preset = ...`` with fields),
or a full table; pads and ballast choose their law with ``model``, sleepers theirs::

    rail = "60E1"                                   # EN 13674-1 library, or "49kg"
    rail = { preset = "60E1", loss_factor = 0.01 }  # mass_per_length: the translational mass
    pad = "cnossos-medium"                          # CNOSSOS-EU class: its typical pad
    pad = { stiffness = "150 MN/m", loss_factor = 0.25, label = "medium" }
    pad = { model = "zener", static_stiffness = "90 MN/m", stiffness_ratio = 3,
            relaxation_time = "100 us", order = 0.5 }  # + temperature, reference_temperature
    pad = { model = "viscous", stiffness = "150 MN/m", damping = "30 kN*s/m" }
    pad = { table = "pad.csv", extrapolate = false }   # frequency_hz,stiffness_n_per_m,loss_factor
    pad = { model = "table", frequency = [...], storage_stiffness = [...], loss_factor = [...] }
    sleeper = "B70-beam"                            # or "B70", "timber", "reference", ...
    sleeper = { model = "beam", length = "2.6 m", area = "0.045 m^2", second_moment = ...,
                youngs_modulus = "38 GPa", density = "2500 kg/m^3", rail_seat = "0.75 m" }
    sleeper = { receptance = "seat.csv" }           # free sleeper: frequency_hz,real,imag
    ballast = { model = "zener", ... }              # every pad law, presets "tamped"/"settled"

File paths are relative to the study file. Every table may carry a ``label``: the entry's
coordinate in a grid list, and the component's name in a single track's name.

:func:`resolve_rail`, :func:`resolve_element`, :func:`resolve_sleeper` turn what the file
says into the component's plain SI dict (its ``as_dict()``: tables inline, so a resolved study
needs no file), building the object once so that its own checks run; every problem is a
:class:`~trackdecay.errors.UserError` naming the field, and a value that looks like a unit
slip a :class:`~trackdecay.units.PlausibilityWarning` naming it too. :func:`build_rail`,
:func:`build_element`, :func:`build_sleeper` rebuild the objects
(:mod:`trackdecay.components.library`), :func:`component_table` goes back to plain data.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from trackdecay import components, presets, units
from trackdecay.components import library
from trackdecay.components.elements import StiffnessTable
from trackdecay.components.flexible_sleepers import (
    CONCRETE_POISSON,
    RECTANGLE_SHEAR_COEFFICIENT,
    SleeperReceptance,
)
from trackdecay.config.quantities import (
    AREA,
    DENSITY,
    FREQUENCY,
    LENGTH,
    LOSS,
    MASS,
    MODULUS,
    SECOND_MOMENT,
    SHEAR_COEFFICIENT,
    STIFFNESS,
    Kind,
    as_string,
    as_table,
    check_keys,
    parse_quantity,
    shown,
)
from trackdecay.errors import UserError
from trackdecay.model import Rail, ResilientElement, SleeperModel

T = TypeVar("T")

# --------------------------------------------------------------------------------------------
# What each field accepts

MASS_PER_LENGTH = Kind("kg/m", "mass per length", '"60.21 kg/m"')
DAMPING = Kind("N*s/m", "damping coefficient", '"30 kN*s/m"', 0.0, math.inf, False)
RATIO = Kind("", "stiffness ratio (high- over low-frequency stiffness)", "3", 1.0, math.inf, False)
TIME = Kind("s", "relaxation time", '"100 us"')
ORDER = Kind("", "fractional order", "0.5", 0.0, 1.0)
TEMPERATURE = Kind("degC", "temperature", '"20 degC"', -273.15)
WLF_C1 = Kind("", "WLF constant C1", "8.86")
WLF_C2 = Kind("K", "WLF constant C2", '"101.6 K"')
RECEPTANCE = Kind("m/N", "receptance", '"-1e-9 m/N"', -math.inf)

RAIL_FIELDS: dict[str, Kind] = {
    "youngs_modulus": MODULUS,
    "shear_modulus": MODULUS,
    "density": DENSITY,
    "area": AREA,
    "second_moment": SECOND_MOMENT,
    "shear_coefficient": SHEAR_COEFFICIENT,
    "loss_factor": LOSS,
}
#: Optional rail fields (``None`` when left out): the translational mass and I_z.
RAIL_OPTIONAL: dict[str, Kind] = {
    "mass_per_length": MASS_PER_LENGTH,
    "lateral_second_moment": SECOND_MOMENT,
}

#: Numeric fields of each law of a pad or the ballast: required, then optional.
ELEMENT_FIELDS: dict[str, tuple[dict[str, Kind], dict[str, Kind]]] = {
    "hysteretic": ({"stiffness": STIFFNESS, "loss_factor": LOSS}, {}),
    "viscous": ({"stiffness": STIFFNESS, "damping": DAMPING}, {}),
    "zener": (
        {
            "static_stiffness": STIFFNESS,
            "stiffness_ratio": RATIO,
            "relaxation_time": TIME,
            "order": ORDER,
        },
        {
            "temperature": TEMPERATURE,
            "reference_temperature": TEMPERATURE,
            "wlf_c1": WLF_C1,
            "wlf_c2": WLF_C2,
        },
    ),
    "table": ({}, {}),
}
#: Laws of pads and ballast, as ``model = ...`` names them.
ELEMENT_MODELS = tuple(ELEMENT_FIELDS)
#: Columns of an inline stiffness table.
TABLE_COLUMNS: dict[str, Kind] = {
    "frequency": FREQUENCY,
    "storage_stiffness": STIFFNESS,
    "loss_factor": LOSS,
}
#: Fields of a uniform piece of a beam sleeper (``length``: the piece's, from the centre).
SEGMENT_FIELDS: dict[str, Kind] = {
    "length": LENGTH,
    "youngs_modulus": MODULUS,
    "second_moment": SECOND_MOMENT,
    "area": AREA,
    "density": DENSITY,
}
SEGMENT_OPTIONAL: dict[str, Kind] = {
    "shear_modulus": MODULUS,
    "shear_coefficient": SHEAR_COEFFICIENT,
}
SLEEPER_MODELS = ("rigid", "beam", "receptance")
#: Columns of an inline receptance table.
RECEPTANCE_COLUMNS: dict[str, Kind] = {
    "frequency": FREQUENCY,
    "real": RECEPTANCE,
    "imag": RECEPTANCE,
}
#: Keys whose lists are values (a table's columns, a beam's pieces), per law: a grid axis
#: over them is a list of such lists.
VALUE_LISTS: dict[str, tuple[str, ...]] = {
    "table": tuple(TABLE_COLUMNS),
    "receptance": tuple(RECEPTANCE_COLUMNS),
    "beam": ("segments",),
}

#: The kind of every numeric field of a component by its name (one home: the study file
#: reads it, ``trackdecay fit`` reads bounds with it). Table columns are not fields.
FIELD_KINDS: dict[str, Kind] = {
    **RAIL_FIELDS,
    **RAIL_OPTIONAL,
    **{
        name: kind
        for fields in ELEMENT_FIELDS.values()
        for part in fields
        for name, kind in part.items()
    },
    **SEGMENT_FIELDS,
    **SEGMENT_OPTIONAL,
    "mass": MASS,
    "rail_seat": LENGTH,
}

# --------------------------------------------------------------------------------------------
# Presets

#: Rails by name: the reference study's "49kg" and the EN 13674-1 library (with aliases).
RAIL_PRESETS: dict[str, Rail] = {
    "49kg": presets.RAIL_49,
    **components.RAILS,
    **{alias: components.RAILS[name] for alias, name in components.rails.ALIASES.items()},
}
#: CNOSSOS-EU pad classes as study-file presets: the class's typical pad.
PAD_CLASS_PRESETS: dict[str, ResilientElement] = {
    f"cnossos-{name}": c.typical() for name, c in library.PAD_CLASSES.items()
}
PAD_PRESETS: dict[str, ResilientElement] = {**presets.PADS, **PAD_CLASS_PRESETS}
BALLAST_PRESETS: dict[str, ResilientElement] = dict(presets.BALLASTS)
SLEEPER_PRESETS: dict[str, SleeperModel] = dict(library.SLEEPERS)


def value_lists(table: Mapping[str, Any]) -> tuple[str, ...]:
    """Keys of a component table whose lists are values, not grid axes (a stiffness table's
    columns with ``model = "table"``, a receptance's, a beam's ``segments``)."""
    model = table.get("model")
    if isinstance(model, str) and model in VALUE_LISTS:
        return VALUE_LISTS[model]
    return ("segments",) if "segments" in table else ()


# --------------------------------------------------------------------------------------------
# Building objects with the study file's names in messages


def checked(where: str, make: Callable[[], T]) -> T:
    """``make()``, its ``ValueError`` as a one-line UserError and its PlausibilityWarnings
    re-issued, both prefixed with ``where`` (the field's path in the study file)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", units.PlausibilityWarning)
        try:
            obj = make()
        except ValueError as exc:
            raise UserError(f"{where}: {exc}") from None
    for w in caught:
        if issubclass(w.category, units.PlausibilityWarning):
            warnings.warn(f"{where}: {w.message}", units.PlausibilityWarning, stacklevel=2)
        else:  # not ours: as it was
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return obj


def _path(value: object, where: str, base: Path | None) -> tuple[Path, str]:
    """A table file: the path to read (relative to ``base``) and the text as written."""
    text = as_string(value, where)
    if not text.strip():
        raise UserError(f"{where} = {text!r} must be a file path (relative to the study file)")
    path = Path(os.path.expanduser(text))
    if not path.is_absolute() and base is not None:
        path = base / path
    return path, text


def _label(table: Mapping[str, Any], where: str) -> dict[str, str]:
    if "label" not in table:
        return {}
    return {"label": as_string(table["label"], f"{where}.label")}


def _bool(table: Mapping[str, Any], key: str, where: str, default: bool = False) -> bool:
    value = table.get(key, default)
    if not isinstance(value, bool):
        raise UserError(f"{where}.{key} = {shown(value)} must be true or false")
    return value


def _missing(where: str, name: str, kind: Kind, what: str) -> UserError:
    return UserError(
        f"{where}.{name} is missing; give a {kind.what}, e.g. {kind.example}, or {what}"
    )


def _numbers(value: object, where: str, kind: Kind) -> list[float]:
    """A column of numbers (a list, or one value for every row)."""
    items = value if isinstance(value, list) else [value]
    if not items:
        raise UserError(f"{where} = [] is empty; give one {kind.what} per frequency")
    return [parse_quantity(v, f"{where}[{j}]", kind) for j, v in enumerate(items)]


def _names(table: Iterable[str]) -> str:
    return ", ".join(map(repr, table))


def _fields(
    table: Mapping[str, Any],
    where: str,
    required: Mapping[str, Kind],
    optional: Mapping[str, Kind],
    base: Mapping[str, Any],
    what: str,
) -> dict[str, Any]:
    """The numeric fields of ``table`` over ``base`` (a preset's): required ones must be in one
    of them."""
    out = dict(base)
    for name, kind in {**required, **optional}.items():
        if name in table:
            out[name] = parse_quantity(table[name], f"{where}.{name}", kind)
        elif name in required and name not in out:
            raise _missing(where, name, kind, what)
    return out


def _without_default_model(data: dict[str, Any], default: str) -> dict[str, Any]:
    if data.get("model") == default:
        data = {k: v for k, v in data.items() if k != "model"}
    return data


# --------------------------------------------------------------------------------------------
# Rails


def rail_table(rail: Rail) -> dict[str, Any]:
    """Plain SI table of a rail (``mass_per_length`` and I_z only when set)."""
    return {k: v for k, v in rail.as_dict().items() if v != ""}


def resolve_rail(value: object, where: str) -> dict[str, Any]:
    """Full SI table of the rail: a preset name, or a table (with or without ``preset``)."""
    names = list(RAIL_PRESETS)
    if isinstance(value, str):
        as_string(value, where, names)
        return rail_table(RAIL_PRESETS[value])
    table = as_table(value, where, f"a preset name ({_names(RAIL_PRESETS)}) or a table")
    check_keys(table, ["preset", *RAIL_FIELDS, *RAIL_OPTIONAL, "name", "label"], where)
    start: dict[str, Any] = {}
    if "preset" in table:
        start = rail_table(RAIL_PRESETS[as_string(table["preset"], f"{where}.preset", names)])
    out = _fields(table, where, RAIL_FIELDS, RAIL_OPTIONAL, start, f"a preset ({_names(names)})")
    if "name" in table:
        out["name"] = as_string(table["name"], f"{where}.name")
    rail = checked(where, lambda: library.rail_from_dict(out))
    return {**rail_table(rail), **_label(table, where)}


def build_rail(table: Mapping[str, Any]) -> Rail:
    """The rail of a resolved table."""
    return library.rail_from_dict({k: v for k, v in table.items() if k != "label"})


# --------------------------------------------------------------------------------------------
# Pads and ballast


def element_table(element: ResilientElement) -> dict[str, Any]:
    """Plain SI table of a pad or ballast element (``model`` left out when hysteretic)."""
    data = _without_default_model(element.as_dict(), "hysteretic")
    if data.get("storage_only") is False:
        del data["storage_only"]
    return data


def resolve_element(
    value: object, where: str, role: str, base: Path | None = None
) -> dict[str, Any]:
    """Full SI table of a pad (``role = "pad"``) or the ballast: a preset name, a preset with
    overrides, or a table of one of :data:`ELEMENT_MODELS` (a stiffness table from a CSV file
    relative to ``base``)."""
    preset_table = PAD_PRESETS if role == "pad" else BALLAST_PRESETS
    names = list(preset_table)
    if isinstance(value, str):
        as_string(value, where, names)
        return element_table(preset_table[value])
    table = as_table(
        value,
        where,
        f"a preset name ({_names(names)}) or a table (model = "
        f"{', '.join(map(repr, ELEMENT_MODELS))})",
    )
    start: dict[str, Any] = {}
    if "preset" in table:
        preset = as_string(table["preset"], f"{where}.preset", names)
        start = preset_table[preset].as_dict()
    default = start.get("model", "table" if "table" in table else "hysteretic")
    model = as_string(table.get("model", default), f"{where}.model", ELEMENT_MODELS)
    if start and model != start["model"]:
        raise UserError(
            f"{where}.model = {model!r} differs from the preset's ({start['model']!r}); give "
            "either a preset with overrides or a model with all its fields"
        )
    required, optional = ELEMENT_FIELDS[model]
    extra = {
        "hysteretic": (),
        "viscous": ("name",),
        "zener": ("storage_only", "name"),
        "table": ("table", *TABLE_COLUMNS, "extrapolate", "name"),
    }[model]
    check_keys(table, ["preset", "model", *required, *optional, *extra, "label"], where)
    what = (
        f"a preset ({_names(names)})"
        if model == "hysteretic"
        else f"leave it out only with a preset (model = {model!r})"
    )
    fields = _fields(table, where, required, optional, start, what)
    fields["model"] = model
    if model == "table":
        fields.update(_stiffness_table(table, where, base, start))
    for key in ("storage_only", "extrapolate"):
        if key in extra and key in table:
            fields[key] = _bool(table, key, where)
    if "name" in table:
        fields["name"] = as_string(table["name"], f"{where}.name")
    element = checked(where, lambda: library.element_from_dict(fields, role))
    return {**element_table(element), **_label(table, where)}


def _stiffness_table(
    table: Mapping[str, Any], where: str, base: Path | None, start: Mapping[str, Any]
) -> dict[str, Any]:
    """The columns of a stiffness table: from its CSV file or inline (or the preset's)."""
    inline = [c for c in TABLE_COLUMNS if c in table]
    if "table" in table:
        if inline:
            raise UserError(
                f"{where} gives both table (a file) and {inline[0]} (inline columns); give one"
            )
        path, text = _path(table["table"], f"{where}.table", base)
        try:
            f, k, eta = components.tables.read_stiffness_table(path)
        except ValueError as exc:
            raise UserError(f"{where}.table: {exc}") from None
        return {
            "frequency": f.tolist(),
            "storage_stiffness": k.tolist(),
            "loss_factor": eta.tolist(),
            "name": text,
        }
    out = {c: start[c] for c in TABLE_COLUMNS if c in start}
    for column, kind in TABLE_COLUMNS.items():
        if column in table:
            out[column] = _numbers(table[column], f"{where}.{column}", kind)
        elif column not in out and column != "loss_factor":
            raise UserError(
                f"{where}.{column} is missing; a stiffness table needs frequency and "
                "storage_stiffness lists (and loss_factor), or table = a CSV file "
                "(frequency_hz,stiffness_n_per_m,loss_factor)"
            )
    return out


def build_element(table: Mapping[str, Any], role: str) -> ResilientElement:
    """The pad or ballast of a resolved table."""
    return library.element_from_dict({k: v for k, v in table.items() if k != "label"}, role)


# --------------------------------------------------------------------------------------------
# Sleepers


def _section(piece: Mapping[str, Any]) -> dict[str, Any]:
    """A beam piece's table, its shear modulus left out when it is the default E / 2.4
    (concrete, Poisson's ratio 0.2): then a new E gives a new G."""
    out = dict(piece)
    default = out["youngs_modulus"] / (2 * (1 + CONCRETE_POISSON))
    if out.get("shear_modulus") == default:
        del out["shear_modulus"]
    return out


def sleeper_table(sleeper: SleeperModel) -> dict[str, Any]:
    """Plain SI table of a sleeper (``model`` left out for a rigid mass; a uniform beam as
    one section, ``length`` the whole sleeper's, so that its fields can be grid axes)."""
    data = _without_default_model(sleeper.as_dict(), "rigid")
    if data.get("storage_only") is False:
        del data["storage_only"]
    if data.get("model") != "beam":
        return data
    pieces = [_section(p) for p in data.pop("segments")]
    if len(pieces) > 1:
        return {**data, "segments": pieces}
    section = {**pieces[0], "length": 2 * pieces[0]["length"]}
    return {"model": "beam", **section, **{k: v for k, v in data.items() if k != "model"}}


_BEAM_KEYS = ("rail_seat", "theory", "foundation", "loss_factor", "segments", "name")
_RECEPTANCE_KEYS = ("receptance", *RECEPTANCE_COLUMNS, "extrapolate", "storage_only", "name")


def resolve_sleeper(value: object, where: str, base: Path | None = None) -> dict[str, Any]:
    """Full SI table of the sleeper: a preset name, a preset with overrides, a rigid mass
    (``mass``), a beam (``model = "beam"``: one uniform section or ``segments``) or a free
    sleeper's rail-seat receptance (``receptance`` = a CSV file relative to ``base``, or
    ``model = "receptance"`` with inline columns)."""
    names = list(SLEEPER_PRESETS)
    if isinstance(value, str):
        as_string(value, where, names)
        return sleeper_table(SLEEPER_PRESETS[value])
    table = as_table(
        value,
        where,
        f"a preset name ({_names(names)}) or a table (model = "
        f"{', '.join(map(repr, SLEEPER_MODELS))})",
    )
    start: dict[str, Any] = {}
    if "preset" in table:
        preset = as_string(table["preset"], f"{where}.preset", names)
        start = SLEEPER_PRESETS[preset].as_dict()
        if start["model"] == "beam":  # its pieces, a default shear modulus left out
            start["segments"] = [_section(p) for p in start["segments"]]
    default = start.get("model", "receptance" if "receptance" in table else "rigid")
    model = as_string(table.get("model", default), f"{where}.model", SLEEPER_MODELS)
    if start and model != start["model"]:
        raise UserError(
            f"{where}.model = {model!r} differs from the preset's ({start['model']!r}); give "
            "either a preset with overrides or a model with all its fields"
        )
    if model == "rigid":
        check_keys(table, ["preset", "model", "mass", "label"], where)
        fields = _fields(table, where, {"mass": MASS}, {}, start, f"a preset ({_names(names)})")
    elif model == "beam":
        fields = _beam(table, where, start)
    else:
        check_keys(table, ["preset", "model", *_RECEPTANCE_KEYS, "label"], where)
        fields = _receptance(table, where, base, start)
    fields["model"] = model
    sleeper = checked(where, lambda: library.sleeper_from_dict(fields))
    return {**sleeper_table(sleeper), **_label(table, where)}


def _beam(table: Mapping[str, Any], where: str, start: Mapping[str, Any]) -> dict[str, Any]:
    """A beam sleeper's fields: the preset's, its pieces overridden (every piece alike), or
    one uniform section (``length`` the whole sleeper's), or ``segments``."""
    section = [*SEGMENT_FIELDS, *SEGMENT_OPTIONAL]
    check_keys(table, ["preset", "model", *section, *_BEAM_KEYS, "label"], where)
    out: dict[str, Any] = {k: v for k, v in start.items() if k != "model"}
    given = [k for k in section if k in table]
    if "segments" in table:
        if given:
            raise UserError(
                f"{where} gives both segments and {given[0]}; give the section once (a uniform "
                "sleeper) or its pieces"
            )
        out["segments"] = _segments(table["segments"], f"{where}.segments")
    elif given and out.get("segments"):
        out["segments"] = _override_pieces(table, where, out["segments"])
    elif not out.get("segments"):  # one uniform section, from the table alone
        piece = {k: table[k] for k in given}
        if "length" in piece:
            total = parse_quantity(piece.pop("length"), f"{where}.length", LENGTH)
            piece["length"] = total / 2  # the half sleeper, from the centre
        out["segments"] = [_segment(piece, where, uniform=True)]
    if "rail_seat" in table:
        out["rail_seat"] = parse_quantity(table["rail_seat"], f"{where}.rail_seat", LENGTH)
    elif "rail_seat" not in out:
        raise _missing(where, "rail_seat", LENGTH, "a preset (standard gauge: 0.75 m)")
    if "loss_factor" in table:
        out["loss_factor"] = parse_quantity(table["loss_factor"], f"{where}.loss_factor", LOSS)
    if "theory" in table:
        out["theory"] = as_string(
            table["theory"], f"{where}.theory", components.flexible_sleepers.THEORIES
        )
    if "foundation" in table:
        out["foundation"] = as_string(
            table["foundation"], f"{where}.foundation", ("distributed", "rail_seat")
        )
    if "name" in table:
        out["name"] = as_string(table["name"], f"{where}.name")
    return out


def _segment(piece: Mapping[str, Any], where: str, uniform: bool = False) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, kind in {**SEGMENT_FIELDS, **SEGMENT_OPTIONAL}.items():
        if name in piece:
            out[name] = (
                piece[name]
                if uniform and name == "length"
                else parse_quantity(piece[name], f"{where}.{name}", kind)
            )
        elif name in SEGMENT_FIELDS:
            hint = (
                "the sleeper's whole length"
                if name == "length" and uniform
                else "a preset (e.g. 'B70-beam')"
            )
            raise _missing(where, name, kind, hint)
    out.setdefault("shear_coefficient", RECTANGLE_SHEAR_COEFFICIENT)
    return out


def _segments(value: object, where: str) -> list[dict[str, Any]]:
    if not isinstance(value, list) or not value:
        raise UserError(
            f"{where} must be a non-empty list of tables (length, youngs_modulus, "
            "second_moment, area, density), from the centre outwards"
        )
    out = []
    for j, piece in enumerate(value):
        here = f"{where}[{j}]"
        table = as_table(piece, here, "a table (length, youngs_modulus, second_moment, ...)")
        check_keys(table, [*SEGMENT_FIELDS, *SEGMENT_OPTIONAL], here)
        out.append(_segment(table, here))
    return out


def _override_pieces(
    table: Mapping[str, Any], where: str, pieces: Sequence[Mapping[str, Any]]
) -> list[dict[str, Any]]:
    """A preset's pieces with the fields given applied to each (a shear modulus the preset
    derives from E, as for concrete, follows a new E; an explicit one stays)."""
    if "length" in table and len(pieces) != 1:
        raise UserError(
            f"{where}.length overrides a stepped sleeper ({len(pieces)} pieces); give segments"
        )
    out = []
    for piece in pieces:
        new = dict(piece)
        for name, kind in {**SEGMENT_FIELDS, **SEGMENT_OPTIONAL}.items():
            if name in table:
                new[name] = parse_quantity(table[name], f"{where}.{name}", kind)
        if "length" in table:
            new["length"] = new["length"] / 2
        out.append(new)
    return out


def _receptance(
    table: Mapping[str, Any], where: str, base: Path | None, start: Mapping[str, Any]
) -> dict[str, Any]:
    out: dict[str, Any] = {k: v for k, v in start.items() if k != "model"}
    inline = [c for c in RECEPTANCE_COLUMNS if c in table]
    if "receptance" in table:
        if inline:
            raise UserError(
                f"{where} gives both receptance (a file) and {inline[0]} (inline columns); give one"
            )
        path, text = _path(table["receptance"], f"{where}.receptance", base)
        try:
            f, r = components.tables.read_receptance_table(path)
        except ValueError as exc:
            raise UserError(f"{where}.receptance: {exc}") from None
        out.update(frequency=f.tolist(), real=r.real.tolist(), imag=r.imag.tolist(), name=text)
    for column, kind in RECEPTANCE_COLUMNS.items():
        if column in table:
            out[column] = _numbers(table[column], f"{where}.{column}", kind)
        elif column not in out:
            raise UserError(
                f"{where}.{column} is missing; a receptance sleeper needs receptance = a CSV "
                "file (frequency_hz,real,imag) or frequency, real and imag lists"
            )
    for key in ("extrapolate", "storage_only"):
        if key in table:
            out[key] = _bool(table, key, where)
    if "name" in table:
        out["name"] = as_string(table["name"], f"{where}.name")
    return out


def build_sleeper(table: Mapping[str, Any]) -> SleeperModel:
    """The sleeper of a resolved table."""
    data = {k: v for k, v in table.items() if k != "label"}
    if data.get("model") == "beam" and "segments" not in data:  # one uniform section
        section = {k: data.pop(k) for k in (*SEGMENT_FIELDS, *SEGMENT_OPTIONAL) if k in data}
        section["length"] = section["length"] / 2
        data["segments"] = [section]
    return library.sleeper_from_dict(data)


# --------------------------------------------------------------------------------------------
# Names and coverage


def describe(table: Mapping[str, Any], element: Any) -> str:
    """A short text of a component for names and coordinates: its label, a preset name it
    equals, or its law and nominal stiffness (``"60 MN/m"``, ``"zener 90 MN/m"``)."""
    if "label" in table:
        return str(table["label"])
    if isinstance(element, StiffnessTable) and element.name:
        return Path(element.name).stem
    model = table.get("model", "hysteretic")
    nominal = f"{element.stiffness / 1e6:g} MN/m"
    return nominal if model == "hysteretic" else f"{model} {nominal}"


def frequency_range(part: Any) -> tuple[float, float] | None:
    """The frequency range [Hz] a tabulated component holds without extrapolation, or
    ``None`` when it has no limit (a law, or ``extrapolate = true``)."""
    if isinstance(part, (StiffnessTable, SleeperReceptance)) and not part.extrapolate:
        return part.frequency[0], part.frequency[-1]
    return None


def check_coverage(parts: Mapping[str, Any], low: float, high: float, needed_by: str) -> None:
    """Refuse a tabulated component that does not cover ``[low, high]`` Hz (what the study
    evaluates), naming the field and the remedy."""
    for where, part in parts.items():
        span = frequency_range(part)
        if span is None:
            continue
        f0, f1 = span
        # a relative slack of 1e-9: band edges computed from the same numbers
        if low < f0 * (1 - 1e-9) or high > f1 * (1 + 1e-9):
            raise UserError(
                f"{where}: the table covers {f0:g}-{f1:g} Hz but the study evaluates "
                f"{low:g}-{high:g} Hz ({needed_by}); extend the table, narrow the study, or "
                "set extrapolate = true to hold its end values"
            )


__all__ = [
    "BALLAST_PRESETS",
    "ELEMENT_MODELS",
    "FIELD_KINDS",
    "PAD_PRESETS",
    "RAIL_PRESETS",
    "SLEEPER_MODELS",
    "SLEEPER_PRESETS",
    "build_element",
    "build_rail",
    "build_sleeper",
    "check_coverage",
    "checked",
    "describe",
    "element_table",
    "rail_table",
    "resolve_element",
    "resolve_rail",
    "resolve_sleeper",
    "sleeper_table",
    "value_lists",
]
