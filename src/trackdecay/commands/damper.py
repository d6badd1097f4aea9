"""Transfer functions and natural frequencies of a rail damper (model.md §4).

The damper is the reference study's two-mass rubber-oil damper, or the damper of the track in
--config FILE. Writes, per frequency, stage (mass 1, 2, ...) and damping (``damped``: with the
loss factors; ``undamped``: all zero), the transfer function ``H_j = z_j / w`` (displacement of
mass j per rail displacement): tidy CSV columns

    damping, stage, frequency_hz, magnitude, phase_deg, transfer_real, transfer_imag

or JSON / NetCDF (--format), and prints the undamped natural and anti-resonance frequencies.
With --plot, a figure of modulus and phase (unwrapped; the undamped phase as its light-damping
limit) over a log frequency axis. Example:

    trackdecay damper --fmin 10 --fmax 2500 --df 1 -o damper.csv --plot damper.png
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from trackdecay.commands._common import (
    add_frequency_options,
    add_output_options,
    check_outputs,
    frequency_grid,
)
from trackdecay.errors import UserError

if TYPE_CHECKING:
    import numpy as np
    import xarray as xr

    from trackdecay.io import FileGroup
    from trackdecay.model import Damper

NAME = "damper"
HELP = "rail damper: transfer functions H1, H2 and natural frequencies"
ORDER = 40


def register(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("damper")
    g.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="TOML file whose [track] has a damper (default: the reference study's damper)",
    )
    add_frequency_options(parser)
    add_output_options(parser, "transfer functions")


def damper_from_args(args: argparse.Namespace) -> Damper:
    from trackdecay.presets import RAIL_DAMPER

    if args.config is None:
        return RAIL_DAMPER
    from trackdecay import config

    study = config.load(args.config)
    designs = list(dict.fromkeys(s.track.damper for s in study.scenarios if s.track.damper))
    if not designs:
        raise UserError(
            f"{args.config}: track.damper = 'none'; the damper command needs a damper "
            "('reference' or a table of stages)"
        )
    if len(designs) > 1:
        raise UserError(
            f"{args.config}: the grid has {len(designs)} damper designs; the damper command "
            "takes a file with one"
        )
    damper = designs[0]
    assert damper is not None
    return damper


def damper_dataset(damper: Damper, frequency: np.ndarray) -> xr.Dataset:
    """``transfer`` (damping, stage, frequency_hz) complex [-] with magnitude and phase."""
    import numpy as np
    import xarray as xr

    omega = 2 * np.pi * frequency
    h = np.stack(
        [damper.transfer_functions(omega, damped=True), damper.transfer_functions(omega, False)]
    )
    dims = ("damping", "stage", "frequency_hz")
    natural = damper.natural_frequencies()
    anti = damper.antiresonance_frequencies()
    stages = [s for chain in damper.chains for s in chain]  # order of damper.masses
    return xr.Dataset(
        {
            "magnitude": (dims, np.abs(h), {"units": "1", "long_name": "|H_j| = |z_j / w|"}),
            "phase_deg": (dims, np.degrees(np.angle(h)), {"units": "degree"}),
            "transfer": (dims, h, {"units": "1", "long_name": "H_j = z_j / w"}),
        },
        coords={
            "damping": ("damping", ["damped", "undamped"]),
            "stage": ("stage", np.arange(1, len(damper.masses) + 1)),
            "frequency_hz": ("frequency_hz", frequency, {"units": "Hz"}),
        },
        attrs={
            "damper": damper.name or "rail damper",
            "masses_kg": np.asarray(damper.masses, dtype=float),
            "stiffnesses_n_per_m": np.asarray([s.stiffness for s in stages], dtype=float),
            "loss_factors": np.asarray([s.loss_factor for s in stages], dtype=float),
            "natural_frequencies_hz": np.asarray(natural, dtype=float),
            "antiresonance_frequencies_hz": np.asarray(anti, dtype=float),
        },
    )


def _plot(ds: xr.Dataset, path: str, files: FileGroup) -> None:
    """Modulus and phase over a log frequency axis; the phase unwrapped as in the report
    (:func:`trackdecay.plotting.phase_deg`)."""
    import numpy as np

    from trackdecay.io import save_figure
    from trackdecay.plotting import (
        frequency_axis,
        legend_outside,
        log_axis_labels,
        phase_deg,
        use_headless_backend,
    )

    use_headless_backend()
    import matplotlib.pyplot as plt

    fig, (ax_mag, ax_phase) = plt.subplots(
        2, 1, sharex=True, figsize=(7.6, 6), layout="constrained"
    )
    f = ds["frequency_hz"].values
    for k, stage in enumerate(ds["stage"].values):
        for damping, style in (("damped", "-"), ("undamped", "--")):
            transfer = ds["transfer"].sel(stage=stage, damping=damping).values
            label = f"H{stage} (mass {stage}), {damping}"
            kw = {"color": f"C{k}", "ls": style, "label": label}
            ax_mag.plot(f, np.abs(transfer), **kw)
            ax_phase.plot(f, phase_deg(transfer), **kw)
    for fn in np.atleast_1d(ds.attrs["natural_frequencies_hz"]):
        for ax in (ax_mag, ax_phase):
            ax.axvline(fn, color="0.6", lw=0.8)
    ax_mag.set_yscale("log")
    log_axis_labels(ax_mag.yaxis)
    ax_mag.set_ylabel("|H| [-]")
    ax_phase.set_ylabel("Phase [deg]")
    ax_phase.set_yticks(range(-360, 1, 90))
    frequency_axis(ax_phase, float(f.min()), float(f.max()))
    ax_mag.set_xlabel("")
    ax_mag.set_title(
        f"{ds.attrs['damper']}: transfer functions H = z/w; grey lines: natural frequencies",
        fontsize="small",
    )
    for ax in (ax_mag, ax_phase):
        ax.grid(True, which="major", alpha=0.3)
    legend_outside(ax_mag)
    save_figure(fig, path, files)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from trackdecay.io import atomic_files, write_dataset

    fmt = check_outputs(args)
    damper = damper_from_args(args)
    frequency = frequency_grid(args.fmin, args.fmax, args.df)
    ds = damper_dataset(damper, frequency)
    with atomic_files() as files:
        write_dataset(ds, args.output, fmt, files)
        if args.plot:
            _plot(ds, args.plot, files)
    natural = ", ".join(f"{v:.1f}" for v in ds.attrs["natural_frequencies_hz"])
    anti = ", ".join(f"{v:.1f}" for v in np.atleast_1d(ds.attrs["antiresonance_frequencies_hz"]))
    print(
        f"{ds.attrs['damper']}: natural frequencies {natural} Hz; "
        f"anti-resonance of mass 1 {anti or 'none'} Hz",
        file=sys.stderr,
    )
    return 0
