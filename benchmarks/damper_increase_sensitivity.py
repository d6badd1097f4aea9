"""Is the paper's 4.09 dB/m largest TDR increase (stiff pads, bay 0.544 m) a numerical choice?

The report puts the paper's printed largest increase beside ours (3.89 dB/m, 630 Hz band,
force at mid-span, tamped ballast). This script recomputes that increase under the choices
the paper leaves open: the partition length and the frequency points per band (periodic
solver), and the paper's own truncated Green's-function solver with N supports. If none of
them reaches 4.09 dB/m, the difference does not come from those choices (the report's note).

Run:  .venv/bin/python benchmarks/damper_increase_sensitivity.py      (about a minute)
"""

from __future__ import annotations

import warnings

import trackdecay as td
from trackdecay import decay
from trackdecay.bands import third_octave_bands
from trackdecay.decay_result import PARTITION_EXTENT_BAYS, POINTS_PER_BAND
from trackdecay.response import displacement, resolve_position

PRINTED = 4.09  # dB/m, as issue 10 quotes the paper


def _tracks() -> tuple[td.Track, td.Track]:
    return tuple(  # type: ignore[return-value]
        td.reference_track(pad="stiff", ballast="tamped", bay="short", dampers=d)
        for d in (False, True)
    )


def periodic_rows() -> list[tuple[str, float]]:
    bands = third_octave_bands(100, 2000)
    rows = []
    for extent in (8, 32, PARTITION_EXTENT_BAYS):
        for points in (4, 16, POINTS_PER_BAND):
            rates = [
                td.track_decay_rate(
                    t, "midspan", bands, partition_extent_bays=extent, points_per_band=points
                ).values
                for t in _tracks()
            ]
            gain = rates[1] - rates[0]
            rows.append((f"periodic, {extent} bays, N_f = {points}", float(gain.max())))
    return rows


def truncated_rows() -> list[tuple[str, float]]:
    bands = third_octave_bands(500, 1000)
    rows = []
    for n_supports in (61, 121, 241):
        for extent in (16, 30):
            rates = []
            for track in _tracks():
                x0, _ = resolve_position(track, "midspan")
                step = track.sleeper_bay / 32
                nodes = decay.band_nodes(bands.lower, bands.upper, 16)
                frequency, _ = decay.unique_nodes(nodes)
                x = decay.partition(x0, step, extent * 32)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    field = displacement(
                        track, frequency, x, "midspan", method="truncated", n_supports=n_supports
                    )
                rates.append(
                    decay.decay_rate(frequency, field.values, step, bands.lower, bands.upper)
                )
            gain = rates[1] - rates[0]
            rows.append((f"truncated N = {n_supports}, {extent} bays, N_f = 16", float(gain.max())))
    return rows


def main() -> None:
    print(f"{'choice':<44} {'largest increase [dB/m]':>24} {'printed':>8}")
    for label, value in periodic_rows() + truncated_rows():
        print(f"{label:<44} {value:>24.2f} {PRINTED:>8.2f}")
    print("(stiff pads, tamped ballast, bay 0.544 m, force at mid-span; the largest is at 630 Hz)")


if __name__ == "__main__":
    main()
