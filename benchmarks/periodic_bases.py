"""Accuracy of the two bases of the periodic solver against max|beta| P (issue 11 item 1).

Plain script; prints one table per cell layout::

    .venv/bin/python benchmarks/periodic_bases.py

The same physical track (reference support, 0.6 m bay, a rail damper mid-bay or none) is
described with cells of 1, 2, 3, 5 and 10 bays. The one-bay cell, solved with the default
switch, is the reference (its two bases agree to 1e-13 from max|beta| P = 0.2 to 2, see
``tests/test_periodic_static.py``); the table gives the largest deviation of the multi-bay
cell's field (at the force, 0.3 m, -0.7 m and +-3 m from it) relative to the receptance,
for the wave basis alone, the state basis alone and the default switch
(:func:`trackdecay.periodic.state_basis_size`). Frequencies are chosen so that
max|beta| P of the multi-bay cell takes the listed values.
"""

from __future__ import annotations

import numpy as np

from trackdecay import periodic
from trackdecay.model import Track
from trackdecay.presets import RAIL_49, RAIL_DAMPER, reference_track
from trackdecay.timoshenko import wavenumbers

SIZES = np.array([0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0])


def field(track: Track, f: np.ndarray, limit: float) -> np.ndarray:
    omega = 2 * np.pi * f
    pos, k = track.cell_attachments(omega)
    solution = periodic.solve_floquet(
        track.rail.properties, omega, pos, k, track.period, state_basis_limit=limit
    )
    x_force = 0.37 * track.sleeper_bay
    response = periodic.point_response(solution, x_force)
    return periodic.field(response, np.array([0.0, 0.3, -0.7, 3.0, -3.0]))


def main() -> None:
    support = reference_track().support
    print("largest deviation from the one-bay cell, relative to the receptance")
    print(f"{'cell':<16}{'basis':<8}" + "".join(f"{s:>8.2g}" for s in SIZES))
    for bays in (1, 2, 3, 5, 10):
        for damper in (None, RAIL_DAMPER):
            track = Track(RAIL_49, support, 0.6, damper, None, bays)
            one = Track(RAIL_49, support, 0.6, damper, None, 1)
            f_all = np.geomspace(1e-4, 3e4, 6000)
            b1, b2 = wavenumbers(track.rail.properties, 2 * np.pi * f_all)
            size = np.maximum(np.abs(b1), np.abs(b2)) * track.period
            f = f_all[[int(np.argmin(np.abs(size - s))) for s in SIZES]]
            ref = field(one, f, periodic.STATE_BASIS_LIMIT)
            n_att = track.cell_attachments(np.array([1.0]))[0].size
            label = f"{bays} bay{'s' if bays > 1 else ''}{' + dampers' if damper else ''}"
            for name, limit in (
                ("wave", 0.0),
                ("state", np.inf),
                ("switch", periodic.STATE_BASIS_LIMIT),
            ):
                err = np.max(np.abs(field(track, f, limit) - ref), axis=1) / np.abs(ref[:, 0])
                print(f"{label:<16}{name:<8}" + "".join(f"{e:>8.0e}" for e in err))
            switch = periodic.state_basis_size(n_att)
            print(f"{'':<16}(switch at max|beta| P = {switch:g}, {n_att} attachments)")


if __name__ == "__main__":
    main()
