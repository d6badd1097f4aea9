"""Track decay rate (TDR) of a track per one-third-octave band (model.md §7).

The track is a reference-study preset or your own (--config FILE). Writes tidy CSV columns

    position, band_hz, band_lower_hz, band_upper_hz, tdr_db_per_m

(nominal band, its edges [Hz], decay rate [dB/m]), or JSON / NetCDF (--format), and with
--plot a figure. The partition starts at the force and runs to one side in steps of L/32.
Example:

    trackdecay tdr --pad stiff --dampers --band-min 100 --band-max 2000 -o tdr.csv --plot tdr.png
    trackdecay tdr --config mytrack.toml --position midspan --format json -o tdr.json
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING, Any

from trackdecay.commands._choices import PARTITION_EXTENT_BAYS, POINTS_PER_BAND
from trackdecay.commands._choices import POSITIONS as NAMED_POSITIONS
from trackdecay.commands._common import (
    LONG_SECONDS,
    add_output_options,
    add_track_options,
    attachments_of,
    check_outputs,
    merge_solvers,
    note,
    position_arg,
    solver_resources,
    track_from_args,
)
from trackdecay.errors import UserError

if TYPE_CHECKING:
    import xarray as xr

NAME = "tdr"
HELP = "track decay rate [dB/m] per one-third-octave band, to CSV/JSON/NetCDF and PNG"
ORDER = 12


def add_position_option(parser: argparse.ArgumentParser, many: bool = True) -> None:
    parser.add_argument(
        "--position",
        nargs="+" if many else None,
        type=position_arg,
        default=list(NAMED_POSITIONS) if many else "midspan",
        help="force position(s): midspan, above_sleeper or a distance from a support (in m, "
        'or with a unit: "136 mm")'
        + (" (default: midspan and above_sleeper)" if many else " (default: midspan)"),
    )


def register(parser: argparse.ArgumentParser) -> None:
    add_track_options(parser)
    add_position_option(parser)
    g = parser.add_argument_group("bands and partition")
    g.add_argument(
        "--band-min", type=float, default=100.0, help="first band, nominal [Hz] (default 100)"
    )
    g.add_argument(
        "--band-max", type=float, default=2000.0, help="last band, nominal [Hz] (default 2000)"
    )
    g.add_argument(
        "--points-per-band",
        type=int,
        default=POINTS_PER_BAND,
        help=f"trapezoid sub-intervals per band N_f (default {POINTS_PER_BAND})",
    )
    g.add_argument(
        "--extent-bays",
        type=float,
        default=float(PARTITION_EXTENT_BAYS),
        help=f"partition length to one side of the force [sleeper bays] "
        f"(default {PARTITION_EXTENT_BAYS})",
    )
    parser.add_argument(
        "--method",
        choices=["truncated", "periodic"],
        default=None,
        help="solver (default: the package default for the track)",
    )
    add_output_options(parser, "decay rates")


def _bands(args: argparse.Namespace) -> Any:
    from trackdecay.bands import third_octave_bands

    try:
        return third_octave_bands(args.band_min, args.band_max)
    except ValueError as exc:
        raise UserError(f"--band-min/--band-max: {exc}") from None


def tdr_dataset(results: list[Any]) -> xr.Dataset:
    """``tdr_db_per_m`` (position, band_hz) [dB/m] of :class:`DecayRate` results."""
    import numpy as np
    import xarray as xr

    first = results[0]
    return xr.Dataset(
        {
            "tdr_db_per_m": (
                ("position", "band_hz"),
                np.stack([r.values for r in results]),
                {"units": "dB/m", "long_name": "track decay rate"},
            )
        },
        coords={
            "position": ("position", [r.position_label for r in results]),
            "band_hz": ("band_hz", first.band, {"units": "Hz", "long_name": "nominal band"}),
            "band_lower_hz": ("band_hz", first.lower, {"units": "Hz"}),
            "band_upper_hz": ("band_hz", first.upper, {"units": "Hz"}),
        },
        attrs={
            "track": first.label,
            "solver": first.solver.describe(),
            "partition_step_m": float(first.settings["partition_step_m"]),
            "partition_extent_m": float(first.settings["partition_extent_m"]),
            "points_per_band": int(first.settings["points_per_band"]),
            "floor_db_per_m": float(first.floor),
        },
    )


def decay_rates_in_pieces(track: Any, position: Any, bands: Any, args: argparse.Namespace) -> Any:
    """:func:`~trackdecay.track_decay_rate` over groups of bands whose fields fit the memory
    limit (:mod:`trackdecay.study.resources`), joined into one result."""
    import numpy as np

    from trackdecay.decay_result import (
        PARTITION_STEP_BAYS,
        TRUNCATED_MARGIN_BAYS,
        DecayRate,
        track_decay_rate,
    )
    from trackdecay.study import resources

    n_points = max(2, round(args.extent_bays / PARTITION_STEP_BAYS))
    n_supports = 2 * math.ceil(args.extent_bays + TRUNCATED_MARGIN_BAYS) + 1
    solver, n_attachments = solver_resources(track, args.method, 0, None)
    lines = args.points_per_band + 1
    if solver == "truncated":
        n_attachments = attachments_of(track, n_supports)
        resources.check_memory(
            resources.truncated_system_bytes(n_attachments),
            f"--extent-bays {args.extent_bays:g}",
            f"the dense system of the truncated solver ({n_attachments} attachments)",
            "use a shorter partition, or the periodic solver",
        )
        seconds = resources.truncated_seconds(len(bands) * lines, n_attachments)
        if seconds > LONG_SECONDS:
            note(
                f"--extent-bays {args.extent_bays:g} with --method truncated: about "
                f"{resources.format_seconds(seconds)} of dense solves"
            )
    _, work = resources.field_bytes(1, n_points, solver, n_attachments)
    setting = f"--points-per-band {args.points_per_band} --extent-bays {args.extent_bays:g}"
    what = f"{lines} frequencies x {n_points} partition points per band"
    parts = [
        track_decay_rate(
            track,
            position,
            bands.select(np.arange(len(bands))[piece]),
            partition_extent_bays=args.extent_bays,
            points_per_band=args.points_per_band,
            method=args.method,
        )
        for piece in resources.frequency_chunks(
            len(bands), 0, work * lines, setting, what, "use fewer points or a shorter partition"
        )
    ]
    first = parts[0]
    if len(parts) == 1:
        return first
    return DecayRate(
        np.concatenate([p.band for p in parts]),
        np.concatenate([p.lower for p in parts]),
        np.concatenate([p.upper for p in parts]),
        np.concatenate([p.values for p in parts]),
        first.position,
        first.position_label,
        first.settings,
        merge_solvers([p.solver for p in parts]),
        first.label,
    )


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from trackdecay.io import atomic_files, save_figure, write_dataset
    from trackdecay.study.settings import MAX_EXTENT_BAYS, MAX_POINTS_PER_BAND

    fmt = check_outputs(args)
    bands = _bands(args)
    if not 1 <= args.points_per_band <= MAX_POINTS_PER_BAND:
        raise UserError(
            f"--points-per-band must be in [1, {MAX_POINTS_PER_BAND}], got {args.points_per_band}"
        )
    if not (np.isfinite(args.extent_bays) and 1 / 32 < args.extent_bays <= MAX_EXTENT_BAYS):
        raise UserError(
            f"--extent-bays must be a number of sleeper bays in (1/32, {MAX_EXTENT_BAYS:g}], got "
            f"{args.extent_bays:g}"
        )
    positions = list(dict.fromkeys(args.position))
    track = track_from_args(args)
    results = [decay_rates_in_pieces(track, position, bands, args) for position in positions]
    ds = tdr_dataset(results)
    with atomic_files() as files:
        write_dataset(ds, args.output, fmt, files)
        if args.plot:
            from trackdecay.plotting import position_text, use_headless_backend

            use_headless_backend()
            import matplotlib.pyplot as plt

            ax = None
            for r in results:
                ax = r.plot(ax=ax, label=position_text(r.position_label))
            assert ax is not None
            ax.set_title(f"Track decay rate — {track.name}", fontsize="small")
            save_figure(ax.figure, args.plot, files)
            plt.close("all")
    print(ds.attrs["solver"], file=sys.stderr)
    return 0
