"""Time of each report figure on the reference study (issue 15 item 2): CPU seconds to draw,
save (PNG) and write its data, in one warmed-up process as a figure worker runs them, and
the weight the report's table gives it (:data:`trackdecay.report.figures.FIGURES`, the order
the two figure workers take them in). Also the warm-up (done once, in ``trackdecay paper``'s
own process while the study is computed: the figure workers forked after it inherit it)
and how the figures fall on two workers that take the longest first.

The study is computed once (about 2-3 s). Each figure is timed ``--repeat`` times in turn;
the median is printed. CPU time, not wall time: it holds on a shared machine, and the two
workers run side by side, so the report's figure phase takes about half the total.

Run:  .venv/bin/python benchmarks/figure_times.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import pickle
import statistics
import tempfile
import time
from pathlib import Path

from trackdecay import study
from trackdecay.report import _render_one, warm_up
from trackdecay.report import figures as figs
from trackdecay.report.draw import DEFAULT_STYLE


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timings per figure (default 3)")
    args = parser.parse_args()
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    ds = study.compute_study(study.reference_grid(), study.StudySettings(), progress=False)
    payload = pickle.dumps(ds, pickle.HIGHEST_PROTOCOL)
    start = time.process_time()
    warm_up()
    warm_up_cpu = time.process_time() - start
    cpu: dict[int, list[float]] = {}
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        (tmp / "figures").mkdir()
        (tmp / "data").mkdir()
        for _ in range(args.repeat):
            for i in range(len(figs.FIGURES)):
                start = time.process_time()
                done = _render_one(i, "benchmark", payload, tmp, ("png",), DEFAULT_STYLE)
                if done is not None:
                    cpu.setdefault(i, []).append(time.process_time() - start)
    median = {i: statistics.median(times) for i, times in cpu.items()}
    typical = statistics.median(median.values())
    print(f"load average after:  {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"warm-up: {warm_up_cpu:.2f} s CPU (beside the computation in trackdecay paper)")
    header = f"{'figure':<18} {'cpu [s]':>8} {'relative':>9} {'weight':>7}"
    print(f"{header}   (medians of {args.repeat})")
    for i, seconds in median.items():
        spec = figs.FIGURES[i]
        print(f"{spec.name:<18} {seconds:>8.3f} {seconds / typical:>9.2f} {spec.weight:>7.1f}")
    # two workers, each taking the next figure (by weight) as it becomes free
    order = sorted(median, key=lambda i: -figs.FIGURES[i].weight)
    busy = [0.0, 0.0]  # forked warm
    for i in order:
        k = busy.index(min(busy))
        busy[k] += median[i]
    total = sum(median.values())
    print(f"all figures: {total:.2f} s CPU; on two workers {busy[0]:.2f} s and {busy[1]:.2f} s")


if __name__ == "__main__":
    main()
