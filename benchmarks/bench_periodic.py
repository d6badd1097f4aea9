"""Benchmark: the exact periodic (Floquet) solver, before/after, one core (issue 15 item 1).

Plain script; prints one table with each figure next to its target::

    .venv/bin/python benchmarks/bench_periodic.py                  # this tree only
    .venv/bin/python benchmarks/bench_periodic.py --baseline main  # and a git revision

Cases (paper track: ``reference_track(dampers=True)``, soft pad, tamped ballast, 0.544 m bay,
rail damper mid-bay):

* ``sweep``: point receptance at mid-span, 10-2500 Hz in 1 Hz steps (2491 frequencies),
  ``td.receptance(track, f, "midspan")``;
* ``tdr``: one track decay rate at the paper settings, ``td.track_decay_rate(track,
  "midspan")`` (14 bands 100-2000 Hz, 64 sub-intervals per band: 897 frequencies; partition
  L/32 over 192 bays);
* ``study pair``: what the study engine asks per track: the receptance sweep at mid-span and
  above a sleeper, and the TDR at both (four calls; results cached by one call may serve the
  next, as in the engine);
* ``field``: the rail displacement at 2000 points over +-20 m for 600 frequencies
  (issue 3's target 0.3 s);
* ``tdr alone``: ``tdr`` again, in a second pair of workers that run nothing else (as a
  study of TDRs does): there the memory a call allocates is mostly fresh from the system
  (the allocator returns freed memory between calls), and its first-touch page faults
  count; the other cases' workers, warmed up by ``field``, hide them. How many depends on
  the C allocator's state, not on the code alone: glibc maps an allocation above its mmap
  threshold (128 KiB, raised to the largest mapped block freed so far) fresh from the system,
  and returns the top of the heap once more than twice that is free. So the same code
  faults about 500 times per call or not at all depending on what the process did before,
  e.g. whether it compiled the package's source at start (no bytecode, as with
  ``PYTHONDONTWRITEBYTECODE=1`` and an editable tree) or read bytecode (an installed
  package): the table says how many of the modules each worker imported had bytecode,
  and ``--compile`` writes it for both trees first.

Before every timed call the worker empties the solvers' caches (of either tree), so that
``sweep`` and ``tdr`` each time a full solve.

Every case runs in a worker process with ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`` (one
core). With ``--baseline REF`` the ``src`` tree of that git revision is exported to a
temporary folder and a second worker runs it; the two workers take turns call by call (this
tree, the baseline, then the baseline first, ...), so that both see the same load of a shared
machine, neither always runs second, and each ratio compares neighbouring calls. Each call is
timed by the wall clock and by the CPU time of its thread (which a loaded machine inflates
less); the table gives the medians of ``--calls`` calls and of the paired ratios, and the
largest relative difference of the two trees' results (target 1e-10), and the median
minor page faults per call (after; before on the ``cpu`` line).

``--blocks`` adds the TDR's periodic path done block by block of frequencies with the layer-1
functions (this tree, in this process; every step is per frequency, so the numbers do not
change): blocks small enough that every work array stays below 128 KiB make it fault free
whatever the allocator's state, but the path costs about as many numpy calls per block as
for the whole grid (about a thousand), so each block adds about the time of a whole call.

``--truncated`` adds the comparison with the truncated solver (its time at N = 121 and its
error against the periodic receptance for N = 61 ... 301).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
TARGETS = {"sweep": 8e-3, "tdr": 6e-3, "field": 0.3, "tdr alone": 6e-3}
CASES = ("sweep", "tdr", "study pair", "field", "tdr alone")
ALONE = ("tdr alone",)  # cases timed in workers that run nothing else
CANDIDATE_N = (61, 121, 181, 241, 301)

WORKER = r"""
import importlib.util, json, pathlib, resource, sys, time

def has_bytecode(source):
    # a .pyc that Python will use for this source: same magic, mtime and size
    pyc = pathlib.Path(importlib.util.cache_from_source(str(source)))
    if not pyc.exists():
        return False
    head, stat = pyc.read_bytes()[:16], source.stat()
    return (
        head[:4] == importlib.util.MAGIC_NUMBER
        and int.from_bytes(head[8:12], "little") == int(stat.st_mtime) & 0xFFFFFFFF
        and int.from_bytes(head[12:16], "little") == stat.st_size & 0xFFFFFFFF
    )

# before the import: whether the package's modules will be compiled at this start
package = pathlib.Path(importlib.util.find_spec("trackdecay").origin).parent
had = {str(source.resolve()): has_bytecode(source) for source in package.rglob("*.py")}
import numpy as np
import trackdecay as td

def bytecode():
    # of the package's modules imported so far: how many had bytecode at the start
    imported = [
        str(pathlib.Path(module.__file__).resolve())
        for name, module in list(sys.modules.items())
        if name.split(".")[0] == "trackdecay" and getattr(module, "__file__", None)
    ]
    return [sum(had.get(path, False) for path in imported), len(imported)]

out = sys.argv[1]
track = td.reference_track(dampers=True)
frequency = np.arange(10.0, 2501.0, 1.0)

def sweep():
    return td.receptance(track, frequency, "midspan").values

def tdr():
    return td.track_decay_rate(track, "midspan").values

def study_pair():
    return np.concatenate([
        td.receptance(track, frequency, "midspan").values,
        td.receptance(track, frequency, "above_sleeper").values,
        td.track_decay_rate(track, "midspan").values,
        td.track_decay_rate(track, "above_sleeper").values,
    ])

x_field = np.linspace(-20.0, 20.0, 2000)
f_field = np.linspace(10.0, 2500.0, 600)

def field():
    return td.displacement(track, f_field, x_field, "midspan").values

def reset():
    # forget every result cached by an earlier call (either tree): each timed call solves
    from trackdecay import decay_result, response
    getattr(decay_result, "_MU_CACHE", {}).clear()
    clear = getattr(response, "clear_solution_cache", None)
    if clear is not None:
        clear()

cases = {"sweep": sweep, "tdr": tdr, "study pair": study_pair, "field": field}
if sys.argv[2:] == ["alone"]:
    cases = {"tdr alone": tdr}
values = {}
for name, func in cases.items():
    reset()
    values[name] = func()  # warm-up, and the result compared between trees
np.savez(out, **{k.replace(" ", "_"): v for k, v in values.items()})
print(json.dumps({"module": td.__file__, "bytecode": bytecode()}), flush=True)
for line in sys.stdin:
    name = line.strip()
    reset()
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    start, start_cpu = time.perf_counter(), time.thread_time()
    cases[name]()
    wall, cpu = time.perf_counter() - start, time.thread_time() - start_cpu
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults
    print(json.dumps({"wall": wall, "cpu": cpu, "faults": faults}), flush=True)
"""


class Worker:
    """A worker process on one source tree (``None``: this one), timing one call per request."""

    def __init__(self, src: Path | None, out: Path, alone: bool = False) -> None:
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
        if src is not None:
            env["PYTHONPATH"] = str(src)
        self.proc = subprocess.Popen(
            [sys.executable, "-c", WORKER, str(out), *(["alone"] if alone else [])],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )
        assert self.proc.stdout is not None
        hello = json.loads(self.proc.stdout.readline())
        module = hello["module"]
        #: modules of the package it imported that had a valid .pyc when it started, and all
        self.bytecode: tuple[int, int] = tuple(hello["bytecode"])
        expected = (src if src is not None else ROOT / "src") / "trackdecay"
        if Path(module).resolve().parent != expected.resolve():
            raise RuntimeError(f"worker imported {module}, expected {expected}")

    def time(self, case: str) -> tuple[float, float, float]:
        """Wall-clock and CPU time of one call of ``case`` [s], and its minor page faults."""
        assert self.proc.stdin is not None
        assert self.proc.stdout is not None
        self.proc.stdin.write(case + "\n")
        self.proc.stdin.flush()
        report = json.loads(self.proc.stdout.readline())
        return float(report["wall"]), float(report["cpu"]), float(report["faults"])

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def export_revision(ref: str, folder: Path) -> Path:
    """Export ``src`` of git revision ``ref`` into ``folder``; returns the src path."""
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", ref, "src"], capture_output=True, check=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(folder)], input=archive, check=True)
    return folder / "src"


def max_relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.abs(b)))


def truncated_rows() -> list[tuple[str, str, str]]:
    """Time and accuracy of the truncated solver against the periodic one (issue 3)."""
    import trackdecay as td

    track = td.reference_track(dampers=True)
    frequency = np.arange(10.0, 2501.0, 1.0)
    periodic = td.receptance(track, frequency, "midspan").values

    def truncated(n: int) -> np.ndarray:
        return td.receptance(
            track, frequency, "midspan", method="truncated", n_supports=n, tolerance=0.999
        ).values

    start = time.perf_counter()
    at_121 = truncated(121)
    t_truncated = time.perf_counter() - start
    errors = {n: max_relative_difference(truncated(n), periodic) for n in CANDIDATE_N}
    worst = int(np.argmax(np.abs(at_121 - periodic) / np.abs(periodic)))
    reaching = [n for n in CANDIDATE_N if errors[n] < 1e-3]
    rows = [
        ("truncated sweep, N = 121 (this tree)", f"{t_truncated * 1e3:.0f} ms", ""),
        ("max rel. error truncated N = 121", f"{errors[121]:.2e} at {frequency[worst]:.0f} Hz", ""),
        (
            "smallest N with max error < 0.1 %",
            f"N = {reaching[0]}" if reaching else f"none of {CANDIDATE_N}",
            "",
        ),
    ]
    rows += [(f"  max rel. error N = {n}", f"{e:.2e}", "") for n, e in errors.items()]
    return rows


def block_rows(calls: int) -> list[tuple[str, str, str]]:
    """The TDR's periodic path (paper settings, mid-span: solve, point response, partition
    amplitudes and their closed-form sum, as ``decay_result.decay_rate_values`` does) done
    block by block of frequencies with the layer-1 functions, in this process: CPU time and
    minor page faults per call, and the largest difference from one block (target 0)."""
    import resource

    import trackdecay as td
    from trackdecay import decay, decay_result, periodic
    from trackdecay.bands import third_octave_bands
    from trackdecay.response import reduced_position, resolve_position

    track = td.reference_track(dampers=True)
    bands = third_octave_bands(100, 2000)
    frequency = decay_result._band_frequencies(bands.lower.tobytes(), bands.upper.tobytes(), 64)
    omega = 2 * np.pi * frequency
    positions, stiffness = track.cell_attachments(omega)
    step = track.sleeper_bay * decay_result.PARTITION_STEP_BAYS
    xi = reduced_position(track, resolve_position(track, "midspan")[0])
    n_periods = decay_result.PARTITION_EXTENT_BAYS

    def run(block: int) -> np.ndarray:
        total = np.empty(frequency.size)
        for lo in range(0, frequency.size, block):
            rows = slice(lo, min(lo + block, frequency.size))
            solution = periodic.solve_floquet(
                track.rail.properties, omega[rows], positions, stiffness[rows], track.period
            )
            response = periodic.point_response(solution, xi)
            amplitudes = periodic.partition_amplitudes(response, step, 32)
            lam = solution.multipliers[:, :2]
            total[rows] = decay.floquet_partition_power(amplitudes, lam, n_periods)
        return total

    sizes = (frequency.size, 300, 128, 64)
    reference = run(frequency.size)
    cpu: dict[int, list[float]] = {b: [] for b in sizes}
    faults: dict[int, list[float]] = {b: [] for b in sizes}
    difference = dict.fromkeys(sizes, 0.0)
    for _ in range(calls):  # the block sizes in turn: all see the same load
        for block in sizes:
            start_faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
            start = time.thread_time()
            got = run(block)
            cpu[block].append(time.thread_time() - start)
            faults[block].append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - start_faults)
            relative = float(np.max(np.abs(got - reference) / np.abs(reference)))
            difference[block] = max(difference[block], relative)
    return [
        (
            f"block {block} ({-(-frequency.size // block)} blocks)",
            f"{statistics.median(cpu[block]) * 1e3:.2f} ms cpu, "
            f"{statistics.median(faults[block]):.0f} faults",
            f"max rel. diff {difference[block]:.1e} (target 0)",
        )
        for block in sizes
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", help="git revision to compare with (e.g. main)")
    parser.add_argument("--calls", type=int, default=41, help="paired calls per case (41)")
    parser.add_argument("--truncated", action="store_true", help="add the truncated rows")
    parser.add_argument(
        "--blocks", action="store_true", help="add the rows of the TDR solved in blocks"
    )
    parser.add_argument(
        "--compile",
        action="store_true",
        help="compile both trees' bytecode first (as an installed package has it)",
    )
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        src = export_revision(args.baseline, folder) if args.baseline else None
        if args.compile:
            for tree in [ROOT / "src", *([src] if src is not None else [])]:
                subprocess.run(
                    [sys.executable, "-m", "compileall", "-q", str(tree / "trackdecay")],
                    check=True,
                    env={k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"},
                )
        workers = {"after": Worker(None, folder / "after.npz")}
        alone = {"after": Worker(None, folder / "after_alone.npz", alone=True)}
        if src is not None:
            workers["before"] = Worker(src, folder / "b.npz")
            alone["before"] = Worker(src, folder / "b_alone.npz", alone=True)
        bytecode = ", ".join(
            f"{label}{' (tdr alone)' if group is alone else ''} {w.bytecode[0]}/{w.bytecode[1]}"
            for group in (workers, alone)
            for label, w in group.items()
        )
        kinds = ("wall", "cpu", "faults")
        times = {kind: {k: {c: [] for c in CASES} for k in workers} for kind in kinds}
        ratios: dict[str, dict[str, list[float]]] = {
            kind: {c: [] for c in CASES} for kind in ("wall", "cpu")
        }
        try:
            for call in range(args.calls):
                # who goes first alternates, so that no order effect (the field's 19 MB
                # result, the caches) always falls on the same tree
                turn = 1 if call % 2 == 0 else -1
                for case in CASES:
                    order = list((alone if case in ALONE else workers).items())[::turn]
                    # one call of each tree in turn: both see the same load
                    got = {label: worker.time(case) for label, worker in order}
                    for label, pair in got.items():
                        times["wall"][label][case].append(pair[0])
                        times["cpu"][label][case].append(pair[1])
                        times["faults"][label][case].append(pair[2])
                    if "before" in got:
                        for i, kind in enumerate(("wall", "cpu")):
                            ratios[kind][case].append(got["before"][i] / got["after"][i])
        finally:
            for worker in [*workers.values(), *alone.values()]:
                worker.close()
        after = dict(np.load(folder / "after.npz")) | dict(np.load(folder / "after_alone.npz"))
        before = None
        if args.baseline:
            before = dict(np.load(folder / "b.npz")) | dict(np.load(folder / "b_alone.npz"))

    print(
        "Periodic solver, paper track with dampers, one core (OMP/OPENBLAS_NUM_THREADS=1), "
        f"medians of {args.calls} paired calls; wall clock and CPU time of the calling thread"
    )
    print(f"imported modules that had bytecode when each worker started: {bytecode}")
    head = f"{'case':<12}{'time':<6}{'after':>11}{'target':>10}"
    if before is not None:
        head += f"{'before':>11}{'speed-up':>10}{'max rel. diff':>15}"
    head += f"{'page faults':>13}"
    print(head)
    for name in CASES:
        for kind in ("wall", "cpu"):
            t_after = statistics.median(times[kind]["after"][name])
            target = TARGETS.get(name) if kind == "wall" else None
            line = f"{name if kind == 'wall' else '':<12}{kind:<6}{t_after * 1e3:>8.2f} ms"
            line += f"{'<= ' + format(target * 1e3, 'g') + ' ms' if target else '':>10}"
            if before is not None:
                t_before = statistics.median(times[kind]["before"][name])
                line += f"{t_before * 1e3:>8.2f} ms{statistics.median(ratios[kind][name]):>9.2f}x"
                if kind == "wall":
                    key = name.replace(" ", "_")
                    line += f"{max_relative_difference(after[key], before[key]):>15.1e}"
            if kind == "wall":
                line += f"{statistics.median(times['faults']['after'][name]):>13.0f}"
            elif before is not None:
                line += f"{'':>15}{statistics.median(times['faults']['before'][name]):>13.0f}"
            print(line)
    if args.blocks:
        print()
        print(f"TDR path in blocks of frequencies, in this process, {args.calls} calls")
        for name, value, target in block_rows(args.calls):
            print(f"{name:<24}{value:>28}  {target}")
    if args.truncated:
        print()
        for name, value, target in truncated_rows():
            print(f"{name:<40}{value:>28}  {target}")


if __name__ == "__main__":
    main()
