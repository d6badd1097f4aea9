"""The ``[design]`` table of a study file and the rail vibration spectrum CSV (layer 3).

::

    [design]
    mass = ["3 kg", "5 kg", "7.164 kg"]   # damper mass budgets per sleeper bay
    stages = 2                            # 1 to 3 masses
    layout = "chain"                      # or "parallel": single-stage absorbers side by side
    objective = "a_weighted"              # or "pass_by", "tdr_gain", "least_mass"
    aggregate = "mean"                    # robust design over the grid's tracks: or "worst"
    force_positions = ["midspan"]         # the objective is their mean
    bands = { min = "100 Hz", max = "2000 Hz" }        # 50-5000 Hz
    target_bands = { min = "400 Hz", max = "1000 Hz" }  # tdr_gain only (default: all)
    spectrum = "rail_vibration.csv"       # band_hz,level_db; default flat
    stiffness = { min = "1 MN/m", max = "1000 MN/m" }
    loss_factor = { min = 0.02, max = 1.0 }
    min_mass_fraction = "5 %"             # smallest stage, of the damper's mass
    position = "fixed"                    # or { min = "50 mm", max = "272 mm" }
    min_resonance = "100 Hz"              # optional
    seed = 0
    [design.search]                       # the inner loop
    population = 8
    generations = 60
    tolerance = 0.005                     # objective spread that ends the global stage
    points_per_band = 8
    [design.pass_by]                      # vehicle, track, roughness of the pass-by change
    speed = "130 km/h"                    # (the "pass_by" objective, and reported always;
    track_class = "M/M"                   #  keys: trackdecay.config.pass_by)
    wheel_diameter = "920 mm"
    rail_roughness = "M"
    wheel_roughness = "n"
    rail_share = 1.0                      # or one per design band

Every value is checked here; a problem raises :class:`trackdecay.errors.UserError` naming the
field, the value and what is accepted.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from trackdecay.bands import NOMINAL, Bands, third_octave_bands
from trackdecay.config import FREQUENCY, LENGTH, STIFFNESS, Kind, parse_quantity
from trackdecay.config.pass_by import KEYS as PASS_BY_KEYS
from trackdecay.config.pass_by import build_pass_by, parse_pass_by
from trackdecay.config.positions import parse_positions
from trackdecay.config.quantities import (
    as_integer,
    as_string,
    as_table,
    check_keys,
    nominal_band,
    shown,
)
from trackdecay.design.inputs import MAX_BUDGETS
from trackdecay.design.objectives import AGGREGATES, DEFAULT_OBJECTIVE, OBJECTIVES
from trackdecay.design.result import SearchSettings
from trackdecay.design.space import (
    DEFAULT_LOSS_FACTOR,
    DEFAULT_MIN_MASS_FRACTION,
    DEFAULT_STIFFNESS,
    LAYOUTS,
    MAX_STAGES,
    DesignBounds,
)
from trackdecay.errors import UserError
from trackdecay.model import MAX_LOSS_FACTOR
from trackdecay.noise.settings import PassBySettings
from trackdecay.response import Position

KEYS = (
    "mass",
    "stages",
    "layout",
    "objective",
    "aggregate",
    "force_positions",
    "bands",
    "target_bands",
    "spectrum",
    "stiffness",
    "loss_factor",
    "min_mass_fraction",
    "position",
    "min_resonance",
    "seed",
    "search",
    "pass_by",
)
SEARCH_KEYS = ("population", "generations", "tolerance", "points_per_band", "polish_evaluations")
#: Plausible damper mass budgets per bay [kg].
MAX_BUDGET = 100.0
#: Design bands allowed [Hz].
BAND_RANGE = (50.0, 5000.0)
BUDGET = Kind("kg", "mass per sleeper bay", '"7.164 kg"', 0.0, MAX_BUDGET)
LOSS = Kind("", "loss factor", "0.35", 0.0, MAX_LOSS_FACTOR)
FRACTION = Kind("", "fraction", '"5 %"', 0.0, 1.0)
#: Most force positions of a design (the objective is their mean: each is a solve).
MAX_FORCE_POSITIONS = 10


@dataclass(frozen=True)
class DesignRequest:
    """A parsed ``[design]`` table (the arguments of :func:`trackdecay.design_damper`)."""

    budgets: tuple[float, ...] | None
    """Mass budgets per bay [kg]; ``None``: not given (the reference damper's mass)."""
    stages: int
    layout: str
    objective: str
    aggregate: str
    force_positions: tuple[Position, ...]
    bands: Bands
    target_bands: tuple[float, ...] | None
    spectrum: Path | None
    bounds: DesignBounds
    seed: int
    search: SearchSettings
    pass_by: PassBySettings
    """Vehicle, track and roughness of the pass-by change (``[design.pass_by]``)."""


def parse_budgets(value: object, where: str = "design.mass") -> tuple[float, ...]:
    """Mass budgets per bay [kg], ascending: one quantity or a list of them."""
    items = value if isinstance(value, list) else [value]
    if not items or len(items) > MAX_BUDGETS:
        raise UserError(f"{where} must give 1 to {MAX_BUDGETS} mass budgets, got {len(items)}")
    budgets = [
        parse_quantity(item, f"{where}[{j}]" if isinstance(value, list) else where, BUDGET)
        for j, item in enumerate(items)
    ]
    if len(set(budgets)) != len(budgets):
        raise UserError(f"{where} = {shown(value)} repeats a budget")
    return tuple(sorted(budgets))


def _range(value: object, where: str, kind: Kind, example: str) -> tuple[float, float]:
    """``(min, max)`` of a table ``{ min = ..., max = ... }`` of quantities of ``kind``."""
    return _pair(value, where, example, lambda item, key: parse_quantity(item, key, kind))


def _bands(value: object, where: str) -> tuple[float, float]:
    """``(min, max)`` nominal band centres [Hz] within :data:`BAND_RANGE`."""
    example = '{ min = "100 Hz", max = "2000 Hz" }'
    return _pair(value, where, example, lambda item, key: nominal_band(item, key, *BAND_RANGE))


def _pair(
    value: object, where: str, example: str, read: Callable[[object, str], float]
) -> tuple[float, float]:
    """``(min, max)`` of a table ``{ min = ..., max = ... }``, each ``read(item, key path)``."""
    table = as_table(value, where, f"a table, e.g. {example}")
    check_keys(table, ("min", "max"), where)
    if "min" not in table or "max" not in table:
        raise UserError(f"{where} needs both min and max, e.g. {example}")
    low = read(table["min"], f"{where}.min")
    high = read(table["max"], f"{where}.max")
    if high < low:
        raise UserError(f"{where}.max = {shown(table['max'])} is below {where}.min")
    return low, high


def parse_design(table: object, base: Path = Path(), where: str = "design") -> DesignRequest:
    """Check a ``[design]`` table; relative paths (``spectrum``) are taken from ``base``."""
    given = as_table(table, where, 'a table, e.g. [design] mass = "7.164 kg"')
    check_keys(given, KEYS, where)
    budgets = parse_budgets(given["mass"], f"{where}.mass") if "mass" in given else None
    stages = as_integer(given.get("stages", 2), f"{where}.stages", 1, MAX_STAGES)
    layout = as_string(given.get("layout", "chain"), f"{where}.layout", LAYOUTS)
    objective = as_string(
        given.get("objective", DEFAULT_OBJECTIVE), f"{where}.objective", tuple(OBJECTIVES)
    )
    aggregate = as_string(given.get("aggregate", "mean"), f"{where}.aggregate", tuple(AGGREGATES))
    positions = parse_positions(
        given.get("force_positions", ["midspan"]), f"{where}.force_positions", MAX_FORCE_POSITIONS
    )
    low, high = _bands(given.get("bands", {"min": 100.0, "max": 2000.0}), f"{where}.bands")
    bands = third_octave_bands(low, high)
    target = None
    if "target_bands" in given:
        t_low, t_high = _bands(given["target_bands"], f"{where}.target_bands")
        if t_low < low or t_high > high:
            raise UserError(
                f"{where}.target_bands ({t_low:g}-{t_high:g} Hz) must lie within "
                f"{where}.bands ({low:g}-{high:g} Hz)"
            )
        target = tuple(float(n) for n in bands.nominal if t_low <= n <= t_high)
    spectrum = None
    if "spectrum" in given:
        text = given["spectrum"]
        if not isinstance(text, str) or not text.strip():
            raise UserError(f"{where}.spectrum = {shown(text)} must be the path of a CSV file")
        spectrum = Path(text) if Path(text).is_absolute() else base / text
    stiffness = DEFAULT_STIFFNESS
    if "stiffness" in given:
        example = '{ min = "1 MN/m", max = "1000 MN/m" }'
        stiffness = _range(given["stiffness"], f"{where}.stiffness", STIFFNESS, example)
    loss = DEFAULT_LOSS_FACTOR
    if "loss_factor" in given:
        loss = _range(given["loss_factor"], f"{where}.loss_factor", LOSS, "{ min = 0.02, max = 1 }")
    fraction = DEFAULT_MIN_MASS_FRACTION
    if "min_mass_fraction" in given:
        fraction = parse_quantity(
            given["min_mass_fraction"], f"{where}.min_mass_fraction", FRACTION
        )
        if fraction * stages >= 1 or fraction >= 1:
            raise UserError(
                f"{where}.min_mass_fraction = {shown(given['min_mass_fraction'])} leaves no room "
                f"for {stages} stages; accepted: a fraction in (0, {1 / stages:g})"
            )
    position = None
    if "position" in given and given["position"] != "fixed":
        example = '{ min = "50 mm", max = "272 mm" } or "fixed"'
        if isinstance(given["position"], str):
            raise UserError(f"{where}.position = {shown(given['position'])}; accepted: {example}")
        position = _range(given["position"], f"{where}.position", LENGTH, example)
    resonance = None
    if "min_resonance" in given:
        resonance = parse_quantity(given["min_resonance"], f"{where}.min_resonance", FREQUENCY)
    seed = as_integer(given.get("seed", 0), f"{where}.seed", 0, 2**32 - 1)
    search = _search(given.get("search", {}), f"{where}.search")
    pass_by_where = f"{where}.pass_by"
    pass_by_table = as_table(
        given.get("pass_by", {}), pass_by_where, 'a table, e.g. { speed = "130 km/h" }'
    )
    fields = parse_pass_by(pass_by_table, pass_by_where, base)
    pass_by = build_pass_by(fields, dict.fromkeys(PASS_BY_KEYS, pass_by_where))
    check_rail_share(pass_by, bands, f"{pass_by_where}.rail_share")
    try:
        bounds = DesignBounds(stiffness, loss, fraction, position, resonance)
    except ValueError as exc:
        raise UserError(f"{where}: {exc}") from None
    return DesignRequest(
        budgets=budgets,
        stages=stages,
        layout=layout,
        objective=objective,
        aggregate=aggregate,
        force_positions=positions,
        bands=bands,
        target_bands=target,
        spectrum=spectrum,
        bounds=bounds,
        seed=seed,
        search=search,
        pass_by=pass_by,
    )


def check_rail_share(pass_by: PassBySettings, bands: Bands, where: str) -> None:
    """A per-band rail share needs one value per design band."""
    share = pass_by.rail_share
    if isinstance(share, tuple) and len(share) != len(bands):
        raise UserError(
            f"{where} gives {len(share)} values; accepted: one number or one per design band "
            f"({len(bands)} bands, {bands.nominal[0]:g}-{bands.nominal[-1]:g} Hz)"
        )


def _search(value: object, where: str) -> SearchSettings:
    table = as_table(value, where, "a table, e.g. { population = 8, generations = 60 }")
    check_keys(table, SEARCH_KEYS, where)
    defaults = SearchSettings()
    polish = table.get("polish_evaluations", defaults.polish_evaluations)
    tolerance = table.get("tolerance", defaults.tolerance)
    if (
        isinstance(tolerance, bool)
        or not isinstance(tolerance, (int, float))
        or not (0 <= tolerance <= 10 and math.isfinite(tolerance))
    ):
        raise UserError(
            f"{where}.tolerance = {shown(tolerance)} is out of range; a number in [0, 10]"
        )
    return SearchSettings(
        population=as_integer(
            table.get("population", defaults.population), f"{where}.population", 1, 100
        ),
        generations=as_integer(
            table.get("generations", defaults.generations), f"{where}.generations", 1, 10_000
        ),
        tolerance=float(tolerance),
        polish_evaluations=None
        if polish is None
        else as_integer(polish, f"{where}.polish_evaluations", 0, 100_000),
        points_per_band=as_integer(
            table.get("points_per_band", defaults.points_per_band),
            f"{where}.points_per_band",
            1,
            256,
        ),
    )


def read_spectrum(path: Path, bands: Bands) -> NDArray[np.float64]:
    """Rail vibration level per design band [dB] from a CSV ``band_hz,level_db``.

    Every design band must be in the file (other bands are ignored); band values are nominal
    one-third-octave centres.

    Returns
    -------
    ndarray of float, shape (n_band,)
    """
    where = f"spectrum {str(path)!r}"
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(f"{where} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"{where} cannot be read: {exc}") from None
    rows = list(csv.reader(line for line in text.splitlines() if line.strip()))
    if not rows or [c.strip() for c in rows[0]] != ["band_hz", "level_db"]:
        raise UserError(f"{where} must start with the header band_hz,level_db")
    levels: dict[float, float] = {}
    for number, row in enumerate(rows[1:], start=2):
        try:
            band, level = (float(c) for c in row)
        except ValueError:
            raise UserError(
                f"{where} line {number}: {','.join(row)!r} is not two numbers"
            ) from None
        if band not in NOMINAL or not math.isfinite(level):
            raise UserError(
                f"{where} line {number}: band {band:g} Hz must be a nominal one-third-octave "
                "centre and the level a finite number in dB"
            )
        if band in levels:
            raise UserError(f"{where} line {number}: band {band:g} Hz given twice")
        levels[band] = level
    missing = [f"{b:g}" for b in bands.nominal if float(b) not in levels]
    if missing:
        raise UserError(f"{where} has no level for the design bands {', '.join(missing)} Hz")
    return np.array([levels[float(b)] for b in bands.nominal], dtype=np.float64)
