"""Floquet dispersion of a track of the reference study (exact infinite periodic track).

Writes a CSV, one row per frequency, SI units, with the columns

    frequency_hz               frequency [Hz]
    decay_rate_db_per_m        decay rate of the principal (least attenuated) wave [dB/m]
    wavenumber_rad_per_m       its wavenumber Im(mu)/period [rad/m], in (-pi/period, pi/period]
    mu1_real, mu1_imag         propagation constant mu = -ln(lambda) per period of the
                               principal wave [Np, rad]
    mu2_real, mu2_imag         the same for the second +x-decaying wave [Np, rad]
    stop_band                  1 where the undamped track (all loss factors 0) has no
                               propagating wave, else 0

and, with --plot, a figure of the decay rate with the stop bands shaded. Example:

    trackdecay dispersion --pad soft --dampers --fmin 10 --fmax 5000 --df 5 \\
        -o dispersion.csv --plot dispersion.png
"""

from __future__ import annotations

import argparse
import csv
import sys
from typing import Any

from trackdecay.commands._common import (
    add_frequency_options,
    add_output_options,
    add_track_options,
    check_outputs,
    frequency_grid,
    track_from_args,
)

NAME = "dispersion"
HELP = "Floquet propagation constants, decay rate [dB/m] and stop bands, to CSV and PNG"
ORDER = 20

HEADER = [
    "frequency_hz",
    "decay_rate_db_per_m",
    "wavenumber_rad_per_m",
    "mu1_real",
    "mu1_imag",
    "mu2_real",
    "mu2_imag",
    "stop_band",
]


def register(parser: argparse.ArgumentParser) -> None:
    add_track_options(parser)
    add_frequency_options(parser)
    add_output_options(parser, "dispersion table")


def run(args: argparse.Namespace) -> int:
    from trackdecay.io import atomic_files, save_figure, write_dataset
    from trackdecay.propagation import propagation
    from trackdecay.study import resources

    fmt = check_outputs(args)
    track = track_from_args(args)
    freq = frequency_grid(args.fmin, args.fmax, args.df)
    resources.check_memory(
        freq.size * resources.BYTES_PER_FREQUENCY,
        "--fmin/--fmax/--df",
        f"the Floquet waves at {freq.size} frequencies",
    )
    result = propagation(track, freq)

    def write(handle: object) -> None:
        w = csv.writer(handle)  # type: ignore[arg-type]
        w.writerow(HEADER)
        for f, d, k, mu, stop in zip(
            result.frequency,
            result.decay_rate,
            result.wavenumber,
            result.mu,
            result.stop_band,
            strict=True,
        ):
            w.writerow(
                [
                    f"{f:.6g}",
                    f"{d:.9e}",
                    f"{k:.9e}",
                    f"{mu[0].real:.9e}",
                    f"{mu[0].imag:.9e}",
                    f"{mu[1].real:.9e}",
                    f"{mu[1].imag:.9e}",
                    int(stop),
                ]
            )

    with atomic_files() as files:
        if fmt != "csv":  # --format json|netcdf: the same columns, via the shared writer
            import xarray as xr

            columns: dict[str, tuple[str, Any]] = {
                name: ("frequency_hz", values)
                for name, values in zip(
                    HEADER[1:3], (result.decay_rate, result.wavenumber), strict=True
                )
            }
            columns["mu1"] = ("frequency_hz", result.mu[:, 0])
            columns["mu2"] = ("frequency_hz", result.mu[:, 1])
            columns["stop_band"] = ("frequency_hz", result.stop_band.astype("int8"))
            write_dataset(
                xr.Dataset(
                    columns, coords={"frequency_hz": result.frequency}, attrs={"track": track.name}
                ),
                args.output,
                fmt,
                files,
            )
        elif args.output == "-":
            write(sys.stdout)
        else:
            with files.open(args.output) as handle:
                write(handle)
        if args.plot:
            from trackdecay.plotting import use_headless_backend

            use_headless_backend()
            import matplotlib.pyplot as plt

            ax = result.plot(label=track.name)
            ax.set_title("Floquet waves of the infinite periodic track", fontsize="small")
            save_figure(ax.figure, args.plot, files)
            plt.close("all")
    return 0
