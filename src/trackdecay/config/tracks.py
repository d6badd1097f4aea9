"""The ``[track]`` table: its parts, presets and the conversion both ways (layer 3).

:func:`resolve_track` turns one track table (presets, partial overrides, units) into a full
SI table, :func:`build_track` makes the :class:`~trackdecay.model.Track` of it, and
:func:`track_to_config` goes back to plain data. The rail, pad, sleeper and ballast are read
by :mod:`trackdecay.config.components`; the bay and the damper here. Grid lists are not
handled here (see :mod:`trackdecay.config.grid`).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from trackdecay import presets, units
from trackdecay.config import components
from trackdecay.config.quantities import (
    LENGTH,
    LOSS,
    MASS,
    STIFFNESS,
    Kind,
    as_integer,
    as_string,
    as_table,
    check_keys,
    parse_quantity,
    short,
    shown,
)
from trackdecay.errors import UserError
from trackdecay.model import (
    MIN_SEPARATION,
    Damper,
    DamperStage,
    Support,
    Track,
)

#: Largest number of damper stages, damper positions, bays per period.
MAX_STAGES = 20
MAX_DAMPERS_PER_PERIOD = 100
MAX_BAYS_PER_PERIOD = 100
#: Plausible sleeper bays (support spacings) [m]: the presets are 0.544 m and 0.595 m.
MIN_BAY = 0.1
MAX_BAY = 2.0
#: Nearest a damper may sit to a support [m]: the rail seat (pad, clamp) takes far more room.
MIN_DAMPER_CLEARANCE = 0.01

STAGE_FIELDS: dict[str, Kind] = {"mass": MASS, "stiffness": STIFFNESS, "loss_factor": LOSS}


def _missing(where: str, name: str, kind: Kind, presets_text: str) -> UserError:
    """The error for a field a table without a preset leaves out."""
    return UserError(
        f"{where}.{name} is missing; give a {kind.what}, e.g. {kind.example}, or a preset "
        f"{presets_text}"
    )


def damper_to_config(damper: Damper, positions: Sequence[float] | None = None) -> dict[str, Any]:
    """Plain SI table of a damper design and (optionally) its positions."""
    out: dict[str, Any] = {}
    if damper.name:
        out["name"] = damper.name
    out["stages"] = [
        {
            "mass": float(s.mass),
            "stiffness": float(s.stiffness),
            "loss_factor": float(s.loss_factor),
        }
        for s in damper.stages
    ]
    if damper.parallel:
        out["parallel"] = [
            [
                {
                    "mass": float(s.mass),
                    "stiffness": float(s.stiffness),
                    "loss_factor": float(s.loss_factor),
                }
                for s in chain
            ]
            for chain in damper.parallel
        ]
    if positions is not None:
        out["positions"] = [float(a) for a in positions]
    return out


#: Named presets of the reference study: bays and dampers (the components' presets are in
#: :mod:`trackdecay.config.components`).
BAY_PRESETS: dict[str, float] = dict(presets.BAYS)
DAMPER_PRESETS: dict[str, Damper] = {"reference": presets.RAIL_DAMPER}
NO_DAMPER = "none"

#: What a missing part of ``[track]`` means: the reference study's default track.
TRACK_DEFAULTS: dict[str, Any] = {
    "rail": "49kg",
    "pad": "soft",
    "sleeper": "reference",
    "ballast": "tamped",
    "bay": "short",
    "damper": NO_DAMPER,
    "bays_per_period": 1,
}
TRACK_KEYS = ("name", "rail", "pad", "sleeper", "ballast", "bay", "bays_per_period", "damper")


def _bay(value: object, where: str) -> float:
    if isinstance(value, str) and value in BAY_PRESETS:
        return BAY_PRESETS[value]
    if isinstance(value, str) and re.fullmatch(r"[A-Za-z_]+", value.strip()):
        as_string(value, where, list(BAY_PRESETS))  # a misspelt preset name
    try:
        bay = parse_quantity(value, where, LENGTH)
    except UserError as exc:
        raise UserError(f"{exc}, or a preset ({', '.join(map(repr, BAY_PRESETS))})") from None
    if not MIN_BAY <= bay <= MAX_BAY:
        raise UserError(
            f"{where} = {shown(value)} is out of range; accepted: a length in "
            f"[{MIN_BAY:g}, {MAX_BAY:g}] m (a sleeper bay; the presets are "
            + ", ".join(f"{k!r} {v:g} m" for k, v in BAY_PRESETS.items())
            + ")"
        )
    return bay


def _damper(value: object, where: str, bay: float, bays_per_period: int) -> dict[str, Any] | None:
    names = [NO_DAMPER, *DAMPER_PRESETS]
    if value is False or value == NO_DAMPER:
        return None
    if isinstance(value, str):
        as_string(value, where, names)
        return damper_to_config(DAMPER_PRESETS[value])
    table = as_table(value, where, f"{NO_DAMPER!r}, false, a preset name or a table")
    check_keys(table, ["preset", "name", "stages", "parallel", "positions"], where)
    out: dict[str, Any] = {}
    base_stages: list[dict[str, Any]] = []
    if "preset" in table:
        preset = as_string(table["preset"], f"{where}.preset", list(DAMPER_PRESETS))
        out = damper_to_config(DAMPER_PRESETS[preset])
        base_stages = out["stages"]
    if "name" in table:
        out["name"] = as_string(table["name"], f"{where}.name")
    if "stages" in table:
        stages = table["stages"]
        if not isinstance(stages, list) or not stages:
            raise UserError(f"{where}.stages must be a non-empty list of tables (mass, stiffness)")
        if len(stages) > MAX_STAGES:
            raise UserError(f"{where}.stages has {len(stages)} stages; at most {MAX_STAGES}")
        partial = len(stages) == len(base_stages)
        resolved = [
            _merge_stage(stage, f"{where}.stages[{j}]", base_stages[j] if partial else None, where)
            for j, stage in enumerate(stages)
        ]
        out["stages"] = resolved
    if "stages" not in out:
        raise UserError(
            f"{where}.stages is missing; give a list of stages (mass, stiffness, loss_factor) "
            f"or a preset ({', '.join(map(repr, DAMPER_PRESETS))})"
        )
    if "parallel" in table:
        out["parallel"] = _parallel_chains(table["parallel"], f"{where}.parallel", where)
    period = bay * bays_per_period
    if "positions" in table:
        out["positions"] = _damper_positions(table["positions"], f"{where}.positions", bay, period)
    return out


def _parallel_chains(value: object, where: str, damper: str) -> list[list[dict[str, Any]]]:
    """Further chains of a multi-resonant damper: a list of chains, each a list of stages."""
    what = (
        "a list of chains, each a non-empty list of stage tables (mass, stiffness, "
        'loss_factor), e.g. [[{ mass = "1 kg", stiffness = "20 MN/m", loss_factor = 0.3 }]]'
    )
    if not isinstance(value, list) or not all(isinstance(c, list) and c for c in value):
        raise UserError(f"{where} = {short(value)} must be {what}")
    if sum(len(c) for c in value) > MAX_STAGES:
        raise UserError(f"{where} has {sum(len(c) for c in value)} stages; at most {MAX_STAGES}")
    return [
        [_merge_stage(stage, f"{where}[{i}][{j}]", None, damper) for j, stage in enumerate(chain)]
        for i, chain in enumerate(value)
    ]


def _merge_stage(
    stage: object, where: str, base: Mapping[str, Any] | None, damper: str = "track.damper"
) -> dict[str, Any]:
    """A stage table, over ``base`` (the preset's stage) when given."""
    table = as_table(stage, where, "a table (mass, stiffness, loss_factor)")
    check_keys(table, list(STAGE_FIELDS), where)
    out = dict(base) if base else {}
    names = ", ".join(map(repr, DAMPER_PRESETS))
    for name, kind in STAGE_FIELDS.items():
        if name in table:
            out[name] = parse_quantity(table[name], f"{where}.{name}", kind)
        elif name not in out:
            raise _missing(where, name, kind, f"({damper}.preset = {names}, with as many stages)")
    return out


def _damper_positions(value: object, where: str, bay: float, period: float) -> list[float] | str:
    if value == "midspan":
        return "midspan"
    items = value if isinstance(value, list) else [value]
    if not items:
        raise UserError(f"{where} is empty; give lengths from a support or 'midspan'")
    if len(items) > MAX_DAMPERS_PER_PERIOD:
        raise UserError(f"{where} has {len(items)} positions; at most {MAX_DAMPERS_PER_PERIOD}")
    out = []
    for j, item in enumerate(items):
        here = f"{where}[{j}]" if isinstance(value, list) else where
        a = parse_quantity(item, here, Kind("m", "length", '"272 mm"', -math.inf))
        if not 0 < a < period:
            raise UserError(
                f"{here} = {shown(item)} is outside the bay: a damper position is a length "
                f"from a support in (0, {period:g}) m"
            )
        nearest = round(a / bay) * bay
        if abs(a - nearest) < MIN_SEPARATION:
            raise UserError(
                f"{here} = {shown(item)} puts the damper on a support (supports every "
                f"{bay:g} m); give a position between supports"
            )
        clearance = MIN_DAMPER_CLEARANCE
        if abs(a - nearest) < clearance:
            raise UserError(
                f"{here} = {shown(item)} is out of range; accepted: a length from a support in "
                f"[{clearance:g}, {period - clearance:g}] m, at least {clearance * 1000:g} mm "
                f"from every support (supports every {bay:g} m; the rail seat is there)"
            )
        out.append(a)
    if len(set(out)) != len(out):
        raise UserError(f"{where} = {value!r} has two dampers at the same place")
    return sorted(out)


def resolve_track(
    table: Mapping[str, Any], where: str = "track", base: Path | None = None
) -> dict[str, Any]:
    """Full SI table of one track (no grid lists); missing parts take the reference defaults.

    ``base``: the folder that table files (``pad = { table = "pad.csv" }``) are relative to,
    the study file's; ``None``: the working directory.
    """
    check_keys(table, TRACK_KEYS, where)
    merged = {**TRACK_DEFAULTS, **table}
    out: dict[str, Any] = {}
    if "name" in table:
        out["name"] = as_string(table["name"], f"{where}.name")
    out["rail"] = components.resolve_rail(merged["rail"], f"{where}.rail")
    out["pad"] = components.resolve_element(merged["pad"], f"{where}.pad", "pad", base)
    out["sleeper"] = components.resolve_sleeper(merged["sleeper"], f"{where}.sleeper", base)
    out["ballast"] = components.resolve_element(
        merged["ballast"], f"{where}.ballast", "ballast", base
    )
    out["bay"] = _bay(merged["bay"], f"{where}.bay")
    out["bays_per_period"] = as_integer(
        merged["bays_per_period"], f"{where}.bays_per_period", 1, MAX_BAYS_PER_PERIOD
    )
    damper = _damper(merged["damper"], f"{where}.damper", out["bay"], out["bays_per_period"])
    out["damper"] = NO_DAMPER if damper is None else damper
    return out


def build_track(resolved: Mapping[str, Any], where: str = "track") -> Track:
    """The :class:`Track` of a resolved table (see :func:`resolve_track`)."""
    try:
        with warnings.catch_warnings():
            # the components were built (and any unit slip reported, with its field's path)
            # by resolve_track
            warnings.simplefilter("ignore", units.PlausibilityWarning)
            rail = components.build_rail(resolved["rail"])
            support = Support(
                components.build_element(resolved["pad"], "pad"),
                components.build_sleeper(resolved["sleeper"]),
                components.build_element(resolved["ballast"], "ballast"),
            )
        damper_table = resolved["damper"]
        damper = None
        positions = None
        if damper_table != NO_DAMPER:
            damper = Damper(
                tuple(DamperStage(**s) for s in damper_table["stages"]),
                damper_table.get("name", ""),
                tuple(
                    tuple(DamperStage(**s) for s in chain)
                    for chain in damper_table.get("parallel", [])
                ),
            )
            given = damper_table.get("positions", "midspan")
            positions = None if given == "midspan" else tuple(given)
        return Track(
            rail,
            support,
            resolved["bay"],
            damper,
            positions,
            resolved["bays_per_period"],
            resolved.get("name", "") or _track_name(resolved, support),
        )
    except ValueError as exc:  # the model's own checks, should the config's have missed one
        raise UserError(f"{where}: {exc}") from None


def _track_name(resolved: Mapping[str, Any], support: Support) -> str:
    pad = components.describe(resolved["pad"], support.pad)
    ballast = components.describe(resolved["ballast"], support.ballast)
    text = f"pad {pad}, ballast {ballast}, bay {resolved['bay']:g} m"
    return text + (", dampers" if resolved["damper"] != NO_DAMPER else "")


def track_to_config(track: Track) -> dict[str, Any]:
    """Plain SI table of a track; :func:`parse` of ``{"track": it}`` builds an equal track
    (every component, whatever its model: tables inline)."""
    out: dict[str, Any] = {}
    if track.name:
        out["name"] = track.name
    out["rail"] = components.rail_table(track.rail)
    out["pad"] = components.element_table(track.support.pad)
    out["sleeper"] = components.sleeper_table(track.support.sleeper)
    out["ballast"] = components.element_table(track.support.ballast)
    out["bay"] = float(track.sleeper_bay)
    out["bays_per_period"] = int(track.bays_per_period)
    if track.damper is None or not track.has_dampers:
        out["damper"] = NO_DAMPER
    else:
        out["damper"] = damper_to_config(track.damper, track.damper_positions)
    return out
