"""The figures of the report: a table of name, caption, drawing and paper reference (layer 3).

:data:`FIGURES` lists every figure the report may hold: the reference study's Figs. 2-15,
the TDR against the principal Floquet wave, and generic receptance and TDR figures for
grids that are not the paper's. Each :class:`Figure` is drawn by a function of
:mod:`trackdecay.report.draw` and captioned from the Dataset it was drawn from, so that a
user's study is described as it is (bays in m, stiffnesses, force positions, panels); on
the reference grid (:func:`is_reference`) the caption names the paper's figure.

Adding a figure is one draw function, one caption function and one entry in
:data:`FIGURES`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.presets import BALLASTS, BAYS, PADS
from trackdecay.report.draw import (
    DEFAULT_STYLE,
    NotApplicable,
    PlotStyle,
    _distinct_supports,
    _fig04,
    _fig05,
    _fig08,
    _fig11,
    _fig12_13,
    _fig14,
    _fig15,
    _floquet,
    _generic,
    _random_bands,
    _receptance_by_support,
    _support_stiffness,
    _supported_snapshots,
    _tdr_by_support,
    close,
    panel_letter,
    part_label,
)
from trackdecay.study.settings import position_text

__all__ = [
    "DEFAULT_STYLE",
    "FIGURES",
    "Figure",
    "NotApplicable",
    "PlotStyle",
    "close",
    "is_reference",
]


@dataclass(frozen=True)
class Figure:
    """A figure of the report."""

    name: str
    """Identifier and, on the reference grid, file stem, e.g. ``"fig02"``."""
    caption: Callable[[xr.Dataset], str]
    """What the drawn figure shows, derived from the Dataset (plain text)."""
    draw: Callable[..., tuple[Any, pd.DataFrame]]
    """``draw(ds, style)`` -> ``(figure, data)`` (:mod:`trackdecay.report.draw`)."""
    paper: str = ""
    """The paper's figure this reproduces on the reference grid, e.g. ``"Fig. 2"``."""
    paper_note: str = ""
    """A remark true only of the reference study, added to its caption."""
    stem: Callable[[xr.Dataset], str] | str = ""
    """File stem on a user's grid, named after what the figure shows (default: ``name``)."""
    scope: str = "any"
    """``"reference"``: drawn only on the reference grid; ``"user"``: only on other grids."""
    weight: float = 1.0
    """Time to draw and save it relative to the others (measured on the reference study):
    the figure workers take the longest first."""

    def file_stem(self, ds: xr.Dataset) -> str:
        """The file name (without suffix) of the figure drawn from ``ds``: the paper's
        numbering on the reference grid, what it shows on a user's grid."""
        if is_reference(ds) or not self.stem:
            return self.name
        return self.stem(ds) if callable(self.stem) else self.stem

    def applies(self, ds: xr.Dataset) -> bool:
        """Whether the figure belongs to the report of ``ds`` (its scope)."""
        if self.scope == "any":
            return True
        return is_reference(ds) == (self.scope == "reference")

    def title(self, ds: xr.Dataset) -> str:
        """Caption of the figure drawn from ``ds``; names the paper's figure on the
        reference study's grid (:func:`is_reference`)."""
        text = self.caption(ds)
        if is_reference(ds):
            if text[:2].istitle():  # "Point ..." -> "point ...", but "TDR ..." stays
                text = text[0].lower() + text[1:]
            if self.paper_note:
                text = f"{text} ({self.paper_note})"
            if self.paper:
                return f"{self.paper} of the paper: {text}"
            return f"Not in the paper: {text}"
        return text


def is_reference(ds: xr.Dataset) -> bool:
    """Whether ``ds`` is the reference study's grid: labels, stiffnesses and bays of
    :func:`trackdecay.study.reference_grid`."""
    expected: dict[str, list[Any]] = {
        "pad": list(PADS),
        "ballast": list(BALLASTS),
        "bay": [BAYS["short"], BAYS["long"]],
        "dampers": ["without", "with"],
    }
    for dim, values in expected.items():
        if dim not in ds.dims or ds.sizes[dim] != len(values):
            return False
        if dim == "bay":
            if not np.allclose(ds[dim].values.astype(float), values, rtol=0, atol=1e-9):
                return False
        elif [str(v) for v in ds[dim].values] != values:
            return False
    stiffness = {
        "pad_stiffness": [p.stiffness for p in PADS.values()],
        "ballast_stiffness": [b.stiffness for b in BALLASTS.values()],
    }
    for coord, values in stiffness.items():
        if coord in ds.coords and not np.allclose(ds[coord].values, values, rtol=1e-9):
            return False
    return True


# -- captions: what each figure shows, from the Dataset -------------------------------------


def _and(items: Sequence[str]) -> str:
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def _pad_label(ds: xr.Dataset, pad: Any) -> str:
    """``k_p = 60 MN/m`` (or ``pad <label>``) for captions."""
    return part_label(ds, "pad", pad, "k_p")


def _ballast_label(ds: xr.Dataset, ballast: Any) -> str:
    """``k_b = 40 MN/m`` (or ``ballast <label>``) for captions."""
    return part_label(ds, "ballast", ballast, "k_b")


def _count(n: int, noun: str) -> str:
    return f"{'one' if n == 1 else n} {noun}{'' if n == 1 else 's'}"


def _values(ds: xr.Dataset, dim: str) -> list[Any]:
    return list(ds[dim].values) if dim in ds.dims else []


def _stiffness_list(ds: xr.Dataset, dim: str, symbol: str) -> str:
    coord = f"{dim}_stiffness"
    if coord in ds.coords:
        text = ", ".join(f"{float(v) / 1e6:g}" for v in ds[coord].values)
        return f"{symbol} = {text} MN/m"
    return f"{dim} {', '.join(str(v) for v in _values(ds, dim))}"


def _bays_text(ds: xr.Dataset) -> str:
    bays = [float(b) for b in _values(ds, "bay")]
    if not bays:
        return ""
    word = "sleeper bay" if len(bays) == 1 else "sleeper bays"
    return f"{word} {_and([f'{b:g}' for b in bays])} m"


def _positions_text(ds: xr.Dataset) -> str:
    positions = [position_text(str(p)) for p in _values(ds, "position")]
    n = len(positions)
    return f"{_count(n, 'force position')} ({_and(positions)})" if n > 2 else _and(positions)


def _force_text(ds: xr.Dataset) -> str:
    positions = [position_text(str(p)) for p in _values(ds, "position")]
    if len(positions) > 2:
        return f"{len(positions)} force positions: {_and(positions)}"
    return f"force {_and(positions)}"


def _first_dampers(ds: xr.Dataset) -> str:
    value = str(ds["dampers"].values[0])
    return "without dampers" if value == "without" else f"dampers '{value}'"


def _support_panels(ds: xr.Dataset) -> str:
    """The (pad x ballast) panels of Figs. 2, 3, 9, 10."""
    n = ds.sizes["pad"] * ds.sizes["ballast"]
    return (
        f"{_count(n, 'panel')} ({_stiffness_list(ds, 'pad', 'k_p')}; "
        f"{_stiffness_list(ds, 'ballast', 'k_b')})"
    )


def _position_pad_panels(ds: xr.Dataset) -> str:
    """The (position x pad) panels of Figs. 12-15, as drawn by :func:`_by_position_pad`."""
    panels = [
        f"{position_text(str(pos))}, {_pad_label(ds, pad)}"
        for pos in ds["position"].values
        for pad in ds["pad"].values
    ]
    if len(panels) == 1:
        return f"one panel ({panels[0]})"
    if len(panels) <= 8:
        return "panels " + "; ".join(f"({panel_letter(i)}) {t}" for i, t in enumerate(panels))
    return (
        f"{_count(len(panels), 'panel')}: one row per force position "
        f"({_and([position_text(str(p)) for p in ds['position'].values])}), one column per "
        f"pad ({_stiffness_list(ds, 'pad', 'k_p')})"
    )


def _bay_at(ds: xr.Dataset, index: int) -> str:
    bays = _values(ds, "bay")
    return f"sleeper bay {float(bays[index]):g} m" if index < len(bays) else ""


def _receptance_caption(index: int) -> Callable[[xr.Dataset], str]:
    return lambda ds: (
        f"Point receptance {_first_dampers(ds)}, {_bay_at(ds, index)}: {_support_panels(ds)}, "
        f"{_force_text(ds)}"
    )


def _tdr_caption(index: int) -> Callable[[xr.Dataset], str]:
    return lambda ds: (
        f"TDR {_first_dampers(ds)}, {_bay_at(ds, index)}: {_support_panels(ds)}, {_force_text(ds)}"
    )


def _fig04_caption(ds: xr.Dataset) -> str:
    text = "Propagation constants β1, β2 of the free rail (η = 0)"
    bays = _values(ds, "bay")
    if bays:
        text += f", π/L marked for the {_bays_text(ds)}"
    return text


def _settings(ds: xr.Dataset) -> dict[str, Any]:
    try:
        out = json.loads(ds.attrs.get("settings", "{}"))
    except ValueError:
        return {}
    return out if isinstance(out, dict) else {}


def _fig05_caption(ds: xr.Dataset) -> str:
    f = _settings(ds).get("free_wave_frequency")
    at = f" at {float(f):g} Hz" if f is not None else ""
    return (
        f"Bending wave of the free rail{at} (η = 0): propagative part, evanescent part, "
        "both; t = 0 ... 6T/12"
    )


def _snapshot_track(ds: xr.Dataset) -> str:
    """The bare track of the supported-rail snapshots: the grid's first scenario."""
    try:
        scenarios = json.loads(ds.attrs.get("scenarios", "[]"))
    except ValueError:
        scenarios = []
    parts = []
    if scenarios:
        coords = scenarios[0].get("coords", {})
        for dim, value in coords.items():
            if dim == "dampers":
                continue
            if dim == "pad":
                parts.append(_pad_label(ds, value))
            elif dim == "ballast":
                parts.append(_ballast_label(ds, value))
            elif dim == "bay":
                parts.append(f"sleeper bay {float(value):g} m")
            else:
                parts.append(f"{dim} {value}")
        name = scenarios[0].get("track", {}).get("name")
        if name and not parts:
            parts.append(str(name))
    elif "bay" in ds.dims:
        parts.append(_bay_at(ds, 0))
    return ", ".join(parts)


def _snapshot_caption(frequencies: Sequence[float] | None) -> Callable[[xr.Dataset], str]:
    """Caption of the snapshots at ``frequencies`` (``None``: all those computed)."""

    def caption(ds: xr.Dataset) -> str:
        computed = [float(f) for f in ds["wave_frequency"].values]
        wanted = computed if frequencies is None else frequencies
        available = [f for f in wanted if f in computed]
        track = _snapshot_track(ds)
        on = f" ({track})" if track else ""
        return (
            f"Bending wave on the supported rail{on}, no damping, force at mid-span, at "
            f"{', '.join(f'{f:g}' for f in available)} Hz; t = 0 ... 6T/12"
        )

    return caption


def _fig08_caption(ds: xr.Dataset) -> str:
    dims = [str(d) for d in ds["wave_regime"].dims if d not in ("frequency", "dampers")]
    rows = int(np.prod([ds.sizes[d] for d in dims])) if dims else 1
    over = f" ({' x '.join(dims)})" if rows > 1 and dims else ""
    return (
        f"Wave regimes (standing / propagative) over frequency of the track without dampers, "
        f"{_count(rows, 'row')}{over}, from the Floquet stop / pass bands, with the main "
        "frequencies"
    )


def _fig11_caption(ds: xr.Dataset) -> str:
    h = ds["damper_transfer"]
    stages = ", ".join(f"H{s}" for s in h["stage"].values)
    damping = [str(d) for d in h["damping"].values]
    which = "with and without damping" if set(damping) == {"damped", "undamped"} else _and(damping)
    return f"Damper transfer functions {stages}: modulus and phase, {which}"


def _without_with_lines(ds: xr.Dataset) -> str:
    names = [str(d) for d in ds["dampers"].values]
    dampers = (
        "without and with dampers" if names == ["without", "with"] else f"dampers {_and(names)}"
    )
    return f"lines: {_stiffness_list(ds, 'ballast', 'k_b')}, each {dampers}"


def _fig12_caption(index: int) -> Callable[[xr.Dataset], str]:
    return lambda ds: (
        f"Point receptance without / with dampers, {_bay_at(ds, index)}: "
        f"{_position_pad_panels(ds)}; {_without_with_lines(ds)}"
    )


def _fig14_caption(ds: xr.Dataset) -> str:
    return (
        f"TDR without / with dampers, {_bay_at(ds, 0)}: {_position_pad_panels(ds)}; "
        f"{_without_with_lines(ds)}"
    )


def _fig15_caption(ds: xr.Dataset) -> str:
    bays = " vs ".join(f"{float(b):g}" for b in ds["bay"].values)
    ballast = _ballast_label(ds, ds["ballast"].values[0])
    return f"TDR with dampers, sleeper bay {bays} m, {ballast}: {_position_pad_panels(ds)}"


def _floquet_caption(ds: xr.Dataset) -> str:
    return (
        "TDR against the band-averaged decay of the least attenuated Floquet wave of the "
        f"exact periodic solution, {_bay_at(ds, 0)}: {_support_panels(ds)}, "
        f"{_force_text(ds)}; the TDR is expected to be somewhat higher, because the near "
        "field of the force adds to the decay"
    )


def _generic_caption(what: str) -> Callable[[xr.Dataset], str]:
    return lambda ds: (
        f"{what} of every scenario: one panel per force position ({_positions_text(ds)})"
    )


def _random_caption(what: str) -> Callable[[xr.Dataset], str]:
    def caption(ds: xr.Dataset) -> str:
        settings = _settings(ds).get("random") or {}
        zone = settings.get("zone", {})
        scattered = [
            name.replace("_", " ")
            for name in (
                "spacing",
                "pad_stiffness",
                "pad_loss_factor",
                "sleeper_mass",
                "ballast_stiffness",
                "ballast_loss_factor",
            )
            if zone.get(name)
        ]
        if zone.get("hanging_probability"):
            scattered.append(f"hanging sleepers (p = {zone['hanging_probability']:g})")
        if zone.get("missing_damper_probability"):
            scattered.append(f"missing dampers (p = {zone['missing_damper_probability']:g})")
        n = ds.sizes.get("sample", 0)
        bay = int(ds["force_bay"].values[0]) if "force_bay" in ds.coords else 0
        return (
            f"{what} of {n} random tracks (a {zone.get('n_bays', '?')}-bay zone with random "
            f"{_and(scattered) or 'nothing'}, seed {settings.get('seed', '?')}), force in bay "
            f"{bay} of the zone: 5-95 % band, median and mean over the realisations, the "
            f"regular track in black; {_positions_text(ds)}"
        )

    return caption


def _support_caption(ds: xr.Dataset) -> str:
    supports = _distinct_supports(ds["support_stiffness"])
    if len(supports) == 1:
        lines = "one support for every scenario"
    else:
        lines = f"{len(supports)} distinct supports: " + "; ".join(t for t, _ in supports)
    return (
        "Dynamic stiffness of the supports over frequency: the rail pad (magnitude and loss "
        "factor Im K / Re K), the sleeper on its ballast (rail-seat stiffness K_s, dotted) and "
        f"the whole support k_t = k_p K_s / (k_p + K_s) (magnitude and phase); {lines}"
    )


def _bay_stem(prefix: str, index: int) -> Callable[[xr.Dataset], str]:
    """``<prefix>_bay600mm``: the figure of the grid's bay ``index``."""

    def stem(ds: xr.Dataset) -> str:
        bays = _values(ds, "bay")
        if index >= len(bays):
            return f"{prefix}_bay{index + 1}"
        return f"{prefix}_bay{float(bays[index]) * 1000:g}mm"

    return stem


#: Every figure of the report, in the page's order. The weights are the figures' drawing
#: times on the reference study relative to a typical one (``benchmarks/figure_times.py``).
FIGURES: tuple[Figure, ...] = (
    Figure(
        "fig02",
        _receptance_caption(0),
        _receptance_by_support(0),
        "Fig. 2",
        stem=_bay_stem("receptance", 0),
    ),
    Figure(
        "fig03",
        _receptance_caption(1),
        _receptance_by_support(1),
        "Fig. 3",
        stem=_bay_stem("receptance", 1),
    ),
    Figure("fig04", _fig04_caption, _fig04, "Fig. 4", stem="free_rail_wavenumbers", weight=0.3),
    Figure("fig05", _fig05_caption, _fig05, "Fig. 5", stem="free_rail_wave", weight=0.7),
    Figure(
        "fig06",
        _snapshot_caption((50.0, 110.0, 185.0, 600.0, 1135.0, 1500.0)),
        _supported_snapshots((50.0, 110.0, 185.0, 600.0, 1135.0, 1500.0), 2),
        "Fig. 6",
        scope="reference",
        weight=1.4,
    ),
    Figure(
        "fig07",
        _snapshot_caption((160.0, 200.0, 220.0, 240.0)),
        _supported_snapshots((160.0, 200.0, 220.0, 240.0), 2),
        "Fig. 7",
        "between the anti-resonance and the high resonance",
        scope="reference",
        weight=1.1,
    ),
    Figure(
        "supported_waves",
        _snapshot_caption(None),
        _supported_snapshots(None, 2),
        stem="supported_rail_waves",
        scope="user",
    ),
    Figure("fig08", _fig08_caption, _fig08, "Fig. 8", stem="wave_regimes"),
    Figure("fig09", _tdr_caption(0), _tdr_by_support(0), "Fig. 9", stem=_bay_stem("tdr", 0)),
    Figure("fig10", _tdr_caption(1), _tdr_by_support(1), "Fig. 10", stem=_bay_stem("tdr", 1)),
    Figure("fig11", _fig11_caption, _fig11, "Fig. 11", stem="damper_transfer", weight=0.7),
    Figure(
        "fig12",
        _fig12_caption(0),
        _fig12_13(0),
        "Fig. 12",
        stem=_bay_stem("receptance_dampers", 0),
        weight=1.5,
    ),
    Figure(
        "fig13",
        _fig12_caption(1),
        _fig12_13(1),
        "Fig. 13",
        stem=_bay_stem("receptance_dampers", 1),
        weight=1.5,
    ),
    Figure(
        "fig14", _fig14_caption, _fig14, "Fig. 14", stem=_bay_stem("tdr_dampers", 0), weight=1.2
    ),
    Figure("fig15", _fig15_caption, _fig15, "Fig. 15", stem="tdr_dampers_two_bays"),
    Figure("floquet", _floquet_caption, _floquet, stem=_bay_stem("tdr_floquet", 0), weight=1.4),
    Figure("receptance", _generic_caption("Point receptance"), _generic("receptance", False)),
    Figure("tdr", _generic_caption("Track decay rate"), _generic("tdr", True)),
    Figure("support_stiffness", _support_caption, _support_stiffness, weight=1.8),
    Figure(
        "random_receptance",
        _random_caption("Point receptance"),
        _random_bands(False),
    ),
    Figure("random_tdr", _random_caption("Track decay rate"), _random_bands(True)),
)
