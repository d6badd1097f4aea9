"""Accuracy of the periodic solver with the force a tiny distance from a support.

Plain script; prints one table::

    .venv/bin/python benchmarks/periodic_near_support.py

Track: the lossless soft track of ``tests/test_periodic_static.py`` (20 MN/m pad and
ballast, 0.5 m bay), the force ``fraction`` of a bay from a sleeper (either side). Columns:

* ``solver vs static``: receptance at 1e-4 and 1e-3 Hz against the exact static beam on
  springs (``tests/static_beam.py``, 40 digits); the dynamic correction is 1.2e-12 and
  1.2e-10 there (it grows as f^2), target: that correction;
* ``static 15 digits``: the same static beam solved at 15 digits (about double precision)
  against 40 digits: how a double-precision reference loses digits next to a support
  (its element between force and sleeper is ``kappa G S / d`` stiff);
* ``kink``: largest ``|G(d) / G(0) - 1 - k d / (kappa G S)|`` over 1e-3 Hz ... 2 kHz (both
  bases), the analytic linear term of a force moved off a support (``k`` the support's
  dynamic stiffness), target 1e-12.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.static_beam import static_displacement
from tests.test_periodic_static import NEAR_SUPPORT, _lossless_track

import trackdecay as td
from trackdecay.response import solve_track

KINK_FREQUENCIES = np.array([1e-3, 1.0, 10.0, 100.0, 300.0, 1000.0, 2000.0])


def main() -> None:
    track = _lossless_track()
    rail = track.rail.properties
    k_static = complex(track.support.dynamic_stiffness(np.array([0.0]))[0])
    k = track.support.dynamic_stiffness(2 * np.pi * KINK_FREQUENCIES)
    solution = solve_track(track, KINK_FREQUENCIES)
    at_support = solution.receptance(0.0).values
    print("force a fraction of a bay from a sleeper, lossless soft track")
    print(
        f"{'fraction':>14} {'1e-4 Hz':>9} {'1e-3 Hz':>9} {'target':>9} "
        f"{'static 15 digits':>17} {'kink':>9} {'target':>7}"
    )
    for fraction in np.concatenate([[0.0], NEAR_SUPPORT, [0.3]]):
        x = float(fraction * track.period)
        exact = static_displacement(rail, k_static, track.sleeper_bay, x, [x])[0]
        double = static_displacement(rail, k_static, track.sleeper_bay, x, [x], digits=15)[0]
        got = td.receptance(track, np.array([1e-4, 1e-3]), position=x).values
        d = min(x, track.period - x)
        linear = k * d / rail.shear_stiffness
        kink = np.max(np.abs(solution.receptance(x).values / at_support - 1 - linear))
        kink_text = f"{kink:9.1e}" if d < 1e-6 else f"{'-':>9}"  # linear term only near it
        err = np.abs(got / exact - 1)
        print(
            f"{fraction:14.10g} {err[0]:9.1e} {err[1]:9.1e} {'1.2e-10':>9} "
            f"{abs(double / exact - 1):17.1e} {kink_text} {'1e-12':>7}"
        )


if __name__ == "__main__":
    main()
