"""Main frequencies of a track (model.md §9): low resonance, anti-resonances, high resonance,
pinned-pinned resonance.

The track is a reference-study preset or your own (--config FILE); the dampers, if any, are
removed (the main frequencies are the bare track's). They are read off the light-damping
point receptance (pad and ballast loss factors 0, the rail's kept), as in the study's
Tables 2-3, and beside them the extrema of the damped curves. Tidy CSV columns

    curve, feature, frequency_hz

with curve ``light_damping``, ``damped_midspan`` or ``damped_above_sleeper`` (NaN where the
damping removes an extremum), or JSON / NetCDF (--format). With --plot, the light-damping
receptances (log frequency axis; --db for dB re 1 m/N) with the frequencies marked. Example:

    trackdecay frequencies --pad stiff --ballast settled --bay long -o frequencies.csv
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

from trackdecay.commands._choices import POSITIONS as NAMED_POSITIONS
from trackdecay.commands._common import (
    add_db_option,
    add_frequency_options,
    add_output_options,
    add_track_options,
    check_outputs,
    frequency_grid,
    track_from_args,
)

if TYPE_CHECKING:
    import numpy as np
    import xarray as xr

    from trackdecay.io import FileGroup

NAME = "frequencies"
HELP = "main frequencies of a track (resonances, anti-resonances, pinned-pinned) [Hz]"
ORDER = 14

#: Rows of the table: the light-damping values, then the damped extrema at each named position.
CURVES = ("light_damping", *(f"damped_{p}" for p in NAMED_POSITIONS))


def register(parser: argparse.ArgumentParser) -> None:
    add_track_options(parser)
    add_frequency_options(parser)
    parser.add_argument(
        "--method",
        choices=["truncated", "periodic"],
        default=None,
        help="solver (default: the package default for the track)",
    )
    add_output_options(parser, "main frequencies")
    add_db_option(parser)


def frequencies_dataset(study_ds: xr.Dataset, track: Any) -> xr.Dataset:
    """``frequency_hz`` (curve, feature) from the single-scenario Dataset of compute_study."""
    import numpy as np
    import xarray as xr

    from trackdecay.features import FEATURES, simply_supported_frequency

    light = study_ds["main_frequency"].values.reshape(-1)
    damped = study_ds["damped_main_frequency"]
    table = np.full((len(CURVES), len(FEATURES)), np.nan)
    table[0] = light
    for i, position in enumerate(NAMED_POSITIONS, start=1):
        row = damped.sel(position=position).values.reshape(-1)
        values = dict(zip(damped["damped_feature"].values, row, strict=True))
        for j, feature in enumerate(FEATURES):
            key = "antiresonance" if feature.startswith("antiresonance") else feature
            if feature.startswith("antiresonance") and not feature.endswith(position):
                continue
            table[i, j] = values[key]
    span = simply_supported_frequency(track.rail.properties, track.sleeper_bay)
    return xr.Dataset(
        {"frequency_hz": (("curve", "feature"), table, {"units": "Hz"})},
        coords={"curve": list(CURVES), "feature": list(FEATURES)},
        attrs={
            "track": track.name,
            "solver": str(study_ds.attrs.get("solver", "")),
            "definition": "light damping: pad and ballast loss factors 0, rail's kept; damped: "
            "extrema of the damped receptance next to the light-damping values",
            "simply_supported_span_hz": span,
        },
    )


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from trackdecay.io import atomic_files, write_dataset
    from trackdecay.study import MIN_FEATURE_FREQUENCIES, ScenarioGrid, StudySettings, compute_study

    fmt = check_outputs(args)
    frequency = frequency_grid(
        args.fmin, args.fmax, args.df, MIN_FEATURE_FREQUENCIES, "resolve the resonances"
    )
    track = track_from_args(args).without_dampers()
    settings = StudySettings(
        frequency=(args.fmin, args.fmax, args.df),
        method=args.method,
        outputs=("main_frequencies",),
    )
    grid = ScenarioGrid.single(track)
    ds = frequencies_dataset(compute_study(grid, settings, progress=False), track)
    with atomic_files() as files:
        write_dataset(ds, args.output, fmt, files)
        if args.plot:
            _plot(track, frequency, ds, args, files)
    light = ds["frequency_hz"].sel(curve="light_damping")
    summary = ", ".join(
        f"{f} {v:.1f}" for f, v in zip(ds["feature"].values, light.values, strict=True)
    )
    print(f"{track.name}: {summary} Hz (light damping)", file=sys.stderr)
    missing = [
        str(f)
        for f, v in zip(ds["feature"].values, light.values, strict=True)
        if not np.isfinite(v)
    ]
    if missing:
        print(
            f"note: not found in {args.fmin:g}-{args.fmax:g} Hz: {', '.join(missing)} "
            "(widen --fmin/--fmax; the reference tracks need about 10-2500 Hz)",
            file=sys.stderr,
        )
    return 0


def _plot(
    track: Any, frequency: np.ndarray, ds: xr.Dataset, args: argparse.Namespace, files: FileGroup
) -> None:
    import numpy as np

    from trackdecay.io import save_figure
    from trackdecay.plotting import (
        FEATURE_LABELS,
        frequency_axis,
        legend_outside,
        position_text,
        receptance_axis,
        receptance_magnitude,
        use_headless_backend,
    )
    from trackdecay.response import receptance

    use_headless_backend()
    import matplotlib.pyplot as plt

    light = track.light_damping()
    fig, ax = plt.subplots(figsize=(7.6, 4.4), layout="constrained")
    for position in NAMED_POSITIONS:
        r = receptance(light, frequency, position, method=args.method)
        ax.plot(
            frequency,
            receptance_magnitude(r.values, args.db),
            label=f"{position_text(position)}, light damping",
        )
    for feature, value in zip(
        ds["feature"].values, ds["frequency_hz"].sel(curve="light_damping").values, strict=True
    ):
        if np.isfinite(value):
            ax.axvline(value, color="0.5", lw=0.8, ls=":")
            ax.annotate(
                FEATURE_LABELS.get(str(feature), str(feature)),
                (value, 1 if "above" not in str(feature) else 0.6),
                xycoords=("data", "axes fraction"),
                rotation=90,
                va="top",
                fontsize="x-small",
            )
    frequency_axis(ax, float(frequency.min()), float(frequency.max()))
    receptance_axis(ax, args.db)
    ax.set_title(f"Main frequencies — {track.name}", fontsize="small")
    legend_outside(ax)
    save_figure(fig, args.plot, files)
    plt.close(fig)
