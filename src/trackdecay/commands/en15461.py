"""Track decay rate per EN 15461 from measured transfer functions or from a model track,
compared with the ISO 3095 reference-track limits.

Measured data (impact hammer at the EN 15461 positions, response transducer at x_0):

    trackdecay en15461 DATA.csv --bay 0.6 --direction vertical -o tdr.csv --plot tdr.png

DATA.csv is in long form, one row per position and frequency line, positions [m] measured
from the response point, starting at 0 and increasing, the same frequency axis at every
position, with one of the headers

    position_m,frequency_hz,real,imag    narrow-band transfer function (mobility,
                                         receptance or accelerance: only ratios matter)
    position_m,band_hz,level             one-third-octave band magnitude (linear, > 0)

Lines starting with # are ignored. The bay is reported and the positions are checked
against the EN 15461 grid for it.

Virtual measurement on a track of the reference study (vertical; force and response point
at mid-span, the 29 EN 15461 positions of the track's bay):

    trackdecay en15461 --model --pad soft --ballast tamped --bay short --dampers -o tdr.csv

With --model two columns follow the six below: tdr_paper_db_per_m (the reference study's
TDR, model.md §7) and principal_wave_db_per_m (8.686 Re(mu) / period of the least
attenuated Floquet wave, reduced to a band value as EN 15461 would measure it alone).

Output CSV header (first six columns always):

    band_hz,decay_rate_db_per_m,suitable,far_field_drop_db,iso3095_limit_db_per_m,meets_limit

suitable is true when DR >= 2 DR_min (DR_min = 4.343 / x_max) and the band level at the
farthest position is at least 10 dB below that at x_0; for an unsuitable band the decay rate
is only an upper bound (so meets_limit = true there proves nothing). iso3095_limit_db_per_m
and meets_limit are empty where EN ISO 3095:2013 sets no limit (below 250 Hz, above 5 kHz).

Noise change: --compare-dampers (with --model) or --without FILE (measured data without
the treatment) add the columns decay_rate_without_db_per_m, suitable_without,
rail_noise_change_db = 10 lg(DR_without / DR_with) (the rail-radiated sound only: it holds
where the rail dominates the radiated noise) and total_noise_change_db (the whole pass-by
rolling noise, CNOSSOS-EU: the wheel's share is unchanged; the vehicle and track options of
'trackdecay noise' set it), and print both A-weighted single numbers on the same CNOSSOS-EU
spectrum. --rail-spectrum FILE (header band_hz,level_db) adds the rail-only number for that
rail vibration spectrum.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from trackdecay.commands._common import (
    add_track_options,
    check_outputs,
    track_from_args,
)
from trackdecay.commands.noise import add_pass_by_options, pass_by_options
from trackdecay.en15461.defaults import DEFAULT_LINES_PER_BAND
from trackdecay.errors import UserError

if TYPE_CHECKING:
    from trackdecay.en15461 import EN15461Result
    from trackdecay.model import Track

NAME = "en15461"
HELP = "EN 15461 track decay rate from measured or model transfer functions, ISO 3095 check"
ORDER = 30

#: The six columns every output starts with.
COLUMNS = (
    "band_hz",
    "decay_rate_db_per_m",
    "suitable",
    "far_field_drop_db",
    "iso3095_limit_db_per_m",
    "meets_limit",
)
#: Positions within this distance [m] of the EN 15461 grid count as on it.
GRID_TOLERANCE = 0.005
#: Highest frequency [Hz] up to which a vertical Timoshenko beam represents the rail's
#: vertical vibration well (D. J. Thompson, Railway Noise and Vibration, Elsevier 2009,
#: ch. 3): above it the cross-section deforms.
BEAM_MODEL_LIMIT = 2500.0


def model_validity_note(track: Track, band_max: float) -> str | None:
    """Where the vertical Timoshenko model of a virtual measurement stops being adequate, when
    the bands reach beyond it (``None`` otherwise)."""
    if band_max <= BEAM_MODEL_LIMIT:
        return None
    rail = track.rail
    omega_c = math.sqrt(rail.shear_coefficient * rail.shear_modulus * rail.area) / math.sqrt(
        rail.density * rail.second_moment
    )
    cutoff_khz = omega_c / (2 * math.pi) / 1000
    return (
        f"model validity: the vertical Timoshenko beam represents the rail up to about "
        f"{BEAM_MODEL_LIMIT / 1000:g} kHz; above it the cross-section deforms (web bending, "
        "foot flapping, whose waves cut on at 4-6 kHz on standard rails), and on a real track "
        "vertical and lateral motion couple (off-centre wheel contact, rail inclination), "
        f"which this vertical model leaves out: bands above {BEAM_MODEL_LIMIT / 1000:g} kHz "
        f"are indicative only (the model's own shear cut-off is {cutoff_khz:.1f} kHz)"
    )


# --------------------------------------------------------------------------- options


def _bay(text: str) -> str | float:
    if text in ("short", "long"):
        return text
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected short, long or a length in m, got {text!r}"
        ) from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"the bay must be a length > 0 m, got {text!r}")
    return value


BAY_HELP = (
    "sleeper bay: with DATA.csv the bay of the measured track in m (required; 0.6 for a rail "
    "without periodic supports); with --model short (0.544 m, default), long (0.595 m) or a "
    "length in m"
)


def register(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "data",
        nargs="?",
        metavar="DATA.csv",
        help="measured transfer functions (see the header formats above)",
    )
    parser.add_argument(
        "--model",
        action="store_true",
        help="virtual measurement on a reference-study track instead of DATA.csv",
    )
    parser.add_argument(
        "--direction",
        choices=["vertical", "lateral"],
        default="vertical",
        help="direction of the measurement, selects the ISO 3095 limit (default: vertical;"
        " the model is vertical only)",
    )
    add_track_options(parser, bay_type=_bay, bay_default=None, bay_help=BAY_HELP)
    g = parser.add_argument_group("bands")
    g.add_argument(
        "--band-min",
        type=float,
        default=100.0,
        help="lowest band, nominal [Hz] (default 100; bands the data do not span are dropped)",
    )
    g.add_argument(
        "--band-max", type=float, default=5000.0, help="highest band, nominal [Hz] (default 5000)"
    )
    g.add_argument(
        "--base",
        type=int,
        choices=[10, 2],
        default=10,
        help="IEC 61260-1 band system, base 10 (default) or base 2",
    )
    m = parser.add_argument_group("virtual measurement (--model)")
    m.add_argument(
        "--lines-per-band",
        type=int,
        default=DEFAULT_LINES_PER_BAND,
        help=f"frequency lines computed per band (default {DEFAULT_LINES_PER_BAND})",
    )
    m.add_argument(
        "--method",
        choices=["truncated", "periodic"],
        default=None,
        help="solver (default: the package default for the track)",
    )
    n = parser.add_argument_group(
        "noise change (--compare-dampers or --without): rail-radiated sound and total pass-by"
    )
    n.add_argument(
        "--compare-dampers",
        action="store_true",
        help="with --model: compute the track with and without the rail dampers; the first "
        "six columns are for the track with dampers",
    )
    n.add_argument(
        "--without",
        metavar="FILE",
        default=None,
        help="with DATA.csv: the same measurement on the track without the treatment",
    )
    n.add_argument(
        "--rail-spectrum",
        metavar="FILE",
        default=None,
        help="rail vibration level per band (CSV band_hz,level_db): also give the "
        "A-weighted rail-only change for this spectrum",
    )
    add_pass_by_options(parser)
    parser.add_argument(
        "-o", "--output", default="-", help="output CSV file (default: standard output)"
    )
    parser.add_argument(
        "--plot",
        default=None,
        metavar="FILE",
        help="also write a figure (PNG/SVG/PDF, from the suffix); needs matplotlib",
    )
    parser.add_argument("--force", action="store_true", help="overwrite existing output files")


# --------------------------------------------------------------------------- running


def _from_measurement(
    path: str, args: argparse.Namespace, bay: float | None, label: str
) -> EN15461Result:
    from trackdecay.en15461 import from_band_levels, from_transfer_function
    from trackdecay.io import read_measurement

    data = read_measurement(path)
    try:
        if data.kind == "narrow":
            return from_transfer_function(
                data.axis,
                data.values,
                data.positions,
                fmin=args.band_min,
                fmax=args.band_max,
                base=args.base,
                direction=args.direction,
                sleeper_bay=bay,
                label=label,
            )
        keep = (data.axis >= args.band_min) & (data.axis <= args.band_max)
        if not keep.any():
            raise UserError(f"{path}: no band between {args.band_min:g} and {args.band_max:g} Hz")
        return from_band_levels(
            data.axis[keep],
            data.values[keep],
            data.positions,
            base=args.base,
            direction=args.direction,
            sleeper_bay=bay,
            label=label,
        )
    except ValueError as exc:
        if isinstance(exc, UserError):
            raise
        raise UserError(f"{path}: {exc}") from None


def _grid_note(result: EN15461Result, bay: float) -> str:
    import numpy as np

    from trackdecay import en15461

    grid = en15461.position_grid(bay)
    x = result.positions
    if x.size == grid.size and np.allclose(x, grid, rtol=0, atol=GRID_TOLERANCE):
        return f"positions: the 29-point EN 15461 grid for a {bay:g} m bay"
    return (
        f"positions: {x.size} points up to {x[-1]:g} m, not the 29-point EN 15461 grid for a "
        f"{bay:g} m bay (0 to {grid[-1]:g} m); the decay rate uses the positions given"
    )


def _model_track(args: argparse.Namespace, dampers: bool) -> Track:
    """The track of --config, or the preset track of the shared track options with a bay
    given by name or in m."""
    from trackdecay.model import Track

    if args.config is not None:
        track = track_from_args(args)
        if dampers and not track.has_dampers:
            raise UserError(
                f"--compare-dampers needs a track with dampers; the track of --config "
                f"{args.config} has none (set track.damper in the file)"
            )
        return track
    bay = "short" if args.bay is None else args.bay
    if not isinstance(bay, str):
        _check_bay(bay)
    named = bay if isinstance(bay, str) else "short"
    track = track_from_args(argparse.Namespace(**{**vars(args), "bay": named, "dampers": dampers}))
    if isinstance(bay, str):
        return track
    name = f"{args.pad} pad, {args.ballast} ballast, {bay:g} m bay" + (
        ", dampers" if dampers else ""
    )
    return Track(track.rail, track.support, bay, track.damper, None, 1, name)


def _check_bay(bay: float) -> None:
    from trackdecay.config.tracks import MAX_BAY, MIN_BAY

    if not MIN_BAY <= bay <= MAX_BAY:
        raise UserError(
            f"--bay {bay:g} m is out of range; accepted: a sleeper bay in "
            f"[{MIN_BAY:g}, {MAX_BAY:g}] m (0.6 for a rail without periodic supports)"
        )


def _comparison_columns(
    result: EN15461Result,
    without: EN15461Result,
    args: argparse.Namespace,
    what: str,
) -> EN15461Result:
    from trackdecay.en15461 import with_rail_noise_change
    from trackdecay.io import read_rail_spectrum
    from trackdecay.noise.pass_by import pass_by_change

    spectrum = args.rail_spectrum
    level = None if spectrum is None else read_rail_spectrum(spectrum, result.band)
    name = "flat rail vibration spectrum" if spectrum is None else f"rail spectrum {spectrum}"
    try:
        changed = with_rail_noise_change(result, without, level, what, name)
        noise = pass_by_change(
            without.decay_rate, result.decay_rate, band=result.band, **pass_by_options(args)
        )
    except ValueError as exc:
        if isinstance(exc, UserError):
            raise
        raise UserError(str(exc)) from None
    return with_pass_by_change(changed, noise, what, keep_rail_spectrum=spectrum is not None)


def with_pass_by_change(
    result: EN15461Result, noise: Any, what: str, keep_rail_spectrum: bool
) -> EN15461Result:
    """``result`` (with its rail-noise change) with the total pass-by change of ``noise``
    (a :class:`~trackdecay.NoiseChange`): the column ``total_noise_change_db`` and notes
    giving the rail-only and the total A-weighted changes on the same CNOSSOS-EU spectrum."""
    import numpy as np

    rows = np.searchsorted(noise.band, result.band)
    s = noise.settings
    spectrum = (
        f"CNOSSOS-EU rolling noise: track {s['track_class']}, wheel "
        f"{s['wheel_diameter_m'] * 1000:g} mm, {s['speed_km_per_h']:g} km/h"
    )
    notes = [
        f"A-weighted change with {what} ({spectrum}): rail-radiated sound only "
        f"{noise.a_weighted_rail_change:+.1f} dB; total pass-by rolling noise "
        f"{noise.a_weighted_total_change:+.1f} dB (the wheel's share is unchanged)",
    ]
    notes += [n for n in result.notes if keep_rail_spectrum or not n.startswith("A-weighted")]
    return dataclasses.replace(
        result,
        extra={**result.extra, "total_noise_change_db": noise.total_change[rows]},
        notes=tuple(notes),
    )


def _run_model(args: argparse.Namespace) -> EN15461Result:
    from trackdecay import en15461
    from trackdecay.bands import third_octave_bands
    from trackdecay.en15461 import virtual_measurement
    from trackdecay.study import resources
    from trackdecay.study.settings import MAX_FREQUENCIES

    if args.direction != "vertical":
        raise UserError("--model computes the vertical direction only; drop --direction")
    if args.without:
        raise UserError("--without goes with DATA.csv; with --model use --compare-dampers")
    n_bands = len(third_octave_bands(args.band_min, args.band_max, args.base))
    most = MAX_FREQUENCIES // n_bands
    if not 1 <= args.lines_per_band <= most:
        raise UserError(
            f"--lines-per-band {args.lines_per_band} is out of range; accepted: 1 to {most} "
            f"({n_bands} bands, at most {MAX_FREQUENCIES} frequencies in all)"
        )
    lines = n_bands * args.lines_per_band
    resources.check_memory(
        lines * (resources.BYTES_PER_FREQUENCY + len(en15461.POSITIONS_IN_BAYS) * 16 * 8),
        f"--lines-per-band {args.lines_per_band}",
        f"the transfer functions at {lines} frequency lines",
    )
    track = _model_track(args, dampers=args.dampers or args.compare_dampers)
    options = {
        "fmin": args.band_min,
        "fmax": args.band_max,
        "base": args.base,
        "lines_per_band": args.lines_per_band,
        "method": args.method,
    }
    try:
        result = virtual_measurement(track, side_by_side=True, **options)
        if args.compare_dampers:
            without = virtual_measurement(
                track.without_dampers(), label=f"{track.name} without dampers", **options
            )
    except ValueError as exc:
        raise UserError(str(exc)) from None
    if args.compare_dampers:
        result = _comparison_columns(result, without, args, "rail dampers")
    return result


def _cell(value: float, fmt: str) -> str:
    return "" if not math.isfinite(value) else format(value, fmt)


def _flag(value: bool) -> str:
    return "true" if value else "false"


def write_csv(result: EN15461Result, handle: Any) -> None:
    """The six required columns, then any extra columns of the result."""
    w = csv.writer(handle, lineterminator="\n")
    extra = list(result.extra)
    w.writerow([*COLUMNS, *extra])
    limit, has, meets = result.limit, result.has_limit, result.meets_limit
    suitable = result.suitable
    for i, band in enumerate(result.band):
        row = [
            f"{band:g}",
            f"{result.decay_rate[i]:.6g}",
            _flag(bool(suitable[i])),
            f"{result.far_field_drop[i]:.2f}",
            _cell(float(limit[i]), ".2f"),
            _flag(bool(meets[i])) if has[i] else "",
        ]
        for key in extra:
            value = float(result.extra[key][i])
            if key.startswith("suitable"):
                row.append("" if not math.isfinite(value) else _flag(bool(value)))
            else:
                row.append(_cell(value, ".6g"))
        w.writerow(row)


def _figure(result: EN15461Result, model: bool) -> Any:
    try:
        from trackdecay.plotting import use_headless_backend
    except ImportError:
        raise UserError("--plot needs matplotlib (pip install 'trackdecay[plot]')") from None
    use_headless_backend()
    ax = result.plot(valid_up_to=BEAM_MODEL_LIMIT if model else None)
    title = "Track decay rate, EN 15461" + (f" — {result.label}" if result.label else "")
    ax.set_title(title, fontsize="small")
    return ax.figure


def run(args: argparse.Namespace) -> int:
    from trackdecay.bands import band_index
    from trackdecay.presets import BAYS

    check_outputs(args)  # -o / --plot: suffix, existing files (--force), before computing
    if args.model and args.data:
        raise UserError("give either DATA.csv or --model, not both")
    if args.rail_spectrum and not (args.compare_dampers or args.without):
        raise UserError(
            "--rail-spectrum weights a noise change: give it with --compare-dampers (--model) "
            "or --without FILE"
        )
    if not args.model and not args.data:
        raise UserError("give a measurement file DATA.csv or --model")
    if args.band_max < args.band_min:
        raise UserError(f"--band-max {args.band_max:g} is below --band-min {args.band_min:g}")
    for name, value in (("--band-min", args.band_min), ("--band-max", args.band_max)):
        try:
            band_index(value)
        except ValueError as exc:
            raise UserError(f"{name}: {exc}") from None
    if args.model:
        result = _run_model(args)
        messages = [f"solver: {result.solver.describe()}"] if result.solver else []
        validity = model_validity_note(_model_track(args, False), float(result.band.max()))
        if validity:
            result = result.with_extra(notes=(validity,))
    else:
        if args.compare_dampers:
            raise UserError("--compare-dampers goes with --model; with DATA.csv use --without")
        if args.bay is None:
            raise UserError("--bay is required with DATA.csv (the measured track's bay in m)")
        bay = BAYS[args.bay] if isinstance(args.bay, str) else float(args.bay)
        _check_bay(bay)
        result = _from_measurement(args.data, args, bay, Path(args.data).stem)
        messages = [_grid_note(result, bay)]
        if args.without:
            without = _from_measurement(args.without, args, bay, Path(args.without).stem)
            result = _comparison_columns(result, without, args, "the treatment")
    from trackdecay.io import atomic_files, save_figure

    figure = _figure(result, args.model) if args.plot else None  # drawn first: it may fail
    with atomic_files() as files:
        if args.output == "-":
            write_csv(result, sys.stdout)
        else:
            with files.open(args.output) as handle:
                write_csv(result, handle)
        if figure is not None:
            import matplotlib.pyplot as plt

            save_figure(figure, args.plot, files)
            plt.close(figure)
    bad = result.band[~result.suitable]
    messages.append(
        f"DR_min = {result.floor:.3g} dB/m; "
        + (
            f"unsuitable bands (value is an upper bound): {', '.join(f'{b:g}' for b in bad)} Hz"
            if bad.size
            else "all bands suitable"
        )
    )
    messages.extend(result.notes)
    for line in messages:
        print(line, file=sys.stderr)
    return 0
