"""Pass-by noise change of a track treatment from its decay rates: the total rolling noise
(CNOSSOS-EU track + vehicle terms) beside the rail-only change.

    trackdecay noise --without A.csv --with B.csv -o DIR [--speed "130 km/h"] [--track M/M]
        [--wheel "920 mm"] [--rail-roughness M] [--wheel-roughness n] [--force]

A.csv and B.csv hold the decay rates without and with the treatment, one row per
one-third-octave band (nominal 50 Hz - 10 kHz, the same bands in both), with the header

    band_hz,tdr_db_per_m                 plain form
    position,band_hz,...,tdr_db_per_m    the output of 'trackdecay tdr' (pick --position)
    band_hz,decay_rate_db_per_m,...      the output of 'trackdecay en15461'

Lines starting with # are ignored. An en15461 file written with --compare-dampers or
--without also holds the untreated decay rates: give it as --with and leave out --without.

Writes into DIR (all files or none):

    bands.csv     per band: decay rates, roughness, contact filter, the component levels
                  (track, vehicle, total; without and with) [dB re 1 pW/m], the
                  rail_only_change_db = 10 lg(TDR_without/TDR_with), the total_change_db of
                  the rolling noise and its limit (track silenced)
    summary.json  a_weighted_total_change_db, a_weighted_rail_change_db (negative = quieter)
                  and every setting
    components.png  component levels and changes per band

CNOSSOS-EU tables: Directive (EU) 2015/996 Annex II Appendix G as amended by (EU) 2021/1226.
Track classes (Table G-3): M/S, M/M, M/H mono-block concrete sleeper with soft / medium /
hard rail pad, B/S, B/M, B/H bi-block, W wooden sleepers, D direct fastening on bridges.
Rail roughness E (EN ISO 3095) or M (average network); wheel roughness c (cast-iron tread
brakes), k (composite), n (disc brakes); or a measured spectrum, CSV wavelength_mm,level_db
[dB re 1 um] (the EN 15610 one-third-octave form). The track term covers rail and sleepers;
--rail-share sets the rail's part of it (default 1: the change applies to the whole term).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from trackdecay.errors import UserError
from trackdecay.noise.defaults import (
    DEFAULT_AXLES_PER_METRE,
    DEFAULT_RAIL_ROUGHNESS,
    DEFAULT_TRACK_CLASS,
    DEFAULT_WHEEL_ROUGHNESS,
)

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from trackdecay.noise.pass_by import NoiseChange

NAME = "noise"
HELP = "pass-by noise change of a track treatment (CNOSSOS-EU rolling noise) from its TDR"
ORDER = 35

RATE_COLUMNS = ("tdr_db_per_m", "decay_rate_db_per_m")
WITHOUT_COLUMN = "decay_rate_without_db_per_m"
#: Output files, in the order they are written.
OUTPUTS = ("bands.csv", "summary.json", "components.png")
#: Column names of bands.csv for the NoiseChange arrays, with their units.
CSV_COLUMNS = {
    "tdr_without": "tdr_without_db_per_m",
    "tdr_with": "tdr_with_db_per_m",
    "rail_roughness": "rail_roughness_db",
    "wheel_roughness": "wheel_roughness_db",
    "contact_filter": "contact_filter_db",
    "effective_roughness": "effective_roughness_db",
    "track_level": "track_level_db",
    "vehicle_level": "vehicle_level_db",
    "superstructure_level": "superstructure_level_db",
    "total_level": "total_level_db",
    "track_level_with": "track_level_with_db",
    "total_level_with": "total_level_with_db",
    "rail_change": "rail_only_change_db",
    "track_change": "track_change_db",
    "total_change": "total_change_db",
    "total_change_limit": "total_change_limit_db",
}


def register(parser: argparse.ArgumentParser) -> None:

    g = parser.add_argument_group("decay rates")
    g.add_argument("--with", dest="with_", metavar="B.csv", required=True,
                   help="decay rates with the treatment")  # fmt: skip
    g.add_argument(
        "--without",
        metavar="A.csv",
        default=None,
        help="decay rates without the treatment (default: the decay_rate_without_db_per_m "
        "column of the --with file)",
    )
    g.add_argument(
        "--position",
        default=None,
        help="with 'trackdecay tdr' files of several force positions: the one to use",
    )
    add_pass_by_options(parser)
    o = parser.add_argument_group("output")
    o.add_argument("-o", "--output", metavar="DIR", required=True, help="output folder")
    o.add_argument("--force", action="store_true", help="replace DIR if it is not empty")


def add_pass_by_options(parser: argparse.ArgumentParser, *, overrides: str | None = None) -> None:
    """The vehicle, track and model options of the pass-by change (read back with
    :func:`pass_by_options`, or :func:`trackdecay.config.pass_by.cli_values`); any command
    that reports a pass-by change can take them.

    ``overrides``: the study-file table they override (e.g. ``"[design.pass_by]"``); then
    an option not given is ``None`` and the table (else the default) applies.
    """

    def default(value: object) -> object:
        return None if overrides else value

    title = "vehicle and track (CNOSSOS-EU classes)"
    v = parser.add_argument_group(title + (f"; override {overrides}" if overrides else ""))
    v.add_argument(
        "--speed", default=default("130 km/h"), help='train speed with unit (default "130 km/h")'
    )
    v.add_argument(
        "--track",
        default=default(DEFAULT_TRACK_CLASS),
        help=f"track class of Table G-3 (default {DEFAULT_TRACK_CLASS}; see above)",
    )
    v.add_argument(
        "--wheel",
        default=default("920 mm"),
        help='wheel diameter: 680, 840, 920 or 1200 mm (default "920 mm")',
    )
    v.add_argument(
        "--wheel-load",
        default=default("50 kN"),
        help="wheel load for the contact filter: 25, 50 or 100 kN (wheels > 800 mm), 50 kN "
        'otherwise (default "50 kN")',
    )
    v.add_argument(
        "--rail-roughness",
        default=default(DEFAULT_RAIL_ROUGHNESS),
        help=f"E, M or a CSV wavelength_mm,level_db (default {DEFAULT_RAIL_ROUGHNESS})",
    )
    v.add_argument(
        "--wheel-roughness",
        default=default(DEFAULT_WHEEL_ROUGHNESS),
        help=f"c, k, n or a CSV wavelength_mm,level_db (default {DEFAULT_WHEEL_ROUGHNESS})",
    )
    v.add_argument(
        "--roughness",
        metavar="FILE",
        default=None,
        help="measured combined wheel + rail roughness, CSV wavelength_mm,level_db (replaces "
        "--rail-roughness and --wheel-roughness)",
    )
    v.add_argument("--superstructure", action="store_true", default=default(False),
                   help="add the freight-wagon superstructure term")  # fmt: skip
    m = parser.add_argument_group("model choices")
    m.add_argument(
        "--rail-share",
        type=float,
        default=default(1.0),
        help="the rail's fraction of the track term's sound power, in (0, 1], every band "
        "(default 1: the TDR change applies to the whole track term)",
    )
    m.add_argument(
        "--axles-per-metre",
        type=float,
        default=default(DEFAULT_AXLES_PER_METRE),
        help=f"axles per metre of train [1/m] (default {DEFAULT_AXLES_PER_METRE:g}; "
        "levels only, no change depends on it)",
    )
    m.add_argument(
        "--interpolation",
        choices=["energy", "level"],
        default=default("energy"),
        help="wavelength-to-frequency reading of the roughness (default energy)",
    )
    m.add_argument(
        "--over",
        choices=["all", "treated"],
        default=default("all"),
        help="A-weighted sums over all bands 50 Hz - 10 kHz (untreated bands unchanged; "
        "default) or over the bands with decay rates only",
    )


# --------------------------------------------------------------------------- reading


def _rows(path: str) -> Iterator[tuple[int, list[str]]]:
    """Non-blank, non-comment rows with their line numbers, cells stripped."""
    from trackdecay.io.measurements import csv_rows

    for line, row in csv_rows(path):
        yield line, [c.strip() for c in row]


def read_decay_rates(
    path: str, position: str | None, want_without: bool = False
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
    """(nominal bands [Hz], decay rates [dB/m], untreated rates or None) of a CSV file."""
    import numpy as np

    from trackdecay.io.measurements import csv_number as _number

    rows = iter(_rows(path))
    first = next(rows, None)
    expected = "band_hz,tdr_db_per_m (or a 'trackdecay tdr' / 'trackdecay en15461' output)"
    if first is None:
        raise UserError(f"{path}: empty file; expected the header {expected}")
    names = first[1]
    col = {n: i for i, n in enumerate(names)}
    rate = next((c for c in RATE_COLUMNS if c in col), None)
    if "band_hz" not in col or rate is None:
        raise UserError(
            f"{path}: no band_hz and tdr_db_per_m columns; expected the header {expected}"
        )
    data: list[tuple[str, float, float, float]] = []
    lines: list[int] = []
    for line, row in rows:
        lines.append(line)
        if len(row) != len(names):
            raise UserError(f"{path}, line {line}: {len(row)} fields, the header has {len(names)}")
        where = row[col["position"]] if "position" in col else ""
        without = math.nan
        if want_without and WITHOUT_COLUMN in col:
            without = _number(row[col[WITHOUT_COLUMN]], WITHOUT_COLUMN, line, path)
        data.append(
            (
                where,
                _number(row[col["band_hz"]], "band_hz", line, path),
                _number(row[col[rate]], rate, line, path),
                without,
            )
        )
    if not data:
        raise UserError(f"{path}: no data rows after the header")
    _check_rates(path, rate, data, lines)
    positions = list(dict.fromkeys(d[0] for d in data))
    if position is not None:
        if "position" not in col:
            raise UserError(f"--position {position!r}: {path} has no position column")
        if position not in positions:
            raise UserError(
                f"--position {position!r} is not in {path}; accepted: {', '.join(positions)}"
            )
        data = [d for d in data if d[0] == position]
    elif len(positions) > 1:
        raise UserError(
            f"{path} holds the positions {', '.join(positions)}; choose one with --position"
        )
    band = np.array([d[1] for d in data])
    values = np.array([d[2] for d in data])
    untreated = np.array([d[3] for d in data]) if want_without and WITHOUT_COLUMN in col else None
    return band, values, untreated


def _check_rates(
    path: str, rate: str, data: list[tuple[str, float, float, float]], lines: list[int]
) -> None:
    """Bands must be CNOSSOS-EU nominal bands; decay rates > 0 (one line naming the row)."""
    from trackdecay.noise.cnossos_tables import FREQUENCY_BANDS

    for (_, band, value, without), line in zip(data, lines, strict=True):
        if not any(math.isclose(band, b, rel_tol=1e-6) for b in FREQUENCY_BANDS):
            raise UserError(
                f"{path}, line {line}: band_hz = {band:g} is not a nominal one-third-octave "
                "band of 50-10000 Hz"
            )
        if value <= 0:
            raise UserError(f"{path}, line {line}: {rate} = {value:g}; decay rates must be > 0")
        if not math.isnan(without) and without <= 0:
            raise UserError(
                f"{path}, line {line}: {WITHOUT_COLUMN} = {without:g}; decay rates must be > 0"
            )


# --------------------------------------------------------------------------- writing


def _cell(value: float) -> str:
    return f"{value:.6g}" if math.isfinite(value) else ""


def write_bands(result: NoiseChange, path: Path) -> None:
    with path.open("w", encoding="utf-8", newline="") as handle:
        w = csv.writer(handle, lineterminator="\n")
        w.writerow(["band_hz", "centre_hz", "treated", *CSV_COLUMNS.values()])
        for i, band in enumerate(result.band):
            w.writerow(
                [
                    f"{band:g}",
                    f"{result.centre[i]:.6g}",
                    "true" if result.treated[i] else "false",
                    *(_cell(float(getattr(result, name)[i])) for name in CSV_COLUMNS),
                ]
            )


def _write_all(result: NoiseChange, out: Path, force: bool) -> None:
    """Write every output into a temporary folder beside ``out`` and rename it into place."""
    from trackdecay.io import publish

    out.parent.mkdir(parents=True, exist_ok=True)
    tmp: Path | None = None
    old: Path | None = None
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
        publish(tmp)
        write_bands(result, tmp / OUTPUTS[0])
        text = json.dumps(result.summary(), indent=1, allow_nan=False)
        (tmp / OUTPUTS[1]).write_text(text + "\n", encoding="utf-8")
        import matplotlib.pyplot as plt

        fig = result.figure()
        fig.savefig(tmp / OUTPUTS[2], dpi=110)
        plt.close(fig)
        for name in OUTPUTS:
            publish(tmp / name)
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, old / "previous")
        os.replace(tmp, out)
        tmp = None
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)


# --------------------------------------------------------------------------- running


def pass_by_options(args: argparse.Namespace) -> dict[str, Any]:
    """Keyword arguments of :func:`trackdecay.pass_by_change` from the options of
    :func:`add_pass_by_options`; ``UserError`` naming the option."""
    from trackdecay.config.pass_by import KEYS, build_pass_by, cli_values, parse_pass_by

    fields = parse_pass_by(cli_values(args))
    return dict(build_pass_by(fields, dict.fromkeys(KEYS)).keywords())


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from trackdecay.io import check_output_folder
    from trackdecay.noise.pass_by import pass_by_change
    from trackdecay.report import check_output_dir

    check_output_folder(args.output)  # before computing
    out = check_output_dir(args.output, args.force)
    try:
        from trackdecay.plotting import use_headless_backend
    except ImportError:
        raise UserError("the figure needs matplotlib (pip install 'trackdecay[plot]')") from None
    options = pass_by_options(args)
    band, with_, untreated = read_decay_rates(args.with_, args.position, args.without is None)
    if args.without is not None:
        band_without, without, _ = read_decay_rates(args.without, args.position)
    elif untreated is not None:
        band_without, without = band, untreated
    else:
        raise UserError(
            f"--without is missing and {args.with_} has no {WITHOUT_COLUMN} column; give the "
            "decay rates without the treatment"
        )
    if band_without.shape != band.shape or not np.allclose(band_without, band, rtol=1e-9):
        raise UserError(
            f"the bands without ({band_without.size} bands) and with the treatment "
            f"({band.size} bands) differ; give both over the same bands"
        )
    reference = Path(args.without).name if args.without else "its untreated column"
    label = f"{Path(args.with_).name} against {reference}"
    try:
        result = pass_by_change(without, with_, band=band, label=label, **options)
    except ValueError as exc:  # the wheel's table columns, bands in a position's order
        message = (
            str(exc).replace("wheel_diameter =", "--wheel").replace("wheel_load =", "--wheel-load")
        )
        raise UserError(message) from None
    use_headless_backend()
    _write_all(result, out, args.force)
    s = result.settings
    treated = result.band[result.treated]
    print(
        f"A-weighted change, rail-radiated sound only: {result.a_weighted_rail_change:+.2f} dB; "
        f"total pass-by rolling noise: {result.a_weighted_total_change:+.2f} dB "
        f"(track {s['track_class']}, wheel {s['wheel_diameter_m'] * 1000:g} mm, "
        f"{s['speed_km_per_h']:g} km/h; decay rates {treated[0]:g}-{treated[-1]:g} Hz)",
        file=sys.stderr,
    )
    if treated[0] > 100 or treated[-1] < 5000:
        print(
            "note: the decay rates do not cover 100-5000 Hz; the other bands are taken as "
            "unchanged by the treatment",
            file=sys.stderr,
        )
    print(f"wrote {', '.join(str(out / n) for n in OUTPUTS)}", file=sys.stderr)
    return 0
