"""Run a study file: the scenario grid with a per-scenario cache, data files and report.

Layer 3, no physics: every number comes from the study engine
(:func:`trackdecay.study.compute_arrays`, the arrays of
:func:`~trackdecay.study.compute_study`'s Dataset), called once per scenario (each call
vectorised over frequency), so that every finished scenario can be kept.
``run_study(study, DIR)`` writes::

    DIR/results.nc              the whole study as one xarray Dataset (NetCDF-4, h5netcdf;
                                complex variables as <name>_real / <name>_imag)
    DIR/csv/<variable>.csv      each data variable as a tidy table (one row per point)
    DIR/report/                 the HTML report, tables and figures, as ``trackdecay paper``
    DIR/study.toml              the study as resolved (every preset and unit spelt out in SI)
    DIR/cache/<key>.npz         one file per scenario, written atomically
                                (:mod:`trackdecay.io.cache`)
    DIR/samples.zarr/<key>/     a Monte Carlo study's realisations, one group per task,
                                written as each task finishes (trackdecay.io.samples)
    DIR/trackdecay-run.json     the manifest: which study file made the folder, the key of
                                the whole run, and the SHA-256 of every file above

The cache key of a scenario is the SHA-256 of its track's parameters, its coordinates, the
numerical settings and the package version: a re-run of an unchanged study reuses every
scenario (and skips the report when nothing changed at all); a run that was interrupted
keeps every scenario it had finished and computes only the rest.

The tasks to compute run on an executor (:mod:`trackdecay.scaleout`): in this process by
default, on forked worker processes or a local Dask cluster (``workers``), or on an
existing cluster (``scheduler``); each result is stored as it comes back (a worker also
packs its result's cache file).

Nothing is trusted unchecked: a cache file is used only when its checksum (if the manifest
has one), its archive CRCs and the key stored inside it all agree; a results file, table or
report page whose checksum differs from the manifest's is rebuilt from the cache, without
computing anything again. One run at a time writes a folder (a lock, ``DIR/.lock``; a
second run is refused while the first holds it), and a folder holding the results of
another study file is only replaced with ``force``.

This package's ``__init__`` runs a study (:func:`run_study`, :func:`compute_task`,
:func:`combine`); its modules hold the tasks and their keys (``tasks.py``: :func:`plan`),
the run folder (``folder.py``: manifest, lock, cache files, result files) and the grid
stacked with numpy (``stack.py``).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from trackdecay import config
from trackdecay import study as engine
from trackdecay._version import __version__
from trackdecay.errors import UserError
from trackdecay.io import atomic_open, load_dataset
from trackdecay.io.cache import dump_cache
from trackdecay.io.cache import load_cache as load_cache
from trackdecay.progress import Progress, ProgressBar
from trackdecay.runner.folder import CACHE as CACHE
from trackdecay.runner.folder import CACHE_SUFFIX as CACHE_SUFFIX
from trackdecay.runner.folder import LOCK as LOCK
from trackdecay.runner.folder import MANIFEST as MANIFEST
from trackdecay.runner.folder import REALISATION_VARIABLES as REALISATION_VARIABLES
from trackdecay.runner.folder import SAMPLES as SAMPLES
from trackdecay.runner.folder import (
    _intact,
    _read_manifest,
    _source_text,
    _write_cache,
    _write_results,
    cache_path,
    check_output_dir,
    file_sha256,
    folder_lock,
)
from trackdecay.runner.stack import _arrays, _dataset, _nest, _stack_grid
from trackdecay.runner.tasks import CACHE_LAYOUT as CACHE_LAYOUT
from trackdecay.runner.tasks import Task, plan
from trackdecay.runner.tasks import task_key as task_key
from trackdecay.scaleout import (
    AUTO_MIN_SECONDS,
    Executor,
    SerialExecutor,
    Workers,
    auto_executor,
    executor,
)
from trackdecay.study import PAPER_DIMS, resources
from trackdecay.study.arrays import StudyArrays
from trackdecay.study.engine import track_record
from trackdecay.study.statistics import add_statistics

if TYPE_CHECKING:  # xarray is imported once the workers compute (see _run_locked)
    import xarray as xr

    from trackdecay.io.samples import SampleStore

#: Tasks ``workers="auto"`` computes in this process to time one (the last counts).
AUTO_TIMED_TASKS = 2
#: A grid whose remaining scenarios take longer than this [s] gets a notice with its time.
TIME_NOTICE_SECONDS = 60.0


@dataclass(frozen=True)
class RunResult:
    """What :func:`run_study` did."""

    out_dir: Path
    dataset: xr.Dataset = field(repr=False)
    computed: int
    """Tasks computed in this run."""
    reused: int
    """Tasks read from the cache."""
    up_to_date: bool
    """Nothing changed since the last run: no file was rewritten."""
    files: tuple[Path, ...] = ()
    """Files written, relative to ``out_dir``."""
    executor: str = "serial"
    """Where the computed tasks ran (:attr:`trackdecay.scaleout.Executor.description`)."""


def combine(
    study: config.Study,
    tasks: Sequence[Task],
    results: Mapping[str, StudyArrays | xr.Dataset],
    title: str,
) -> xr.Dataset:
    """One Dataset of the whole grid from the per-task results (see trackdecay.study)."""
    import xarray as xr

    dims = tasks[0].dims if tasks else ()
    per = [t for t in tasks if not t.shared and not t.chunk]
    shared = [t for t in tasks if t.shared]
    parts: list[xr.Dataset] = []
    if per:
        pieces = [_arrays(results[t.key]) for t in per]
        stacked = _stack_grid(pieces, dims, study.grid_shape(dims)) if dims else None
        if stacked is not None:
            grid = stacked
        elif dims:
            grid = xr.combine_nested(
                _nest([_dataset(p) for p in pieces], study.grid_shape(dims)),
                concat_dim=list(dims),
                combine_attrs="drop_conflicts",
                data_vars="all",
                coords="different",
                compat="no_conflicts",
                join="outer",
            )
        else:
            grid = _dataset(pieces[0])
        parts.append(grid)
    chunks = [t for t in tasks if t.chunk]
    if chunks:
        parts.append(_combine_realisations(study, dims, chunks, results))
    for t in shared:
        ds = _dataset(results[t.key])
        parts.append(ds.drop_dims([d for d in dims if d in ds.dims]))
    merged = xr.merge(parts, compat="no_conflicts", join="outer", combine_attrs="drop")
    # the reference study's dims first, in its order, as in `trackdecay paper`'s files
    order = [d for d in PAPER_DIMS if d in dims] + [d for d in dims if d not in PAPER_DIMS]
    merged = merged.transpose(*[d for d in order if d in merged.dims], ...)
    attrs: dict[str, Any] = {}
    for ds in parts:
        for k, v in ds.attrs.items():
            attrs.setdefault(k, v)
    solvers: list[str] = []
    for t in per or [*chunks[:1], *shared]:
        for s in str(results[t.key].attrs.get("solver", "")).split("; "):
            if s and s not in solvers:
                solvers.append(s)
    # every scenario of the grid, also when only shared outputs were computed
    _, coords = study.dataset_dims()
    tracks = {sc.track.name or sc.label: track_record(sc.track) for sc in study.scenarios}
    scenarios = [
        {"coords": dict(zip(dims, c, strict=True)), "track": track_record(sc.track)}
        for sc, c in zip(study.scenarios, coords, strict=True)
    ]
    for j, d in enumerate(dims):
        if d not in merged.dims:
            merged = merged.assign_coords({d: list(dict.fromkeys(c[j] for c in coords))})
    for t in shared:
        for k, v in results[t.key].attrs.items():
            if k.startswith("damper_"):
                attrs[k] = v
    attrs.update(
        {
            "title": title,
            "solver": "; ".join(solvers),
            "tracks": json.dumps(tracks),
            "scenarios": json.dumps(scenarios),
            "grid_dims": json.dumps(order),
            "trackdecay_version": __version__,
            "study_config": config.dumps(study),
        }
    )
    # the settings record the full list of outputs, not one task's share
    attrs["settings"] = study.settings.to_json()
    merged.attrs = attrs
    return add_statistics(merged) if chunks else merged


def _combine_realisations(
    study: config.Study,
    dims: tuple[str, ...],
    chunks: Sequence[Task],
    results: Mapping[str, StudyArrays | xr.Dataset],
) -> xr.Dataset:
    """The realisations of every scenario: each scenario's tasks along ``sample``, then the
    scenarios over the grid."""
    import xarray as xr

    by_scenario: dict[tuple[Any, ...], list[xr.Dataset]] = {}
    for t in chunks:  # plan order: scenario after scenario, realisations ascending
        by_scenario.setdefault(t.coords, []).append(_dataset(results[t.key]))
    pieces = [
        xr.concat(p, dim="sample", data_vars="minimal", coords="minimal", compat="override")
        for p in by_scenario.values()
    ]
    if not dims:
        return pieces[0]
    return xr.combine_nested(
        _nest(pieces, study.grid_shape(dims)),
        concat_dim=list(dims),
        combine_attrs="drop_conflicts",
        data_vars="minimal",
        coords="different",
        compat="no_conflicts",
        join="outer",
    )


def _executor(todo: Sequence[Task], workers: Workers, scheduler: str | None) -> Executor:
    """Serial when nothing is left to compute (no cluster is started for nothing)."""
    if not todo:
        return SerialExecutor()
    return executor(workers, scheduler, len(todo))


def compute_task(task: Task, title: str) -> StudyArrays:
    """The engine's result of one task, as arrays (what an executor runs, here or on a
    worker; :func:`trackdecay.study.engine.compute_arrays`)."""
    return engine.compute_arrays(task.grid(), task.settings, False, title)


def compute_packed(task: Task, title: str) -> tuple[StudyArrays, bytes | None]:
    """:func:`compute_task` and the bytes of its cache file (``None`` for realisations,
    stored in Zarr): what an executor runs, so that a worker also packs its result."""
    arrays = compute_task(task, title)
    return arrays, None if task.chunk else dump_cache(arrays, task.key)


def _check_memory(tasks: Sequence[Task]) -> None:
    """Refuse a study before it starts when one band of its TDR or one scenario's sweep
    would not fit the memory limit (:mod:`trackdecay.study.resources`)."""
    s = tasks[0].settings
    if "tdr" in s.outputs:
        points = max(2, round(s.partition_extent_bays / s.partition_step_bays))
        lines = s.points_per_band + 1
        _, work = resources.field_bytes(1, points)
        resources.check_memory(
            work * lines,
            f"study.tdr (points_per_band = {s.points_per_band}, extent_bays = "
            f"{s.partition_extent_bays:g})",
            f"the field of one band ({lines} frequencies x {points} partition points)",
            "use fewer points per band or a shorter partition",
        )
    n_freq = len(s.frequency_grid())
    resources.check_memory(
        n_freq * len(s.positions) * resources.BYTES_PER_FREQUENCY,
        f"study.frequency ({n_freq} frequencies) with {len(s.positions)} positions",
        "the receptance sweep of one scenario",
    )


def run_study(
    study: config.Study,
    out_dir: str | os.PathLike[str],
    *,
    force: bool = False,
    progress: Progress = True,
    report: bool = True,
    title: str | None = None,
    workers: Workers = 1,
    scheduler: str | None = None,
    source: str | os.PathLike[str] | None = None,
    notice: Callable[[str], None] | None = None,
    before_xarray: Callable[[], None] | None = None,
) -> RunResult:
    """Compute (or reuse) every scenario of ``study`` and write the results into ``out_dir``.

    Parameters
    ----------
    study : config.Study
    out_dir : path
        Run folder (see the module docstring); created when the run starts.
    force : bool
        Write into a non-empty folder that ``trackdecay run`` did not make, or over the
        results of another study file; redo an up-to-date run's files.
    progress : bool or callable
        tqdm bar on stderr, nothing, or ``callback(n_done, n_total, label)``.
    report : bool
        Also write the HTML report (``out_dir/report``).
    title : str, optional
        Report heading (default: the study's name).
    workers : int or "auto"
        ``1``: compute the tasks in this process; ``N``: on a local Dask cluster of ``N``
        worker processes; ``"auto"``: two tasks here, timed, then the rest here, on forked
        worker processes or on a local cluster, on every core
        (:func:`trackdecay.scaleout.auto_executor`).
    scheduler : str, optional
        Address of an existing Dask scheduler to compute the tasks on.
    source : path, optional
        The study file, recorded in the manifest (a folder made from another file is refused
        without ``force``).
    notice : callable, optional
        Called with one line when the scenarios left will take longer than
        :data:`TIME_NOTICE_SECONDS` (timed on the second one computed, the first paying the
        lazy imports of its outputs; on the first when only one is left after it).
    before_xarray : callable, optional
        Called once, before the run first imports xarray: after the forked workers (if any)
        are started, so that the import takes place while they compute (the workers keep
        a scenario as numpy arrays and never need it). The command line tells xarray there
        that its process holds no Dask or pint arrays.

    Returns
    -------
    RunResult
    """
    out = check_output_dir(out_dir, force, source)
    heading = title or study.name or "Track decay study"
    tasks = plan(study)
    if not tasks:
        raise UserError("study.outputs asks for nothing that can be computed for this grid")
    _check_memory(tasks)
    run_key = hashlib.sha256(
        json.dumps({"tasks": [t.key for t in tasks], "title": heading, "report": report}).encode()
    ).hexdigest()[:32]
    with folder_lock(out):
        check_output_dir(out, force, source)  # again: another run may have finished meanwhile
        return _run_locked(study, out, tasks, run_key, heading, force, progress, report, source,
                           notice, workers, scheduler, before_xarray)  # fmt: skip


def _run_locked(
    study: config.Study,
    out: Path,
    tasks: list[Task],
    run_key: str,
    heading: str,
    force: bool,
    progress: Progress,
    report: bool,
    source: str | os.PathLike[str] | None,
    notice: Callable[[str], None] | None,
    workers: Workers,
    scheduler: str | None,
    before_xarray: Callable[[], None] | None,
) -> RunResult:
    def import_xarray() -> None:
        """xarray and the NetCDF writer imported (the command's hook first), once."""
        nonlocal before_xarray
        if before_xarray is not None:
            before_xarray()
            before_xarray = None
        import h5netcdf  # type: ignore[import-untyped]  # noqa: F401
        import xarray  # noqa: F401

    manifest = _read_manifest(out)
    files = manifest.get("files")
    files = files if isinstance(files, dict) else {}
    if not force and manifest.get("run_key") == run_key and _intact(out, files):
        import_xarray()
        done = _load_results(out)
        if done is not None:
            return RunResult(out, done, 0, len(tasks), True, tuple(Path(f) for f in files))
    record = {
        "trackdecay_version": __version__,
        "study_file": _source_text(source) or manifest.get("study_file"),
        "study_name": study.name,
    }
    if not manifest:  # mark the folder as ours before the first result
        with atomic_open(out / MANIFEST) as handle:
            json.dump({**record, "files": {}}, handle)
    known = manifest.get("cache")
    checksums: dict[str, str] = known if isinstance(known, dict) else {}
    samples: SampleStore | None = None
    if any(t.chunk for t in tasks):
        from trackdecay.io.samples import SampleStore

        import_xarray()
        samples = SampleStore(out / SAMPLES)
    results: dict[str, StudyArrays | xr.Dataset] = {}
    cache: dict[str, str] = {}
    computed = 0
    with ProgressBar(len(tasks), progress, unit="task", desc="study") as bar:
        todo = _read_finished(tasks, out, samples, checksums, results, cache, bar)
        reused = len(tasks) - len(todo)
        compute = functools.partial(compute_packed, title=heading)

        def store(task: Task, packed: tuple[StudyArrays, bytes | None]) -> None:
            nonlocal computed
            arrays, data = packed
            if samples is not None and task.chunk:
                samples.write(task.key, arrays.to_dataset())
            else:
                cache[task.key] = _write_cache(
                    data or dump_cache(arrays, task.key), cache_path(out, task)
                )
            computed += 1
            results[task.key] = arrays
            bar.step(task.label)

        rest, where = todo, "serial"
        pool: Executor | None = None
        if todo and workers == "auto" and scheduler is None:
            # two tasks here first (the first also pays the lazy imports): forked processes
            # or a local cluster only when the rest is worth their start-up
            seconds = math.inf
            for task in todo[:AUTO_TIMED_TASKS]:
                started = time.perf_counter()
                store(task, compute(task))
                seconds = time.perf_counter() - started
            rest = todo[AUTO_TIMED_TASKS:]
            pool = auto_executor(len(rest), seconds)
            if notice is not None and seconds * len(rest) < AUTO_MIN_SECONDS:
                _time_notice([t for t in rest if not t.chunk], out, seconds, notice)
        # the serial notice times the second task: the first also pays the lazy imports of
        # its outputs (seconds for scipy.signal); the first when only one is left after it
        timed_at = min(2, len(rest) - 1) if pool is None else 0
        with pool or _executor(rest, workers, scheduler) as running:
            where = running.description if rest else where
            finished = running.map_as_completed(compute, rest)  # forked workers: started
            import_xarray()  # meanwhile (half a second or more of start-up)
            mark = time.perf_counter()
            for n, (i, packed) in enumerate(finished, start=1):
                store(rest[i], packed)
                now = time.perf_counter()
                seconds, mark = now - mark, now
                if n == timed_at and notice is not None and where == "serial":
                    left = [t for t in rest[i + 1 :] if not t.chunk]
                    _time_notice(left, out, seconds, notice)

    ds = combine(study, tasks, results, heading)
    written = _write_results(ds, out, study, progress, report)
    run = {"layout": CACHE_LAYOUT, "run_key": run_key, "scenarios": [t.key for t in tasks]}
    _finish_folder(out, files, written, {**record, **run}, cache)
    return RunResult(out, ds, computed, reused, False, tuple(written), where)


def _load_results(out: Path) -> xr.Dataset | None:
    """The folder's ``results.nc``, ``None`` if it cannot be read (its checksum right but
    the file unreadable: the run rebuilds it)."""
    try:
        return load_dataset(out / "results.nc")
    except Exception:
        return None


def _read_finished(
    tasks: Sequence[Task],
    out: Path,
    samples: SampleStore | None,
    checksums: Mapping[str, str],
    results: dict[str, StudyArrays | xr.Dataset],
    cache: dict[str, str],
    bar: ProgressBar,
) -> list[Task]:
    """The tasks still to compute; every other task's result is read from the folder into
    ``results`` (a scenario's cache file, checked against ``checksums`` when the manifest
    has one, or a realisation group of ``samples``), its checksum kept in ``cache``, and
    counted as a step of ``bar``."""
    todo = []
    for task in tasks:
        path = cache_path(out, task)
        found: StudyArrays | xr.Dataset | None
        if task.chunk:
            found = samples.read(task.key) if samples is not None else None
        else:
            found = load_cache(path, task.key, checksums.get(task.key))
        if found is None:
            todo.append(task)
            continue
        if not task.chunk:
            cache[task.key] = checksums.get(task.key) or file_sha256(path) or ""
        results[task.key] = found
        bar.step(task.label)
    return todo


def _finish_folder(
    out: Path,
    previous: Mapping[str, str],
    written: Sequence[Path],
    record: Mapping[str, Any],
    cache: Mapping[str, str],
) -> None:
    """Remove the ``previous`` run's outputs that this run did not write, then write the
    manifest (``record``, the checksums of the files ``written`` and of the ``cache``):
    last, so that a folder whose manifest lists a file holds that file as written."""
    new_files = {str(f): file_sha256(out / f) or "" for f in written}
    for old in previous:  # outputs of the previous run that this one does not make
        if old not in new_files and ".." not in Path(old).parts:
            (out / old).unlink(missing_ok=True)
    with atomic_open(out / MANIFEST) as handle:
        json.dump({**record, "files": new_files, "cache": cache}, handle, indent=1)


def _time_notice(
    left: Sequence[Task], out: Path, seconds: float, notice: Callable[[str], None]
) -> None:
    """Tell how long the scenarios still to compute will take, from one's time."""
    todo = [t for t in left if not cache_path(out, t).is_file()]
    estimate = seconds * len(todo)
    if estimate > TIME_NOTICE_SECONDS:
        notice(
            f"{len(todo)} more scenario{'s' * (len(todo) != 1)} to compute, about "
            f"{resources.format_seconds(estimate)} "
            f"({seconds:.2g} s each, as measured); an interrupted run keeps every finished "
            "scenario"
        )
