"""Design a rail damper for the track(s) of a study file: optimised masses, stiffnesses and
loss factors at each mass budget, the mass-vs-objective front, robust over the file's grid.

STUDY.toml is a study file (see 'trackdecay init'); every track of its grid is designed for
(e.g. pad stiffness 60-300 MN/m for a design robust to pad ageing). Its damper, if it has
one, is the reference the design is compared with (else the reference study's damper), and
its damper positions are kept. A [design] table sets the budgets, stages, objective, bounds
and search (options below override it); the [study] table's TDR settings are used for the
final evaluation. Writes into DIR (default: <STUDY>-design/):

    summary.json          per budget: mass_kg_per_bay, the objective, a_weighted_change_db
                          (rail-radiated, the a_weighted objective), the total pass-by
                          change a_weighted_total_change_db and the rail-only
                          a_weighted_rail_change_db as 'trackdecay noise' gives them, the
                          stages, the reference damper's values on the same tracks, search
                          statistics, the STARDAMP-style estimate and its error, the
                          sensitivity table
    front.csv, front.png  the mass-vs-objective front (and SVG)
    tdr.csv, tdr.png      TDR without dampers / with the reference damper / with the designs
    sensitivity.csv       objective change for -10 % / +10 % on every design quantity
    designs/*.toml        the best design at each budget, as a study file for 'trackdecay run'

Objectives: a_weighted (default; rail-radiated sound), pass_by (the total pass-by rolling
noise, CNOSSOS-EU track + vehicle terms, for the vehicle and track of [design.pass_by] or the
options below), tdr_gain, least_mass. Whatever the objective, each design reports the total
pass-by change beside the rail-only one.

Example:

    trackdecay design mytrack.toml -o mytrack-design --mass 3kg,5kg,7.164kg --stages 2
    trackdecay design mytrack.toml --objective pass_by --track M/S --speed "160 km/h"
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import time
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING

from trackdecay.commands._choices import AGGREGATES, LAYOUTS, MAX_STAGES, OBJECTIVES
from trackdecay.errors import UserError

if TYPE_CHECKING:
    from trackdecay.design.table import DesignRequest
    from trackdecay.model import Track
    from trackdecay.noise.pass_by import PassBySettings

NAME = "design"
HELP = "design a rail damper: optimised stages, mass vs noise-reduction front, robust design"
ORDER = 45


def register(parser: argparse.ArgumentParser) -> None:
    from trackdecay.commands.noise import add_pass_by_options

    parser.add_argument("study", metavar="STUDY.toml", help="the study file (track grid)")
    parser.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="DIR",
        help="output folder (default <STUDY>-design/)",
    )
    parser.add_argument(
        "--mass",
        default=None,
        metavar="M[,M...]",
        help="damper mass budgets per sleeper bay, e.g. 7.164kg or 3kg,5kg (plain numbers: kg; "
        "default [design] mass, else the reference damper's mass per bay)",
    )
    parser.add_argument(
        "--stages", type=int, default=None, help=f"number of masses, 1-{MAX_STAGES} (default 2)"
    )
    parser.add_argument("--layout", choices=LAYOUTS, default=None, help="default chain")
    parser.add_argument(
        "--objective",
        choices=tuple(OBJECTIVES),
        default=None,
        help="default a_weighted (rail-radiated noise); pass_by: the total pass-by rolling "
        "noise (CNOSSOS-EU, the vehicle and track options below)",
    )
    parser.add_argument(
        "--aggregate", choices=tuple(AGGREGATES), default=None, help="over the tracks; default mean"
    )
    parser.add_argument("--seed", type=int, default=None, help="seed of the search (default 0)")
    parser.add_argument(
        "--spectrum", default=None, metavar="CSV", help="rail vibration level, band_hz,level_db"
    )
    add_pass_by_options(parser, overrides="[design.pass_by]")
    parser.add_argument("--force", action="store_true", help="replace a non-empty DIR")
    parser.add_argument("--no-figures", action="store_true", help="skip front.png and tdr.png")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _budgets(text: str) -> tuple[float, ...]:
    from trackdecay.design.table import parse_budgets

    items: list[object] = []
    for part in text.split(","):
        part = part.strip()
        try:
            items.append(float(part))
        except ValueError:
            items.append(part)
    return parse_budgets(items, "--mass")


def _check_position_range(bounds: tuple[float, float], tracks: list[Track]) -> None:
    """A searched damper position range must lie inside one bay, clear of the supports."""
    from trackdecay.config import MIN_DAMPER_CLEARANCE

    low, high = bounds
    for track in tracks:
        bay, c = track.sleeper_bay, MIN_DAMPER_CLEARANCE
        first = math.floor(low / bay)
        inside = first == math.floor(high / bay) and 0 <= first < track.bays_per_period
        if not inside or low - first * bay < c or (first + 1) * bay - high < c:
            raise UserError(
                f"design.position = {low:.6g}-{high:.6g} m is out of range; accepted: a range "
                f"inside one bay, at least {c * 1000:g} mm from its supports (the bay is "
                f"{bay:g} m: e.g. {c:g}-{bay / 2:g} m)"
            )


def _mean(values: object) -> float:
    import numpy as np

    return float(np.mean(values))  # type: ignore[call-overload]


def _pass_by(request: DesignRequest, args: argparse.Namespace) -> PassBySettings:
    """``[design.pass_by]`` with the options given on the command line over it."""
    from trackdecay.config.pass_by import KEYS, build_pass_by, cli_values, parse_pass_by
    from trackdecay.design.table import check_rail_share

    given = parse_pass_by(cli_values(args))
    if not given:
        return request.pass_by
    fields = request.pass_by.keywords()
    if "roughness" not in given and {"rail_roughness", "wheel_roughness"} & set(given):
        fields["roughness"] = None  # the classes given replace the file's combined spectrum
    fields.update(given)
    names = {key: None if key in given else "design.pass_by" for key in KEYS}
    settings = build_pass_by(fields, names)
    check_rail_share(settings, request.bands, "design.pass_by.rail_share")
    return settings


def run(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from trackdecay import config
    from trackdecay.design import TdrSettings, design_damper, files, table
    from trackdecay.presets import RAIL_DAMPER
    from trackdecay.report import check_output_dir

    path = Path(args.study)
    study = config.load(path)
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    request = table.parse_design(raw.get("design", {}), base=path.parent)
    if args.mass is not None:
        request = replace(request, budgets=_budgets(args.mass))
    if args.stages is not None:
        if not 1 <= args.stages <= MAX_STAGES:
            raise UserError(
                f"--stages {args.stages} is out of range; an integer in [1, {MAX_STAGES}]"
            )
        request = replace(request, stages=args.stages)
    for name in ("layout", "objective", "aggregate", "seed"):
        if getattr(args, name) is not None:
            request = replace(request, **{name: getattr(args, name)})
    if request.seed < 0:
        raise UserError(f"--seed {request.seed} must be >= 0")
    request = replace(request, pass_by=_pass_by(request, args))
    spectrum_path = Path(args.spectrum) if args.spectrum else request.spectrum
    damper_axes = [a.name for a in study.axes if a.name.split(".")[0] == "damper"]
    if damper_axes:
        raise UserError(
            f"{path}: track.{damper_axes[0]} is a grid axis; the design replaces the damper, so "
            "give one damper (the reference to compare with) or 'none'"
        )
    out = args.output or f"{path.stem}-design"
    check_output_dir(out, args.force)  # fail before computing
    if not args.no_figures and importlib.util.find_spec("matplotlib") is None:
        raise UserError(
            "trackdecay design draws figures and needs matplotlib: pip install 'trackdecay[plot]' "
            "(or --no-figures)"
        )
    spectrum = None if spectrum_path is None else table.read_spectrum(spectrum_path, request.bands)
    tracks = [s.track for s in study.scenarios]
    if request.bounds.position is not None:
        _check_position_range(request.bounds.position, tracks)
    first = tracks[0]
    reference = first.damper if first.damper is not None and first.has_dampers else RAIL_DAMPER
    budgets = request.budgets
    if budgets is None:  # the reference damper's mass per bay
        count = len(first.damper_positions or ()) if first.has_dampers else first.bays_per_period
        budgets = (reference.total_mass * count / first.bays_per_period,)
    s = study.settings
    settings = TdrSettings(s.points_per_band, s.partition_extent_bays, s.method)
    start = time.perf_counter()
    try:
        result = design_damper(
            tracks,
            budgets,
            stages=request.stages,
            bounds=request.bounds,
            objective=request.objective,
            seed=request.seed,
            layout=request.layout,
            aggregate=request.aggregate,
            force_positions=request.force_positions,
            bands=request.bands,
            target_bands=request.target_bands,
            rail_vibration_level=spectrum,
            reference=reference,
            search=request.search,
            settings=settings,
            progress=not args.no_progress,
            pass_by=request.pass_by,
        )
    except UserError:
        raise
    except ValueError as exc:  # the inputs, checked by the design before it computes
        raise UserError(f"{path}: {exc}") from None
    try:
        files.write_outputs(result, out, study=study, force=args.force, figures=not args.no_figures)
    except OSError as exc:
        raise UserError(f"cannot write {out!r}: {exc.strerror or exc}") from exc
    elapsed = time.perf_counter() - start
    unit = result.objective.unit
    print(f"trackdecay design: wrote {out}/ in {elapsed:.1f} s ({result.objective.description})")
    if result.without_feasible is not None:
        met = [
            label
            for label, ok in zip(result.track_labels, result.without_feasible, strict=True)
            if ok
        ]
        if result.objective.minimises_mass and met:
            print(f"  without dampers {', '.join(met)} already meet the constraints")
    ref = result.reference
    noise = "A-weighted pass-by total / rail-only change"
    if ref is not None:
        print(
            f"  reference damper  {ref.mass_per_bay:7.3f} kg/bay  objective {ref.value:8.2f} {unit}"
            f"  {noise} {_mean(ref.pass_by_total):+.2f} / {_mean(ref.pass_by_rail):+.2f} dB"
        )
    for d in result.designs:
        flag = "" if d.evaluated.feasible else "  (constraints not met)"
        e = d.evaluated
        print(
            f"  budget {d.budget:7.3f} kg/bay  objective {d.value:8.2f} {unit}  {noise} "
            f"{_mean(e.pass_by_total):+.2f} / {_mean(e.pass_by_rail):+.2f} dB  natural "
            f"frequencies {', '.join(f'{f:.0f}' for f in d.damper.natural_frequencies())} Hz{flag}"
        )
    sys.stdout.flush()
    return 0
