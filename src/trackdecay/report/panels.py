"""What the report's draw functions share: layout (:func:`_grid`: margins in inches),
titles, legends below the panels, labels of parts and scenarios, the checks that raise
:class:`NotApplicable` (layer 3; the pattern the draw functions follow is written at the top
of :mod:`trackdecay.report.draw`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.plotting import (
    band_axis,
    decay_rate_axis,
    frequency_axis,
    receptance_axis,
    use_headless_backend,
)
from trackdecay.report.style import PlotStyle
from trackdecay.study.grid import PAPER_DIMS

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
    """``da`` as a tidy table: one column per dim (its coordinate) and ``name`` for the
    values, one row per element in C order (``da.to_dataframe()`` without the other
    coordinates, built from the numpy arrays)."""
    return _tidy_columns(da, {name: da.values})


def _tidy_columns(da: xr.DataArray, columns: dict[str, np.ndarray]) -> pd.DataFrame:
    """A tidy table of ``da``'s dims (their coordinates, or positions where a dim has
    none) and ``columns``, arrays of ``da``'s shape, flattened in C order."""
    if da.ndim == 0:
        return pd.DataFrame({key: [np.asarray(v).item()] for key, v in columns.items()})
    grids = np.meshgrid(*(da[d].values for d in da.dims), indexing="ij")
    table: dict[str, Any] = {str(d): g.ravel() for d, g in zip(da.dims, grids, strict=True)}
    table.update({key: np.asarray(v).ravel() for key, v in columns.items()})
    return pd.DataFrame(table)


def _receptance_frame(da: xr.DataArray) -> pd.DataFrame:
    """Tidy table of complex receptances ``da`` [m/N]: magnitude [m/N] and phase [deg]."""
    values = da.values
    return _tidy_columns(
        da,
        {
            "receptance_magnitude_m_per_n": np.abs(values),
            "receptance_phase_deg": np.degrees(np.angle(values)),
        },
    )


def _picker(da: xr.DataArray) -> Any:
    """``pick(**labels)``: the numpy values of ``da.sel(**labels)`` (exact labels), by
    indexing ``da.values``: each dim's labels are looked up once, not at every call (an
    ``.sel`` builds new indexes each time)."""
    values = da.values
    where = {d: {v: i for i, v in enumerate(da[d].values.tolist())} for d in da.dims}

    def pick(**labels: Any) -> np.ndarray:
        unknown = set(labels) - set(where)
        if unknown:
            raise KeyError(f"no dim {', '.join(sorted(unknown))} in {da.name}")
        index = tuple(where[d][labels[d]] if d in labels else slice(None) for d in da.dims)
        return np.asarray(values[index])

    return pick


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


def close(fig: Any) -> None:
    """Release a figure's memory."""
    _plt().close(fig)
