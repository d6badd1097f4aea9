"""Figure of a fit (layer 3), imported lazily by :meth:`FitResult.plot`.

One column per data item: measured against fitted values above (decay rate per band on a log
axis, or receptance magnitude on log-log axes), the residuals [dB] below with the band of
plus/minus one standard deviation. Points left out of the fit (EN 15461 unsuitable bands,
weight 0) are drawn with open grey markers.
"""

from __future__ import annotations

import textwrap
from typing import TYPE_CHECKING

import numpy as np

from trackdecay.calibration.result import display
from trackdecay.plotting import (
    decay_rate_axis,
    frequency_axis,
    log_axis_labels,
    use_headless_backend,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from trackdecay.calibration.result import FitResult, ResidualBlock

#: Width and height of one column of the figure [in].
COLUMN_SIZE = (5.2, 5.0)
_MODEL_NAMES = {"en15461": "EN 15461 virtual measurement", "paper": "paper-style TDR"}


def _decay_panel(block: ResidualBlock, model: str, top: Axes, bottom: Axes) -> None:
    x = np.arange(block.axis.size)
    used = block.used
    top.semilogy(x[used], block.measured[used], "ko", label="measured")
    if (~used).any():
        top.semilogy(
            x[~used],
            block.measured[~used],
            "o",
            color="0.5",
            markerfacecolor="none",
            label="left out (" + "; ".join(sorted({r for r in block.reasons if r})) + ")",
        )
    top.semilogy(x, block.fitted, "C0-", label=f"fitted ({_MODEL_NAMES.get(model, model)})")
    if block.alternative is not None:
        name = _MODEL_NAMES.get(block.alternative_model, block.alternative_model)
        top.semilogy(x, block.alternative, "C1--", linewidth=1, label=f"{name}, same track")
    decay_rate_axis(top, "Decay rate [dB/m]")
    bottom.bar(x[used], block.residual_db[used], color="C0", width=0.6)
    if (~used).any():
        bottom.bar(x[~used], block.residual_db[~used], color="none", edgecolor="0.5", width=0.6)
    bottom.set_xticks(x)
    bottom.set_xticklabels([f"{b:g}" for b in block.axis], rotation=90)
    bottom.set_xlabel("One-third-octave band [Hz]")
    bottom.set_xlim(-0.6, x.size - 0.4)


#: Magnitude of a receptance in the measured quantity: factor omega^k and the axis label.
_QUANTITY_AXIS = {
    "receptance": (0, "Receptance magnitude [m/N]"),
    "mobility": (1, "Mobility magnitude [m/(N s)]"),
    "accelerance": (2, "Accelerance magnitude [m/(N s²)]"),
}


def _response_panel(block: ResidualBlock, top: Axes, bottom: Axes) -> None:
    f = block.axis
    used = block.used
    power, label = _QUANTITY_AXIS.get(block.quantity, _QUANTITY_AXIS["receptance"])
    factor = (2 * np.pi * f) ** power  # |Y| = omega |alpha|, |A| = omega^2 |alpha|
    top.loglog(f, factor * np.abs(block.measured), color="0.3", linewidth=1, label="measured")
    top.loglog(f, factor * np.abs(block.fitted), "C0-", label="fitted")
    top.set_ylabel(label)
    log_axis_labels(top.yaxis)
    bottom.plot(f[used], block.residual_db[used], "C0-", linewidth=1, label="level")
    if block.phase_fitted and block.phase_residual_db is not None:
        bottom.plot(f[used], block.phase_residual_db[used], "C1-", linewidth=1, label="phase")
        bottom.legend(fontsize="x-small")
    frequency_axis(bottom, float(f.min()), float(f.max()))


def plot_fit(result: FitResult, fig: Figure | None = None) -> Figure:
    """Measured against fitted with the residuals below, one column per data item.

    Parameters
    ----------
    result : FitResult
    fig : Figure, optional
        Drawn into (cleared first); default a new figure.

    Returns
    -------
    Figure
    """
    import matplotlib.pyplot as plt

    use_headless_backend()
    n = len(result.blocks)
    if fig is None:
        fig = plt.figure(figsize=(COLUMN_SIZE[0] * n, COLUMN_SIZE[1]), layout="constrained")
    else:
        fig.clear()
    grid = fig.add_gridspec(2, n, height_ratios=(3, 1.3))
    for j, block in enumerate(result.blocks):
        top = fig.add_subplot(grid[0, j])
        bottom = fig.add_subplot(grid[1, j], sharex=top)
        if block.kind == "decay_rate":
            _decay_panel(block, result.model, top, bottom)
            what = "decay rate"
        else:
            _response_panel(block, top, bottom)
            what = block.quantity or "frequency response"
        top.tick_params(labelbottom=False)
        top.set_title(f"{block.measurement}: {what}", fontsize="medium")
        top.grid(True, which="both", alpha=0.3)
        top.legend(fontsize="x-small")
        bottom.axhline(0, color="k", linewidth=0.8)
        sigma = block.sigma_db
        if np.isfinite(sigma) and sigma > 0:
            bottom.axhspan(-sigma, sigma, color="C0", alpha=0.12, linewidth=0)
        bottom.set_ylabel("Residual [dB]")
        bottom.grid(True, which="both", alpha=0.3)
    fitted = ", ".join(f"{p.name} = {display(p.value, p.unit, 3)}" for p in result.parameters)
    text = textwrap.fill(f"rms residual {result.rms_db:.2f} dB; {fitted}", width=80 * n)
    fig.suptitle(text, fontsize="small")
    return fig
