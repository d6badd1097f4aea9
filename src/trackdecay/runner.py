"""Run a study file: the scenario grid with a per-scenario cache, data files and report.

Layer 3, no physics: every number comes from :func:`trackdecay.study.compute_study`, called
once per scenario (each call vectorised over frequency), so that every finished scenario can
be kept. ``run_study(study, DIR)`` writes::

    DIR/results.nc              the whole study as one xarray Dataset (NetCDF-4, h5netcdf;
                                complex variables as <name>_real / <name>_imag)
    DIR/csv/<variable>.csv      each data variable as a tidy table (one row per point)
    DIR/report/                 the HTML report, tables and figures, as ``trackdecay paper``
    DIR/study.toml              the study as resolved (every preset and unit spelt out in SI)
    DIR/cache/<key>.nc          one file per scenario, written atomically
    DIR/trackdecay-run.json     what the folder holds and the key of the whole run

The cache key of a scenario is the SHA-256 of its track's parameters, its coordinates, the
numerical settings and the package version: a re-run of an unchanged study reuses every
scenario (and skips the report when nothing changed at all); a run that was interrupted
keeps every scenario it had finished and computes only the rest.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import xarray as xr

from trackdecay import config
from trackdecay import study as engine
from trackdecay._version import __version__
from trackdecay.errors import UserError
from trackdecay.io import atomic_open, atomic_write, load_dataset, save_dataset, tidy_tables
from trackdecay.model import Track
from trackdecay.progress import Progress, ProgressBar
from trackdecay.study import PAPER_DIMS, REGISTRY, ScenarioGrid, StudySettings

#: Name of the file that marks a folder written by ``trackdecay run``.
MANIFEST = "trackdecay-run.json"
#: Sub-folder of the per-scenario cache.
CACHE = "cache"
#: Version of the cache layout; part of every key (2: damped extrema of the damped track).
CACHE_LAYOUT = 2


@dataclass(frozen=True)
class Task:
    """One cached computation: a single-scenario grid and the settings (outputs) asked of it."""

    label: str
    dims: tuple[str, ...]
    coords: tuple[Any, ...]
    track: Track
    settings: StudySettings
    key: str = ""

    @property
    def shared(self) -> bool:
        """An output of one scenario for the whole grid (bending waves, damper)."""
        return any(REGISTRY[o].shared for o in self.settings.outputs)

    def grid(self) -> ScenarioGrid:
        """The task's scenario as a grid of one point."""
        return ScenarioGrid(
            self.dims,
            {d: (c,) for d, c in zip(self.dims, self.coords, strict=True)},
            {self.coords: self.track},
        )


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


# --------------------------------------------------------------------------------------------
# From the study to the engine's tasks


def task_key(task: Task) -> str:
    """SHA-256 of everything a task's result depends on."""
    record = {
        "layout": CACHE_LAYOUT,
        "version": __version__,
        "dims": list(task.dims),
        "coords": [c if isinstance(c, str) else repr(c) for c in task.coords],
        "track": dataclasses.asdict(task.track),
        "settings": json.loads(task.settings.to_json()),
    }
    text = json.dumps(record, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def plan(study: config.Study) -> list[Task]:
    """The tasks of a study: one per scenario, then one per shared output (waves, damper).

    A shared output (:attr:`trackdecay.study.Output.shared`) is computed once, on the
    scenario its registry entry picks; it is skipped when none fits (no damper in the grid).
    """
    dims, coords = study.dataset_dims()
    settings = study.settings
    per = tuple(o for o in settings.outputs if not REGISTRY[o].shared)
    tasks = []
    if per:
        each = dataclasses.replace(settings, outputs=per)
        for scenario, c in zip(study.scenarios, coords, strict=True):
            tasks.append(Task(scenario.label, dims, c, scenario.track, each))
    tracks = [s.track for s in study.scenarios]
    for name, output in REGISTRY.items():
        if name not in settings.outputs or output.scenario is None:
            continue
        j = output.scenario(tracks)
        if j is None:
            continue
        scenario = study.scenarios[j]
        one = dataclasses.replace(settings, outputs=(name,))
        tasks.append(Task(f"{name} ({scenario.label})", dims, coords[j], scenario.track, one))
    return [dataclasses.replace(task, key=task_key(task)) for task in tasks]


# --------------------------------------------------------------------------------------------
# Cache files


def _read_cache(path: Path) -> xr.Dataset | None:
    """A cached result, or ``None`` when the file is missing or unreadable (then recomputed)."""
    if not path.is_file():
        return None
    try:
        return load_dataset(path)
    except Exception:  # a damaged cache file is recomputed, not fatal
        return None


def _write_cache(ds: xr.Dataset, path: Path) -> None:
    atomic_write(path, lambda tmp: save_dataset(ds, tmp))


# --------------------------------------------------------------------------------------------
# Combining


def _nest(items: list[xr.Dataset], shape: Sequence[int]) -> Any:
    if not shape:
        return items[0]
    if len(shape) == 1:
        return list(items)
    step = len(items) // shape[0]
    return [_nest(items[i * step : (i + 1) * step], shape[1:]) for i in range(shape[0])]


def combine(
    study: config.Study, tasks: Sequence[Task], results: Mapping[str, xr.Dataset], title: str
) -> xr.Dataset:
    """One Dataset of the whole grid from the per-task Datasets (see trackdecay.study)."""
    dims = tasks[0].dims if tasks else ()
    per = [t for t in tasks if not t.shared]
    shared = [t for t in tasks if t.shared]
    parts: list[xr.Dataset] = []
    if per:
        pieces = [results[t.key] for t in per]
        if dims:
            grid = xr.combine_nested(
                _nest(pieces, study.grid_shape(dims)),
                concat_dim=list(dims),
                combine_attrs="drop_conflicts",
                data_vars="all",
                coords="different",
                compat="no_conflicts",
                join="outer",
            )
        else:
            grid = pieces[0]
        parts.append(grid)
    for t in shared:
        ds = results[t.key]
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
    for t in per or shared:
        for s in str(results[t.key].attrs.get("solver", "")).split("; "):
            if s and s not in solvers:
                solvers.append(s)
    # every scenario of the grid, also when only shared outputs were computed
    _, coords = study.dataset_dims()
    tracks = {sc.track.name or sc.label: dataclasses.asdict(sc.track) for sc in study.scenarios}
    scenarios = [
        {"coords": dict(zip(dims, c, strict=True)), "track": dataclasses.asdict(sc.track)}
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
    return merged


# --------------------------------------------------------------------------------------------
# Files


def check_output_dir(out_dir: str | os.PathLike[str], force: bool) -> Path:
    """The run folder: new, empty, or one written by ``trackdecay run`` (else ``force``)."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise UserError(f"-o {str(out)!r} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not (out / MANIFEST).is_file() and not force:
        raise UserError(
            f"-o {str(out)!r} is a non-empty folder not written by 'trackdecay run'; "
            "use --force to write into it, or -o another folder"
        )
    return out


def _write_results(
    ds: xr.Dataset, out: Path, study: config.Study, progress: Progress, report: bool
) -> list[Path]:
    from trackdecay.report import write_report

    written = []
    atomic_write(out / "results.nc", lambda tmp: save_dataset(ds, tmp))
    written.append(Path("results.nc"))
    for name, frame in tidy_tables(ds).items():
        with atomic_open(out / "csv" / f"{name}.csv") as handle:
            frame.to_csv(handle, index=False, float_format="%.9g", lineterminator="\n")
        written.append(Path("csv") / f"{name}.csv")
    with atomic_open(out / "study.toml") as handle:
        handle.write("# The study as resolved by trackdecay run (SI units, presets spelt out).\n")
        handle.write(config.dumps(study))
    written.append(Path("study.toml"))
    if report:
        notes = [
            (
                "Study file",
                "Computed by `trackdecay run` from a study file; the resolved study is "
                "`study.toml` beside this folder, the whole Dataset `results.nc`.",
            )
        ]
        files = write_report(ds, out / "report", force=True, progress=progress, notes=notes)
        written += [Path("report") / f for f in files]
    return written


def run_study(
    study: config.Study,
    out_dir: str | os.PathLike[str],
    *,
    force: bool = False,
    progress: Progress = True,
    report: bool = True,
    title: str | None = None,
) -> RunResult:
    """Compute (or reuse) every scenario of ``study`` and write the results into ``out_dir``.

    Parameters
    ----------
    study : config.Study
    out_dir : path
        Run folder (see the module docstring); created when the first result is ready.
    force : bool
        Write into a non-empty folder that ``trackdecay run`` did not make; redo an
        up-to-date run's files.
    progress : bool or callable
        tqdm bar on stderr, nothing, or ``callback(n_done, n_total, label)``.
    report : bool
        Also write the HTML report (``out_dir/report``).
    title : str, optional
        Report heading (default: the study's name).

    Returns
    -------
    RunResult
    """
    out = check_output_dir(out_dir, force)
    heading = title or study.name or "Track decay study"
    tasks = plan(study)
    if not tasks:
        raise UserError("study.outputs asks for nothing that can be computed for this grid")
    run_key = hashlib.sha256(
        json.dumps({"tasks": [t.key for t in tasks], "title": heading, "report": report}).encode()
    ).hexdigest()[:32]
    manifest_path = out / MANIFEST
    if not force and manifest_path.is_file():
        try:
            manifest = json.loads(manifest_path.read_text("utf-8"))
        except (OSError, ValueError):
            manifest = {}
        files = [Path(f) for f in manifest.get("files", [])]
        if manifest.get("run_key") == run_key and all((out / f).is_file() for f in files):
            done = load_dataset(out / "results.nc")
            return RunResult(out, done, 0, len(tasks), True, tuple(files))

    if not manifest_path.is_file():  # mark the folder as ours before the first result
        with atomic_open(manifest_path) as handle:
            json.dump({"trackdecay_version": __version__, "files": []}, handle)
    cache = out / CACHE
    results: dict[str, xr.Dataset] = {}
    computed = reused = 0
    with ProgressBar(len(tasks), progress, unit="scenario", desc="study") as bar:
        for task in tasks:
            path = cache / f"{task.key}.nc"
            ds = _read_cache(path)
            if ds is None:
                ds = engine.compute_study(task.grid(), task.settings, False, heading)
                _write_cache(ds, path)
                computed += 1
            else:
                reused += 1
            results[task.key] = ds
            bar.step(task.label)

    ds = combine(study, tasks, results, heading)
    files = _write_results(ds, out, study, progress, report)
    with atomic_open(manifest_path) as handle:
        json.dump(
            {
                "trackdecay_version": __version__,
                "run_key": run_key,
                "scenarios": [t.key for t in tasks],
                "files": [str(f) for f in files],
            },
            handle,
            indent=1,
        )
    return RunResult(out, ds, computed, reused, False, tuple(files))
