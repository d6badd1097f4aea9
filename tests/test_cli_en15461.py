"""``trackdecay en15461``: files, columns, messages and every parsing error (in-process)."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from trackdecay import en15461
from trackdecay.cli import main
from trackdecay.commands.en15461 import COLUMNS
from trackdecay.en15461 import from_transfer_function

HEADER = "band_hz,decay_rate_db_per_m,suitable,far_field_drop_db,iso3095_limit_db_per_m,meets_limit"
POSITIONS = en15461.position_grid(0.6)
FREQUENCY = np.arange(80.0, 6001.0, 10.0)


def wave_field(rate_db_per_m: float = 1.0) -> np.ndarray:
    """One decaying, travelling wave per line: |A|^2 = 10^(-DR x / 10), shape (n_freq, n_pos)."""
    beta = rate_db_per_m / (20 / np.log(10))
    k = 2 * np.pi * FREQUENCY / 400.0
    return np.exp(-(beta + 1j * k[:, None]) * POSITIONS[None, :])


def write_narrow(
    path: Path,
    values: np.ndarray | None = None,
    positions: np.ndarray = POSITIONS,
    frequency: np.ndarray = FREQUENCY,
) -> Path:
    a = wave_field() if values is None else values
    lines = ["position_m,frequency_hz,real,imag"]
    for j, x in enumerate(positions):
        for i, f in enumerate(frequency):
            lines.append(f"{x:.6g},{f:.6g},{a[i, j].real:.12e},{a[i, j].imag:.12e}")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def test_narrow_band_csv_gives_the_layer1_result(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The CLI reproduces from_transfer_function on the same data (6 significant digits);
    header exactly as specified; bands 100 Hz - 5 kHz; limits empty below 250 Hz."""
    data, out, png = write_narrow(tmp_path / "d.csv"), tmp_path / "o.csv", tmp_path / "o.png"
    code = main(["en15461", str(data), "--bay", "0.6", "-o", str(out), "--plot", str(png)])
    assert code == 0
    assert out.read_text().splitlines()[0] == HEADER
    assert ",".join(COLUMNS) == HEADER
    rows = read_rows(out)
    bands = [float(r["band_hz"]) for r in rows]
    assert bands[0] == 100
    assert bands[-1] == 5000
    oracle = from_transfer_function(FREQUENCY, wave_field(), POSITIONS)
    got = np.array([float(r["decay_rate_db_per_m"]) for r in rows])
    np.testing.assert_allclose(got, oracle.decay_rate, rtol=1e-5)
    np.testing.assert_allclose(got, 0.993, atol=0.001)  # 1 dB/m wave on the 0.6 m grid
    by_band = {r["band_hz"]: r for r in rows}
    assert by_band["200"]["iso3095_limit_db_per_m"] == ""
    assert by_band["200"]["meets_limit"] == ""
    assert by_band["250"]["iso3095_limit_db_per_m"] == "2.00"
    assert by_band["250"]["meets_limit"] == "false"
    assert by_band["1000"]["meets_limit"] == "true"  # 0.993 >= 0.80
    assert all(r["suitable"] == "true" for r in rows)
    assert png.stat().st_size > 0
    err = capsys.readouterr().err
    assert "29-point EN 15461 grid for a 0.6 m bay" in err


def test_band_level_csv_and_lateral_limits(tmp_path: Path) -> None:
    """Band magnitudes give the same DR as the lines they come from (rtol 1e-5); lateral
    limits are used with --direction lateral."""
    a = wave_field(0.5)
    oracle = from_transfer_function(FREQUENCY, a, POSITIONS)
    lines = ["position_m,band_hz,level"]
    for j, x in enumerate(POSITIONS):
        for b, ms in zip(oracle.band, oracle.band_mean_square[:, j], strict=True):
            lines.append(f"{x:.6g},{b:g},{np.sqrt(ms):.12e}")
    data, out = tmp_path / "b.csv", tmp_path / "o.csv"
    data.write_text("\n".join(lines) + "\n")
    assert (
        main(["en15461", str(data), "--bay", "0.6", "--direction", "lateral", "-o", str(out)]) == 0
    )
    rows = read_rows(out)
    got = np.array([float(r["decay_rate_db_per_m"]) for r in rows])
    np.testing.assert_allclose(got, oracle.decay_rate, rtol=1e-5)
    by_band = {r["band_hz"]: r for r in rows}
    assert by_band["1000"]["iso3095_limit_db_per_m"] == "0.20"
    assert by_band["1000"]["meets_limit"] == "true"
    # 0.5 dB/m wave: drop 19.8 dB, DR 0.50 >= 2 DR_min = 0.22: suitable
    assert by_band["1000"]["suitable"] == "true"


def test_slow_wave_is_flagged_unsuitable(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """0.2 dB/m: far-field drop 7.9 dB < 10 dB, so every band is unsuitable."""
    data, out = write_narrow(tmp_path / "d.csv", wave_field(0.2)), tmp_path / "o.csv"
    assert main(["en15461", str(data), "--bay", "0.6", "-o", str(out)]) == 0
    rows = read_rows(out)
    assert {r["suitable"] for r in rows} == {"false"}
    assert float(rows[0]["far_field_drop_db"]) == pytest.approx(7.92, abs=0.01)
    assert "upper bound" in capsys.readouterr().err


def test_without_file_adds_the_rail_noise_change(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Treated 2 dB/m against untreated 1 dB/m: dL = 10 lg(0.993/1.985) = -3.0 dB a band; the
    total pass-by change is smaller in every band (the wheel's share is unchanged) but of the
    same sign; both A-weighted numbers are printed on the same spectrum, with the validity
    statement."""
    treated = write_narrow(tmp_path / "with.csv", wave_field(2.0))
    untreated = write_narrow(tmp_path / "without.csv", wave_field(1.0))
    out = tmp_path / "o.csv"
    assert (
        main(["en15461", str(treated), "--bay", "0.6", "--without", str(untreated), "-o", str(out)])
        == 0
    )
    head = out.read_text().splitlines()[0].split(",")
    assert head[:6] == list(COLUMNS)
    assert head[6:] == [
        "decay_rate_without_db_per_m",
        "suitable_without",
        "rail_noise_change_db",
        "total_noise_change_db",
    ]
    rows = read_rows(out)
    change = np.array([float(r["rail_noise_change_db"]) for r in rows])
    np.testing.assert_allclose(change, -3.0, atol=0.05)
    total = np.array([float(r["total_noise_change_db"]) for r in rows])
    assert np.all((total < 0) & (total > change))
    err = capsys.readouterr().err
    assert "rail dominates" in err
    line = next(x for x in err.splitlines() if x.startswith("A-weighted change"))
    assert "CNOSSOS-EU rolling noise: track M/M" in line
    rail = float(line.split("rail-radiated sound only ")[1].split(" dB")[0])
    whole = float(line.split("total pass-by rolling noise ")[1].split(" dB")[0])
    assert rail < whole < 0


def test_model_compare_dampers_side_by_side(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--model --compare-dampers, 500-800 Hz, 4 lines a band, soft pads: the six columns
    first, then the paper TDR, the principal Floquet wave and the noise change; the dampers
    (tuned near 600 Hz) raise the 630 Hz decay rate several-fold (dL < -3 dB); a figure is
    written."""
    out, png = tmp_path / "m.csv", tmp_path / "m.png"
    code = main(
        [
            "en15461",
            "--model",
            "--pad",
            "soft",
            "--compare-dampers",
            "--band-min",
            "500",
            "--band-max",
            "800",
            "--lines-per-band",
            "4",
            "-o",
            str(out),
            "--plot",
            str(png),
        ]
    )
    assert code == 0
    head = out.read_text().splitlines()[0].split(",")
    assert head[:6] == list(COLUMNS)
    for extra in (
        "tdr_paper_db_per_m",
        "principal_wave_db_per_m",
        "rail_noise_change_db",
        "total_noise_change_db",
        "decay_rate_without_db_per_m",
    ):
        assert extra in head
    rows = read_rows(out)
    assert [r["band_hz"] for r in rows] == ["500", "630", "800"]
    assert float(rows[1]["rail_noise_change_db"]) < -3
    for r in rows:  # three estimates of one track's decay within a factor 2
        dr = float(r["decay_rate_db_per_m"])
        assert 0.5 < float(r["tdr_paper_db_per_m"]) / dr < 2
        assert 0.3 < float(r["principal_wave_db_per_m"]) / dr < 2
    assert png.stat().st_size > 0
    err = capsys.readouterr().err
    assert "rail dominates" in err
    assert "A-weighted change with rail dampers (CNOSSOS-EU" in err
    assert "rail-radiated sound only" in err
    assert "total pass-by rolling noise" in err


def test_model_with_a_bay_in_metres(tmp_path: Path) -> None:
    out = tmp_path / "m.csv"
    assert (
        main(
            [
                "en15461",
                "--model",
                "--bay",
                "0.6",
                "--band-min",
                "1000",
                "--band-max",
                "1000",
                "--lines-per-band",
                "3",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    assert len(read_rows(out)) == 1


# ------------------------------------------------------------------ errors


def _lines(text: str) -> Callable[[Path], Path]:
    def make(path: Path) -> Path:
        path.write_text(text, encoding="utf-8")
        return path

    return make


GOOD = "position_m,frequency_hz,real,imag\n"
TWO = GOOD + "0,100,1,0\n0,110,1,0\n0.15,100,0.9,0\n0.15,110,0.9,0\n"


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            _lines(GOOD + "0.15,100,1,0\n0.3,100,1,0\n"),
            "position 0 m (the response point) is missing",
        ),
        (_lines(GOOD + "0,100,1,0\n0.3,100,1,0\n0.15,100,1,0\n"), "positions must be sorted"),
        (
            _lines(GOOD + "0,100,1,0\n0,110,1,0\n0,100,1,0\n0,110,1,0\n0.15,100,1,0\n"),
            "duplicate position 0 m",
        ),
        (
            _lines(GOOD + "0,100,1,0\n0,110,1,0\n0.15,100,1,0\n0.15,120,1,0\n"),
            "frequency_hz axis at position 0.15 m",
        ),
        (
            _lines(GOOD + "0,100,1,0\n0,110,1,0\n0.15,100,1,0\n"),
            "frequency_hz axis at position 0.15 m",
        ),
        (_lines(TWO.replace("0.9,0\n0.15,110", "nan,0\n0.15,110")), "NaN or infinite"),
        (_lines(TWO.replace("0.9,0\n0.15,110", "0,0\n0.15,110")), "magnitudes must be > 0"),
        (_lines("position_m,band_hz,level\n0,100,1\n0.15,100,-0.5\n"), "level must be a linear"),
        (_lines("position_m,band_hz,level\n0,100,1\n0.15,100,0\n"), "level must be a linear"),
        (_lines("position_m,band_hz,level\n0,101,1\n0.15,101,0.5\n"), "101.0 Hz is not a nominal"),
        (_lines("position_m,frequency_hz,real\n0,100,1\n"), "missing column imag"),
        (
            _lines("position_m,frequency_hz,real,imag,phase\n0,100,1,0,0\n"),
            "unknown column 'phase'",
        ),
        (_lines("x,y\n"), "unknown column 'x'"),
        (_lines(""), "empty file"),
        (_lines(GOOD), "no data rows"),
        (_lines(GOOD + "0,100,one,0\n"), "is not a number"),
        (_lines(GOOD + "0,100,1\n"), "3 fields, the header has 4"),
        (_lines(GOOD + "0,100,1,0\n"), "at least two positions"),
        (_lines(GOOD + "-0.1,100,1,0\n"), "is negative"),
        (_lines(GOOD + "0,110,1,0\n0,100,1,0\n"), "must increase within a position"),
        (lambda p: p.with_name("missing.csv"), "cannot read"),
        (lambda p: p.parent, "cannot read"),
        (lambda p: (p.write_bytes(b"\xff\xfe\x00bad"), p)[1], "cannot read"),
        (_lines(TWO), "no complete one-third-octave band"),
    ],
)
def test_parsing_errors_exit_2_with_one_line_and_no_output(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    make: Callable[[Path], Path],
    message: str,
) -> None:
    data = make(tmp_path / "data.csv")
    out = tmp_path / "out" / "o.csv"
    code = main(["en15461", str(data), "--bay", "0.6", "-o", str(out)])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err
    assert err.count("\n") == 1
    assert not out.exists()
    assert not (tmp_path / "out").exists()  # not even a temporary file


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["en15461"], "give a measurement file DATA.csv or --model"),
        (["en15461", "d.csv", "--model"], "either DATA.csv or --model"),
        (["en15461", "d.csv"], "--bay is required"),
        (["en15461", "d.csv", "--bay", "-1"], "the bay must be a length > 0 m"),
        (["en15461", "d.csv", "--bay", "wide"], "expected short, long or a length"),
        (["en15461", "--model", "--direction", "lateral"], "vertical direction only"),
        (["en15461", "--model", "--band-min", "101"], "not a nominal"),
        (["en15461", "--model", "--band-min", "500", "--band-max", "250"], "is below"),
        (["en15461", "--model", "--without", "x.csv"], "--without goes with DATA.csv"),
        (["en15461", "d.csv", "--bay", "0.6", "--compare-dampers"], "goes with --model"),
        (
            ["en15461", "--model", "--lines-per-band", "0"],
            "--lines-per-band 0 is out of range; accepted: 1 to",
        ),
    ],
)
def test_option_errors_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert err.count("\n") == 1


def test_help_states_where_the_noise_change_holds(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["en15461", "--help"])
    assert exc.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "rail dominates" in text
    assert HEADER in text
    assert "--compare-dampers" in text
