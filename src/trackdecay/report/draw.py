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

This module draws the paper's figures; what they share (layout, titles, legends, labels,
:class:`NotApplicable`) is in :mod:`trackdecay.report.panels`, the figures beyond the paper
(Floquet wave, a user's grid, random tracks, support stiffness) in
:mod:`trackdecay.report.draw_grid`; every name of both is importable from here too.
The table of figures, their captions and paper references is :mod:`trackdecay.report.figures`.
matplotlib is imported only in these modules and in :mod:`trackdecay.plotting`, which
nothing in layers 1-2 imports.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.plotting import (
    FEATURE_LABELS,
    frequency_axis,
    log_axis_labels,
    phase_deg,
    receptance_magnitude,
)
from trackdecay.report.draw_grid import _band_average as _band_average
from trackdecay.report.draw_grid import _coordinate_text as _coordinate_text
from trackdecay.report.draw_grid import _distinct_supports as _distinct_supports
from trackdecay.report.draw_grid import _floquet as _floquet
from trackdecay.report.draw_grid import _generic as _generic
from trackdecay.report.draw_grid import _random_bands as _random_bands
from trackdecay.report.draw_grid import _support_stiffness as _support_stiffness
from trackdecay.report.panels import BAND_AXIS as BAND_AXIS
from trackdecay.report.panels import COLOURS as COLOURS
from trackdecay.report.panels import FREQUENCY_AXIS as FREQUENCY_AXIS
from trackdecay.report.panels import HEADER as HEADER
from trackdecay.report.panels import LEFT as LEFT
from trackdecay.report.panels import LEGEND_PAD as LEGEND_PAD
from trackdecay.report.panels import LEGEND_ROW as LEGEND_ROW
from trackdecay.report.panels import LINESTYLES as LINESTYLES
from trackdecay.report.panels import MARKERS as MARKERS
from trackdecay.report.panels import PANEL_TITLE as PANEL_TITLE
from trackdecay.report.panels import RIGHT as RIGHT
from trackdecay.report.panels import NotApplicable as NotApplicable
from trackdecay.report.panels import _ballast_label as _ballast_label
from trackdecay.report.panels import _bay_index as _bay_index
from trackdecay.report.panels import _colour as _colour
from trackdecay.report.panels import _constrained as _constrained
from trackdecay.report.panels import _dim_label as _dim_label
from trackdecay.report.panels import _extra_grid_dims as _extra_grid_dims
from trackdecay.report.panels import _grid as _grid
from trackdecay.report.panels import _legend_below as _legend_below
from trackdecay.report.panels import _legend_rows as _legend_rows
from trackdecay.report.panels import _mn as _mn
from trackdecay.report.panels import _pad_label as _pad_label
from trackdecay.report.panels import _panel_title as _panel_title
from trackdecay.report.panels import _picker as _picker
from trackdecay.report.panels import _plt as _plt
from trackdecay.report.panels import _receptance_axes as _receptance_axes
from trackdecay.report.panels import _receptance_frame as _receptance_frame
from trackdecay.report.panels import _require as _require
from trackdecay.report.panels import _scenario_labels as _scenario_labels
from trackdecay.report.panels import _tdr_axes as _tdr_axes
from trackdecay.report.panels import _tidy as _tidy
from trackdecay.report.panels import _title as _title
from trackdecay.report.panels import close as close
from trackdecay.report.panels import panel_letter as panel_letter
from trackdecay.report.panels import part_label as part_label
from trackdecay.report.style import DEFAULT_STYLE, PlotStyle
from trackdecay.study.grid import PAPER_DIMS
from trackdecay.study.settings import position_text

# -- receptance without dampers: Figs. 2, 3 -------------------------------------------------


def _receptance_by_support(
    bay_index: int,
) -> Callable[..., tuple[Any, pd.DataFrame]]:
    def draw(ds: xr.Dataset, style: PlotStyle = DEFAULT_STYLE) -> tuple[Any, pd.DataFrame]:
        _require(ds, ["receptance"], PAPER_DIMS)
        bay = _bay_index(ds, bay_index)
        sub = ds.receptance.sel(bay=bay, dampers=ds["dampers"].values[0])
        pick = _picker(sub)
        pads, ballasts = ds["pad"].values, ds["ballast"].values
        positions = ds["position"].values
        frequency = ds["frequency"].values
        fig, axes = _grid(len(pads), len(ballasts), height=3.2, legend_rows=1)
        n = 0
        for i, pad in enumerate(pads):
            for j, ballast in enumerate(ballasts):
                ax = axes[i, j]
                for k, pos in enumerate(positions):
                    curve = receptance_magnitude(
                        pick(pad=pad, ballast=ballast, position=pos), style.receptance_db
                    )
                    ax.plot(frequency, curve, color=_colour(k), label=position_text(pos))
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
    pick = _picker(ds.free_wave)
    for k, part in enumerate(ds["part"].values):
        ax = axes[k, 0]
        _snapshot_axes(ax, x, pick(part=part))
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
        pick = _picker(ds.supported_wave)
        for n, f in enumerate(available):
            ax = axes[n // ncols, n % ncols]
            _snapshot_axes(ax, x, pick(wave_frequency=f), sleepers)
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
    regime_at = _picker(regime.transpose(..., "frequency"))
    main_at = _picker(main) if main is not None else None
    for n, key in enumerate(stacked.scenario.values):
        key_t = key if isinstance(key, tuple) else (key,)
        names = [d for d in regime.dims if d != "frequency"]
        sel = dict(zip(names, key_t, strict=True))
        labels.append(_scenario_text(ds, sel))
        for lo, hi, prop in regime_intervals(f, regime_at(**sel).astype(bool)):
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
        if main is not None and main_at is not None:
            for feature, marker in zip(main["feature"].values, "v^sDo", strict=False):
                value = float(main_at(**sel, feature=feature))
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
        pick = _picker(sub)
        pads, ballasts = ds["pad"].values, ds["ballast"].values
        bands = ds["band"].values
        fig, axes = _grid(len(pads), len(ballasts), height=3.6, axis=BAND_AXIS, legend_rows=1)
        n = 0
        for i, pad in enumerate(pads):
            for j, ballast in enumerate(ballasts):
                ax = axes[i, j]
                for k, pos in enumerate(ds["position"].values):
                    ax.plot(
                        bands,
                        pick(pad=pad, ballast=ballast, position=pos),
                        marker=MARKERS[k % len(MARKERS)],
                        ms=4,
                        color=_colour(k),
                        label=position_text(pos),
                    )
                _tdr_axes(ax, bands)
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
    pick = _picker(h)
    for s, stage in enumerate(h["stage"].values):
        for d, damping in enumerate(h["damping"].values):
            v = pick(stage=stage, damping=damping)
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
    pick = _picker(ds[var])
    axis = "band" if tdr else "frequency"
    x = ds[axis].values
    frames = []
    n = 0
    for i, pos in enumerate(positions):
        for j, pad in enumerate(pads):
            ax = axes[i, j]
            for k, (sel, label) in enumerate(line_specs):
                sel = dict(sel)
                sel_bay = sel.pop("bay", bay)
                values = pick(pad=pad, position=pos, bay=sel_bay, **sel)
                style_kw = {
                    "color": COLOURS[k % 2 if n_lines > 2 else k % len(COLOURS)],
                    "ls": LINESTYLES[(k // 2) % len(LINESTYLES)] if n_lines > 2 else "-",
                }
                if tdr:
                    ax.plot(x, values, marker="o", ms=3.5, label=label, **style_kw)
                    data = {"tdr_db_per_m": values}
                else:
                    y = receptance_magnitude(values, style.receptance_db)
                    ax.plot(x, y, lw=1.1, label=label, **style_kw)
                    data = {
                        "receptance_magnitude_m_per_n": np.abs(values),
                        "receptance_phase_deg": np.degrees(np.angle(values)),
                    }
                scalars = {"pad": pad, "position": pos, "bay": sel_bay, **sel}
                frames.append(pd.DataFrame({axis: x, **data, **scalars}))
            if tdr:
                _tdr_axes(ax, x)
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
