"""Figure of an EN 15461 decay-rate result (layer 3), imported lazily by ``.plot``.

EN 15461 §9.2: the decay rate per one-third-octave band on a logarithmic axis (the standard's
full range is 0.01 to 100 dB/m: ``full_range=True``; by default the axis spans the decades
of the data, the limit and 2 DR_min), here with the ISO 3095 reference-track limit.
Unsuitable bands (value only an upper bound) are drawn with open markers. The EN 15461
values are drawn last and thickest, so that a model's side-by-side columns (paper-style TDR,
principal Floquet wave) never hide them; the legend sits beside the axes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from trackdecay.plotting import axes_or_new, decay_rate_axis, legend_outside, nice_ticks

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from trackdecay.en15461.result import EN15461Result

#: Axis limits of EN 15461 §9.2 [dB/m].
DECAY_AXIS = (0.01, 100.0)

#: Labels of the optional per-band columns drawn beside the EN 15461 values.
_EXTRA_LABELS = {
    "tdr_paper_db_per_m": ("paper-style TDR", "s", "--", "tab:orange"),
    "principal_wave_db_per_m": ("principal Floquet wave", "^", ":", "tab:green"),
    "decay_rate_without_db_per_m": ("EN 15461, without treatment", "D", "-.", "tab:red"),
}


def _axis_range(values: list[np.ndarray]) -> tuple[float, float]:
    """The 1-2-5 steps just around every finite positive value, within :data:`DECAY_AXIS`."""
    data = np.concatenate([np.ravel(v) for v in values])
    data = data[np.isfinite(data) & (data > 0)]
    if data.size == 0:
        return DECAY_AXIS
    steps = nice_ticks(*DECAY_AXIS)
    low = max([s for s in steps if s <= float(data.min()) / 1.1], default=DECAY_AXIS[0])
    high = min([s for s in steps if s >= float(data.max()) * 1.1], default=DECAY_AXIS[1])
    return low, high


def plot_en15461(
    result: EN15461Result,
    ax: Axes | None = None,
    full_range: bool = False,
    valid_up_to: float | None = None,
    **kwargs: Any,
) -> Axes:
    """EN 15461 decay rate [dB/m] against band [Hz], log axis, with the ISO 3095 limit.

    Parameters
    ----------
    result : EN15461Result
    ax : Axes, optional
    full_range : bool
        The standard's axis 0.01-100 dB/m instead of the decades of the data.
    valid_up_to : float, optional
        Highest frequency [Hz] the model behind a virtual measurement represents; the bands
        above are shaded.
    """
    ax = axes_or_new(ax, (7.8, 4.4))
    x = np.arange(result.band.size)
    shown = [result.decay_rate, np.full(1, 2 * result.floor)]
    for key, (text, marker, style, tint) in _EXTRA_LABELS.items():
        if key in result.extra:
            ax.semilogy(
                x,
                result.extra[key],
                marker=marker,
                linestyle=style,
                color=tint,
                lw=1.0,
                ms=4,
                markerfacecolor="none",
                label=text,
                zorder=2,
            )
            shown.append(result.extra[key])
    label = kwargs.pop("label", None) or result.label or "EN 15461 decay rate"
    kwargs.setdefault("color", "tab:blue")
    line = ax.semilogy(x, result.decay_rate, "-", lw=2.2, label=label, zorder=4, **kwargs)[0]
    colour = line.get_color()
    good = result.suitable
    ax.semilogy(x[good], result.decay_rate[good], "o", color=colour, ms=5, zorder=5)
    if (~good).any():
        ax.semilogy(
            x[~good],
            result.decay_rate[~good],
            "o",
            markerfacecolor="white",
            color=colour,
            ms=5,
            zorder=5,
            label="unsuitable band (upper bound)",
        )
    limit = result.limit
    if np.isfinite(limit).any():
        ax.semilogy(
            x,
            limit,
            "k-",
            drawstyle="steps-mid",
            linewidth=1.5,
            label=f"{result.limits.edition} limit ({result.direction})",
            zorder=3,
        )
        shown.append(limit)
    ax.axhline(2 * result.floor, color="grey", linewidth=0.8, linestyle=":", label="2 DR_min")
    if valid_up_to is not None and (result.band > valid_up_to).any():
        first = int(np.argmax(result.band > valid_up_to))
        ax.axvspan(
            first - 0.5,
            x[-1] + 0.5,
            color="0.9",
            zorder=0,
            label=f"above {valid_up_to / 1000:g} kHz: beyond the vertical beam model",
        )
    decay_rate_axis(ax, "Decay rate [dB/m]")
    ax.set_ylim(*(DECAY_AXIS if full_range else _axis_range(shown)))
    ax.set_xlim(-0.5, x[-1] + 0.5)
    ax.set_xticks(x)
    ax.set_xticklabels([f"{b:g}" for b in result.band], rotation=90)
    ax.set_xlabel("One-third-octave band [Hz]")
    legend_outside(ax, fontsize="small")
    return ax
