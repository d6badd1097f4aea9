"""Options and helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from trackdecay.errors import UserError
from trackdecay.io.datasets import FORMATS
from trackdecay.model import Track
from trackdecay.presets import reference_track
from trackdecay.study.settings import (
    MAX_FREQUENCIES,
    MAX_FREQUENCY,
    NAMED_POSITIONS,
    frequency_sweep,
    sweep_size,
)

if TYPE_CHECKING:
    from trackdecay import config as config_module
    from trackdecay.report.draw import PlotStyle


#: Defaults of the preset flags; ``--config`` may not be combined with other values.
PRESET_DEFAULTS = {"pad": "soft", "ballast": "tamped", "bay": "short", "dampers": False}
_SUFFIX_FORMAT = {".csv": "csv", ".json": "json", ".nc": "netcdf", ".nc4": "netcdf"}
#: Figure formats accepted by ``--plot``.
FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def add_track_options(
    parser: argparse.ArgumentParser,
    bay_type: Callable[[str], object] | None = None,
    bay_default: object = "short",
    bay_help: str | None = None,
) -> None:
    """``--config FILE`` or ``--pad``, ``--ballast``, ``--bay``, ``--dampers``.

    ``bay_type``, ``bay_default`` and ``bay_help`` let a command accept more than the two
    preset bays (e.g. a length in m); by default ``--bay`` is ``short`` or ``long``.
    """
    g = parser.add_argument_group("track (a config file, or the reference-study presets)")
    g.add_argument(
        "--config",
        metavar="FILE",
        default=None,
        help="study file (see 'trackdecay init') whose [track] is one track (no lists); "
        "replaces the preset flags",
    )
    g.add_argument(
        "--pad",
        choices=["soft", "stiff"],
        default="soft",
        help="rail pad: soft 60 MN/m or stiff 300 MN/m, loss factor 0.35 (default: soft)",
    )
    g.add_argument(
        "--ballast",
        choices=["tamped", "settled"],
        default="tamped",
        help="ballast: tamped 40 MN/m or settled 100 MN/m, loss factor 0.6 (default: tamped)",
    )
    if bay_type is None:
        g.add_argument(
            "--bay",
            choices=["short", "long"],
            default=bay_default,
            help=bay_help or "sleeper bay: short 0.544 m or long 0.595 m (default: short)",
        )
    else:
        g.add_argument("--bay", type=bay_type, default=bay_default, help=bay_help)
    g.add_argument(
        "--dampers",
        action="store_true",
        help="fit the two-mass rail damper at the middle of every bay",
    )


def track_from_args(args: argparse.Namespace) -> Track:
    """The track of ``--config FILE``, or of the preset flags."""
    path = getattr(args, "config", None)
    if path is None:
        return reference_track(
            pad=args.pad, ballast=args.ballast, bay=args.bay, dampers=args.dampers
        )
    given = [
        f"--{name}"
        for name, default in PRESET_DEFAULTS.items()
        if getattr(args, name, default) not in (default, None)
    ]
    if given:
        raise UserError(
            f"--config cannot be combined with {', '.join(given)}; "
            "set the track in the config file instead"
        )
    from trackdecay import config

    return config.load_track(path)


def study_from_args(args: argparse.Namespace) -> config_module.Study | None:
    """The whole study of ``--config FILE`` (``None`` without it)."""
    path = getattr(args, "config", None)
    if path is None:
        return None
    from trackdecay import config

    return config.load(path)


def add_output_options(
    parser: argparse.ArgumentParser, what: str = "table", plot: bool = True
) -> None:
    """``-o/--output``, ``--format csv|json|netcdf``, ``--force`` and ``--plot FILE``."""
    g = parser.add_argument_group("output")
    g.add_argument(
        "-o",
        "--output",
        default="-",
        help=f"output file of the {what} (default: standard output)",
    )
    g.add_argument(
        "--format",
        choices=FORMATS,
        default=None,
        help="csv (tidy, one row per point), json or netcdf (default: from the output "
        "suffix .csv/.json/.nc, else csv)",
    )
    g.add_argument("--force", action="store_true", help="overwrite existing output files")
    if plot:
        g.add_argument(
            "--plot",
            default=None,
            metavar="FILE",
            help="also write a figure (PNG/SVG/PDF, from the suffix); needs matplotlib",
        )


def output_format(args: argparse.Namespace) -> str:
    """The output format of ``--format`` / ``-o`` (checked before any computation)."""
    fmt: str | None = getattr(args, "format", None)
    output = getattr(args, "output", "-")
    if fmt is None:
        fmt = _SUFFIX_FORMAT.get(Path(output).suffix.lower(), "csv") if output != "-" else "csv"
    if fmt == "netcdf" and output == "-":
        raise UserError("--format netcdf needs an output file: give -o FILE.nc")
    return fmt


def check_outputs(args: argparse.Namespace) -> str:
    """Check ``-o``, ``--plot`` and ``--format`` before computing; returns the format."""
    fmt = output_format(args)
    force = bool(getattr(args, "force", False))
    targets = []
    output = getattr(args, "output", "-")
    if output != "-":
        targets.append(("-o", output))
    plot = getattr(args, "plot", None)
    if plot:
        if Path(plot).suffix.lower() not in FIGURE_SUFFIXES:
            raise UserError(
                f"--plot {plot!r}: the figure format comes from the suffix; accepted: "
                f"{', '.join(FIGURE_SUFFIXES)}"
            )
        targets.append(("--plot", plot))
    for flag, name in targets:
        path = Path(name)
        if path.is_dir():
            raise UserError(f"{flag} {name!r} is a directory; give a file name")
        if path.exists() and not force:
            raise UserError(f"{flag} {name!r} exists; use --force to overwrite it")
        parent = path.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if parent.exists() and not parent.is_dir():
            raise UserError(f"{flag} {name!r}: {str(parent)!r} is not a directory")
    if plot and output != "-" and Path(plot).resolve() == Path(output).resolve():
        raise UserError(f"--plot and -o name the same file {output!r}")
    if plot:
        require_matplotlib("--plot")
    return fmt


def require_matplotlib(what: str) -> None:
    """Refuse ``what`` (an option or a command) before any computation when matplotlib is
    not installed."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        raise UserError(
            f"{what} draws a figure and needs matplotlib: pip install 'trackdecay[plot]' "
            "(or drop the option)"
        )


def add_db_option(parser: Any) -> None:
    """``--db``: receptance figures in dB re 1 m/N instead of m/N on a log axis."""
    parser.add_argument(
        "--db",
        action="store_true",
        help="draw receptances in dB re 1 m/N (linear axis) instead of m/N on a log axis",
    )


def add_figure_options(parser: argparse.ArgumentParser) -> None:
    """``--formats`` and ``--db`` of the report's figures."""
    g = parser.add_argument_group("figures")
    g.add_argument(
        "--formats",
        default="png",
        metavar="LIST",
        help="figure files, comma separated: png, svg, pdf (default: png; a vector format "
        "about doubles the drawing time)",
    )
    add_db_option(g)


def figure_options(args: argparse.Namespace) -> tuple[tuple[str, ...], PlotStyle]:
    """``(formats, PlotStyle)`` of :func:`add_figure_options`, checked before computing."""
    from trackdecay.report import FIGURE_FORMATS, PlotStyle

    formats = tuple(f.strip().lower().lstrip(".") for f in str(args.formats).split(",") if f)
    unknown = [f for f in formats if f not in FIGURE_FORMATS]
    if not formats or unknown:
        raise UserError(
            f"--formats {args.formats!r}: accepted: one or more of {', '.join(FIGURE_FORMATS)}, "
            "comma separated (e.g. png,svg)"
        )
    return formats, PlotStyle(receptance_db=bool(getattr(args, "db", False)))


def add_frequency_options(
    parser: argparse.ArgumentParser, fmin: float = 10.0, fmax: float = 2500.0, df: float = 1.0
) -> None:
    g = parser.add_argument_group("frequency grid")
    g.add_argument(
        "--fmin", type=float, default=fmin, help=f"lowest frequency [Hz] (default {fmin:g})"
    )
    g.add_argument(
        "--fmax", type=float, default=fmax, help=f"highest frequency [Hz] (default {fmax:g})"
    )
    g.add_argument("--df", type=float, default=df, help=f"frequency step [Hz] (default {df:g})")


def frequency_grid(
    fmin: float, fmax: float, df: float, least: int = 1, purpose: str = ""
) -> NDArray[np.float64]:
    """Validated sweep ``fmin, fmin + df, ..., <= fmax`` [Hz] of ``--fmin/--fmax/--df``.

    The limits are the study's (:mod:`trackdecay.study.settings`): frequencies up to
    ``MAX_FREQUENCY``, at most ``MAX_FREQUENCIES`` of them, and at least ``least`` (a single
    frequency when ``fmin == fmax``); ``purpose`` says in the message why ``least`` are
    needed.
    """
    for name, value in (("--fmin", fmin), ("--fmax", fmax), ("--df", df)):
        if not np.isfinite(value) or value <= 0:
            raise UserError(f"{name} must be a finite frequency > 0 Hz, got {value:g}")
    if fmax < fmin:
        raise UserError(f"--fmax ({fmax:g} Hz) must not be below --fmin ({fmin:g} Hz)")
    if fmax > MAX_FREQUENCY:
        raise UserError(
            f"--fmax {fmax:g} Hz is out of range; accepted: up to {MAX_FREQUENCY:g} Hz (the "
            "beam model of the rail means nothing far beyond its shear cut-off, ~6 kHz)"
        )
    n = sweep_size(fmin, fmax, df)
    if n > MAX_FREQUENCIES:
        raise UserError(
            f"--df {df:g} Hz gives {n} frequencies; at most {MAX_FREQUENCIES} are accepted "
            f"(--df >= {(fmax - fmin) / MAX_FREQUENCIES:.3g} Hz)"
        )
    if n < 2 and fmax > fmin:
        raise UserError(f"--df {df:g} Hz is coarser than the range {fmin:g}-{fmax:g} Hz")
    if n < least:
        raise UserError(
            f"--df {df:g} Hz is too coarse: {n} frequencies cannot {purpose}; at least {least} "
            f"are needed (--df <= {(fmax - fmin) / (least - 1):.3g} Hz)"
        )
    return frequency_sweep(fmin, fmax, df)


def position_arg(text: str) -> str | float:
    """argparse type of ``--position``: ``midspan``, ``above_sleeper`` or a distance in m."""
    if text in NAMED_POSITIONS:
        return text
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(
            f"expected midspan, above_sleeper or a distance from a support in m, got {text!r}"
        )
    return value
