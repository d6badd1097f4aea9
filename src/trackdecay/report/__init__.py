"""HTML and Markdown report of a study Dataset (layer 3).

:func:`write_report` turns the Dataset of :func:`trackdecay.study.compute_study` into a
folder::

    OUT/index.html, OUT/index.md          the report
    OUT/tables/*.csv, OUT/tables/*.md     main frequencies (light damping and damped curve),
                                          TDR, damper effect, the paper's printed values
                                          beside ours (reference study)
    OUT/figures/<name>.png                the figures of :mod:`trackdecay.report.figures`
                                          (``formats=("png", "svg")`` adds vector files)
    OUT/data/<name>.csv                   the data drawn in each figure
    OUT/data/study.nc                     the whole Dataset (complex variables split into
                                          ``<name>_real`` / ``<name>_imag``; read it back
                                          with :func:`trackdecay.io.read_study`)

Everything is written into a temporary folder beside ``OUT`` and renamed into place at the
end, so ``OUT`` appears whole or not at all. A non-empty ``OUT`` is only replaced with
``force=True``. The figures are drawn by two worker processes forked once the Dataset
exists, which inherit it and exit as soon as their parent is gone (:class:`FigureWorkers`,
in :mod:`trackdecay.report.workers`), the longest figure first; this process writes the
tables and ``study.nc`` meanwhile. ``trackdecay paper`` computes its study on one forked
process while its own process warms up for the figures (:func:`compute_for_report`,
:func:`warm_up`), so that the figure workers start warm. A temporary folder left by a killed
run is removed by the next run into the same ``OUT`` (:func:`remove_stale_temporaries`),
never one of a live run.
"""

from __future__ import annotations

import contextlib
import glob
import os
import secrets
import shutil
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import xarray as xr

from trackdecay.errors import UserError
from trackdecay.io import publish, save_dataset, write_csv
from trackdecay.progress import Progress, ProgressBar
from trackdecay.report import tables
from trackdecay.report.markup import html_page
from trackdecay.report.page import Block, FigureEntry, Note, compose
from trackdecay.report.style import DEFAULT_STYLE, PlotStyle
from trackdecay.report.tables import DEFAULT_THRESHOLD, RaiseThreshold
from trackdecay.report.workers import FIGURE_DPI as FIGURE_DPI
from trackdecay.report.workers import FIGURE_WORKERS as FIGURE_WORKERS
from trackdecay.report.workers import FigureWorkers, _render_figures, compute_for_report, warm_up
from trackdecay.report.workers import _render_one as _render_one
from trackdecay.report.workers import _start_worker as _start_worker

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: stale folders are left alone
    fcntl = None  # type: ignore[assignment]

__all__ = [
    "DEFAULT_THRESHOLD",
    "FIGURE_FORMATS",
    "FigureWorkers",
    "PlotStyle",
    "RaiseThreshold",
    "check_output_dir",
    "compute_for_report",
    "remove_stale_temporaries",
    "warm_up",
    "write_report",
]


def check_output_dir(out_dir: str | os.PathLike[str], force: bool) -> Path:
    """The output folder, refusing a non-empty existing one unless ``force``."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise UserError(f"output {str(out)!r} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise UserError(
            f"output folder {str(out)!r} is not empty; use --force to replace it or -o another"
        )
    return out


def write_report(
    ds: xr.Dataset,
    out_dir: str | os.PathLike[str],
    *,
    force: bool = False,
    progress: Progress = True,
    notes: Sequence[Note] | None = None,
    formats: Sequence[str] = ("png",),
    style: PlotStyle | None = None,
    threshold: tables.RaiseThreshold | None = None,
    workers: FigureWorkers | None = None,
) -> list[Path]:
    """Write tables, figures, figure data and the HTML/Markdown report of ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`trackdecay.study.compute_study`.
    out_dir : path
        Output folder; replaced as a whole.
    force : bool
        Replace a non-empty ``out_dir``.
    progress : bool or callable
        tqdm bar on stderr, nothing, or ``callback(n_done, n_total, label)``.
    notes : sequence of (heading, markdown text), optional
        Extra sections (the paper command adds the paper's slips).
    formats : sequence of {"png", "svg", "pdf"}
        Figure files to write; the page shows the first (PNG by default). A vector format
        costs about as much again as the PNG.
    style : PlotStyle, optional
        Log or linear frequency axis, receptance in m/N or dB re 1 m/N (default: log
        frequency, m/N).
    threshold : RaiseThreshold, optional
        When the dampers count as raising the TDR in a band (default
        :data:`~trackdecay.report.tables.DEFAULT_THRESHOLD`: +1 dB/m or +25 %).
    workers : FigureWorkers, optional
        Figure processes started earlier (they are sent ``ds`` with every figure and do not
        hold the run folder's lock); by default two are forked here, after the temporary
        folder and its lock exist: they inherit ``ds`` and the lock, and start warm when
        this process has warmed up (:func:`warm_up`, :func:`compute_for_report`).

    Returns
    -------
    list of Path
        Every file written, relative to ``out_dir``.
    """
    from trackdecay.report import figures as figs

    formats = _check_formats(formats)
    out = check_output_dir(out_dir, force).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(out)
    written: list[Path] = []
    bar = ProgressBar(len(figs.FIGURES) + 2, progress, unit="file", desc="report")
    step = bar.step

    tmp: Path | None = None
    lock = _RunLock()  # no file yet: released in the finally below, whenever stopped
    try:
        # named before it is made (not by mkdtemp): a signal at any moment after the folder
        # exists finds it in ``tmp`` and removes it
        while tmp is None:
            tmp = out.parent / f".{out.name}.{secrets.token_hex(6)}.tmp"
            try:
                tmp.mkdir(mode=0o700)
            except FileExistsError:
                tmp = None
        lock.also(tmp)
        publish(tmp)  # mkdtemp makes 0700; the report gets the umask's permissions
        for sub in ("tables", "figures", "data"):
            (tmp / sub).mkdir()
        folder = tmp
        table_blocks: list[Block] = []

        def tables_and_data() -> None:  # in this process while the workers draw
            found = _write_tables(ds, folder, written, threshold or tables.DEFAULT_THRESHOLD)
            table_blocks.extend(found)
            step("tables")
            save_dataset(ds, folder / "data" / "study.nc")
            written.append(Path("data/study.nc"))
            step("data")

        figure_entries = []
        rendered = _render_figures(
            ds, tmp, step, formats, style or DEFAULT_STYLE, tables_and_data, workers
        )
        for spec, stem, files_ in rendered:
            figure_entries.append(FigureEntry(stem, spec.title(ds), formats))
            written += files_

        markdown, body = compose(ds, table_blocks, figure_entries, notes or ())
        (tmp / "index.md").write_text(markdown, encoding="utf-8")
        page = html_page(ds.attrs.get("title", "Track decay study"), body)
        (tmp / "index.html").write_text(page, encoding="utf-8")
        written += [Path("index.md"), Path("index.html")]

        # rename into place: the old folder (if forced) is moved aside first
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            lock.also(old)
            os.replace(out, old / "previous")
        os.replace(tmp, out)
        tmp = None
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        if tmp is not None:
            _remove_tree(tmp)
        raise
    finally:
        lock.release()
        bar.close()
    return written


def _remove_tree(folder: Path, attempts: int = 5) -> None:
    """Remove ``folder`` and all it holds, again if a file appeared in it meanwhile (a
    figure worker finishing its file while the folder is removed)."""
    for _ in range(attempts):
        shutil.rmtree(folder, ignore_errors=True)
        if not folder.exists():
            return
        time.sleep(0.05)


#: Figure formats :func:`write_report` can write.
FIGURE_FORMATS = ("png", "svg", "pdf")


def _check_formats(formats: Sequence[str]) -> tuple[str, ...]:
    chosen = tuple(dict.fromkeys(str(f).lower().lstrip(".") for f in formats))
    unknown = [f for f in chosen if f not in FIGURE_FORMATS]
    if not chosen or unknown:
        raise UserError(
            f"figure formats {list(formats)!r} are not accepted; accepted: one or more of "
            f"{', '.join(FIGURE_FORMATS)}"
        )
    return chosen


# -- temporary folders: whole or nothing, and none left behind ------------------------------

#: Suffixes of the temporary folders beside ``OUT``: the report being written, and the
#: previous report moved aside while the new one is renamed into place.
_TEMP_SUFFIXES = (".tmp", ".old")
#: A temporary folder without a lock file (an older version's) is stale after [s].
STALE_AFTER = 3600.0


class _RunLock:
    """An exclusive lock beside each temporary folder of a live run (``<folder>.lock``).

    The lock is an ``flock`` on an open file: the system drops it when the process dies,
    however it dies (also SIGKILL), so :func:`remove_stale_temporaries` can tell the
    folders of a dead run from those of a live one. The figure workers that
    :func:`write_report` forks itself (the default, and ``trackdecay paper``) inherit the
    open file, so a folder stays locked until they have exited too; workers started
    earlier and passed in (``workers=``) do not hold it, and exit within
    :data:`trackdecay.scaleout.PARENT_CHECK_INTERVAL` of their parent (a file they finish
    meanwhile lands in a folder that the next run removes as stale).
    """

    def __init__(self, folder: Path | None = None) -> None:
        self.paths: list[Path] = []
        self.handles: list[Any] = []
        if folder is not None:
            self.also(folder)

    def also(self, folder: Path) -> None:
        """Lock ``folder`` (its lock file is named before it is made, so that
        :meth:`release` removes it whenever an interrupt stops this call)."""
        path = folder.with_name(folder.name + ".lock")
        self.paths.append(path)
        handle = open(path, "w")  # noqa: SIM115 - held open for the run: the lock lives with it
        self.handles.append(handle)
        if fcntl is not None:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        handle.write(f"{os.getpid()}\n")
        handle.flush()

    def release(self) -> None:
        """Remove every lock file and let go of the locks."""
        for path in self.paths:
            path.unlink(missing_ok=True)
        for handle in self.handles:
            handle.close()
        self.paths, self.handles = [], []


def _is_locked(lock_path: Path) -> bool:
    """Whether a live process holds the lock file (``False`` when it is missing)."""
    if fcntl is None or not lock_path.is_file():
        return False
    try:
        with open(lock_path) as handle:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                return True
            fcntl.flock(handle, fcntl.LOCK_UN)
            return False
    except OSError:
        return False


def remove_stale_temporaries(out_dir: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary folders a killed run left beside ``out_dir``.

    A report is written into ``.<name>.XXXX.tmp`` beside ``OUT`` and renamed into place; a run
    killed with SIGKILL leaves that folder (and its lock file) behind. A folder whose lock no
    live process holds is removed; a folder without a lock file only when it is older than
    :data:`STALE_AFTER`. Another live run's folders are left alone.

    Returns
    -------
    list of Path
        The folders removed.
    """
    out = Path(out_dir).resolve()
    removed: list[Path] = []
    if not out.parent.is_dir():
        return removed
    for path in out.parent.glob(f".{glob.escape(out.name)}.*"):
        if not path.is_dir() or path.suffix not in _TEMP_SUFFIXES:
            continue
        lock = path.with_name(path.name + ".lock")
        if lock.is_file():
            if _is_locked(lock):
                continue
        else:
            try:
                age = time.time() - path.stat().st_mtime
            except OSError:
                continue
            if age < STALE_AFTER or fcntl is None:
                continue
        shutil.rmtree(path, ignore_errors=True)
        lock.unlink(missing_ok=True)
        removed.append(path)
    return removed


def _write_tables(
    ds: xr.Dataset, tmp: Path, written: list[Path], threshold: RaiseThreshold
) -> list[Block]:
    """CSV + Markdown of every table; returns the report's :class:`Block` of each."""
    from trackdecay.report.figures import is_reference

    reference = is_reference(ds)
    blocks: list[Block] = []
    if "main_frequency" in ds:
        blocks.append(
            Block(
                "main_frequencies",
                "Main frequencies of the bare track, light damping [Hz]"
                + (" - the paper's Tables 2 and 3" if reference else ""),
                tables.main_frequency_table(ds),
                1,
                "Each track without its dampers, every pad, ballast and sleeper at its storage "
                "stiffness (loss factors 0), the rail's loss factor kept. Dampers move these "
                "extrema or level them: see the damped extrema below.",
            )
        )
    if "damped_main_frequency" in ds:
        damped = tables.damped_frequency_table(ds)
        if not damped.empty:
            blocks.append(
                Block(
                    "main_frequencies_damped",
                    "Extrema of the damped receptance curves (study damping) [Hz]",
                    damped,
                    1,
                    "Each scenario's own curve, with its dampers where it has them; a dash "
                    "marks an extremum the damping (or the dampers) removed.",
                )
            )
    effect = None
    if "tdr" in ds and "dampers" in ds.dims:
        with contextlib.suppress(ValueError):
            effect = tables.damper_effect_table(ds, threshold)
            blocks.append(
                Block(
                    "damper_effect",
                    "Damper effect on the TDR",
                    effect,
                    2,
                    f"A band counts as raised when the dampers raise its TDR "
                    f"{threshold.describe()} (RaiseThreshold); from / to bound the "
                    "contiguous raised bands around the largest increase, and the CSV lists "
                    "every raised band (bands_raised).",
                )
            )
    csv_only = []
    if "tdr" in ds:
        csv_only.append(("tdr", tables.tdr_table(ds)))
        blocks.append(
            Block(
                "tdr_wide",
                "Track decay rate [dB/m] per one-third-octave band",
                tables.tdr_wide(ds),
                2,
            )
        )
    if reference:
        blocks += _paper_blocks(ds, effect)
    for block in blocks:
        name, frame, digits = block.name, block.frame, block.digits
        write_csv(frame, tmp / "tables" / f"{name}.csv", "%.6g")
        (tmp / "tables" / f"{name}.md").write_text(tables.markdown(frame, digits) + "\n", "utf-8")
        written += [Path("tables") / f"{name}.csv", Path("tables") / f"{name}.md"]
    for name, frame in csv_only:
        write_csv(frame, tmp / "tables" / f"{name}.csv", "%.6g")
        written.append(Path("tables") / f"{name}.csv")
    return blocks


def _paper_blocks(ds: xr.Dataset, effect: Any) -> list[Block]:
    """The paper's printed numbers beside ours (:mod:`trackdecay.report.paper_values`)."""
    source = (
        "Printed values are entered in `trackdecay/report/paper_values.py` only with a source "
        "that quotes them; the paper is not in the repository, so the others read 'not "
        "available' (fill a cell there and the table follows)."
    )
    blocks = []
    if "main_frequency" in ds:
        blocks.append(
            Block(
                "paper_main_frequencies",
                "The paper's Tables 2 and 3 beside ours [Hz]",
                tables.paper_main_frequencies(ds),
                1,
                source,
            )
        )
        blocks.append(
            Block(
                "paper_pinned_pinned",
                "Pinned-pinned resonance: computed, simply supported span, printed [Hz]",
                tables.paper_pinned_pinned(ds),
                1,
                "The simply supported Timoshenko span of length L is the analytic check of "
                "the computed value. " + source,
            )
        )
    if effect is not None:
        blocks.append(
            Block(
                "paper_damper_effect",
                "Largest TDR increase per pad and force position, and the raised band "
                "range, beside the paper's text",
                tables.paper_damper_effect(ds, effect),
                2,
                source,
            )
        )
    return blocks
