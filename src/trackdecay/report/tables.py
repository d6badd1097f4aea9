"""Tidy tables of a study Dataset (layer 3): main frequencies, TDR, damper effect.

Column conventions: a grid dim ``bay`` is written ``bay_m``; the bay comes first, then the
other grid dims in grid order, with ``position`` and ``dampers`` placed as the paper's tables
do (``bay_m,pad,ballast,position,dampers,...``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.study.settings import NAMED_POSITIONS, position_text


@dataclass(frozen=True)
class RaiseThreshold:
    """When the dampers count as raising the TDR of a band: an engineering threshold.

    A band counts as raised when the increase ``TDR_with - TDR_without`` reaches
    ``increase`` [dB/m] and/or the ratio ``TDR_with / TDR_without`` reaches ``ratio``
    (``rule="either"`` or ``"both"``). The default, +1 dB/m or +25 %, counts a change of
    about 1 dB in the rail-radiated sound (``10 lg 1.25 = 0.97 dB``; the rail's sound power
    goes as ``1 / TDR``) and any increase of 1 dB/m or more, which is a clear change of the
    decay at any level. A criterion set to ``None`` is not used.
    """

    increase: float | None = 1.0
    """Smallest increase that counts [dB/m]."""
    ratio: float | None = 1.25
    """Smallest ratio with / without that counts [-]."""
    rule: str = "either"
    """``"either"`` criterion suffices, or ``"both"`` are needed."""

    def __post_init__(self) -> None:
        if self.increase is None and self.ratio is None:
            raise ValueError("RaiseThreshold needs an increase [dB/m], a ratio, or both")
        if self.increase is not None and not (math.isfinite(self.increase) and self.increase >= 0):
            raise ValueError(
                f"RaiseThreshold.increase must be a finite decay-rate increase >= 0 dB/m, got "
                f"{self.increase!r}"
            )
        if self.ratio is not None and not (math.isfinite(self.ratio) and self.ratio >= 1):
            raise ValueError(
                f"RaiseThreshold.ratio must be a finite ratio >= 1, got {self.ratio!r}"
            )
        if self.rule not in ("either", "both"):
            raise ValueError(f"RaiseThreshold.rule must be 'either' or 'both', got {self.rule!r}")

    def raised(self, gain: np.ndarray, ratio: np.ndarray) -> np.ndarray:
        """Which bands count as raised, from the increase [dB/m] and the ratio [-]."""
        tests = []
        if self.increase is not None:
            tests.append(np.asarray(gain) >= self.increase)
        if self.ratio is not None:
            tests.append(np.asarray(ratio) >= self.ratio)
        combine = np.logical_or if self.rule == "either" else np.logical_and
        out = tests[0]
        for t in tests[1:]:
            out = combine(out, t)
        return np.asarray(out & (np.asarray(gain) > 0))

    def describe(self) -> str:
        """The criterion in words, e.g. ``by at least 1 dB/m or 25 %``."""
        parts = []
        if self.increase is not None:
            parts.append(f"{self.increase:g} dB/m")
        if self.ratio is not None:
            parts.append(f"{(self.ratio - 1) * 100:g} %")
        return "by at least " + (" or " if self.rule == "either" else " and ").join(parts)


#: The report's threshold for "the dampers raise the TDR": +1 dB/m or +25 %.
DEFAULT_THRESHOLD = RaiseThreshold()


def grid_dims(ds: xr.Dataset) -> list[str]:
    """The scenario-grid dims of the Dataset, in grid order."""
    if "grid_dims" in ds.attrs:
        return list(json.loads(ds.attrs["grid_dims"]))
    return [str(d) for d in ds.dims if d not in ("position", "frequency", "band")]


def _ordered(dims: Sequence[str], with_position: bool, with_dampers: bool) -> list[str]:
    rest = [d for d in dims if d not in ("bay", "dampers")]
    out = (["bay"] if "bay" in dims else []) + rest
    if with_position:
        out.append("position")
    if with_dampers and "dampers" in dims:
        out.append("dampers")
    return out


def _rename(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.rename(columns={"bay": "bay_m"})


def _sort(frame: pd.DataFrame, ds: xr.Dataset, columns: Sequence[str]) -> pd.DataFrame:
    """Sort rows by ``columns`` in the Dataset's coordinate order (not alphabetically)."""
    keys = {}
    for c in columns:
        if c in ds.coords and not pd.api.types.is_numeric_dtype(frame[c]):
            order = {v: i for i, v in enumerate(ds[c].values.tolist())}
            keys[c] = frame[c].map(order)
        else:
            keys[c] = frame[c]
    idx = pd.DataFrame(keys).sort_values(list(columns), kind="stable").index
    return frame.loc[idx].reset_index(drop=True)


def main_frequency_table(ds: xr.Dataset) -> pd.DataFrame:
    """Light-damping main frequencies, one row per bare track (``dampers`` dropped).

    Columns: grid dims, then ``low_resonance_hz, antiresonance_midspan_hz,
    antiresonance_above_sleeper_hz, high_resonance_hz, pinned_pinned_hz``.
    """
    da = ds["main_frequency"]
    if "dampers" in da.dims:
        da = da.isel(dampers=0, drop=True)
    order = _ordered(grid_dims(ds), False, False)
    frame = da.to_dataframe().reset_index()
    wide = frame.pivot_table(
        index=order, columns="feature", values="main_frequency", sort=False, dropna=False
    )
    wide = wide[list(ds["feature"].values)]
    wide.columns = [f"{c}_hz" for c in wide.columns]
    return _rename(_sort(wide.reset_index(), ds, order))


def damped_frequency_table(ds: xr.Dataset) -> pd.DataFrame:
    """Extrema of the damped receptance, one row per scenario and named position.

    A scenario with dampers has the extrema of its own curve (the dampers move them, or level
    them: NaN), beside the same track without dampers.

    Columns: grid dims, ``position`` (and ``dampers``, last), then ``low_resonance_hz,
    antiresonance_hz, high_resonance_hz, pinned_pinned_hz``.
    """
    da = ds["damped_main_frequency"]
    da = da.sel(position=[p for p in da["position"].values if str(p) in NAMED_POSITIONS])
    order = _ordered(grid_dims(ds), True, True)
    frame = da.to_dataframe().reset_index()
    wide = frame.pivot_table(
        index=order,
        columns="damped_feature",
        values="damped_main_frequency",
        sort=False,
        dropna=False,
    )
    wide = wide[list(ds["damped_feature"].values)]
    wide.columns = [f"{c}_hz" for c in wide.columns]
    return _rename(_sort(wide.reset_index(), ds, order))


def tdr_table(ds: xr.Dataset) -> pd.DataFrame:
    """Long TDR table: grid dims, position, dampers, ``band_hz``, ``tdr_db_per_m``."""
    order = _ordered(grid_dims(ds), True, True)
    frame = ds["tdr"].to_dataframe().reset_index()
    frame = _sort(frame[[*order, "band", "tdr"]], ds, [*order, "band"])
    return _rename(frame.rename(columns={"band": "band_hz", "tdr": "tdr_db_per_m"}))


def tdr_wide(ds: xr.Dataset) -> pd.DataFrame:
    """TDR with one column per band (for reading), rows as :func:`tdr_table`."""
    long = tdr_table(ds)
    index = [c for c in long.columns if c not in ("band_hz", "tdr_db_per_m")]
    wide = long.pivot_table(
        index=index, columns="band_hz", values="tdr_db_per_m", sort=False, dropna=False
    )
    wide.columns = [f"{c:g} Hz" for c in wide.columns]
    wide = wide.reset_index()
    ds_cols = ds.rename({"bay": "bay_m"}) if "bay" in ds.dims else ds
    return _sort(wide, ds_cols, index)


def damper_effect_table(
    ds: xr.Dataset, threshold: RaiseThreshold = DEFAULT_THRESHOLD
) -> pd.DataFrame:
    """Per bay, pad, ballast and position: where the dampers raise the TDR and by how much.

    Parameters
    ----------
    ds : xarray.Dataset
        With ``tdr`` and a ``dampers`` dim holding ``"without"`` and ``"with"``.
    threshold : RaiseThreshold
        When a band counts as raised (default: +1 dB/m or +25 %).

    Returns
    -------
    pandas.DataFrame
        The grid dims without ``dampers``, ``position``, ``raised_from_hz``,
        ``raised_to_hz`` (nominal bands bounding the contiguous range of raised bands around
        the largest increase; NaN when no band is raised), ``bands_raised`` (every raised
        band, space separated), ``max_increase_db_per_m``, ``max_increase_band_hz``,
        ``max_increase_ratio`` (with / without at that band) and ``raise_criterion``.
    """
    if "dampers" not in ds.dims or not {"without", "with"} <= set(ds["dampers"].values):
        raise ValueError("the damper effect needs a 'dampers' dim with 'without' and 'with'")
    tdr = ds["tdr"]
    gain = tdr.sel(dampers="with") - tdr.sel(dampers="without")
    ratio = tdr.sel(dampers="with") / tdr.sel(dampers="without")
    order = _ordered([d for d in grid_dims(ds) if d != "dampers"], True, False)
    bands = ds["band"].values
    criterion = threshold.describe()
    rows = []
    stacked = gain.stack(_s=order)
    for key in stacked["_s"].values:
        sel = dict(zip(order, key if isinstance(key, tuple) else (key,), strict=True))
        g = gain.sel(sel).values
        r = ratio.sel(sel).values
        best = int(np.argmax(g))
        raised = threshold.raised(g, r)
        lo = hi = best
        if raised[best]:
            while lo > 0 and raised[lo - 1]:
                lo -= 1
            while hi < len(g) - 1 and raised[hi + 1]:
                hi += 1
        rows.append(
            {
                **sel,
                "raised_from_hz": bands[lo] if raised[best] else np.nan,
                "raised_to_hz": bands[hi] if raised[best] else np.nan,
                "bands_raised": " ".join(f"{b:g}" for b in bands[raised]),
                "max_increase_db_per_m": float(g[best]),
                "max_increase_band_hz": float(bands[best]),
                "max_increase_ratio": float(r[best]),
                "raise_criterion": criterion,
            }
        )
    return _rename(pd.DataFrame(rows))


#: Result columns of :func:`damper_effect_table` (the others are the scenario's coordinates).
EFFECT_RESULTS = (
    "raised_from_hz",
    "raised_to_hz",
    "bands_raised",
    "max_increase_db_per_m",
    "max_increase_band_hz",
    "max_increase_ratio",
    "raise_criterion",
)


def damper_summary(effect: pd.DataFrame) -> list[str]:
    """Sentences: per bay, pad and force position, the band range where the dampers raise
    the TDR (by the table's criterion) and the largest increase.

    The other grid coordinates (ballast, ...) are pooled: the range spans them all and the
    largest increase names where it occurs.
    """
    lines: list[str] = []
    group = [c for c in ("bay_m", "pad", "position") if c in effect.columns]
    if not group or effect.empty:
        return lines
    criterion = str(effect["raise_criterion"].iloc[0]) if "raise_criterion" in effect else ""
    for key, sub in effect.groupby(group, sort=False):
        key_t = key if isinstance(key, tuple) else (key,)
        best = sub.loc[sub["max_increase_db_per_m"].idxmax()]
        lo, hi = sub["raised_from_hz"].min(), sub["raised_to_hz"].max()
        where = ", ".join(
            f"{c} {best[c]}" for c in effect.columns if c not in group and c not in EFFECT_RESULTS
        )
        label = ", ".join(_group_text(g, v) for g, v in zip(group, key_t, strict=True))
        label = label[:1].upper() + label[1:]
        if np.isfinite(lo) and np.isfinite(hi):
            raise_text = f"raise the TDR {criterion} from {lo:g} to {hi:g} Hz".replace("  ", " ")
        else:
            raise_text = f"raise the TDR {criterion} in no band".replace("  ", " ")
        lines.append(
            f"{label}: the dampers {raise_text}; the largest increase is "
            f"{best['max_increase_db_per_m']:.2f} dB/m (×{best['max_increase_ratio']:.2f}) in "
            f"the {best['max_increase_band_hz']:g} Hz band" + (f" ({where})." if where else ".")
        )
    return lines


def _group_text(dim: str, value: object) -> str:
    if dim == "bay_m":
        return f"bay {float(value):g} m"  # type: ignore[arg-type]
    if dim == "pad":
        return f"{value} pads"
    if dim == "position":
        return f"force {position_text(str(value), sentence=True)}"
    return f"{dim} {value}"


#: Columns printed exactly (``%g``) rather than with a fixed number of digits.
EXACT_COLUMNS = {"bay_m", "band_hz", "raised_from_hz", "raised_to_hz", "max_increase_band_hz"}


def _cell(column: object, value: object, digits: int) -> str:
    if isinstance(value, float | np.floating):
        if not np.isfinite(value):
            return "–"
        return f"{value:g}" if column in EXACT_COLUMNS else f"{value:.{digits}f}"
    return str(value)


def markdown(frame: pd.DataFrame, digits: int = 1) -> str:
    """A GitHub-flavoured Markdown table."""

    def cell(v: object, column: object = None) -> str:
        return _cell(column, v, digits)

    head = "| " + " | ".join(map(str, frame.columns)) + " |"
    rule = "|" + "|".join("---" for _ in frame.columns) + "|"
    body = [
        "| " + " | ".join(cell(v, c) for c, v in zip(frame.columns, row, strict=True)) + " |"
        for row in frame.itertuples(False)
    ]
    return "\n".join([head, rule, *body])


def html(frame: pd.DataFrame, digits: int = 1) -> str:
    """An HTML table inside a horizontally scrolling wrapper."""
    from html import escape

    def cell(v: object, column: object = None) -> str:
        return escape(_cell(column, v, digits))

    text_cols = {c for c in frame.columns if not pd.api.types.is_numeric_dtype(frame[c])}
    head = "".join(
        f'<th class="text">{escape(str(c))}</th>'
        if c in text_cols
        else f"<th>{escape(str(c))}</th>"
        for c in frame.columns
    )
    rows = []
    for row in frame.itertuples(False):
        cells = "".join(
            f'<td class="text">{cell(v, c)}</td>' if c in text_cols else f"<td>{cell(v, c)}</td>"
            for c, v in zip(frame.columns, row, strict=True)
        )
        rows.append(f"<tr>{cells}</tr>")
    return (
        f'<div class="table-wrap"><table><thead><tr>{head}</tr></thead>'
        f"<tbody>{''.join(rows)}</tbody></table></div>"
    )


# -- the paper's printed numbers beside ours (reference study) ------------------------------

#: How a main frequency reads in the comparison tables.
FEATURE_TEXT = {
    "low_resonance": "low resonance",
    "antiresonance_midspan": "anti-resonance, mid-span",
    "antiresonance_above_sleeper": "anti-resonance, above sleeper",
    "high_resonance": "high resonance",
    "pinned_pinned": "pinned-pinned resonance",
}
#: Which damped-curve extremum stands beside each light-damping main frequency:
#: ``feature -> (position, damped_feature)``.
DAMPED_COUNTERPART = {
    "low_resonance": ("midspan", "low_resonance"),
    "antiresonance_midspan": ("midspan", "antiresonance"),
    "antiresonance_above_sleeper": ("above_sleeper", "antiresonance"),
    "high_resonance": ("midspan", "high_resonance"),
    "pinned_pinned": ("midspan", "pinned_pinned"),
}
NOT_AVAILABLE_TEXT = "not available"


def _printed_cells(printed: object) -> tuple[float, str]:
    value = getattr(printed, "value", None)
    if value is None:
        return np.nan, NOT_AVAILABLE_TEXT
    note = getattr(printed, "note", "")
    return float(value), f"{getattr(printed, 'source', '')}" + (f"; {note}" if note else "")


def paper_main_frequencies(ds: xr.Dataset) -> pd.DataFrame:
    """Tables 2-3 of the paper beside ours: light damping, damped curve, printed.

    Columns: ``bay_m, pad, ballast, frequency`` (which main frequency), ``computed_hz``
    (light damping, bare track), ``computed_damped_hz`` (the damped curve's extremum: at
    mid-span, above a sleeper for that anti-resonance), ``printed_hz`` (NaN: not available),
    ``difference_hz`` (computed - printed), ``printed_source``.
    """
    from trackdecay.report import paper_values

    light = ds["main_frequency"]
    if "dampers" in light.dims:
        light = light.isel(dampers=0, drop=True)
    damped = ds.get("damped_main_frequency")
    if damped is not None and "dampers" in damped.dims:
        damped = damped.isel(dampers=0, drop=True)
    rows = []
    for bay in ds["bay"].values:
        for pad in ds["pad"].values:
            for ballast in ds["ballast"].values:
                sel = {"bay": bay, "pad": pad, "ballast": ballast}
                for feature in ds["feature"].values:
                    position, extremum = DAMPED_COUNTERPART[str(feature)]
                    value_damped = np.nan
                    if damped is not None and position in damped["position"].values:
                        value_damped = float(
                            damped.sel(sel).sel(position=position, damped_feature=extremum)
                        )
                    key = (float(bay), str(pad), str(ballast), str(feature))
                    printed, source = _printed_cells(
                        paper_values.MAIN_FREQUENCIES.get(key, paper_values.NOT_AVAILABLE)
                    )
                    computed = float(light.sel(sel).sel(feature=feature))
                    rows.append(
                        {
                            "bay_m": float(bay),
                            "pad": str(pad),
                            "ballast": str(ballast),
                            "frequency": FEATURE_TEXT.get(str(feature), str(feature)),
                            "computed_hz": computed,
                            "computed_damped_hz": value_damped,
                            "printed_hz": printed,
                            "difference_hz": computed - printed,
                            "printed_source": source,
                        }
                    )
    return pd.DataFrame(rows)


def paper_pinned_pinned(ds: xr.Dataset) -> pd.DataFrame:
    """The pinned-pinned resonance: ours per bay and pad beside Table 2, Table 3 and the
    paper's text, with the simply supported span as an analytic check.

    Columns: ``bay_m, pad, computed_hz`` (light damping; ballast has no effect within
    0.05 Hz, the largest value is shown), ``simply_supported_span_hz``, ``printed_table_hz``,
    ``difference_table_hz``, ``printed_text_hz``, ``difference_text_hz``, ``note``.
    """
    from trackdecay.features import simply_supported_frequency
    from trackdecay.report import paper_values

    light = ds["main_frequency"].sel(feature="pinned_pinned")
    if "dampers" in light.dims:
        light = light.isel(dampers=0, drop=True)
    scenarios = json.loads(ds.attrs.get("scenarios", "[]"))
    rows = []
    for k, bay in enumerate(ds["bay"].values):
        table = paper_values.PINNED_PINNED.get(f"Table {2 + k}", paper_values.NOT_AVAILABLE)
        text = paper_values.PINNED_PINNED["text"] if k == 0 else paper_values.NOT_AVAILABLE
        span = _span_frequency(scenarios, float(bay), simply_supported_frequency)
        for pad in ds["pad"].values:
            computed = float(light.sel(bay=bay, pad=pad).max())
            printed_table, _ = _printed_cells(table)
            printed_text, _ = _printed_cells(text)
            note = ""
            if np.isfinite(printed_table) and abs(computed - printed_table) > 0.02 * computed:
                note = (
                    f"Table {2 + k} prints {printed_table:g} Hz; the text gives "
                    f"{printed_text:g} Hz and we compute {computed:.1f} Hz: the table cell is "
                    "a slip"
                )
            rows.append(
                {
                    "bay_m": float(bay),
                    "pad": str(pad),
                    "computed_hz": computed,
                    "simply_supported_span_hz": span,
                    "printed_table_hz": printed_table,
                    "difference_table_hz": computed - printed_table,
                    "printed_text_hz": printed_text,
                    "difference_text_hz": computed - printed_text,
                    "note": note,
                }
            )
    return pd.DataFrame(rows)


def _span_frequency(scenarios: list[dict], bay: float, formula: object) -> float:
    """First bending frequency of a simply supported rail span of length ``bay`` [Hz]."""
    from trackdecay.timoshenko import RailProperties

    for scenario in scenarios:
        track = scenario.get("track", {})
        if abs(float(track.get("sleeper_bay", np.nan)) - bay) < 1e-9:
            rail = track["rail"]
            fields = {f: rail[f] for f in RailProperties.__dataclass_fields__ if f in rail}
            return float(formula(RailProperties(**fields), bay))  # type: ignore[operator]
    return float("nan")


def paper_damper_effect(ds: xr.Dataset, effect: pd.DataFrame) -> pd.DataFrame:
    """The largest TDR increase per pad and force position on the paper's Fig. 14 bay (the
    first), and the band range the dampers raise, beside the paper's text.

    Columns: ``bay_m, pad, position, computed_max_increase_db_per_m``, ``band_hz``,
    ``ballast``, ``printed_max_increase_db_per_m``, ``difference_db_per_m``,
    ``computed_raised_from_hz``, ``computed_raised_to_hz``, ``printed_raised``, ``note``.
    """
    from trackdecay.report import paper_values

    bay = float(ds["bay"].values[0])
    on_bay = effect[np.isclose(effect["bay_m"].astype(float), bay)]
    printed_from = paper_values.DAMPER_RAISE_RANGE.value
    lo_to, hi_to = paper_values.DAMPER_RAISE_TO
    printed_range = (
        f"{printed_from:g} to {lo_to:g}-{hi_to:g} Hz" if printed_from is not None else ""
    )
    rows = []
    keys: list[tuple[str, str | None]] = [
        (str(p), str(q)) for p in ds["pad"].values for q in ds["position"].values
    ]
    keys += [(p, None) for p, q in paper_values.LARGEST_INCREASE if q is None]
    for pad, position in keys:
        sub = on_bay[on_bay["pad"] == pad]
        if position is not None:
            sub = sub[sub["position"] == position]
        if sub.empty:
            continue
        best = sub.loc[sub["max_increase_db_per_m"].idxmax()]
        printed, _ = _printed_cells(
            paper_values.LARGEST_INCREASE.get((pad, position), paper_values.NOT_AVAILABLE)
        )
        computed = float(best["max_increase_db_per_m"])
        notes = []
        if position is None:
            notes.append(
                "the source states no force position: ours is the largest over positions "
                f"({position_text(str(best['position']))})"
            )
        reason = paper_values.INCREASE_REASONS.get((pad, position), "")
        if np.isfinite(printed) and abs(computed - printed) > 0.02 * abs(printed) and reason:
            notes.append(reason)
        note = "; ".join(notes)
        rows.append(
            {
                "bay_m": bay,
                "pad": pad,
                "position": position_text(position) if position else "not stated",
                "computed_max_increase_db_per_m": computed,
                "band_hz": float(best["max_increase_band_hz"]),
                "ballast": str(best.get("ballast", "")),
                "printed_max_increase_db_per_m": printed,
                "difference_db_per_m": computed - printed,
                "computed_raised_from_hz": float(sub["raised_from_hz"].min()),
                "computed_raised_to_hz": float(sub["raised_to_hz"].max()),
                "printed_raised": printed_range,
                "note": note,
            }
        )
    return pd.DataFrame(rows)
