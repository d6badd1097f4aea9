"""The one progress bar (trackdecay.progress.ProgressBar): named steps, and the counter of a
search whose number of steps is not known in advance (the fit, the damper design)."""

from __future__ import annotations

import io
import sys

import pytest

from trackdecay.progress import ProgressBar


class _Terminal(io.StringIO):
    """Standard error as a terminal (tqdm draws only there)."""

    def isatty(self) -> bool:
        return True


def test_named_steps_reach_the_callback() -> None:
    calls: list[tuple[int, int, str]] = []
    with ProgressBar(2, lambda *a: calls.append(a)) as bar:
        bar.step("first")
        bar.step("second")
    assert calls == [(1, 2, "first"), (2, 2, "second")]


def test_a_counter_reports_its_stage_and_no_total() -> None:
    calls: list[tuple[int, int, str]] = []
    bar = ProgressBar(None, lambda *a: calls.append(a), unit="eval", desc="fit")
    bar.count()
    bar.describe("fit: local search")
    bar.status("cost 0.5")  # shown on a bar only: the callback is told of counts
    bar.count("cost 0.25")
    bar.close()
    assert calls == [(1, 0, "fit"), (2, 0, "fit: local search")]


@pytest.mark.parametrize("total", [None, 3])
def test_the_bar_shows_the_stage_and_the_status(
    monkeypatch: pytest.MonkeyPatch, total: int | None
) -> None:
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with ProgressBar(total, True, unit="eval", desc="fit") as bar:
        bar.describe("fit: local search")
        bar.count("cost 0.25")
        bar.bar.refresh()  # a count redraws at most every 0.1 s: now, for the test
        bar.status("best 0.125")
        bar.count()
        bar.bar.refresh()
        drawn = terminal.getvalue()
    assert "fit: local search" in drawn
    assert "cost 0.25" in drawn
    assert "best 0.125" in drawn
    assert ("2/3" in drawn) == (total == 3)


def test_no_bar_off_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    stream = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stream)
    with ProgressBar(None, True, unit="eval") as bar:
        bar.describe("fit: global search")
        bar.count("cost 1")
    assert stream.getvalue() == ""
    assert bar.done == 1
