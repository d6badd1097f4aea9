"""Page faults of the periodic sweep when each result is dropped before the next (issue 15).

Plain script; prints one line per tree (this one, and ``--baseline REF`` exported from git)::

    .venv/bin/python benchmarks/periodic_faults.py --baseline main

Case: the ``sweep`` of ``bench_periodic.py`` (paper track with dampers, mid-span, 2491
frequencies), ``solve_floquet`` then ``point_response``, the result dropped before the next
call, in a fresh process per tree that runs nothing else (one thread). There the allocator
returns the freed working memory to the system between calls, and every call faults its
peak working memory in again: the minor page faults per call (``getrusage``, deterministic)
measure that peak, and each costs a few microseconds of system time on this machine. The
CPU times (of the thread, medians of ``--calls``) are for reference; pair them with
``bench_periodic.py``.

The count is reproducible for one tree (843 per call for main at 3919eab here), but the
allocation history of the whole process sets it: the same solver imported from a tree whose
other modules import differently (the start-up work's lazy imports) faulted 1077 times per
call. Compare trees that differ only in what is measured, each copied fresh (no byte code).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

WORKER = r"""
import json, resource, statistics, sys, time
import numpy as np
import trackdecay as td
from trackdecay import periodic

track = td.reference_track(dampers=True)
rail = track.rail.properties
omega = 2 * np.pi * np.arange(10.0, 2501.0, 1.0)
positions, stiffness = track.cell_attachments(omega)
times, faults = [], []
for _ in range(int(sys.argv[1])):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    start = time.thread_time()
    solution = periodic.solve_floquet(rail, omega, positions, stiffness, track.period)
    result = periodic.point_response(solution, track.period / 2).receptance
    times.append(time.thread_time() - start)
    faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
    del solution, result  # dropped before the next call
print(json.dumps({"cpu": statistics.median(times), "faults": statistics.median(faults)}))
"""


def run(src: Path, calls: int) -> dict[str, float]:
    """Median CPU time [s] and faults per call of the tree ``src``.

    Both trees are imported the same way (fresh copies without byte code, on
    ``PYTHONPATH``): the faults depend on the process's allocation history, which the way
    of importing (compiling or not) changes too.
    """
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", PYTHONPATH=str(src))
    out = subprocess.run(
        [sys.executable, "-c", WORKER, str(calls)], env=env, check=True, capture_output=True
    )
    return dict(json.loads(out.stdout))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="git revision to compare with (e.g. main)")
    parser.add_argument("--calls", type=int, default=41, help="calls per tree (41)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        here = Path(tmp) / "this"
        shutil.copytree(ROOT / "src", here, ignore=shutil.ignore_patterns("__pycache__"))
        trees = {"this tree": here}
        if args.baseline:
            archive = subprocess.run(
                ["git", "-C", str(ROOT), "archive", args.baseline, "src"],
                check=True,
                capture_output=True,
            ).stdout
            subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
            trees[args.baseline] = Path(tmp) / "src"
        print(f"Periodic sweep, result dropped between calls, one thread, {args.calls} calls")
        print(f"{'tree':<14}{'faults/call':>12}{'cpu (median)':>16}")
        for label, src in trees.items():
            got = run(src, args.calls)
            print(f"{label:<14}{got['faults']:>12.0f}{got['cpu'] * 1e3:>13.2f} ms")


if __name__ == "__main__":
    main()
