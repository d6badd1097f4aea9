"""Where the periodic sweep's time goes (issue 15 item 1): stages and page faults, one core.

Plain script; prints one table::

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/periodic_profile.py

Case: the ``sweep`` of ``bench_periodic.py`` (paper track with dampers, mid-span, 2491
frequencies 10-2500 Hz). Rows:

* the stages of one solve (support/damper stiffness, free-rail coefficients, the cell's
  scattering matrix, the Floquet waves, the unit waves' source tables, the point response),
  each timed alone on the same inputs (medians of ``--calls`` calls, CPU time of the thread);
* the whole ``solve_floquet`` twice: with the previous result still alive during the call,
  and with it dropped just before (what ``bench_periodic.py`` does when it empties the
  solvers' caches, and what an evicting cache or a loop over tracks does), with the minor
  page faults per call (``getrusage``). How many pages the allocator returns to the system
  between calls depends on the process's allocation history: in a process that runs only
  the solve, the dropped case takes about 1100 faults per call (the solve's peak working
  memory, 4.7 MB) and several ms more; here, after the set-up, fewer.
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

import trackdecay as td
from trackdecay import periodic
from trackdecay.timoshenko import green_coefficients


def cpu_median(func: Callable[[], Any], calls: int, keep: bool = True) -> tuple[float, float]:
    """Median CPU time of ``func`` [s] and its minor page faults per call."""
    held = [func()]
    times = []
    start = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(calls):
        if not keep:
            held.clear()  # the previous result is freed before the call
        t0 = time.thread_time()
        result = func()
        times.append(time.thread_time() - t0)
        held = [result]
    faults = (resource.getrusage(resource.RUSAGE_SELF).ru_minflt - start) / calls
    return statistics.median(times), faults


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=41, help="calls per row (41)")
    args = parser.parse_args()

    track = td.reference_track(dampers=True)
    omega = 2 * np.pi * np.arange(10.0, 2501.0, 1.0)
    rail = track.rail.properties
    period = track.period
    positions, stiffness = track.cell_attachments(omega)
    coefficients = green_coefficients(rail, omega)
    cell = periodic._wave_cell(omega, positions, stiffness, period, coefficients)
    lam, vec = periodic._wave_eig(rail, cell)
    rows = np.arange(omega.size)
    solution = periodic.solve_floquet(rail, omega, positions, stiffness, period)
    force = period / 2

    print(
        f"Periodic sweep, paper track with dampers, {omega.size} frequencies, one thread; "
        f"medians of {args.calls} calls (CPU time of the thread)"
    )
    print(f"{'stage':<44}{'time':>10}{'faults/call':>14}")

    def solve() -> periodic.FloquetSolution:
        return periodic.solve_floquet(rail, omega, positions, stiffness, period)

    for keep, label in ((True, "previous result alive"), (False, "previous result dropped")):
        t, faults = cpu_median(solve, args.calls, keep)
        print(f"{'solve_floquet, ' + label:<44}{t * 1e3:>7.2f} ms{faults:>14.1f}")

    stages: list[tuple[str, Callable[[], Any]]] = [
        ("support/damper stiffness", lambda: track.cell_attachments(omega)),
        ("free-rail coefficients", lambda: green_coefficients(rail, omega)),
        (
            "cell scattering matrix",
            lambda: periodic._wave_cell(omega, positions, stiffness, period, coefficients),
        ),
        ("Floquet waves", lambda: periodic._wave_eig(rail, cell)),
        ("unit-wave source tables", lambda: periodic._wave_tables(cell, lam, vec, rows)),
        ("point response (mid-span)", lambda: periodic.point_response(solution, force)),
    ]
    total = 0.0
    for name, func in stages:
        t, faults = cpu_median(func, args.calls)
        total += t
        print(f"{name:<44}{t * 1e3:>7.2f} ms{faults:>14.1f}")
    print(f"{'sum of the stages':<44}{total * 1e3:>7.2f} ms")


if __name__ == "__main__":
    main()
