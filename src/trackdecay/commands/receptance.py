"""Point receptance of a track: a reference-study preset or your own (--config FILE).

Writes a CSV with the header ``frequency_hz,real,imag`` (receptance in m/N), or the same
data as JSON or NetCDF (--format), and, with --plot, a figure of its magnitude against
frequency on a log axis (in m/N, or in dB re 1 m/N with --db). Examples:

    trackdecay receptance --pad soft --ballast tamped --bay short --dampers \\
        --position midspan --fmin 10 --fmax 2500 --df 1 -o receptance.csv --plot receptance.png
    trackdecay receptance --config mytrack.toml --format json -o receptance.json
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from trackdecay.commands._common import (
    add_db_option,
    add_frequency_options,
    add_output_options,
    add_track_options,
    check_outputs,
    field_in_pieces,
    frequency_grid,
    position_arg,
    solver_resources,
    track_from_args,
)
from trackdecay.errors import UserError

if TYPE_CHECKING:
    import numpy as np
    import xarray as xr
    from numpy.typing import NDArray

    from trackdecay.response import Receptance, WaveField

NAME = "receptance"
HELP = "point receptance [m/N] of a track, to CSV/JSON/NetCDF and PNG"
ORDER = 10


def register(parser: argparse.ArgumentParser) -> None:
    add_track_options(parser)
    parser.add_argument(
        "--position",
        type=position_arg,
        default="midspan",
        help="force and response position: midspan, above_sleeper, or a "
        'distance from a support (in m, or with a unit: "136 mm"; default: midspan)',
    )
    add_frequency_options(parser)
    parser.add_argument(
        "--method",
        choices=["truncated", "periodic"],
        default=None,
        help="solver (default: periodic for periodic tracks)",
    )
    parser.add_argument(
        "--n-supports",
        type=int,
        default=None,
        help="truncated solver: number of supports (default: chosen from the tolerance)",
    )
    add_output_options(parser, "receptance")
    add_db_option(parser)


def receptance_dataset(result: Receptance) -> xr.Dataset:
    """The receptance as a Dataset: dim ``frequency_hz``, variables ``real``, ``imag`` [m/N]."""
    import xarray as xr

    coords = {"frequency_hz": ("frequency_hz", result.frequency, {"units": "Hz"})}
    attrs = {"units": "m/N"}
    return xr.Dataset(
        {
            "real": ("frequency_hz", result.values.real, attrs),
            "imag": ("frequency_hz", result.values.imag, attrs),
        },
        coords=coords,
        attrs={
            "quantity": "point receptance w(x_F)/F [m/N]",
            "track": result.label,
            "position": result.position_label,
            "position_m": result.position,
            "solver": result.solver.describe(),
        },
    )


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from trackdecay.io import atomic_files, save_figure, write_columns, write_dataset
    from trackdecay.response import Receptance, WaveField, receptance, resolve_position

    fmt = check_outputs(args)
    track = track_from_args(args)
    freq = frequency_grid(args.fmin, args.fmax, args.df)
    if args.n_supports is not None and args.n_supports < 2:
        raise UserError(f"--n-supports must be >= 2, got {args.n_supports}")
    if args.n_supports is not None and args.method != "truncated":
        raise UserError("--n-supports goes with --method truncated (the periodic solver has none)")
    solver, n_attachments = solver_resources(track, args.method, freq.size, args.n_supports)
    position = args.position

    def compute(frequency: NDArray[np.float64]) -> WaveField:
        r = receptance(
            track, frequency, position=position, method=args.method, n_supports=args.n_supports
        )
        return WaveField(
            r.frequency, np.array([r.position]), r.values[:, None], r.position, r.solver
        )

    field = field_in_pieces(compute, freq, 1, solver, n_attachments, "--fmin/--fmax/--df")
    x, label = resolve_position(track, position)
    result = Receptance(field.frequency, field.values[:, 0], x, label, field.solver, track.name)
    with atomic_files() as files:
        if fmt == "csv":  # the same text without xarray: the command starts faster
            columns = {"frequency_hz": result.frequency, "real": result.values.real}
            write_columns({**columns, "imag": result.values.imag}, args.output, files)
        else:
            write_dataset(receptance_dataset(result), args.output, fmt, files)
        if args.plot:
            from trackdecay.plotting import position_text, use_headless_backend

            use_headless_backend()
            import matplotlib.pyplot as plt

            label = f"{track.name}, {position_text(result.position_label)}".lstrip(", ")
            ax = result.plot(label=label, db=args.db)
            ax.set_title(f"Point receptance — {result.solver.describe()}", fontsize="small")
            save_figure(ax.figure, args.plot, files)
            plt.close("all")
    print(f"solver: {result.solver.describe()}", file=sys.stderr)
    return 0
