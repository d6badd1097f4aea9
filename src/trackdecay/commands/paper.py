"""Reproduce the reference study end to end: Fologea, Mazilu, Gheti, Apostol, "Parametric
Study on the Effect of Rail Dampers on Track Decay Rate", Appl. Sci. 14(20), 9541 (2024).

Computes the 2 x 2 x 2 x 2 scenarios (pad soft/stiff x ballast tamped/settled x bay
0.544/0.595 m x without/with dampers) for a force at mid-span and above a sleeper, and writes
into DIR (default paper-results/):

    tables/main_frequencies.csv          light-damping main frequencies (Tables 2, 3)
    tables/main_frequencies_damped.csv   extrema of the damped receptance curves
    tables/tdr.csv                       TDR of every scenario, bands 100-2000 Hz
    tables/damper_effect.csv             where the dampers raise the TDR (by at least
                                         1 dB/m or 25 %), largest increase per bay
    tables/paper_*.csv                   the paper's printed numbers beside ours
    tables/*.md                          the same as Markdown
    figures/fig02.png ... fig15.png      the paper's figures (--formats png,svg adds SVG)
    data/figNN.csv, data/study.nc        the data of every figure, the whole study
    index.html, index.md                 the report

Example:

    trackdecay paper -o paper-results
    trackdecay paper --formats png,svg --db -o paper-results --force
    trackdecay paper --quick -o /tmp/quick --force     # reduced grid (tests): not converged
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import sys
import time
from typing import Any

from trackdecay.commands._common import add_figure_options, figure_options
from trackdecay.errors import UserError

NAME = "paper"
HELP = "reproduce the reference study (tables, figures, HTML report) in one go"
ORDER = 1

TITLE = (
    "Rail dampers on a 49 kg/m ballasted track: receptance, wave regimes and track decay rate "
    "(reproduction of Fologea et al., Appl. Sci. 14, 9541, 2024)"
)

#: The paper's known slips (spec/study.md) and how they are handled.
SLIPS = """\
- The period of the bending-wave snapshots is printed as `T = ω/2π`; the snapshots here use \
`T = 2π/ω` (t = jT/12, j = 0 … 6).
- One figure caption gives `k_p = 150 MN/m` where Table 1, the tables and the other panels \
use 300 MN/m; every stiff-pad result here uses 300 MN/m.
{pinned_pinned}
- The paper's TDR sum is a left Riemann sum over one side of the force; it is used as \
written (one side is the right reading: it gives 8.686 β for a single wave). Its bias, about \
β Δx, stays below 0.5 % at 5 dB/m with Δx = L/32.
- The paper's truncated Green's-function model reflects waves at the ends of its supported \
zone; with the exact periodic solver these ripples (and their false extrema) are absent, so \
small differences from the paper's curves at high frequency with soft pads are expected."""


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-o",
        "--output",
        default="paper-results",
        metavar="DIR",
        help="output folder (default: paper-results/)",
    )
    parser.add_argument(
        "--force", action="store_true", help="replace DIR if it exists and is not empty"
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="reduced grid for tests: 5 Hz steps, 8-bay partition, 2 points per band "
        "(results are NOT converged)",
    )
    add_figure_options(parser)
    parser.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bars on stderr (there are none when stderr is not a terminal)",
    )


def _pinned_pinned_slip(ds: Any) -> str:
    """The Table 2 slip, named with the printed and the computed values."""
    from trackdecay.report import paper_values, tables

    table = paper_values.PINNED_PINNED["Table 2"].value
    text = paper_values.PINNED_PINNED["text"].value
    if table is None or text is None:
        return "- Every main frequency is computed (light damping), nothing copied."
    rows = tables.paper_pinned_pinned(ds)
    ours = rows[rows["bay_m"] == rows["bay_m"].iloc[0]]
    computed = " and ".join(
        f"{r.computed_hz:.1f} Hz ({r.pad} pads)" for r in ours.itertuples(index=False)
    )
    return (
        f"- Table 2 prints {table:g} Hz for the pinned-pinned resonance of the "
        f"{ours['bay_m'].iloc[0]:g} m bay; the text says {text:g} Hz; we compute {computed} "
        f"(light damping). The table cell is the slip ({(table / text - 1) * 100:.0f} % "
        "above the text's own value); nothing is copied from the paper: every main frequency "
        "is computed and the damped-curve extrema are listed beside it "
        "(`tables/main_frequencies*.csv`, "
        "`tables/paper_pinned_pinned.csv`)."
    )


def report_notes(ds: Any, quick: bool) -> list[tuple[str, str]]:
    """The report's extra sections: the paper's slips (and the reduced grid's warning)."""
    slips = SLIPS.format(pinned_pinned=_pinned_pinned_slip(ds))
    notes = [("Known slips in the paper and how they were handled", slips)]
    if quick:
        notes.insert(
            0,
            (
                "Reduced grid",
                "This report was made with `--quick`: coarse frequency steps, a short TDR "
                "partition and few points per band. The numbers are not converged.",
            ),
        )
    return notes


def _summary(ds: object, elapsed: tuple[float, float], out: str) -> str:
    from trackdecay.report import tables

    lines = [
        f"trackdecay paper: wrote {out}/ (computation {elapsed[0]:.1f} s, "
        f"tables/figures/report {elapsed[1]:.1f} s)",
        "",
        "Main frequencies, light damping [Hz]:",
    ]
    main = tables.main_frequency_table(ds)  # type: ignore[arg-type]
    main.columns = [c.replace("_hz", "").replace("antiresonance", "anti") for c in main.columns]
    formats = {c: (lambda v: f"{v:.3f}") for c in main.columns if c == "bay_m"}
    lines.append(main.to_string(index=False, formatters=formats, float_format=lambda v: f"{v:.1f}"))
    effect = tables.damper_effect_table(ds)  # type: ignore[arg-type]
    lines += ["", f"Damper effect on the TDR (raised: {tables.DEFAULT_THRESHOLD.describe()}):"]
    lines += [f"  {s}" for s in tables.damper_summary(effect)]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from trackdecay import study
    from trackdecay.commands._common import numpy_only_xarray
    from trackdecay.io import check_output_folder
    from trackdecay.report import check_output_dir, compute_for_report, write_report

    # numpy data only: xarray's first look for Dask arrays and pint quantities imports
    # neither here (nor in the processes forked from here)
    numpy_only_xarray()
    check_output_folder(args.output)  # fail before computing
    check_output_dir(args.output, args.force)
    formats, style = figure_options(args)
    if importlib.util.find_spec("matplotlib") is None:
        raise UserError(
            "trackdecay paper draws figures and needs matplotlib: pip install 'trackdecay[plot]'"
        )
    settings = study.StudySettings.quick() if args.quick else study.StudySettings()
    progress = not args.no_progress
    start = time.perf_counter()
    # the study on one forked process while this one gets ready to draw; write_report then
    # forks its figure workers from here, with the Dataset and the warm-up
    ds = compute_for_report(
        functools.partial(
            study.compute_study,
            study.reference_grid(),
            settings,
            progress=progress,
            title=TITLE,
        )
    )
    computed = time.perf_counter()
    try:
        write_report(
            ds,
            args.output,
            force=args.force,
            progress=progress,
            notes=report_notes(ds, args.quick),
            formats=formats,
            style=style,
        )
    except OSError as exc:
        raise UserError(f"cannot write {args.output!r}: {exc.strerror or exc}") from exc
    done = time.perf_counter()
    print(_summary(ds, (computed - start, done - computed), args.output), file=sys.stdout)
    return 0
