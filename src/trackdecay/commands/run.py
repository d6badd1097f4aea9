"""Run a study file: your own track(s), the same tables, figures and report as the paper.

STUDY.toml describes a track and a study (write a commented example with 'trackdecay init');
any track parameter given as a list is an axis of the scenario grid. Writes into DIR
(default: <STUDY>-results/):

    results.nc           the whole study as one xarray Dataset (NetCDF-4)
    csv/<variable>.csv   every result as a tidy table (one row per point)
    report/index.html    the HTML report with its tables/, figures/ and data/
    study.toml           the study as resolved (SI units, presets spelt out)
    cache/               one file per finished scenario
    samples.zarr/        a Monte Carlo study's realisations, written as they finish
    trackdecay-run.json  the study file that made the folder, checksums of every file

Re-running an unchanged study reuses every finished scenario (and group of realisations);
an interrupted run keeps what it had finished; a damaged or missing file is rebuilt from
the cache. A folder made from another study file is refused without --force, and one
folder is written by one run at a time. With --workers auto the tasks run in this process
when they are quick, on worker processes forked from it (one per core) when they take up to
20 s, on a local Dask cluster on every core beyond; --workers N: on N local Dask workers;
--workers 1: in this process; --scheduler ADDRESS: on an existing Dask cluster. Example:

    trackdecay init mytrack.toml
    trackdecay run mytrack.toml -o mytrack-results
    trackdecay run docs/random.toml -o random-results --workers 2
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

from trackdecay.commands._common import numpy_only_xarray
from trackdecay.errors import UserError
from trackdecay.scaleout import AUTO_MIN_SECONDS, AUTO_MIN_TASKS, PROCESS_MIN_SECONDS, Workers

NAME = "run"
HELP = "run a study file (TOML): grid of tracks -> NetCDF, CSV, figures, HTML report"
ORDER = 3


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study", metavar="STUDY.toml", help="the study file")
    parser.add_argument(
        "-o",
        "--output",
        default=None,
        metavar="DIR",
        help="output folder (default: <STUDY>-results/ in the current folder)",
    )
    parser.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty folder not made by 'trackdecay run', or over the results "
        "of another study file; rewrite an up-to-date run",
    )
    parser.add_argument("--no-report", action="store_true", help="skip the HTML report")
    parser.add_argument(
        "--workers",
        default="auto",
        type=_workers,
        metavar="N",
        help="worker processes of a local Dask cluster; 1: no cluster, in this process; "
        "auto (default): every core - processes forked from this one when the tasks would "
        f"take {PROCESS_MIN_SECONDS:g}-{AUTO_MIN_SECONDS:g} s in this process (timed on "
        f"the first two), a local Dask cluster when they would take longer (and there are "
        f"at least {AUTO_MIN_TASKS})",
    )
    parser.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="compute on an existing Dask cluster, e.g. tcp://127.0.0.1:8786 (its workers "
        "need trackdecay installed)",
    )
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar on stderr (there is none when stderr is not a terminal)",
    )


def _workers(text: str) -> Workers:
    if text == "auto":
        return "auto"
    try:
        number = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not 'auto' or an integer >= 1") from None
    if number < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not 'auto' or an integer >= 1")
    return number


def _notice(text: str) -> None:
    print(f"trackdecay run: {text}", file=sys.stderr)


def run(args: argparse.Namespace) -> int:
    from trackdecay import config, runner

    study = config.load(args.study)
    out = args.output or f"{Path(args.study).stem}-results"
    runner.check_output_dir(out, args.force, args.study)
    if not args.no_report and importlib.util.find_spec("matplotlib") is None:
        raise UserError(
            "the report draws figures and needs matplotlib: pip install 'trackdecay[plot]' "
            "(or --no-report)"
        )
    title = study.name or f"Track decay study: {Path(args.study).name}"
    start = time.perf_counter()
    try:
        result = runner.run_study(
            study,
            out,
            force=args.force,
            progress=not args.no_progress,
            report=not args.no_report,
            title=title,
            workers=args.workers,
            scheduler=args.scheduler,
            source=args.study,
            notice=_notice,
            before_xarray=numpy_only_xarray,  # once the workers compute
        )
    except OSError as exc:
        raise UserError(f"cannot write into {out!r}: {exc.strerror or exc}") from exc
    elapsed = time.perf_counter() - start
    n = len(study.scenarios)
    if result.up_to_date:
        print(f"trackdecay run: {out}/ is up to date ({n} scenarios); nothing to do")
        return 0
    report = f", report {out}/report/index.html" if not args.no_report else ""
    if result.executor != "serial" and result.computed:
        report = f" (on {result.executor}){report}"
    print(
        f"trackdecay run: wrote {out}/ in {elapsed:.1f} s: {n} scenario{'s' * (n != 1)}; "
        f"{result.computed} computation{'s' * (result.computed != 1)} done, {result.reused} "
        f"reused from the cache{report}",
        file=sys.stdout,
    )
    return 0
