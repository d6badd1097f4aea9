"""Reproducers of the adversarial review (issue 11; issue 10 item 4, issue 15 item 3, issue 17
item 4): wrong numbers at the edges, output files, resources, interrupted and corrupted runs.

Each test is one class of mishandled cases, with the cases it tries as parameters or
hypothesis examples. The commands are run in-process through ``trackdecay.cli.main``: a user
error is exit status 2 with one line on stderr and nothing written.
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import math
import os
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import trackdecay as td
from trackdecay import config, units
from trackdecay.cli import main
from trackdecay.en15461 import from_transfer_function, position_grid
from trackdecay.presets import HALF_SLEEPER, RAIL_49, SOFT_PAD, TAMPED_BALLAST

SUPPORT = td.Support(SOFT_PAD, HALF_SLEEPER, TAMPED_BALLAST)


def user_error(capsys: pytest.CaptureFixture[str], argv: list[str], match: str) -> str:
    """Run ``argv``; assert exit 2, one line on stderr containing ``match``; return it."""
    capsys.readouterr()
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1, err
    assert match in err, err
    return err


def rows(path: Path) -> list[list[str]]:
    return [line.split(",") for line in path.read_text().splitlines()]


# ============================================================================================
# Item 4: EN 15461 numerics and flags


def decaying_field(
    frequency: np.ndarray, positions: np.ndarray, rate: np.ndarray | float
) -> np.ndarray:
    """|A(x, f)|^2 = exp(-DR(f) x / 4.343): a single wave of decay rate ``rate`` [dB/m]."""
    dr = np.broadcast_to(np.asarray(rate, dtype=float), frequency.shape)
    return np.exp(-dr[:, None] * positions[None, :] / (2 * 4.3429448190325175)) * (1 + 0.2j)


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e150, 1e-150, 1.0])
def test_en15461_scaled_data_give_the_same_decay_rate(scale: float) -> None:
    """Data in any unit (scaled by 1e300 or 1e-300) give the decay rate of the unscaled data
    (1e-12 relative): no NaN, no 'band levels must be > 0'."""
    f = np.arange(90.0, 5600.0, 4.0)
    x = position_grid(0.6)
    a = decaying_field(f, x, 0.5 + f / 2000)
    reference = from_transfer_function(f, a, x).decay_rate
    scaled = from_transfer_function(f, a * scale, x).decay_rate
    assert np.all(np.isfinite(scaled))
    np.testing.assert_allclose(scaled, reference, rtol=1e-12)


def test_en15461_scaled_csv_through_the_command(tmp_path: Path) -> None:
    """The same through the CSV reader and the command: 1e300-scaled data, finite output."""
    f = np.arange(280.0, 1130.0, 2.0)
    x = position_grid(0.6)
    a = decaying_field(f, x, 2.0) * 1e300
    lines = ["position_m,frequency_hz,real,imag"]
    for j, xj in enumerate(x):
        lines += [
            f"{xj:.6g},{fi:g},{v.real:.17g},{v.imag:.17g}" for fi, v in zip(f, a[:, j], strict=True)
        ]
    data = tmp_path / "big.csv"
    data.write_text("\n".join(lines) + "\n")
    out = tmp_path / "o.csv"
    assert main(["en15461", str(data), "--bay", "0.6", "-o", str(out)]) == 0
    rates = [float(r[1]) for r in rows(out)[1:]]
    assert rates
    np.testing.assert_allclose(rates, 2.0, rtol=0.02)


@pytest.mark.parametrize("coarse", [2.0, 4.0, 8.0])
def test_en15461_non_uniform_lines_integrate_over_their_spacing(coarse: float) -> None:
    """Fine lines (0.25 Hz) in the lower half of the 315 Hz band, coarse ones above, while the
    decay rate rises 1 -> 10 dB/m across the band: the band decay rate is within 2 % of that
    of uniform 0.25 Hz lines, and at least 3 times closer than the plain mean of the lines
    (which weighted the fine half 8-32 times as much: 5-10 % off)."""
    from trackdecay.en15461 import physics

    low, high = 281.838, 354.813
    x = position_grid(0.6)

    def rate(f: np.ndarray) -> np.ndarray:
        return 1 + 9 * (f - low) / (high - low)

    uniform = np.arange(low + 0.125, high, 0.25)
    middle = 0.5 * (low + high)
    mixed = np.concatenate([uniform[uniform < middle], np.arange(middle + 1, high, coarse)])
    field = decaying_field(mixed, x, rate(mixed))
    ref = from_transfer_function(
        uniform, decaying_field(uniform, x, rate(uniform)), x, fmin=315, fmax=315
    ).decay_rate[0]
    got = from_transfer_function(mixed, field, x, fmin=315, fmax=315)
    assert got.band.tolist() == [315.0]
    plain = physics.decay_rate(np.mean(np.abs(field) ** 2, axis=0)[None, :], x)[0]
    error, plain_error = abs(got.decay_rate[0] / ref - 1), abs(plain / ref - 1)
    assert error < 0.02
    assert error < plain_error / 3


@pytest.mark.parametrize("bay", ["0.001", "50", "0.05", "2.5"])
def test_en15461_model_bay_range(capsys: pytest.CaptureFixture[str], bay: str) -> None:
    """--model --bay in m obeys the plausible-bay range of the measured data (0.1-2 m)."""
    user_error(capsys, ["en15461", "--model", "--bay", bay], "--bay")


def test_en15461_rail_spectrum_needs_a_comparison(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """--rail-spectrum without --without / --compare-dampers was silently ignored."""
    spectrum = tmp_path / "s.csv"
    spectrum.write_text("band_hz,level_db\n100,0\n")
    user_error(capsys, ["en15461", "--model", "--rail-spectrum", str(spectrum)], "--rail-spectrum")


STUDY_WITH_DAMPER = """
[track]
pad = "soft"
damper = "reference"
"""


def test_en15461_config_with_compare_dampers(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """--config with --compare-dampers used to blame a --dampers flag nobody gave: with a
    damper in the file it works; without one the message names the file's track.damper."""
    with_damper = tmp_path / "d.toml"
    with_damper.write_text(STUDY_WITH_DAMPER)
    out = tmp_path / "o.csv"
    argv = [
        "en15461",
        "--model",
        "--config",
        str(with_damper),
        "--compare-dampers",
        "--band-min",
        "500",
        "--band-max",
        "800",
        "--lines-per-band",
        "2",
    ]
    assert main([*argv, "-o", str(out)]) == 0
    assert "rail_noise_change_db" in rows(out)[0]
    bare = tmp_path / "b.toml"
    bare.write_text('[track]\npad = "soft"\n')
    argv[3] = str(bare)
    err = user_error(capsys, argv, "track.damper")
    assert "--dampers" not in err


@pytest.mark.parametrize("lines", ["100000000", "20000", "0", "-3"])
def test_en15461_lines_per_band_limit(capsys: pytest.CaptureFixture[str], lines: str) -> None:
    """--lines-per-band 1e8 ran out of memory; now one set of limits (at most 200000 lines)."""
    user_error(capsys, ["en15461", "--model", "--lines-per-band", lines], "--lines-per-band")


def test_en15461_total_and_rail_only_change_on_one_spectrum(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Issue 17 item 4: --compare-dampers gives the rail-only and the total pass-by change,
    both the A-weighted numbers of one NoiseChange (one stated CNOSSOS-EU spectrum), and the
    per-band total column equals NoiseChange.total_change in those bands."""
    out = tmp_path / "o.csv"
    argv = [
        "en15461",
        "--model",
        "--compare-dampers",
        "--band-min",
        "400",
        "--band-max",
        "1600",
        "--lines-per-band",
        "2",
        "--speed",
        "80 km/h",
        "-o",
        str(out),
    ]
    assert main(argv) == 0
    err = capsys.readouterr().err
    table = rows(out)
    head = table[0]
    without = np.array([float(r[head.index("decay_rate_without_db_per_m")]) for r in table[1:]])
    with_ = np.array([float(r[head.index("decay_rate_db_per_m")]) for r in table[1:]])
    band = np.array([float(r[0]) for r in table[1:]])
    noise = td.pass_by_change(without, with_, speed=80 / 3.6, band=band)
    total = [float(r[head.index("total_noise_change_db")]) for r in table[1:]]
    np.testing.assert_allclose(total, noise.total_change[noise.treated], atol=1e-4)
    assert f"rail-radiated sound only {noise.a_weighted_rail_change:+.1f} dB" in err
    assert f"total pass-by rolling noise {noise.a_weighted_total_change:+.1f} dB" in err
    assert "80 km/h" in err


# ============================================================================================
# Item 5: absurd magnitudes


VALID_FIELDS = {
    "RailPad.stiffness": lambda v: td.RailPad(v, 0.25),
    "Ballast.stiffness": lambda v: td.Ballast(v, 0.6),
    "Sleeper.mass": lambda v: td.Sleeper(v),
    "Track.sleeper_bay": lambda v: td.Track(RAIL_49, SUPPORT, v),
    "DamperStage.mass": lambda v: td.DamperStage(v, 1e7),
    "DamperStage.stiffness": lambda v: td.DamperStage(2.0, v),
    "Rail.youngs_modulus": lambda v: td.Rail(v, 81e9, 7850, 62.9e-4, 1816e-8, 0.4),
    "Rail.shear_modulus": lambda v: td.Rail(210e9, v, 7850, 62.9e-4, 1816e-8, 0.4),
    "Rail.density": lambda v: td.Rail(210e9, 81e9, v, 62.9e-4, 1816e-8, 0.4),
    "Rail.area": lambda v: td.Rail(210e9, 81e9, 7850, v, 1816e-8, 0.4),
    "Rail.second_moment": lambda v: td.Rail(210e9, 81e9, 7850, 62.9e-4, v, 0.4),
}


@given(
    key=st.sampled_from(sorted(VALID_FIELDS)),
    exponent=st.floats(1.0, 300.0),
    above=st.booleans(),
)
def test_values_beyond_the_valid_range_are_refused(key: str, exponent: float, above: bool) -> None:
    """Every model field refuses values 10**exponent beyond its valid range (1e308, 1e-300
    included) with one ValueError naming the field and the range."""
    rule = units.PLAUSIBLE[key]
    value = rule.valid_high * 10**exponent if above else rule.valid_low / 10**exponent
    if not math.isfinite(value) or value == 0:
        value = 1e308 if above else 1e-300
    with pytest.raises(ValueError, match=rf"{key} = .* is out of range; accepted"):
        VALID_FIELDS[key](value)


#: Corners of the valid box that matter most to the equations, with the reference track.
EXTREMES = [
    ("pad", {"stiffness": 1.0}),
    ("pad", {"stiffness": 1e13}),
    ("ballast", {"stiffness": 1.0}),
    ("ballast", {"stiffness": 1e13}),
    ("sleeper", {"mass": 1e-2}),
    ("sleeper", {"mass": 1e6}),
    ("rail", {"density": 100.0}),
    ("rail", {"density": 1e5}),
    ("rail", {"youngs_modulus": 1e8, "shear_modulus": 4e7}),
    ("rail", {"youngs_modulus": 1e13, "shear_modulus": 5e12}),
    ("rail", {"area": 1e-5, "second_moment": 1e-10}),
    ("rail", {"area": 1.0, "second_moment": 0.1}),
    ("bay", {"bay": 1e-3}),
    ("bay", {"bay": 10.0}),
]


@pytest.mark.filterwarnings("ignore::trackdecay.units.PlausibilityWarning")
@pytest.mark.parametrize(("part", "change"), EXTREMES)
def test_tracks_at_the_valid_bounds_give_finite_passive_receptances(
    part: str, change: dict[str, float]
) -> None:
    """At the bounds of the valid ranges the receptance stays finite and passive (Im <= 0)
    from 10 Hz to 5 kHz: the ranges are where the equations still hold numbers."""
    track = td.reference_track()
    rail, support = track.rail, track.support
    bay = track.sleeper_bay
    if part == "rail":
        rail = dataclasses.replace(rail, **change)
    elif part == "bay":
        bay = change["bay"]
    elif part == "pad":
        support = td.Support(
            td.RailPad(change["stiffness"], 0.25), support.sleeper, support.ballast
        )
    elif part == "ballast":
        support = td.Support(support.pad, support.sleeper, td.Ballast(change["stiffness"], 0.6))
    else:
        support = td.Support(support.pad, td.Sleeper(change["mass"]), support.ballast)
    f = np.array([10.0, 100.0, 1000.0, 5000.0])
    values = td.receptance(td.Track(rail, support, bay), f).values
    assert np.all(np.isfinite(values))
    assert np.all(values.imag <= 1e-12 * np.abs(values))


@pytest.mark.parametrize(
    ("table", "key"),
    [
        ("pad = { stiffness = 1e308, loss_factor = 0.25 }", "track.pad.stiffness"),
        ('ballast = { stiffness = "1e308 N/m", loss_factor = 0.6 }', "track.ballast.stiffness"),
        ("sleeper = { mass = 1e308 }", "track.sleeper.mass"),
        ('rail = { preset = "49kg", density = 1e308 }', "track.rail.density"),
        ('rail = { preset = "49kg", youngs_modulus = 1e-300 }', "track.rail.youngs_modulus"),
        ('rail = { preset = "49kg", shear_modulus = "1e-300 Pa" }', "track.rail.shear_modulus"),
        ('rail = { preset = "49kg", second_moment = "1816 m^4" }', "track.rail.second_moment"),
        ('damper = { preset = "reference", stages = [{ mass = 1e308 }, {}] }', "mass"),
    ],
)
def test_study_files_refuse_absurd_magnitudes(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, table: str, key: str
) -> None:
    """A study file with 1e308 stiffness/mass/density or 1e-300 moduli: exit 2, one line
    naming the key (was: NaN tables, numpy warnings, exit 0)."""
    study = tmp_path / "s.toml"
    study.write_text(f"[track]\n{table}\n")
    user_error(capsys, ["receptance", "--config", str(study), "--fmax", "100"], key)


# ============================================================================================
# Item 6: output targets that are not regular files


def test_output_through_a_symbolic_link_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """-o naming a link (to a file, or dangling) is refused, also with --force; the link and
    its target stay as they were (os.replace used to turn the link into a plain file, and a
    dangling link was overwritten without --force)."""
    target = tmp_path / "target.csv"
    target.write_text("keep\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    dangling = tmp_path / "dangling.csv"
    dangling.symlink_to(tmp_path / "nowhere.csv")
    argv = ["receptance", "--fmin", "100", "--fmax", "110", "--df", "5"]
    user_error(capsys, [*argv, "-o", str(link), "--force"], "symbolic link")
    user_error(capsys, [*argv, "-o", str(dangling)], "symbolic link to nothing")
    figure = tmp_path / "figure.png"
    figure.symlink_to(tmp_path / "nowhere.png")
    user_error(capsys, [*argv, "-o", "-", "--plot", str(figure)], "--plot")
    assert link.is_symlink()
    assert target.read_text() == "keep\n"
    assert dangling.is_symlink()
    assert not (tmp_path / "nowhere.csv").exists()


@pytest.mark.parametrize("command", ["receptance", "tdr", "dispersion", "damper", "en15461"])
def test_output_to_a_fifo_or_device_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, command: str
) -> None:
    """-o naming a pipe (or a link to a character device) with --force: refused, the pipe
    and the device untouched (as root a rename would have replaced /dev/null)."""
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    extra = ["--model"] if command == "en15461" else []
    user_error(capsys, [command, *extra, "-o", str(fifo), "--force"], "not a regular file")
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    device = tmp_path / "null.csv"
    device.symlink_to(os.devnull)
    user_error(capsys, [command, *extra, "-o", str(device), "--force"], "symbolic link")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


# ============================================================================================
# Item 7: unwritable folders, all-or-nothing outputs


def _unwritable(tmp_path: Path) -> Path:
    """A folder nobody can write in: /proc refuses new files even to root."""
    if os.geteuid() == 0:
        return Path("/proc")
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    return folder


@pytest.mark.parametrize(
    "argv",
    [
        ["receptance", "--fmax", "100"],
        ["tdr"],
        ["waves"],
        ["dispersion", "--fmax", "100"],
        ["damper", "--fmax", "100"],
        ["frequencies"],
        ["en15461", "--model"],
    ],
)
def test_unwritable_output_folder_is_found_before_computing(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
) -> None:
    """-o in a folder that cannot be written: exit 2 before computing (was: exit 1 after)."""
    import trackdecay.response

    def refuse(*args: object, **kwargs: object) -> None:
        raise AssertionError("computed before checking the output")

    monkeypatch.setattr(trackdecay.response, "displacement", refuse)
    folder = _unwritable(tmp_path)
    user_error(capsys, [*argv, "-o", str(folder / "x.csv")], "cannot write in")


@pytest.mark.parametrize("command", ["receptance", "tdr", "waves", "damper", "en15461"])
def test_failed_plot_leaves_no_data_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, command: str
) -> None:
    """A figure that fails to save: neither -o nor --plot appears (was: the data file was
    written), and no temporary file is left."""
    import matplotlib.figure

    def broken(self: object, *args: object, **kwargs: object) -> None:
        raise RuntimeError("disk full")

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken)
    out, png = tmp_path / "x.csv", tmp_path / "x.png"
    argv = {
        "receptance": ["receptance", "--fmin", "100", "--fmax", "110", "--df", "5"],
        "tdr": ["tdr", "--band-min", "500", "--band-max", "630", "--points-per-band", "2"],
        "waves": ["waves", "--points", "11"],
        "damper": ["damper", "--fmin", "100", "--fmax", "110"],
        "en15461": [
            "en15461",
            "--model",
            "--band-min",
            "500",
            "--band-max",
            "630",
            "--lines-per-band",
            "2",
        ],
    }[command]
    assert main([*argv, "-o", str(out), "--plot", str(png)]) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_plot_without_matplotlib_is_refused_before_computing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """--plot without matplotlib: exit 2 first, no CSV (was: the CSV, then a failure)."""
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "matplotlib" else real(name)
    )
    out = tmp_path / "x.csv"
    user_error(
        capsys,
        ["receptance", "--fmax", "100", "-o", str(out), "--plot", str(tmp_path / "x.png")],
        "matplotlib",
    )
    assert not out.exists()


# ============================================================================================
# Item 8: a file where a folder should be


@pytest.mark.parametrize(
    "argv",
    [
        ["init", "{f}/x.toml"],
        ["paper", "--quick", "-o", "{f}/sub"],
        ["receptance", "-o", "{f}/x.csv"],
        ["run", "{study}", "-o", "{f}/sub"],
        ["noise", "--with", "{study}", "-o", "{f}/sub"],
        ["fit", "{study}", "--tdr", "{study}", "-o", "{f}/deeper/sub"],
    ],
)
def test_a_file_in_the_way_is_named(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str]
) -> None:
    """``init afile/x.toml`` gave FileExistsError (exit 1); ``paper -o afile/sub`` 'File
    exists': now exit 2 saying that 'afile' is not a folder."""
    afile = tmp_path / "afile"
    afile.write_text("a file\n")
    study = tmp_path / "s.toml"
    study.write_text("[track]\n")
    args = [a.format(f=afile, study=study) for a in argv]
    user_error(capsys, args, f"{str(afile)!r} is not a folder")


# ============================================================================================
# Items 9 and 10: resources and one set of limits


@pytest.mark.parametrize(
    ("argv", "setting"),
    [
        (["receptance", "--method", "truncated", "--n-supports", "100000"], "--n-supports"),
        (["receptance", "--method", "truncated", "--n-supports", "30000"], "--n-supports"),
        (["tdr", "--extent-bays", "999.97", "--points-per-band", "1000"], "--points-per-band"),
        (["waves", "--points", "100001", "--frequency", *map(str, range(10, 2010))], "--points"),
    ],
)
def test_memory_estimated_before_computing(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    argv: list[str],
    setting: str,
) -> None:
    """Settings that ran out of memory (74.5 GiB, 6.7 GiB, 20.9 GiB) are refused first with
    one line naming the setting and the estimate (limit 2 GiB here)."""
    monkeypatch.setenv("TRACKDECAY_MEMORY_LIMIT", "2 GiB")
    err = user_error(capsys, argv, setting)
    assert "needs about" in err
    assert "GiB" in err


def test_large_work_is_computed_in_pieces(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Under a small memory limit the field is computed in frequency (or band) pieces with
    the same numbers as in one go (2000 waves frequencies no longer need 20.9 GiB)."""
    freqs = [str(f) for f in np.arange(50.0, 1250.0, 4.0)]
    runs = {
        "receptance": ["receptance", "--fmin", "10", "--fmax", "2500", "--df", "0.25"],
        "waves": ["waves", "--points", "41", "--frequency", *freqs],
        "tdr": ["tdr", "--points-per-band", "4", "--extent-bays", "40.02"],
    }
    for name, argv in runs.items():
        monkeypatch.delenv("TRACKDECAY_MEMORY_LIMIT", raising=False)
        whole = tmp_path / f"{name}-whole.csv"
        assert main([*argv, "-o", str(whole)]) == 0
        monkeypatch.setenv("TRACKDECAY_MEMORY_LIMIT", "8 MiB")
        pieces = tmp_path / f"{name}-pieces.csv"
        assert main([*argv, "-o", str(pieces)]) == 0
        a, b = rows(whole), rows(pieces)
        assert a[0] == b[0]
        np.testing.assert_allclose(
            np.array([r[-1] for r in a[1:]], dtype=float),
            np.array([r[-1] for r in b[1:]], dtype=float),
            rtol=1e-9,
            err_msg=name,
        )


def test_memory_limit_variable_is_checked(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("TRACKDECAY_MEMORY_LIMIT", "lots")
    user_error(capsys, ["receptance", "--fmax", "100"], "TRACKDECAY_MEMORY_LIMIT")


@pytest.mark.parametrize(
    "argv",
    [
        ["receptance", "--fmax", "1e6"],
        ["dispersion", "--fmax", "25000"],
        ["waves", "--frequency", "1e6"],
        ["waves", "--free", "--frequency", "20001"],
        ["en15461", "--model", "--band-max", "25000"],
        ["tdr", "--band-max", "25000"],
    ],
)
def test_one_set_of_frequency_limits_commands(
    capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    """Frequencies beyond 20 kHz are refused by every command (waves accepted 1 MHz)."""
    user_error(capsys, argv, "")


@pytest.mark.parametrize(
    "study",
    [
        'frequency = { min = "10 Hz", max = "1 MHz", step = "10 Hz" }',
        'waves = { frequencies = ["1 MHz"] }',
        'waves = { free_frequency = "25 kHz" }',
        'tdr = { max = "25000 Hz" }',
    ],
)
def test_one_set_of_frequency_limits_study_files(study: str) -> None:
    """... and by study files."""
    with pytest.raises(td.errors.UserError, match=r"out of range|not a nominal|accepted"):
        config.loads(f"[study]\n{study}\n")


# ============================================================================================
# Items 12-14, issue 10 item 4: run folders


SMALL = """
[track]
pad = ["soft", "stiff"]
[study]
name = "robustness"
outputs = ["receptance", "tdr"]
positions = ["midspan"]
frequency = { min = "100 Hz", max = "300 Hz", step = "50 Hz" }
tdr = { min = "500 Hz", max = "630 Hz", points_per_band = 2, extent_bays = 8 }
"""


@pytest.fixture
def study_file(tmp_path: Path) -> Path:
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return path


def run(study: Path, out: Path, *extra: str) -> int:
    return main(["run", str(study), "-o", str(out), "--no-report", "--no-progress", *extra])


def load_results(out: Path) -> dict[str, np.ndarray]:
    from trackdecay.io import load_dataset

    ds = load_dataset(out / "results.nc")
    return {name: ds[name].values for name in ("receptance", "tdr")}


@pytest.mark.parametrize(
    "damage",
    ["truncate results.nc", "empty results.nc", "truncate csv", "remove csv", "garble study"],
)
def test_damaged_outputs_are_rebuilt_from_the_cache(
    capsys: pytest.CaptureFixture[str], study_file: Path, tmp_path: Path, damage: str
) -> None:
    """A truncated or empty results.nc (was: 'cannot write', or exit 1 with an xarray
    message), a truncated CSV (was: 'up to date') or a removed one: the rerun rebuilds them
    from the cache, computing nothing, with the numbers of the first run."""
    out = tmp_path / "out"
    assert run(study_file, out) == 0
    first = load_results(out)
    csv = out / "csv" / "tdr.csv"
    good_csv = csv.read_bytes()
    target = {"results.nc": out / "results.nc", "csv": csv, "study": out / "study.toml"}
    path = next(v for k, v in target.items() if k in damage)
    if damage.startswith("truncate"):
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    elif damage.startswith("empty"):
        path.write_bytes(b"")
    elif damage.startswith("remove"):
        path.unlink()
    else:
        path.write_text("garbled\n")
    capsys.readouterr()
    assert run(study_file, out) == 0
    said = capsys.readouterr().out
    assert "up to date" not in said
    assert "0 computations done" in said
    again = load_results(out)
    for name in first:
        np.testing.assert_array_equal(again[name], first[name])
    assert csv.read_bytes() == good_csv


@pytest.mark.parametrize("damage", ["swap", "truncate", "garble", "manifest"])
def test_damaged_cache_is_recomputed(
    capsys: pytest.CaptureFixture[str], study_file: Path, tmp_path: Path, damage: str
) -> None:
    """Swapped cache files (was: wrong results silently), a truncated or garbled one, a
    damaged manifest: the rerun recomputes what cannot be trusted and gives the numbers of
    a fresh run."""
    out = tmp_path / "out"
    assert run(study_file, out) == 0
    first = load_results(out)
    cached = sorted(p for p in (out / "cache").iterdir() if not p.name.startswith("."))
    assert len(cached) == 2
    if damage == "swap":
        a, b = (p.read_bytes() for p in cached)
        cached[0].write_bytes(b)
        cached[1].write_bytes(a)
    elif damage == "truncate":
        cached[0].write_bytes(cached[0].read_bytes()[:100])
    elif damage == "garble":
        data = bytearray(cached[0].read_bytes())
        data[len(data) // 2] ^= 0xFF
        cached[0].write_bytes(bytes(data))
    else:
        (out / "trackdecay-run.json").write_text("{not json")
    (out / "results.nc").unlink()  # force a rebuild of the outputs
    capsys.readouterr()
    assert run(study_file, out) == 0
    said = capsys.readouterr().out
    if damage != "manifest":
        assert f"{2 if damage == 'swap' else 1} computation" in said
    again = load_results(out)
    for name in first:
        np.testing.assert_array_equal(again[name], first[name])


def test_manifest_records_checksums(study_file: Path, tmp_path: Path) -> None:
    """The manifest names the study file and holds the SHA-256 of every output and cache
    file, which match the files."""
    import hashlib

    out = tmp_path / "out"
    assert run(study_file, out) == 0
    manifest = json.loads((out / "trackdecay-run.json").read_text())
    assert manifest["study_file"] == str(study_file.resolve())
    files = manifest["files"]
    assert {"results.nc", "study.toml", "csv/tdr.csv"} <= set(files)
    for name, digest in files.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest
    assert len(manifest["cache"]) == 2


def test_a_second_run_on_a_locked_folder_is_refused(
    capsys: pytest.CaptureFixture[str], study_file: Path, tmp_path: Path
) -> None:
    """Two concurrent runs on one folder both computed everything: while one holds the
    folder's lock, a second is refused (exit 2, one line); once released it runs."""
    out = tmp_path / "out"
    out.mkdir()
    with (out / ".lock").open("a+") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        user_error(
            capsys,
            ["run", str(study_file), "-o", str(out), "--no-report", "--no-progress"],
            "being written by another",
        )
        assert not (out / "results.nc").exists()
        fcntl.flock(handle, fcntl.LOCK_UN)
    assert run(study_file, out) == 0


def test_concurrent_runs_compute_once(study_file: Path, tmp_path: Path) -> None:
    """Two real processes on one folder: one computes, the other is refused or finds the
    folder up to date; the results are complete either way."""
    out = tmp_path / "out"
    argv = [
        sys.executable,
        "-m",
        "trackdecay.cli",
        "run",
        str(study_file),
        "-o",
        str(out),
        "--no-report",
        "--no-progress",
    ]
    procs = [
        subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for _ in range(2)
    ]
    results = []
    for proc in procs:
        said, err = proc.communicate(timeout=600)
        results.append((proc.returncode, said, err))
    codes = sorted(code for code, _, _ in results)
    assert codes in ([0, 0], [0, 2]), results
    computed = sum("2 computations done" in said for _, said, _ in results)
    assert computed == 1, results
    assert load_results(out)["tdr"].shape[0] == 2


def test_another_study_file_is_refused_without_force(
    capsys: pytest.CaptureFixture[str], study_file: Path, tmp_path: Path
) -> None:
    """Issue 10 item 4: a folder made by another study file is refused (it silently
    replaced its results); with --force it is replaced; the same file, edited, updates in
    place."""
    out = tmp_path / "out"
    assert run(study_file, out) == 0
    other = tmp_path / "other.toml"
    other.write_text(SMALL.replace('"robustness"', '"other"'))
    err = user_error(
        capsys,
        ["run", str(other), "-o", str(out), "--no-report", "--no-progress"],
        "holds the results of another study file",
    )
    assert str(study_file.resolve()) in err
    assert run(other, out, "--force") == 0
    assert json.loads((out / "trackdecay-run.json").read_text())["study_file"] == str(
        other.resolve()
    )
    other.write_text(SMALL.replace('["soft", "stiff"]', '["soft"]'))  # edited: in place
    assert run(other, out) == 0
    assert load_results(out)["tdr"].shape[0] == 1


@pytest.mark.parametrize(
    "text",
    [
        '[study]\nname = "a\\u0000b"\n',
        '[track]\npad = [{ preset = "soft", label = "x\\u0000" }, "stiff"]\n',
        '[track]\nname = "esc\\u001b[31m"\n',
        '[track]\nrail = { preset = "49kg", name = "tab\\u0007bell" }\n',
        '[track]\n"key\\u0000" = 1\n',
    ],
)
def test_control_characters_are_refused_before_any_folder(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, text: str
) -> None:
    """A NUL (or another control character) in a name or grid label: exit 2 naming the key
    and no folder (was: exit 1 and a half-made folder)."""
    study = tmp_path / "nul.toml"
    study.write_text(text)
    out = tmp_path / "out"
    user_error(capsys, ["run", str(study), "-o", str(out)], "control character")
    assert not out.exists()


@pytest.mark.parametrize("text", ['[study]\nname = "bom"\n', "", '[track]\npad = "stiff"\n'])
def test_byte_order_mark_is_accepted(tmp_path: Path, text: str) -> None:
    """A UTF-8 BOM (Windows editors) was 'malformed TOML' without saying why."""
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert config.load(path) == config.loads(text)


def test_long_grid_gets_a_time_notice(
    study_file: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """4096 scenarios ran 35 min without a word: after the first scenario the runner says how
    long the rest will take (threshold lowered to 0 s here)."""
    from trackdecay import runner

    monkeypatch.setattr(runner, "TIME_NOTICE_SECONDS", 0.0)
    said: list[str] = []
    runner.run_study(
        config.load(study_file), tmp_path / "out", progress=False, report=False, notice=said.append
    )
    assert len(said) == 1
    assert "1 more scenario to compute, about" in said[0]


def test_time_notice_is_not_timed_on_the_first_scenario(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """--workers 1 said 'about 3 min (1.3 s each)' for a 5 s run: the first scenario also
    pays the lazy imports of its outputs (scipy.signal: seconds). With three scenarios the
    notice is timed on the second (the first made 2 s slower here)."""
    import re
    import time

    from trackdecay import runner
    from trackdecay import study as engine

    real, calls = engine.compute_arrays, []

    def slow_first(*args: object, **kwargs: object) -> engine.StudyArrays:
        calls.append(1)
        if len(calls) == 1:
            time.sleep(2.0)
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(engine, "compute_arrays", slow_first)
    monkeypatch.setattr(runner, "TIME_NOTICE_SECONDS", 0.0)
    said: list[str] = []
    study = config.loads(SMALL.replace('["soft", "stiff"]', '["soft", "stiff", "cnossos-medium"]'))
    runner.run_study(study, tmp_path / "out", progress=False, report=False, notice=said.append)
    assert len(said) == 1
    assert "1 more scenario to compute" in said[0]
    each = float(re.search(r"\(([0-9.e+-]+) s each", said[0]).group(1))  # type: ignore[union-attr]
    assert each < 1.0


def test_study_too_large_for_memory_is_refused_before_any_folder(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A study file whose TDR band needs more memory than the limit: exit 2 first."""
    monkeypatch.setenv("TRACKDECAY_MEMORY_LIMIT", "1 GiB")
    study = tmp_path / "big.toml"
    study.write_text(
        '[study]\noutputs = ["tdr"]\ntdr = { points_per_band = 1000, extent_bays = 999.97 }\n'
    )
    out = tmp_path / "out"
    user_error(capsys, ["run", str(study), "-o", str(out)], "study.tdr")
    assert not out.exists()


# ============================================================================================
# Issue 15 item 3: the command line starts without the heavy libraries


def test_parser_builds_without_heavy_imports() -> None:
    """Building the parser (what --help needs) and importing trackdecay load neither scipy,
    xarray, pandas nor matplotlib."""
    code = textwrap.dedent(
        """
        import sys
        import trackdecay
        light = [m for m in ("scipy", "xarray", "pandas", "matplotlib") if m in sys.modules]
        from trackdecay.cli import build_parser
        build_parser()
        heavy = [m for m in ("scipy", "xarray", "pandas", "matplotlib") if m in sys.modules]
        print(light, heavy)
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[] []"


# ============================================================================================
# Issue 11 item 3: a position far from the origin is refused by the command line


@pytest.mark.parametrize("position", ["1e17", "-2e6", "1e308"])
def test_far_position_is_refused_before_computing(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, position: str
) -> None:
    out = tmp_path / "t.csv"
    message = user_error(capsys, ["tdr", f"--position={position}", "-o", str(out)], "--position")
    assert f"'{position}' is out of range" in message
    assert "[-1e+06, 1e+06] m" in message
    assert not out.exists()
