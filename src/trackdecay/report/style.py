"""How the report draws its figures: the options a user chooses (layer 3).

Apart from :mod:`trackdecay.report.draw` so that the command line and the report read the
choice without importing matplotlib (the figure workers import it, while the study is
computed).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DEFAULT_STYLE", "PlotStyle"]


@dataclass(frozen=True)
class PlotStyle:
    """How the report draws a receptance (:mod:`trackdecay.plotting`)."""

    receptance_db: bool = False
    """Receptance in dB re 1 m/N (linear axis) instead of m/N on a log axis."""
    log_frequency: bool = True
    """Frequency on a log axis (the default) instead of a linear one."""


DEFAULT_STYLE = PlotStyle()
