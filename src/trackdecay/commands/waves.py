"""Bending-wave snapshots of the rail (model.md §8): ``Re(w(x) exp(i omega t))`` per unit
force at ``t = j T / 12``, ``j = 0 .. 6`` (``T = 2 pi / omega``).

The supported rail is a reference-study preset or your own track (--config FILE), by default
without damping as in the study's Figs. 6-7 (all loss factors 0; with --method truncated the
rail keeps a trace, 1e-3, against reflections from the ends of the supported zone); --damped
keeps the track's loss factors. --free draws
the free rail (no supports, loss factor 0) split into its propagative and evanescent parts,
as in Fig. 5. Tidy CSV columns

    frequency_hz, time_step, x_m, displacement_m_per_n         (supported rail)
    part, time_step, x_m, displacement_m_per_n                 (--free, one frequency)

with ``x_m`` measured from the force, or JSON / NetCDF (--format). Example:

    trackdecay waves --frequency 110 200 1135 --half-length 3 -o waves.csv --plot waves.png
    trackdecay waves --free --frequency 1000 -o free.csv
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from typing import TYPE_CHECKING, Any

from trackdecay.commands._common import (
    add_output_options,
    add_track_options,
    attachments_of,
    check_outputs,
    field_in_pieces,
    position_arg,
    solver_resources,
    track_from_args,
)
from trackdecay.errors import UserError

if TYPE_CHECKING:
    import numpy as np
    import xarray as xr
    from numpy.typing import NDArray

    from trackdecay.io import FileGroup
    from trackdecay.response import WaveField

#: Bytes per frequency and position of the outputs: the field (16), its 7 snapshots (8 each)
#: and their rows in the tidy table (about 32 each).
SNAPSHOT_BYTES_PER_VALUE = 16 + 7 * (8 + 32)

NAME = "waves"
HELP = "bending-wave snapshots of the supported or free rail, to CSV/JSON/NetCDF and PNG"
ORDER = 16


def register(parser: argparse.ArgumentParser) -> None:
    add_track_options(parser)
    g = parser.add_argument_group("snapshots")
    g.add_argument(
        "--frequency",
        nargs="+",
        type=float,
        default=[110.0],
        metavar="HZ",
        help="frequencies [Hz] (default 110; --free takes one)",
    )
    g.add_argument(
        "--position",
        type=position_arg,
        default="midspan",
        help="force position: midspan, above_sleeper or a distance from a support "
        '(in m, or with a unit: "136 mm"; default: midspan)',
    )
    g.add_argument(
        "--half-length",
        type=float,
        default=3.0,
        help="snapshots over -L..+L around the force [m] (default 3)",
    )
    g.add_argument("--points", type=int, default=601, help="positions along the rail (601)")
    g.add_argument("--damped", action="store_true", help="keep the track's loss factors")
    g.add_argument("--free", action="store_true", help="the free rail instead (parts split)")
    parser.add_argument(
        "--method",
        choices=["truncated", "periodic"],
        default=None,
        help="solver (default: the package default for the track)",
    )
    add_output_options(parser, "snapshots")


def _check(args: argparse.Namespace) -> None:
    from trackdecay.study.settings import MAX_FREQUENCIES, MAX_FREQUENCY, MAX_WAVE_HALF_LENGTH

    if len(args.frequency) > MAX_FREQUENCIES:
        raise UserError(
            f"--frequency gives {len(args.frequency)} frequencies; at most {MAX_FREQUENCIES}"
        )
    for f in args.frequency:
        if not (math.isfinite(f) and 0 < f <= MAX_FREQUENCY):
            raise UserError(
                f"--frequency must be finite frequencies > 0 Hz, up to {MAX_FREQUENCY:g} Hz, "
                f"got {f:g}"
            )
    if len(set(args.frequency)) != len(args.frequency):
        raise UserError(f"--frequency repeats a frequency: {args.frequency}")
    if args.free and len(args.frequency) != 1:
        raise UserError("--free draws one frequency; give a single --frequency")
    if args.free and args.damped:
        raise UserError("--free draws the undamped free rail; drop --damped")
    if not (math.isfinite(args.half_length) and 0 < args.half_length <= MAX_WAVE_HALF_LENGTH):
        raise UserError(
            f"--half-length must be in (0, {MAX_WAVE_HALF_LENGTH:g}] m, got {args.half_length:g}"
        )
    if not 3 <= args.points <= 100_001:
        raise UserError(f"--points must be in [3, 100001], got {args.points}")


def supported_dataset(track: Any, args: argparse.Namespace) -> xr.Dataset:
    import numpy as np
    import xarray as xr

    from trackdecay.study import SNAPSHOT_RAIL_LOSS, snapshot_field
    from trackdecay.waves import SNAPSHOT_STEPS, snapshots

    x = np.linspace(-args.half_length, args.half_length, args.points)
    frequency = np.asarray(args.frequency, dtype=np.float64)
    from trackdecay.study.resources import check_memory, truncated_system_bytes

    solver, n_attachments = solver_resources(track, args.method, 0, None)
    if solver == "truncated":  # the zone snapshot_field takes: the range plus 60 bays each side
        n = attachments_of(track, 2 * math.ceil(args.half_length / track.sleeper_bay) + 121)
        check_memory(
            truncated_system_bytes(n),
            f"--half-length {args.half_length:g}",
            f"the dense system of the truncated solver ({n} attachments)",
            "use a shorter range, or the periodic solver",
        )
        n_attachments = n
    check_memory(
        SNAPSHOT_BYTES_PER_VALUE * frequency.size * x.size,
        f"{frequency.size} frequencies x --points {args.points}",
        "the snapshots",
        "give fewer frequencies or points",
    )

    def compute(piece: NDArray[np.float64]) -> WaveField:
        return snapshot_field(track, piece, x, args.position, args.method, args.damped)

    field = field_in_pieces(compute, frequency, x.size, solver, n_attachments, "--frequency")
    truncated = field.solver.method == "truncated"
    rail_loss = SNAPSHOT_RAIL_LOSS if truncated else 0.0
    return xr.Dataset(
        {
            "displacement_m_per_n": (
                ("frequency_hz", "time_step", "x_m"),
                snapshots(field.values),
                {"units": "m/N", "long_name": "Re(w(x) exp(i omega t)) / F, t = j T/12"},
            )
        },
        coords={
            "frequency_hz": ("frequency_hz", frequency, {"units": "Hz"}),
            "time_step": ("time_step", list(SNAPSHOT_STEPS), {"long_name": "j of t = j T/12"}),
            "x_m": ("x_m", x, {"units": "m", "long_name": "distance from the force"}),
        },
        attrs={
            "track": track.name,
            "damping": "as given" if args.damped else f"none (rail η = {rail_loss:g})",
            "force_position": args.position,
            "solver": field.solver.describe(),
        },
    )


def free_dataset(track: Any, args: argparse.Namespace) -> xr.Dataset:
    import numpy as np
    import xarray as xr

    from trackdecay.waves import PARTS, SNAPSHOT_STEPS, free_wave_parts, snapshots

    rail = dataclasses.replace(track.rail.properties, loss_factor=0.0)
    x = np.linspace(-args.half_length, args.half_length, args.points)
    frequency = float(args.frequency[0])
    parts = free_wave_parts(rail, 2 * np.pi * frequency, x)
    return xr.Dataset(
        {
            "displacement_m_per_n": (
                ("part", "time_step", "x_m"),
                snapshots(parts),
                {"units": "m/N", "long_name": "Re(w(x) exp(i omega t)) / F, t = j T/12"},
            )
        },
        coords={
            "part": list(PARTS),
            "time_step": ("time_step", list(SNAPSHOT_STEPS), {"long_name": "j of t = j T/12"}),
            "x_m": ("x_m", x, {"units": "m", "long_name": "distance from the force"}),
        },
        attrs={"rail": track.rail.name, "frequency_hz": frequency, "damping": "none (η = 0)"},
    )


def _plot(ds: xr.Dataset, path: str, free: bool, files: FileGroup) -> None:
    """One panel per frequency (per part with --free); the snapshot legend below the panels."""
    from trackdecay.io import save_figure
    from trackdecay.plotting import use_headless_backend

    use_headless_backend()
    import matplotlib.pyplot as plt

    panels = ds["part"].values if free else ds["frequency_hz"].values
    n = len(panels)
    cols = min(n, 3)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(4.2 * cols, 3.2 * rows + 0.6), layout="constrained", squeeze=False
    )
    x = ds["x_m"].values
    for k, panel in enumerate(panels):
        ax = axes.flat[k]
        sel = (
            ds["displacement_m_per_n"].sel(part=panel)
            if free
            else (ds["displacement_m_per_n"].sel(frequency_hz=panel))
        )
        steps = ds["time_step"].values
        for j, row in zip(steps, sel.values, strict=True):
            # the report's colours: t = 0 dark to t = 6T/12 light (viridis)
            colour = plt.get_cmap("viridis")(j / max(int(steps.max()), 1))
            ax.plot(x, row * 1e9, lw=1, color=colour, label=f"t = {j}T/12")
        part = {"both": "both parts"}.get(str(panel), f"{panel} part")
        ax.set_title(part if free else f"{panel:g} Hz", fontsize="small")
        ax.set_xlim(x.min(), x.max())
        ax.set_xlabel("Distance from the force [m]")
        ax.set_ylabel("w / F [nm/N]")
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=7, fontsize="x-small")
    if free:
        title = (
            f"Bending wave of the free rail {ds.attrs.get('rail', '')} at "
            f"{float(ds.attrs['frequency_hz']):g} Hz, η = 0; T = 2π/ω"
        )
    else:
        title = f"Bending waves — {ds.attrs.get('track', '')} ({ds.attrs.get('damping', '')})"
    fig.suptitle(title.replace("  ", " "), fontsize="small")
    save_figure(fig, path, files)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    from trackdecay.io import atomic_files, write_dataset

    fmt = check_outputs(args)
    _check(args)
    track = track_from_args(args)
    ds = free_dataset(track, args) if args.free else supported_dataset(track, args)
    with atomic_files() as files:
        write_dataset(ds, args.output, fmt, files)
        if args.plot:
            _plot(ds, args.plot, args.free, files)
    print(ds.attrs.get("solver", ds.attrs.get("damping", "")), file=sys.stderr)
    return 0
