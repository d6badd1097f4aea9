"""Options and helpers shared by several subcommands."""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from trackdecay.commands._choices import POSITIONS
from trackdecay.errors import UserError
from trackdecay.io.formats import FORMATS

if TYPE_CHECKING:  # the parser is built without numpy and the model: see run() of commands
    import numpy as np
    from numpy.typing import NDArray

    from trackdecay import config as config_module
    from trackdecay.model import Track
    from trackdecay.report.style import PlotStyle
    from trackdecay.response import SolverInfo, WaveField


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
        from trackdecay.presets import reference_track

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
    """Check ``-o``, ``--plot`` and ``--format`` before computing; returns the format.

    Each target must be a regular file (or not exist yet; an existing one only with
    ``--force``) in a folder that can be written in; ``--plot`` needs matplotlib. Write the
    outputs with :func:`trackdecay.io.atomic_files`, so that they appear together or not at
    all.
    """
    from trackdecay.io import check_output_file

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
        require_matplotlib("--plot")
        targets.append(("--plot", plot))
    if plot and output != "-" and Path(plot).resolve() == Path(output).resolve():
        raise UserError(f"--plot and -o name the same file {output!r}")
    for flag, name in targets:
        check_output_file(name, flag, force)
    return fmt


def require_matplotlib(what: str) -> None:
    """Refuse ``what`` (an option or a command) before any computation when matplotlib is
    not installed."""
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
    from trackdecay.study.settings import (
        MAX_FREQUENCIES,
        MAX_FREQUENCY,
        frequency_sweep,
        sweep_size,
    )

    for name, value in (("--fmin", fmin), ("--fmax", fmax), ("--df", df)):
        if not math.isfinite(value) or value <= 0:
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
    """argparse type of ``--position``: a position as a study file gives one, by the same rule
    (:func:`trackdecay.config.positions.parse_position_text`): ``midspan``, ``above_sleeper``
    (a near miss gets a "did you mean"), a distance from a support in m, or one with its unit
    (``"136 mm"``), within :data:`~trackdecay.positions.POSITION_LIMIT`.

    The rule is imported when a value is given, not when the parser is built (``--help``);
    a named position, the options' default, needs none of it.
    """
    if text in POSITIONS:
        return text
    from trackdecay.config.positions import parse_position_text

    try:
        return parse_position_text(text)
    except UserError as exc:  # argparse names the option: "argument --position: <message>"
        raise argparse.ArgumentTypeError(str(exc)) from None


# --------------------------------------------------------------------------------------------
# Resources: estimated before computing (trackdecay.study.resources)


def note(text: str) -> None:
    """A one-line note on standard error (estimates, validity statements)."""
    print(f"note: {text}", file=sys.stderr)


def attachments_of(track: Track, n_supports: int) -> int:
    """Supports and dampers of a truncated zone of ``n_supports`` supports."""
    per_bay = len(track.damper_positions or ()) / track.bays_per_period
    return math.ceil(n_supports * (1 + per_bay))


def solver_resources(
    track: Track, method: str | None, n_freq: int, n_supports: int | None
) -> tuple[str, int]:
    """The solver of ``--method`` and the attachments of its dense system (0 for periodic),
    checked against the memory limit, with a note when the dense solves will take long.

    Returns
    -------
    solver : str
    n_attachments : int
    """
    from trackdecay.response import MAX_SUPPORTS, resolve_method
    from trackdecay.study import resources

    solver = resolve_method(track, method)  # type: ignore[arg-type]
    if solver != "truncated":
        return solver, 0
    n = attachments_of(track, n_supports or MAX_SUPPORTS)
    setting = f"--n-supports {n_supports}" if n_supports else "--method truncated"
    resources.check_memory(
        resources.truncated_system_bytes(n),
        setting,
        f"the dense system of {n} attachments of the truncated solver",
        "use fewer supports, or the periodic solver (--method periodic)",
    )
    seconds = resources.truncated_seconds(n_freq, n)
    if n_supports and seconds > LONG_SECONDS:
        note(
            f"{setting}: {n_freq} dense solves of {n} unknowns take about "
            f"{resources.format_seconds(seconds)}"
        )
    return solver, n


#: Work longer than this [s] gets a note with its estimated time.
LONG_SECONDS = 60.0


def merge_solvers(infos: Sequence[SolverInfo]) -> SolverInfo:
    """One :class:`SolverInfo` for pieces of one computation: the largest truncated zone and
    error estimate."""
    first = infos[0]
    if first.method != "truncated" or len(infos) == 1:
        return first
    return dataclasses.replace(
        first,
        n_supports=max(i.n_supports or 0 for i in infos),
        error_estimate=max(i.error_estimate or 0.0 for i in infos),
    )


def field_in_pieces(
    compute: Callable[[NDArray[np.float64]], WaveField],
    frequency: NDArray[np.float64],
    n_points: int,
    solver: str,
    n_attachments: int,
    setting: str,
    hint: str = "",
) -> WaveField:
    """``compute(frequency)`` in pieces of the frequency axis that fit the memory limit
    (:func:`trackdecay.study.resources.frequency_chunks`), joined into one field."""
    import numpy as np

    from trackdecay.response import WaveField
    from trackdecay.study import resources

    result, work = resources.field_bytes(frequency.size, n_points, solver, n_attachments)
    what = f"a field of {frequency.size} frequencies x {n_points} points"
    parts = [
        compute(frequency[piece])
        for piece in resources.frequency_chunks(frequency.size, result, work, setting, what, hint)
    ]
    if len(parts) == 1:
        return parts[0]
    return WaveField(
        frequency,
        parts[0].x,
        np.concatenate([p.values for p in parts]),
        parts[0].force_position,
        merge_solvers([p.solver for p in parts]),
    )


#: Array libraries xarray imports at its first check of whether some data is one of their
#: arrays, with the module whose import that is.
ARRAY_LIBRARIES = {"dask": "dask.array", "pint": "pint"}


def numpy_only_xarray() -> None:
    """Spare this process xarray's imports of ``dask.array`` (a second of start-up: it
    brings scipy.sparse and scipy.fft) and pint (a quarter of a second) where they are
    installed.

    xarray imports them at its first check of whether some data is a Dask array or a pint
    quantity; a run builds numpy arrays only (its Dask workers, if any, are other processes,
    and a unit string becomes a float), so in this process of ours that check is told such
    arrays do not exist. Nothing changes when xarray keeps its cache of array types
    elsewhere, or for a library already imported.

    A stopgap: it writes into xarray's private cache of array types (guarded, so that a
    change there only costs the import again), until xarray's own checks skip a numpy array
    without asking Dask (pydata/xarray#11354). Used by ``run`` and ``paper``, whose data are
    numpy arrays only.
    """
    from xarray.namedarray import pycompat

    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    kind = getattr(pycompat, "DuckArrayModule", None)
    version = getattr(pycompat, "Version", None)
    if not isinstance(cache, dict) or kind is None or version is None:
        return
    for name, module in ARRAY_LIBRARIES.items():
        if name in cache or module in sys.modules:
            continue
        none = object.__new__(kind)
        none.module, none.version, none.type, none.available = None, version("0"), (), False
        cache[name] = none
