"""The processes that draw a report's figures (:class:`FigureWorkers`), forked by
:func:`~trackdecay.report.write_report` and dying with their parent, the computation of a
report's study beside this process's warm-up for them (:func:`compute_for_report`), and the
drawing of one figure into the report's temporary folder (layer 3; part of
:mod:`trackdecay.report`).
"""

from __future__ import annotations

import gc
import os
import secrets
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import xarray as xr

from trackdecay.io import write_csv
from trackdecay.report.style import PlotStyle
from trackdecay.scaleout import ProcessExecutor, fork_available, forking, init_forked_worker

T = TypeVar("T")
R = TypeVar("R")

#: Resolution of the PNG figures [dots per inch].
FIGURE_DPI = 110
#: Worker processes drawing figures (matplotlib is single-threaded).
FIGURE_WORKERS = 2

#: In this process: the Dataset of the report being written and its token. In a worker: the
#: Dataset it was last sent (or inherited when forked), kept for the next figure.
_SHARED: dict[str, Any] = {}
#: ``pid``: the process that ran :func:`warm_up` (inherited by a fork, as the warm-up).
_WARM: dict[str, int] = {}


def warm_up() -> None:
    """Get this process ready to draw the report's figures: import matplotlib and draw and
    save one small figure as the report's figures are drawn (fonts, glyphs, tick
    machinery, the PNG writer and xarray's array types loaded once, about 1 s of CPU).

    Figure workers forked afterwards (:class:`FigureWorkers`) inherit all of it and skip
    their own warm-up. :func:`compute_for_report` calls it while the study is computed.
    """
    import io

    from trackdecay.plotting import frequency_axis, receptance_axis, save_png
    from trackdecay.report.draw import _grid, _legend_below, _panel_title, _title, close

    fig, axes = _grid(1, 1, width=3.0, height=2.0, legend_rows=1)
    frequency = np.geomspace(10.0, 2500.0, 64)
    axes[0, 0].plot(frequency, 1e-9 / (1 + frequency / 100.0), label="mid-span")
    frequency_axis(axes[0, 0], 10.0, 2500.0)
    receptance_axis(axes[0, 0], False)
    _panel_title(axes[0, 0], 0, "k_p = 60 MN/m, β₁ η")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    _legend_below(fig, handles, labels, 1)
    _title(fig, "warm-up")
    save_png(fig, io.BytesIO(), FIGURE_DPI)
    close(fig)
    xr.DataArray(np.zeros(2), dims="x", coords={"x": [0.0, 1.0]}).sel(x=1.0)
    _WARM["pid"] = os.getpid()


def _start_worker(parent: int) -> None:
    """Worker initializer: watch the parent, then warm up (:func:`warm_up`) unless the
    parent had (a fork inherits it), so that workers started before a long computation
    have their start-up done when the figures are asked for. Ctrl-C and SIGTERM are left
    to the parent, which stops the workers; no BLAS threads of their own (one process per
    core): :func:`trackdecay.scaleout.init_forked_worker`, as the workers of
    :class:`trackdecay.scaleout.ProcessExecutor`."""
    warm = "pid" in _WARM
    init_forked_worker(parent)
    if not warm:
        warm_up()


def _ready() -> int:
    return os.getpid()


def forks_figure_workers() -> bool:
    """Whether :class:`FigureWorkers` (by default) draws on forked processes: the system
    can fork and has more than one core."""
    return _default_processes() > 1 and fork_available()


def _default_processes() -> int:
    """:data:`FIGURE_WORKERS`, at most the number of cores."""
    return min(FIGURE_WORKERS, os.cpu_count() or 1)


def compute_for_report(compute: Callable[[], xr.Dataset]) -> xr.Dataset:
    """``compute()`` on one forked process while this one warms up to draw; its Dataset.

    The study of a report and the figures' start-up (:func:`warm_up`: matplotlib's import
    and a first figure, about 1 s of CPU) take about as long as each other and run side
    by side, one per core. :func:`~trackdecay.report.write_report` then forks its figure
    workers from this process after the Dataset exists: they inherit the warm-up and the
    Dataset, so that none of them warms up again or is sent the Dataset. The Dataset is
    pickled back from the computing process, the same bit for bit as computed here.

    The computing process is a worker of :class:`trackdecay.scaleout.ProcessExecutor`: it
    leaves Ctrl-C and SIGTERM to this process, whose interrupt stops it at once (as does
    an exception of ``compute``, raised here), and exits within
    :data:`trackdecay.scaleout.PARENT_CHECK_INTERVAL` if this process is killed. Where no
    figure workers are forked (:func:`forks_figure_workers`: no fork, one core),
    ``compute()`` runs in this process and nothing warms up ahead.

    Parameters
    ----------
    compute : callable
        ``compute() -> xarray.Dataset``; sent to the forked process, so picklable (a
        module-level function or a ``functools.partial`` of one). A progress bar it
        draws is drawn by that process on the same stderr.

    Returns
    -------
    xarray.Dataset
        What ``compute()`` returned.
    """
    if not forks_figure_workers():
        return compute()
    with ProcessExecutor(1) as computing:
        dataset = computing.submit(compute)
        warm_up()
        return dataset.result()


class FigureWorkers:
    """The processes that draw the figures of ``write_report``.

    Up to :data:`FIGURE_WORKERS` forked processes (none where the system cannot fork, or on
    one core: the figures are then drawn in this process). Each is ready to draw as soon as
    it starts: forked from a process that has warmed up (:func:`warm_up`), it inherits
    that; otherwise it imports matplotlib and draws one small figure itself. They exit as
    soon as their parent is gone. :func:`~trackdecay.report.write_report` forks its own
    after the Dataset exists (they inherit it, and hold the run folder's lock);
    ``trackdecay paper`` computes the study on one process meanwhile
    (:func:`compute_for_report`). Started earlier and passed to
    ``write_report(..., workers=...)``, they are sent the Dataset with every figure (and
    unpickle it once); they are an executor too (:meth:`map_as_completed`), so that a
    computation can run on them before they draw. Use as a context manager (or call
    :meth:`close`).

    Parameters
    ----------
    processes : int, optional
        Number of processes (default: :data:`FIGURE_WORKERS`, at most the number of cores).
    """

    def __init__(self, processes: int | None = None) -> None:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        self.processes = _default_processes() if processes is None else int(processes)
        #: the token of the report whose Dataset the workers inherited (forked meanwhile)
        self.inherited = _SHARED.get("token")
        self.pool: Any = None
        if self.processes > 1 and fork_available():
            # xarray looks for dask's array type (importing dask.array, 0.5 s) once per
            # process: here, once for all, and this process would do it when computing
            xr.DataArray(np.zeros(1))
            with forking():
                # this process's objects out of the workers' garbage collections: a
                # collection there would write into every page they share with this one
                # (copy on write; measured: 0.7 s of the workers' CPU in trackdecay paper)
                gc.freeze()
                try:
                    self.pool = ProcessPoolExecutor(
                        self.processes,
                        mp_context=mp.get_context("fork"),
                        initializer=_start_worker,
                        initargs=(os.getpid(),),
                    )
                    self.pool.submit(_ready)  # forks them all now (a fork pool starts at once)
                finally:
                    gc.unfreeze()  # here they are collected as before
        #: where :meth:`map_as_completed` runs tasks (:class:`trackdecay.scaleout.Executor`)
        self.description = (
            f"{self.processes} figure processes" if self.pool is not None else "serial"
        )

    def __enter__(self) -> FigureWorkers:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def map_as_completed(
        self, function: Callable[[T], R], items: Sequence[T]
    ) -> Iterator[tuple[int, R]]:
        """``(index, function(items[index]))`` for every item, in the order they finish, on
        the processes and in this process (:class:`trackdecay.scaleout.Executor`), so that
        ``trackdecay paper`` computes the study on them before they draw.

        The processes take the items from the front; this process, which would only wait,
        takes those not yet started from the back (while the processes still warm up, it is
        the only one computing). The function and the items are pickled to the processes
        and the results back, so a result is the same bit for bit wherever it was computed.
        A task's exception is raised here, and any exit before the last result cancels the
        tasks not yet started.
        """
        if self.pool is None:
            for index, item in enumerate(items):
                yield index, function(item)
            return
        from concurrent.futures import FIRST_COMPLETED, wait

        futures = [self.pool.submit(function, item) for item in items]
        waiting = set(futures)
        index_of = {future: i for i, future in enumerate(futures)}
        last = len(futures) - 1
        finished = False
        try:
            while waiting:
                done = [f for f in waiting if f.done()]
                if not done and last >= 0 and futures[last].cancel():
                    waiting.discard(futures[last])  # not started: computed here
                    yield last, function(items[last])
                    last -= 1
                    continue
                if not done:
                    done = list(wait(waiting, return_when=FIRST_COMPLETED).done)
                for future in sorted(done, key=index_of.__getitem__):
                    waiting.discard(future)
                    yield index_of[future], future.result()
            finished = True
        finally:
            if not finished:
                for future in futures:
                    future.cancel()
                wait(futures)

    def close(self) -> None:
        """Stop the processes (after the figures they are drawing)."""
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)
            self.pool = None


def _takes_style(draw: Callable[..., Any]) -> bool:
    """Whether a draw function takes the :class:`PlotStyle` (``draw(ds, style)``); one that
    takes the Dataset alone draws in the default style."""
    import inspect

    try:
        return len(inspect.signature(draw).parameters) >= 2
    except (TypeError, ValueError):
        return True


def _dataset(token: str, payload: bytes | None) -> xr.Dataset:
    """The Dataset of report ``token``: inherited, kept from an earlier figure, or unpickled
    from ``payload`` (workers started before it was computed)."""
    if _SHARED.get("token") != token:
        if payload is None:  # pragma: no cover - the parent sends it whenever needed
            raise RuntimeError("figure worker without the study's Dataset")
        import pickle

        _SHARED.clear()
        _SHARED.update(token=token, ds=pickle.loads(payload))
    ds: xr.Dataset = _SHARED["ds"]
    return ds


def _render_one(
    index: int,
    token: str,
    payload: bytes | None,
    tmp: Path,
    formats: tuple[str, ...],
    style: PlotStyle,
) -> tuple[str, list[Path]] | None:
    """Draw figure ``index`` of FIGURES into the temp folder ``tmp`` (runs in a worker)."""
    from trackdecay.plotting import save_png
    from trackdecay.report import figures as figs

    ds = _dataset(token, payload)
    spec = figs.FIGURES[index]
    if not spec.applies(ds):
        return None
    try:
        fig, frame = spec.draw(ds, style) if _takes_style(spec.draw) else spec.draw(ds)
    except figs.NotApplicable:
        return None
    stem = spec.file_stem(ds)
    out = []
    for ext in formats:
        path = tmp / "figures" / f"{stem}.{ext}"
        if ext == "png":
            save_png(fig, path, FIGURE_DPI)
        else:
            fig.savefig(path)
        out.append(path.relative_to(tmp))
    figs.close(fig)
    data_path = tmp / "data" / f"{stem}.csv"
    write_csv(frame, data_path, "%.6g")
    out.append(data_path.relative_to(tmp))
    return stem, out


def _render_figures(
    ds: xr.Dataset,
    tmp: Path,
    step: Callable[[str], None],
    formats: Sequence[str],
    style: PlotStyle,
    meanwhile: Callable[[], None],
    workers: FigureWorkers | None = None,
) -> list[tuple[Any, str, list[Path]]]:
    """Render every applicable figure on the ``workers`` (started here when not given);
    ``meanwhile`` runs in this process while they draw."""
    import pickle
    from concurrent.futures import as_completed, wait

    from trackdecay.report import figures as figs

    token = secrets.token_hex(8)
    _SHARED.clear()
    _SHARED.update(token=token, ds=ds)
    own = workers is None
    # the longest first, so that no long figure is left for the end while the other
    # worker waits
    order = sorted(range(len(figs.FIGURES)), key=lambda i: -figs.FIGURES[i].weight)
    results: dict[int, tuple[str, list[Path]] | None] = {}
    futures: dict[Any, int] = {}
    try:
        if workers is None:
            # forked now: they inherit the Dataset (no payload) and the open lock file of
            # the run folder (write_report's _RunLock)
            workers = FigureWorkers()
        payload = None
        if workers.pool is not None and workers.inherited != token:
            # started before the Dataset existed: each task carries it (4 MB for the
            # reference study; a worker unpickles it once)
            payload = pickle.dumps(ds, pickle.HIGHEST_PROTOCOL)
        job = (token, payload, tmp, tuple(formats), style)
        if workers.pool is not None:
            futures = {workers.pool.submit(_render_one, i, *job): i for i in order}
            meanwhile()
            for fut in as_completed(futures):
                i = futures[fut]
                results[i] = fut.result()
                step(figs.FIGURES[i].name)
        else:
            meanwhile()
            for i in order:
                results[i] = _render_one(i, *job)
                step(figs.FIGURES[i].name)
    finally:
        if own and workers is not None:
            workers.close()
        elif futures:  # workers of the caller: nothing of this report left running
            for fut in futures:
                fut.cancel()
            wait(futures)
        _SHARED.clear()
    return [(figs.FIGURES[i], *r) for i, r in sorted(results.items()) if r is not None]
