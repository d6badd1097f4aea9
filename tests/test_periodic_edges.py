"""Issue 11 items 1-3 reproduced at the command line and the layer-2 API: the periodic
solver below 1 Hz, at the Timoshenko cut-off of a lossless rail, and positions far from the
origin (src/trackdecay/periodic.py, response.py, decay_result.py)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import trackdecay as td
from trackdecay import periodic
from trackdecay.bands import third_octave_bands
from trackdecay.cli import main
from trackdecay.response import (
    POSITION_LIMIT,
    TrackSolution,
    clear_solution_cache,
    resolve_position,
    solve_track,
)


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as handle:
        return list(csv.DictReader(handle))


def test_receptance_below_one_hz_at_the_command_line(tmp_path: Path) -> None:
    """`receptance --fmin 0.001 --fmax 0.01 --df 0.003` (0.0316 + 0.0461i m/N before):
    about 1.36e-8 - 4.6e-9i m/N, passive, within 1e-3 of each other (quasi-static)."""
    out = tmp_path / "r.csv"
    code = main(
        ["receptance", "--fmin", "0.001", "--fmax", "0.01", "--df", "0.003", "-o", str(out)]
    )
    assert code == 0
    rows = _rows(out)
    values = np.array([float(r["real"]) + 1j * float(r["imag"]) for r in rows])
    assert values.size == 4
    assert np.all(np.abs(values - (1.3615e-8 - 4.604e-9j)) < 1e-3 * 1.44e-8)
    assert np.all(values.imag < 0)


def test_waves_at_the_cut_off_at_the_command_line(tmp_path: Path) -> None:
    """`waves --frequency 6018.582849781734` (the cut-off of the undamped snapshots' rail:
    LinAlgError, exit 1 before) writes finite snapshots, exit 0."""
    out = tmp_path / "w.csv"
    code = main(["waves", "--frequency", "6018.582849781734", "-o", str(out)])
    assert code == 0
    values = np.array([float(r["displacement_m_per_n"]) for r in _rows(out)])
    assert values.size > 100
    assert np.all(np.isfinite(values))
    assert np.max(np.abs(values)) > 0


def test_positions_beyond_the_limit_are_refused() -> None:
    """A force or response position beyond 1e6 m (where a double no longer places it within
    1e-10 m modulo the period) is a ValueError naming the parameter, the value and the
    range (tdr --position 1e17 gave 0.54 dB/m instead of 9.6, 1e308 the partition floor)."""
    track = td.reference_track()
    for bad in (1e17, -2e6, 1e308):
        with pytest.raises(ValueError, match=r"position must be a finite distance .*1e\+06 m"):
            resolve_position(track, bad)
        with pytest.raises(ValueError, match=r"1e\+06"):
            td.receptance(track, [100.0, 200.0], bad)
        with pytest.raises(ValueError, match=r"1e\+06"):
            td.track_decay_rate(track, bad)
    with pytest.raises(ValueError, match=r"^x must be a finite distance .*got 1e\+17"):
        td.displacement(track, [100.0], [0.0, 1e17])
    assert resolve_position(track, POSITION_LIMIT)[0] == POSITION_LIMIT


def test_far_positions_are_reduced_modulo_the_period() -> None:
    """A force 100 000 bays from the origin (54 400.272 m) is mid-span: the receptance, the
    field around it and the TDR equal those at mid-span (1e-9; the position carries the
    rounding of 1e5 x 0.544 m, 1e-11 m), with both solvers for the receptance."""
    track = td.reference_track(dampers=True)
    far = 0.272 + 100_000 * track.sleeper_bay
    f = np.array([100.0, 800.0, 2000.0])
    np.testing.assert_allclose(
        td.receptance(track, f, far).values, td.receptance(track, f, "midspan").values, rtol=1e-9
    )
    trunc_far = td.receptance(track, f, far, "truncated", n_supports=121, tolerance=0.5)
    trunc_mid = td.receptance(track, f, "midspan", "truncated", n_supports=121, tolerance=0.5)
    np.testing.assert_allclose(trunc_far.values, trunc_mid.values, rtol=1e-9)
    x = np.array([-1.3, 0.0, 2.2])
    np.testing.assert_allclose(
        td.displacement(track, f, far + x, far).values,
        td.displacement(track, f, 0.272 + x, "midspan").values,
        rtol=1e-9,
    )
    bands = third_octave_bands(400, 800)
    a = td.track_decay_rate(track, far, bands, points_per_band=4)
    b = td.track_decay_rate(track, "midspan", bands, points_per_band=4)
    np.testing.assert_allclose(a.values, b.values, rtol=1e-9)
    assert a.position == far  # the result keeps the user's position


def test_one_solution_serves_every_position() -> None:
    """solve_track solves a track on a grid once: a second call (an equal track object)
    returns the same solution, whose receptance and field for any position equal the
    receptance and displacement functions; clear_solution_cache forgets it."""
    clear_solution_cache()
    f = np.array([50.0, 400.0, 1700.0])
    solved = solve_track(td.reference_track(dampers=True), f)
    assert isinstance(solved, TrackSolution)
    assert solve_track(td.reference_track(dampers=True), f) is solved
    for position in ("midspan", "above_sleeper", 0.1):
        np.testing.assert_array_equal(
            solved.receptance(position).values,
            td.receptance(td.reference_track(dampers=True), f, position).values,
        )
    x = np.linspace(-2.0, 2.0, 9)
    np.testing.assert_array_equal(
        solved.displacement(x, 0.1).values,
        td.displacement(td.reference_track(dampers=True), f, x, 0.1).values,
    )
    clear_solution_cache()
    assert solve_track(td.reference_track(dampers=True), f) is not solved


def test_reduction_is_exact() -> None:
    """periodic.reduce_position is fmod (exact) into [0, P); k P up to 1e-12 P gives 0."""
    period = 0.544
    x = np.array([0.1, -0.1, 3 * period, 3 * period - 1e-14, 1e5 + 0.3])
    got = periodic.reduce_position(x, period)
    assert np.all((got >= 0) & (got < period))
    assert got[0] == 0.1
    assert got[1] == pytest.approx(period - 0.1, abs=1e-15)
    assert got[2] == 0.0
    assert got[3] == 0.0
    assert got[4] == np.fmod(1e5 + 0.3, period)
