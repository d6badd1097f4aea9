"""Figure captions and report headings describe the Dataset drawn (trackdecay.report.figures,
trackdecay.report): a user's grid gets its own bays, pads and positions; the reference study's
grid names the paper's figures. Source: user review of `trackdecay run` reports."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest
import xarray as xr

from trackdecay.presets import BALLASTS, BAYS, PADS
from trackdecay.report import draw, figures

FREQUENCY = np.arange(10.0, 2001.0, 10.0)
WAVE_FREQUENCIES = [50.0, 110.0, 185.0, 600.0, 1135.0, 1500.0, 160.0, 200.0, 220.0, 240.0]


def _dataset(
    pads: dict[str, float],
    ballasts: dict[str, float],
    bays: list[float],
    positions: list[str],
) -> xr.Dataset:
    """A Dataset with the dims, coords and attrs of compute_study (values are placeholders:
    captions read only dims, coords and attrs)."""
    dims = ("pad", "ballast", "bay", "dampers")
    shape = (len(pads), len(ballasts), len(bays), 2)
    coords: dict[str, Any] = {
        "pad": list(pads),
        "pad_stiffness": ("pad", list(pads.values())),
        "ballast": list(ballasts),
        "ballast_stiffness": ("ballast", list(ballasts.values())),
        "bay": bays,
        "dampers": ["without", "with"],
        "position": positions,
        "frequency": FREQUENCY,
        "band": [100, 125, 160],
        "wave_frequency": WAVE_FREQUENCIES,
        "stage": [1, 2],
        "damping": ["damped", "undamped"],
        "support_part": ["pad", "sleeper_on_ballast", "support"],
    }
    regime = np.zeros((*shape, FREQUENCY.size), dtype=np.int8)
    regime[..., FREQUENCY > 300] = 1
    data = {
        "receptance": (
            (*dims, "position", "frequency"),
            np.ones((*shape, len(positions), FREQUENCY.size), complex),
        ),
        "tdr": ((*dims, "position", "band"), np.ones((*shape, len(positions), 3))),
        "wave_regime": ((*dims, "frequency"), regime),
        "supported_wave": (("wave_frequency", "time", "x"), np.zeros((10, 7, 5))),
        "damper_transfer": (("damping", "stage", "frequency"), np.ones((2, 2, FREQUENCY.size))),
        "support_stiffness": (
            (*dims, "support_part", "frequency"),
            np.ones((*shape, 3, FREQUENCY.size), complex),
        ),
    }
    first = {"pad": next(iter(pads)), "ballast": next(iter(ballasts)), "bay": bays[0]}
    attrs = {
        "settings": json.dumps({"free_wave_frequency": 1000.0}),
        "scenarios": json.dumps([{"coords": {**first, "dampers": "without"}, "track": {}}]),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


@pytest.fixture(scope="module")
def user_ds() -> xr.Dataset:
    """The review's study: one 150 MN/m pad, 50 MN/m ballast, 0.6 m bay, three positions."""
    return _dataset(
        {"150 MN/m": 150e6}, {"50 MN/m": 50e6}, [0.6], ["midspan", "above_sleeper", "0.15 m"]
    )


@pytest.fixture(scope="module")
def reference_ds() -> xr.Dataset:
    return _dataset(
        {k: p.stiffness for k, p in PADS.items()},
        {k: b.stiffness for k, b in BALLASTS.items()},
        [BAYS["short"], BAYS["long"]],
        ["midspan", "above_sleeper"],
    )


def _titles(ds: xr.Dataset) -> dict[str, str]:
    skip = {"fig03", "fig10", "fig13", "fig15", "receptance", "tdr", "fig04", "fig05", "floquet"}
    return {f.name: f.title(ds) for f in figures.FIGURES if f.name not in skip}


def test_reference_detection(user_ds: xr.Dataset, reference_ds: xr.Dataset) -> None:
    assert figures.is_reference(reference_ds)
    assert not figures.is_reference(user_ds)
    # same labels but another stiffness: not the paper's grid
    other = reference_ds.assign_coords(pad_stiffness=("pad", [70e6, 300e6]))
    assert not figures.is_reference(other)


def test_user_captions_describe_the_grid(user_ds: xr.Dataset) -> None:
    """Every caption of the review's grid: its bay 0.6 m, three positions by name, one panel
    where there is one, and none of the paper's fixed wording."""
    titles = _titles(user_ds)
    for name, text in titles.items():
        assert "short bay" not in text, name
        assert "four" not in text, name
        assert "both bays" not in text, name
        assert "soft pads" not in text, name
        assert "tamped" not in text, name
        assert "Fig." not in text, name
        assert "paper" not in text, name
    for name in ("fig02", "fig09", "fig12", "fig14"):
        assert "0.6 m" in titles[name], name
        assert "mid-span" in titles[name], name
        assert "above sleeper" in titles[name], name
        assert "0.15 m from a support" in titles[name], name
    assert "3 force positions" in titles["fig02"]
    assert "one panel" in titles["fig02"]
    assert "k_p = 150 MN/m" in titles["fig02"]
    assert "k_b = 50 MN/m" in titles["fig02"]
    assert "(c) 0.15 m from a support, k_p = 150 MN/m" in titles["fig12"]
    assert "(d)" not in titles["fig12"]
    assert "sleeper bay 0.6 m" in titles["fig06"]
    assert "k_p = 150 MN/m" in titles["fig06"]
    assert "50, 110, 185, 600, 1135, 1500 Hz" in titles["fig06"]
    assert "one row" in titles["fig08"]
    free = next(f for f in figures.FIGURES if f.name == "fig04")
    assert "sleeper bay 0.6 m" in free.title(user_ds)
    assert "both" not in free.title(user_ds)
    floquet = next(f for f in figures.FIGURES if f.name == "floquet")
    assert "0.6 m" in floquet.title(user_ds)
    assert "short bay" not in floquet.title(user_ds)
    assert "Not in the paper" not in floquet.title(user_ds)


def test_reference_captions_name_the_paper_figures(reference_ds: xr.Dataset) -> None:
    """On the reference grid each caption says which figure of the paper it reproduces."""
    titles = {f.name: f.title(reference_ds) for f in figures.FIGURES}
    for n in range(2, 16):
        assert titles[f"fig{n:02d}"].startswith(f"Fig. {n} of the paper: "), n
    assert titles["floquet"].startswith("Not in the paper: ")
    assert "0.544 m" in titles["fig02"]
    assert "4 panels" in titles["fig02"]
    assert "0.595 m" in titles["fig03"]
    assert "0.544 and 0.595 m" in titles["fig04"]
    assert "(d) above sleeper, k_p = 300 MN/m" in titles["fig12"]
    assert "k_b = 40 MN/m" in titles["fig15"]
    assert "between the anti-resonance and the high resonance" in titles["fig07"]


def test_generic_legend_gives_the_bay_unit() -> None:
    """Legend of the generic figures: 'bay 0.6 m', not 'bay 0.6'."""
    da = xr.DataArray(
        np.ones((2, 1, 3)),
        dims=("bay", "position", "band"),
        coords={"bay": [0.6, 0.65], "position": ["midspan"], "band": [100, 125, 160]},
    )
    labels = [label for _, label in draw._scenario_labels(da, ("position", "band"))]
    assert labels == ["bay 0.6 m", "bay 0.65 m"]


@pytest.mark.parametrize("n_pads", [1, 2, 4])
def test_regime_legend_clears_the_axis_label(n_pads: int) -> None:
    """Fig. 8 with 1, 2 and 8 rows: the legend's box lies wholly below the x-axis label's."""
    pads = {f"{60 * (k + 1)} MN/m": 60e6 * (k + 1) for k in range(n_pads)}
    ds = _dataset(pads, {"50 MN/m": 50e6}, [0.6, 0.65] if n_pads == 4 else [0.6], ["midspan"])
    fig, _ = draw._fig08(ds)
    try:
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        label = fig.axes[0].xaxis.label.get_window_extent(renderer)
        legend = fig.legends[0].get_window_extent(renderer)
        assert legend.y1 <= label.y0 + 0.5  # pixels
        assert legend.y0 >= 0
    finally:
        figures.close(fig)
