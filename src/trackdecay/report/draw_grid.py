"""The report's figures beyond the paper's: TDR against the principal Floquet wave, the
generic figures of a user's grid, the percentile bands of random tracks and the supports'
dynamic stiffness (layer 3; the pattern is written at the top of
:mod:`trackdecay.report.draw`, which exports these functions too).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.plotting import (
    frequency_axis,
    nice_ticks,
    receptance_magnitude,
    ticks_in_view,
)
from trackdecay.report.panels import (
    BAND_AXIS,
    COLOURS,
    FREQUENCY_AXIS,
    LINESTYLES,
    MARKERS,
    NotApplicable,
    _ballast_label,
    _bay_index,
    _colour,
    _extra_grid_dims,
    _grid,
    _legend_below,
    _legend_rows,
    _pad_label,
    _panel_title,
    _picker,
    _receptance_axes,
    _receptance_frame,
    _require,
    _scenario_labels,
    _tdr_axes,
    _tidy,
    _title,
)
from trackdecay.report.style import DEFAULT_STYLE, PlotStyle
from trackdecay.study.grid import PAPER_DIMS
from trackdecay.study.settings import position_text

# -- TDR vs the principal Floquet wave (not in the paper) -----------------------------------


def _band_average(ds: xr.Dataset, values: np.ndarray) -> np.ndarray:
    """Mean over each band's frequencies of ``values``, shape ``(frequency,)`` -> shape
    ``(band,)`` (NaN for a band without frequencies; NaN values skipped, as xarray's
    ``mean``, which calls the same ``numpy.nanmean``)."""
    f = ds["frequency"].values
    lower, upper = ds["band_lower"].values, ds["band_upper"].values
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Mean of empty slice", RuntimeWarning)
        means = [
            np.nanmean(values[(f >= lo) & (f < hi)]) for lo, hi in zip(lower, upper, strict=True)
        ]
    return np.asarray(means, dtype=np.float64)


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
    tdr_at = _picker(ds["tdr"].transpose(..., "position", "band"))
    decay_at = _picker(ds["principal_decay_rate"])
    positions, bands = ds["position"].values, ds["band"].values
    for i, pad in enumerate(pads):
        for j, ballast in enumerate(ballasts):
            ax = axes[i, j]
            sel = {"pad": pad, "ballast": ballast, "bay": bay}
            for k, dampers in enumerate(ds["dampers"].values):
                tdr = tdr_at(**sel, dampers=dampers)  # (position, band)
                floquet = _band_average(ds, decay_at(**sel, dampers=dampers))
                # colour: dampers; marker and line style: force position; the Floquet wave a
                # broad translucent line without markers
                for pos_k, pos in enumerate(positions):
                    ax.plot(
                        bands,
                        tdr[pos_k],
                        marker=MARKERS[pos_k % len(MARKERS)],
                        ms=3.5,
                        color=_colour(k),
                        ls=LINESTYLES[pos_k % len(LINESTYLES)],
                        lw=1.2,
                        label=f"TDR {position_text(str(pos))}, {dampers} dampers",
                    )
                ax.plot(
                    bands,
                    floquet,
                    color=_colour(k),
                    lw=4,
                    alpha=0.35,
                    solid_capstyle="round",
                    label=f"principal Floquet wave, {dampers} dampers",
                )
                frame = {
                    "position": np.repeat(positions, bands.size),
                    "band": np.tile(bands, positions.size),
                    "tdr_db_per_m": tdr.ravel(),
                    "floquet_db_per_m": np.tile(floquet, positions.size),
                }
                scalars = {"pad": pad, "ballast": ballast, "bay": bay, "dampers": dampers}
                frames.append(pd.DataFrame({**frame, **scalars}))
            _tdr_axes(ax, bands)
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
    values_at = _picker(da)
    seen: list[np.ndarray] = []
    for sel, _ in _scenario_labels(da, ("support_part", "frequency")):
        values = values_at(**sel)
        if not any(np.array_equal(values, other) for other in seen):
            seen.append(values)
            kept.append((sel, da.sel(**sel)))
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
