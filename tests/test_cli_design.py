"""``trackdecay design`` run in-process: files, the study files it writes, input errors.

Each user error: exit status 2, one line on stderr naming the problem, nothing written.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from tests.test_cli_commands import _files, _user_error
from trackdecay import config
from trackdecay.cli import main

# cheap settings: the search and the final TDR are coarse (this tests the wiring)
STUDY = """
[track]
name = "pads"
pad = ["soft", "stiff"]
damper = { preset = "reference", positions = ["250 mm"] }

[study]
outputs = ["tdr"]
positions = ["midspan"]
tdr = { points_per_band = 8, extent_bays = 64 }

[design]
mass = ["3 kg", "6 kg"]
stages = 1
aggregate = "worst"
spectrum = "vibration.csv"
stiffness = { min = "2 MN/m", max = "800 MN/m" }
[design.search]
population = 3
generations = 3
points_per_band = 4
"""
BANDS = (100, 125, 160, 200, 250, 315, 400, 500, 630, 800, 1000, 1250, 1600, 2000, 2500)


def _write_study(folder: Path, text: str = STUDY, spectrum: tuple[int, ...] = BANDS) -> Path:
    rows = "\n".join(f"{b},{90 - 0.01 * b:g}" for b in spectrum)
    (folder / "vibration.csv").write_text(f"band_hz,level_db\n{rows}\n", encoding="utf-8")
    path = folder / "pads.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def designed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("design")
    study = _write_study(folder)
    out = folder / "out"
    assert main(["design", str(study), "-o", str(out), "--no-progress", "--seed", "4"]) == 0
    return out


def test_design_writes_every_output(designed: Path) -> None:
    assert _files(designed) == [
        "designs",
        "designs/design-3kg.toml",
        "designs/design-6kg.toml",
        "front.csv",
        "front.png",
        "front.svg",
        "sensitivity.csv",
        "summary.json",
        "tdr.csv",
        "tdr.png",
        "tdr.svg",
    ]
    summary = json.loads((designed / "summary.json").read_text(encoding="utf-8"))
    assert summary["aggregate"] == "worst"
    assert summary["tracks"] == ["pads (pad=soft)", "pads (pad=stiff)"]
    assert summary["rail_vibration_level"][0] == pytest.approx(89.0)
    assert summary["reference"]["stages"][0]["mass_kg"] == pytest.approx(3.65)
    assert summary["reference"]["position_m"] is None
    for entry, budget in zip(summary["budgets"], (3.0, 6.0), strict=True):
        assert entry["budget_kg_per_bay"] == budget
        assert entry["mass_kg_per_bay"] == pytest.approx(budget, rel=1e-12)
        assert entry["a_weighted_change_db"] < 0
        assert 2e6 <= entry["stages"][0]["stiffness_n_per_m"] <= 8e8
        assert entry["search"]["score"] <= entry["search"]["start_score"]
        assert "reference_a_weighted_change_db" in entry
        assert entry["a_weighted_rail_change_db"] < entry["a_weighted_total_change_db"] < 0
        assert len(entry["sensitivity"]) == 3
    assert summary["objective"]["name"] == "a_weighted"
    assert summary["pass_by"]["track_class"] == "M/M"  # the default
    with (designed / "front.csv").open(encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(r["budget_kg_per_bay"]) for r in rows] == [3.0, 6.0]
    assert {r["objective_name"] for r in rows} == {"a_weighted"}
    assert {r["objective_unit"] for r in rows} == {"dB"}
    with (designed / "tdr.csv").open(encoding="utf-8") as handle:
        curves = {r["damper"] for r in csv.DictReader(handle)}
    assert curves == {"without", "reference", "design 3 kg", "design 6 kg"}


PASS_BY_STUDY = """
[track]
pad = "soft"
[study]
outputs = ["tdr"]
positions = ["midspan"]
tdr = { points_per_band = 8, extent_bays = 64 }
[design]
mass = "3 kg"
stages = 1
objective = "pass_by"
[design.pass_by]
speed = "100 km/h"
track_class = "M/S"
[design.search]
population = 3
generations = 2
points_per_band = 4
"""


def test_design_pass_by_objective_with_options_over_the_table(tmp_path: Path) -> None:
    """objective = "pass_by" from the file; --track overrides [design.pass_by], its speed
    stays; the objective is the total pass-by change, the rail-only one beside it."""
    study = _write_study(tmp_path, PASS_BY_STUDY)
    out = tmp_path / "out"
    argv = ["design", str(study), "-o", str(out), "--no-progress", "--no-figures"]
    assert main([*argv, "--track", "M/H"]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["objective"]["name"] == "pass_by"
    assert summary["pass_by"]["track_class"] == "M/H"
    assert summary["pass_by"]["speed_km_per_h"] == pytest.approx(100.0)
    entry = summary["budgets"][0]
    assert entry["objective"] == entry["a_weighted_total_change_db"]
    assert entry["a_weighted_rail_change_db"] < entry["a_weighted_total_change_db"]
    with (out / "front.csv").open(encoding="utf-8") as handle:
        (row,) = list(csv.DictReader(handle))
    assert row["objective_name"] == "pass_by"


def test_design_study_files_run(designed: Path, tmp_path: Path) -> None:
    """Each design is a study file that trackdecay run accepts: the grid and [study] of the
    input, the damper replaced (its positions kept)."""
    path = designed / "designs" / "design-6kg.toml"
    study = config.load(path)
    assert [a.name for a in study.axes] == ["pad"]
    damper = study.scenarios[0].track.damper
    summary = json.loads((designed / "summary.json").read_text(encoding="utf-8"))
    assert damper is not None
    assert damper.stages[0].mass == pytest.approx(6.0)
    assert damper.stages[0].stiffness == summary["budgets"][1]["stages"][0]["stiffness_n_per_m"]
    assert study.scenarios[0].track.damper_positions == (0.25,)
    assert study.settings.points_per_band == 8
    out = tmp_path / "run"
    assert main(["run", str(path), "-o", str(out), "--no-report", "--no-progress"]) == 0
    assert (out / "csv" / "tdr.csv").is_file()


@pytest.mark.parametrize(
    ("edit", "args", "message"),
    [
        (("stages = 1", "stages = 1\ncolour = 3"), [], "unknown key design.colour"),
        (("stages = 1", "stages = 4"), [], "design.stages = 4 is out of range"),
        (("", ""), ["--mass", "3kg,heavy"], "--mass[1] = 'heavy' is not a quantity"),
        (("", ""), ["--mass", "0"], "--mass[0] = 0.0 is out of range"),
        (("", ""), ["--stages", "0"], "--stages 0 is out of range"),
        (('aggregate = "worst"', 'aggregate = "median"'), [], "design.aggregate = 'median'"),
        (
            ('aggregate = "worst"', 'bands = { min = "20 Hz", max = "2000 Hz" }'),
            [],
            "design.bands.min = '20 Hz' is out of range; accepted: the nominal "
            "one-third-octave band centres 50, 63,",
        ),
        (
            ('aggregate = "worst"', 'position = { min = "300 mm", max = "700 mm" }'),
            [],
            "design.position = 0.3-0.7 m is out of range; accepted: a range inside one bay",
        ),
        (
            (
                'damper = { preset = "reference", positions = ["250 mm"] }',
                'damper = ["none", "reference"]',
            ),
            [],
            "track.damper is a grid axis",
        ),
        (('spectrum = "vibration.csv"', 'spectrum = "nowhere.csv"'), [], "does not exist"),
        (("population = 3", "population = 0"), [], "design.search.population = 0"),
        (
            ("points_per_band = 4", 'points_per_band = 4\n[design.pass_by]\nspeed = "900 km/h"'),
            [],
            "design.pass_by.speed = '900 km/h' is out of range",
        ),
        (
            ("points_per_band = 4", 'points_per_band = 4\n[design.pass_by]\ntrack_class = "Q"'),
            [],
            "design.pass_by.track_class: 'Q' is not a column of Table G-3",
        ),
        (
            ("points_per_band = 4", "points_per_band = 4\n[design.pass_by]\nrail_share = [0.5, 1]"),
            [],
            "design.pass_by.rail_share gives 2 values; accepted: one number or one per design",
        ),
        (
            ("points_per_band = 4", "points_per_band = 4\n[design.pass_by]\ncolour = 1"),
            [],
            "unknown key design.pass_by.colour",
        ),
        (
            ("points_per_band = 4", 'points_per_band = 4\n[design.pass_by]\nwheel_load = "80 kN"'),
            [],
            "design.pass_by.wheel_load = 80000.0 N has no contact filter",
        ),
        (("", ""), ["--wheel", "900 mm"], "--wheel 0.9 m has no vehicle transfer function"),
        (("", ""), ["--rail-roughness", "Z"], "--rail-roughness 'Z' is neither a class nor a file"),
        (("", ""), ["--rail-share", "1.5"], "--rail-share 1.5 is out of range; accepted: (0, 1]"),
    ],
)
def test_design_input_errors(
    edit: tuple[str, str],
    args: list[str],
    message: str,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    text = STUDY.replace(edit[0], edit[1], 1) if edit[0] else STUDY
    study = _write_study(tmp_path, text)
    argv = ["design", str(study), "-o", str(tmp_path / "out"), "--no-progress", *args]
    _user_error(argv, message, tmp_path, capsys)


def test_design_spectrum_and_output_errors(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = _write_study(tmp_path, spectrum=BANDS[:5])
    argv = ["design", str(study), "-o", str(tmp_path / "out"), "--no-progress"]
    _user_error(argv, "has no level for the design bands 315, 400", tmp_path, capsys)
    _write_study(tmp_path)
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "keep.txt").write_text("x", encoding="utf-8")
    argv = ["design", str(study), "-o", str(busy), "--no-progress"]
    _user_error(argv, "is not empty; use --force to replace it", tmp_path, capsys)


def test_docs_example_parses() -> None:
    """docs/design.toml (the README's example) is a valid study file and [design] table."""
    import tomllib

    from trackdecay.design.table import parse_design

    path = Path(__file__).parents[1] / "docs" / "design.toml"
    study = config.load(path)
    assert study.scenarios[0].track.damper is not None
    request = parse_design(tomllib.loads(path.read_text(encoding="utf-8"))["design"])
    assert request.budgets == (1.0, 2.0, 3.0, 4.0, 5.5, 7.164)
    assert request.stages == 2
