"""The ``[study.random]`` table: a Monte Carlo study of random tracks (layer 3).

::

    [study.random]
    realisations = 200             # per scenario
    seed = 1                       # realisation i draws from SeedSequence(seed).spawn(i+1)[i]
    bays = 40                      # length of the random zone [bays]
    force_bays = [20]              # bays where the force acts (default: the middle one)
    tdr = true                     # also each realisation's decay rate
    hanging_sleeper = 0.02         # probability of a hanging sleeper (no support)
    missing_damper = 0.05          # probability of a missing damper
    spacing = { distribution = "normal", std = "10 %" }
    pad.stiffness = { distribution = "lognormal", std = "20 %" }
    pad.loss_factor = { distribution = "uniform", mean = 0.25, std = 0.05 }
    sleeper.mass = { std = "5 kg" }
    ballast.stiffness = { distribution = "lognormal", std = "30 %" }
    ballast.loss_factor = { std = "10 %" }

A scatter's ``mean`` defaults to the regular track's value; ``std`` is a quantity in the
parameter's unit or a percentage of the mean; ``distribution`` is normal (default),
lognormal or uniform. :func:`parse_random` builds the
:class:`~trackdecay.study.settings.RandomSettings` and refuses a scatter that reaches
impossible values for any track of the grid (refused, not truncated:
:mod:`trackdecay.irregular.random_zone`); :func:`random_to_table` goes back.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from trackdecay.config.grid import Scenario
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
    shown,
)
from trackdecay.errors import UserError
from trackdecay.study.settings import MAX_REALISATIONS, RandomSettings

if TYPE_CHECKING:  # the random zone's model is imported by a study that has one
    from trackdecay.irregular.random_zone import Scatter

__all__ = ["RANDOM_KEYS", "parse_random", "random_to_table"]

RANDOM_KEYS = (
    "realisations",
    "seed",
    "bays",
    "force_bays",
    "tdr",
    "realisations_per_task",
    "hanging_sleeper",
    "missing_damper",
    "spacing",
    "pad",
    "sleeper",
    "ballast",
)
#: Scattered parameters: file path -> (RandomZone field, kind of its values).
SCATTERS: dict[tuple[str, ...], tuple[str, Kind]] = {
    ("spacing",): ("spacing", LENGTH),
    ("pad", "stiffness"): ("pad_stiffness", STIFFNESS),
    ("pad", "loss_factor"): ("pad_loss_factor", LOSS),
    ("sleeper", "mass"): ("sleeper_mass", MASS),
    ("ballast", "stiffness"): ("ballast_stiffness", STIFFNESS),
    ("ballast", "loss_factor"): ("ballast_loss_factor", LOSS),
}
_PROBABILITY = Kind("", "probability", "0.02", 0.0, 1.0, False)
_RELATIVE = Kind("", "relative standard deviation", '"10 %"', 0.0, 10.0, False)


def _scatter(value: object, where: str, kind: Kind) -> Scatter:
    from trackdecay.irregular.random_zone import DISTRIBUTIONS, Scatter

    table = as_table(value, where, '{ distribution = "normal", std = "10 %" }')
    check_keys(table, ["distribution", "mean", "std"], where)
    distribution = as_string(table.get("distribution", "normal"), f"{where}.distribution")
    as_string(distribution, f"{where}.distribution", DISTRIBUTIONS)
    if "std" not in table:
        raise UserError(f'{where}.std is missing; give a standard deviation, e.g. "10 %"')
    std_value = table["std"]
    relative = isinstance(std_value, str) and std_value.strip().endswith("%")
    std_kind = (
        _RELATIVE
        if relative
        else Kind(
            kind.unit, f"standard deviation ({kind.what})", kind.example, 0.0, math.inf, False
        )
    )
    std = parse_quantity(std_value, f"{where}.std", std_kind)
    mean = None
    if "mean" in table:
        mean = parse_quantity(table["mean"], f"{where}.mean", kind)
    return Scatter(distribution, std, mean, relative)  # type: ignore[arg-type]


def parse_random(value: object, scenarios: Sequence[Scenario]) -> RandomSettings:
    """The :class:`RandomSettings` of a ``[study.random]`` table, checked against every
    track of the grid.

    Raises
    ------
    UserError
        Naming the key, the value and what is accepted.
    """
    from trackdecay.irregular.random_zone import MAX_ZONE_BAYS, RandomZone

    where = "study.random"
    table = as_table(value, where, "a table ([study.random])")
    check_keys(table, RANDOM_KEYS, where)
    scatters: dict[str, Scatter] = {}
    for path, (field, kind) in SCATTERS.items():
        entry: Any = table
        for key in path[:-1]:
            entry = as_table(entry.get(key, {}), f"{where}.{key}", "a table of scatters")
            check_keys(entry, [p[-1] for p in SCATTERS if p[0] == key], f"{where}.{key}")
        if path[-1] in entry:
            scatters[field] = _scatter(entry[path[-1]], f"{where}.{'.'.join(path)}", kind)
    n_bays = as_integer(table.get("bays", 40), f"{where}.bays", 1, MAX_ZONE_BAYS)
    probabilities = {
        name: parse_quantity(table.get(key, 0.0), f"{where}.{key}", _PROBABILITY)
        for key, name in (
            ("hanging_sleeper", "hanging_probability"),
            ("missing_damper", "missing_damper_probability"),
        )
    }
    zone = RandomZone(n_bays, **scatters, **probabilities)  # type: ignore[arg-type]
    bays = table.get("force_bays", [n_bays // 2])
    bay_list = bays if isinstance(bays, list) else [bays]
    if not bay_list:
        raise UserError(f"{where}.force_bays is empty; give bays of the zone in 0..{n_bays - 1}")
    force_bays = tuple(
        as_integer(b, f"{where}.force_bays[{j}]", 0, n_bays - 1) for j, b in enumerate(bay_list)
    )
    if len(set(force_bays)) != len(force_bays):
        raise UserError(f"{where}.force_bays = {shown(bays)} repeats a bay")
    tdr = table.get("tdr", True)
    if not isinstance(tdr, bool):
        raise UserError(f"{where}.tdr = {shown(tdr)} must be true or false")
    try:
        settings = RandomSettings(
            zone=zone,
            realisations=as_integer(
                table.get("realisations", 100), f"{where}.realisations", 1, MAX_REALISATIONS
            ),
            seed=as_integer(table.get("seed", 0), f"{where}.seed", 0, 2**63 - 1),
            force_bays=force_bays,
            tdr=tdr,
            realisations_per_task=as_integer(
                table.get("realisations_per_task", 0),
                f"{where}.realisations_per_task",
                0,
                MAX_REALISATIONS,
            ),
        )
    except ValueError as exc:
        raise UserError(f"{where}: {exc}") from None
    for scenario in scenarios:
        try:
            zone.check(scenario.track)
        except ValueError as exc:
            on = f" (scenario {scenario.label})" if scenario.coords else ""
            raise UserError(f"{where}.{exc}{on}") from None
    return settings


def random_to_table(settings: RandomSettings) -> dict[str, Any]:
    """Plain data of a ``[study.random]`` table that :func:`parse_random` reads back."""
    zone = settings.zone
    out: dict[str, Any] = {
        "realisations": settings.realisations,
        "seed": settings.seed,
        "bays": zone.n_bays,
        "force_bays": list(settings.force_bays),
        "tdr": settings.tdr,
        "realisations_per_task": settings.realisations_per_task,
        "hanging_sleeper": zone.hanging_probability,
        "missing_damper": zone.missing_damper_probability,
    }
    for path, (field, _) in SCATTERS.items():
        scatter: Scatter | None = getattr(zone, field)
        if scatter is None:
            continue
        entry: dict[str, Any] = {
            "distribution": scatter.distribution,
            "std": _percent(scatter.std) if scatter.relative else scatter.std,
        }
        if scatter.mean is not None:
            entry["mean"] = scatter.mean
        holder = out
        for key in path[:-1]:
            holder = holder.setdefault(key, {})
        holder[path[-1]] = entry
    return out


def _percent(fraction: float) -> str:
    """``fraction`` as the shortest percentage that reads back to it exactly."""
    for digits in range(1, 18):
        text = repr(float(f"{fraction * 100:.{digits}g}"))
        if float(text) / 100 == fraction:
            return f"{text} %"
    return f"{fraction * 100!r} %"
