"""Benchmark of Monte Carlo studies of random tracks and their scale-out on Dask (issue 16
item 6).

1. One realisation through the study's own path (``irregular.monte_carlo``): K = 40 bays,
   10 % spacing scatter, lognormal pad stiffness (20 %), 2 % hanging sleepers, the soft-pad
   reference track with dampers, 10-2500 Hz in 1 Hz steps (2491 frequencies), force at
   mid-span of the middle bay; receptance only, and receptance + TDR (docs/random.toml's
   TDR settings). Process CPU seconds in a subprocess bound to one core
   (OMP_NUM_THREADS = 1), median of 5 after a warm-up. Target: <= 0.2 s (receptance).
2. 200 realisations (receptance, the same study) as the tasks of ``trackdecay run``
   (``runner.plan``: about a second each) on a local Dask cluster of 1 worker and of 2
   workers (``scaleout.DaskExecutor``, the run's code path without the files); wall
   seconds of the computation (cluster started before the clock), each the median of
   2 runs, the two alternating. Target: 2 workers >= 1.7x faster than 1.
3. The same tasks against an external cluster started here on loopback with the
   ``dask scheduler`` and ``dask worker`` commands (2 workers, 1 thread each), through
   ``DaskExecutor(scheduler=ADDRESS)``: the numbers must equal the local cluster's bit for
   bit. The scheduler and worker processes are stopped at the end.

Run:  .venv/bin/python benchmarks/bench_random.py
The machine's load (``os.getloadavg``) is printed with the table: on a machine shared with
other jobs the speed-up of item 2 is bounded by the cores actually free.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

STUDY = """
[track]
pad = "soft"
damper = "reference"
[study]
outputs = ["random"]
positions = ["midspan"]
frequency = {{ min = "10 Hz", max = "2500 Hz", step = "1 Hz" }}
tdr = {{ min = "100 Hz", max = "2000 Hz", points_per_band = 8 }}
[study.random]
realisations = {n}
seed = 2024
bays = 40
tdr = {tdr}
hanging_sleeper = 0.02
spacing = {{ distribution = "normal", std = "10 %" }}
pad.stiffness = {{ distribution = "lognormal", std = "20 %" }}
"""

ONE = r"""
import os, statistics, time, json, sys
os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
from trackdecay import config
from trackdecay.bands import third_octave_bands
from trackdecay.irregular import DecaySettings, monte_carlo
study = config.loads(sys.argv[1])
s, r = study.settings, study.settings.random
track = study.scenarios[0].track
decay = DecaySettings(third_octave_bands(100, 2000), s.partition_extent_bays,
                      s.partition_step_bays, s.points_per_band)
out = {}
for tdr in (False, True):
    monte_carlo(r.zone, track, s.frequency_grid(), [0], r.seed, tdr=tdr, decay_settings=decay)
    times = []
    for i in range(1, 6):
        t = time.process_time()
        monte_carlo(r.zone, track, s.frequency_grid(), [i], r.seed, tdr=tdr, decay_settings=decay)
        times.append(time.process_time() - t)
    out[str(tdr)] = statistics.median(times)
print(json.dumps(out))
"""


def one_realisation() -> dict[str, float]:
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    text = STUDY.format(n=10, tdr="true")
    done = subprocess.run(
        [sys.executable, "-c", ONE, text], capture_output=True, text=True, env=env, check=True
    )
    return {k: float(v) for k, v in json.loads(done.stdout).items()}


def _tasks(n: int) -> list:
    from trackdecay import config, runner

    study = config.loads(STUDY.format(n=n, tdr="false"))
    return runner.plan(study)


def _run(pool, tasks) -> tuple[float, dict[int, np.ndarray]]:
    import functools

    from trackdecay import runner

    compute = functools.partial(runner.compute_task, title="bench")
    start = time.perf_counter()
    values = {}
    for i, ds in pool.map_as_completed(compute, tasks):
        values[i] = ds["random_receptance"].values
    return time.perf_counter() - start, values


def scale_out(n: int = 200, repeats: int = 2) -> tuple[dict[int, float], dict[int, np.ndarray]]:
    from trackdecay.scaleout import DaskExecutor

    tasks = _tasks(n)
    pools = {w: DaskExecutor(workers=w) for w in (1, 2)}
    times: dict[int, list[float]] = {1: [], 2: []}
    values: dict[int, np.ndarray] = {}
    try:
        for w in (1, 2):  # warm-up: imports and the backgrounds on every worker
            _run(pools[w], tasks[: 2 * w])
        for _ in range(repeats):
            for w in (1, 2):
                seconds, values = _run(pools[w], tasks)
                times[w].append(seconds)
                print(f"  {w} worker(s): {seconds:.2f} s", file=sys.stderr, flush=True)
    finally:
        for pool in pools.values():
            pool.close()
    print(f"  tasks: {len(tasks)} of {n // len(tasks)} realisations", file=sys.stderr)
    return {w: statistics.median(t) for w, t in times.items()}, values


def external(n: int, reference: dict[int, np.ndarray]) -> tuple[float, bool]:
    from trackdecay.scaleout import DaskExecutor

    folder = Path(tempfile.mkdtemp())
    file = folder / "scheduler.json"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    scheduler = subprocess.Popen(
        [
            *dask,
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(file),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    worker = None
    try:
        for _ in range(300):
            if file.is_file() and file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        worker = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                address,
                "--nworkers",
                "2",
                "--nthreads",
                "1",
                "--no-dashboard",
                "--host",
                "127.0.0.1",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        pool = DaskExecutor(scheduler=address)
        for _ in range(600):
            if len(pool.client.scheduler_info()["workers"]) == 2:
                break
            time.sleep(0.1)
        try:
            seconds, values = _run(pool, _tasks(n))
        finally:
            pool.close()
        same = all(np.array_equal(values[i], reference[i]) for i in reference)
        return seconds, same
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.terminate()
                process.wait(timeout=30)


def main() -> None:
    one = one_realisation()
    print(f"  one realisation: {one}", file=sys.stderr, flush=True)
    times, values = scale_out()
    speedup = times[1] / times[2]
    seconds, same = external(200, values)
    print(f"  external: {seconds:.2f} s, same {same}", file=sys.stderr, flush=True)
    load = os.getloadavg()[0]
    rows = [
        (
            "one realisation, receptance (CPU s)",
            f"{one['False']:.3f}",
            "<= 0.2",
            one["False"] <= 0.2,
        ),
        ("one realisation, receptance + TDR (CPU s)", f"{one['True']:.3f}", "-", True),
        ("200 realisations, 1 local worker (s)", f"{times[1]:.2f}", "-", True),
        ("200 realisations, 2 local workers (s)", f"{times[2]:.2f}", "-", True),
        ("speed-up 2 vs 1 workers", f"{speedup:.2f}x", ">= 1.7x", speedup >= 1.7),
        ("200 realisations, external scheduler + 2 workers (s)", f"{seconds:.2f}", "-", True),
        ("external cluster = local cluster, bit for bit", str(same), "True", same),
    ]
    print(f"machine load (1 min) {load:.1f} on {os.cpu_count()} cores")
    print(f"{'measure':56} {'value':>10} {'target':>9}  ok")
    for name, value, target, ok in rows:
        print(f"{name:56} {value:>10} {target:>9}  {'yes' if ok else 'NO'}")


if __name__ == "__main__":
    main()
