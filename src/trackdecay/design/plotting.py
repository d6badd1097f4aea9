"""Figures of a damper design (layer 3), imported lazily by :class:`DesignResult` methods.

Each ``plot_*`` takes ``ax`` (a new figure when ``None``), draws, labels and returns the axes;
each ``*_figure`` makes the whole figure the ``design`` command saves.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from trackdecay.plotting import axes_or_new, use_headless_backend
from trackdecay.standards import DEFAULT_LIMITS

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from trackdecay.design.result import DesignResult


def plot_front(result: DesignResult, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Objective of the best design against damper mass per bay; the reference damper a star."""
    ax = axes_or_new(ax)
    front = result.front()
    unit = result.objective.unit
    kwargs.setdefault("marker", "o")
    kwargs.setdefault("label", f"designed, {result.stages}-stage {result.layout}")
    ax.plot(front["mass_kg_per_bay"], front["objective"], **kwargs)
    ref = result.reference
    if ref is not None:
        ax.plot(
            [ref.mass_per_bay],
            [ref.value],
            marker="*",
            markersize=12,
            linestyle="none",
            color="black",
            label=f"reference damper ({ref.mass_per_bay:.2f} kg/bay)",
        )
    for _, row in front.iterrows():
        ax.annotate(
            f"{row['objective']:.2f}",
            (row["mass_kg_per_bay"], row["objective"]),
            textcoords="offset points",
            xytext=(4, 4),
            fontsize="x-small",
        )
    ax.margins(x=0.08, y=0.08)
    ax.set_xlabel("Damper mass per sleeper bay [kg]")
    ax.set_ylabel(f"{result.objective.description} [{unit}]", fontsize="small")
    tracks = result.track_labels
    what = tracks[0] if len(tracks) == 1 else f"{result.aggregate.description} of {len(tracks)}"
    ax.set_title(f"Mass vs objective '{result.objective.name}': {what}", fontsize="small")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_tdr(
    result: DesignResult,
    ax: Axes | None = None,
    budget: float | None = None,
    track: int = 0,
    position: int = 0,
) -> Axes:
    """TDR without dampers, with the reference damper, with the design and its STARDAMP-style
    estimate, and the EN ISO 3095 vertical limits, for one track and force position."""
    ax = axes_or_new(ax)
    bands = result.bands.nominal
    design = result.design(budget)
    ax.semilogy(bands, result.tdr_without[track, position], "k-o", ms=3, label="without dampers")
    ref = result.reference
    if ref is not None:
        ax.semilogy(bands, ref.tdr[track, position], "C0-s", ms=3, label="reference damper")
    item = design.evaluated
    ax.semilogy(
        bands, item.tdr[track, position], "C3-o", ms=3, label=f"design {design.budget:g} kg"
    )
    ax.semilogy(
        bands, item.stardamp[track, position], "C3--", lw=1, label="design, STARDAMP estimate"
    )
    limit = DEFAULT_LIMITS.limit(bands, "vertical")
    if np.any(np.isfinite(limit)):
        ax.step(bands, limit, "0.5", where="mid", lw=1, label=f"{DEFAULT_LIMITS.edition} vertical")
    ax.set_xscale("log")
    ax.set_xticks(bands, [f"{b:g}" for b in bands], rotation=90, fontsize="x-small")
    ax.minorticks_off()
    ax.set_xlabel("One-third-octave band [Hz]")
    ax.set_ylabel("Track decay rate [dB/m]")
    ax.set_title(
        f"{result.track_labels[track]}, force {result.force_positions[position]}", fontsize="small"
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small")
    return ax


def front_figure(result: DesignResult) -> Figure:
    """The front on its own figure."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    plot_front(result, ax=ax)
    return fig


def tdr_figure(result: DesignResult, max_panels: int = 6) -> Figure:
    """One panel per track (first force position, up to ``max_panels``): the design at the
    budget nearest the reference damper's mass (else the largest budget)."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    n = min(len(result.tracks), max_panels)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(4.6 * cols, 3.8 * rows), layout="constrained", squeeze=False
    )
    budget = result.reference.mass_per_bay if result.reference is not None else None
    for i, ax in enumerate(axes.ravel()):
        if i < n:
            plot_tdr(result, ax=ax, budget=budget, track=i)
        else:
            ax.set_visible(False)
    return fig


def close(fig: Any) -> None:
    """Release a figure's memory."""
    import matplotlib.pyplot as plt

    plt.close(fig)
