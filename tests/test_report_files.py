"""The report's files and page: figure workers that die with their parent, temporaries of a
killed run removed (never a live run's), a page with contents and section links, no progress
bars in a log file. Sources: issue 11 item 11, issue 10 items 8 and 12."""

from __future__ import annotations

import functools
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

import trackdecay as td
from trackdecay import study
from trackdecay.progress import ProgressBar
from trackdecay.report import _is_locked, _RunLock, remove_stale_temporaries, write_report
from trackdecay.scaleout import ProcessExecutor, fork_available, stop_signals_held

KILLED_RUN = """
import sys
from trackdecay import study
from trackdecay.report import write_report
ds = study.compute_study(study.reference_grid(), study.StudySettings.quick(), progress=False)
write_report(ds, sys.argv[1], progress=False)
"""


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc (Linux)")
def test_sigkill_leaves_no_worker_and_the_next_run_cleans_up(tmp_path: Path) -> None:
    """SIGKILL during the figures: the forked workers exit by themselves; the temporary
    folder left behind is removed by the next report into the same folder."""
    out = tmp_path / "report"
    proc = subprocess.Popen([sys.executable, "-c", KILLED_RUN, str(out)])
    workers: list[int] = []
    deadline = time.monotonic() + 240
    try:
        while time.monotonic() < deadline and proc.poll() is None:
            temporaries = list(tmp_path.glob(".report.*.tmp"))
            workers = _children(proc.pid)
            if temporaries and len(workers) >= 1 and any((temporaries[0] / "figures").iterdir()):
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the report finished before it could be killed"
        assert workers
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), "a figure worker outlived its parent"
    left = list(tmp_path.glob(".report.*.tmp"))
    assert left, "the killed run should have left its temporary folder"
    # the kernel may drop a dead process's lock a moment after it became a zombie (tens of
    # milliseconds on a loaded machine)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(
        _is_locked(p.with_name(p.name + ".lock")) for p in left
    ):
        time.sleep(0.02)
    assert remove_stale_temporaries(out) == [p.resolve() for p in left]
    assert not list(tmp_path.glob(".report.*"))


def test_a_live_runs_temporaries_are_left_alone(tmp_path: Path) -> None:
    out = tmp_path / "report"
    live = tmp_path / ".report.live.tmp"
    live.mkdir()
    lock = _RunLock(live)
    legacy_old = tmp_path / ".report.legacy.tmp"  # no lock file, an older version's
    legacy_old.mkdir()
    os.utime(legacy_old, (time.time() - 7200, time.time() - 7200))
    legacy_new = tmp_path / ".report.fresh.tmp"
    legacy_new.mkdir()
    other = tmp_path / ".another.x.tmp"  # another output folder's
    other.mkdir()
    try:
        removed = remove_stale_temporaries(out)
        assert removed == [legacy_old.resolve()]
        assert live.is_dir()
        assert legacy_new.is_dir()
        assert other.is_dir()
    finally:
        lock.release()
    # released: the lock file is gone, and a fresh folder without one stays for an hour
    assert remove_stale_temporaries(out) == []
    assert live.is_dir()


def _dampers_study(outputs: tuple[str, ...]) -> Any:
    """A small coarse study of the reference track without and with dampers."""
    grid = study.ScenarioGrid.from_function(
        {"dampers": ("without", "with")},
        lambda dampers: td.reference_track(dampers=dampers == "with"),
    )
    settings = study.StudySettings(
        frequency=(50.0, 1500.0, 25.0),
        band_min=400.0,
        band_max=1000.0,
        partition_extent_bays=8,
        points_per_band=2,
        outputs=outputs,
    )
    return study.compute_study(grid, settings, progress=False)


@pytest.fixture(scope="module")
def small_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    ds = _dampers_study(("receptance", "tdr", "main_frequencies"))
    out = tmp_path_factory.mktemp("nav") / "report"
    write_report(ds, out, progress=False)
    return out


def test_page_has_contents_and_section_links(small_report: Path) -> None:
    """Issue 10 item 12: a table of contents linking every section, table and figure; every
    link lands on exactly one anchor; every section links back to the contents."""
    page = (small_report / "index.html").read_text()
    nav = re.search(r'<nav id="contents".*?</nav>', page, re.S)
    assert nav
    links = re.findall(r'href="#([^"]+)"', nav.group(0))
    ids = re.findall(r'id="([^"]+)"', page)
    assert len(ids) == len(set(ids))
    for anchor in links:
        assert anchor in ids, anchor
    for needed in ("summary", "tables", "figures", "choices", "table-damper_effect"):
        assert needed in links
    figure_ids = re.findall(r'<figure id="([^"]+)"', page)
    assert figure_ids
    assert all(f in links for f in figure_ids)
    assert page.count('href="#contents"') >= 5
    md = (small_report / "index.md").read_text()
    assert "## Contents" in md
    assert "- [Tables](#tables)" in md
    css = (small_report / "index.html").read_text()
    assert "@media (max-width: 760px)" in css


def test_progress_bar_writes_nothing_into_a_log_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 10 item 8: with standard error in a file (``2>err.txt``) no bar is drawn: the
    ``run`` and ``paper`` commands and the report share this bar."""
    log = tmp_path / "err.txt"
    with open(log, "w") as handle:
        monkeypatch.setattr(sys, "stderr", handle)
        with ProgressBar(3, True, unit="scenario", desc="study") as bar:
            for k in range(3):
                bar.step(f"step {k}")
    assert log.read_text() == ""


def test_run_command_with_stderr_in_a_file_writes_no_bar(tmp_path: Path) -> None:
    study_file = tmp_path / "small.toml"
    study_file.write_text(
        '[track]\npad = ["soft", "stiff"]\n[study]\noutputs = ["receptance"]\n'
        'positions = ["midspan"]\nfrequency = { min = "100 Hz", max = "300 Hz", step = "50 Hz" }\n'
    )
    err = tmp_path / "err.txt"
    with open(err, "w") as handle:
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "trackdecay",
                "run",
                str(study_file),
                "-o",
                str(tmp_path / "o"),
                "--no-report",
            ],
            stderr=handle,
            stdout=subprocess.DEVNULL,
            check=False,
            timeout=300,
        )
    assert done.returncode == 0
    text = err.read_text()
    assert "\r" not in text
    assert "%|" not in text


def test_workers_started_before_the_study_write_the_same_report(tmp_path: Path) -> None:
    """Issue 15 item 2: figure workers started before the Dataset exists (by a caller, to
    overlap their start-up with its computation) are sent it and
    write the same files, byte for byte, as the workers write_report forks itself; they exit
    when closed."""
    from trackdecay.report import FigureWorkers

    with FigureWorkers(processes=2) as workers:
        assert workers.pool is not None
        pids = set(workers.pool._processes)  # started at once, before the Dataset
        assert len(pids) == 2
        ds = _dampers_study(("receptance", "tdr", "support_stiffness"))
        early = write_report(ds, tmp_path / "early", progress=False, workers=workers)
        again = write_report(ds, tmp_path / "again", progress=False, workers=workers)
    assert all(not _alive(pid) for pid in pids)
    own = write_report(ds, tmp_path / "own", progress=False)
    assert sorted(early) == sorted(own) == sorted(again)
    figures = [p for p in own if p.suffix in (".png", ".csv") and p.parts[0] != "tables"]
    assert any(p.suffix == ".png" for p in figures)
    for rel in figures:
        reference = (tmp_path / "own" / rel).read_bytes()
        assert (tmp_path / "early" / rel).read_bytes() == reference, rel
        assert (tmp_path / "again" / rel).read_bytes() == reference, rel


def _fails_on_three(value: int) -> int:
    if value == 3:
        raise ValueError("task 3 failed")
    return value * value


def _small_study() -> tuple[study.ScenarioGrid, study.StudySettings]:
    grid = study.ScenarioGrid.from_function(
        {"pad": ("soft", "stiff"), "dampers": ("without", "with")},
        lambda pad, dampers: td.reference_track(pad=pad, dampers=dampers == "with"),
    )
    settings = study.StudySettings(
        frequency=(50.0, 1500.0, 25.0),
        band_min=400.0,
        band_max=1000.0,
        partition_extent_bays=8,
        points_per_band=2,
    )
    return grid, settings


def _same_bits(a: Any, b: Any) -> None:
    assert list(a.variables) == list(b.variables)
    for name in a.variables:
        assert a[name].dims == b[name].dims, name
        assert a[name].dtype == b[name].dtype, name
        if a[name].dtype.kind == "O":
            assert a[name].values.tolist() == b[name].values.tolist(), name
        else:
            assert a[name].values.tobytes() == b[name].values.tobytes(), name
        assert a[name].attrs == b[name].attrs, name
    assert a.attrs == b.attrs


def test_scenarios_on_other_processes_are_the_serial_study_bit_for_bit() -> None:
    """Issue 15 item 2: compute_study on the figure workers (with this process taking tasks
    too) and on forked processes gives the serial Dataset bit for bit, with one progress
    step per scenario and position as serially."""
    from trackdecay.report import FigureWorkers
    from trackdecay.scaleout import ProcessExecutor

    grid, settings = _small_study()
    steps: list[str] = []
    serial = study.compute_study(grid, settings, progress=lambda n, t, label: steps.append(label))
    assert sum("TDR" in s for s in steps) == 4 * len(settings.positions)
    with FigureWorkers(processes=2) as workers:
        assert workers.pool is not None
        shared: list[str] = []
        on_workers = study.compute_study(
            grid, settings, progress=lambda n, t, label: shared.append(label), executor=workers
        )
    assert sorted(shared) == sorted(steps)
    _same_bits(serial, on_workers)
    with ProcessExecutor(2) as pool:
        forked = study.compute_study(grid, settings, progress=False, executor=pool)
    _same_bits(serial, forked)


def test_a_failed_task_on_the_workers_is_raised_and_the_rest_cancelled() -> None:
    """A task's exception reaches the caller as itself; the workers stay usable (the next
    report or study runs on them)."""
    from trackdecay.report import FigureWorkers

    with FigureWorkers(processes=2) as workers:
        with pytest.raises(ValueError, match="task 3 failed"):
            dict(workers.map_as_completed(_fails_on_three, list(range(40))))
        found = dict(workers.map_as_completed(_fails_on_three, [0, 1, 2, 4]))
    assert found == {0: 0, 1: 1, 2: 4, 3: 16}


def _dataset_of_this_process() -> Any:
    import xarray as xr

    return xr.Dataset(attrs={"pid": os.getpid()})


def _warmed_up_by() -> int | None:
    from trackdecay.report import workers

    return workers._WARM.get("pid")


def _fails_in_compute(pid_file: Path) -> Any:
    pid_file.write_text(str(os.getpid()))
    raise ValueError("the study failed")


def _computes_for_long(pid_file: Path) -> Any:
    pid_file.write_text(str(os.getpid()))
    time.sleep(60)
    return _dataset_of_this_process()


needs_fork = pytest.mark.skipif(
    not Path("/proc/self/stat").exists() or (os.cpu_count() or 1) < 2,
    reason="forks figure workers (Linux, two cores)",
)


@needs_fork
def test_the_study_is_computed_beside_the_warm_up_and_the_workers_inherit_it() -> None:
    """Issue 15 item 2: compute_for_report computes on another process while this one warms
    up; figure workers forked afterwards are warm from their parent (they skip their own
    warm-up); the computing process is gone when it returns."""
    from trackdecay.report import FigureWorkers, compute_for_report

    ds = compute_for_report(_dataset_of_this_process)
    assert ds.attrs["pid"] != os.getpid()
    assert not _alive(ds.attrs["pid"])
    assert _warmed_up_by() == os.getpid()
    with FigureWorkers(processes=2) as workers:
        assert workers.pool is not None
        warm = {workers.pool.submit(_warmed_up_by).result() for _ in range(4)}
    assert warm == {os.getpid()}


@needs_fork
def test_an_exception_in_the_computation_is_raised_and_leaves_no_process(
    tmp_path: Path,
) -> None:
    from trackdecay.report import compute_for_report

    pid_file = tmp_path / "pid"
    with pytest.raises(ValueError, match="the study failed"):
        compute_for_report(functools.partial(_fails_in_compute, pid_file))
    child = int(pid_file.read_text())
    assert child != os.getpid()
    assert not _alive(child)
    assert child not in _children(os.getpid())


@needs_fork
def test_an_interrupt_while_warming_up_stops_the_computation_at_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C (KeyboardInterrupt in this process; the computing process ignores SIGINT)
    during the warm-up: the computing process is stopped, not waited for."""
    from trackdecay.report import compute_for_report, workers

    pid_file = tmp_path / "pid"

    def interrupted() -> None:
        deadline = time.monotonic() + 30
        while not pid_file.exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        raise KeyboardInterrupt

    monkeypatch.setattr(workers, "warm_up", interrupted)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        compute_for_report(functools.partial(_computes_for_long, pid_file))
    assert time.monotonic() - start < 20
    child = int(pid_file.read_text())
    assert not _alive(child)


def test_without_fork_or_a_second_core_the_study_is_computed_here(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from trackdecay.report import FigureWorkers, compute_for_report, workers

    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    assert not workers.forks_figure_workers()
    assert compute_for_report(_dataset_of_this_process).attrs["pid"] == os.getpid()
    with FigureWorkers() as serial:
        assert serial.pool is None


def _blocked_signals() -> set[int]:
    return set(signal.pthread_sigmask(signal.SIG_BLOCK, []))


class _Stopped(Exception):
    pass


def _stop_handler(signum: int, frame: object) -> None:
    raise _Stopped


@pytest.mark.skipif(
    not hasattr(signal, "pthread_sigmask") or not fork_available(), reason="POSIX signals"
)
def test_a_stop_signal_during_the_forks_is_raised_after_them() -> None:
    """A SIGTERM while workers are forked is not lost in the fork's after-handlers (where
    Python prints and ignores an exception): it is raised when the forks are done, and the
    workers start with it unblocked (so that stopping them works)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signal handlers are set in the main thread")
    previous = signal.signal(signal.SIGTERM, _stop_handler)
    reached = []

    def held() -> None:
        with stop_signals_held():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)  # it would have been handled here, were it not held
            reached.append(True)

    try:
        with pytest.raises(_Stopped):
            held()
        assert reached == [True]
        with ProcessExecutor(1) as pool:
            blocked = pool.submit(_blocked_signals).result()
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert not blocked & {signal.SIGINT, signal.SIGTERM}
    assert not _blocked_signals() & {signal.SIGINT, signal.SIGTERM}
