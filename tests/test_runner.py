"""The study runner (trackdecay.runner): grid -> cache -> Dataset, NetCDF, CSV, report.

Layer 3: checked for wiring, files and reuse. Numbers are compared with a direct call of the
layer-2 function they come from, to 1e-12 relative (the same computation, stored and read
back through NetCDF).
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import trackdecay
from trackdecay import config, runner
from trackdecay.errors import UserError

SMALL = """
[track]
pad = ["soft", "stiff"]
damper = ["none", "reference"]
[study]
name = "runner test"
outputs = ["receptance", "damper"]
positions = ["midspan"]
frequency = { min = "100 Hz", max = "300 Hz", step = "50 Hz" }
"""


def test_dataset_dims_follow_the_report() -> None:
    """The reference grid's dims are the report's; unvaried components get length-one dims."""
    dims, coords = config.loads(config.example_config()).dataset_dims()
    assert dims == ("pad", "ballast", "bay", "dampers")
    assert coords[0] == ("soft", "tamped", 0.544, "without")
    assert coords[-1] == ("stiff", "settled", 0.595, "with")
    dims, coords = config.loads(SMALL).dataset_dims()
    assert dims == ("pad", "dampers", "ballast", "bay")
    assert coords[1] == ("soft", "with", "tamped", 0.544)
    text = '[track]\npad = { preset = "soft", stiffness = ["60 MN/m", "90 MN/m"] }\n'
    dims, coords = config.loads(text).dataset_dims()
    assert dims == ("pad", "ballast", "bay", "dampers")
    assert [c[0] for c in coords] == [60e6, 90e6]


def test_run_study_files_values_and_reuse(tmp_path: Path) -> None:
    study = config.loads(SMALL)
    out = tmp_path / "run"
    result = runner.run_study(study, out, progress=False, report=False)
    assert (result.computed, result.reused, result.up_to_date) == (5, 0, False)  # 4 + damper
    ds = result.dataset
    assert ds["receptance"].dims == ("pad", "ballast", "bay", "dampers", "position", "frequency")
    assert ds["receptance"].shape == (2, 1, 1, 2, 1, 5)
    assert list(ds["dampers"].values) == ["without", "with"]
    assert ds["damper_transfer"].dims == ("damping", "stage", "frequency")
    # the stored numbers are the layer-2 function's (1e-12 relative)
    track = study.scenarios[3].track  # stiff pad, with dampers
    direct = trackdecay.receptance(track, study.settings.frequency_grid(), "midspan").values
    stored = xr.load_dataset(out / "results.nc", engine="h5netcdf")
    value = (stored["receptance_real"] + 1j * stored["receptance_imag"]).sel(
        pad="stiff", dampers="with"
    )
    np.testing.assert_allclose(value.values.ravel(), direct, rtol=1e-12)
    # tidy CSV, one row per point
    table = pd.read_csv(out / "csv" / "receptance.csv")
    assert list(table.columns[:6]) == [
        "pad",
        "ballast",
        "bay_m",
        "dampers",
        "position",
        "frequency",
    ]
    assert len(table) == 4 * 5
    assert set(json.loads((out / runner.MANIFEST).read_text())) >= {"run_key", "files"}
    assert len(list((out / runner.CACHE).glob(f"*{runner.CACHE_SUFFIX}"))) == 5
    again = config.loads(config.dumps(study))  # the resolved study.toml is the same study
    assert config.loads((out / "study.toml").read_text()) == again

    # unchanged: nothing is redone
    second = runner.run_study(study, out, progress=False, report=False)
    assert second.up_to_date
    assert second.computed == 0

    # one more pad: only its two scenarios are computed (the damper task is unchanged)
    grown = config.loads(
        SMALL.replace('["soft", "stiff"]', '["soft", "stiff", "soft2"]').replace(
            '"soft2"', '{ preset = "soft", stiffness = "90 MN/m", label = "medium" }'
        )
    )
    third = runner.run_study(grown, out, progress=False, report=False)
    assert (third.computed, third.reused) == (2, 5)
    assert list(third.dataset["pad"].values) == ["soft", "stiff", "medium"]


def test_interrupted_run_keeps_finished_scenarios(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from trackdecay import study as engine

    real = engine.compute_arrays
    calls = {"n": 0}

    def flaky(*args: object, **kwargs: object) -> engine.StudyArrays:
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(engine, "compute_arrays", flaky)
    study = config.loads(SMALL)
    out = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt):
        runner.run_study(study, out, progress=False, report=False)
    cached = sorted((out / runner.CACHE).iterdir())
    assert len(cached) == 2  # the two finished scenarios, and no temporary file
    assert all(p.suffix == runner.CACHE_SUFFIX and not p.name.startswith(".") for p in cached)
    assert not (out / "results.nc").exists()
    monkeypatch.setattr(engine, "compute_arrays", real)
    # a damaged cache file is recomputed, not fatal
    cached[0].write_bytes(b"not a cache file")
    result = runner.run_study(study, out, progress=False, report=False)
    assert (result.computed, result.reused) == (4, 1)


def test_report_is_written(tmp_path: Path) -> None:
    """The HTML report of `trackdecay paper`, for a user's grid."""
    study = config.loads(
        SMALL.replace('outputs = ["receptance", "damper"]', 'outputs = ["receptance"]')
    )
    result = runner.run_study(study, tmp_path / "run", progress=False, report=True)
    index = tmp_path / "run" / "report" / "index.html"
    assert index.stat().st_size > 1000
    assert "runner test" in index.read_text(encoding="utf-8")
    assert any(p.parts[0] == "report" and p.suffix == ".png" for p in result.files)


def test_foreign_folder_is_refused(tmp_path: Path) -> None:
    (tmp_path / "mine.txt").write_text("keep me")
    with pytest.raises(UserError, match="not written by 'trackdecay run'; use --force"):
        runner.run_study(config.loads(SMALL), tmp_path, progress=False, report=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.txt"]


def test_run_of_the_init_file_equals_the_paper_engine(tmp_path: Path) -> None:
    """`trackdecay run` of `trackdecay init`'s file (on a sub-grid with coarse settings) gives
    the Dataset of `trackdecay paper`'s engine, variable by variable, to 1e-12 relative."""
    from trackdecay.study import StudySettings, compute_study, reference_grid

    text = config.example_config()
    text = text.replace('ballast = ["tamped", "settled"]', 'ballast = "settled"')
    text = text.replace('bay = ["short", "long"]', 'bay = "long"')
    text = text.replace('step = "1 Hz"', 'step = "5 Hz"').replace(
        'max = "2500 Hz"', 'max = "600 Hz"'
    )
    text = re.sub(r"points_per_band = \d+", "points_per_band = 2", text)
    text = re.sub(r"extent_bays = \d+", "extent_bays = 8", text)
    text = re.sub(r"frequencies = \[[^]]*\]", 'frequencies = ["110 Hz", "1135 Hz"]', text)
    study = config.loads(text)
    assert study.shape == (2, 2)
    ours = runner.run_study(study, tmp_path / "run", progress=False, report=False).dataset
    settings = StudySettings(
        frequency=(10.0, 600.0, 5.0),
        points_per_band=2,
        partition_extent_bays=8,
        wave_frequencies=(110.0, 1135.0),
    )
    grid = reference_grid(ballasts=("settled",), bays=(0.595,))
    theirs = compute_study(grid, settings, progress=False)
    assert set(ours.data_vars) == set(theirs.data_vars)
    for name in theirs.data_vars:
        a, b = ours[name], theirs[name]
        assert a.dims == b.dims, name
        a = a.sel({d: b[d].values for d in b.dims if d in grid.dims})
        np.testing.assert_allclose(a.values, b.values, rtol=1e-12, atol=0, err_msg=str(name))
    for attr in ("damper_natural_frequencies_hz", "grid_dims"):
        assert json.loads(ours.attrs[attr]) == json.loads(theirs.attrs[attr]), attr

    def unnamed(records: list[dict]) -> list[str]:  # the report's parameter tables' input
        return sorted(
            json.dumps({**r, "track": {**r["track"], "name": ""}}, sort_keys=True) for r in records
        )

    scenarios = [json.loads(ds.attrs["scenarios"]) for ds in (ours, theirs)]
    assert unnamed(scenarios[0]) == unnamed(scenarios[1])
    assert len(json.loads(ours.attrs["tracks"])) == 4


def test_positions_given_as_distances(tmp_path: Path) -> None:
    """study.positions accepts a distance from a support ("136 mm" or 0.4 m): the run's
    receptance and TDR there equal the layer-2 functions at that x (1e-12), the coordinate is
    the label "0.136 m", damped extrema (named positions only) are NaN there, and the study
    file round-trips."""
    text = (
        SMALL.replace('positions = ["midspan"]', 'positions = ["midspan", "136 mm", 0.4]')
        .replace(
            'outputs = ["receptance", "damper"]', 'outputs = ["receptance", "tdr", "frequencies"]'
        )
        .replace('step = "50 Hz"', 'step = "2 Hz"')
        .replace('min = "100 Hz"', 'min = "10 Hz"')
    )
    study = config.loads(text)
    assert study.settings.positions == ("midspan", "0.136 m", "0.4 m")
    assert config.loads(config.dumps(study)) == study
    result = runner.run_study(study, tmp_path / "run", progress=False, report=False)
    ds = result.dataset
    assert list(ds["position"].values) == ["midspan", "0.136 m", "0.4 m"]
    track = study.scenarios[0].track
    direct = trackdecay.receptance(track, study.settings.frequency_grid(), 0.136).values
    got = ds["receptance"].isel(pad=0, ballast=0, bay=0, dampers=0).sel(position="0.136 m")
    np.testing.assert_allclose(got.values, direct, rtol=1e-12)
    tdr = trackdecay.track_decay_rate(track, 0.4)
    got_tdr = ds["tdr"].isel(pad=0, ballast=0, bay=0, dampers=0).sel(position="0.4 m")
    np.testing.assert_allclose(got_tdr.values, tdr.values, rtol=1e-9)
    damped = ds["damped_main_frequency"]
    assert np.all(np.isnan(damped.sel(position="0.4 m").values))
    assert np.isfinite(damped.sel(position="midspan").values).any()
    with pytest.raises(UserError, match=r"study.positions\[0\].*did you mean 'midspan'"):
        config.loads(SMALL.replace('positions = ["midspan"]', 'positions = ["midspan_"]'))
    with pytest.raises(UserError, match=r"study.positions\[0\] = '5 kg'.*distance"):
        config.loads(SMALL.replace('positions = ["midspan"]', 'positions = ["5 kg"]'))


def test_progress_bar_is_silent_when_stderr_is_not_a_terminal(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Review: the tqdm bar filled a log file with carriage-return lines (tqdm disable=None)."""
    study = config.loads(SMALL)
    runner.run_study(study, tmp_path / "run", progress=True, report=False)
    captured = capsys.readouterr()
    assert "scenario" not in captured.err
    assert "\r" not in captured.err
    assert "%|" not in captured.err


def test_auto_workers_keep_a_quick_grid_in_this_process(tmp_path: Path) -> None:
    """workers="auto" times the first task here and starts no cluster for a grid whose
    other tasks take less than AUTO_MIN_SECONDS (a cluster's start-up would dominate)."""
    from trackdecay.scaleout import AUTO_MIN_TASKS

    pads = ", ".join(f'"{60 + 30 * j} MN/m"' for j in range(AUTO_MIN_TASKS))
    study = config.loads(
        SMALL.replace(
            'pad = ["soft", "stiff"]', f"pad = {{ stiffness = [{pads}], loss_factor = 0.25 }}"
        )
        .replace('damper = ["none", "reference"]\n', "")
        .replace('outputs = ["receptance", "damper"]', 'outputs = ["receptance"]')
    )
    result = runner.run_study(study, tmp_path / "out", progress=False, report=False, workers="auto")
    assert result.computed == AUTO_MIN_TASKS
    # in this process or on forked ones, as the machine's speed decides; never a cluster
    assert not result.executor.startswith("Dask"), result.executor


def test_auto_executor_policy(monkeypatch: pytest.MonkeyPatch) -> None:
    """workers="auto" on two cores: serial below PROCESS_MIN_SECONDS of work, forked
    processes up to AUTO_MIN_SECONDS, a local Dask cluster beyond (given enough tasks)."""
    from trackdecay import scaleout

    made: list[str] = []

    class Fake:
        def __init__(self, kind: str) -> None:
            made.append(kind)

    monkeypatch.setattr(scaleout.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(scaleout, "fork_available", lambda: True)
    monkeypatch.setattr(scaleout, "dask_available", lambda: True)
    monkeypatch.setattr(scaleout, "ProcessExecutor", lambda n: Fake(f"processes {n}"))
    monkeypatch.setattr(scaleout, "DaskExecutor", lambda workers: Fake(f"dask {workers}"))
    n = scaleout.AUTO_MIN_TASKS
    quick = 0.5 * scaleout.PROCESS_MIN_SECONDS / n
    middle = 0.5 * (scaleout.PROCESS_MIN_SECONDS + scaleout.AUTO_MIN_SECONDS) / n
    long = 2 * scaleout.AUTO_MIN_SECONDS / n
    assert isinstance(scaleout.auto_executor(n, quick), scaleout.SerialExecutor)
    assert made == []
    scaleout.auto_executor(n, middle)
    scaleout.auto_executor(n, long)
    assert made == ["processes 2", "dask 2"]
    monkeypatch.setattr(scaleout.os, "cpu_count", lambda: 1)
    assert isinstance(scaleout.auto_executor(n, long), scaleout.SerialExecutor)


GRID_OUTPUTS = """
[track]
pad = ["soft", "stiff"]
damper = ["none", "reference"]
ballast = { stiffness = ["40 MN/m", "80 MN/m"], loss_factor = 0.6 }
[study]
outputs = ["receptance", "tdr", "frequencies", "regimes", "damper"]
positions = ["midspan", "0.1 m"]
frequency = { min = "100 Hz", max = "1300 Hz", step = "20 Hz" }
tdr = { points_per_band = 4, extent_bays = 8 }
"""


def test_grid_is_stacked_as_combine_nested_does(monkeypatch: pytest.MonkeyPatch) -> None:
    """The scenarios' Datasets stacked with numpy give xarray.combine_nested's grid: the same
    variables, dims, dtypes, values and attributes; a piece of another layout falls back."""
    study = config.loads(GRID_OUTPUTS)
    tasks = runner.plan(study)
    results = {t.key: runner.compute_task(t, "t") for t in tasks}
    per = [results[t.key] for t in tasks if not t.shared]
    dims = tasks[0].dims
    assert runner._stack_grid(per, dims, study.grid_shape(dims)) is not None
    fast = runner.combine(study, tasks, results, "t")
    monkeypatch.setattr(runner, "_stack_grid", lambda *args: None)
    nested = runner.combine(study, tasks, results, "t")
    xr.testing.assert_identical(fast, nested)
    assert list(fast.variables) == list(nested.variables)
    assert all(fast[n].dtype == nested[n].dtype for n in fast.variables)
    monkeypatch.undo()
    first = per[0]
    other = [dataclasses.replace(first, data={"receptance": first.data["receptance"]}), *per[1:]]
    assert runner._stack_grid(other, dims, study.grid_shape(dims)) is None


def test_arrays_are_the_datasets_bit_for_bit() -> None:
    """A task's arrays (the engine's result without xarray) are the variables of the Dataset
    xarray builds from the engine's items: the same cache file, byte for byte, and the same
    Dataset back; every output of the registry."""
    from trackdecay.io.cache import dump_cache
    from trackdecay.study import StudyRun
    from trackdecay.study.engine import study_attrs
    from trackdecay.study.outputs import selected

    study = config.loads(GRID_OUTPUTS.replace('"damper"]', '"damper", "waves", "propagation"]'))
    tasks = runner.plan(study)
    assert {o for t in tasks for o in t.settings.outputs} >= {"tdr", "waves", "damper"}
    for task in tasks:
        run = StudyRun.start(task.grid(), task.settings)
        for output in selected(task.settings.outputs):
            output.compute(run)
        made = xr.Dataset(run.data, coords=run.coords, attrs=study_attrs(run, "t"))
        arrays = runner.compute_task(task, "t")
        assert dump_cache(arrays, task.key) == dump_cache(made, task.key)
        xr.testing.assert_identical(arrays.to_dataset(), made)
        assert list(arrays.to_dataset().variables) == list(made.variables)


TDR_GRID = """
[track]
pad = { stiffness = ["60 MN/m", "90 MN/m", "120 MN/m"], loss_factor = 0.25 }
ballast = { stiffness = ["40 MN/m", "80 MN/m"], loss_factor = 0.6 }
[study]
outputs = ["tdr", "receptance"]
frequency = { min = "100 Hz", max = "1300 Hz", step = "20 Hz" }
tdr = { points_per_band = 4, extent_bays = 8 }
"""


def _forked(monkeypatch: pytest.MonkeyPatch) -> None:
    """workers="auto" forks worker processes for any grid (its threshold lowered to 0 s)."""
    import os

    from trackdecay import scaleout

    if (os.cpu_count() or 1) < 2 or not scaleout.fork_available():
        pytest.skip("forked workers need two cores and fork()")
    monkeypatch.setattr(scaleout, "PROCESS_MIN_SECONDS", 0.0)


def _children_gone() -> bool:
    import multiprocessing
    import time

    deadline = time.monotonic() + 10
    while multiprocessing.active_children() and time.monotonic() < deadline:
        time.sleep(0.05)
    return not multiprocessing.active_children()


def test_forked_workers_give_the_numbers_of_the_serial_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A grid computed on forked worker processes: the Dataset and every cache file are the
    serial run's, bit for bit."""
    study = config.loads(TDR_GRID)
    serial = runner.run_study(study, tmp_path / "serial", progress=False, report=False)
    _forked(monkeypatch)
    steps: list[int] = []
    forked = runner.run_study(
        study,
        tmp_path / "forked",
        progress=lambda done, total, label: steps.append(done),
        report=False,
        workers="auto",
    )
    assert forked.executor == "2 local processes"
    assert forked.computed == len(runner.plan(study)) == 6
    assert steps == [1, 2, 3, 4, 5, 6]  # the bar counts every task as it comes back
    xr.testing.assert_identical(serial.dataset, forked.dataset)
    for name in ("tdr", "receptance"):
        assert np.array_equal(serial.dataset[name].values, forked.dataset[name].values)
    manifests = [
        json.loads((tmp_path / d / runner.MANIFEST).read_text()) for d in ("serial", "forked")
    ]
    assert manifests[0]["cache"] == manifests[1]["cache"]  # the same bytes in every cache file
    assert _children_gone()


def test_a_failing_scenario_on_a_worker_is_raised_here(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A scenario that fails on a forked worker: its error is raised in this process (the
    command line prints it on one line, exit status 1), the workers are gone, the finished
    scenarios are kept whole and nothing else is written."""
    from trackdecay import study as engine
    from trackdecay.cli import main

    real = engine.compute_arrays

    def failing(grid, *args: object, **kwargs: object) -> engine.StudyArrays:  # type: ignore[no-untyped-def]
        if grid.coords["pad"] == (120e6,) and grid.coords["ballast"] == (80e6,):
            raise ValueError("scenario pad=120 MN/m, ballast=80 MN/m failed")
        return real(grid, *args, **kwargs)  # type: ignore[arg-type]

    _forked(monkeypatch)
    monkeypatch.setattr(engine, "compute_arrays", failing)  # inherited by the forked workers
    path = tmp_path / "grid.toml"
    path.write_text(TDR_GRID, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["run", str(path), "-o", str(out), "--no-report", "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "trackdecay failed: ValueError: scenario pad=120 MN/m, ballast=80 MN/m failed" in err
    assert err.count("\n") == 1
    assert _children_gone()
    cached = list((out / runner.CACHE).iterdir())
    assert 2 <= len(cached) <= 5
    assert all(p.suffix == runner.CACHE_SUFFIX and not p.name.startswith(".") for p in cached)
    assert not (out / "results.nc").exists()
    monkeypatch.setattr(engine, "compute_arrays", real)
    again = runner.run_study(config.loads(TDR_GRID), out, progress=False, report=False)
    assert (again.computed, again.reused) == (6 - len(cached), len(cached))


def test_interrupt_stops_the_forked_workers(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C (or SIGTERM, raised as an exception) while the workers compute: they are
    stopped at once, every finished scenario is kept whole, the folder is free again."""
    _forked(monkeypatch)

    def interrupt(done: int, total: int, label: str) -> None:
        if done == 3:
            raise KeyboardInterrupt

    study = config.loads(TDR_GRID)
    out = tmp_path / "out"
    with pytest.raises(KeyboardInterrupt):
        runner.run_study(study, out, progress=interrupt, report=False, workers="auto")
    assert _children_gone()
    cached = list((out / runner.CACHE).iterdir())
    assert len(cached) == 3
    assert all(p.suffix == runner.CACHE_SUFFIX and not p.name.startswith(".") for p in cached)
    again = runner.run_study(study, out, progress=False, report=False)
    assert (again.computed, again.reused) == (3, 3)


def test_run_command_imports_no_other_array_library(tmp_path: Path) -> None:
    """trackdecay run (a fresh process) imports neither dask.array nor pint nor scipy (xarray
    would, at its first check for their arrays: over a second of start-up) nor
    dask.distributed (xarray's to_netcdf would, to choose a lock: a third of a second), and
    writes the numbers of a run in this process, where they are imported."""
    import subprocess
    import sys
    import textwrap

    path = tmp_path / "grid.toml"
    path.write_text(TDR_GRID, encoding="utf-8")
    code = textwrap.dedent(
        f"""
        import sys
        from trackdecay.cli import main
        status = main(["run", {str(path)!r}, "-o", {str(tmp_path / "cli")!r}, "--no-report",
                       "--no-progress", "--workers", "1"])
        print(status, [m for m in ("dask.array", "pint", "scipy", "distributed")
                       if m in sys.modules])
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    assert done.stdout.split("\n")[-2] == "0 []"
    here = runner.run_study(
        config.load(path),
        tmp_path / "api",
        progress=False,
        report=False,
        title="Track decay study: grid.toml",  # the command's title
    )
    written = xr.load_dataset(tmp_path / "cli" / "results.nc", engine="h5netcdf")
    xr.testing.assert_identical(written, xr.load_dataset(tmp_path / "api" / "results.nc"))
    assert np.array_equal(written["tdr"].values, here.dataset["tdr"].values)
