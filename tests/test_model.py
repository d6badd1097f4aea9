"""Layer-2 objects: validation messages, presets, result shapes (design.md)."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

import trackdecay as td
from trackdecay.model import Ballast, Damper, DamperStage, RailPad, Sleeper, Track
from trackdecay.presets import HALF_SLEEPER, RAIL_49, RAIL_DAMPER, SOFT_PAD, TAMPED_BALLAST


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: RailPad(-60e6, 0.35), r"RailPad.stiffness must be a finite number > 0, got -6"),
        (lambda: RailPad(60e6, -0.1), r"RailPad.loss_factor must be a loss factor in \[0, 2"),
        (lambda: RailPad(60e6, 7.0), r"RailPad.loss_factor .* got 7.0"),
        (lambda: Ballast(math.nan, 0.6), r"Ballast.stiffness must be a finite number > 0"),
        (lambda: Sleeper(0.0), r"Sleeper.mass must be a finite number > 0, got 0.0"),
        (lambda: Sleeper(math.inf), r"Sleeper.mass must be a finite number > 0, got inf"),
        (lambda: DamperStage(1.0, "stiff"), r"DamperStage.stiffness = 'stiff' is not a quantity"),
        (lambda: Damper(()), r"Damper.stages must hold at least one"),
        (
            lambda: dataclasses.replace(RAIL_49, shear_coefficient=1.5),
            r"Rail.shear_coefficient must be in \(0, 1\]",
        ),
        (
            lambda: dataclasses.replace(RAIL_49, second_moment=-1.0),
            r"Rail.second_moment must be a finite number > 0",
        ),
        (lambda: Track(RAIL_49, _support(), 0.0), r"Track.sleeper_bay must be a finite"),
        (
            lambda: Track(RAIL_49, _support(), 0.6, RAIL_DAMPER, (0.7,)),
            r"damper_positions: 0.7 m is outside the period \(0, 0.6\) m",
        ),
        (
            lambda: Track(RAIL_49, _support(), 0.6, RAIL_DAMPER, (0.6 - 1e-9,)),
            r"is outside the period|is on a support",
        ),
        (
            lambda: Track(RAIL_49, _support(), 0.6, RAIL_DAMPER, (0.6,), bays_per_period=2),
            r"0.6 m is on a support",
        ),
        (lambda: Track(RAIL_49, _support(), 0.6, RAIL_DAMPER, (0.2, 0.2)), r"two dampers at 0.2 m"),
        (
            lambda: Track(RAIL_49, _support(), 0.6, None, (0.3,)),
            r"damper_positions given but Track.damper is None",
        ),
        (
            lambda: Track(RAIL_49, _support(), 0.6, bays_per_period=0),
            r"bays_per_period must be an integer >= 1, got 0",
        ),
        (
            lambda: td.reference_track(pad="medium"),  # type: ignore[arg-type]
            r"pad must be one of 'soft', 'stiff', got 'medium'",
        ),
    ],
)
def test_validation_messages(make: object, message: str) -> None:
    """Each invalid parameter raises ValueError naming the field, the value and the range."""
    with pytest.raises(ValueError, match=message):
        make()  # type: ignore[operator]


def _support() -> td.Support:
    return td.Support(SOFT_PAD, HALF_SLEEPER, TAMPED_BALLAST)


def test_reference_track_presets() -> None:
    """study.md Table 1 values reach the track; ρS within 0.02 % of 49.4 kg/m; dampers at
    mid-span with masses 2 × 1.825 kg and 2 × 1.757 kg."""
    track = td.reference_track(pad="stiff", ballast="settled", bay="long", dampers=True)
    assert track.support.pad.stiffness == 300e6
    assert track.support.ballast.stiffness == 100e6
    assert track.sleeper_bay == 0.595
    assert track.damper_positions == (0.2975,)
    assert RAIL_49.translational_mass == pytest.approx(49.4, rel=2e-4)
    assert RAIL_DAMPER.masses == [3.65, 3.514]
    assert not td.reference_track().has_dampers


def test_truncated_layout_centred_on_force() -> None:
    """N supports centred on the force with the dampers between them (model.md §5)."""
    track = td.reference_track(dampers=True)
    pos, stiff, is_support = track.truncated_attachments(np.array([100.0]), 5, 0.272)
    assert is_support.sum() == 5
    assert (~is_support).sum() == 4
    assert np.all(np.diff(pos) > 0)
    assert pos[0] + pos[-1] == pytest.approx(2 * 0.272, abs=0.544)
    assert stiff.shape == (1, 9)


def test_light_damping_and_without_dampers() -> None:
    track = td.reference_track(dampers=True).light_damping(0.0)
    assert track.rail.loss_factor == 0.0
    assert track.support.pad.loss_factor == 0.0
    assert track.support.ballast.loss_factor == 0.0
    assert track.damper is not None
    assert all(s.loss_factor == 0 for s in track.damper.stages)
    assert not track.without_dampers().has_dampers


def test_receptance_result_and_bad_inputs() -> None:
    """Receptance shapes and frequency axis; bad frequency/position/method/N are rejected."""
    track = td.reference_track()
    r = td.receptance(track, [100.0, 200.0], "above_sleeper", method="truncated", n_supports=61)
    assert r.frequency.shape == (2,)
    assert r.values.shape == (2,)
    assert r.position == 0.0
    assert r.position_label == "above_sleeper"
    assert r.solver.n_supports == 61
    with pytest.raises(ValueError, match="frequency must be finite and > 0 Hz, got -1"):
        td.receptance(track, [-1.0])
    with pytest.raises(ValueError, match="position must be 'midspan', 'above_sleeper'"):
        td.receptance(track, [100.0], position="middle")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="method must be"):
        td.receptance(track, [100.0], method="fem")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="n_supports must be an integer >= 2"):
        td.receptance(track, [100.0], method="truncated", n_supports=1)
    with pytest.raises(ValueError, match=r"tolerance must be in \(0, 1\)"):
        td.receptance(track, [100.0], tolerance=0.0)


def test_field_shapes_and_plots() -> None:
    """WaveField (n_freq, n_x) and seven snapshots; .plot returns axes with labelled units."""
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    track = td.reference_track()
    field = td.displacement(
        track, [100.0, 500.0], np.linspace(-2, 2, 41), "midspan", method="truncated", n_supports=121
    )
    assert field.values.shape == (2, 41)
    assert field.snapshots(1).shape == (7, 41)
    ax = field.plot(index=1)
    assert "[m]" in ax.get_xlabel()
    r = td.receptance(track, [100.0, 200.0], method="truncated", n_supports=61)
    ax = r.plot()
    assert "[m/N]" in ax.get_ylabel()
    assert "[Hz]" in ax.get_xlabel()


def test_import_does_not_import_matplotlib() -> None:
    """``import trackdecay`` must not import matplotlib (issue 2, item 1)."""
    code = "import sys, trackdecay; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
