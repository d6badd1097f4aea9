"""Cost per scenario of ``trackdecay run`` on a TDR-only grid, and of its cache file.

Plain script::

    .venv/bin/python benchmarks/run_grid.py            # 32 scenarios, 3 fresh runs
    .venv/bin/python benchmarks/run_grid.py 128 5      # 128 scenarios, 5 runs
    .venv/bin/python benchmarks/run_grid.py 32 7 --vs /work/main/src   # paired with a tree

Writes a study file (pad stiffness x ballast stiffness, ``outputs = ["tdr"]``, the reference
settings otherwise) into a temporary folder, runs ``trackdecay run --no-report`` on a fresh
folder each time (a new process: start-up included) and prints the median wall time per
scenario, then the time to write and read one scenario's cache file in the cache format
(``.npz``, :mod:`trackdecay.io.cache`) beside the NetCDF the cache used before. Run it
under another tree (``PYTHONPATH=<other src>``) for the whole-run figure of that version
(the second table needs this version's ``trackdecay.io.cache``).

With ``--vs SRC`` the runs alternate between this tree and the one whose package folder
is ``SRC`` (``PYTHONPATH=SRC``: a checkout of another version), so that the ratio holds on a
shared machine; the table then gives both medians and the median of the paired ratios. The
load average is printed with the figures (the machine may be shared).

With ``--sizes 16,32,64,128`` the runs go over several grid sizes in turn and a straight
line ``wall = fixed + N * per_scenario`` is fitted to the medians (least squares): the fixed
start-up (Python, numpy, xarray with pandas, h5netcdf, the package) and what each scenario
adds. The floor of the fixed part is printed beside it: a fresh ``python -c "import numpy,
xarray, h5netcdf"``. With ``--compiled`` the package is copied to a temporary folder and
compiled to bytecode there first (``python -m compileall``), as ``pip install .`` leaves it;
by default the source tree runs as it is (this environment may not write bytecode).

Target (issue 15 item 4): <= 40 ms per scenario on two cores (``--workers auto``: forked
worker processes for a grid of this size).

    .venv/bin/python benchmarks/run_grid.py --sizes 16,32,64,128,256 5 --compiled
"""

from __future__ import annotations

import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STUDY = """
[track]
pad = {{ stiffness = [{pads}], loss_factor = 0.25 }}
ballast = {{ stiffness = [{ballasts}], loss_factor = 0.6 }}

[study]
outputs = ["tdr"]
"""


def study_text(n: int) -> str:
    ballasts = 4 if n >= 4 else 1
    pads = n // ballasts
    return STUDY.format(
        pads=", ".join(f'"{60 + 10 * j} MN/m"' for j in range(pads)),
        ballasts=", ".join(f'"{40 + 20 * j} MN/m"' for j in range(ballasts)),
    )


def _cpu() -> float:
    """User + system seconds of the finished child processes (with their workers)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def whole_runs(
    n: int, repeats: int, trees: list[str | None]
) -> tuple[list[list[float]], list[list[float]]]:
    """Wall and CPU seconds of ``repeats`` fresh runs of each tree (``None``: this one), in
    turn."""
    seconds: list[list[float]] = [[] for _ in trees]
    cpu: list[list[float]] = [[] for _ in trees]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "grid.toml"
        path.write_text(study_text(n))
        for j in range(repeats):
            for k, tree in enumerate(trees):
                out = Path(tmp) / f"out{j}-{k}"
                env = dict(os.environ)
                if tree is not None:
                    env["PYTHONPATH"] = tree
                start, used = time.perf_counter(), _cpu()
                subprocess.run(
                    [sys.executable, "-m", "trackdecay.cli", "run", str(path), "-o", str(out),
                     "--no-report", "--no-progress"],
                    check=True,
                    capture_output=True,
                    env=env,
                )  # fmt: skip
                seconds[k].append(time.perf_counter() - start)
                cpu[k].append(_cpu() - used)
    return seconds, cpu


def cache_files(repeats: int = 20) -> dict[str, tuple[float, float]]:
    from trackdecay import config, runner
    from trackdecay.io import load_dataset, save_dataset
    from trackdecay.io.cache import dump_cache, load_cache

    study = config.loads(study_text(4))
    task = runner.plan(study)[0]
    arrays = runner.compute_task(task, "benchmark")
    ds = arrays.to_dataset()
    out: dict[str, tuple[float, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        npz, nc = Path(tmp) / "c.npz", Path(tmp) / "c.nc"

        def timed(func: object) -> float:
            runs = []
            for _ in range(repeats):
                start = time.perf_counter()
                func()  # type: ignore[operator]
                runs.append(time.perf_counter() - start)
            return statistics.median(runs)

        out["npz (now)"] = (
            timed(lambda: npz.write_bytes(dump_cache(arrays, task.key))),
            timed(lambda: load_cache(npz, task.key)),
        )
        out["NetCDF (before)"] = (
            timed(lambda: save_dataset(ds, nc)),
            timed(lambda: load_dataset(nc)),
        )
    return out


def compiled_copy(src: Path, into: Path) -> str:
    """A copy of the package folder ``src`` under ``into``, compiled to bytecode there."""
    target = into / "src"
    shutil.copytree(src, target, ignore=shutil.ignore_patterns("__pycache__"))
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(target)], check=True)
    return str(target)


def _floor(repeats: int, env: dict[str, str]) -> float:
    """Median wall seconds of a fresh ``import numpy, xarray, h5netcdf``."""
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numpy, xarray, h5netcdf"], check=True,
                       env=env)  # fmt: skip
        runs.append(time.perf_counter() - start)
    return statistics.median(runs)


def sizes_fit(sizes: list[int], repeats: int, tree: str | None) -> None:
    """Fresh runs over several grid sizes, in turn; the fixed + per-scenario line."""
    medians: list[float] = []
    runs: dict[int, list[float]] = {n: [] for n in sizes}
    load = os.getloadavg()
    for _ in range(repeats):
        for n in sizes:
            seconds, _cpu_used = whole_runs(n, 1, [tree])
            runs[n].append(seconds[0][0])
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = tree
    floor = _floor(repeats, env)
    print(f"trackdecay run, TDR-only grids, {repeats} fresh runs per size, in turn")
    print(f"load average before / after: {load[0]:.2f} / {os.getloadavg()[0]:.2f} "
          f"({os.cpu_count()} cores)")  # fmt: skip
    print(f"{'scenarios':>10} {'median wall [s]':>16} {'per scenario [ms]':>18}")
    for n in sizes:
        medians.append(statistics.median(runs[n]))
        print(f"{n:>10} {medians[-1]:16.2f} {1e3 * medians[-1] / n:18.1f}")
    mean_n = statistics.fmean(sizes)
    mean_t = statistics.fmean(medians)
    slope = sum((n - mean_n) * (t - mean_t) for n, t in zip(sizes, medians, strict=True)) / sum(
        (n - mean_n) ** 2 for n in sizes
    )
    fixed = mean_t - slope * mean_n
    print(f"fit: wall = {fixed:.2f} s + N x {1e3 * slope:.1f} ms  "
          f"(target: <= 40 ms per scenario on two cores)")  # fmt: skip
    print(f"floor of the fixed part, python -c 'import numpy, xarray, h5netcdf': {floor:.2f} s")
    for limit in (40.0,):
        if 1e3 * slope < limit:
            n_even = fixed / (limit / 1e3 - slope)
            print(f"whole-run mean <= {limit:.0f} ms per scenario from N = {n_even:.0f} up")


def main() -> None:
    args = sys.argv[1:]
    compiled = "--compiled" in args
    if compiled:
        args.remove("--compiled")
    sizes: list[int] | None = None
    if "--sizes" in args:
        at = args.index("--sizes")
        sizes = [int(v) for v in args[at + 1].split(",")]
        del args[at : at + 2]
    other = None
    if "--vs" in args:
        at = args.index("--vs")
        other = args[at + 1]
        del args[at : at + 2]
    with tempfile.TemporaryDirectory() as tmp:
        if compiled:
            here = compiled_copy(Path(__file__).resolve().parents[1] / "src", Path(tmp) / "a")
            there = None if other is None else compiled_copy(Path(other), Path(tmp) / "b")
        else:
            here, there = None, other
        if sizes is not None:
            sizes_fit(sizes, int(args[0]) if args else 3, here)
            return
        _pairs(args, here, there, other)


def _pairs(args: list[str], here: str | None, there: str | None, other: str | None) -> None:
    """Fresh runs of one grid size, this tree and ``other`` in turn (the default mode)."""
    n = int(args[0]) if args else 32
    repeats = int(args[1]) if len(args) > 1 else 3
    trees: list[str | None] = [here] if other is None else [here, there]
    load = os.getloadavg()
    seconds, cpu = whole_runs(n, repeats, trees)
    print(f"trackdecay run, {n} TDR-only scenarios, {repeats} fresh runs (new process each)")
    print(f"load average before / after: {load[0]:.2f} / {os.getloadavg()[0]:.2f} "
          f"({os.cpu_count()} cores)")  # fmt: skip
    print(f"{'tree':>22} {'median wall [s]':>16} {'per scenario [ms]':>18} {'target [ms]':>16}"
          f" {'cpu [s]':>8}")  # fmt: skip
    names = ["this", *([other] if other else [])]
    for tree, runs, used in zip(names, seconds, cpu, strict=True):
        median = statistics.median(runs)
        print(f"{tree:>22} {median:16.2f} {1e3 * median / n:18.1f} {'<= 40 (2 cores)':>16}"
              f" {statistics.median(used):8.2f}")  # fmt: skip
    if other is not None:
        ratio = statistics.median(a / b for a, b in zip(*seconds, strict=True))
        ratio_cpu = statistics.median(a / b for a, b in zip(*cpu, strict=True))
        print(f"median ratio this / {other}: wall {ratio:.2f}, cpu {ratio_cpu:.2f}")
    try:
        formats = cache_files()
    except ImportError:
        return
    print()
    print("one scenario's cache file (median of 20)")
    print(f"{'format':>16} {'write [ms]':>11} {'read [ms]':>10}")
    for name, (write, read) in formats.items():
        print(f"{name:>16} {1e3 * write:11.2f} {1e3 * read:10.2f}")


if __name__ == "__main__":
    main()
