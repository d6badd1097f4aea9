"""The ``pass_by`` design objective: the total pass-by rolling-noise change (CNOSSOS-EU track
+ vehicle terms) of :func:`trackdecay.pass_by_change`, precomputed once per design."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from trackdecay import noise
from trackdecay.bands import third_octave_bands
from trackdecay.decay_result import track_decay_rate
from trackdecay.design import OBJECTIVES, Case, SearchSettings, TdrSettings, design_damper
from trackdecay.noise import PassBySettings, pass_by_change
from trackdecay.noise.pass_by import BANDS as CNOSSOS_BANDS
from trackdecay.presets import RAIL_DAMPER, reference_track
from trackdecay.standards import a_weighting

BANDS = third_octave_bands(100, 2000)
SOFT = reference_track(pad="soft")
CHEAP = SearchSettings(population=4, generations=4, points_per_band=4)
QUICK = TdrSettings(points_per_band=8, partition_extent_bays=64)
SETTINGS = (
    PassBySettings(),
    PassBySettings(speed=100 / 3.6, track_class="M/S", wheel_diameter=0.84, rail_share=0.7),
    PassBySettings(
        track_class="B/H",
        rail_roughness="E",
        wheel_roughness="c",
        superstructure=True,
        a_weighted_over="treated",
        rail_share=tuple(np.linspace(0.4, 1.0, len(BANDS))),
    ),
)


@pytest.fixture(scope="module")
def rates() -> tuple[np.ndarray, np.ndarray]:
    """TDR of the soft-pad track without and with the reference damper [dB/m]."""
    without = track_decay_rate(SOFT, "midspan", BANDS, points_per_band=4).values
    damped = reference_track(pad="soft", dampers=True)
    return without, track_decay_rate(damped, "midspan", BANDS, points_per_band=4).values


@pytest.mark.parametrize("settings", SETTINGS)
def test_objective_is_the_total_change_of_pass_by_change(
    settings: PassBySettings, rates: tuple[np.ndarray, np.ndarray]
) -> None:
    """The objective of a damper equals NoiseChange.a_weighted_total_change, and the
    precomputed rail-only number its a_weighted_rail_change (1e-9 dB), for several
    vehicles, tracks, roughness classes, rail shares and sum ranges."""
    without, with_ = rates
    weights = settings.rolling_noise().weights(BANDS.nominal)
    case = Case(BANDS, without, with_, 7.0, None, np.ones(len(BANDS), bool), weights)
    full = pass_by_change(without, with_, band=BANDS.nominal, **settings.keywords())
    assert OBJECTIVES["pass_by"].value(case) == pytest.approx(
        full.a_weighted_total_change, abs=1e-9
    )
    total, rail = weights.changes(without, with_)
    assert rail == pytest.approx(full.a_weighted_rail_change, abs=1e-9)
    assert total == pytest.approx(full.a_weighted_total_change, abs=1e-9)
    assert rail < total < 0  # the wheel term caps the benefit
    assert OBJECTIVES["pass_by"].lower_is_better


def test_without_the_vehicle_term_the_total_is_the_rail_only_change(
    rates: tuple[np.ndarray, np.ndarray],
) -> None:
    """With rail_share = 1 and the wheel (vehicle) term removed, the total reduces to the
    rail-only change, which is the hand sum 10 lg(sum E_b rho_b / sum E_b) of the track
    term's A-weighted band energies E_b with rho_b = TDR_without / TDR_with (untreated
    bands rho = 1)."""
    without, with_ = rates
    terms = PassBySettings(track_class="M/H").rolling_noise()
    silent = dataclasses.replace(terms, vehicle_level=np.full(CNOSSOS_BANDS.centre.size, -np.inf))
    total, rail = silent.weights(BANDS.nominal).changes(without, with_)
    assert total == pytest.approx(rail, abs=1e-12)
    energy = 10 ** ((terms.track_level + a_weighting(CNOSSOS_BANDS.centre)) / 10)
    ratio = np.ones(CNOSSOS_BANDS.centre.size)
    inside = np.isin(CNOSSOS_BANDS.nominal, BANDS.nominal)
    ratio[inside] = without / with_
    hand = 10 * np.log10(np.sum(energy * ratio) / np.sum(energy))
    assert rail == pytest.approx(hand, abs=1e-9)
    full = silent.change(without, with_, band=BANDS.nominal)
    assert full.a_weighted_total_change == pytest.approx(hand, abs=1e-9)
    with_vehicle = terms.weights(BANDS.nominal).changes(without, with_)
    assert with_vehicle[1] == pytest.approx(rail, abs=1e-12)  # rail-only: no wheel in it
    assert with_vehicle[0] > rail + 0.5  # the wheel caps the total by more than 0.5 dB


@pytest.fixture(scope="module")
def designed() -> object:
    """A short 2-stage pass_by design at the reference damper's mass on the soft-pad track."""
    return design_damper(
        SOFT,
        RAIL_DAMPER.total_mass,
        stages=2,
        objective="pass_by",
        search=CHEAP,
        settings=QUICK,
        sensitivity=False,
        pass_by={"track_class": "M/S"},
    )


def test_short_pass_by_design_beats_its_start_and_the_reference(designed: object) -> None:
    """Never worse than its start (search settings); lower total pass-by change than the
    reference damper on the same track (study settings); its value is pass_by_change of its
    own TDR, and the rail-only number is reported beside it."""
    d = designed.designs[0]  # type: ignore[attr-defined]
    ref = designed.reference  # type: ignore[attr-defined]
    assert designed.objective.name == "pass_by"  # type: ignore[attr-defined]
    assert designed.pass_by.track_class == "M/S"  # type: ignore[attr-defined]
    assert d.search_score <= d.start_score
    assert d.value < ref.value - 0.05
    without = designed.tdr_without[0, 0]  # type: ignore[attr-defined]
    full = pass_by_change(without, d.evaluated.tdr[0, 0], band=BANDS.nominal, track_class="M/S")
    assert d.value == pytest.approx(full.a_weighted_total_change, abs=1e-9)
    assert d.evaluated.pass_by_total[0] == pytest.approx(d.value, abs=1e-12)
    assert d.evaluated.pass_by_rail[0] == pytest.approx(full.a_weighted_rail_change, abs=1e-9)
    change = noise.level_change(without, d.evaluated.tdr[0, 0])
    rail = noise.a_weighted_change(change, BANDS.centre, tdr_without=without)
    assert d.evaluated.a_weighted[0] == pytest.approx(rail, abs=1e-12)


def test_summary_and_front_say_which_change_is_which(designed: object) -> None:
    data = designed.summary()  # type: ignore[attr-defined]
    entry = data["budgets"][0]
    d = designed.designs[0]  # type: ignore[attr-defined]
    assert entry["a_weighted_total_change_db"] == pytest.approx(d.value)
    assert entry["a_weighted_rail_change_db"] == pytest.approx(d.evaluated.pass_by_rail[0])
    assert entry["objective"] == entry["a_weighted_total_change_db"]
    assert "reference_a_weighted_total_change_db" in entry
    assert data["objective"]["name"] == "pass_by"
    assert data["pass_by"]["track_class"] == "M/S"
    assert "TOTAL" in data["definitions"]["a_weighted_total_change_db"]
    front = designed.front()  # type: ignore[attr-defined]
    assert list(front["objective_name"]) == ["pass_by"]
    assert front["objective"][0] == front["a_weighted_total_change_db"][0]


@pytest.mark.parametrize(
    ("pass_by", "message"),
    [
        ({"speed": 900.0}, "speed = 900.0 m/s is out of range; accepted: (0, 150] m/s"),
        ({"colour": 1}, "pass_by has no field 'colour'; accepted:"),
        ({"rail_share": (0.5, 0.6, 0.7)}, "pass_by.rail_share has 3 values; accepted: one"),
        ({"rail_share": 0.0}, "rail_share must be in (0, 1]"),
        ({"wheel_diameter": 0.9}, "wheel_diameter = 0.9 m has no vehicle transfer function"),
        ({"track_class": "Q"}, "'Q' is not a column of Table G-3"),
        ("fast", "pass_by must be a PassBySettings or a mapping"),
    ],
)
def test_bad_pass_by_settings(pass_by: object, message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        design_damper(SOFT, 3.0, objective="pass_by", search=CHEAP, pass_by=pass_by)  # type: ignore[arg-type]
