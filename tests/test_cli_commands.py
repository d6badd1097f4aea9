"""Every subcommand of issue 5 run in-process (trackdecay.cli.main) with tmp_path.

Each user error: exit status 2, one line on stderr naming the problem, no output file or
folder left behind. A computation failure: exit status 1. Numbers written by a command are
compared with the layer-2 function behind it to 1e-9 relative (CSV keeps 9 digits).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import trackdecay
from trackdecay import config
from trackdecay.cli import main
from trackdecay.presets import RAIL_DAMPER

TRACK = """
[track]
name = "my track"
pad = { stiffness = "150 MN/m", loss_factor = 0.25 }
ballast = "settled"
bay = "600 mm"
damper = { preset = "reference", positions = ["200 mm"] }
"""
TINY_STUDY = """
[track]
pad = ["soft", "stiff"]
[study]
name = "tiny"
outputs = ["receptance"]
positions = ["midspan"]
frequency = { min = "100 Hz", max = "200 Hz", step = "50 Hz" }
"""


def _files(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _user_error(
    argv: list[str], message: str, folder: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Exit 2, ``message`` on one stderr line, no new file in ``folder``."""
    before = _files(folder)
    capsys.readouterr()
    assert main(argv) == 2, argv
    err = capsys.readouterr().err
    assert message in err, err
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("error: ")
    assert "Traceback" not in err
    assert _files(folder) == before


@pytest.fixture
def track_file(tmp_path: Path) -> Path:
    path = tmp_path / "track.toml"
    path.write_text(TRACK, encoding="utf-8")
    return path


# -- init --------------------------------------------------------------------------------------


def test_init_writes_the_reference_study_and_refuses_to_overwrite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "study.toml"
    assert main(["init", str(path)]) == 0
    study = config.load(path)
    assert study.shape == (2, 2, 2, 2)
    assert "# trackdecay study file" in path.read_text(encoding="utf-8")
    path.write_text("# mine\n", encoding="utf-8")
    _user_error(["init", str(path)], "exists; use --force to overwrite it", tmp_path, capsys)
    assert path.read_text(encoding="utf-8") == "# mine\n"
    assert main(["init", str(path), "--force"]) == 0
    assert config.load(path).shape == (2, 2, 2, 2)
    _user_error(["init", str(tmp_path / "x.txt")], "must end in .toml", tmp_path, capsys)
    capsys.readouterr()
    assert main(["init", "-"]) == 0
    assert config.loads(capsys.readouterr().out).shape == (2, 2, 2, 2)


# -- run ---------------------------------------------------------------------------------------


def test_run_writes_dataset_csv_and_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "tiny.toml"
    study.write_text(TINY_STUDY, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["run", str(study), "-o", str(out), "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "2 scenarios; 2 computations done, 0 reused" in text
    assert (out / "results.nc").is_file()
    assert (out / "csv" / "receptance.csv").is_file()
    assert (out / "report" / "index.html").is_file()
    ds = xr.load_dataset(out / "results.nc", engine="h5netcdf")
    assert ds["receptance_real"].sizes["pad"] == 2
    assert main(["run", str(study), "-o", str(out), "--no-progress"]) == 0
    assert "is up to date (2 scenarios)" in capsys.readouterr().out
    # progress asked for, but stderr is not a terminal: no bar (tqdm disable=None); no report
    assert main(["run", str(study), "-o", str(tmp_path / "o2"), "--no-report"]) == 0
    captured = capsys.readouterr()
    assert "scenario" not in captured.err
    assert "report" not in captured.out
    assert not (tmp_path / "o2" / "report").exists()


def test_run_shared_outputs_only(tmp_path: Path) -> None:
    """A grid asking only for the damper and the waves still gets its report."""
    study = tmp_path / "d.toml"
    study.write_text(
        '[track]\npad = ["soft", "stiff"]\ndamper = "reference"\n[study]\n'
        'outputs = ["damper", "waves"]\nwaves = { frequencies = ["200 Hz"] }\n'
        'frequency = { min = "10 Hz", max = "1000 Hz", step = "10 Hz" }\n',
        encoding="utf-8",
    )
    assert main(["run", str(study), "-o", str(tmp_path / "o"), "--no-progress"]) == 0
    ds = xr.load_dataset(tmp_path / "o" / "results.nc", engine="h5netcdf")
    assert list(ds["pad"].values) == ["soft", "stiff"]  # the grid is kept, as coordinates
    assert ds["damper_transfer_real"].dims == ("damping", "stage", "frequency")
    assert (tmp_path / "o" / "report" / "index.html").is_file()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('[track]\npad = { stifness = "60 MN/m" }', "did you mean 'stiffness'?"),
        ("[track\n", "malformed TOML"),
        ('[track]\nbay = "1 kg"', "track.bay = '1 kg' has dimension [mass]"),
        (
            '[track]\ndamper = { preset = "reference", positions = ["0 mm"] }',
            "is outside the bay",
        ),
        ('[study]\nfrequency = { min = "10 Hz", max = "5 Hz", step = "1 Hz" }', "must be above"),
    ],
)
def test_run_user_errors_leave_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, message: str
) -> None:
    study = tmp_path / "bad.toml"
    study.write_text(text, encoding="utf-8")
    _user_error(["run", str(study), "-o", str(tmp_path / "out")], message, tmp_path, capsys)
    assert not (tmp_path / "out").exists()
    assert not (tmp_path / "bad-results").exists()


def test_run_missing_file_and_foreign_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    _user_error(["run", str(tmp_path / "nope.toml")], "does not exist", tmp_path, capsys)
    study = tmp_path / "tiny.toml"
    study.write_text(TINY_STUDY, encoding="utf-8")
    folder = tmp_path / "busy"
    folder.mkdir()
    (folder / "notes.txt").write_text("x")
    _user_error(
        ["run", str(study), "-o", str(folder)], "not written by 'trackdecay run'", tmp_path, capsys
    )


# -- receptance --------------------------------------------------------------------------------


def test_receptance_config_matches_the_library(tmp_path: Path, track_file: Path) -> None:
    out = tmp_path / "r.csv"
    argv = ["receptance", "--config", str(track_file), "--fmin", "100", "--fmax", "200"]
    assert main([*argv, "--df", "50", "-o", str(out)]) == 0
    with out.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["frequency_hz", "real", "imag"]
    track = config.load_track(track_file)
    direct = trackdecay.receptance(track, [100.0, 150.0, 200.0], "midspan").values
    got = np.array([complex(float(r[1]), float(r[2])) for r in rows[1:]])
    np.testing.assert_allclose(got, direct, rtol=1e-8)
    # the same as JSON and NetCDF
    js, nc = tmp_path / "r.json", tmp_path / "r.nc"
    assert main([*argv, "--df", "50", "--format", "json", "-o", str(js)]) == 0
    data = json.loads(js.read_text())
    assert data["coords"]["frequency_hz"]["values"] == [100.0, 150.0, 200.0]
    assert data["data"]["real"]["values"] == pytest.approx(direct.real, rel=1e-12)
    assert main([*argv, "--df", "50", "-o", str(nc)]) == 0  # format from the suffix
    ds = xr.load_dataset(nc, engine="h5netcdf")
    np.testing.assert_allclose(ds["imag"].values, direct.imag, rtol=1e-12)
    assert ds.attrs["track"] == "my track"


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--pad", "stiff"], "--config cannot be combined with --pad"),
        (["--format", "netcdf"], "--format netcdf needs an output file"),
        (["--format", "xml"], "invalid choice: 'xml'"),
        (["--plot", "fig.gif", "-o", "r.csv"], "accepted: .png, .svg, .pdf"),
        (["--df", "0"], "--df must be a finite frequency > 0 Hz, got 0"),
        (
            ["--position", "nan"],
            "argument --position: 'nan' is not finite; accepted: 'midspan', 'above_sleeper'",
        ),
    ],
)
def test_receptance_user_errors(
    tmp_path: Path,
    track_file: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    extra: list[str],
    message: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    _user_error(["receptance", "--config", str(track_file), *extra], message, tmp_path, capsys)


def test_existing_output_needs_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r.csv"
    out.write_text("old")
    argv = ["receptance", "--fmin", "100", "--fmax", "200", "--df", "50", "-o", str(out)]
    _user_error(argv, "exists; use --force to overwrite it", tmp_path, capsys)
    assert out.read_text() == "old"
    assert main([*argv, "--force"]) == 0
    assert out.read_text().startswith("frequency_hz,real,imag")


def test_grid_config_is_refused_by_single_commands(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "grid.toml"
    study.write_text(TINY_STUDY, encoding="utf-8")
    for command in ("receptance", "tdr", "frequencies", "waves", "dispersion"):
        _user_error(
            [command, "--config", str(study), "-o", str(tmp_path / "x.csv")],
            "has grid axes pad (2 values); a single computation needs one track",
            tmp_path,
            capsys,
        )


# -- tdr, frequencies, waves, damper, dispersion -----------------------------------------------


def test_tdr(tmp_path: Path, track_file: Path) -> None:
    out, png = tmp_path / "tdr.csv", tmp_path / "tdr.png"
    argv = ["tdr", "--config", str(track_file), "--band-min", "200", "--band-max", "500"]
    argv += ["--points-per-band", "2", "--extent-bays", "8", "-o", str(out), "--plot", str(png)]
    assert main(argv) == 0
    with out.open() as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == [
        "position",
        "band_hz",
        "band_lower_hz",
        "band_upper_hz",
        "tdr_db_per_m",
    ]
    assert [float(r["band_hz"]) for r in rows[:5]] == [200, 250, 315, 400, 500]
    assert {r["position"] for r in rows} == {"midspan", "above_sleeper"}
    direct = trackdecay.track_decay_rate(
        config.load_track(track_file),
        "above_sleeper",
        trackdecay.bands.third_octave_bands(200, 500),
        partition_extent_bays=8,
        points_per_band=2,
    )
    got = [float(r["tdr_db_per_m"]) for r in rows if r["position"] == "above_sleeper"]
    np.testing.assert_allclose(got, direct.values, rtol=1e-8)  # CSV keeps 9 digits
    assert png.stat().st_size > 1000


def test_tdr_user_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "t.csv"
    _user_error(
        ["tdr", "--band-min", "110", "-o", str(out)],
        "110.0 Hz is not a nominal one-third-octave frequency",
        tmp_path,
        capsys,
    )
    _user_error(
        ["tdr", "--extent-bays", "0", "-o", str(out)], "--extent-bays must be", tmp_path, capsys
    )


def test_frequencies(tmp_path: Path) -> None:
    out = tmp_path / "f.json"
    argv = ["frequencies", "--pad", "stiff", "--fmin", "10", "--fmax", "600", "--df", "2"]
    assert main([*argv, "-o", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["coords"]["curve"]["values"][0] == "light_damping"
    low, anti_mid, _, high, _ = data["data"]["frequency_hz"]["values"][0]
    assert 0 < low < anti_mid < high < 600  # the ordering of model.md §9
    assert data["attrs"]["simply_supported_span_hz"] > 0


def test_frequencies_step_too_coarse(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _user_error(
        ["frequencies", "--df", "100", "-o", str(tmp_path / "f.csv")],
        "--df 100 Hz is too coarse: 25 frequencies cannot resolve the resonances",
        tmp_path,
        capsys,
    )


def test_waves_supported_and_free(tmp_path: Path, track_file: Path) -> None:
    out, png = tmp_path / "w.nc", tmp_path / "w.png"
    argv = ["waves", "--config", str(track_file), "--frequency", "110", "600"]
    assert main([*argv, "--points", "41", "-o", str(out), "--plot", str(png)]) == 0
    ds = xr.load_dataset(out, engine="h5netcdf")
    assert ds["displacement_m_per_n"].dims == ("frequency_hz", "time_step", "x_m")
    assert ds["displacement_m_per_n"].shape == (2, 7, 41)
    # t = 0 and t = 6T/12 are opposite (model.md §8, 1e-12 of the amplitude)
    snap = ds["displacement_m_per_n"].values
    np.testing.assert_allclose(snap[:, 0], -snap[:, 6], atol=1e-12 * np.abs(snap).max())
    free = tmp_path / "free.csv"
    assert main(["waves", "--free", "--frequency", "1000", "--points", "21", "-o", str(free)]) == 0
    with free.open() as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["part", "time_step", "x_m", "displacement_m_per_n"]
    assert len(rows) == 3 * 7 * 21


def test_waves_user_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = str(tmp_path / "w.csv")
    _user_error(["waves", "--frequency", "-5", "-o", out], "--frequency must be", tmp_path, capsys)
    _user_error(
        ["waves", "--free", "--frequency", "100", "200", "-o", out],
        "--free draws one frequency",
        tmp_path,
        capsys,
    )


def test_damper(tmp_path: Path, track_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, png = tmp_path / "d.csv", tmp_path / "d.png"
    argv = ["damper", "--fmin", "10", "--fmax", "1000", "--df", "10"]
    assert main([*argv, "-o", str(out), "--plot", str(png)]) == 0
    natural = RAIL_DAMPER.natural_frequencies()
    assert f"natural frequencies {natural[0]:.1f}, {natural[1]:.1f} Hz" in capsys.readouterr().err
    with out.open() as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0])[:3] == ["damping", "stage", "frequency_hz"]
    assert len(rows) == 2 * 2 * 100
    omega = 2 * np.pi * 500.0
    h2 = RAIL_DAMPER.transfer_functions(omega)[1]
    row = next(
        r for r in rows if (r["damping"], r["stage"], r["frequency_hz"]) == ("damped", "2", "500")
    )
    assert float(row["magnitude"]) == pytest.approx(abs(h2), rel=1e-8)
    assert main([*argv, "--config", str(track_file), "-o", str(tmp_path / "d.json")]) == 0


def test_damper_config_without_damper(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "bare.toml"
    path.write_text('[track]\ndamper = "none"\n', encoding="utf-8")
    _user_error(
        ["damper", "--config", str(path), "-o", str(tmp_path / "d.csv")],
        "the damper command needs a damper",
        tmp_path,
        capsys,
    )


def test_dispersion_formats(tmp_path: Path, track_file: Path) -> None:
    argv = ["dispersion", "--config", str(track_file), "--fmin", "100", "--fmax", "300"]
    out = tmp_path / "d.nc"
    assert main([*argv, "--df", "100", "-o", str(out)]) == 0
    ds = xr.load_dataset(out, engine="h5netcdf")
    assert set(ds.data_vars) >= {"decay_rate_db_per_m", "mu1_real", "mu1_imag", "stop_band"}
    direct = trackdecay.propagation(config.load_track(track_file), [100.0, 200.0, 300.0])
    np.testing.assert_allclose(ds["decay_rate_db_per_m"].values, direct.decay_rate, rtol=1e-12)


# -- computation failures ----------------------------------------------------------------------


def test_computation_failure_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from trackdecay.commands import damper

    def broken(*args: object, **kwargs: object) -> None:
        raise FloatingPointError("singular matrix")

    monkeypatch.setattr(damper, "damper_dataset", broken)
    out = tmp_path / "d.csv"
    assert main(["damper", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "trackdecay failed: FloatingPointError: singular matrix" in err
    assert not out.exists()
