"""Figures of result objects, and the one plot style of the package (layer 3).

Imported lazily by the ``.plot`` methods of the results, by the command line's ``--plot``
and by the report's figures (:mod:`trackdecay.report.draw`). Every figure follows one style,
written down here once and applied by the helpers below:

- **frequency** on a logarithmic axis (:func:`frequency_axis`), labelled with plain numbers
  (10, 20, 50, 100, ... Hz), so that resonances at 80, 140 and 260 Hz are as readable as the
  pinned-pinned resonance at 1100 Hz; a one-third-octave band axis (:func:`band_axis`)
  labels every band;
- **receptance** magnitude on a logarithmic axis in m/N (decades written ``10⁻⁹``), or with
  ``db=True`` as ``20 lg(|α| / 1 m/N)`` in dB re 1 m/N (:func:`receptance_axis`,
  :func:`receptance_magnitude`);
- **phase** in degrees, unwrapped the same way everywhere (:func:`phase_deg`; a real,
  undamped transfer function gets its light-damping limit);
- **decay rates** on a logarithmic axis labelled 0.1, 0.2, 0.5, 1, 2, 5, ... dB/m
  (:func:`decay_rate_axis`);
- **legends** with readable words (``mid-span``, not ``midspan``: :func:`position_text`),
  placed beside or below the axes where they would cover the curves
  (:func:`legend_outside`);
- **text** in Unicode (β₁, η, k_p), no TeX math, so that drawing stays cheap;
- a new figure of a ``.plot()`` call uses the constrained layout, so that a later
  ``savefig`` cuts no label.

Every plot function takes ``ax`` (a new figure when ``None``), draws, labels and returns the
axes.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import IO, TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

try:
    import matplotlib
except ImportError as exc:  # pragma: no cover - depends on the installation
    raise ImportError(
        "figures need matplotlib: install trackdecay with the plot extra, "
        "pip install 'trackdecay[plot]'"
    ) from exc

from trackdecay.response import position_text as response_position_text

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from trackdecay.decay_result import DecayRate
    from trackdecay.propagation import Propagation
    from trackdecay.response import Receptance, WaveField


#: How the main frequencies (:data:`trackdecay.features.FEATURES`) read in legends.
FEATURE_LABELS = {
    "low_resonance": "low resonance",
    "antiresonance_midspan": "anti-res. mid-span",
    "antiresonance_above_sleeper": "anti-res. above sleeper",
    "high_resonance": "high resonance",
    "pinned_pinned": "pinned-pinned",
}
#: Size of a new figure of a ``.plot()`` call [in].
FIGURE_SIZE = (6.4, 4.2)
#: Axis label of a receptance magnitude, in m/N and in dB.
RECEPTANCE_LABEL = {False: "Receptance [m/N]", True: "Receptance [dB re 1 m/N]"}
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def use_headless_backend() -> None:
    """Select the Agg backend unless an interactive one is already in use."""
    if matplotlib.get_backend().lower() not in {"agg", "svg", "pdf"}:
        import matplotlib.pyplot as plt

        if not plt.get_fignums():
            matplotlib.use("Agg")


def axes_or_new(ax: Axes | None, figsize: tuple[float, float] = FIGURE_SIZE) -> Axes:
    """``ax``, or the axes of a new figure (constrained layout) when ``ax`` is None."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots(figsize=figsize, layout="constrained")
    return new


def position_text(label: str) -> str:
    """A position label as a legend reads it: ``midspan`` -> ``mid-span``."""
    return response_position_text(str(label))


# -- axes ------------------------------------------------------------------------------------


def nice_ticks(low: float, high: float, steps: Sequence[float] = (1, 2, 5)) -> list[float]:
    """The numbers ``steps x 10^n`` within ``[low, high]`` (for a log axis).

    Returns
    -------
    list of float
    """
    if not (math.isfinite(low) and math.isfinite(high)) or low <= 0 or high < low:
        return []
    out = []
    for exponent in range(math.floor(math.log10(low)), math.ceil(math.log10(high)) + 1):
        for step in steps:
            value = float(f"{step * 10.0**exponent:.12g}")
            if low * (1 - 1e-9) <= value <= high * (1 + 1e-9):
                out.append(value)
    return out


def _plain_number(value: float, _: object = None) -> str:
    return f"{value:g}"


def _decade(value: float, _: object = None) -> str:
    """``10⁻⁹`` for a decade, nothing otherwise (plain text, no TeX)."""
    if value <= 0 or not math.isfinite(value):
        return ""
    exponent = math.log10(value)
    if abs(exponent - round(exponent)) > 1e-6:
        return ""
    return "10" + str(round(exponent)).translate(_SUPERSCRIPT)


def frequency_axis(ax: Axes, low: float, high: float, log: bool = True) -> None:
    """Frequency [Hz] on the x axis from ``low`` to ``high``: log with plain labels (the
    default), or linear."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    ax.set_xlabel("Frequency [Hz]")
    if not log or low <= 0:
        ax.set_xlim(max(low, 0.0), high)
        return
    ax.set_xscale("log")
    ax.set_xlim(low, high)
    ticks = nice_ticks(low, high)
    if len(ticks) < 3:
        ticks = nice_ticks(low, high, (1, 1.5, 2, 3, 5, 7))
    ax.xaxis.set_major_locator(FixedLocator(ticks))
    ax.xaxis.set_major_formatter(FuncFormatter(_plain_number))
    # the 1-2-5 labels are dense enough; minor ticks would cost a third of the drawing
    ax.xaxis.set_minor_locator(NullLocator())


def receptance_magnitude(values: ArrayLike, db: bool = False) -> NDArray[np.float64]:
    """``|α|`` [m/N], or ``20 lg(|α| / 1 m/N)`` [dB re 1 m/N] with ``db``; shape of values."""
    magnitude = np.abs(np.asarray(values))
    if not db:
        return np.asarray(magnitude, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.asarray(20 * np.log10(magnitude), dtype=np.float64)


def _in_view(locator: Any) -> Any:
    """``locator`` giving only the ticks inside the axis's view limits (:func:`ticks_in_view`)."""
    from matplotlib.ticker import Locator

    class InView(Locator):
        def set_axis(self, axis: Any) -> None:
            super().set_axis(axis)
            locator.set_axis(axis)

        def __call__(self) -> Any:
            ticks = np.asarray(locator())
            if self.axis is None:  # pragma: no cover - matplotlib sets the axis first
                return ticks
            low, high = sorted(self.axis.get_view_interval())
            slack = 1e-6 * (high - low)  # those at the limits stay: matplotlib decides
            return ticks[(ticks >= low - slack) & (ticks <= high + slack)]

        def tick_values(self, vmin: float, vmax: float) -> Any:
            return locator.tick_values(vmin, vmax)

        def view_limits(self, vmin: float, vmax: float) -> Any:
            return locator.view_limits(vmin, vmax)

        def nonsingular(self, vmin: float, vmax: float) -> Any:
            return locator.nonsingular(vmin, vmax)

    return InView()


def ticks_in_view(axis: Any) -> None:
    """Let the major and minor locators of ``axis`` (``ax.yaxis``) give only the ticks inside
    its view limits; the figure is drawn the same.

    matplotlib draws no tick outside the view, but makes a tick (three lines and two labels)
    for every location a locator gives, and a log locator gives a decade more on each side:
    of the report's figures, one tick in three was made and never drawn. Call it after
    setting the scale and the locators.
    """
    axis.set_major_locator(_in_view(axis.get_major_locator()))
    axis.set_minor_locator(_in_view(axis.get_minor_locator()))


def log_axis_labels(axis: Any) -> None:
    """Decade labels ``10⁻⁹`` as plain text on a log ``axis`` (``ax.yaxis``), no minor
    labels."""
    from matplotlib.ticker import FuncFormatter, NullFormatter

    ticks_in_view(axis)
    axis.set_major_formatter(FuncFormatter(_decade))
    axis.set_minor_formatter(NullFormatter())


def receptance_axis(ax: Axes, db: bool = False, label: str | None = None) -> None:
    """The y axis of a receptance magnitude: log in m/N, or linear in dB re 1 m/N."""
    from matplotlib.ticker import NullLocator

    ax.set_ylabel(label or RECEPTANCE_LABEL[db])
    if not db:
        ax.set_yscale("log")
        log_axis_labels(ax.yaxis)
        ax.yaxis.set_minor_locator(NullLocator())  # decade grid lines read well enough
    ax.grid(True, which="major", alpha=0.35)


def band_axis(ax: Axes, bands: ArrayLike, fontsize: str = "small") -> None:
    """One-third-octave bands [Hz] on a log x axis, every band labelled (rotated)."""
    from matplotlib.ticker import NullLocator

    nominal = np.asarray(bands, dtype=np.float64)
    ax.set_xscale("log")
    ax.set_xticks(nominal, [f"{b:g}" for b in nominal], rotation=90, fontsize=fontsize)
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("One-third-octave band [Hz]")


def decay_rate_axis(ax: Axes, label: str = "TDR [dB/m]") -> None:
    """Decay rate [dB/m] on a log y axis labelled 0.1, 0.2, 0.5, 1, 2, 5, ..."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullLocator

    ax.set_yscale("log")
    ax.yaxis.set_major_locator(_in_view(LogLocator(subs=(1.0, 2.0, 5.0))))
    ax.yaxis.set_major_formatter(FuncFormatter(_plain_number))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_ylabel(label)
    ax.grid(True, which="major", alpha=0.35)


def phase_deg(values: ArrayLike) -> NDArray[np.float64]:
    """Phase [deg] of a transfer function over frequency, unwrapped.

    A complex (damped) function is unwrapped from ``np.angle``. A real (undamped) one has
    only 0 or 180 deg, and unwrapping cannot tell a resonance from an anti-resonance; it gets
    its light-damping limit: the phase falls by 180 deg through a resonance (a sign change
    where ``|H|`` is large) and rises by 180 deg through an anti-resonance (a sign change
    where ``|H|`` is small).

    Parameters
    ----------
    values : array_like of complex, shape (n_freq,)

    Returns
    -------
    ndarray of float, shape (n_freq,)
    """
    v = np.asarray(values)
    if np.iscomplexobj(v) and not np.all(np.abs(v.imag) <= 1e-12 * np.abs(v)):
        return np.asarray(np.degrees(np.unwrap(np.angle(v))), dtype=np.float64)
    real = v.real
    magnitude = np.abs(real)
    typical = np.median(magnitude)
    phase = np.where(real[0] < 0, -180.0, 0.0) * np.ones(real.size)
    for i in np.flatnonzero(np.sign(real[1:]) != np.sign(real[:-1])):
        step = -180.0 if min(magnitude[i], magnitude[i + 1]) > typical else 180.0
        phase[i + 1 :] += step
    return phase


def legend_outside(ax: Axes, where: str = "right", fontsize: str = "small", **kwargs: Any) -> Any:
    """The legend of ``ax`` beside (``"right"``) or below (``"below"``) it, clear of the
    curves (a constrained-layout figure makes room for it)."""
    if where == "right":
        return ax.legend(
            loc="upper left",
            bbox_to_anchor=(1.02, 1.0),
            borderaxespad=0,
            fontsize=fontsize,
            **kwargs,
        )
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), fontsize=fontsize, **kwargs)


def save_png(fig: Any, path: str | os.PathLike[str] | IO[bytes], dpi: float) -> None:
    """Save ``fig`` as a PNG file at ``dpi``: the pixels of ``fig.savefig(path, dpi=dpi)``
    and its metadata, without the alpha channel when every pixel is opaque (a figure on its
    white background), which halves the time spent compressing and makes a smaller file.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : path or binary file
    dpi : float
        Resolution [dots per inch].
    """
    import io

    from PIL import Image, PngImagePlugin

    def pixels(inches: float) -> int:  # matplotlib's rule: truncated, unless within 1e-8
        value = inches * dpi
        return round(value) if abs(value - round(value)) < 1e-8 else int(value)

    width, height = pixels(fig.get_figwidth()), pixels(fig.get_figheight())
    buffer = io.BytesIO()
    fig.savefig(buffer, format="rgba", dpi=dpi)
    data = buffer.getvalue()
    if len(data) != width * height * 4:  # pragma: no cover - another canvas size rule
        fig.savefig(path, format="png", dpi=dpi)  # drawn again, as matplotlib saves it
        return
    image = Image.frombuffer("RGBA", (width, height), data, "raw", "RGBA", 0, 1)
    if np.frombuffer(data, dtype=np.uint8)[3::4].min() == 255:
        image = image.convert("RGB")
    info = PngImagePlugin.PngInfo()
    info.add_text(
        "Software", f"Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    )
    image.save(path, format="png", pnginfo=info, dpi=(dpi, dpi))


# -- figures of the result objects ----------------------------------------------------------


def plot_receptance(
    receptance: Receptance,
    ax: Axes | None = None,
    db: bool = False,
    log_frequency: bool = True,
    **kwargs: Any,
) -> Axes:
    """``|α|`` against frequency: log frequency, magnitude in m/N (log) or dB re 1 m/N."""
    ax = axes_or_new(ax)
    parts = (receptance.label, position_text(receptance.position_label))
    kwargs.setdefault("label", ", ".join(p for p in parts if p))
    f = receptance.frequency
    ax.plot(f, receptance_magnitude(receptance.values, db), **kwargs)
    positive = f[f > 0]
    if positive.size:
        frequency_axis(ax, float(positive.min()), float(f.max()), log=log_frequency)
    receptance_axis(ax, db)
    ax.legend(fontsize="small")
    return ax


def plot_decay_rate(result: DecayRate, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Decay rate [dB/m] against one-third-octave band [Hz], log axes, every band labelled."""
    ax = axes_or_new(ax)
    kwargs.setdefault("label", result.label or position_text(result.position_label))
    kwargs.setdefault("marker", "o")
    ax.plot(result.band, result.values, **kwargs)
    band_axis(ax, result.band, fontsize="medium")
    decay_rate_axis(ax, "Track decay rate [dB/m]")
    ax.legend(fontsize="small")
    return ax


def plot_wave_field(
    field: WaveField, ax: Axes | None = None, index: int = 0, **kwargs: Any
) -> Axes:
    """Snapshots ``Re(w exp(i omega t))`` at ``t = jT/12``, ``j = 0..6``; legend beside."""
    ax = axes_or_new(ax)
    snaps = field.snapshots(index)
    for j, row in enumerate(snaps):
        ax.plot(field.x, row * 1e9, label=f"t = {j}T/12", **kwargs)
    ax.set_xlabel("Position along the rail [m]")
    ax.set_ylabel("Displacement per force [nm/N]")
    ax.set_title(f"{field.frequency[index]:g} Hz")
    ax.grid(True, alpha=0.3)
    legend_outside(ax, fontsize="x-small")
    return ax


def plot_propagation(result: Propagation, ax: Axes | None = None, **kwargs: Any) -> Axes:
    """Principal Floquet-wave decay rate [dB/m] against frequency [Hz] (log); undamped stop
    bands shaded; legend beside the axes."""
    ax = axes_or_new(ax, (7.6, 4.2))
    kwargs.setdefault("label", result.label or "principal wave")
    ax.plot(result.frequency, result.decay_rate, **kwargs)
    stop = result.stop_band.astype(np.int8)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], stop, [0]])))
    for k, (lo, hi) in enumerate(zip(edges[::2], edges[1::2], strict=True)):
        ax.axvspan(
            result.frequency[lo],
            result.frequency[hi - 1],
            color="0.85",
            zorder=0,
            label="stop band (undamped)" if k == 0 else None,
        )
    f = result.frequency
    positive = f[f > 0]
    if positive.size:
        frequency_axis(ax, float(positive.min()), float(f.max()))
    ax.set_ylabel("Decay rate of the principal wave [dB/m]")
    ax.grid(True, which="major", alpha=0.3)
    legend_outside(ax)
    return ax
