"""Speed of ``trackdecay paper`` (issue 4 item 7, issue 15 item 2): computation and the whole
command, optionally against another git revision run by turns.

Targets on the 2-core reference machine: computation (all 32 scenarios: receptances
10-2500 Hz / 1 Hz, TDR, main frequencies, regimes, waves) <= 5 s; the whole command
including tables, 16 figures (PNG), figure data and the report <= 8 s wall (issue 15 item 2;
it was 12.5-20 s with SVG always written, constrained layout and an extra draw). Not a timed
test. The time of each figure: ``benchmarks/figure_times.py``.

Each run is a fresh process (``python -m trackdecay.cli paper --no-progress``), timed from
outside: wall seconds, the CPU seconds of the process and its figure workers, and the
command's own split (computation / tables, figures and report). With ``--vs REF`` the
revision REF (exported with ``git archive`` into a temporary folder, run with this
environment's packages) runs in turn with the working tree, A B A B ..., and the ratio is
taken pair by pair, so that it holds on a machine whose load drifts. The load average is
printed before and after: quote the medians, and the load with them.

Python compiles each module it imports; a package installed with ``pip install .`` has its
bytecode compiled at install, an editable checkout run with ``PYTHONDONTWRITEBYTECODE=1``
compiles its own modules again at every start (about 0.2 s of the command's start-up).
``--bytecode yes`` times the command as an installed package runs it: each tree is copied to
a temporary folder and compiled there (``python -m compileall``; nothing is written into the
repository); ``--bytecode both`` times both ways, by turns, with a ratio for each.

Run:  .venv/bin/python benchmarks/bench_paper.py --runs 3 --vs main [--bytecode both]
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_COMPUTE_S = 5.0
TARGET_TOTAL_S = 8.0
ROOT = Path(__file__).resolve().parents[1]


def _export(ref: str, into: Path) -> Path:
    """The source tree of git revision ``ref`` under ``into``; returns its ``src`` folder."""
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", ref], capture_output=True, check=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    return into / "src"


def _compiled_copy(src: Path, into: Path) -> Path:
    """A copy of the source tree ``src`` under ``into`` with its bytecode compiled, as
    ``pip install .`` leaves an installed package; returns the copy."""
    copy = into / "src"
    shutil.copytree(src, copy, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(copy)], check=True)
    return copy


def _one_run(src: Path, out: Path) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": str(src)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "trackdecay.cli",
            "paper",
            "--no-progress",
            "--force",
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
        env=env,
        check=False,
    )
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"paper failed ({done.returncode}): {done.stderr.strip()[-500:]}")
    split = re.search(r"computation ([\d.]+) s, tables/figures/report ([\d.]+) s", done.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {
        "wall": wall,
        "cpu": cpu,
        "compute": float(split.group(1)) if split else float("nan"),
        "report": float(split.group(2)) if split else float("nan"),
        "files": float(sum(1 for p in out.rglob("*") if p.is_file())),
    }


def _median(runs: list[dict[str, float]], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="runs of each revision (default 3)")
    parser.add_argument("--vs", metavar="REF", default=None, help="git revision to compare with")
    parser.add_argument(
        "--bytecode",
        choices=("no", "yes", "both"),
        default="no",
        help="run with compiled bytecode, as an installed package (default no; both: each "
        "tree both ways, by turns)",
    )
    args = parser.parse_args()
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    modes = {"no": [False], "yes": [True], "both": [False, True]}[args.bytecode]
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        sources = {"this tree": ROOT / "src"}
        if args.vs:
            (root / "ref").mkdir()
            sources[args.vs] = _export(args.vs, root / "ref")
        trees: dict[tuple[str, bool], Path] = {}
        for compiled in modes:
            for k, (name, src) in enumerate(sources.items()):
                if compiled:
                    (root / f"pyc-{k}").mkdir()
                    src = _compiled_copy(src, root / f"pyc-{k}")
                trees[name, compiled] = src
        runs: dict[tuple[str, bool], list[dict[str, float]]] = {key: [] for key in trees}
        for k in range(args.runs):
            for key, src in trees.items():  # A B A B ...: pairs under the same load
                out = root / f"out-{k}-{len(runs)}-{key[0][:4]}-{int(key[1])}"
                runs[key].append(_one_run(src, out))
    print(f"load average after:  {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(
        f"{'revision':<12} {'bytecode':>8} {'wall [s]':>9} {'cpu [s]':>8} {'compute [s]':>12} "
        f"{'report [s]':>11} {'files':>6}   (medians of {args.runs} runs)"
    )
    for (name, compiled), rows in runs.items():
        print(
            f"{name:<12} {'yes' if compiled else 'no':>8} {_median(rows, 'wall'):>9.2f} "
            f"{_median(rows, 'cpu'):>8.2f} {_median(rows, 'compute'):>12.2f} "
            f"{_median(rows, 'report'):>11.2f} {_median(rows, 'files'):>6.0f}"
        )
    for compiled in modes:
        mine = runs["this tree", compiled]
        wall = _median(mine, "wall")
        print(
            f"targets{' (bytecode)' if compiled else ''}: computation <= "
            f"{TARGET_COMPUTE_S:g} s "
            f"({'yes' if _median(mine, 'compute') <= TARGET_COMPUTE_S else 'NO'}), whole "
            f"command <= {TARGET_TOTAL_S:g} s ({'yes' if wall <= TARGET_TOTAL_S else 'NO'})"
        )
        if args.vs:
            other = runs[args.vs, compiled]
            for key in ("wall", "cpu", "report"):
                ratios = [a[key] / b[key] for a, b in zip(mine, other, strict=True)]
                print(
                    f"ratio this tree / {args.vs}{', bytecode' if compiled else ''}, {key}: "
                    f"median {statistics.median(ratios):.2f} "
                    f"(pairs: {' '.join(f'{r:.2f}' for r in ratios)})"
                )


if __name__ == "__main__":
    main()
