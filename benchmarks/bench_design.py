"""Benchmark: damper design (issue 14 item 7) and the issue's own claims.

Plain script; prints one table with each figure next to its target::

    .venv/bin/python benchmarks/bench_design.py            # ~5-10 min on two cores
    .venv/bin/python benchmarks/bench_design.py --seeds 3  # also the spread over seeds

Cases: the reference study's tracks (tamped ballast, 0.544 m bay, mid-span force, bands
100-2000 Hz, flat rail vibration spectrum), soft (60 MN/m) and stiff (300 MN/m) pads.

* one 2-stage design at the reference damper's mass (7.164 kg per bay), default settings,
  soft and stiff pads: wall time (target <= 60 s), evaluations, the design's A-weighted
  rail-noise change against the reference damper's (targets: better by >= 4.5 dB soft,
  >= 3.0 dB stiff; the issue's quick search found -6.97 vs -2.04 dB and -4.67 vs -0.95 dB);
* a 6-budget front (1-7.164 kg per bay, soft pads): wall time (target <= 5 min) and
  whether it is monotone in mass;
* one TDR evaluation at the search settings (8 points per band) and the study settings (64):
  median of 15, and the search-minus-study objective difference of each final design (the
  search runs on the cheap settings; every reported value is re-evaluated at the study's);
* the ``pass_by`` objective (total pass-by rolling noise, CNOSSOS-EU defaults: 130 km/h,
  M/M, 920 mm wheels) against ``a_weighted``: one 2-stage design at 7.164 kg per bay, soft
  pads, both in the same run (wall time of each, CPU time per objective evaluation and its
  ratio; target: pass_by within 10 % of a_weighted, its rolling-noise terms being
  precomputed once per design; the searches differ in evaluations), the cost of one
  objective evaluation (precomputed weights vs a full ``pass_by_change``, median of 200),
  and each design's total pass-by and rail-only change beside the reference damper's
  (``--pass-by-only`` runs just this case);
* with ``--seeds N``: the soft- and stiff-pad designs for seeds 0 .. N-1 (spread of the
  optimum).

Wall times on a shared machine are upper bounds; the script prints the load average and the
process CPU time beside each wall time.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from trackdecay.bands import third_octave_bands
from trackdecay.decay_result import track_decay_rate
from trackdecay.design import design_damper
from trackdecay.noise import PassBySettings, pass_by_change
from trackdecay.presets import RAIL_DAMPER, reference_track

FRONT = (1.0, 2.0, 3.0, 4.0, 5.5, RAIL_DAMPER.total_mass)


def median_time(func: object, repeats: int = 15) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()  # type: ignore[operator]
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=0, help="also run seeds 0..N-1")
    parser.add_argument("--pass-by-only", action="store_true", help="only the pass_by case")
    args = parser.parse_args()
    rows: list[tuple[str, str, str]] = []
    load = os.getloadavg()[0]
    if args.pass_by_only:
        rows += pass_by_rows()
        print_table(rows, load)
        return

    track = reference_track(dampers=True)
    bands = third_octave_bands(100, 2000)
    for ppb in (8, 64):
        t = median_time(
            lambda ppb=ppb: track_decay_rate(track, "midspan", bands, points_per_band=ppb)
        )
        rows.append((f"one TDR, {ppb} points per band", f"{t * 1e3:.1f} ms", ""))

    mass = RAIL_DAMPER.total_mass
    for pad, margin in (("soft", 4.5), ("stiff", 3.0)):
        start, cpu = time.perf_counter(), time.process_time()
        result = design_damper(reference_track(pad=pad), mass, stages=2, seed=0)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
        d = result.designs[0]
        ref = result.reference
        assert ref is not None
        gain = ref.value - d.value
        rows += [
            (
                f"2-stage design, {pad} pads, 7.164 kg: wall (CPU)",
                f"{elapsed:.1f} s ({cpu:.1f} s)",
                "<= 60 s",
            ),
            ("  evaluations / generations", f"{d.evaluations} / {d.generations}", ""),
            ("  design A-weighted change", f"{d.value:.2f} dB", ""),
            ("  reference damper", f"{ref.value:.2f} dB", ""),
            ("  improvement", f"{gain:.2f} dB", f">= {margin} dB"),
            ("  search minus study objective", f"{d.search_value - d.value:+.3f} dB", ""),
            (
                "  STARDAMP estimate (error)",
                f"{d.evaluated.stardamp_a_weighted[0]:.2f} dB "
                f"({d.evaluated.stardamp_a_weighted[0] - d.value:+.2f})",
                "",
            ),
            (
                "  natural frequencies",
                ", ".join(f"{f:.0f}" for f in d.damper.natural_frequencies()) + " Hz",
                "",
            ),
        ]

    start, cpu = time.perf_counter(), time.process_time()
    front = design_damper(reference_track(pad="soft"), FRONT, stages=2, seed=0)
    elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    values = [d.value for d in front.designs]
    rows += [
        ("6-budget front, soft pads: wall (CPU)", f"{elapsed:.0f} s ({cpu:.0f} s)", "<= 300 s"),
        ("  monotone in mass", str(all(np.diff(values) < 0)), "True"),
    ]
    rows += [(f"  {d.budget:g} kg/bay", f"{d.value:.2f} dB", "") for d in front.designs]

    rows += pass_by_rows()

    for seed in range(args.seeds):
        for pad in ("soft", "stiff"):
            result = design_damper(reference_track(pad=pad), mass, stages=2, seed=seed)
            d = result.designs[0]
            rows.append((f"{pad} pads, seed {seed}", f"{d.value:.3f} dB, {d.evaluations} ev.", ""))

    print_table(rows, load)


def pass_by_rows() -> list[tuple[str, str, str]]:
    """The pass_by objective against a_weighted, one 2-stage design each, same run."""
    rows: list[tuple[str, str, str]] = []
    bands = third_octave_bands(100, 2000)
    soft = reference_track(pad="soft")
    without = track_decay_rate(soft, "midspan", bands, points_per_band=8).values
    damped = track_decay_rate(
        reference_track(pad="soft", dampers=True), "midspan", bands, points_per_band=8
    ).values
    weights = PassBySettings().rolling_noise().weights(bands.nominal)
    fast = median_time(lambda: weights.changes(without, damped), repeats=200)
    full = median_time(lambda: pass_by_change(without, damped, band=bands.nominal), repeats=200)
    rows += [
        ("pass_by objective, one evaluation (precomputed)", f"{fast * 1e6:.0f} us", ""),
        ("  full pass_by_change per evaluation", f"{full * 1e6:.0f} us", ""),
        ("  ratio full / precomputed", f"{full / fast:.0f}x", ""),
    ]
    seconds: dict[str, float] = {}
    for objective in ("a_weighted", "pass_by"):
        start, cpu = time.perf_counter(), time.process_time()
        result = design_damper(soft, RAIL_DAMPER.total_mass, stages=2, objective=objective, seed=0)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
        d, ref = result.designs[0], result.reference
        seconds[objective] = cpu / d.evaluations
        assert ref is not None
        e = d.evaluated
        rows += [
            (
                f"2-stage design, soft pads, objective {objective}: wall (CPU)",
                f"{elapsed:.1f} s ({cpu:.1f} s)",
                "<= 60 s",
            ),
            ("  evaluations", f"{d.evaluations}", ""),
            ("  CPU per evaluation", f"{cpu / d.evaluations * 1e3:.2f} ms", ""),
            (
                "  pass-by total / rail-only change",
                f"{e.pass_by_total[0]:.2f} / {e.pass_by_rail[0]:.2f} dB",
                "",
            ),
            (
                "  reference damper, total / rail-only",
                f"{ref.pass_by_total[0]:.2f} / {ref.pass_by_rail[0]:.2f} dB",
                "",
            ),
            ("  a_weighted (rail, design bands)", f"{e.a_weighted[0]:.2f} dB", ""),
            (
                "  natural frequencies",
                ", ".join(f"{f:.0f}" for f in d.damper.natural_frequencies()) + " Hz",
                "",
            ),
        ]
    ratio = seconds["pass_by"] / seconds["a_weighted"]
    rows.append(("  CPU per evaluation, pass_by / a_weighted", f"{ratio:.2f}", "<= 1.1"))
    return rows


def print_table(rows: list[tuple[str, str, str]], load: float) -> None:
    width = max(len(r[0]) for r in rows)
    print(f"load average at start: {load:.1f} (2 cores)")
    print(f"{'quantity':{width}s}  {'measured':>28s}  target")
    for name, value, target in rows:
        print(f"{name:{width}s}  {value:>28s}  {target}")


if __name__ == "__main__":
    main()
