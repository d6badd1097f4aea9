"""Figures of the pass-by noise change (layer 3). Imported lazily by ``NoiseChange.plot``.

Each function follows :mod:`trackdecay.plotting`: take ``ax`` (a new figure when ``None``),
draw, label, return the axes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from trackdecay.plotting import axes_or_new, legend_outside

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from trackdecay.noise.change import NoiseChange


def _band_axis(ax: Axes, result: NoiseChange) -> None:
    ax.set_xscale("log")
    ticks = result.band[::3]
    ax.set_xticks(ticks, [f"{b:g}" for b in ticks])
    ax.minorticks_off()
    ax.set_xlim(result.band[0] / 1.15, result.band[-1] * 1.15)
    ax.grid(True, which="both", alpha=0.3)


def _shade_untreated(ax: Axes, result: NoiseChange) -> None:
    """Grey out the bands without decay rates (there the treatment changes nothing)."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], (~result.treated).astype(int), [0]])))
    for k, (lo, hi) in enumerate(zip(edges[::2], edges[1::2], strict=True)):
        ax.axvspan(
            result.band[lo] / 1.12,
            result.band[hi - 1] * 1.12,
            color="0.92",
            zorder=0,
            label="no decay rate given" if k == 0 else None,
        )


def plot_pass_by_levels(result: NoiseChange, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Rolling-noise components [dB re 1 pW/m] per band, without (solid) and with (dashed)."""
    ax = axes_or_new(ax)
    b = result.band
    ax.plot(b, result.total_level, color="k", lw=2, label="total, without", **kwargs)
    ax.plot(b, result.total_level_with, color="k", lw=2, ls="--", label="total, with")
    ax.plot(b, result.track_level, color="C0", label="track (rail + sleepers), without")
    ax.plot(b, result.track_level_with, color="C0", ls="--", label="track, with")
    ax.plot(b, result.vehicle_level, color="C3", label="vehicle (wheel)")
    if np.any(np.isfinite(result.superstructure_level)):
        ax.plot(b, result.superstructure_level, color="C2", label="superstructure")
    _shade_untreated(ax, result)
    _band_axis(ax, result)
    finite = result.total_level[np.isfinite(result.total_level)]
    ax.set_ylim(float(np.max(finite)) - 60, float(np.max(finite)) + 5)
    ax.set_xlabel("One-third-octave band [Hz]")
    ax.set_ylabel("Sound power level [dB re 1 pW/m]")
    legend_outside(ax)
    return ax


def plot_pass_by_change(result: NoiseChange, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Rail-only change, total (pass-by) change and its limit per band [dB]."""
    ax = axes_or_new(ax)
    b = result.band
    ax.plot(
        b,
        result.rail_change,
        color="C1",
        marker="o",
        ms=3,
        label=f"rail only: {result.a_weighted_rail_change:+.1f} dB(A)",
        **kwargs,
    )
    if not np.allclose(result.track_change, result.rail_change):
        ax.plot(b, result.track_change, color="C0", marker="s", ms=3, label="track term")
    ax.plot(
        b,
        result.total_change,
        color="k",
        marker="o",
        ms=3,
        lw=2,
        label=f"total pass-by: {result.a_weighted_total_change:+.1f} dB(A)",
    )
    limit = np.where(np.isfinite(result.total_change_limit), result.total_change_limit, np.nan)
    ax.plot(b, limit, color="0.4", ls=":", label="limit (track silenced)")
    _shade_untreated(ax, result)
    _band_axis(ax, result)
    low = float(np.nanmin(np.concatenate([result.rail_change, result.total_change])))
    ax.set_ylim(min(low * 1.15, -1.0), max(1.0, float(np.max(result.rail_change)) + 1))
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("One-third-octave band [Hz]")
    ax.set_ylabel("Level change [dB] (negative = quieter)")
    legend_outside(ax)
    return ax


def pass_by_figure(result: NoiseChange) -> Figure:
    """Levels above, changes below, with the settings in the title."""
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(9.6, 7.6), sharex=True, layout="constrained", height_ratios=(3, 2)
    )
    plot_pass_by_levels(result, ax=top)
    plot_pass_by_change(result, ax=bottom)
    top.set_xlabel("")
    s = result.settings
    title = (
        f"Rolling noise, CNOSSOS-EU: track {s['track_class']}, wheel "
        f"{s['wheel_diameter_m'] * 1000:g} mm, {s['speed_km_per_h']:g} km/h"
    )
    if result.label:
        title = f"{result.label}\n{title}"
    top.set_title(title, fontsize="small")
    return fig
