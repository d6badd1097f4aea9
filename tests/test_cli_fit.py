"""``trackdecay fit``: files, columns, several measurements, and every kind of bad input."""

from __future__ import annotations

import csv
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from tests.calibration_cases import TRUTH, measured_response, with_damper
from trackdecay import config
from trackdecay.cli import main

RAIL = (
    'rail = { youngs_modulus = "210 GPa", shear_modulus = "81 GPa", density = "7850 kg/m^3", '
    'area = "76.70 cm^2", second_moment = "3038.3 cm^4", shear_coefficient = 0.4, '
    "loss_factor = 0.02 }"
)
TRUTH_TOML = f"""
[track]
{RAIL}
pad = {{ stiffness = "500 MN/m", loss_factor = 0.25 }}
sleeper = {{ mass = "150 kg" }}
ballast = {{ stiffness = "100 MN/m", loss_factor = 0.5 }}
bay = "600 mm"
"""
START_TRACK = f"""
[track]
{RAIL}
pad = {{ stiffness = "250 MN/m", loss_factor = 0.35 }}
sleeper = {{ mass = "150 kg" }}
ballast = {{ stiffness = "60 MN/m", loss_factor = 0.8 }}
bay = "600 mm"
"""
FIT_TABLE = """
[fit]
free = ["pad.stiffness", "pad.loss_factor", "ballast.stiffness", "ballast.loss_factor"]
[fit.bounds]
"pad.stiffness" = ["50 MN/m", "2 GN/m"]
[fit.bounds.ballast]
stiffness = ["10 MN/m", "500 MN/m"]
"""
PARAMETER_HEADER = "name,value,unit,std,lower,upper,at_bound"
RESIDUAL_HEADER = "measurement,band_hz,measured_db_per_m,fitted_db_per_m,residual_db"


def rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def measured(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The CSV ``trackdecay en15461 --model`` writes for the true track, used as it is."""
    folder = tmp_path_factory.mktemp("measured")
    (folder / "truth.toml").write_text(TRUTH_TOML, encoding="utf-8")
    out = folder / "tdr.csv"
    assert main(["en15461", "--model", "--config", str(folder / "truth.toml"), "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def fitted(measured: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("fit")
    study = folder / "track.toml"
    study.write_text(START_TRACK + FIT_TABLE, encoding="utf-8")
    out = folder / "out"
    code = main(
        ["fit", str(study), "--tdr", str(measured), "-o", str(out), "--quick", "--seed", "3"]
    )
    assert code == 0
    return out


def test_fit_writes_every_file(fitted: Path, capsys: pytest.CaptureFixture[str]) -> None:
    names = {p.name for p in fitted.iterdir()}
    expected = {"fit.toml", "parameters.csv", "correlation.csv", "residuals.csv", "summary.json"}
    assert expected | {"fit.png", "fit.svg"} <= names
    assert not any(n.startswith(".") for n in names)
    assert (fitted / "fit.png").stat().st_size > 10_000


def test_parameters_csv_has_the_columns_and_the_fitted_values(fitted: Path) -> None:
    text = (fitted / "parameters.csv").read_text()
    assert text.startswith(PARAMETER_HEADER + ",")
    table = {r["name"]: r for r in rows(fitted / "parameters.csv")}
    assert list(table) == [
        "pad.stiffness",
        "pad.loss_factor",
        "ballast.stiffness",
        "ballast.loss_factor",
    ]
    pad = table["pad.stiffness"]
    assert pad["unit"] == "N/m"
    # --quick computes 4 lines per band against data made with 32: within a few per cent
    assert float(pad["value"]) == pytest.approx(500e6, rel=0.03)
    assert float(pad["lower"]) == 50e6
    assert float(pad["upper"]) == 2e9
    assert float(table["ballast.stiffness"]["upper"]) == 500e6  # the nested bounds table
    assert float(table["pad.loss_factor"]["upper"]) == 2.0  # default: x10, capped at 2
    assert all(r["at_bound"] == "false" for r in table.values())
    assert all(float(r["std"]) > 0 for r in table.values())


def test_residuals_csv_reads_the_en15461_bands(fitted: Path) -> None:
    assert (fitted / "residuals.csv").read_text().startswith(RESIDUAL_HEADER + ",")
    table = rows(fitted / "residuals.csv")
    assert [r["band_hz"] for r in table][:3] == ["100", "125", "160"]
    assert len(table) == 18
    assert {r["measurement"] for r in table} == {"measured"}
    for r in table:
        expected = 10 * np.log10(float(r["fitted_db_per_m"]) / float(r["measured_db_per_m"]))
        assert float(r["residual_db"]) == pytest.approx(expected, abs=1e-6)
        assert abs(float(r["residual_db"])) < 0.3


def test_summary_json_and_the_fitted_study_file(fitted: Path) -> None:
    summary = json.loads((fitted / "summary.json").read_text())
    for key in ("rms_db", "evaluations", "seconds", "message", "parameters", "notes"):
        assert key in summary
    assert summary["evaluations"] > 10
    assert summary["model"] == "en15461"
    assert summary["model_difference_rms_db"] > 0
    value = {p["name"]: p["value"] for p in summary["parameters"]}
    track = config.load_track(fitted / "fit.toml")  # what 'trackdecay run' reads
    assert track.support.pad.stiffness == pytest.approx(value["pad.stiffness"], rel=1e-12)
    assert track.support.ballast.loss_factor == pytest.approx(
        value["ballast.loss_factor"], rel=1e-12
    )
    assert track.rail.second_moment == pytest.approx(3038.3e-8)


# ------------------------------------------------------------------------------ report page

#: Elements without an end tag in HTML.
VOID = {"meta", "img", "br", "hr", "input", "link", "source", "wbr"}


class PageChecker(HTMLParser):
    """Tag balance, ids, image sources and links of an HTML page."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.problems: list[str] = []
        self.images: list[str] = []
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        found = dict(attrs)
        if found.get("id"):
            self.ids.add(str(found["id"]))
        if tag == "img":
            self.images.append(str(found.get("src")))
        if tag == "a" and found.get("href"):
            self.links.append(str(found["href"]))
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag: str) -> None:
        if not self.stack or self.stack[-1] != tag:
            self.problems.append(f"</{tag}> closes {self.stack[-1:] or 'nothing'}")
        else:
            self.stack.pop()

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def check_page(folder: Path) -> PageChecker:
    """Parse ``folder/index.html``: balanced tags, every image, link and anchor resolves."""
    checker = PageChecker()
    checker.feed((folder / "index.html").read_text("utf-8"))
    checker.close()
    assert checker.problems == []
    assert checker.stack == []
    assert checker.images, "the page embeds no image"
    for src in checker.images:
        assert (folder / src).is_file(), src
    for href in checker.links:
        if href.startswith("#"):
            assert href[1:] in checker.ids, href
        else:
            assert (folder / href).is_file(), href
    return checker


def test_the_report_page_shows_the_fit(fitted: Path) -> None:
    """index.html and index.md: every fitted parameter with its value (in the unit shown),
    the rms of summary.json, the figure that is in the folder, the residual bands."""
    from trackdecay.calibration.result import DISPLAY_UNITS

    checker = check_page(fitted)
    text = " ".join(" ".join(checker.text).split())
    markdown = (fitted / "index.md").read_text("utf-8")
    assert "fit.png" in checker.images
    for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", markdown):
        assert (fitted / image).is_file()
    for row in rows(fitted / "parameters.csv"):
        factor = DISPLAY_UNITS.get(row["unit"], (row["unit"], 1.0))[1]
        value = f"{float(row['value']) * factor:.5g}"
        for page in (text, markdown):
            assert row["name"] in page
            assert value in page, (row["name"], value)
    summary = json.loads((fitted / "summary.json").read_text())
    for page in (text, markdown):
        shown = re.search(r"rms residual (\d+\.\d+) dB \(start", page)
        assert shown is not None
        assert float(shown.group(1)) == pytest.approx(summary["rms_db"], abs=5e-4)
    # the heading names the track file, the measurements and the number of parameters
    assert markdown.startswith("# Fit of track.toml\n")
    assert "1 measurement (`measured`)" in markdown
    assert "4 fitted parameters" in markdown
    for r in rows(fitted / "residuals.csv"):
        assert f"| {float(r['band_hz']):g} |" in markdown
    assert "trackdecay fit" in markdown  # how to reproduce, with the seed
    assert "--seed 3" in markdown
    assert "Warnings" in text
    assert "inner and the final settings are the same" in text


def test_an_under_determined_fit_warns_on_its_page(tmp_path: Path) -> None:
    """Above 1 kHz the ballast hardly shows: the page's warnings say so and name it."""
    import dataclasses

    from tests.calibration_cases import BANDS, START, measured_decay
    from trackdecay.calibration import FitSettings, fit, outputs

    settings = dataclasses.replace(FitSettings.quick(), global_search="none")
    data = measured_decay(TRUTH, settings.final, bands=BANDS[BANDS >= 1000])
    result = fit(START, data, settings=settings)
    assert not result.identifiable
    out = tmp_path / "out"
    names = outputs.write_outputs(result, str(out), title="case")
    assert {"index.html", "index.md"} <= set(names)
    check_page(out)
    markdown = (out / "index.md").read_text("utf-8")
    warnings = markdown.split("## Warnings")[1].split("\n## ")[0]
    assert "Under-determined" in warnings
    assert "ballast.loss_factor" in warnings
    assert "| NO |" in markdown  # the identifiable column of the parameters table


def test_no_report_and_a_failing_page_write_nothing_of_it(
    measured: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """--no-report skips the page; a page that fails leaves no file of the fit at all."""
    from trackdecay.calibration import page

    study = tmp_path / "track.toml"
    study.write_text(
        START_TRACK
        + '[fit]\nfree = ["pad.stiffness"]\n[fit.settings]\nglobal_search = "none"\n'
        + "lines_per_band = 4\npoints_per_band = 8\n",
        encoding="utf-8",
    )
    args = ["fit", str(study), "--tdr", str(measured), "--no-progress", "-o"]
    assert main([*args, str(tmp_path / "bare"), "--no-report"]) == 0
    names = {p.name for p in (tmp_path / "bare").iterdir()}
    assert {"fit.toml", "summary.json", "fit.png"} <= names
    assert not names & {"index.html", "index.md"}

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("page failed")

    monkeypatch.setattr(page, "compose", broken)
    capsys.readouterr()
    assert main([*args, str(tmp_path / "out")]) == 1
    assert "page failed" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bare", "track.toml"]


DAMPED_TRACK = TRUTH_TOML.replace('"500 MN/m"', '"400 MN/m"').replace(
    'bay = "600 mm"',
    'bay = "600 mm"\ndamper = { stages = [ '
    '{ mass = "4 kg", stiffness = "100 MN/m", loss_factor = 0.3 }, '
    '{ mass = "3 kg", stiffness = "40 MN/m", loss_factor = 0.2 } ] }',
)


def test_several_measurements_with_their_own_tracks(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A bare and a damped campaign in one CSV, a mobility FRF of the bare one; the bare
    measurement's track drops the damper ([fit.measurements.bare]); the damper stage exists
    only on the damped track; the FRF is cut to fit.receptance_range."""
    from trackdecay.calibration import Accuracy
    from trackdecay.calibration.data import DecayRateData
    from trackdecay.calibration.predict import decay_rate

    bands = np.array([100, 160, 250, 400, 630, 1000, 1600, 2500, 4000], dtype=float)
    probe = DecayRateData(bands, np.ones(bands.size))
    cheap = Accuracy(4, 8)
    lines = ["measurement,band_hz,tdr_db_per_m"]
    for label, track in (("bare", TRUTH), ("damped", with_damper(TRUTH))):
        for b, v in zip(bands, decay_rate(track, probe, "en15461", cheap), strict=True):
            lines.append(f"{label},{b:g},{v:.9g}")
    (tmp_path / "tdr.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")
    frequency = np.geomspace(80, 2000, 60)
    frf = measured_response(TRUTH, frequency, "mobility")
    text = ["# quantity: mobility m/(N s), hammer test", "measurement,frequency_hz,real,imag"]
    text += [
        f"bare,{f:.9g},{v.real:.9e},{v.imag:.9e}"
        for f, v in zip(frequency, frf.values, strict=True)
    ]
    (tmp_path / "frf.csv").write_text("\n".join(text) + "\n", encoding="utf-8")
    study = tmp_path / "track.toml"
    study.write_text(
        DAMPED_TRACK
        + """
[fit]
free = ["pad.stiffness", "damper.stage1.stiffness"]
receptance_range = ["100 Hz", "1.5 kHz"]
band_range = ["160 Hz", "4 kHz"]
[fit.settings]
global_search = "none"
lines_per_band = 4
points_per_band = 8
[fit.measurements.bare]
damper = "none"
""",
        encoding="utf-8",
    )
    out = tmp_path / "out"
    args = ["fit", str(study), "--tdr", str(tmp_path / "tdr.csv"), "--receptance"]
    code = main([*args, str(tmp_path / "frf.csv"), "-o", str(out), "--no-progress"])
    assert code == 0, capsys.readouterr().err
    table = {r["name"]: r for r in rows(out / "parameters.csv")}
    assert table["damper.stage1.stiffness"]["measurements"] == "damped"
    assert table["pad.stiffness"]["measurements"] == "bare;damped"
    assert float(table["pad.stiffness"]["value"]) == pytest.approx(500e6, rel=0.01)
    assert float(table["damper.stage1.stiffness"]["value"]) == pytest.approx(150e6, rel=0.01)
    assert {"fit-bare.toml", "fit-damped.toml", "receptance_residuals.csv"} <= {
        p.name for p in out.iterdir()
    }
    assert config.load_track(out / "fit-bare.toml").damper is None
    damper = config.load_track(out / "fit-damped.toml").damper
    assert damper is not None
    assert damper.stages[0].stiffness == pytest.approx(150e6, rel=0.01)
    frf_rows = rows(out / "receptance_residuals.csv")
    inside = (frequency >= 100) & (frequency <= 1500)
    assert len(frf_rows) == inside.sum() < frequency.size  # fit.receptance_range
    tdr_rows = rows(out / "residuals.csv")
    assert [r["band_hz"] for r in tdr_rows[:2]] == ["160", "250"]  # fit.band_range
    assert len(tdr_rows) == 2 * 8  # 160-4000 Hz of the 9 bands
    assert abs(float(frf_rows[10]["residual_db"])) < 0.1
    check_page(out)  # the page: one column per measurement's track, both study files named
    markdown = (out / "index.md").read_text("utf-8")
    assert "| quantity | bare | damped |" in markdown
    assert "`fit-bare.toml`, `fit-damped.toml`" in markdown
    assert "receptance_residuals.csv" in markdown


# ------------------------------------------------------------------------------ bad input

GOOD_TDR = "band_hz,tdr_db_per_m\n" + "".join(
    f"{b},{v}\n"
    for b, v in zip([100, 125, 160, 200, 250, 315], [8, 6, 4.6, 4.1, 5.4, 21.9], strict=True)
)


@pytest.mark.parametrize(
    ("study", "tdr", "extra", "message"),
    [
        (START_TRACK, GOOD_TDR, ["--free", "pad.stifness"], "did you mean 'pad.stiffness'"),
        (
            START_TRACK + '[fit.bounds]\n"pad.stiffness" = ["300 MN/m", "1 GN/m"]\n',
            GOOD_TDR,
            [],
            "exclude its start value",
        ),
        (START_TRACK, "", [], "empty file"),
        (START_TRACK, "band_hz,tdr_db_per_m\n", [], "no data rows"),
        (START_TRACK, "band_hz,tdr_db_per_m\n100,1,2\n", [], "line 2: 3 fields"),
        (START_TRACK, "band_hz,tdr_db_per_m\n100,abc\n", [], "'abc' is not a number"),
        (START_TRACK, "band_hz,tdr_db_per_m\n100,nan\n125,1\n", [], "NaN or infinite"),
        (START_TRACK, "band_hz,tdr_db/m\n100,1\n", [], "unknown column 'tdr_db/m'"),
        (START_TRACK, "band_hz,tdr_db_per_m\n110,1\n125,1\n", [], "110 Hz is not a nominal"),
        (START_TRACK, "band_hz,tdr_db_per_m\n100,1\n100,2\n", [], "band_hz 100 appears twice"),
        (START_TRACK, "band_hz,tdr_db_per_m\n100,1\n125,1\n160,1\n", [], "fewer bands than"),
        (START_TRACK + "[fit]\nfree = 3\n", GOOD_TDR, [], "fit.free = 3"),
        (START_TRACK + "[fit]\nfre = []\n", GOOD_TDR, [], "unknown key fit.fre; did you mean"),
        (START_TRACK + "[fit.measurements.x]\nbay = 0.5\n", GOOD_TDR, [], "fit.measurements.x"),
        (START_TRACK.replace('"600 mm"', "[0.6, 0.65]"), GOOD_TDR, [], "grid axes"),
        ("[track\n", GOOD_TDR, [], "malformed TOML"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    study: str,
    tdr: str,
    extra: list[str],
    message: str,
) -> None:
    (tmp_path / "track.toml").write_text(study, encoding="utf-8")
    (tmp_path / "tdr.csv").write_text(tdr, encoding="utf-8")
    out = tmp_path / "out"
    args = ["fit", str(tmp_path / "track.toml"), "--tdr", str(tmp_path / "tdr.csv")]
    code = main([*args, "-o", str(out), *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert err.startswith("error: ")
    assert message in err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tdr.csv", "track.toml"]


@pytest.mark.parametrize(
    ("frf", "extra", "message"),
    [
        ("frequency_hz,real,imag\n100,1e-9,-1e-9\n", [], "unknown quantity"),
        ("# receptance or mobility\nfrequency_hz,magnitude\n100,1e-9\n", [], "name one quantity"),
        ("# mobility\nfrequency_hz,real\n100,1e-9\n", [], "give the columns real,imag"),
        ("# mobility\nfrequency_hz,magnitude\n100,0\n", [], "magnitude must be > 0"),
        ("# mobility\nfrequency_hz,magnitude\n100,1e-9\n", ["--phase"], "phase"),
        ("# mobility\nfrequency_hz,magnitude\n100,1\n", ["--quantity", "accelerance"], "says"),
    ],
)
def test_bad_frequency_response_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], frf: str, extra: list[str], message: str
) -> None:
    (tmp_path / "track.toml").write_text(START_TRACK, encoding="utf-8")
    (tmp_path / "frf.csv").write_text(frf, encoding="utf-8")
    out = tmp_path / "out"
    args = ["fit", str(tmp_path / "track.toml"), "--receptance", str(tmp_path / "frf.csv")]
    code = main([*args, "-o", str(out), *extra])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert message in err
    assert not out.exists()


def test_unknown_quantity_flag_and_missing_data(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "track.toml").write_text(START_TRACK, encoding="utf-8")
    assert main(["fit", str(tmp_path / "track.toml"), "-o", str(tmp_path / "o")]) == 2
    assert "give the measurements" in capsys.readouterr().err
    code = main(
        [
            "fit",
            str(tmp_path / "track.toml"),
            "--receptance",
            "x.csv",
            "--quantity",
            "inertance",
            "-o",
            "o",
        ]
    )
    assert code == 2
    assert "invalid choice: 'inertance'" in capsys.readouterr().err


def test_a_non_empty_output_folder_needs_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "track.toml").write_text(START_TRACK, encoding="utf-8")
    (tmp_path / "tdr.csv").write_text(GOOD_TDR, encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    args = ["fit", str(tmp_path / "track.toml"), "--tdr", str(tmp_path / "tdr.csv"), "-o", str(out)]
    assert main(args) == 2
    assert "not empty; use --force" in capsys.readouterr().err
    assert (out / "keep.txt").read_text() == "mine"
