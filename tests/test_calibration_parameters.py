"""Parameters by study-file path on the frozen track tree (trackdecay.calibration.parameters)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import trackdecay as td
from trackdecay.calibration import parameters
from trackdecay.calibration.parameters import resolve, value_of, with_values

DAMPED = td.reference_track(dampers=True)


def test_study_file_names_reach_the_fields() -> None:
    """pad/sleeper/ballast are shorthands of support.*, bay of sleeper_bay, stageN is
    stages[N-1]; each reads the value the dataclass holds."""
    t = DAMPED
    assert value_of(t, resolve("pad.stiffness", t)) == t.support.pad.stiffness
    assert value_of(t, resolve("ballast.loss_factor", t)) == t.support.ballast.loss_factor
    assert value_of(t, resolve("sleeper.mass", t)) == t.support.sleeper.mass
    assert value_of(t, resolve("rail.loss_factor", t)) == t.rail.loss_factor
    assert value_of(t, resolve("bay", t)) == t.sleeper_bay
    assert t.damper is not None
    second = t.damper.stages[1]
    assert value_of(t, resolve("damper.stage2.mass", t)) == second.mass
    path = resolve("damper.stages[1].mass", t)  # the 0-based list index, as in the TOML list
    assert path.name == "damper.stage2.mass"
    assert value_of(t, path) == second.mass


def test_fittable_lists_every_real_field_by_its_study_file_name() -> None:
    names = parameters.fittable(DAMPED)
    for expected in (
        "rail.youngs_modulus",
        "pad.stiffness",
        "pad.loss_factor",
        "sleeper.mass",
        "ballast.stiffness",
        "bay",
        "damper.stage1.mass",
        "damper.stage2.loss_factor",
    ):
        assert expected in names
    assert "bays_per_period" not in names  # an integer count, not a free parameter
    assert not any("name" in n.split(".")[-1] for n in names)


def test_with_values_replaces_only_the_named_fields() -> None:
    t = DAMPED
    paths = {resolve("pad.stiffness", t): 123e6, resolve("damper.stage1.stiffness", t): 7e6}
    new = with_values(t, paths)
    assert new.support.pad.stiffness == 123e6
    assert new.damper is not None
    assert t.damper is not None
    assert new.damper.stages[0].stiffness == 7e6
    assert new.damper.stages[1] == t.damper.stages[1]
    assert new.support.ballast == t.support.ballast
    assert new.rail == t.rail
    assert t.support.pad.stiffness == 60e6  # the original is untouched (frozen)


def test_a_new_bay_keeps_dampers_at_their_place_in_the_bay() -> None:
    new = with_values(DAMPED, {resolve("bay", DAMPED): 0.65})
    assert new.sleeper_bay == 0.65
    assert new.damper_positions == pytest.approx((0.325,))


def test_values_outside_a_component_range_raise_its_own_error() -> None:
    with pytest.raises(ValueError, match="loss factor"):
        with_values(DAMPED, {resolve("pad.loss_factor", DAMPED): 5.0})


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("pad.stifness", "did you mean 'pad.stiffness'"),
        ("pad", "unknown parameter 'pad'"),
        ("damper.stage3.mass", "item 3 does not exist"),
        ("rail.name", "unknown parameter"),
        ("pad..stiffness", "is not a field name"),
    ],
)
def test_unknown_names_are_refused_with_a_hint(name: str, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        resolve(name, DAMPED)


def test_a_track_without_damper_has_no_damper_parameters() -> None:
    with pytest.raises(ValueError, match="no damper"):
        resolve("damper.stage1.mass", td.reference_track())


def test_fields_of_any_component_class_are_fittable_without_changes() -> None:
    """Generic resolution: the fields of a component class the module never names (a
    fractional Zener pad: static_stiffness, relaxation_time, ...) are read and replaced with
    dataclasses.replace, and the track computes with the new value."""
    base = td.reference_track()
    pad = td.FractionalZener(
        static_stiffness=60e6, stiffness_ratio=1.0, relaxation_time=1e-4, order=0.5
    )
    track = dataclasses.replace(base, support=dataclasses.replace(base.support, pad=pad))
    assert "pad.static_stiffness" in parameters.fittable(track)
    assert "pad.relaxation_time" in parameters.fittable(track)
    new = with_values(track, {resolve("pad.static_stiffness", track): 300e6})
    assert new.support.pad.static_stiffness == 300e6
    f = np.array([500.0])
    # stiffness ratio 1: K = k0 at every frequency, i.e. a lossless 300 MN/m pad
    stiff = dataclasses.replace(
        base, support=dataclasses.replace(base.support, pad=td.RailPad(300e6, 0.0))
    )
    np.testing.assert_allclose(
        td.receptance(new, f).values, td.receptance(stiff, f).values, rtol=1e-12
    )
    # units of every component field from the study files' one table (config.FIELD_KINDS)
    assert parameters.unit_of(resolve("pad.relaxation_time", track)).symbol == "s"
    assert parameters.unit_of(resolve("pad.static_stiffness", track)).symbol == "N/m"
    assert parameters.unit_of(resolve("pad.order", track)).symbol == ""


def test_units_come_from_the_field_name() -> None:
    assert parameters.unit_of(resolve("pad.stiffness", DAMPED)).symbol == "N/m"
    assert parameters.unit_of(resolve("damper.stage1.mass", DAMPED)).symbol == "kg"
    assert parameters.unit_of(resolve("rail.youngs_modulus", DAMPED)).symbol == "Pa"
    assert parameters.unit_of(resolve("bay", DAMPED)).symbol == "m"
    assert parameters.unit_of(resolve("pad.loss_factor", DAMPED)).symbol == ""
