"""`trackdecay paper` end to end on the reduced grid, and the study / report interface."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np
import pytest

from trackdecay import cli, study
from trackdecay.presets import reference_track
from trackdecay.report import write_report

FIGURES = [f"fig{n:02d}" for n in range(2, 16)]
HEADERS = {
    "tables/main_frequencies.csv": "bay_m,pad,ballast,low_resonance_hz,antiresonance_midspan_hz,"
    "antiresonance_above_sleeper_hz,high_resonance_hz,pinned_pinned_hz",
    "tables/main_frequencies_damped.csv": "bay_m,pad,ballast,position,dampers,"
    "low_resonance_hz,antiresonance_hz,high_resonance_hz,pinned_pinned_hz",
    "tables/tdr.csv": "bay_m,pad,ballast,position,dampers,band_hz,tdr_db_per_m",
    "tables/damper_effect.csv": "bay_m,pad,ballast,position,raised_from_hz,raised_to_hz,"
    "bands_raised,max_increase_db_per_m,max_increase_band_hz,max_increase_ratio,"
    "raise_criterion",
    "tables/paper_main_frequencies.csv": "bay_m,pad,ballast,frequency,computed_hz,"
    "computed_damped_hz,printed_hz,difference_hz,printed_source",
    "tables/paper_pinned_pinned.csv": "bay_m,pad,computed_hz,simply_supported_span_hz,"
    "printed_table_hz,difference_table_hz,printed_text_hz,difference_text_hz,note",
}


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str]:
    """One `trackdecay paper --quick --force` run over a folder holding an old file."""
    root = tmp_path_factory.mktemp("paper")
    out = root / "results"
    out.mkdir()
    (out / "old.txt").write_text("previous run")
    capture = pytest.MonkeyPatch()
    import io
    import sys

    buffer = io.StringIO()
    capture.setattr(sys, "stdout", buffer)
    try:
        status = cli.main(["paper", "--quick", "--no-progress", "--force", "-o", str(out)])
    finally:
        capture.undo()
    return out, status, buffer.getvalue()


def test_paper_writes_every_promised_file(paper_run: tuple[Path, int, str]) -> None:
    """Issue 4 item 4: tables with the promised headers, fig02-fig15 as PNG (SVG only on
    request: issue 15 item 2) with the data of each, Markdown tables, index.html / index.md;
    the old content is replaced."""
    out, status, stdout = paper_run
    assert status == 0
    assert not (out / "old.txt").exists()
    for path, header in HEADERS.items():
        with open(out / path, newline="") as handle:
            assert next(csv.reader(handle)) == header.split(","), path
    for name in FIGURES:
        for suffix in ("figures/{}.png", "data/{}.csv"):
            file = out / suffix.format(name)
            assert file.is_file(), file
            assert file.stat().st_size > 100, file
        assert not (out / f"figures/{name}.svg").exists()
    for name in ("main_frequencies", "main_frequencies_damped", "damper_effect", "tdr_wide"):
        assert (out / "tables" / f"{name}.md").read_text().startswith("| ")
    assert (out / "data" / "study.nc").stat().st_size > 1000
    assert "Main frequencies" in stdout
    assert "Damper effect" in stdout
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith(".")]
    assert leftovers == []


def test_tdr_table_covers_32_scenarios_and_14_bands(paper_run: tuple[Path, int, str]) -> None:
    out, _, _ = paper_run
    with open(out / "tables/tdr.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 32 * 14
    assert {r["position"] for r in rows} == {"midspan", "above_sleeper"}
    assert {r["dampers"] for r in rows} == {"without", "with"}
    assert {r["pad"] for r in rows} == {"soft", "stiff"}
    assert {r["ballast"] for r in rows} == {"tamped", "settled"}
    assert {r["bay_m"] for r in rows} == {"0.544", "0.595"}
    bands = sorted({float(r["band_hz"]) for r in rows})
    assert bands[0] == 100
    assert bands[-1] == 2000
    assert len(bands) == 14
    assert all(float(r["tdr_db_per_m"]) > 0 for r in rows)


def test_report_references_every_figure(paper_run: tuple[Path, int, str]) -> None:
    """index.html shows every figure (img src) and links its data; index.md embeds each; the
    report states the solver, partition, points per band, band definition and the slips."""
    out, _, _ = paper_run
    page = (out / "index.html").read_text()
    shown = set(re.findall(r'<img src="figures/(fig\d\d)\.png"', page))
    assert shown == set(FIGURES)
    for name in FIGURES:
        assert f'href="data/{name}.csv"' in page
    md = (out / "index.md").read_text()
    assert all(f"(figures/{name}.png)" in md for name in FIGURES)
    for text in ("periodic", "L/32", "N_f", "61260", "T = 2π/ω", "150 MN/m"):
        assert text in page, text
    assert "Choices left open by the paper" in page
    # the reference study's captions say which figure / table of the paper they reproduce
    captions = re.findall(r"<figcaption>([^<]*)", page)
    for n in range(2, 16):
        assert any(c.startswith(f"Fig. {n} of the paper: ") for c in captions), n
    assert "the paper&#x27;s Tables 2 and 3" in page


def test_non_empty_output_is_not_overwritten(
    paper_run: tuple[Path, int, str], capsys: pytest.CaptureFixture[str]
) -> None:
    """Without --force a non-empty folder is refused: exit 2, one line, nothing changed."""
    out, _, _ = paper_run
    before = sorted(p.name for p in out.iterdir())
    assert cli.main(["paper", "--quick", "--no-progress", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "--force" in err[0]
    assert sorted(p.name for p in out.iterdir()) == before


def test_generic_grid_gives_the_same_kind_of_report(tmp_path: Path) -> None:
    """A user grid (one 'pad' axis of stiffness labels, no dampers dim) goes through the same
    compute_study / write_report: Dataset dims as documented, generic figures drawn."""
    from dataclasses import replace

    from trackdecay.model import RailPad

    base = reference_track()

    def make(pad_stiffness: str) -> object:
        pad = RailPad(float(pad_stiffness) * 1e6, 0.35)
        return replace(base, support=replace(base.support, pad=pad), name=f"{pad_stiffness} MN/m")

    grid = study.ScenarioGrid.from_function({"pad_stiffness": ("100", "500")}, make)
    settings = study.StudySettings(
        frequency=(20.0, 1000.0, 20.0),
        band_min=200.0,
        band_max=800.0,
        partition_extent_bays=16,
        points_per_band=2,
        outputs=("receptance", "tdr", "main_frequencies"),
    )
    ds = study.compute_study(grid, settings, progress=False)
    assert ds["receptance"].dims == ("pad_stiffness", "position", "frequency")
    assert ds["tdr"].dims == ("pad_stiffness", "position", "band")
    assert ds["main_frequency"].shape == (2, 5)
    assert list(ds["band"].values) == [200, 250, 315, 400, 500, 630, 800]
    assert np.all(ds["tdr"].values > 0)
    files = write_report(ds, tmp_path / "out", progress=False)
    names = {p.name for p in files}
    assert {"receptance.png", "tdr.png", "index.html", "tdr.csv", "main_frequencies.csv"} <= names
    assert "fig02.png" not in names
    # a user's grid: no heading or caption claims to be the paper's
    page = (tmp_path / "out" / "index.html").read_text()
    assert "Modelling and numerical choices" in page
    assert "paper" not in " ".join(re.findall(r"<(?:figcaption|h2|h3)[^>]*>([^<]*)", page))
    assert "one panel per force position (mid-span and above sleeper)" in page


def test_bad_scenario_grid_is_rejected() -> None:
    with pytest.raises(ValueError, match="reserved"):
        study.ScenarioGrid.from_function({"position": ("a",)}, lambda position: reference_track())
    with pytest.raises(ValueError, match="unknown"):
        study.StudySettings(outputs=("receptance", "noise"))


def test_the_serial_fallback_writes_the_same_report(
    paper_run: tuple[Path, int, str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 15 item 2: `trackdecay paper` computes the study on a forked process while it
    warms up, then draws on workers forked after it; on one core it forks nothing (any
    fork fails here), computes and draws in its own process, and writes the same report,
    byte for byte (study.nc, every table and figure data file, the PNG files, the pages)."""
    import os

    out, status, _ = paper_run
    assert status == 0

    def no_fork() -> int:
        raise AssertionError("forked on one core")

    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    monkeypatch.setattr(os, "fork", no_fork)
    serial = tmp_path / "serial"
    assert cli.main(["paper", "--quick", "--no-progress", "-o", str(serial)]) == 0
    monkeypatch.undo()
    files = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(serial) for p in serial.rglob("*") if p.is_file())
    assert Path("data/study.nc") in files
    assert any(p.suffix == ".png" for p in files)
    for rel in files:
        assert (out / rel).read_bytes() == (serial / rel).read_bytes(), rel
