"""Results as data (issue 10 item 11), the public namespace (item 14) and ``python -m
trackdecay`` (item 1): what a new user reaches for first."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import trackdecay as td
from trackdecay import study
from trackdecay.io import read_study, save_dataset
from trackdecay.io.datasets import split_complex, write_netcdf


@pytest.fixture(scope="module")
def track() -> td.Track:
    return td.reference_track(pad="stiff", dampers=True)


def test_receptance_and_wave_field_as_data(track: td.Track) -> None:
    frequency = np.arange(100.0, 1001.0, 100.0)
    r = td.receptance(track, frequency, "midspan")
    ds = r.to_xarray()
    np.testing.assert_array_equal(ds["receptance"].values, r.values)
    np.testing.assert_array_equal(ds["frequency"].values, frequency)
    assert ds["receptance"].attrs["units"] == "m/N"
    assert ds.attrs["position"] == "midspan"
    frame = r.to_dataframe()
    assert frame.index.name == "frequency_hz"
    assert list(frame.columns) == ["real", "imag", "magnitude", "phase_deg"]
    np.testing.assert_array_equal(frame["real"] + 1j * frame["imag"], r.values)
    x = np.linspace(-1.0, 1.0, 5)
    field = td.displacement(track, frequency[:3], x)
    np.testing.assert_array_equal(field.to_xarray()["displacement"].values, field.values)
    long = field.to_dataframe()
    assert long.shape == (3 * 5, 2)
    assert long.index.names == ["frequency_hz", "x_m"]
    np.testing.assert_array_equal(long["real"].to_numpy().reshape(3, 5), field.values.real)


def test_decay_rate_propagation_en15461_and_noise_as_data(track: td.Track) -> None:
    rate = td.track_decay_rate(track, "midspan", partition_extent_bays=8, points_per_band=4)
    ds = rate.to_xarray()
    np.testing.assert_array_equal(ds["tdr"].values, rate.values)
    np.testing.assert_array_equal(ds["band_lower"].values, rate.lower)
    assert ds["tdr"].attrs["units"] == "dB/m"
    frame = rate.to_dataframe()
    assert list(frame.columns) == ["band_lower_hz", "band_upper_hz", "tdr_db_per_m"]
    np.testing.assert_array_equal(frame.index.to_numpy(), rate.band)
    floquet = td.propagation(track, np.arange(100.0, 2001.0, 100.0))
    fds = floquet.to_xarray()
    np.testing.assert_array_equal(fds["mu"].values, floquet.mu)
    np.testing.assert_array_equal(fds["stop_band"].values.astype(bool), floquet.stop_band)
    assert list(floquet.to_dataframe().columns)[:2] == [
        "decay_rate_db_per_m",
        "wavenumber_rad_per_m",
    ]
    en = td.virtual_measurement(track, fmin=200, fmax=1000, lines_per_band=4, side_by_side=True)
    eds = en.to_xarray()
    np.testing.assert_array_equal(eds["decay_rate"].values, en.decay_rate)
    assert eds["band_mean_square"].shape == (en.band.size, en.positions.size)
    assert "tdr_paper_db_per_m" in eds
    eframe = en.to_dataframe()
    assert list(eframe.columns[:5]) == [
        "decay_rate_db_per_m",
        "suitable",
        "far_field_drop_db",
        "iso3095_limit_db_per_m",
        "meets_limit",
    ]
    bare = td.track_decay_rate(
        track.without_dampers(), "midspan", td.third_octave_bands(100, 5000), 8, points_per_band=4
    )
    damped = td.track_decay_rate(
        track, "midspan", td.third_octave_bands(100, 5000), 8, points_per_band=4
    )
    change = td.pass_by_change(bare, damped, speed=100 / 3.6)
    nframe = change.to_dataframe()
    np.testing.assert_array_equal(nframe["total_change"].to_numpy(), change.total_change)
    assert nframe.index.name == "band_hz"


def test_read_study_joins_complex_values(tmp_path: Path) -> None:
    grid = study.ScenarioGrid.from_function(
        {"dampers": ("without", "with")},
        lambda dampers: td.reference_track(dampers=dampers == "with"),
    )
    settings = study.StudySettings(frequency=(100.0, 400.0, 100.0), outputs=("receptance",))
    ds = study.compute_study(grid, settings, progress=False)
    save_dataset(ds, tmp_path / "study.nc")
    back = td.read_study(tmp_path / "study.nc")
    assert back["receptance"].dtype.kind == "c"
    assert "receptance_real" not in back
    np.testing.assert_array_equal(back["receptance"].values, ds["receptance"].values)
    assert back.attrs["settings"] == ds.attrs["settings"]
    assert read_study is td.read_study
    with pytest.raises(FileNotFoundError, match="no study file"):
        td.read_study(tmp_path / "missing.nc")
    (tmp_path / "bad.nc").write_text("not netcdf")
    with pytest.raises(ValueError, match="not a NetCDF-4 study file"):
        td.read_study(tmp_path / "bad.nc")


def test_write_netcdf_writes_the_bytes_of_to_netcdf(tmp_path: Path) -> None:
    """The NetCDF writer that spares Dask's scheduler question writes the file of xarray's
    to_netcdf, byte for byte (complex split, text and integer coordinates, JSON attributes)."""
    grid = study.ScenarioGrid.from_function(
        {"pad": ("soft", "stiff"), "dampers": ("without", "with")},
        lambda pad, dampers: td.reference_track(pad=pad, dampers=dampers == "with"),
    )
    settings = study.StudySettings(
        frequency=(100.0, 2000.0, 10.0), outputs=("receptance", "tdr", "main_frequencies")
    )
    ds = split_complex(study.compute_study(grid, settings, progress=False))
    ds = ds.assign_coords(count=("pad", np.array([3, 4], dtype=np.int32)))
    ds.to_netcdf(tmp_path / "xarray.nc", engine="h5netcdf")
    write_netcdf(ds, tmp_path / "ours.nc")
    assert (tmp_path / "ours.nc").read_bytes() == (tmp_path / "xarray.nc").read_bytes()


def test_the_namespace_is_the_documented_api() -> None:
    """dir(trackdecay) lists __all__: no 'annotations', no modules picked up on the way."""
    assert dir(td) == sorted(td.__all__)
    assert "annotations" not in vars(td)
    assert "PackageNotFoundError" not in vars(td)
    assert "read_study" in td.__all__


def test_python_m_trackdecay_runs_the_command_line() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "trackdecay", "--version"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0
    assert done.stdout.startswith("trackdecay ")
