"""Fit a track model to measurements: decay rates (EN 15461) and receptances.

TRACK.toml holds the [track] tables that 'trackdecay run' reads (the fixed values and the
start values of the free ones) and an optional [fit] table (free parameters, bounds in
units, shared or per-measurement parameters, weights, settings, per-measurement tracks).

    trackdecay fit TRACK.toml --tdr MEASURED.csv -o DIR
    trackdecay fit TRACK.toml --tdr tdr.csv --receptance frf.csv --free pad.stiffness,\\
        pad.loss_factor,ballast.stiffness,ballast.loss_factor -o DIR --seed 1

MEASURED.csv: band_hz,tdr_db_per_m (one measurement), or with a leading measurement column
(several); optional std_db (standard deviation of 10 lg DR [dB]), weight, suitable,
far_field_drop_db. The CSV that 'trackdecay en15461' writes is read as it is; bands it flags
unsuitable are left out (--include-unsuitable keeps them).

FRF.csv: frequency_hz,real,imag or frequency_hz,magnitude (optional leading measurement
column, std_db, weight), after a line such as '# quantity: mobility' naming the quantity
(receptance m/N, mobility m/(N s), accelerance m/(N s^2)), or with --quantity.

By default the model side of a decay rate is the EN 15461 virtual measurement of the model
track (29 positions of its bay, band levels, the Δx weights: like with like); --model paper
uses the reference study's TDR. Writes into DIR:

    fit.toml                  the fitted track as a study file ('trackdecay run' reads it)
    fit-<label>.toml          per measurement, when the fitted tracks differ
    parameters.csv            name,value,unit,std,lower,upper,at_bound, ...
    correlation.csv           correlation matrix of the fitted parameters
    residuals.csv             measurement,band_hz,measured_db_per_m,fitted_db_per_m,
                              residual_db, ...
    receptance_residuals.csv  per frequency line, levels in dB re 1 m/N
    summary.json              rms_db, evaluations, seconds, message, flags, notes, ...
    fit.png, fit.svg          measured against fitted, residuals below
    index.html, index.md      the report page: parameters, correlations, warnings, figure,
                              residuals, settings, how to reproduce (--no-report skips it)

Bad input (unknown parameter, bounds that exclude the start, empty or malformed CSV, NaN,
fewer bands than free parameters, unknown quantity) exits with status 2 and one line,
before anything is computed or written.
"""

from __future__ import annotations

import argparse
import importlib.util
import shlex
import sys
from pathlib import Path

from trackdecay.commands._common import position_arg
from trackdecay.errors import UserError

NAME = "fit"
HELP = "fit track parameters to measured decay rates and receptances, with uncertainties"
ORDER = 35


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("track", metavar="TRACK.toml", help="study file: [track] and [fit]")
    data = parser.add_argument_group("measurements")
    data.add_argument(
        "--tdr",
        action="append",
        default=[],
        metavar="MEASURED.csv",
        help="measured decay rates per band (repeatable)",
    )
    data.add_argument(
        "--receptance",
        action="append",
        default=[],
        metavar="FRF.csv",
        help="measured point receptance, mobility or accelerance (repeatable)",
    )
    data.add_argument(
        "--quantity",
        choices=["receptance", "mobility", "accelerance"],
        default=None,
        help="quantity of FRF.csv files without a '# quantity: ...' line",
    )
    data.add_argument(
        "--phase", action="store_true", default=None, help="fit the phase of complex FRFs too"
    )
    data.add_argument(
        "--position",
        type=position_arg,
        default=None,
        help="force (response point) position: midspan (default), above_sleeper or a "
        'distance from a support (in m, or with a unit: "136 mm")',
    )
    data.add_argument(
        "--include-unsuitable",
        action="store_true",
        default=None,
        help="keep bands the measurement flags unsuitable (EN 15461)",
    )
    how = parser.add_argument_group("fit")
    how.add_argument(
        "--free",
        default=None,
        metavar="a,b,...",
        help="free parameters by study-file path (default: fit.free, else pad and ballast "
        "stiffness and loss factor)",
    )
    how.add_argument(
        "--model",
        choices=["en15461", "paper"],
        default=None,
        help="model side of decay rates: EN 15461 virtual measurement (default) or the "
        "paper-style TDR",
    )
    how.add_argument("--seed", type=int, default=None, help="seed of the global search (default 0)")
    how.add_argument(
        "--quick",
        action="store_true",
        help="cheap settings (small search, 4 lines per band): a preview, not converged",
    )
    out = parser.add_argument_group("output")
    out.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    out.add_argument("--force", action="store_true", help="replace DIR if it is not empty")
    out.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    out.add_argument(
        "--no-report", action="store_true", help="skip the report page (index.html, index.md)"
    )


def run(args: argparse.Namespace) -> int:
    from trackdecay.calibration import build_problem, fitfile, measured, outputs, solve
    from trackdecay.calibration.data import Data
    from trackdecay.calibration.settings import FitSettings
    from trackdecay.io import check_output_folder

    check_output_folder(args.output)  # before anything is computed
    outputs.check_output_dir(args.output, args.force)
    if not args.tdr and not args.receptance:
        raise UserError("give the measurements: --tdr MEASURED.csv and/or --receptance FRF.csv")
    if importlib.util.find_spec("matplotlib") is None:
        raise UserError(
            "trackdecay fit draws fit.png and needs matplotlib: pip install 'trackdecay[plot]'"
        )
    study = fitfile.load_fit_file(args.track)
    options = study.options
    position = options.position if args.position is None else args.position
    phase = options.phase if args.phase is None else args.phase
    quantity = args.quantity or options.quantity
    items: list[Data] = []
    for path in args.tdr:
        items += measured.read_decay_rates(path, position)
    for path in args.receptance:
        items += measured.read_response(path, quantity, phase, position)
    items = fitfile.within_ranges(items, options.receptance_range, options.band_range)
    items = fitfile.apply_weights(items, options.weights)
    labels = list(dict.fromkeys(item.measurement for item in items))
    tracks = fitfile.measurement_tracks(study, labels)
    free = options.free
    if args.free is not None:
        free = [name.strip() for name in args.free.split(",")]
        if not all(free):
            raise UserError(f"--free {args.free!r} has an empty parameter name")
    include = options.include_unsuitable if args.include_unsuitable is None else True
    try:
        problem = build_problem(
            tracks,
            items,
            free,
            options.bounds,
            options.shared,
            args.model or options.model,  # type: ignore[arg-type]
            include,
        )
    except ValueError as exc:
        raise UserError(str(exc)) from None
    settings = FitSettings.quick() if args.quick else options.settings
    seed = options.seed if args.seed is None else args.seed
    result = solve(problem, settings, seed, progress=not args.no_progress)
    try:
        names = outputs.write_outputs(
            result,
            args.output,
            force=args.force,
            report=not args.no_report,
            title=Path(args.track).name,
            command=command_line(args, seed),
        )
    except OSError as exc:
        raise UserError(f"cannot write {args.output!r}: {exc.strerror or exc}") from exc
    print(result.summary())
    print(
        f"trackdecay fit: wrote {Path(args.output)}/ ({', '.join(names)}) in "
        f"{result.seconds:.1f} s, {result.evaluations} evaluations",
        file=sys.stdout,
    )
    return 0


def command_line(args: argparse.Namespace, seed: int) -> str:
    """The command line of this fit, with the seed it used (for the report page)."""
    words = ["trackdecay", NAME, args.track]
    for path in args.tdr:
        words += ["--tdr", path]
    for path in args.receptance:
        words += ["--receptance", path]
    for flag, value in (
        ("--quantity", args.quantity),
        ("--position", args.position),
        ("--free", args.free),
        ("--model", args.model),
    ):
        if value is not None:
            words += [flag, f"{value}"]
    words += [
        flag
        for flag, on in (
            ("--phase", args.phase),
            ("--include-unsuitable", args.include_unsuitable),
            ("--quick", args.quick),
        )
        if on
    ]
    words += ["--seed", str(seed), "-o", args.output]
    return shlex.join(words)
