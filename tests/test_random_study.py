"""Monte Carlo studies end to end: [study.random] in study files, the tasks of realisations,
the Zarr store (resume), statistics, and the same numbers on a real Dask LocalCluster.

Layer 3: wiring, files and reproducibility. The numbers themselves are checked in
test_random_zone.py and test_irregular_*.py.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from trackdecay import config, runner
from trackdecay.cli import main
from trackdecay.errors import UserError
from trackdecay.io import load_dataset
from trackdecay.scaleout import SerialExecutor, executor

RANDOM = """
[track]
pad = "soft"
[study]
outputs = ["receptance", "tdr", "random"]
positions = ["midspan", "above_sleeper"]
frequency = { min = "200 Hz", max = "2000 Hz", step = "50 Hz" }
tdr = { min = "250 Hz", max = "1000 Hz", points_per_band = 2, extent_bays = 8 }
[study.random]
realisations = 9
seed = 7
bays = 10
force_bays = [3, 5]
realisations_per_task = 2
hanging_sleeper = 0.05
spacing = { distribution = "normal", std = "8 %" }
pad.stiffness = { distribution = "lognormal", std = "20 %" }
ballast.loss_factor = { distribution = "uniform", mean = 0.6, std = 0.05 }
"""

GRID = """
[track]
pad = ["soft", "stiff"]
ballast = ["tamped", "settled"]
[study]
outputs = ["receptance", "tdr"]
positions = ["midspan"]
frequency = { min = "100 Hz", max = "2000 Hz", step = "50 Hz" }
tdr = { min = "250 Hz", max = "1000 Hz", points_per_band = 2, extent_bays = 8 }
"""


def _arrays(ds: xr.Dataset) -> dict[str, np.ndarray]:
    return {name: ds[name].values for name in sorted(ds.data_vars)}


def _same(a: xr.Dataset, b: xr.Dataset) -> None:
    left, right = _arrays(a), _arrays(b)
    assert left.keys() == right.keys()
    for name in left:
        assert np.array_equal(left[name], right[name], equal_nan=True), name


# -- study files -----------------------------------------------------------------------------


def test_random_table_round_trips() -> None:
    study = config.loads(RANDOM)
    random = study.settings.random
    assert random is not None
    assert study.settings.outputs[-1] == "random"
    assert random.force_bays == (3, 5)
    assert random.zone.n_bays == 10
    assert random.zone.spacing is not None
    assert random.zone.spacing.relative
    assert random.zone.ballast_loss_factor is not None
    assert random.zone.ballast_loss_factor.mean == 0.6
    again = config.loads(config.dumps(study))
    assert again.settings == study.settings


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            ('outputs = ["receptance", "tdr", "random"]', 'outputs = ["receptance"]'),
            "does not list",
        ),
        (('"lognormal", std = "20 %"', '"normal", std = "30 MN/m"'), "or the lognormal"),
        (("bays = 10", "bays = 0"), "study.random.bays"),
        (("force_bays = [3, 5]", "force_bays = [3, 10]"), "force_bays[1]"),
        (("hanging_sleeper = 0.05", "hanging_sleeper = 1.5"), "hanging_sleeper"),
        (('distribution = "normal"', 'distribution = "normall"'), "did you mean 'normal'"),
        (("seed = 7", "sed = 7"), "did you mean 'seed'"),
    ],
)
def test_bad_random_tables_are_refused(change: tuple[str, str], message: str) -> None:
    with pytest.raises(UserError) as info:
        config.loads(RANDOM.replace(*change))
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_random_output_needs_its_table() -> None:
    text = '[study]\noutputs = ["receptance", "random"]\n'
    with pytest.raises(UserError, match=r"no \[study.random\] table"):
        config.loads(text)
    plain = config.loads("[track]\n")
    assert "random" not in plain.settings.outputs
    assert plain.settings.random is None


# -- runs ------------------------------------------------------------------------------------


def test_seeded_study_reproduces_bit_for_bit(tmp_path: Path) -> None:
    study = config.loads(RANDOM)
    first = runner.run_study(study, tmp_path / "a", progress=False, report=False)
    second = runner.run_study(study, tmp_path / "b", progress=False, report=False)
    _same(first.dataset, second.dataset)
    ds = load_dataset(tmp_path / "a" / "results.nc")
    _same(ds, first.dataset)
    # every realisation with its index and seed; the statistics beside the regular track
    assert list(ds["sample"].values) == list(range(9))
    assert set(ds["sample_seed"].values) == {7}
    assert list(ds["percentile"].values) == [5.0, 50.0, 95.0]
    assert list(ds["force_bay"].values) == [3, 5]
    assert "receptance" in ds
    assert "tdr" in ds
    magnitude = np.abs(ds["random_receptance"].values)
    axis = ds["random_receptance"].get_axis_num("sample")
    expected = np.percentile(magnitude, [5, 50, 95], axis=axis)
    assert np.array_equal(ds["random_receptance_percentile"].values, expected)
    assert np.allclose(ds["random_tdr_mean"].values, ds["random_tdr"].mean("sample").values)
    settings = json.loads(ds.attrs["settings"])
    assert settings["random"]["samples"] is None
    assert settings["random"]["seed"] == 7
    # another seed draws other tracks
    other = config.loads(RANDOM.replace("seed = 7", "seed = 8"))
    third = runner.run_study(other, tmp_path / "c", progress=False, report=False).dataset
    assert not np.array_equal(third["random_tdr"].values, ds["random_tdr"].values)


def test_interrupted_run_resumes_from_the_zarr_store(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """5 tasks of realisations (2, 2, 2, 2, 1) and one of the regular track: interrupted
    after 3 tasks, the re-run computes the other 3 and reads the 3 finished ones."""
    study = config.loads(RANDOM)
    tasks = runner.plan(study)
    assert [t.chunk for t in tasks] == [False] + [True] * 5
    real = runner.compute_task
    calls = {"n": 0}

    def flaky(task: runner.Task, title: str) -> xr.Dataset:
        calls["n"] += 1
        if calls["n"] == 4:
            raise KeyboardInterrupt
        return real(task, title)

    monkeypatch.setattr(runner, "compute_task", flaky)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        runner.run_study(study, out, progress=False, report=False)
    groups = sorted(p.name for p in (out / runner.SAMPLES).iterdir() if p.is_dir())
    assert len(groups) == 2  # the regular track's task went to the NetCDF cache
    assert not any(name.startswith(".") for name in groups)  # no temporary group left
    assert not (out / "results.nc").exists()
    ds = xr.open_zarr(out / runner.SAMPLES, group=groups[0], consolidated=False)
    assert ds["random_receptance"].sizes["sample"] == 2
    monkeypatch.setattr(runner, "compute_task", real)
    resumed = runner.run_study(study, out, progress=False, report=False)
    assert (resumed.computed, resumed.reused) == (3, 3)
    fresh = runner.run_study(study, tmp_path / "fresh", progress=False, report=False)
    _same(resumed.dataset, fresh.dataset)
    again = runner.run_study(study, out, progress=False, report=False, force=True)
    assert (again.computed, again.reused) == (0, 6)
    # two more realisations: the tasks 0-1 .. 6-7 and the regular track's are reused
    grown = config.loads(RANDOM.replace("realisations = 9", "realisations = 11"))
    more = runner.run_study(grown, out, progress=False, report=False)
    assert (more.computed, more.reused) == (2, 5)
    assert more.dataset.sizes["sample"] == 11
    assert np.array_equal(
        more.dataset["random_tdr"].isel(sample=slice(0, 9)).values,
        resumed.dataset["random_tdr"].values,
    )


def test_report_draws_the_percentile_bands(tmp_path: Path) -> None:
    study = config.loads(RANDOM.replace("realisations = 9", "realisations = 3"))
    runner.run_study(study, tmp_path / "run", progress=False, report=True)
    figures = tmp_path / "run" / "report" / "figures"
    assert (figures / "random_receptance.png").is_file()
    assert (figures / "random_tdr.png").is_file()
    page = (tmp_path / "run" / "report" / "index.md").read_text("utf-8")
    assert "3 random tracks" in page
    assert "regular track in black" in page
    csv = sorted(p.name for p in (tmp_path / "run" / "csv").iterdir())
    assert "random_tdr_percentile.csv" in csv
    assert "random_receptance.csv" not in csv


# -- executors -------------------------------------------------------------------------------


def test_executor_choice_and_bad_options() -> None:
    assert isinstance(executor(1), SerialExecutor)
    assert isinstance(executor("auto", n_tasks=3), SerialExecutor)
    with pytest.raises(UserError, match="--workers"):
        executor(0)
    with pytest.raises(UserError, match="exclude each other"):
        executor(2, scheduler="tcp://127.0.0.1:1")


def test_cli_refuses_bad_workers(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    study = tmp_path / "s.toml"
    study.write_text(GRID, encoding="utf-8")
    assert main(["run", str(study), "-o", str(tmp_path / "o"), "--workers", "none"]) == 2
    assert "'none' is not 'auto' or an integer" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A real dask.distributed LocalCluster: 2 worker processes on loopback."""
    distributed = pytest.importorskip("distributed")
    import logging

    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        host="127.0.0.1",
        silence_logs=logging.ERROR,
    ) as local:
        yield local.scheduler_address


def test_local_cluster_gives_the_numbers_of_the_serial_run(tmp_path: Path, cluster: str) -> None:
    """A Monte Carlo study and an ordinary grid (issue 15's scenarios in parallel) on 2 Dask
    workers: the same numbers, bit for bit, as in this process."""
    small_random = RANDOM.replace("realisations = 9", "realisations = 4")
    small_grid = GRID.replace('ballast = ["tamped", "settled"]\n', "")
    for text in (small_random, small_grid):
        study = config.loads(text)
        serial = runner.run_study(study, tmp_path / "serial", progress=False, report=False)
        on_dask = runner.run_study(
            study, tmp_path / "dask", progress=False, report=False, scheduler=cluster
        )
        assert on_dask.computed == len(runner.plan(study))
        _same(serial.dataset, on_dask.dataset)
        # the cluster's results are stored like the local ones: a serial re-run reuses them
        again = runner.run_study(study, tmp_path / "dask", progress=False, report=False, force=True)
        assert again.computed == 0
        for folder in ("serial", "dask"):
            import shutil

            shutil.rmtree(tmp_path / folder)
