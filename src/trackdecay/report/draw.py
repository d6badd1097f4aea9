"""The panels of the report's figures, drawn from a study Dataset (layer 3).

Every draw function follows one pattern (python-control's ``ctrlplot`` in spirit):

- it takes the Dataset of :func:`trackdecay.study.compute_study` and a :class:`PlotStyle`
  (log or linear frequency, receptance in m/N or dB) and nothing else;
- it checks what it needs first (:func:`_require`: variables and dims) and raises
  :class:`NotApplicable` when the Dataset lacks it, so that the report skips the figure;
- it draws on a figure of its own laid out like the paper's panels, with panel titles
  ``(a) ...`` (:func:`panel_letter`), units on every axis, one colour per line family
  (:data:`COLOURS`) and the package's one plot style (:mod:`trackdecay.plotting`: log
  frequency axis, decade labels, unwrapped phase, readable legend entries, no TeX);
- the legend shared by the panels goes below them (:func:`_legend_below`), clear of the
  curves;
- the layout is fixed (:func:`_grid`: margins in inches for the titles, tick labels and
  legend), not computed by matplotlib's constrained layout, which costs a second pass over
  every text; the one figure whose labels have a length of the user's choosing (the wave
  regimes, one row label per scenario) keeps the constrained layout;
- it returns ``(figure, data)``: the matplotlib figure and a :class:`pandas.DataFrame` of
  exactly what is drawn (written beside the figure as CSV).

The table of figures, their captions and paper references is :mod:`trackdecay.report.figures`.
matplotlib is imported only here and in :mod:`trackdecay.plotting`, which nothing in layers
1-2 imports.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.plotting import (
    FEATURE_LABELS,
    band_axis,
    decay_rate_axis,
    frequency_axis,
    log_axis_labels,
    nice_ticks,
    phase_deg,
    receptance_axis,
    receptance_magnitude,
    ticks_in_view,
    use_headless_backend,
)
from trackdecay.report.style import DEFAULT_STYLE, PlotStyle
from trackdecay.study.grid import PAPER_DIMS
from trackdecay.study.settings import position_text

LINESTYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v", "P")
#: Colour cycle (matplotlib tab10) used consistently across figures.
COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:orange", "tab:purple", "tab:brown")

#: Fixed layout [in]: left margin and gap between columns (y tick labels and axis label).
LEFT = 0.9
#: Right margin [in].
RIGHT = 0.25
#: Above each row of axes: the panel title [in].
PANEL_TITLE = 0.32
#: Below each row: tick labels and axis label of a frequency axis / of a band axis [in].
FREQUENCY_AXIS = 0.58
BAND_AXIS = 0.82
#: The figure's title [in].
HEADER = 0.42
#: One row of a legend below the panels [in], and the padding around it.
LEGEND_ROW = 0.21
LEGEND_PAD = 0.22


class NotApplicable(Exception):
    """The Dataset lacks what the figure needs."""


def panel_letter(index: int) -> str:
    """Letter of panel ``index`` in reading order: a, b, ..., z, aa, ab, ..."""
    letters = "abcdefghijklmnopqrstuvwxyz"
    text = ""
    n = index + 1
    while n > 0:
        n, rest = divmod(n - 1, 26)
        text = letters[rest] + text
    return text


def _require(ds: xr.Dataset, variables: Sequence[str], dims: Sequence[str] = ()) -> None:
    missing = [v for v in variables if v not in ds] + [d for d in dims if d not in ds.dims]
    if missing:
        raise NotApplicable(f"needs {', '.join(missing)}")
    extra = _extra_grid_dims(ds, variables)
    if set(PAPER_DIMS) <= set(dims) and extra:
        # the paper's panels hold its four dims; a grid over more (a rail, a sleeper
        # parameter) is drawn by the generic figures
        raise NotApplicable(f"the grid also varies {', '.join(extra)}")


def _extra_grid_dims(ds: xr.Dataset, variables: Sequence[str]) -> list[str]:
    """Grid dims of the ``variables`` beyond the paper's (pad, ballast, bay, dampers)."""
    axes = ("position", "frequency", "band", *PAPER_DIMS)
    dims = [str(d) for v in variables for d in ds[v].dims if d not in axes]
    return list(dict.fromkeys(dims))


def _plt() -> Any:
    use_headless_backend()
    import matplotlib.pyplot as plt

    return plt


def _legend_rows(n_entries: int, ncols: int) -> int:
    return max(1, math.ceil(n_entries / max(ncols, 1)))


def _grid(
    nrows: int,
    ncols: int,
    width: float = 11.0,
    height: float = 3.4,
    *,
    axis: float = FREQUENCY_AXIS,
    legend_rows: int = 0,
    header: float = HEADER,
    **kw: Any,
) -> Any:
    """A figure of ``nrows x ncols`` axes in a fixed layout.

    Parameters
    ----------
    width : float
        Figure width [in]; widened so that every axes is at least 2.6 in wide.
    height : float
        Height of one row: panel title, axes, tick labels and axis label [in].
    axis : float
        Room below each row for its x tick labels and x label [in].
    legend_rows : int
        Rows of a legend below the panels (:func:`_legend_below`).
    header : float
        Room for the figure title [in].
    """
    plt = _plt()
    width = max(width, LEFT + RIGHT + ncols * 2.6 + (ncols - 1) * LEFT)
    footer = legend_rows * LEGEND_ROW + LEGEND_PAD if legend_rows else 0.0
    total = header + nrows * height + footer
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, total), squeeze=False, **kw)
    axes_width = (width - LEFT - RIGHT - (ncols - 1) * LEFT) / ncols
    axes_height = height - axis - PANEL_TITLE
    fig.subplots_adjust(
        left=LEFT / width,
        right=1 - RIGHT / width,
        top=1 - (header + PANEL_TITLE) / total,
        bottom=(footer + axis) / total,
        wspace=LEFT / axes_width,
        hspace=(axis + PANEL_TITLE) / axes_height,
    )
    return fig, axes


def _constrained(nrows: int, ncols: int, width: float, height: float, **kw: Any) -> Any:
    """A figure in matplotlib's constrained layout (labels of unknown length)."""
    plt = _plt()
    return plt.subplots(
        nrows, ncols, figsize=(width, height), layout="constrained", squeeze=False, **kw
    )


def _title(fig: Any, text: str, fontsize: str = "large") -> None:
    """The figure's title, at the top of the room :func:`_grid` keeps for it."""
    height = fig.get_figheight()
    fig.suptitle(text, y=1 - 0.08 / height, va="top", fontsize=fontsize)


def _legend_below(fig: Any, handles: Sequence[Any], labels: Sequence[str], ncols: int) -> None:
    """The panels' shared legend, centred in the room :func:`_grid` keeps below them."""
    height = fig.get_figheight()
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.06 / height),
        ncols=ncols,
        fontsize="small",
        frameon=True,
    )


def _mn(value: float) -> str:
    return f"{value / 1e6:g} MN/m"


def part_label(ds: xr.Dataset, part: str, value: Any, symbol: str | None = None) -> str:
    """``pad 60 MN/m`` (with ``symbol``: ``k_p = 60 MN/m``) when the grid has the part's
    stiffness coordinate, else ``pad <label>``; ``part`` is ``"pad"`` or ``"ballast"``."""
    coord = f"{part}_stiffness"
    if coord in ds.coords:
        stiffness = _mn(float(ds[coord].sel({part: value})))
        return f"{symbol} = {stiffness}" if symbol else f"{part} {stiffness}"
    return f"{part} {value}"


def _pad_label(ds: xr.Dataset, pad: Any) -> str:
    """``pad 60 MN/m`` (or the label) for panel titles and legends."""
    return part_label(ds, "pad", pad)


def _ballast_label(ds: xr.Dataset, ballast: Any) -> str:
    """``ballast 40 MN/m`` (or the label) for panel titles and legends."""
    return part_label(ds, "ballast", ballast)


def _bay_index(ds: xr.Dataset, index: int) -> float:
    bays = ds["bay"].values
    if index >= bays.size:
        raise NotApplicable(f"needs at least {index + 1} bays")
    return float(bays[index])


def _tidy(da: xr.DataArray, name: str) -> pd.DataFrame:
    frame = da.rename(name).to_dataframe().reset_index()
    keep = [c for c in frame.columns if c in da.dims or c == name]
    return frame[keep]


def _receptance_frame(da: xr.DataArray) -> pd.DataFrame:
    mag = _tidy(abs(da), "receptance_magnitude_m_per_n")
    mag["receptance_phase_deg"] = np.degrees(np.angle(da.values)).ravel()
    return mag


def _receptance_axes(ax: Any, ds: xr.Dataset, style: PlotStyle) -> None:
    f = ds["frequency"].values
    frequency_axis(ax, float(f.min()), float(f.max()), log=style.log_frequency)
    receptance_axis(ax, style.receptance_db)


def _tdr_axes(ax: Any, bands: np.ndarray) -> None:
    band_axis(ax, bands)
    decay_rate_axis(ax)


def _panel_title(ax: Any, index: int, text: str) -> None:
    # y given: matplotlib does not move the title over top tick labels (there are none),
    # which would cost a layout pass over every tick label
    ax.set_title(f"({panel_letter(index)}) {text}", fontsize="medium", loc="left", y=1.0)


def _colour(k: int) -> str:
    return COLOURS[k % len(COLOURS)]


# -- receptance without dampers: Figs. 2, 3 -------------------------------------------------


def _receptance_by_support(
    bay_index: int,
) -> Callable[..., tuple[Any, pd.DataFrame]]:
    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        _require(ds, ["receptance"], PAPER_DIMS)
        bay = _bay_index(ds, bay_index)
        sub = ds.receptance.sel(bay=bay, dampers=ds["dampers"].values[0])
        pads, ballasts = ds["pad"].values, ds["ballast"].values
        positions = ds["position"].values
        fig, axes = _grid(len(pads), len(ballasts), height=3.2, legend_rows=1)
        n = 0
        for i, pad in enumerate(pads):
            for j, ballast in enumerate(ballasts):
                ax = axes[i, j]
                for k, pos in enumerate(positions):
                    curve = receptance_magnitude(
                        sub.sel(pad=pad, ballast=ballast, position=pos).values,
                        style.receptance_db,
                    )
                    ax.plot(ds["frequency"], curve, color=_colour(k), label=position_text(pos))
                _receptance_axes(ax, ds, style)
                _panel_title(ax, n, f"{_pad_label(ds, pad)}, {_ballast_label(ds, ballast)}")
                n += 1
        handles, labels = axes[0, 0].get_legend_handles_labels()
        _legend_below(fig, handles, labels, len(labels))
        _title(fig, f"Point receptance without dampers, sleeper bay {bay:g} m")
        return fig, _receptance_frame(sub)

    return draw


# -- free-rail propagation constants: Fig. 4 -------------------------------------------------


def _fig04(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["free_wavenumber"])
    fig, axes = _grid(1, 1, width=8.0, height=4.6, header=0.1)
    ax = axes[0, 0]
    beta = ds.free_wavenumber
    b1 = np.abs(beta.sel(wave="beta1").values.real)
    b2 = np.abs(beta.sel(wave="beta2").values.real)
    f = ds["frequency"].values
    ax.plot(f, b1, color=COLOURS[0], label="β₁ (evanescent wave)")
    ax.plot(f, b2, color=COLOURS[1], label="β₂ (propagative wave)")
    if "bay" in ds.dims:
        for k, bay in enumerate(ds["bay"].values):
            ax.axhline(
                np.pi / bay,
                color="k",
                ls=LINESTYLES[1 + k % 3],
                lw=1,
                label=f"π/L, L = {bay:g} m ({np.pi / bay:.2f} rad/m)",
            )
    # beta grows like the square root of frequency: a linear axis shows where it meets pi/L
    ax.set_xlim(0, f.max())
    ax.set_ylim(bottom=0)
    ax.set_xlabel("Frequency [Hz]")
    ax.set_ylabel("Propagation constant [rad/m]")
    ax.set_title("Free rail, η = 0", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    frame = pd.DataFrame({"frequency_hz": f, "beta1_per_m": b1, "beta2_per_m": b2})
    return fig, frame


# -- bending-wave snapshots: Figs. 5-7 --------------------------------------------------------


def _snapshot_axes(ax: Any, x: np.ndarray, snaps: np.ndarray, bays: Sequence[float] = ()) -> None:
    plt = _plt()
    cmap = plt.get_cmap("viridis")
    n = snaps.shape[0]
    for j in range(n):
        ax.plot(x, snaps[j] * 1e9, color=cmap(j / max(n - 1, 1)), lw=1.2, label=f"t = {j}T/12")
    for s in bays:
        ax.axvline(s, color="0.6", lw=0.6, zorder=0)
    ax.set_xlim(x.min(), x.max())
    ax.set_xlabel("Distance from the force [m]")
    ax.set_ylabel("Displacement [nm/N]")
    ax.grid(True, alpha=0.3)


def _fig05(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["free_wave"])
    fig, axes = _grid(3, 1, width=9.0, height=2.6, legend_rows=1)
    x = ds["x"].values
    names = {"propagative": "propagative part", "evanescent": "evanescent part", "both": "both"}
    for k, part in enumerate(ds["part"].values):
        ax = axes[k, 0]
        _snapshot_axes(ax, x, ds.free_wave.sel(part=part).values)
        _panel_title(ax, k, names.get(str(part), str(part)))
    handles, labels = axes[0, 0].get_legend_handles_labels()
    _legend_below(fig, handles, labels, 7)
    title = ds.free_wave.attrs.get("long_name", "free rail")
    _title(fig, f"Bending wave, {title}; T = 2π/ω")
    return fig, _tidy(ds.free_wave, "displacement_m_per_n")


def _supported_snapshots(
    frequencies: Sequence[float] | None, ncols: int
) -> Callable[..., tuple[Any, pd.DataFrame]]:
    """Snapshots at ``frequencies`` (``None``: every snapshot frequency of the Dataset)."""

    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        _require(ds, ["supported_wave"])
        computed = [float(f) for f in ds["wave_frequency"].values]
        wanted = computed if frequencies is None else frequencies
        available = [f for f in wanted if f in computed]
        if not available:
            raise NotApplicable("none of its frequencies was computed")
        nrows = int(np.ceil(len(available) / ncols))
        fig, axes = _grid(nrows, ncols, width=11.0, height=2.8, legend_rows=1)
        x = ds["x"].values
        bay = _bay_index(ds, 0) if "bay" in ds.dims else None
        sleepers: list[float] = []
        if bay is not None:
            # force at mid-span: sleepers at +-L/2, +-3L/2, ...
            k = np.arange(-50, 51)
            s = (k + 0.5) * bay
            sleepers = list(s[np.abs(s) <= x.max()])
        for n, f in enumerate(available):
            ax = axes[n // ncols, n % ncols]
            _snapshot_axes(ax, x, ds.supported_wave.sel(wave_frequency=f).values, sleepers)
            _panel_title(ax, n, f"{f:g} Hz")
        for n in range(len(available), nrows * ncols):
            axes[n // ncols, n % ncols].set_visible(False)
        handles, labels = axes[0, 0].get_legend_handles_labels()
        _legend_below(fig, handles, labels, 7)
        name = ds["supported_wave"].attrs.get("long_name", "supported rail without damping")
        _title(fig, f"Bending wave, {name}; grey lines: sleepers", fontsize="medium")
        sub = ds.supported_wave.sel(wave_frequency=available)
        return fig, _tidy(sub, "displacement_m_per_n")

    return draw


# -- wave regimes: Fig. 8 ---------------------------------------------------------------------


def _scenario_text(ds: xr.Dataset, sel: dict[str, Any]) -> str:
    parts = []
    for d, v in sel.items():
        if d == "pad":
            parts.append(_pad_label(ds, v))
        elif d == "ballast":
            parts.append(_ballast_label(ds, v))
        elif d == "bay":
            parts.append(f"L = {v:g} m")
        else:
            parts.append(f"{d} {v}")
    return ", ".join(parts)


def _fig08(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["wave_regime"])
    from trackdecay.features import regime_intervals

    regime = ds.wave_regime
    if "dampers" in regime.dims:
        regime = regime.isel(dampers=0)
    main = ds.main_frequency if "main_frequency" in ds else None
    if main is not None and "dampers" in main.dims:
        main = main.isel(dampers=0)
    stacked = regime.stack(scenario=[d for d in regime.dims if d != "frequency"])
    labels = []
    rows = []
    plt = _plt()
    # row labels have the length of the user's coordinates: the constrained layout fits them
    fig, axes = _constrained(1, 1, width=11.0, height=0.55 * stacked.sizes["scenario"] + 2.4)
    ax = axes[0, 0]
    f = ds["frequency"].values
    for n, key in enumerate(stacked.scenario.values):
        key_t = key if isinstance(key, tuple) else (key,)
        names = [d for d in regime.dims if d != "frequency"]
        sel = dict(zip(names, key_t, strict=True))
        labels.append(_scenario_text(ds, sel))
        for lo, hi, prop in regime_intervals(f, stacked.sel(scenario=key).values.astype(bool)):
            ax.barh(
                n,
                hi - lo,
                left=lo,
                height=0.7,
                color="tab:green" if prop else "tab:gray",
                alpha=0.8 if prop else 0.45,
            )
            rows.append(
                {
                    **sel,
                    "start_hz": lo,
                    "end_hz": hi,
                    "regime": "propagative" if prop else "standing",
                }
            )
        if main is not None:
            for feature, marker in zip(main["feature"].values, "v^sDo", strict=False):
                value = float(main.sel(sel).sel(feature=feature))
                if np.isfinite(value):
                    ax.plot(value, n, marker=marker, color="k", ms=5, ls="none")
    ax.set_yticks(range(len(labels)), labels, fontsize="small")
    ax.invert_yaxis()
    frequency_axis(ax, float(f.min()), float(f.max()))
    ax.set_xlabel("Frequency [Hz] (log scale)")
    handles = [
        plt.Rectangle((0, 0), 1, 1, color="tab:green", alpha=0.8, label="propagative (pass band)"),
        plt.Rectangle(
            (0, 0), 1, 1, color="tab:gray", alpha=0.45, label="standing, attenuated (stop band)"
        ),
    ]
    if main is not None:
        for feature, marker in zip(main["feature"].values, "v^sDo", strict=False):
            handles.append(
                ax.plot(
                    [],
                    [],
                    marker=marker,
                    color="k",
                    ls="none",
                    label=FEATURE_LABELS.get(str(feature), str(feature)),
                )[0]
            )
    # below the axes as a figure legend: the constrained layout keeps it clear of the
    # x-axis label for any number of rows
    fig.legend(handles=handles, fontsize="small", loc="outside lower center", ncols=4)
    ax.set_title(
        "Wave regimes of the undamped track without dampers (Floquet pass / stop "
        "bands), main frequencies marked",
        fontsize="medium",
    )
    ax.grid(True, axis="x", alpha=0.3)
    return fig, pd.DataFrame(rows)


# -- TDR without dampers: Figs. 9, 10 --------------------------------------------------------


def _tdr_by_support(bay_index: int) -> Callable[..., tuple[Any, pd.DataFrame]]:
    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        _require(ds, ["tdr"], PAPER_DIMS)
        bay = _bay_index(ds, bay_index)
        sub = ds.tdr.sel(bay=bay, dampers=ds["dampers"].values[0])
        pads, ballasts = ds["pad"].values, ds["ballast"].values
        fig, axes = _grid(len(pads), len(ballasts), height=3.6, axis=BAND_AXIS, legend_rows=1)
        n = 0
        for i, pad in enumerate(pads):
            for j, ballast in enumerate(ballasts):
                ax = axes[i, j]
                for k, pos in enumerate(ds["position"].values):
                    ax.plot(
                        ds["band"],
                        sub.sel(pad=pad, ballast=ballast, position=pos),
                        marker=MARKERS[k % len(MARKERS)],
                        ms=4,
                        color=_colour(k),
                        label=position_text(pos),
                    )
                _tdr_axes(ax, ds["band"].values)
                _panel_title(ax, n, f"{_pad_label(ds, pad)}, {_ballast_label(ds, ballast)}")
                n += 1
        handles, labels = axes[0, 0].get_legend_handles_labels()
        _legend_below(fig, handles, labels, len(labels))
        _title(fig, f"Track decay rate without dampers, sleeper bay {bay:g} m, partition step L/32")
        return fig, _tidy(sub, "tdr_db_per_m")

    return draw


# -- damper transfer functions: Fig. 11 ------------------------------------------------------


def _real_phase_deg(values: np.ndarray) -> np.ndarray:
    """Phase [deg] of a real (undamped) transfer function as the light-damping limit
    (:func:`trackdecay.plotting.phase_deg`, the rule the command line uses too)."""
    return phase_deg(np.asarray(values).real)


def _fig11(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["damper_transfer"])
    h = ds.damper_transfer
    n_lines = h.sizes["stage"] * h.sizes["damping"]
    fig, axes = _grid(1, 2, width=11.0, height=4.2, legend_rows=_legend_rows(n_lines, 4))
    f = ds["frequency"].values
    rows: dict[str, Any] = {"frequency_hz": f}
    for s, stage in enumerate(h["stage"].values):
        for d, damping in enumerate(h["damping"].values):
            v = h.sel(stage=stage, damping=damping).values
            label = f"H{str(stage).translate(str.maketrans('0123456789', '₀₁₂₃₄₅₆₇₈₉'))}, {damping}"
            kw = {"color": _colour(s), "ls": LINESTYLES[d % len(LINESTYLES)]}
            axes[0, 0].plot(f, np.abs(v), label=label, **kw)
            phase = phase_deg(v)
            axes[0, 1].plot(f, phase, label=label, **kw)
            rows[f"h{stage}_{damping}_modulus"] = np.abs(v)
            rows[f"h{stage}_{damping}_phase_deg"] = phase
    nat = json.loads(ds.attrs.get("damper_natural_frequencies_hz", "[]"))
    anti = json.loads(ds.attrs.get("damper_antiresonance_hz", "[]"))
    for ax in axes[0]:
        for v in nat:
            ax.axvline(v, color="0.5", lw=0.8, ls="--")
        for v in anti:
            ax.axvline(v, color="0.5", lw=0.8, ls=":")
        frequency_axis(ax, float(f.min()), float(f.max()), log=style.log_frequency)
        ax.grid(True, which="major", alpha=0.3)
    axes[0, 0].set_yscale("log")
    log_axis_labels(axes[0, 0].yaxis)
    axes[0, 0].set_ylabel("Modulus [-]")
    axes[0, 1].set_ylabel("Phase [deg]")
    axes[0, 1].set_yticks(range(-360, 1, 45))
    _panel_title(axes[0, 0], 0, "modulus")
    _panel_title(axes[0, 1], 1, "phase")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    _legend_below(fig, handles, labels, 4)
    text = ", ".join(f"{v:.0f}" for v in nat)
    _title(
        fig,
        f"Damper transfer functions Hⱼ = zⱼ/w; resonances {text} Hz (dashed), "
        f"anti-resonance {', '.join(f'{v:.0f}' for v in anti)} Hz (dotted)",
        fontsize="medium",
    )
    return fig, pd.DataFrame(rows)


# -- without / with dampers: Figs. 12-15 -----------------------------------------------------


def _by_position_pad(
    ds: xr.Dataset,
    var: str,
    bay_index: int,
    lines: Callable[[xr.Dataset], list[tuple[dict, str]]],
    title: str,
    tdr: bool,
    style: PlotStyle,
) -> tuple[Any, pd.DataFrame]:
    _require(ds, [var], PAPER_DIMS)
    if ds.sizes["dampers"] < 2:
        raise NotApplicable("needs with and without dampers")
    bay = _bay_index(ds, bay_index)
    pads, positions = ds["pad"].values, ds["position"].values
    line_specs = lines(ds)
    n_lines = len(line_specs)
    fig, axes = _grid(
        len(positions),
        len(pads),
        height=3.6 if tdr else 3.3,
        axis=BAND_AXIS if tdr else FREQUENCY_AXIS,
        legend_rows=_legend_rows(n_lines, 4),
    )
    frames = []
    n = 0
    for i, pos in enumerate(positions):
        for j, pad in enumerate(pads):
            ax = axes[i, j]
            for k, (sel, label) in enumerate(line_specs):
                sel = dict(sel)
                sel_bay = sel.pop("bay", bay)
                da = ds[var].sel(pad=pad, position=pos, bay=sel_bay, **sel)
                style_kw = {
                    "color": COLOURS[k % 2 if n_lines > 2 else k % len(COLOURS)],
                    "ls": LINESTYLES[(k // 2) % len(LINESTYLES)] if n_lines > 2 else "-",
                }
                if tdr:
                    ax.plot(
                        ds["band"].values, da.values, marker="o", ms=3.5, label=label, **style_kw
                    )
                else:
                    y = receptance_magnitude(da.values, style.receptance_db)
                    ax.plot(ds["frequency"].values, y, lw=1.1, label=label, **style_kw)
                frame = (_tidy(da, "tdr_db_per_m") if tdr else _receptance_frame(da)).assign(
                    pad=pad, position=pos, bay=sel_bay, **sel
                )
                frames.append(frame)
            if tdr:
                _tdr_axes(ax, ds["band"].values)
            else:
                _receptance_axes(ax, ds, style)
            _panel_title(ax, n, f"{position_text(pos)}, {_pad_label(ds, pad)}")
            n += 1
    handles, labels = axes[0, 0].get_legend_handles_labels()
    _legend_below(fig, handles, labels, 4)
    _title(fig, title.format(bay=bay))
    frame = pd.concat(frames, ignore_index=True)
    return fig, frame


def _without_with(ds: xr.Dataset) -> list[tuple[dict, str]]:
    out = []
    for ballast in ds["ballast"].values:
        for dampers in ds["dampers"].values:
            out.append(
                (
                    {"ballast": ballast, "dampers": dampers},
                    f"{_ballast_label(ds, ballast)}, {dampers} dampers",
                )
            )
    return out


def _two_bays(ds: xr.Dataset) -> list[tuple[dict, str]]:
    if ds.sizes["bay"] < 2:
        raise NotApplicable("needs two bays")
    with_d = ds["dampers"].values[-1]
    ballast = ds["ballast"].values[0]
    return [
        ({"ballast": ballast, "dampers": with_d, "bay": float(b)}, f"L = {b:g} m, with dampers")
        for b in ds["bay"].values
    ]


def _fig12_13(bay_index: int) -> Callable[..., tuple[Any, pd.DataFrame]]:
    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        return _by_position_pad(
            ds,
            "receptance",
            bay_index,
            _without_with,
            "Point receptance without / with dampers, sleeper bay {bay:g} m",
            tdr=False,
            style=style,
        )

    return draw


def _fig14(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    return _by_position_pad(
        ds,
        "tdr",
        0,
        _without_with,
        "Track decay rate without / with dampers, sleeper bay {bay:g} m",
        tdr=True,
        style=style,
    )


def _fig15(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["tdr"], PAPER_DIMS)
    ballast = _ballast_label(ds, ds["ballast"].values[0])
    return _by_position_pad(
        ds,
        "tdr",
        0,
        _two_bays,
        "Track decay rate with dampers, sleeper bay "
        + " vs ".join(f"{b:g}" for b in ds["bay"].values)
        + f" m, {ballast}",
        tdr=True,
        style=style,
    )


# -- TDR vs the principal Floquet wave (not in the paper) -----------------------------------


def _band_average(ds: xr.Dataset, da: xr.DataArray) -> xr.DataArray:
    """Mean over each band's frequencies of a ``frequency`` DataArray -> ``band``."""
    f = ds["frequency"].values
    lower, upper = ds["band_lower"].values, ds["band_upper"].values
    parts = [
        da.isel(frequency=(f >= lo) & (f < hi)).mean("frequency")
        for lo, hi in zip(lower, upper, strict=True)
    ]
    return xr.concat(parts, dim=ds["band"])


def _floquet(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["tdr", "principal_decay_rate"], PAPER_DIMS)
    bay = _bay_index(ds, 0)
    pads, ballasts = ds["pad"].values, ds["ballast"].values
    n_lines = ds.sizes["dampers"] * (ds.sizes["position"] + 1)
    fig, axes = _grid(
        len(pads),
        len(ballasts),
        height=3.6,
        axis=BAND_AXIS,
        legend_rows=_legend_rows(n_lines, ds.sizes["position"] + 1),
    )
    frames = []
    n = 0
    for i, pad in enumerate(pads):
        for j, ballast in enumerate(ballasts):
            ax = axes[i, j]
            sel = {"pad": pad, "ballast": ballast, "bay": bay}
            for k, dampers in enumerate(ds["dampers"].values):
                tdr = ds["tdr"].sel(**sel, dampers=dampers)
                floquet = _band_average(ds, ds["principal_decay_rate"].sel(**sel, dampers=dampers))
                # colour: dampers; marker and line style: force position; the Floquet wave a
                # broad translucent line without markers
                for pos_k, pos in enumerate(ds["position"].values):
                    ax.plot(
                        ds["band"],
                        tdr.sel(position=pos),
                        marker=MARKERS[pos_k % len(MARKERS)],
                        ms=3.5,
                        color=_colour(k),
                        ls=LINESTYLES[pos_k % len(LINESTYLES)],
                        lw=1.2,
                        label=f"TDR {position_text(str(pos))}, {dampers} dampers",
                    )
                ax.plot(
                    ds["band"],
                    floquet,
                    color=_colour(k),
                    lw=4,
                    alpha=0.35,
                    solid_capstyle="round",
                    label=f"principal Floquet wave, {dampers} dampers",
                )
                frame = tdr.to_dataframe(name="tdr_db_per_m").reset_index()[
                    ["position", "band", "tdr_db_per_m"]
                ]
                frame = frame.merge(
                    floquet.to_dataframe(name="floquet_db_per_m").reset_index()[
                        ["band", "floquet_db_per_m"]
                    ],
                    on="band",
                )
                frames.append(frame.assign(pad=pad, ballast=ballast, bay=bay, dampers=dampers))
            _tdr_axes(ax, ds["band"].values)
            _panel_title(ax, n, f"{_pad_label(ds, pad)}, {_ballast_label(ds, ballast)}")
            n += 1
    handles, labels = axes[0, 0].get_legend_handles_labels()
    _legend_below(fig, handles, labels, ds.sizes["position"] + 1)
    _title(
        fig,
        f"TDR and band-averaged decay 8.686 Re(μ)/L of the principal "
        f"Floquet wave, sleeper bay {bay:g} m",
    )
    return fig, pd.concat(frames, ignore_index=True)


# -- generic figures for grids that are not the paper's --------------------------------------


def _dim_label(da: xr.DataArray, dim: str, value: Any) -> str:
    """Legend text of one grid coordinate, with its unit."""
    if dim == "bay":
        return f"bay {float(value):g} m"
    if dim == "pad" and "pad_stiffness" in da.coords:
        return _pad_label(da.to_dataset(name="_v"), value)
    if dim == "ballast" and "ballast_stiffness" in da.coords:
        return _ballast_label(da.to_dataset(name="_v"), value)
    return f"{dim} {value}"


def _scenario_labels(da: xr.DataArray, skip: Sequence[str]) -> list[tuple[dict, str]]:
    dims = [d for d in da.dims if d not in skip]
    if not dims:
        return [({}, "")]
    stacked = da.stack(_s=dims)
    out = []
    for key in stacked._s.values:
        key_t = key if isinstance(key, tuple) else (key,)
        sel = dict(zip(dims, key_t, strict=True))
        out.append((sel, ", ".join(_dim_label(da, str(d), v) for d, v in sel.items())))
    return out


def _generic(var: str, tdr: bool) -> Callable[..., tuple[Any, pd.DataFrame]]:
    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        _require(ds, [var], ["position"])
        if all(d in ds.dims for d in PAPER_DIMS) and not _extra_grid_dims(ds, [var]):
            raise NotApplicable("the paper's figures cover this grid")
        positions = ds["position"].values
        skip = ("position", "band" if tdr else "frequency")
        scenarios = _scenario_labels(ds[var], skip)
        ncols_legend = 3
        fig, axes = _grid(
            1,
            len(positions),
            height=4.4,
            axis=BAND_AXIS if tdr else FREQUENCY_AXIS,
            legend_rows=_legend_rows(len(scenarios), ncols_legend) if scenarios[0][1] else 0,
            header=0.1,
        )
        for i, pos in enumerate(positions):
            ax = axes[0, i]
            for k, (sel, label) in enumerate(scenarios):
                da = ds[var].sel(position=pos, **sel)
                kw = {"color": _colour(k), "ls": LINESTYLES[(k // len(COLOURS)) % 4]}
                if tdr:
                    ax.plot(ds["band"], da, marker="o", ms=3, label=label or None, **kw)
                else:
                    y = receptance_magnitude(da.values, style.receptance_db)
                    ax.plot(ds["frequency"].values, y, lw=1, label=label or None, **kw)
            if tdr:
                _tdr_axes(ax, ds["band"].values)
            else:
                _receptance_axes(ax, ds, style)
            _panel_title(ax, i, position_text(str(pos)))
        if scenarios[0][1]:
            handles, labels = axes[0, 0].get_legend_handles_labels()
            _legend_below(fig, handles, labels, ncols_legend)
        frame = _tidy(ds[var], "tdr_db_per_m") if tdr else _receptance_frame(ds[var])
        return fig, frame

    return draw


def close(fig: Any) -> None:
    """Release a figure's memory."""
    _plt().close(fig)


# -- random tracks: percentile bands over the realisations, the regular track on top ---------


def _random_bands(tdr: bool) -> Callable[..., tuple[Any, pd.DataFrame]]:
    """Percentile band (5-95 %), median and mean of a Monte Carlo study's receptance or TDR
    (first force bay), one panel per force position and a row per scenario, with the
    regular track's curve on top (when the Dataset holds it)."""
    name = "random_tdr" if tdr else "random_receptance"
    regular_name = "tdr" if tdr else "receptance"
    axis = "band" if tdr else "frequency"

    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        _require(ds, [f"{name}_percentile", f"{name}_mean"], ["position", "percentile"])
        percentile = ds[f"{name}_percentile"].isel(force_bay=0)
        mean = ds[f"{name}_mean"].isel(force_bay=0)
        low, mid, high = (percentile.sel(percentile=p) for p in (5.0, 50.0, 95.0))
        positions = ds["position"].values
        # a row per scenario, labelled by the grid dims that vary
        fixed = [str(d) for d in mean.dims if d not in ("position", axis) and mean.sizes[d] == 1]
        rows = [
            ({**sel, **{d: mean[d].values[0] for d in fixed}}, label)
            for sel, label in _scenario_labels(mean, ("position", axis, *fixed))
        ]
        fig, axes = _grid(
            len(rows),
            len(positions),
            height=4.0,
            axis=BAND_AXIS if tdr else FREQUENCY_AXIS,
            legend_rows=1,
        )

        def shown(data: Any) -> np.ndarray:
            """What the panel draws: the TDR, or |receptance| [m/N] / [dB re 1 m/N]."""
            return np.asarray(data) if tdr else receptance_magnitude(data, style.receptance_db)

        x = ds[axis].values
        frames = []
        n = 0
        for r, (sel, label) in enumerate(rows):
            for c, pos in enumerate(positions):
                ax = axes[r, c]
                at = {"position": pos, **sel}
                ax.fill_between(
                    x,
                    shown(low.sel(at)),
                    shown(high.sel(at)),
                    color=COLOURS[0],
                    alpha=0.25,
                    lw=0,
                    label="5-95 % of the realisations",
                )
                ax.plot(x, shown(mid.sel(at)), color=COLOURS[0], lw=1.2, label="median")
                ax.plot(x, shown(mean.sel(at)), color=COLOURS[0], lw=1, ls="--", label="mean")
                frame = pd.DataFrame({axis: x, "position": pos, **sel})
                for p, da in ((5, low), (50, mid), (95, high)):
                    frame[f"p{p}"] = da.sel(at).values
                frame["mean"] = mean.sel(at).values
                if regular_name in ds:
                    regular = ds[regular_name].sel(at)
                    values = regular.values if tdr else np.abs(regular.values)
                    ax.plot(x, shown(values), color="black", lw=1.2, label="regular track")
                    frame["regular"] = values
                frames.append(frame)
                if tdr:
                    _tdr_axes(ax, x)
                else:
                    _receptance_axes(ax, ds, style)
                text = position_text(str(pos))
                _panel_title(ax, n, f"{text}, {label}" if label else text)
                n += 1
        handles, labels = axes[0, 0].get_legend_handles_labels()
        _legend_below(fig, handles, labels, len(labels))
        bay = int(ds["force_bay"].values[0])
        what = "TDR" if tdr else "Point receptance"
        count = ds.sizes["sample"] if "sample" in ds.dims else ""
        _title(fig, f"{what} of {count} random tracks: force in bay {bay} of the zone")
        return fig, pd.concat(frames, ignore_index=True)

    return draw


# -- dynamic stiffness of the supports (components.md §2; not in the paper) -----------------


def _distinct_supports(da: xr.DataArray) -> list[tuple[str, xr.DataArray]]:
    """One ``(label, curves)`` per distinct support of ``da`` (dims ``support_part``,
    ``frequency`` and the grid's), labelled by the grid coordinates that tell them apart."""
    kept: list[tuple[dict, xr.DataArray]] = []
    for sel, _ in _scenario_labels(da, ("support_part", "frequency")):
        curves = da.sel(**sel)
        if not any(np.array_equal(curves.values, other.values) for _, other in kept):
            kept.append((sel, curves))
    varying = [d for d in (kept[0][0] if kept else {}) if len({str(s[d]) for s, _ in kept}) > 1]
    out = []
    for sel, curves in kept:
        label = ", ".join(_coordinate_text(str(d), sel[d]) for d in varying)
        out.append((label or "every scenario", curves))
    return out


def _coordinate_text(dim: str, value: Any) -> str:
    """A grid coordinate as the study file names it (``pad zener``, ``bay 0.6 m``,
    ``sleeper.youngs_modulus = 3e+10``): the pad's label, not its nominal stiffness, since
    the figure shows the stiffness itself."""
    if dim == "bay":
        return f"bay {float(value):g} m"
    if isinstance(value, (float, np.floating)):
        return f"{dim} = {float(value):g}"
    return f"{dim} {value}"


def _support_stiffness(
    ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE
) -> tuple[Any, pd.DataFrame]:
    _require(ds, ["support_stiffness"])
    da = ds["support_stiffness"]
    frequency = ds["frequency"].values
    supports = _distinct_supports(da)
    labels_ = [label for label, _ in supports]
    ncols = 1 if max(map(len, labels_)) > 60 else 2 if max(map(len, labels_)) > 30 else 3
    shared = labels_ != ["every scenario"]
    rows = _legend_rows(len(labels_), ncols) if shared else 0
    fig, axes = _grid(2, 2, height=3.3, legend_rows=rows)
    for k, (label, curves) in enumerate(supports):
        colour = COLOURS[k % len(COLOURS)]
        dash = LINESTYLES[(k // len(COLOURS)) % len(LINESTYLES)]
        pad = curves.sel(support_part="pad").values
        seat = curves.sel(support_part="sleeper_on_ballast").values
        total = curves.sel(support_part="support").values
        axes[0, 0].plot(frequency, np.abs(pad) / 1e6, color=colour, ls=dash, label=label)
        axes[1, 0].plot(frequency, pad.imag / pad.real, color=colour, ls=dash, label=label)
        axes[0, 1].plot(frequency, np.abs(total) / 1e6, color=colour, ls=dash, label=label)
        axes[0, 1].plot(frequency, np.abs(seat) / 1e6, color=colour, ls=":", lw=1.0)
        axes[1, 1].plot(frequency, np.degrees(np.angle(total)), color=colour, ls=dash)
        axes[1, 1].plot(frequency, np.degrees(np.angle(seat)), color=colour, ls=":", lw=1.0)
    titles = (
        ((0, 0), "rail pad: |k_p|", "|K| [MN/m]"),
        ((1, 0), "rail pad: loss factor", "η = Im K / Re K [-]"),
        ((0, 1), "support |k_t| (solid), sleeper on ballast |K_s| (dotted)", "|K| [MN/m]"),
        ((1, 1), "support (solid), sleeper on ballast (dotted): phase", "arg K [deg]"),
    )
    for n, ((i, j), title, ylabel) in enumerate(titles):
        ax = axes[i, j]
        _panel_title(ax, n, title)
        frequency_axis(ax, float(frequency[0]), float(frequency[-1]), log=style.log_frequency)
        ax.set_ylabel(ylabel)
        ax.grid(True, which="major", alpha=0.35)
    from matplotlib.ticker import FuncFormatter, NullFormatter

    for ax in axes[0]:  # stiffness magnitudes on a log axis, 1-2-5 ticks as plain numbers
        ax.set_yscale("log")
        low, high = ax.get_ylim()
        ax.set_yticks(nice_ticks(low, high))
        ax.set_ylim(low, high)
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ticks_in_view(ax.yaxis)
    axes[1, 0].set_ylim(bottom=0)
    axes[1, 1].set_ylim(-5, 185)
    axes[1, 1].set_yticks([0, 45, 90, 135, 180])
    if shared:
        handles, labels = axes[0, 0].get_legend_handles_labels()
        _legend_below(fig, handles, labels, ncols)
    _title(fig, "Dynamic stiffness of the supports")
    frame = _tidy(da.real, "real_n_per_m")
    values = da.values.ravel()
    frame["imag_n_per_m"] = values.imag
    frame["magnitude_n_per_m"] = np.abs(values)
    with np.errstate(divide="ignore", invalid="ignore"):
        frame["loss_factor"] = values.imag / values.real
    frame["phase_deg"] = np.degrees(np.angle(values))
    return fig, frame
