"""The run folder of ``trackdecay run``: its layout, manifest, lock, cache files and the
result files written from the grid's Dataset.

Layer 3, no physics (part of :mod:`trackdecay.runner`).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from trackdecay import config
from trackdecay.errors import UserError
from trackdecay.io import (
    atomic_open,
    atomic_write,
    check_output_folder,
    save_dataset,
    tidy_tables,
    write_csv,
)
from trackdecay.io.cache import SUFFIX, sha256_of
from trackdecay.progress import Progress
from trackdecay.runner.tasks import Task

if TYPE_CHECKING:  # xarray is imported once the workers compute
    import xarray as xr

#: Name of the file that marks a folder written by ``trackdecay run``.
MANIFEST = "trackdecay-run.json"
#: Sub-folder of the per-scenario cache.
CACHE = "cache"
#: Suffix of a cache file.
CACHE_SUFFIX = SUFFIX
#: The Zarr store of a Monte Carlo study's realisations.
SAMPLES = "samples.zarr"
#: Variables of every realisation: in results.nc and samples.zarr, not in the CSV tables.
REALISATION_VARIABLES = ("random_receptance", "random_tdr")
#: The lock file of a run folder.
LOCK = ".lock"


def cache_path(out: Path, task: Task) -> Path:
    """The cache file of ``task`` in the run folder ``out``."""
    return out / CACHE / f"{task.key}{CACHE_SUFFIX}"


def _write_cache(data: bytes, path: Path) -> str:
    """Write a task's cache file (:func:`trackdecay.io.cache.dump_cache`) atomically;
    returns its SHA-256."""

    def write(tmp: Path) -> None:
        tmp.write_bytes(data)

    atomic_write(path, write)
    return sha256_of(data)


def file_sha256(path: Path) -> str | None:
    """SHA-256 of a file, ``None`` if it cannot be read."""
    digest = hashlib.sha256()
    try:
        with path.open("rb") as handle:
            for block in iter(lambda: handle.read(2**20), b""):
                digest.update(block)
    except OSError:
        return None
    return digest.hexdigest()


def _read_manifest(out: Path) -> dict[str, Any]:
    """The manifest of a run folder, ``{}`` when missing or damaged."""
    try:
        manifest = json.loads((out / MANIFEST).read_text("utf-8"))
    except (OSError, ValueError):
        return {}
    return manifest if isinstance(manifest, dict) else {}


def _source_text(source: str | os.PathLike[str] | None) -> str | None:
    return None if source is None else str(Path(source).resolve())


def check_output_dir(
    out_dir: str | os.PathLike[str],
    force: bool,
    source: str | os.PathLike[str] | None = None,
) -> Path:
    """The run folder: new, empty, or one written by ``trackdecay run`` for the same study
    file (else ``force``); checked for writability before anything is computed.

    Parameters
    ----------
    out_dir : path
    force : bool
        Accept a non-empty folder not made by ``trackdecay run``, or one holding the results
        of another study file.
    source : path, optional
        The study file; a folder whose manifest names another one is refused.
    """
    out = check_output_folder(out_dir)
    if not out.is_dir() or all(p.name == LOCK for p in out.iterdir()):
        return out
    if not (out / MANIFEST).is_file():
        if not force:
            raise UserError(
                f"-o {str(out)!r} is a non-empty folder not written by 'trackdecay run'; "
                "use --force to write into it, or -o another folder"
            )
        return out
    made_by = _read_manifest(out).get("study_file")
    here = _source_text(source)
    if here is not None and made_by and made_by != here and not force:
        raise UserError(
            f"-o {str(out)!r} holds the results of another study file ({made_by}); use "
            "--force to replace them, or -o another folder"
        )
    return out


@contextmanager
def folder_lock(out: Path) -> Iterator[None]:
    """Hold the run folder's lock; a second run on the same folder is refused meanwhile.

    The lock is the operating system's (``flock``): it ends with the process that holds it,
    so a killed run leaves no stale lock. Where ``fcntl`` is missing (Windows) runs are not
    locked.
    """
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    out.mkdir(parents=True, exist_ok=True)
    path = out / LOCK
    with path.open("a+", encoding="utf-8") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "?"
            raise UserError(
                f"-o {str(out)!r} is being written by another 'trackdecay run' (process "
                f"{holder}); wait for it to finish, or give -o another folder"
            ) from None
        try:
            handle.seek(0)
            handle.truncate()
            handle.write(f"{os.getpid()}\n")
            handle.flush()
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _write_results(
    ds: xr.Dataset, out: Path, study: config.Study, progress: Progress, report: bool
) -> list[Path]:
    written = []
    atomic_write(out / "results.nc", lambda tmp: save_dataset(ds, tmp))
    written.append(Path("results.nc"))
    for name, frame in tidy_tables(ds.drop_vars(REALISATION_VARIABLES, errors="ignore")).items():
        with atomic_open(out / "csv" / f"{name}.csv") as handle:
            write_csv(frame, handle, "%.9g")
        written.append(Path("csv") / f"{name}.csv")
    with atomic_open(out / "study.toml") as handle:
        handle.write("# The study as resolved by trackdecay run (SI units, presets spelt out).\n")
        handle.write(config.dumps(study))
    written.append(Path("study.toml"))
    if report:
        from trackdecay.report import write_report  # matplotlib: only for a report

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


def _intact(out: Path, files: Mapping[str, str]) -> bool:
    """Every file of the manifest is there with its recorded checksum."""
    return bool(files) and all(file_sha256(out / name) == digest for name, digest in files.items())
