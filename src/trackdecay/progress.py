"""Progress of long runs: one callback type and one bar (layer 3).

Every long computation (the study engine, ``trackdecay run``, the report) takes
``progress: Progress``: ``True`` draws a tqdm bar on standard error (none when standard error
is not a terminal: a log file, a pipe, CI), ``False`` shows nothing, and a callable is
called as ``callback(n_done, n_total, label)`` after every step.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from types import TracebackType
from typing import Any

__all__ = ["Progress", "ProgressBar", "ProgressCallback"]

#: ``callback(n_done, n_total, label)``, called after each step.
ProgressCallback = Callable[[int, int, str], None]
#: What a long run accepts as ``progress``.
Progress = bool | ProgressCallback

#: Longest step label shown on the bar [characters].
LABEL_WIDTH = 40


class ProgressBar:
    """Counts the steps of a run on a bar, through a callback, or not at all.

    A run of named steps calls :meth:`step`; a search whose number of steps is not known in
    advance (``total=None``: a counter, no bar) calls :meth:`describe` at each stage and
    :meth:`count` after each evaluation, with a short status after the count.

    Parameters
    ----------
    total : int or None
        Number of steps; ``None`` when it is not known in advance.
    progress : bool or callable
        See the module docstring (a callback is given ``n_total = 0`` when ``total`` is
        ``None``).
    unit : str
        What one step is (``"task"``, ``"scenario"``, ``"file"``, ``"eval"``).
    desc : str, optional
        Text before the bar until the first step names itself.

    Examples
    --------
    >>> with ProgressBar(2, False) as bar:
    ...     bar.step("first")
    ...     bar.step("second")
    >>> with ProgressBar(None, False, unit="eval", desc="fit") as search:
    ...     search.describe("fit: local search")
    ...     search.count("cost 0.25")
    >>> search.done
    1
    """

    def __init__(
        self, total: int | None, progress: Progress, unit: str = "task", desc: str = ""
    ) -> None:
        self.total, self.done = total, 0
        self.label = desc
        self.callback = progress if callable(progress) else None
        self.bar: Any = None
        if progress is True:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total,
                file=sys.stderr,
                unit=unit,
                desc=desc or None,
                leave=False,
                disable=None,
            )

    def step(self, label: str) -> None:
        """Count one finished step called ``label``."""
        self.done += 1
        if self.bar is not None:
            self.bar.set_description(label[:LABEL_WIDTH])
            self.bar.update(1)
        if self.callback is not None:
            self.callback(self.done, self.total or 0, label)

    def describe(self, text: str) -> None:
        """Show ``text`` before the bar (the stage a search is at); counts nothing."""
        self.label = text
        if self.bar is not None:
            self.bar.set_description(text[:LABEL_WIDTH])

    def status(self, text: str) -> None:
        """Show ``text`` after the bar (the best score so far, a cost); counts nothing."""
        if self.bar is not None:
            self.bar.set_postfix_str(text)

    def count(self, status: str | None = None) -> None:
        """Count one step of the current stage (:meth:`describe`), then show ``status``."""
        self.done += 1
        if self.bar is not None:
            if status is not None:
                self.bar.set_postfix_str(status, refresh=False)
            self.bar.update(1)
        if self.callback is not None:
            self.callback(self.done, self.total or 0, self.label)

    def close(self) -> None:
        """Remove the bar from the terminal."""
        if self.bar is not None:
            self.bar.close()

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()
