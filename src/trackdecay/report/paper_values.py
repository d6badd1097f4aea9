"""The numbers the reference paper prints, each with where it comes from (data, layer 3).

Fologea, Mazilu, Gheți, Apostol, "Parametric Study on the Effect of Rail Dampers on Track
Decay Rate", Appl. Sci. 14(20), 9541 (2024), prints its main frequencies in Tables 2 (sleeper
bay 0.544 m) and 3 (0.595 m) and the damper effect in its text. The paper itself is not in
this repository, so a printed value is entered here only with a source we can cite that
quotes it; every other cell is ``None`` and the report says "not available".

To fill a cell: replace its ``Printed(None)`` by ``Printed(value, source, note)`` with the
page, table or sentence it comes from. The report's comparison tables
(:func:`trackdecay.report.tables.paper_comparison`) pick it up, with the difference to the
computed value.
"""

from __future__ import annotations

from dataclasses import dataclass

from trackdecay.features import FEATURES
from trackdecay.presets import BALLASTS, BAYS, PADS

__all__ = [
    "DAMPER_RAISE_RANGE",
    "DAMPER_RAISE_TO",
    "INCREASE_REASONS",
    "LARGEST_INCREASE",
    "MAIN_FREQUENCIES",
    "PINNED_PINNED",
    "SOURCE_ISSUE_10",
    "Printed",
]

#: The source of the values we have: the issue that asked for this comparison quotes them
#: from the paper.
SOURCE_ISSUE_10 = "trackdecay issue 10 (items 2 and 3), quoting the paper"


@dataclass(frozen=True)
class Printed:
    """One number as the paper prints it."""

    value: float | None
    """The printed value (``None``: not available to us)."""
    source: str = ""
    """Where the value was read: the paper's table, figure or sentence, or who quotes it."""
    note: str = ""
    """What the value refers to where the source leaves it open."""

    @property
    def available(self) -> bool:
        return self.value is not None


NOT_AVAILABLE = Printed(None)

#: Tables 2-3, cell by cell: ``(bay [m], pad, ballast, feature)`` -> printed [Hz], for the
#: features of :data:`trackdecay.features.FEATURES`. No cell is available to us; the one
#: printed value known from Table 2 cannot be placed in a row (see :data:`PINNED_PINNED`).
MAIN_FREQUENCIES: dict[tuple[float, str, str, str], Printed] = {
    (BAYS[bay], pad, ballast, feature): NOT_AVAILABLE
    for bay in ("short", "long")
    for pad in PADS
    for ballast in BALLASTS
    for feature in FEATURES
}

#: The pinned-pinned resonance as the paper prints it: in Table 2 and in its text.
PINNED_PINNED: dict[str, Printed] = {
    "Table 2": Printed(
        1353.0,
        SOURCE_ISSUE_10,
        "the pinned-pinned column of Table 2 (bay 0.544 m); the source does not say which row",
    ),
    "text": Printed(
        1135.5,
        SOURCE_ISSUE_10,
        "the pinned-pinned resonance of the 0.544 m bay as the text states it",
    ),
    "Table 3": NOT_AVAILABLE,
}

#: The largest TDR increase per (pad, force position), bay 0.544 m (the paper's text, from
#: Fig. 14). ``position=None``: the source does not say which position.
LARGEST_INCREASE: dict[tuple[str, str | None], Printed] = {
    ("soft", "midspan"): NOT_AVAILABLE,
    ("soft", "above_sleeper"): NOT_AVAILABLE,
    ("stiff", "midspan"): NOT_AVAILABLE,
    ("stiff", "above_sleeper"): NOT_AVAILABLE,
    ("stiff", None): Printed(
        4.09,
        SOURCE_ISSUE_10,
        "stiff pads, bay 0.544 m; the force position and ballast are not stated",
    ),
}

#: One-line reasons for a difference between the printed and the computed largest increase
#: that is not small, as measured (``benchmarks/damper_increase_sensitivity.py``).
INCREASE_REASONS: dict[tuple[str, str | None], str] = {
    ("stiff", None): "not from our numerical choices: the truncated solver (N = 61-241) and "
    "partitions of 8-200 bays with 4-64 points per band all give 3.8-3.9 dB/m in the 630 Hz "
    "band (benchmarks/damper_increase_sensitivity.py); the paper's band integration or an "
    "input may differ",
}

#: The band range over which the paper says the dampers raise the TDR [Hz]: from, and the
#: upper end as a range (the text gives 1250-1600 Hz).
DAMPER_RAISE_RANGE = Printed(
    400.0,
    SOURCE_ISSUE_10,
    "the dampers raise the TDR from 400 Hz to 1250-1600 Hz; the paper states no threshold",
)
#: Upper end of :data:`DAMPER_RAISE_RANGE` [Hz].
DAMPER_RAISE_TO = (1250.0, 1600.0)
