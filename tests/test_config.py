"""Study configuration files (trackdecay.config): units, presets, grids, round trip, errors.

Source of the reference values: spec/study.md, Table 1 of the reference paper (the presets).
Unit conversions are checked to 1e-12 relative (pint is exact up to float rounding).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
from collections.abc import Callable
from pathlib import Path

import pytest
import tomli_w
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.strategies import tracks
from trackdecay import config
from trackdecay.bands import NOMINAL
from trackdecay.calibration.fitfile import parse_fit_table
from trackdecay.design.table import parse_design
from trackdecay.errors import UserError
from trackdecay.model import Track
from trackdecay.presets import RAIL_DAMPER, reference_track


def _bare(track: Track) -> Track:
    return dataclasses.replace(track, name="")


def test_example_is_the_reference_study() -> None:
    """`trackdecay init`'s file gives the paper's 16 tracks, each equal to its preset."""
    study = config.loads(config.example_config())
    assert [a.name for a in study.axes] == ["pad", "ballast", "bay", "damper"]
    assert study.shape == (2, 2, 2, 2)
    assert study.settings.positions == ("midspan", "above_sleeper")
    assert study.settings.frequency == (10.0, 2500.0, 1.0)
    assert study.settings.frequency_grid().size == 2491
    assert (study.settings.band_min, study.settings.band_max) == (100.0, 2000.0)
    for scenario in study.scenarios:
        c = dict(scenario.coords)
        want = reference_track(c["pad"], c["ballast"], c["bay"], c["damper"] == "reference")
        assert _bare(scenario.track) == _bare(want), scenario.label
    names = [s.track.name for s in study.scenarios]
    assert len(set(names)) == 16  # distinct labels for the report's tables


def test_units_are_converted_to_si() -> None:
    """Strings with units become SI numbers (1e-12 relative)."""
    text = """
    [track]
    pad = { stiffness = "60 kN/mm", loss_factor = 0.35 }
    sleeper = { mass = "131000 g" }
    ballast = { stiffness = 40e6, loss_factor = 0.6 }
    bay = "54.4 cm"
    [track.rail]
    preset = "49kg"
    area = "62.92 cm^2"
    second_moment = "1816 cm^4"
    youngs_modulus = "210 GPa"
    density = "7.85 g/cm^3"
    loss_factor = "2 %"
    """
    track = config.loads(text).single_track()
    assert track.rail.area == pytest.approx(62.92e-4, rel=1e-12)
    assert track.rail.second_moment == pytest.approx(18.16e-6, rel=1e-12)
    assert track.rail.density == pytest.approx(7850.0, rel=1e-12)
    assert track.rail.loss_factor == pytest.approx(0.02, rel=1e-12)
    assert track.support.pad.stiffness == pytest.approx(60e6, rel=1e-12)
    assert track.support.sleeper.mass == pytest.approx(131.0, rel=1e-12)
    assert track.sleeper_bay == pytest.approx(0.544, rel=1e-12)


def test_presets_partly_overridden_and_defaults() -> None:
    text = """
    [track]
    pad = { preset = "stiff", loss_factor = 0.2 }
    damper = { preset = "reference", positions = ["200 mm"], stages = [{}, { mass = "4 kg" }] }
    """
    track = config.loads(text).single_track()
    assert track.support.pad.stiffness == 300e6
    assert track.support.pad.loss_factor == 0.2
    assert track.support.ballast.stiffness == 40e6  # default: tamped
    assert track.sleeper_bay == 0.544  # default: short bay
    assert track.damper_positions == (0.2,)
    assert track.damper is not None
    assert track.damper.stages[0] == RAIL_DAMPER.stages[0]
    assert track.damper.stages[1].mass == 4.0
    assert track.damper.stages[1].stiffness == RAIL_DAMPER.stages[1].stiffness


def test_an_empty_file_is_the_default_track() -> None:
    track = config.loads("").single_track()
    assert _bare(track) == _bare(reference_track())


def test_grid_axes_from_lists() -> None:
    """Quantities as a list: SI coordinates; damper positions as a list of lists."""
    text = """
    [track]
    pad = { preset = "soft", stiffness = ["60 MN/m", "120 MN/m", 2.4e8] }
    damper = { preset = "reference", positions = [["136 mm"], ["136 mm", "408 mm"]] }
    """
    study = config.loads(text)
    assert study.coordinates() == {
        "pad.stiffness": [60e6, 120e6, 240e6],
        "damper.positions": ["damper.positions 1", "damper.positions 2"],
    }
    assert len(study.scenarios) == 6
    last = study.scenarios[-1].track
    assert last.support.pad.stiffness == 240e6
    assert last.damper_positions == pytest.approx((0.136, 0.408), rel=1e-12)
    with pytest.raises(UserError, match=r"has grid axes pad\.stiffness"):
        study.single_track()


def test_stage_axis_and_tables_with_labels() -> None:
    text = """
    [track]
    ballast = [{ stiffness = "60 MN/m", loss_factor = 0.5, label = "new" }, "settled"]
    damper = { preset = "reference", stages = [{ mass = ["3 kg", "4 kg"] }, {}] }
    """
    study = config.loads(text)
    assert study.coordinates() == {
        "ballast": ["new", "settled"],
        "damper.stage1.mass": [3.0, 4.0],
    }
    assert study.scenarios[0].track.support.ballast.stiffness == 60e6


def _equal_studies(a: config.Study, b: config.Study) -> None:
    assert a == b
    for x, y in zip(a.scenarios, b.scenarios, strict=True):
        assert x.coords == y.coords
        assert x.track == y.track


@pytest.mark.parametrize(
    "text",
    [
        config.example_config(),
        '[track]\npad = { preset = "soft", stiffness = ["60 MN/m", "80 MN/m"] }\n',
        '[track]\nbay = ["short", "600 mm"]\ndamper = [false, "reference"]\n',
        '[track]\nname = "mine"\ndamper = { preset = "reference", positions = [["0.1 m"], '
        '["0.2 m", "0.3 m"]] }\n[study]\noutputs = ["receptance"]\n',
        '[track]\nbays_per_period = 2\ndamper = { preset = "reference", positions = ["0.7 m"] }\n'
        '[track.rail]\npreset = "49kg"\nloss_factor = 0.02\n',
        '[track]\ndamper = { preset = "reference", stages = [{ mass = ["3 kg", "4 kg"] }, {}] }\n',
    ],
)
def test_config_objects_config_round_trip(text: str) -> None:
    """config -> objects -> config (TOML) -> objects gives equal studies and tracks."""
    study = config.loads(text)
    again = config.loads(config.dumps(study))
    _equal_studies(study, again)
    assert config.dumps(again) == config.dumps(study)  # and the text is stable


@settings(max_examples=25, deadline=None)
@given(tracks())
def test_track_round_trip(track: Track) -> None:
    """Any valid Track -> plain SI table -> TOML -> Track is the same track."""
    text = tomli_w.dumps({"track": config.track_to_config(track)})
    assert _bare(config.loads(text).single_track()) == _bare(track)


ERRORS = [
    (
        '[track]\npad = { stifness = "60 MN/m" }',
        "unknown key track.pad.stifness; did you mean 'stiffness'?",
    ),
    ("[tracks]\n", "unknown key tracks; did you mean 'track'?"),
    ('[study]\noutputz = ["tdr"]', "unknown key study.outputz; did you mean 'outputs'?"),
    ('[track]\npad = "sfot"', "track.pad = 'sfot' is not accepted; did you mean 'soft'?"),
    ('[track]\npad = { stiffness = "60 MN" }', "track.pad.stiffness = '60 MN' has dimension"),
    ('[track]\nbay = "544 kg"', "a length in m is needed"),
    ('[track]\nsleeper = { mass = "131 kg/m" }', "but a mass in kg is needed"),
    (
        '[track]\npad = { stiffness = "-60 MN/m" }',
        "is out of range; accepted: a stiffness in [1, 1e+13] N/m",
    ),
    ("[track]\nsleeper = { mass = 0 }", "track.sleeper.mass = 0 is out of range"),
    ("[track]\npad = { stiffness = nan }", "track.pad.stiffness = nan is not finite"),
    ('[track]\npad = { stiffness = "inf N/m" }', "is not finite"),
    ('[track]\nballast = { preset = "tamped", loss_factor = -0.1 }', "loss factor in [0, 2]"),
    ('[track]\nballast = { preset = "tamped", loss_factor = 50 }', "loss factor in [0, 2]"),
    ('[track]\nrail = { preset = "49kg", shear_coefficient = 1.5 }', "coefficient in [0.001, 1]"),
    ('[track]\npad = { stiffness = "1,5 MN/m" }', "use a decimal point"),
    ('[track]\npad = { stiffness = "9**9**9 N/m" }', "only units may carry a (small) exponent"),
    ('[track]\npad = { stiffness = "60 blorbs" }', "is not a quantity with known units"),
    ("[track]\npad = { stiffness = true }", "is not a number"),
    ("[track]\npad = { loss_factor = 0.3 }", "track.pad.stiffness is missing"),
    (
        "[track\npad = 1",
        "malformed TOML: Expected ']' at the end of a table declaration (at line 1",
    ),
    ("x = 1\n\n[track]\npad = = 3", "malformed TOML: Invalid value (at line 4, column 7)"),
    (
        '[study]\nfrequency = { min = "0 Hz", max = "10 Hz", step = "1 Hz" }',
        "study.frequency.min = '0 Hz' is out of range",
    ),
    ('[study]\nfrequency = { min = "-5 Hz", max = "10 Hz", step = "1 Hz" }', "is out of range"),
    (
        '[study]\nfrequency = { min = "100 Hz", max = "10 Hz", step = "1 Hz" }',
        "study.frequency.max = '10 Hz' must be above study.frequency.min = '100 Hz'",
    ),
    (
        '[study]\nfrequency = { min = "10 Hz", max = "100 Hz", step = "60 Hz" }',
        "study.frequency.step = '60 Hz' is too coarse: it gives 2 frequencies",
    ),
    (
        '[study]\nfrequency = { min = "10 Hz", max = "2500 Hz", step = "100 Hz" }',
        "too coarse for frequencies and regimes",
    ),
    (
        '[study]\nfrequency = { min = "10 Hz", max = "20000 Hz", step = "0.01 Hz" }',
        "at most 200000 are accepted",
    ),
    ('[track]\ndamper = { preset = "reference", positions = ["544 mm"] }', "is outside the bay"),
    ('[track]\ndamper = { preset = "reference", positions = ["-1 mm"] }', "is outside the bay"),
    (
        '[track]\nbays_per_period = 2\ndamper = { preset = "reference", positions = ["544 mm"] }',
        "puts the damper on a support",
    ),
    (
        '[track]\ndamper = { preset = "reference", positions = ["0.1 m", "100 mm"] }',
        "two dampers at the same place",
    ),
    (
        '[track]\ndamper = { stages = [{ mass = "1 kg" }] }',
        "track.damper.stages[0].stiffness is missing",
    ),
    ('[track]\ndamper = "referense"', "did you mean 'reference'?"),
    ('[track]\npad = ["soft", "soft"]', "repeats a value"),
    ("[track]\npad = []", "is an empty grid axis"),
    ('[track]\npad = ["soft", ["stiff"]]', "nests grid axes"),
    ("[track]\nbays_per_period = 1000000", "track.bays_per_period = 1000000 is out of range"),
    (
        '[study]\noutputs = ["tdrr"]',
        "study.outputs[0] = 'tdrr' is not accepted; did you mean 'tdr'?",
    ),
    ('[study]\npositions = ["midspam"]', "did you mean 'midspan'?"),
    ('[study]\ntdr = { min = "110 Hz" }', "is not a nominal one-third-octave band centre"),
    (
        '[study]\ntdr = { min = "2000 Hz", max = "100 Hz" }',
        "study.tdr.max = '100 Hz' is below study.tdr.min = '2000 Hz'",
    ),
    (
        '[study]\nwaves = { frequencies = ["0 Hz"] }',
        "study.waves.frequencies[0] = '0 Hz' is out of range",
    ),
    ('[study]\nmethod = "exact"', "study.method = 'exact' is not accepted"),
    ('[study]\noutputs = ["damper"]', "study.outputs asks for 'damper' but no track"),
]


@pytest.mark.parametrize(("text", "message"), ERRORS)
def test_errors_name_field_value_and_what_is_accepted(text: str, message: str) -> None:
    with pytest.raises(UserError) as exc:
        config.loads(text, "s.toml")
    assert str(exc.value).startswith("s.toml: ")
    assert message in str(exc.value)
    assert "\n" not in str(exc.value)


def test_grid_too_large() -> None:
    axis = "[" + ", ".join(f'"{60 + i} MN/m"' for i in range(20)) + "]"
    text = f"[track]\npad = {{ stiffness = {axis} }}\nballast = {{ stiffness = {axis} }}\n"
    text += f"sleeper = {{ mass = [{', '.join(str(100 + i) for i in range(20))}] }}\n"
    with pytest.raises(UserError, match=r"the grid has 8000 scenarios \(20 x 20 x 20\)"):
        config.loads(text)


def test_load_reports_file_problems(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="does not exist"):
        config.load(tmp_path / "none.toml")
    with pytest.raises(UserError, match="is a directory"):
        config.load(tmp_path)
    bad = tmp_path / "bad.toml"
    bad.write_bytes(b'[track]\nname = "\xff"\n')
    with pytest.raises(UserError, match="not UTF-8"):
        config.load(bad)


def test_parse_quantity_bounds() -> None:
    assert config.parse_quantity("35 %", "x", config.LOSS) == pytest.approx(0.35, rel=1e-12)
    assert config.parse_quantity(2, "x", config.LOSS) == 2.0  # the upper bound is included
    assert config.parse_quantity(1e3, "x", config.MASS) == 1000.0  # a plain number: SI
    assert config.parse_quantity("0.35", "x", config.LOSS) == 0.35  # dimensionless: no unit
    with pytest.raises(UserError, match=r"is too large"):
        config.parse_quantity(10**400, "x", config.MASS)
    assert math.isclose(config.parse_quantity("5.617 MN/m", "x", config.STIFFNESS), 5.617e6)


# --------------------------------------------------------------------------------------------
# Fuzzing: whatever the input, the loader raises UserError or returns a Study

#: Examples per fuzz test; raise it for a long run: TRACKDECAY_FUZZ_EXAMPLES=5000 pytest ...
FUZZ_EXAMPLES = int(os.environ.get("TRACKDECAY_FUZZ_EXAMPLES", "120"))
KEYS = [
    "track", "study", "rail", "pad", "sleeper", "ballast", "bay", "damper", "preset", "stiffness",
    "loss_factor", "mass", "stages", "positions", "name", "label", "outputs", "frequency", "min",
    "max", "step", "tdr", "waves", "frequencies", "half_length", "bays_per_period", "area",
    "shear_coefficient", "points_per_band", "extent_bays", "method",
]  # fmt: skip
VALUES = [
    "soft", "stiff", "tamped", "settled", "short", "long", "reference", "none", "49kg",
    "60 MN/m", "544 mm", "1.825 kg", "10 Hz", "2500 Hz", "0.35", "m^2", "kg**2", "1 m ** 99",
    "nan", "-1", "midspan", "receptance", "tdr", "1e308 m", "", " ", "🚂",
]  # fmt: skip
leaf = (
    st.sampled_from(VALUES)
    | st.text(max_size=12)
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.booleans()
)
values = st.recursive(
    leaf,
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=6), inner, max_size=4)
    ),
    max_leaves=25,
)


@settings(max_examples=FUZZ_EXAMPLES, deadline=None)
@given(st.dictionaries(st.sampled_from(["track", "study"]), values, max_size=2))
def test_fuzz_parse_raises_only_user_error(data: dict[str, object]) -> None:
    try:
        study = config.parse(data)
    except UserError as exc:
        message = str(exc)
    else:
        assert study.scenarios
        return
    assert message
    assert "\n" not in message


@settings(max_examples=FUZZ_EXAMPLES, deadline=None)
@given(st.text(max_size=200))
def test_fuzz_loads_raises_only_user_error(text: str) -> None:
    with contextlib.suppress(UserError):
        config.loads(text)


@settings(max_examples=FUZZ_EXAMPLES // 2, deadline=None)
@given(
    st.lists(
        st.tuples(st.sampled_from(KEYS), st.sampled_from(VALUES) | st.floats() | st.integers()),
        max_size=6,
    ),
    st.sampled_from(["[track]", "[track.pad]", "[track.damper]", "[study]", "[study.frequency]"]),
)
def test_fuzz_toml_tables(pairs: list[tuple[str, object]], header: str) -> None:
    """TOML built from plausible keys and values: a Study or a UserError, nothing else."""
    body = "".join(f"{k} = {tomli_w.dumps({'v': v})[4:]}" for k, v in dict(pairs).items())
    with contextlib.suppress(UserError):
        config.loads(f"{header}\n{body}")


# --------------------------------------------------------------------------------------------
# Review fixes: unitless strings, plausible ranges, loss factors, grid repeats, partial tables

#: A string without a unit is ambiguous for a dimensional quantity (mm or m? MN/m or N/m?).
UNITLESS = [
    ('[track]\nbay = "600"', "track.bay = '600' has no unit"),
    ('[track]\npad = { preset = "soft", stiffness = "60e6" }', "track.pad.stiffness = '60e6'"),
    ('[track]\nsleeper = { mass = "131" }', "track.sleeper.mass = '131' has no unit"),
    ('[study]\nfrequency = { min = "10" }', "study.frequency.min = '10' has no unit"),
    ('[study]\npositions = ["0.136"]', "study.positions[0] = '0.136' has no unit"),
]


@pytest.mark.parametrize(("text", "message"), UNITLESS)
def test_strings_without_a_unit_are_rejected(text: str, message: str) -> None:
    """Review: "600" was taken as 600 m; a quoted number needs a unit, a plain one is SI."""
    with pytest.raises(UserError) as exc:
        config.loads(text, "s.toml")
    assert message in str(exc.value)
    assert "needs a unit" in str(exc.value)


def test_plain_numbers_stay_si_and_loss_factors_take_strings() -> None:
    """Plain TOML numbers are SI (exact); dimensionless strings "0.2" and "20 %" are fine."""
    track = config.loads(
        '[track]\nbay = 0.6\npad = { stiffness = 8e7, loss_factor = "0.2" }\n'
        'ballast = { preset = "tamped", loss_factor = "50 %" }\n'
    ).single_track()
    assert track.sleeper_bay == 0.6
    assert track.support.pad.stiffness == 8e7
    assert track.support.pad.loss_factor == pytest.approx(0.2, rel=1e-12)
    assert track.support.ballast.loss_factor == pytest.approx(0.5, rel=1e-12)


RANGES = [
    (
        '[track]\nbay = "600 m"',
        "track.bay = '600 m' is out of range; accepted: a length in [0.1, 2] m",
    ),
    (
        '[track]\nbay = "5 cm"',
        "track.bay = '5 cm' is out of range; accepted: a length in [0.1, 2] m",
    ),
    ("[track]\nbay = 2.5", "track.bay = 2.5 is out of range"),
    (
        '[track]\ndamper = { preset = "reference", positions = ["5 mm"] }',
        "track.damper.positions[0] = '5 mm' is out of range; accepted: a length from a support "
        "in [0.01, 0.534] m, at least 10 mm from every support",
    ),
    (
        '[track]\ndamper = { preset = "reference", positions = ["539 mm"] }',
        "track.damper.positions[0] = '539 mm' is out of range",
    ),
    (
        '[track]\nbays_per_period = 2\ndamper = { preset = "reference", positions = ["550 mm"] }',
        "track.damper.positions[0] = '550 mm' is out of range; accepted: a length from a "
        "support in [0.01, 1.078] m",
    ),
]


@pytest.mark.parametrize(("text", "message"), RANGES)
def test_implausible_bays_and_damper_positions_are_rejected(text: str, message: str) -> None:
    """Review: a 600 m bay was accepted. Bays in [0.1, 2] m; dampers >= 10 mm off a support."""
    with pytest.raises(UserError) as exc:
        config.loads(text, "s.toml")
    assert message in str(exc.value)


def test_range_limits_themselves_are_accepted() -> None:
    """The bounds are included: a 0.1 m and a 2 m bay, a damper 10 mm from a support."""
    assert config.loads('[track]\nbay = "100 mm"').single_track().sleeper_bay == 0.1
    assert config.loads('[track]\nbay = "2 m"').single_track().sleeper_bay == 2.0
    track = config.loads(
        '[track]\ndamper = { preset = "reference", positions = ["10 mm", "534 mm"] }'
    ).single_track()
    assert track.damper_positions == pytest.approx((0.010, 0.534), abs=1e-12)


MISSING_LOSS = [
    ('[track]\npad = { stiffness = "80 MN/m" }', "track.pad.loss_factor is missing"),
    ('[track]\nballast = { stiffness = "80 MN/m" }', "track.ballast.loss_factor is missing"),
    (
        '[track]\ndamper = { stages = [{ mass = "1 kg", stiffness = "5 MN/m" }] }',
        "track.damper.stages[0].loss_factor is missing",
    ),
    (
        '[track]\nrail = { youngs_modulus = "210 GPa", shear_modulus = "81 GPa", density = 7850, '
        "area = 6.292e-3, second_moment = 1.816e-5, shear_coefficient = 0.4 }",
        "track.rail.loss_factor is missing",
    ),
]


@pytest.mark.parametrize(("text", "message"), MISSING_LOSS)
def test_a_table_without_preset_needs_a_loss_factor(text: str, message: str) -> None:
    """Review: a pad table without preset and loss_factor silently got loss factor 0."""
    with pytest.raises(UserError) as exc:
        config.loads(text, "s.toml")
    assert message in str(exc.value)
    assert "give a loss factor, e.g. 0.35, or a preset" in str(exc.value)


def test_a_loss_factor_left_out_comes_from_the_named_preset() -> None:
    """Source: the presets (pad 0.35, ballast 0.6, rail 0.01, damper stages): exact."""
    track = config.loads(
        '[track]\npad = { preset = "stiff", stiffness = "200 MN/m" }\n'
        'ballast = { preset = "settled", stiffness = "90 MN/m" }\n'
        'rail = { preset = "49kg", density = "7800 kg/m^3" }\n'
        'damper = { preset = "reference", stages = [{ mass = "3 kg" }, { mass = "4 kg" }] }\n'
    ).single_track()
    assert track.support.pad.loss_factor == 0.35
    assert track.support.ballast.loss_factor == 0.6
    assert track.rail.loss_factor == 0.01
    assert track.damper is not None
    assert [s.loss_factor for s in track.damper.stages] == [
        s.loss_factor for s in RAIL_DAMPER.stages
    ]


def test_damper_values_differing_only_in_positions_are_distinct() -> None:
    """Review: two damper entries alike but for their positions were "repeats a value"."""
    study = config.loads(
        "[track]\nbays_per_period = 2\n"
        'damper = ["reference", { preset = "reference", positions = ["300 mm"] }]\n'
    )
    labels = study.coordinates()["damper"]
    assert labels == ["reference", "reference (positions=0.3 m)"]
    first, second = (s.track for s in study.scenarios)
    assert first.damper_positions != second.damper_positions
    assert second.damper_positions == pytest.approx((0.3,), abs=1e-12)
    assert first.name != second.name  # distinct names for the report's tables
    again = config.loads(config.dumps(study))  # the derived labels survive the round trip
    _equal_studies(study, again)


def test_given_labels_are_kept_and_true_repeats_are_found_on_resolved_values() -> None:
    """A label given is kept; entries resolving to the same track are repeats however written."""
    study = config.loads(
        '[track]\ndamper = ["reference", { preset = "reference", positions = ["100 mm"], '
        'label = "near" }]\n'
    )
    assert study.coordinates()["damper"] == ["reference", "near"]
    for text in (
        '[track]\ndamper = ["reference", { preset = "reference" }]',
        '[track]\ndamper = ["reference", { preset = "reference", positions = "midspan" }]',
        '[track]\npad = ["soft", { stiffness = "60 MN/m", loss_factor = 0.35, label = "x" }]',
        '[track]\nbay = ["short", "544 mm"]',
        '[track]\ndamper = ["none", false]',
    ):
        with pytest.raises(UserError, match="repeats a value"):
            config.loads(text)


def test_init_file_documents_a_damper_every_second_bay() -> None:
    """The commented bays_per_period example of `trackdecay init` is valid when uncommented."""
    text = config.example_config()
    lines = [line for line in text.splitlines() if "bays_per_period = 2" in line]
    assert lines, "the example shows bays_per_period = 2"
    start = text.splitlines().index(lines[0])
    example = [
        line.lstrip("# ").strip()
        for line in text.splitlines()[start : start + 2]
        if line.lstrip("# ").startswith(("bays_per_period", "damper"))
    ]
    assert len(example) == 2, example
    track = config.loads("[track]\n" + "\n".join(example)).single_track()
    assert track.bays_per_period == 2
    assert track.damper_positions is not None
    assert len(track.damper_positions) == 1
    assert 0 < track.damper_positions[0] < track.sleeper_bay  # one damper per two bays


@pytest.mark.parametrize("unit", ["6283 rad/s", "10 rpm", "1 cycle/s", "360 deg/s"])
def test_angular_frequencies_are_rejected(unit: str) -> None:
    """Review: pint takes rad as dimensionless, "6283 rad/s" became 6283 Hz (2 pi too high)."""
    with pytest.raises(UserError) as exc:
        config.loads(f'[study]\nfrequency = {{ min = "{unit}" }}', "s.toml")
    assert "study.frequency.min" in str(exc.value)
    assert "give a frequency in Hz, not an angular frequency" in str(exc.value)
    with pytest.raises(UserError, match="not an angular frequency"):
        config.loads(f'[study]\nwaves = {{ free_frequency = "{unit}" }}')


def test_partial_study_tables_merge_with_the_defaults() -> None:
    """Review: [study.frequency] with only step failed with "min is missing" (1e-12 Hz)."""
    only_step = config.loads('[study.frequency]\nstep = "2 Hz"\n').settings.frequency
    assert only_step == (10.0, 2500.0, 2.0)
    no_step = config.loads('[study]\nfrequency = { min = "20 Hz", max = "1 kHz" }')
    assert no_step.settings.frequency == (20.0, 1000.0, 1.0)
    study = config.loads('[study.tdr]\nmax = "1000 Hz"\n[study.waves]\nhalf_length = "2 m"\n')
    assert (study.settings.band_min, study.settings.band_max) == (100.0, 1000.0)
    assert study.settings.wave_half_length == 2.0
    assert study.settings.points_per_band == config.study_defaults()["tdr"]["points_per_band"]


@pytest.mark.parametrize("value", ['"midspam"', '"5 kg"', "{ x = 1 }", "true", '"between"'])
def test_position_errors_say_distances_are_accepted(value: str) -> None:
    """Review: position messages listed only the two names, though "136 mm" is accepted."""
    with pytest.raises(UserError) as exc:
        config.loads(f"[study]\npositions = [{value}]", "s.toml")
    message = str(exc.value)
    assert "study.positions[0]" in message
    assert "'midspan'" in message
    assert "'above_sleeper'" in message
    assert "distance from a support" in message


# --------------------------------------------------------------------------------------------
# One check of a band range and of unknown keys for the study, design and fit tables


def _refusal(parse: Callable[[], object]) -> str:
    with pytest.raises(UserError) as exc:
        parse()
    return str(exc.value).removeprefix("s.toml: ")


def _study_band(value: object) -> float:
    return config.parse(
        {"study": {"tdr": {"min": value, "max": 20000}}}, "s.toml"
    ).settings.band_min


def _design_band(value: object) -> float:
    return float(parse_design({"bands": {"min": value, "max": 5000}}).bands.nominal[0])


@pytest.mark.parametrize(
    ("value", "nominal"),
    [(1000, 1000), ("1 kHz", 1000), ("1000 Hz", 1000), (1000 * (1 + 1e-10), 1000), (50, 50)],
)
def test_a_nominal_centre_is_read_alike_by_study_and_design(value: object, nominal: float) -> None:
    """Within 1e-9 of a nominal centre, in any unit, both take that centre exactly."""
    assert _study_band(value) == _design_band(value) == nominal


@pytest.mark.parametrize("value", ["110 Hz", 1000 * (1 + 1e-8), "1.1 kHz", 99])
def test_a_band_that_is_no_nominal_centre_gets_one_message(value: object) -> None:
    """The study's and the design's messages differ only in the key and the centres they
    accept (the design's 50-5000 Hz)."""
    problem = f" = {value!r} is not a nominal one-third-octave band centre; accepted: "
    study = _refusal(lambda: _study_band(value))
    design = _refusal(lambda: _design_band(value))
    assert study == f"study.tdr.min{problem}{', '.join(f'{n:g}' for n in NOMINAL)} Hz"
    assert design.startswith(f"design.bands.min{problem}50, 63, ")
    assert design.endswith(", 4000, 5000 Hz")


@pytest.mark.parametrize("value", ["40 Hz", "6.3 kHz", 20000])
def test_a_nominal_centre_beyond_the_design_bands_is_out_of_range(value: object) -> None:
    assert _study_band(value) in NOMINAL
    design = _refusal(lambda: _design_band(value))
    assert design.startswith(f"design.bands.min = {value!r} is out of range; accepted: the ")
    assert "centres 50, 63," in design


@pytest.mark.parametrize("key", ["colour", "my key", "x.y"])
def test_unknown_keys_are_named_alike_in_study_design_and_fit(key: str) -> None:
    """One check of keys: plain keys as written, others quoted; the accepted keys listed."""
    named = key if key == "colour" else repr(key)
    for where, parse in (
        ("study", lambda: config.parse({"study": {key: 1}}, "s.toml")),
        ("design", lambda: parse_design({key: 1})),
        ("fit", lambda: parse_fit_table({key: 1}, "s.toml")),
        ("fit.settings", lambda: parse_fit_table({"settings": {key: 1}}, "s.toml")),
    ):
        assert _refusal(parse).startswith(f"unknown key {where}.{named}; accepted: "), where


def test_design_choices_and_integers_are_read_as_in_the_study_table() -> None:
    """A near miss of a choice gets a "did you mean"; a whole float is an integer."""
    with pytest.raises(UserError, match=r"design\.layout = 'chian' is not accepted; did you mean"):
        parse_design({"layout": "chian"})
    with pytest.raises(UserError, match=r"design\.aggregate = 3 must be one of 'mean', 'worst'"):
        parse_design({"aggregate": 3})
    assert parse_design({"stages": 2.0}).stages == 2
    with pytest.raises(UserError, match=r"design\.stages = 2\.5 must be an integer in \[1, 3\]"):
        parse_design({"stages": 2.5})
    with pytest.raises(UserError, match=r"design\.search = 5 must be a table, e.g. \{ popul"):
        parse_design({"search": 5})
