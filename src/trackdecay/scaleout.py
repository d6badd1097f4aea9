"""Where the independent tasks of a study run: in this process, or on a Dask cluster (layer 3).

``trackdecay run`` cuts a study into independent tasks (:func:`trackdecay.runner.plan`: one
per scenario, one per shared output, one per group of realisations of a Monte Carlo study).
An :class:`Executor` runs a function over such tasks and hands back each result as it
finishes, so that the runner can store it at once (cache, Zarr) and count it on the
progress bar. Nothing else of the package knows about Dask: the study engine computes one
task, wherever it runs.

- :class:`SerialExecutor`: one task after the other in this process (the API's default:
  nothing is started behind a library call, and a test needs nothing else).
- :class:`ProcessExecutor`: the tasks on worker processes forked from this one (a
  :class:`concurrent.futures.ProcessPoolExecutor`, one process per core): they start in
  milliseconds with every module this process has imported, so that a grid of a few
  seconds gains the second core; they ignore Ctrl-C (this process stops them), and exit by
  themselves when this process is gone (a SIGKILL).
- :class:`DaskExecutor`: the tasks as Dask futures on a ``dask.distributed`` cluster, either
  a :class:`~distributed.LocalCluster` of one single-threaded worker process per core
  started here and closed at the end, or an existing cluster given by its scheduler's
  address (``tcp://host:8786``); results come back as they finish
  (:func:`distributed.as_completed`). Its workers need trackdecay installed (the same
  version: it is part of every cache key, not checked on the workers).

:func:`executor` picks one: ``scheduler`` given -> that cluster; ``workers > 1`` -> a local
cluster of that many workers; ``workers = "auto"`` (the command line's default) -> a local
cluster on every core when there are at least :data:`AUTO_MIN_TASKS` tasks to compute, Dask
is installed and the machine has more than one core, else serial. A cluster takes seconds
to start, a small study less than that: :func:`trackdecay.runner.run_study` therefore
times tasks in its own process first and lets :func:`auto_executor` choose from that time:
serial below :data:`PROCESS_MIN_SECONDS` of work left, forked processes below
:data:`AUTO_MIN_SECONDS` (or without Dask), a local cluster above.

Dask (``dask[distributed]``) is an optional extra: ``pip install 'trackdecay[dask]'``.
"""

from __future__ import annotations

import contextlib
import importlib.util
import logging
import os
import signal
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from types import TracebackType
from typing import TYPE_CHECKING, Any, Literal, Protocol, TypeVar

from trackdecay.errors import UserError

if TYPE_CHECKING:
    from concurrent.futures import Future

__all__ = [
    "AUTO_MIN_SECONDS",
    "AUTO_MIN_TASKS",
    "PROCESS_MIN_SECONDS",
    "DaskExecutor",
    "Executor",
    "ProcessExecutor",
    "SerialExecutor",
    "Workers",
    "auto_executor",
    "dask_available",
    "executor",
    "fork_available",
]

T = TypeVar("T")
R = TypeVar("R")
#: ``"auto"`` or a number of local workers.
Workers = int | Literal["auto"]
#: Fewest tasks to compute for which ``workers="auto"`` starts a local cluster.
AUTO_MIN_TASKS = 8
#: Fewest seconds of serial computing for which ``workers="auto"`` is worth a local cluster
#: (several times its start-up of a few seconds; measured by ``trackdecay run``).
AUTO_MIN_SECONDS = 20.0
#: Fewest seconds of serial computing for which ``workers="auto"`` forks worker processes
#: (a fork takes milliseconds; below this the parallel part would not pay for it).
PROCESS_MIN_SECONDS = 0.25
#: How often a forked worker checks that its parent is alive [s].
PARENT_CHECK_INTERVAL = 0.25
#: Seconds to wait for a stopped worker process to exit.
STOP_TIMEOUT = 5.0
#: Seconds to wait for an existing scheduler to answer.
CONNECT_TIMEOUT = 30
#: How to install the optional dependencies.
INSTALL_HINT = "pip install 'trackdecay[dask]'"


class Executor(Protocol):
    """Runs independent tasks and yields their results as they finish."""

    description: str
    """Where the tasks run, for messages (``"serial"``, ``"Dask: 2 local workers"``)."""

    def map_as_completed(
        self, function: Callable[[T], R], items: Sequence[T]
    ) -> Iterator[tuple[int, R]]:
        """``(index, function(items[index]))`` for every item, in the order they finish.

        An exception of a task is raised here, in the caller.
        """
        ...

    def close(self) -> None:
        """Release what the executor started (workers, connections)."""
        ...

    def __enter__(self) -> Executor: ...

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None: ...


class _Closing:
    def close(self) -> None:  # pragma: no cover - overridden
        """Nothing to release."""

    def __enter__(self: Any) -> Any:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


class SerialExecutor(_Closing):
    """Every task in this process, one after the other, in order."""

    description = "serial"

    def map_as_completed(
        self, function: Callable[[T], R], items: Sequence[T]
    ) -> Iterator[tuple[int, R]]:
        for index, item in enumerate(items):
            yield index, function(item)

    def close(self) -> None:
        """Nothing to release."""


def fork_available() -> bool:
    """Whether worker processes can be forked (POSIX; not Windows)."""
    import multiprocessing

    return "fork" in multiprocessing.get_all_start_methods()


#: The signals that stop a run (Ctrl-C, ``kill``), held back while processes are forked.
STOP_SIGNALS = frozenset({signal.SIGINT, signal.SIGTERM})


@contextlib.contextmanager
def stop_signals_held() -> Iterator[None]:
    """Hold back Ctrl-C and SIGTERM while worker processes are forked; one that arrives
    meanwhile is raised when the block ends.

    A signal's Python handler runs at the next chance the interpreter gets, and during a
    ``fork`` that can be inside one of the functions run after it in the parent
    (``logging`` releasing its lock), where an exception is printed and ignored: the
    interrupt would be lost and the run go on. Here the signals are blocked in this thread
    (a worker forked meanwhile starts with them blocked and unblocks them itself:
    :func:`init_forked_worker`), and one that another thread receives is only noted by a
    handler that raises nothing, then raised again at the end. Nothing is held outside the
    main thread (Python runs signal handlers there only).
    """
    if threading.current_thread() is not threading.main_thread() or not hasattr(
        signal, "pthread_sigmask"
    ):
        yield
        return
    caught: list[int] = []

    def note(signum: int, frame: object) -> None:
        caught.append(signum)

    handlers = {number: signal.getsignal(number) for number in STOP_SIGNALS}
    # a handler not set from Python (None) could not be put back: those are left in place
    swapped = {n: h for n, h in handlers.items() if h is not None}
    for number in swapped:
        signal.signal(number, note)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
    try:
        yield
    finally:
        try:
            for number, handler in swapped.items():
                signal.signal(number, handler)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a blocked one arrives now
        for signum in dict.fromkeys(caught):
            signal.raise_signal(signum)


@contextlib.contextmanager
def forking() -> Iterator[None]:
    """The block in which this process forks worker processes: Ctrl-C and SIGTERM held
    back (:func:`stop_signals_held`) and Python's warning about ``fork()`` in a process
    with threads (Python >= 3.12; the threads are a progress bar's monitor, whose locks the
    workers never take) silenced."""
    with warnings.catch_warnings(), stop_signals_held():
        warnings.simplefilter("ignore", DeprecationWarning)
        yield


def init_forked_worker(parent: int) -> None:
    """Initializer of a forked worker: no BLAS threads of its own (one process per core),
    Ctrl-C and SIGTERM left to the parent (which stops the workers), and an exit within
    :data:`PARENT_CHECK_INTERVAL` of the parent's: a worker of a parent killed with SIGKILL
    would otherwise wait for tasks for ever (its siblings hold the task pipe open). The
    workers of :class:`ProcessExecutor` and the report's figure workers
    (:class:`trackdecay.report.FigureWorkers`) start with it.

    Parameters
    ----------
    parent : int
        Process id of the parent (read in the parent, before the fork).
    """
    from threadpoolctl import threadpool_limits

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):  # held back at the fork
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    threadpool_limits(1)

    def watch() -> None:
        while True:
            if os.getppid() != parent:
                os._exit(1)
            time.sleep(PARENT_CHECK_INTERVAL)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


class ProcessExecutor(_Closing):
    """Tasks on worker processes forked from this one (module docstring).

    The function and the tasks are pickled to the workers, the results back, so a result is
    the same, bit for bit, as the one computed in this process. An exception of a task is
    raised in the caller (the other tasks are cancelled); an interrupt (Ctrl-C, SIGTERM
    raised as an exception) or any other exit from :meth:`map_as_completed` stops the
    workers at once.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes (default: the machine's cores).
    """

    def __init__(self, workers: int | None = None) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        n_workers = workers or os.cpu_count() or 1
        self._pool = ProcessPoolExecutor(
            n_workers,
            mp_context=multiprocessing.get_context("fork"),
            initializer=init_forked_worker,
            initargs=(os.getpid(),),
        )
        self.description = f"{n_workers} local process{'es' * (n_workers != 1)}"

    def map_as_completed(
        self, function: Callable[[T], R], items: Sequence[T]
    ) -> Iterator[tuple[int, R]]:
        """``(index, function(items[index]))`` in the order they finish; every task is
        submitted (and the workers forked) before this returns, so that this process can do
        other work (import xarray) while they compute."""
        if not items:
            return iter(())
        with forking():  # the workers are forked at the first submit
            futures = {self._pool.submit(function, item): i for i, item in enumerate(items)}
        return self._as_completed(futures)

    def submit(self, function: Callable[..., R], *args: Any, **kwargs: Any) -> Future[R]:
        """``function(*args, **kwargs)`` on a worker, started now; its future.

        For one long task that this process waits for after doing something else
        meanwhile (``trackdecay paper`` computes the study on one worker while it gets
        ready to draw); leaving the ``with`` block by an exception (or Ctrl-C, SIGTERM)
        stops the worker at once, as for :meth:`map_as_completed`.
        """
        with forking():  # as in map_as_completed: the fork may happen here
            return self._pool.submit(function, *args, **kwargs)

    def _as_completed(self, futures: dict[Any, int]) -> Iterator[tuple[int, Any]]:
        from concurrent.futures import as_completed

        finished = False
        try:
            for future in as_completed(futures):
                yield futures[future], future.result()
            finished = True
        finally:
            if not finished:
                self._stop()

    def _stop(self) -> None:
        """Cancel what has not started and end the workers now (a task may take seconds).

        The workers are read before the pool is shut down: ``shutdown`` forgets them (so
        terminating them afterwards would reach none, and a worker in a long task would run
        it to the end); each is waited for, so that none is left when this returns."""
        terminate = getattr(self._pool, "terminate_workers", None)  # Python >= 3.14
        if terminate is not None:
            terminate()  # shuts the pool down too
            return
        processes = list((getattr(self._pool, "_processes", None) or {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(STOP_TIMEOUT)

    def close(self) -> None:
        """Wait for the workers to exit."""
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        if kind is not None:  # an error or an interrupt in the caller: no waiting for tasks
            self._stop()
        self.close()


def dask_available() -> bool:
    """Whether ``dask.distributed`` can be imported (the ``dask`` extra)."""
    return importlib.util.find_spec("distributed") is not None


def _distributed() -> Any:
    if not dask_available():
        raise UserError(
            f"running on Dask (--workers N > 1, --scheduler) needs dask.distributed: {INSTALL_HINT}"
        )
    import distributed

    return distributed


class DaskExecutor(_Closing):
    """Tasks as futures on a ``dask.distributed`` cluster (module docstring).

    Parameters
    ----------
    scheduler : str, optional
        Address of an existing cluster's scheduler (``tcp://127.0.0.1:8786``); it is used,
        not closed.
    workers : int, optional
        Number of worker processes of the local cluster started when no scheduler is given
        (default: the machine's cores), one thread each.
    """

    def __init__(self, scheduler: str | None = None, workers: int | None = None) -> None:
        distributed = _distributed()
        self._as_completed = distributed.as_completed
        self.cluster: Any = None
        if scheduler is not None:
            try:
                self.client = distributed.Client(scheduler, timeout=CONNECT_TIMEOUT)
            except (OSError, TimeoutError) as exc:
                raise UserError(
                    f"--scheduler {scheduler!r}: no Dask scheduler answers there ({exc})"
                ) from None
            n = len(self.client.scheduler_info().get("workers", {}))
            self.description = f"Dask: scheduler {scheduler} ({n} workers)"
            return
        n_workers = workers or os.cpu_count() or 1
        self.cluster = distributed.LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            host="127.0.0.1",
            silence_logs=logging.ERROR,
        )
        self.client = distributed.Client(self.cluster)
        self.description = f"Dask: {n_workers} local worker{'s' * (n_workers != 1)}"

    def map_as_completed(
        self, function: Callable[[T], R], items: Sequence[T]
    ) -> Iterator[tuple[int, R]]:
        if not items:
            return
        futures = self.client.map(function, list(items), pure=False)
        index = {future.key: i for i, future in enumerate(futures)}
        try:
            for future in self._as_completed(futures):
                result = future.result()
                yield index[future.key], result
                future.release()
        finally:
            self.client.cancel(futures)

    def close(self) -> None:
        """Close the connection and the local cluster (an external cluster keeps running)."""
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def executor(
    workers: Workers = 1, scheduler: str | None = None, n_tasks: int | None = None
) -> SerialExecutor | DaskExecutor:
    """The executor for ``workers`` / ``scheduler`` (module docstring).

    Parameters
    ----------
    workers : int or "auto"
        ``1``: serial; ``N > 1``: a local Dask cluster of ``N`` workers; ``"auto"``: a local
        cluster on every core for at least :data:`AUTO_MIN_TASKS` tasks, else serial.
    scheduler : str, optional
        Address of an existing Dask scheduler (then ``workers`` must be ``1`` or ``"auto"``).
    n_tasks : int, optional
        Number of tasks to compute (for ``"auto"``).

    Returns
    -------
    SerialExecutor or DaskExecutor
    """
    if workers != "auto" and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise UserError(f"--workers = {workers!r} must be 'auto' or an integer >= 1")
    if scheduler is not None:
        if workers not in (1, "auto"):
            raise UserError(
                "--workers and --scheduler exclude each other: an existing cluster has its "
                "own workers"
            )
        return DaskExecutor(scheduler=scheduler)
    if workers == "auto":
        cores = os.cpu_count() or 1
        large = n_tasks is None or n_tasks >= AUTO_MIN_TASKS
        if large and cores > 1 and dask_available():
            return DaskExecutor(workers=cores)
        return SerialExecutor()
    if workers == 1:
        return SerialExecutor()
    return DaskExecutor(workers=workers)


def auto_executor(
    n_tasks: int, seconds_each: float
) -> SerialExecutor | ProcessExecutor | DaskExecutor:
    """The executor of ``workers="auto"`` for ``n_tasks`` tasks that take ``seconds_each``
    in this process (measured): serial below :data:`PROCESS_MIN_SECONDS` of work or on one
    core, forked processes below :data:`AUTO_MIN_SECONDS` (or without Dask), else a local
    Dask cluster on every core.

    Returns
    -------
    SerialExecutor, ProcessExecutor or DaskExecutor
    """
    cores = os.cpu_count() or 1
    seconds = seconds_each * n_tasks
    if cores < 2 or n_tasks < 2 or seconds < PROCESS_MIN_SECONDS:
        return SerialExecutor()
    if seconds >= AUTO_MIN_SECONDS and n_tasks >= AUTO_MIN_TASKS and dask_available():
        return DaskExecutor(workers=cores)
    if fork_available():
        return ProcessExecutor(min(cores, n_tasks))
    if n_tasks >= AUTO_MIN_TASKS and dask_available():
        return DaskExecutor(workers=cores)
    return SerialExecutor()
