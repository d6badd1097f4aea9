"""Real components in study files (issue 12, second step; issue 10 item 5).

Every component kind by name or by table, file paths relative to the study file, round trips
(component -> study file -> the same object), one-line errors naming the field, grids over
pad models, the support-stiffness output and figure, the parameters table, the light-damping
main frequencies of frequency-dependent pads, and ``trackdecay init --example 60e1``.
"""

from __future__ import annotations

import dataclasses
import warnings
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest
import tomli_w

import trackdecay as td
from trackdecay import config, features, runner, units
from trackdecay.cli import main
from trackdecay.components import library
from trackdecay.config import components
from trackdecay.errors import UserError
from trackdecay.presets import HALF_SLEEPER, SOFT_PAD, TAMPED_BALLAST
from trackdecay.report import page
from trackdecay.response import receptance

SHIPPED_TABLE = files("trackdecay").joinpath("data", "example_pad_table.csv")
ZENER = td.FractionalZener(90e6, 3.0, 1e-4, 0.5)
ZENER_TOML = (
    '{ model = "zener", static_stiffness = "90 MN/m", stiffness_ratio = 3, '
    'relaxation_time = "100 us", order = 0.5 }'
)


def _bare(track: td.Track) -> td.Track:
    return dataclasses.replace(track, name="")


def _table() -> td.StiffnessTable:
    return td.StiffnessTable.from_csv(str(SHIPPED_TABLE), name="pad.csv")


def _receptance_sleeper() -> td.SleeperReceptance:
    """A free B70 beam's rail-seat receptance, tabulated 5-5000 Hz."""
    f = np.geomspace(5.0, 5000.0, 40)
    free = td.sleeper("B70-beam").seat_stiffness(2 * np.pi * f, np.zeros(f.size))
    return td.SleeperReceptance(tuple(f), tuple(1.0 / free), name="seat.csv")


def _stepped() -> td.BeamSleeper:
    pieces = (
        td.SleeperSegment(0.5, 38e9, 0.9e-4, 0.040, 2500.0),
        td.SleeperSegment(0.8, 38e9, 1.4e-4, 0.050, 2500.0, shear_modulus=14e9),
    )
    return td.BeamSleeper(pieces, 0.75, theory="euler_bernoulli", foundation="rail_seat")


PADS = {
    "hysteretic": td.RailPad(150e6, 0.25),
    "viscous": td.Viscous(150e6, 3e4, name="dashpot pad"),
    "zener": ZENER,
    "zener-cold": td.FractionalZener(90e6, 3.0, 1e-4, 0.5, -10.0, 20.0, name="cold"),
    "zener-storage": ZENER.light_damping(),
    "table": _table(),
    "cnossos-hard": td.pad_class("hard").typical(),
}
SLEEPERS = {
    "rigid": HALF_SLEEPER,
    **{name: td.sleeper(name) for name in td.SLEEPERS},
    "stepped": _stepped(),
    "receptance": _receptance_sleeper(),
}
BALLASTS = {
    "hysteretic": TAMPED_BALLAST,
    "zener": td.FractionalZener(100e6, 1.5, 1e-3, 0.7),
    "table": td.StiffnessTable((5.0, 100.0, 5000.0), (1e8, 1.1e8, 1.5e8), (0.8, 0.9, 1.0)),
}
RAILS = {
    **{name: td.rail(name) for name in td.RAILS},
    "rho S": dataclasses.replace(td.rail("60E1"), mass_per_length=None),
}


def _track(pad: object, sleeper: object, ballast: object, rail: td.Rail | None = None) -> td.Track:
    return td.Track(rail or td.rail("60E1"), td.Support(pad, sleeper, ballast), 0.6)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    "track",
    [
        *(_track(p, HALF_SLEEPER, TAMPED_BALLAST) for p in PADS.values()),
        *(_track(SOFT_PAD, s, TAMPED_BALLAST) for s in SLEEPERS.values()),
        *(_track(SOFT_PAD, HALF_SLEEPER, b) for b in BALLASTS.values()),
        *(_track(SOFT_PAD, HALF_SLEEPER, TAMPED_BALLAST, r) for r in RAILS.values()),
    ],
    ids=[
        *(f"pad-{n}" for n in PADS),
        *(f"sleeper-{n}" for n in SLEEPERS),
        *(f"ballast-{n}" for n in BALLASTS),
        *(f"rail-{n}" for n in RAILS),
    ],
)
def test_every_component_round_trips_through_a_study_file(track: td.Track) -> None:
    """component -> study file (TOML) -> the same object, exactly (tables inline)."""
    text = tomli_w.dumps({"track": config.track_to_config(track)})
    again = config.loads(text).single_track()
    assert _bare(again) == _bare(track)
    assert again.support.dynamic_stiffness(2 * np.pi * np.array([50.0, 700.0])) == pytest.approx(
        track.support.dynamic_stiffness(2 * np.pi * np.array([50.0, 700.0])), rel=0, abs=0
    )


def test_components_by_name() -> None:
    """Names give the library's objects exactly: rails (and aliases), CNOSSOS classes,
    sleepers of every kind."""
    track = config.loads(
        '[track]\nrail = "UIC60"\npad = "cnossos-medium"\nsleeper = "B70-beam"\n'
    ).single_track()
    assert track.rail == td.rail("60E1")
    assert track.support.pad == td.pad_class("medium").typical()
    assert track.support.pad.loss_factor == library.PAD_CLASS_LOSS_FACTOR
    assert track.support.sleeper == td.sleeper("B70-beam")
    for name in td.SLEEPERS:
        sleeper = config.loads(f'[track]\nsleeper = "{name}"').single_track().support.sleeper
        assert sleeper == td.sleeper(name)
    for name in ("49E1", "54E1", "60E1", "60E2", "S49", "49kg"):
        config.loads(f'[track]\nrail = "{name}"').single_track()


def test_presets_with_overrides_and_models_with_units() -> None:
    """A preset partly overridden keeps the rest; every law takes quantities with units."""
    text = f"""
    [track]
    rail = {{ preset = "60E1", loss_factor = 0.01, mass_per_length = "60.34 kg/m" }}
    pad = {ZENER_TOML}
    sleeper = {{ preset = "B70-beam", youngs_modulus = "45 GPa", loss_factor = 0.02 }}
    ballast = {{ model = "viscous", stiffness = "80 kN/mm", damping = "60 kN*s/m" }}
    """
    track = config.loads(text).single_track()
    assert track.rail == dataclasses.replace(
        td.rail("60E1"), loss_factor=0.01, mass_per_length=60.34
    )
    assert track.support.pad == ZENER
    sleeper = track.support.sleeper
    preset = td.sleeper("B70-beam")
    assert isinstance(sleeper, td.BeamSleeper)
    assert sleeper.loss_factor == 0.02
    (piece,) = sleeper.segments
    assert piece.youngs_modulus == 45e9
    # the preset's concrete shear modulus E / 2.4 follows the new E
    assert piece.shear_modulus == pytest.approx(45e9 / 2.4, rel=1e-15)
    assert (piece.area, piece.second_moment, piece.length) == (
        preset.segments[0].area,
        preset.segments[0].second_moment,
        preset.segments[0].length,
    )
    assert track.support.ballast == td.Viscous(80e6, 60e3)
    warm = config.loads(
        "[track]\npad = "
        + ZENER_TOML[:-2]
        + ', temperature = "0 degC", reference_temperature = "293.15 K" }'
    ).single_track()
    assert warm.support.pad.temperature == 0.0
    assert warm.support.pad.reference_temperature == pytest.approx(20.0, abs=1e-12)


def test_a_uniform_beam_sleeper_by_its_section() -> None:
    """``model = "beam"`` with one section (``length`` the whole sleeper's) is the uniform
    beam of the same numbers."""
    track = config.loads(
        '[track]\nsleeper = { model = "beam", length = "2.6 m", area = "460 cm^2", '
        'second_moment = "13200 cm^4", youngs_modulus = "38 GPa", density = "2500 kg/m^3", '
        'rail_seat = "750 mm", theory = "euler_bernoulli" }'
    ).single_track()
    want = td.BeamSleeper.uniform(2.6, 0.046, 1.32e-4, 38e9, 2500.0, 0.75, theory="euler_bernoulli")
    got = track.support.sleeper
    assert isinstance(got, td.BeamSleeper)
    assert got.theory == want.theory
    assert got.segments[0].length == pytest.approx(want.segments[0].length, rel=1e-15)
    assert got.segments[0].area == pytest.approx(want.segments[0].area, rel=1e-12)
    assert got.segments[0].second_moment == pytest.approx(want.segments[0].second_moment, rel=1e-12)


def test_table_files_are_relative_to_the_study_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``pad = { table = "pad.csv" }`` and ``sleeper = { receptance = "seat.csv" }`` are read
    beside the study file, whatever the working directory; the resolved study holds the
    numbers inline (a run folder needs no table files)."""
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "pad.csv").write_text(SHIPPED_TABLE.read_text("utf-8"), "utf-8")
    seat = _receptance_sleeper()
    rows = "".join(
        f"{f!r},{r.real!r},{r.imag!r}\n"
        for f, r in zip(seat.frequency, seat.receptance, strict=True)
    )
    (folder / "seat.csv").write_text("frequency_hz,real,imag\n" + rows, "utf-8")
    study_file = folder / "s.toml"
    study_file.write_text(
        '[track]\npad = { table = "pad.csv", extrapolate = true }\n'
        'sleeper = { receptance = "seat.csv" }\n'
        'ballast = { model = "table", frequency = ["5 Hz", "5 kHz"], '
        'storage_stiffness = ["100 MN/m", "150 MN/m"], loss_factor = 0.9 }\n',
        "utf-8",
    )
    monkeypatch.chdir(tmp_path)
    study = config.load(study_file)
    track = study.single_track()
    assert track.support.pad == dataclasses.replace(_table(), extrapolate=True)
    assert track.support.sleeper == seat
    assert track.support.ballast == td.StiffnessTable((5.0, 5000.0), (1e8, 1.5e8), (0.9, 0.9))
    (folder / "pad.csv").unlink()  # the dumped study no longer needs it
    again = config.loads(config.dumps(study))
    assert _bare(again.single_track()) == _bare(track)


def test_label_is_accepted_outside_a_grid() -> None:
    """Issue 10 item 5: a single pad table may carry a label; it names the track and the
    Dataset coordinate, and survives the round trip."""
    study = config.loads(
        '[track]\npad = { stiffness = "150 MN/m", loss_factor = 0.25, label = "medium" }\n'
        'ballast = { preset = "tamped", label = "as built" }\n'
    )
    track = study.single_track()
    assert track.support.pad == td.RailPad(150e6, 0.25)
    assert track.name == "pad medium, ballast as built, bay 0.544 m"
    dims, coords = study.dataset_dims()
    assert dict(zip(dims, coords[0], strict=True))["pad"] == "medium"
    assert dict(zip(dims, coords[0], strict=True))["ballast"] == "as built"
    assert config.loads(config.dumps(study)).single_track() == track


def test_grid_over_pad_models_has_readable_labels() -> None:
    """A list of pads of different models is one grid axis; each coordinate says what it is;
    the study file round trip keeps labels and tracks."""
    study = config.loads(
        f'[track]\npad = ["soft", "cnossos-hard", {ZENER_TOML}, '
        f'{{ table = "{SHIPPED_TABLE}" }}, '
        '{ model = "viscous", stiffness = "150 MN/m", damping = "30 kN*s/m" }, '
        '{ model = "zener", static_stiffness = "60 MN/m", stiffness_ratio = 2, '
        'relaxation_time = "1 ms", order = 1, label = "slow" }]\n'
    )
    assert study.coordinates() == {
        "pad": ["soft", "cnossos-hard", "zener", "example_pad_table", "viscous", "slow"]
    }
    pads = [s.track.support.pad for s in study.scenarios]
    assert pads[2] == ZENER
    assert isinstance(pads[3], td.StiffnessTable)
    assert pads[4] == td.Viscous(150e6, 3e4)
    again = config.loads(config.dumps(study))
    assert again.coordinates() == study.coordinates()
    assert [s.track for s in again.scenarios] == [s.track for s in study.scenarios]
    # two of one model without labels: told apart by what they set
    two = config.loads(
        "[track]\npad = ["
        + ZENER_TOML
        + ", "
        + ZENER_TOML.replace('"90 MN/m"', '"120 MN/m"')
        + "]\n"
    )
    assert two.coordinates()["pad"] == [
        "zener (static_stiffness=9e+07, stiffness_ratio=3, relaxation_time=0.0001, order=0.5)",
        "zener (static_stiffness=1.2e+08, stiffness_ratio=3, relaxation_time=0.0001, order=0.5)",
    ]


def test_grid_axes_inside_component_tables() -> None:
    """A list inside a model's table is an axis (``pad.static_stiffness``), a table's
    columns are values; a list of columns is an axis of tables."""
    study = config.loads(
        "[track]\npad = "
        + ZENER_TOML.replace('"90 MN/m"', '["60 MN/m", "90 MN/m"]')
        + '\nballast = { model = "table", frequency = [5, 5000], '
        "storage_stiffness = [[1e8, 1.2e8], [2e8, 2.4e8]], loss_factor = [0.5, 0.6] }\n"
    )
    assert [a.name for a in study.axes] == ["pad.static_stiffness", "ballast.storage_stiffness"]
    assert study.coordinates()["pad.static_stiffness"] == [60e6, 90e6]
    ballasts = {s.track.support.ballast for s in study.scenarios}
    assert {b.storage_stiffness for b in ballasts} == {(1e8, 1.2e8), (2e8, 2.4e8)}
    again = config.loads(config.dumps(study))
    assert [s.track for s in again.scenarios] == [s.track for s in study.scenarios]


COMPONENT_ERRORS = [
    (
        '[track]\npad = { model = "zenr" }',
        "track.pad.model = 'zenr' is not accepted; did you mean 'zener'?",
    ),
    ('[track]\npad = "cnossos-meduim"', "did you mean 'cnossos-medium'?"),
    ('[track]\nrail = "60E3"', "track.rail = '60E3' is not accepted; did you mean '60E"),
    ('[track]\nsleeper = "B91"', "track.sleeper = 'B91' is not accepted"),
    (
        "[track]\npad = " + ZENER_TOML.replace(", order = 0.5", ""),
        "track.pad.order is missing; give a fractional order, e.g. 0.5",
    ),
    (
        "[track]\npad = " + ZENER_TOML.replace("order = 0.5", "order = 1.5"),
        "track.pad.order = 1.5 is out of range; accepted: a fractional order in (0, 1]",
    ),
    (
        "[track]\npad = " + ZENER_TOML.replace("stiffness_ratio = 3", "stiffness_ratio = 0.5"),
        "track.pad.stiffness_ratio = 0.5 is out of range",
    ),
    (
        "[track]\npad = " + ZENER_TOML.replace('"100 us"', '"100 Hz"'),
        "track.pad.relaxation_time = '100 Hz' has dimension",
    ),
    (
        "[track]\npad = " + ZENER_TOML[:-2] + ', temperature = "0 degC" }',
        "track.pad: FractionalZener.temperature and .reference_temperature must be given together",
    ),
    (
        "[track]\npad = " + ZENER_TOML.replace("static_stiffness", "stiffness"),
        "unknown key track.pad.stiffness; did you mean",
    ),
    (
        '[track]\nballast = { model = "viscous", stiffness = "80 MN/m", damping = "60 kN/m" }',
        "track.ballast.damping = '60 kN/m' has dimension",
    ),
    (
        '[track]\nballast = { model = "viscous", stiffness = "80 MN/m" }',
        "track.ballast.damping is missing",
    ),
    ('[track]\npad = { table = "nowhere.csv" }', "track.pad.table: cannot read table"),
    (
        '[track]\npad = { table = "x.csv", frequency = [10, 20] }',
        "track.pad gives both table (a file) and frequency (inline columns)",
    ),
    (
        '[track]\npad = { model = "table", frequency = [10, 20] }',
        "track.pad.storage_stiffness is missing",
    ),
    (
        '[track]\npad = { model = "table", frequency = [20, 10], storage_stiffness = [1e8, 1e8] }',
        "track.pad: StiffnessTable.frequency: frequencies must be strictly ascending",
    ),
    (
        '[track]\npad = { preset = "soft", model = "zener" }',
        "track.pad.model = 'zener' differs from the preset's ('hysteretic')",
    ),
    (
        '[track]\npad = { preset = "soft", extrapolate = true }',
        "unknown key track.pad.extrapolate",
    ),
    (
        '[track]\nsleeper = { model = "beam", length = "2.6 m", area = "460 cm^2", '
        'second_moment = "13200 cm^4", youngs_modulus = "38 GPa", density = "2500 kg/m^3" }',
        "track.sleeper.rail_seat is missing",
    ),
    (
        '[track]\nsleeper = { preset = "B70-beam", rail_seat = "1.5 m" }',
        "track.sleeper: BeamSleeper.rail_seat = 1.5 m must lie inside the half sleeper",
    ),
    (
        '[track]\nsleeper = { preset = "B70-beam", theory = "bernoulli" }',
        "track.sleeper.theory = 'bernoulli' is not accepted",
    ),
    (
        '[track]\nsleeper = { receptance = "x.csv", real = [1] }',
        "track.sleeper gives both receptance (a file) and real (inline columns)",
    ),
    (
        '[track]\nsleeper = { model = "rigid", rail_seat = 1 }',
        "unknown key track.sleeper.rail_seat",
    ),
    (
        '[track]\nrail = { preset = "60E1", mass_per_length = "60 kg" }',
        "track.rail.mass_per_length = '60 kg' has dimension",
    ),
    (
        '[track]\npad = { model = "table", frequency = [50, 3150], '
        "storage_stiffness = [1e8, 2e8] }",
        "track.pad: the table covers 50-3150 Hz but the study evaluates 10-2500 Hz "
        "(study.frequency); extend the table, narrow the study, or set extrapolate = true",
    ),
    (
        '[track]\nsleeper = { preset = "B70-beam", youngs_modulus = ["30 GPa"], segments = [] }',
        "track.sleeper gives both segments and youngs_modulus",
    ),
]


@pytest.mark.parametrize(("text", "message"), COMPONENT_ERRORS)
def test_component_errors_are_one_line_naming_the_field(text: str, message: str) -> None:
    with pytest.raises(UserError) as exc:
        config.loads(text, "s.toml")
    assert str(exc.value).startswith("s.toml: ")
    assert message in str(exc.value)
    assert "\n" not in str(exc.value)


def test_a_unit_slip_warns_naming_the_study_file_field() -> None:
    """A Zener pad of 90 N/m (meant MN/m) is built, with a PlausibilityWarning that names
    the field's path in the study file."""
    text = "[track]\npad = " + ZENER_TOML.replace('"90 MN/m"', "90")
    with pytest.warns(
        units.PlausibilityWarning, match=r"track\.pad: FractionalZener\.static_stiffness = 90 N/m"
    ) as record:
        track = config.loads(text).single_track()
    assert len(record) == 1
    assert track.support.pad.static_stiffness == 90.0


def test_table_coverage_follows_what_the_study_evaluates() -> None:
    """A table 100-3150 Hz covers a sweep from 100 Hz, not the 100 Hz band (from 89 Hz)."""
    text = (
        '[track]\npad = { model = "table", frequency = [100, 3150], '
        "storage_stiffness = [1e8, 2e8] }\n"
        '[study]\noutputs = ["receptance"]\n'
        'frequency = { min = "100 Hz", max = "3 kHz", step = "10 Hz" }\n'
    )
    config.loads(text)
    with pytest.raises(UserError, match=r"study\.tdr band edges"):
        config.loads(text.replace('["receptance"]', '["tdr"]'))


def test_one_quantity_parser_for_files_and_the_python_api() -> None:
    """config delegates to units: same numbers, same one-line messages."""
    for text, kind in (
        ("60 kN/mm", config.STIFFNESS),
        ("7.85 g/cm^3", config.DENSITY),
        ("20 %", config.LOSS),
    ):
        assert config.parse_quantity(text, "x", kind) == units.to_si(
            text, kind.unit, "x", kind.what
        )
    for text in ("60 blorbs", "1,5 MN/m", "9**9**9 N/m", "60", "60 kg", "6283 rad/s"):
        with pytest.raises(ValueError, match=r"^x ") as api:
            units.parse_text(text, "N/m", "x", "stiffness", '"60 MN/m"')
        with pytest.raises(UserError) as file:
            config.parse_quantity(text, "x", config.STIFFNESS)
        assert str(file.value) == str(api.value)


def test_pad_classes_typical_pads_lie_in_their_class() -> None:
    for name, c in library.PAD_CLASSES.items():
        low, high = library.PAD_CLASS_RANGES[name]
        assert c.typical_stiffness == pytest.approx(np.sqrt(low * high), rel=1e-15)
        assert td.classify_pad(c.typical_stiffness) == name
        assert components.PAD_PRESETS[f"cnossos-{name}"] == c.typical()


def test_support_stiffness_output_figure_and_parameters(tmp_path: Path) -> None:
    """The study's support_stiffness is each scenario's k_p, K_s and k_t exactly; the report
    draws it, writes its data and names every model in the parameters table."""
    study = config.loads(
        f'[track]\nrail = "60E1"\npad = ["soft", {ZENER_TOML}]\nsleeper = "B70-beam"\n'
        f'ballast = {{ table = "{SHIPPED_TABLE}" }}\n'
        '[study]\noutputs = ["receptance", "support_stiffness"]\npositions = ["midspan"]\n'
        'frequency = { min = "20 Hz", max = "2 kHz", step = "20 Hz" }\n'
    )
    result = runner.run_study(study, tmp_path / "run", progress=False)
    ds = result.dataset
    omega = 2 * np.pi * ds["frequency"].values
    for scenario in study.scenarios:
        support = scenario.track.support
        sel = dict(scenario.coords)
        got = ds["support_stiffness"].sel(pad=sel["pad"]).squeeze()
        assert got.sel(support_part="pad").values == pytest.approx(
            support.pad.dynamic_stiffness(omega), rel=0, abs=0
        )
        assert got.sel(support_part="sleeper_on_ballast").values == pytest.approx(
            support.seat_stiffness(omega), rel=0, abs=0
        )
        assert got.sel(support_part="support").values == pytest.approx(
            support.dynamic_stiffness(omega), rel=0, abs=0
        )
    report = tmp_path / "run" / "report"
    assert (report / "figures" / "support_stiffness.png").is_file()
    assert (tmp_path / "run" / "csv" / "support_stiffness.csv").is_file()
    frame = (report / "data" / "support_stiffness.csv").read_text("utf-8").splitlines()
    assert frame[0].split(",")[-5:] == [
        "real_n_per_m",
        "imag_n_per_m",
        "magnitude_n_per_m",
        "loss_factor",
        "phase_deg",
    ]
    html = (report / "index.html").read_text("utf-8")
    assert "fractional Zener" in html
    assert "Timoshenko beam on distributed ballast" in html
    assert "example_pad_table.csv" in html
    assert "rail mass per length m (translational)" in html
    assert "2 distinct supports" in html


def test_parameters_table_names_each_model() -> None:
    """track_quantities describes every model with its parameters and units."""
    for pad, row in (
        (ZENER, "pad static stiffness k₀"),
        (td.Viscous(150e6, 3e4), "pad damping c_p"),
        (_table(), "pad table frequencies"),
        (td.RailPad(150e6, 0.25), "pad stiffness k_p"),
    ):
        for sleeper, srow in (
            (HALF_SLEEPER, "half-sleeper mass M_t"),
            (_stepped(), "sleeper Young's modulus E (centre piece)"),
            (_receptance_sleeper(), "half-sleeper apparent mass at the first row"),
        ):
            from trackdecay.study.engine import track_record

            q = page.track_quantities(track_record(_track(pad, sleeper, TAMPED_BALLAST)))
            assert row in q
            assert srow in q
    q = page.track_quantities(
        track_record(_track(SOFT_PAD, HALF_SLEEPER, TAMPED_BALLAST, RAILS["rho S"]))
    )
    assert q["rail mass per length m = ρS"] == "60.21 kg/m"
    q = page.track_quantities(track_record(_track(SOFT_PAD, HALF_SLEEPER, TAMPED_BALLAST)))
    assert q["rail mass per length m (translational)"] == "60.21 kg/m"
    assert q["half-sleeper mass M_t"] == "131 kg"


def test_light_damping_resonances_of_a_zener_pad_match_its_hysteretic_equivalent() -> None:
    """The light-damping limit takes Re K(omega) frequency by frequency: each resonance of a
    track on a Zener pad is where the track on a constant pad of Re K(f_res) has it (< 0.5 %),
    and the stiffening moves it up from the static-stiffness track's."""
    frequency = np.arange(20.0, 2000.0, 1.0)
    pad = td.FractionalZener(120e6, 3.0, 2e-4, 0.6)

    def main_of(track: td.Track) -> features.MainFrequencies:
        light = track.light_damping()
        curves = [receptance(light, frequency, p).values for p in ("midspan", "above_sleeper")]
        return features.main_frequencies(frequency, *curves)

    rigid = td.Sleeper(140.0)
    zener = main_of(_track(pad, rigid, td.Ballast(100e6, 1.0)))
    static = main_of(_track(td.RailPad(120e6, 0.0), rigid, td.Ballast(100e6, 1.0)))
    for name in ("low_resonance", "high_resonance"):
        f_res = getattr(zener, name)
        k = float(pad.dynamic_stiffness(2 * np.pi * f_res).real)
        equivalent = main_of(_track(td.RailPad(k, 0.0), rigid, td.Ballast(100e6, 1.0)))
        assert getattr(equivalent, name) == pytest.approx(f_res, rel=5e-3), name
        assert f_res > getattr(static, name), name
    assert zener.pinned_pinned == pytest.approx(static.pinned_pinned, rel=0.02)


def _commented_examples(text: str, keys: tuple[str, ...]) -> list[str]:
    """The commented ``key = ...`` examples of a study file, continuation lines joined."""
    out: list[str] = []
    lines = [line.strip()[1:].strip() for line in text.splitlines() if line.strip().startswith("#")]
    i = 0
    while i < len(lines):
        line = lines[i].split(" # ", 1)[0] if lines[i].startswith(keys) else ""
        i += 1
        if not line or " = " not in line:
            continue
        while line.count("{") > line.count("}") or line.count("[") > line.count("]"):
            line += " " + lines[i].split(" # ", 1)[0]
            i += 1
        out.append(line)
    return out


def test_init_writes_the_60e1_example_and_its_table(tmp_path: Path) -> None:
    """``trackdecay init --example 60e1``: the study file and the illustrative table beside
    it; the file is a 60E1 track with that table as its pad; existing files are kept
    without --force; every commented single-line pad and sleeper example is valid."""
    target = tmp_path / "my.toml"
    assert main(["init", "--example", "60e1", str(target)]) == 0
    table = tmp_path / "example_pad_table.csv"
    assert table.read_text("utf-8") == SHIPPED_TABLE.read_text("utf-8")
    assert "NOT a measurement" in table.read_text("utf-8")
    text = target.read_text("utf-8")
    assert "ILLUSTRATIVE" in text
    study = config.load(target)
    track = study.single_track()
    assert track.rail == td.rail("60E1")
    assert track.support.pad == td.StiffnessTable.from_csv(table, name="example_pad_table.csv")
    assert (
        dict(zip(*study.dataset_dims()[:1], study.dataset_dims()[1][0], strict=True))["pad"]
        == "illustrative table"
    )
    assert "support_stiffness" in study.settings.outputs
    (tmp_path / "my.toml").unlink()
    assert main(["init", "--example", "60e1", str(target)]) == 2  # the table exists
    assert main(["init", "--example", "60e1", "--force", str(target)]) == 0
    examples = _commented_examples(text, ("pad", "sleeper"))
    assert len(examples) >= 6
    for example in examples:
        if "seat.csv" in example:
            continue  # needs the user's table
        config.loads("[track]\n" + example, base=tmp_path)
    # the default is still the reference study
    reference = tmp_path / "ref.toml"
    assert main(["init", str(reference)]) == 0
    assert reference.read_text("utf-8") == config.example_config("ref.toml")


def test_example_with_stdout_points_at_the_shipped_table(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["init", "--example", "60e1", "-"]) == 0
    text = capsys.readouterr().out
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        track = config.loads(text).single_track()
    assert isinstance(track.support.pad, td.StiffnessTable)


@pytest.mark.parametrize("sleeper", ["B70-beam", "timber-beam", "B70"])
def test_pinned_pinned_is_not_a_flexible_sleepers_mode(sleeper: str) -> None:
    """A flexible sleeper's bending modes are prominent mid-span peaks above the high
    resonance, and peaks above the sleeper too; the pinned-pinned peak is the one with its
    node at the supports, next to the simply supported span (model.md §9 check: 0.2 %).
    With a rigid sleeper nothing changes."""
    track = _track(
        td.FractionalZener(90e6, 3.0, 1e-4, 0.5), td.sleeper(sleeper), td.Ballast(100e6, 1.0)
    )
    frequency = np.arange(20.0, 2500.0, 1.0)
    light = track.light_damping()
    curves = [receptance(light, frequency, p).values for p in ("midspan", "above_sleeper")]
    span = features.simply_supported_frequency(track.rail.properties, track.sleeper_bay)
    found = features.main_frequencies(frequency, *curves, span_frequency=span)
    assert found.pinned_pinned == pytest.approx(span, rel=2e-3)
    if sleeper == "B70":  # the rule without the span's frequency finds it too
        assert features.main_frequencies(frequency, *curves).pinned_pinned == found.pinned_pinned


SOLVER_STUDY = f"""
[track]
rail = "60E1"
pad = {ZENER_TOML}
sleeper = "B70-beam"
bay = "600 mm"
damper = ["none", "reference"]
[track.ballast]
model = "table"
frequency = [5, 100, 1000, 5000]
storage_stiffness = ["100 MN/m", "110 MN/m", "130 MN/m", "150 MN/m"]
loss_factor = [0.8, 0.9, 1.0, 1.0]
[study]
method = "METHOD"
outputs = ["receptance", "tdr", "frequencies", "regimes", "propagation", "waves", "damper",
           "support_stiffness"]
frequency = {{ min = "20 Hz", max = "1300 Hz", step = "8 Hz" }}
tdr = {{ min = "200 Hz", max = "1000 Hz", points_per_band = 2, extent_bays = 4 }}
waves = {{ frequencies = ["600 Hz"], free_frequency = "1000 Hz", half_length = "1.2 m" }}
"""


def _run(folder: Path, method: str, report: bool) -> Path:
    """``trackdecay run`` of a Zener pad, a table ballast and a beam sleeper, with and
    without dampers, every output."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "s.toml").write_text(SOLVER_STUDY.replace("METHOD", method), "utf-8")
    args = ["run", str(folder / "s.toml"), "-o", str(folder / "run"), "--no-progress"]
    assert main(args if report else [*args, "--no-report"]) == 0
    return folder / "run"


EVERY_OUTPUT = (
    "receptance", "tdr", "main_frequency", "damped_main_frequency", "wave_regime",
    "principal_decay_rate", "free_wave", "supported_wave", "damper_transfer",
    "support_stiffness",
)  # fmt: skip


def test_periodic_run_of_the_new_components_has_every_output(tmp_path: Path) -> None:
    """Every output of the exact periodic solver, finite (the report: see
    test_support_stiffness_output_figure_and_parameters)."""
    from trackdecay.io import load_dataset

    run = _run(tmp_path, "periodic", report=False)
    ds = load_dataset(run / "results.nc")
    for name in EVERY_OUTPUT:
        assert np.isfinite(np.abs(ds[name].values)).any(), name
    assert (run / "csv" / "support_stiffness.csv").is_file()
    span = features.simply_supported_frequency(td.rail("60E1").properties, 0.6)
    pinned = ds["main_frequency"].sel(feature="pinned_pinned").values
    assert pinned == pytest.approx(np.full(pinned.shape, span), rel=3e-3)  # not a sleeper mode


@pytest.mark.slow
def test_truncated_run_of_the_new_components_agrees_with_the_periodic(tmp_path: Path) -> None:
    """Every output of the truncated solver too, and the two agree: receptance within 2 %
    (its N is chosen for a 1 % estimated error), TDR within 0.1 dB/m, main frequencies within
    0.5 %, the support stiffness identical."""
    from trackdecay.io import load_dataset

    periodic = load_dataset(_run(tmp_path / "p", "periodic", report=False) / "results.nc")
    truncated = load_dataset(_run(tmp_path / "t", "truncated", report=False) / "results.nc")
    assert set(periodic.data_vars) == set(truncated.data_vars) >= set(EVERY_OUTPUT)
    ratio = np.abs(truncated["receptance"].values / periodic["receptance"].values - 1)
    assert ratio.max() < 0.02
    assert np.abs(truncated["tdr"].values - periodic["tdr"].values).max() < 0.1
    np.testing.assert_allclose(
        truncated["main_frequency"].values, periodic["main_frequency"].values, rtol=5e-3
    )
    np.testing.assert_array_equal(
        truncated["support_stiffness"].values, periodic["support_stiffness"].values
    )


FIT_TRUTH = """
[track]
rail = "60E1"
pad = { model = "zener", static_stiffness = "120 MN/m", stiffness_ratio = 3, relaxation_time = "100 us", order = 0.5 }
sleeper = "B70-beam"
bay = "600 mm"
[track.ballast]
model = "table"
frequency = [5, 100, 1000, 10000]
storage_stiffness = ["100 MN/m", "110 MN/m", "130 MN/m", "150 MN/m"]
loss_factor = [0.8, 0.9, 1.0, 1.0]
"""  # noqa: E501


def test_fit_a_zener_pads_static_stiffness_by_its_path(tmp_path: Path) -> None:
    """``trackdecay fit`` on a Zener pad / table ballast / beam sleeper track: the decay
    rates ``en15461 --model`` makes for k0 = 120 MN/m, fitted from 70 MN/m by the path
    ``pad.static_stiffness`` with bounds in MN/m, give 120 MN/m within 2 %; the fitted
    study file holds the same kinds of components."""
    (tmp_path / "truth.toml").write_text(FIT_TRUTH, "utf-8")
    measured = tmp_path / "tdr.csv"
    config_args = ["--config", str(tmp_path / "truth.toml"), "-o", str(measured)]
    assert main(["en15461", "--model", *config_args]) == 0
    start = FIT_TRUTH.replace('"120 MN/m"', '"70 MN/m"') + (
        '[fit]\nfree = ["pad.static_stiffness"]\n'
        '[fit.bounds]\n"pad.static_stiffness" = ["30 MN/m", "400 MN/m"]\n'
    )
    (tmp_path / "start.toml").write_text(start, "utf-8")
    out = tmp_path / "out"
    args = ["fit", str(tmp_path / "start.toml"), "--tdr", str(measured), "-o", str(out)]
    assert main([*args, "--quick", "--seed", "3"]) == 0
    rows = (out / "parameters.csv").read_text("utf-8").splitlines()  # value to 9 digits
    name, value, unit = rows[1].split(",")[:3]
    assert (name, unit) == ("pad.static_stiffness", "N/m")
    assert float(value) == pytest.approx(120e6, rel=0.02)
    fitted = config.load(out / "fit.toml").single_track()
    assert isinstance(fitted.support.pad, td.FractionalZener)
    assert fitted.support.pad.static_stiffness == pytest.approx(float(value), rel=1e-8)
    assert isinstance(fitted.support.sleeper, td.BeamSleeper)
    assert isinstance(fitted.support.ballast, td.StiffnessTable)


def test_the_readme_study_file_snippet_is_valid(tmp_path: Path) -> None:
    """The README's component example parses (with a pad table beside it)."""
    readme = (Path(__file__).parents[1] / "README.md").read_text("utf-8")
    start = readme.index("In a study file every component")
    block = readme[
        readme.index("```toml", start) + len("```toml") : readme.index("```\n", start + 200)
    ]
    (tmp_path / "pad.csv").write_text(SHIPPED_TABLE.read_text("utf-8"), "utf-8")
    track = config.loads(block, base=tmp_path).single_track()
    assert track.rail == td.rail("60E1")
    assert isinstance(track.support.pad, td.StiffnessTable)
    assert track.support.sleeper == td.sleeper("B70-beam")


def test_run_folder_keeps_long_labels_and_receptance_sleepers(tmp_path: Path) -> None:
    """``trackdecay run`` of a grid whose labels differ in length, on a tabulated sleeper
    (complex numbers in the track records), twice: the second run is read from the cache,
    and results.nc keeps every label whole (a cached "soft" once cut "cnossos-medium" to
    "cnos")."""
    from trackdecay.io import load_dataset

    seat = _receptance_sleeper()
    rows = "".join(
        f"{f!r},{r.real!r},{r.imag!r}\n"
        for f, r in zip(seat.frequency, seat.receptance, strict=True)
    )
    (tmp_path / "seat.csv").write_text("frequency_hz,real,imag\n" + rows, "utf-8")
    (tmp_path / "s.toml").write_text(
        '[track]\npad = ["soft", "cnossos-medium"]\nsleeper = { receptance = "seat.csv" }\n'
        '[study]\noutputs = ["receptance"]\npositions = ["midspan"]\n'
        'frequency = { min = "20 Hz", max = "1 kHz", step = "20 Hz" }\n',
        "utf-8",
    )
    study = config.load(tmp_path / "s.toml")
    runner.run_study(study, tmp_path / "run", progress=False, report=False)
    (tmp_path / "run" / "results.nc").unlink()  # rebuilt from the cache alone
    result = runner.run_study(study, tmp_path / "run", progress=False, report=False)
    assert result.reused == 2
    saved = load_dataset(tmp_path / "run" / "results.nc")
    assert list(saved["pad"].values) == ["soft", "cnossos-medium"]
