"""Start-up of the command line: ``trackdecay --help`` and one ``trackdecay receptance``.

Plain script::

    .venv/bin/python benchmarks/startup.py        # 10 runs of each

Each command runs in a new process (start-up included); the table gives the median wall time
against the target of issue 15 item 3, and the heavy libraries each process imported
(``-X importtime``): building the parser must import none of scipy, xarray, pandas and
matplotlib. Run it under another tree (``PYTHONPATH=<other src>``) for another version.

The first line says whether the package's bytecode is cached (``__pycache__``): an installed
package has it; with ``PYTHONDONTWRITEBYTECODE=1`` and no cache every process compiles the
modules it imports from source (``python -m compileall <src>/trackdecay`` writes the cache).
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HEAVY = ("scipy", "xarray", "pandas", "matplotlib")


def timed(argv: list[str], repeats: int) -> tuple[float, list[str]]:
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(argv, check=True, capture_output=True)
        seconds.append(time.perf_counter() - start)
    done = subprocess.run([sys.executable, "-X", "importtime", *argv[1:]], capture_output=True,
                          text=True, check=True)  # fmt: skip
    modules = {line.rsplit("|", 1)[-1].strip() for line in done.stderr.splitlines()}
    return statistics.median(seconds), [m for m in HEAVY if m in modules]


def bytecode_cached() -> bool:
    """Whether the command line's modules have cached bytecode (as an installed package)."""
    done = subprocess.run(
        [sys.executable, "-c", "import importlib.util, trackdecay.cli as c; "
         "print(importlib.util.cache_from_source(c.__file__))"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    return Path(done.stdout.strip()).exists()


def main() -> None:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    print(f"bytecode cached: {'yes' if bytecode_cached() else 'no (compiled at every start)'}")
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "r.csv")
        cases = [
            ("import trackdecay", [sys.executable, "-c", "import trackdecay"], None),
            ("trackdecay --help", [sys.executable, "-m", "trackdecay.cli", "--help"], 0.3),
            (
                "trackdecay receptance (2491 lines)",
                [sys.executable, "-m", "trackdecay.cli", "receptance", "-o", out, "--force"],
                0.5,
            ),
        ]
        print(f"{'command':>36} {'median wall [s]':>16} {'target [s]':>11}  heavy imports")
        for name, argv, target in cases:
            seconds, heavy = timed(argv, repeats)
            goal = f"{target:g}" if target else "-"
            print(f"{name:>36} {seconds:16.3f} {goal:>11}  {', '.join(heavy) or 'none'}")


if __name__ == "__main__":
    main()
