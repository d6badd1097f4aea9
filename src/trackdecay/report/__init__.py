"""HTML and Markdown report of a study Dataset (layer 3).

:func:`write_report` turns the Dataset of :func:`trackdecay.study.compute_study` into a
folder::

    OUT/index.html, OUT/index.md          the report
    OUT/tables/*.csv, OUT/tables/*.md     main frequencies (light damping and damped curve),
                                          TDR, damper effect
    OUT/figures/<name>.png, .svg          the figures of :mod:`trackdecay.report.figures`
    OUT/data/<name>.csv                   the data drawn in each figure
    OUT/data/study.nc                     the whole Dataset (complex variables split into
                                          ``<name>_real`` / ``<name>_imag``)

Everything is written into a temporary folder beside ``OUT`` and renamed into place at the
end, so ``OUT`` appears whole or not at all. A non-empty ``OUT`` is only replaced with
``force=True``.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import xarray as xr

from trackdecay.errors import UserError
from trackdecay.io import publish, save_dataset
from trackdecay.progress import Progress, ProgressBar
from trackdecay.report import tables
from trackdecay.report.markup import html_page
from trackdecay.report.page import Block, Note, compose

__all__ = ["check_output_dir", "write_report"]

#: Resolution of the PNG figures [dots per inch].
FIGURE_DPI = 110
#: Worker processes drawing figures (matplotlib is single-threaded).
FIGURE_WORKERS = 2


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

    Returns
    -------
    list of Path
        Every file written, relative to ``out_dir``.
    """
    from trackdecay.report import figures as figs

    out = check_output_dir(out_dir, force).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    bar = ProgressBar(len(figs.FIGURES) + 2, progress, unit="file", desc="report")
    step = bar.step

    tmp: Path | None = None
    try:
        # made inside the try: a signal right after mkdtemp must still remove it
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
        publish(tmp)  # mkdtemp makes 0700; the report gets the umask's permissions
        for sub in ("tables", "figures", "data"):
            (tmp / sub).mkdir()
        table_blocks = _write_tables(ds, tmp, written)
        step("tables")
        figure_entries = []
        for spec, files_ in _render_figures(ds, tmp, step):
            figure_entries.append((spec.name, spec.title(ds)))
            written += files_
        save_dataset(ds, tmp / "data" / "study.nc")
        written.append(Path("data/study.nc"))
        step("data")

        markdown, body = compose(ds, table_blocks, figure_entries, notes or ())
        (tmp / "index.md").write_text(markdown, encoding="utf-8")
        page = html_page(ds.attrs.get("title", "Track decay study"), body)
        (tmp / "index.html").write_text(page, encoding="utf-8")
        written += [Path("index.md"), Path("index.html")]

        # rename into place: the old folder (if forced) is moved aside first
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, old / "previous")
        os.replace(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        bar.close()
    return written


_SHARED: dict[str, Any] = {}


def _render_one(index: int) -> list[Path] | None:
    """Draw figure ``index`` of FIGURES into the shared temp folder (runs in a worker)."""
    from trackdecay.report import figures as figs

    ds, tmp = _SHARED["ds"], _SHARED["tmp"]
    spec = figs.FIGURES[index]
    try:
        fig, frame = spec.draw(ds)
    except figs.NotApplicable:
        return None
    out = []
    fig.canvas.draw()  # lay out once, then save both formats with that layout
    fig.set_layout_engine("none")
    for ext in ("png", "svg"):
        path = tmp / "figures" / f"{spec.name}.{ext}"
        fig.savefig(path, dpi=FIGURE_DPI if ext == "png" else None)
        out.append(path.relative_to(tmp))
    figs.close(fig)
    data_path = tmp / "data" / f"{spec.name}.csv"
    frame.to_csv(data_path, index=False, float_format="%.6g")
    out.append(data_path.relative_to(tmp))
    return out


def _render_figures(
    ds: xr.Dataset, tmp: Path, step: Callable[[str], None]
) -> list[tuple[Any, list[Path]]]:
    """Render every applicable figure, on up to two forked worker processes."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from trackdecay.report import figures as figs

    _SHARED.update(ds=ds, tmp=tmp)
    n = len(figs.FIGURES)
    results: dict[int, list[Path] | None] = {}
    workers = min(FIGURE_WORKERS, os.cpu_count() or 1)
    try:
        if workers > 1 and "fork" in mp.get_all_start_methods():
            with (
                warnings.catch_warnings(),
                ProcessPoolExecutor(workers, mp_context=mp.get_context("fork")) as pool,
            ):
                # Python >= 3.12 warns about fork() in a threaded process; the workers only
                # draw figures, which is safe
                warnings.simplefilter("ignore", DeprecationWarning)
                futures = {pool.submit(_render_one, i): i for i in range(n)}
                for fut in as_completed(futures):
                    i = futures[fut]
                    results[i] = fut.result()
                    step(figs.FIGURES[i].name)
        else:
            for i in range(n):
                results[i] = _render_one(i)
                step(figs.FIGURES[i].name)
    finally:
        _SHARED.clear()
    return [(figs.FIGURES[i], r) for i, r in sorted(results.items()) if r is not None]


def _write_tables(ds: xr.Dataset, tmp: Path, written: list[Path]) -> list[Block]:
    """CSV + Markdown of every table; returns (name, heading, frame, digits) for the report."""
    from trackdecay.report.figures import is_reference

    blocks: list[Block] = []
    if "main_frequency" in ds:
        blocks.append(
            (
                "main_frequencies",
                "Main frequencies, light damping (pad and ballast loss factors 0) [Hz]"
                + (" - the paper's Tables 2 and 3" if is_reference(ds) else ""),
                tables.main_frequency_table(ds),
                1,
            )
        )
    if "damped_main_frequency" in ds:
        blocks.append(
            (
                "main_frequencies_damped",
                "Extrema of the damped receptance curves "
                "(study damping) [Hz]; a dash marks an extremum the damping removed",
                tables.damped_frequency_table(ds),
                1,
            )
        )
    if "tdr" in ds and "dampers" in ds.dims:
        with contextlib.suppress(ValueError):
            blocks.append(
                ("damper_effect", "Damper effect on the TDR", tables.damper_effect_table(ds), 2)
            )
    csv_only = []
    if "tdr" in ds:
        csv_only.append(("tdr", tables.tdr_table(ds)))
        blocks.append(
            (
                "tdr_wide",
                "Track decay rate [dB/m] per one-third-octave band",
                tables.tdr_wide(ds),
                2,
            )
        )
    for name, _, frame, digits in blocks:
        frame.to_csv(tmp / "tables" / f"{name}.csv", index=False, float_format="%.6g")
        (tmp / "tables" / f"{name}.md").write_text(tables.markdown(frame, digits) + "\n", "utf-8")
        written += [Path("tables") / f"{name}.csv", Path("tables") / f"{name}.md"]
    for name, frame in csv_only:
        frame.to_csv(tmp / "tables" / f"{name}.csv", index=False, float_format="%.6g")
        written.append(Path("tables") / f"{name}.csv")
    return blocks
