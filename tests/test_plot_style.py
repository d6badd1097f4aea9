"""One plot style everywhere (issue 10 item 9): log frequency axes, decade labels, unwrapped
phase shared by the command line and the report, readable legends clear of the curves,
nothing cut or overlapping in the report's fixed layout, panel letters for any grid
(issue 15 item 4)."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr
from matplotlib.text import Text

import trackdecay as td
from tests.test_report_captions import _dataset
from trackdecay import cli, plotting, study
from trackdecay.presets import BALLASTS, BAYS, PADS, RAIL_DAMPER
from trackdecay.report import draw, figures


def _texts(fig: Any) -> list[Text]:
    """The figure's visible, non-empty texts that are drawn (those of hidden axes and the
    labels of ticks outside the view limits left out)."""
    undrawn = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            for tick in [*axis.get_major_ticks(), *axis.get_minor_ticks()]:
                loc = tick.get_loc()
                if loc is None or not lo - 1e-9 * abs(hi) <= loc <= hi * (1 + 1e-9):
                    undrawn.update((id(tick.label1), id(tick.label2)))
    out = []
    for text in fig.findobj(Text):
        if not (text.get_visible() and text.get_text().strip()) or id(text) in undrawn:
            continue
        if text.axes is not None and not text.axes.get_visible():
            continue
        out.append(text)
    return out


def _check_layout(fig: Any, name: str) -> None:
    """Every text inside the figure; no tick label, axis label, panel title or figure legend
    on another visible axes' plotting area."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    areas = [(ax, ax.get_window_extent(renderer)) for ax in fig.axes if ax.get_visible()]
    for text in _texts(fig):
        ext = text.get_window_extent(renderer)
        where = (name, text.get_text())
        assert ext.x0 >= box.x0 - 1, where
        assert ext.x1 <= box.x1 + 1, where
        assert ext.y0 >= box.y0 - 1, where
        assert ext.y1 <= box.y1 + 1, where
        for ax, area in areas:
            if ax is text.axes or text in fig.texts:
                continue
            width = min(ext.x1, area.x1) - max(ext.x0, area.x0)
            height = min(ext.y1, area.y1) - max(ext.y0, area.y0)
            assert width <= 1 or height <= 1, (name, text.get_text())


def _reference_like(n_pads: int = 2, n_ballasts: int = 2) -> xr.Dataset:
    pads = {f"p{k}": 60e6 * (k + 1) for k in range(n_pads)}
    ballasts = {f"b{k}": 40e6 * (k + 1) for k in range(n_ballasts)}
    ds = _dataset(pads, ballasts, [0.544, 0.595], ["midspan", "above_sleeper"])
    ds["receptance"] = ds["receptance"] * 1e-9
    ds["band_lower"] = ("band", [89.1, 112.0, 141.0])
    ds["band_upper"] = ("band", [112.0, 141.0, 178.0])
    ds["principal_decay_rate"] = xr.ones_like(ds["wave_regime"], dtype=float)
    return ds


@pytest.mark.parametrize("shape", [(2, 2), (5, 4)])
def test_fixed_layout_cuts_nothing_and_letters_go_past_p(shape: tuple[int, int]) -> None:
    """The report's figures on a 2 x 2 and a 5 x 4 pad x ballast grid (20 panels: the old
    16-letter table failed with IndexError): no label outside the figure or over a
    neighbouring panel."""
    ds = _reference_like(*shape)
    names = ("fig02", "fig09", "fig12", "fig14", "floquet", "fig11")
    if shape != (2, 2):  # the panels of pad x ballast
        names = ("fig02", "fig09")
    for spec in (f for f in figures.FIGURES if f.name in names):
        fig, _ = spec.draw(ds, draw.DEFAULT_STYLE)
        try:
            _check_layout(fig, spec.name)
            if spec.name == "fig02":
                titles = [ax.get_title(loc="left") for ax in fig.axes]
                assert titles[-1].startswith(f"({draw.panel_letter(shape[0] * shape[1] - 1)})")
                assert all(ax.get_xscale() == "log" for ax in fig.axes)
        finally:
            figures.close(fig)
    assert [draw.panel_letter(i) for i in (0, 15, 16, 25, 26, 27)] == [
        "a",
        "p",
        "q",
        "z",
        "aa",
        "ab",
    ]


def test_floquet_lines_can_be_told_apart() -> None:
    ds = _reference_like()
    fig, _ = figures.FIGURES[[f.name for f in figures.FIGURES].index("floquet")].draw(ds)
    try:
        lines = fig.axes[0].get_lines()
        styles = {
            (ln.get_color(), ln.get_linestyle(), ln.get_marker(), ln.get_linewidth())
            for ln in lines
        }
        assert len(lines) == 6
        assert len(styles) == 6
    finally:
        figures.close(fig)


def test_receptance_style_log_frequency_and_db_option() -> None:
    r = td.receptance(td.reference_track(), np.arange(10.0, 2501.0, 10.0), "midspan")
    ax = r.plot()
    assert ax.get_xscale() == "log"
    assert ax.get_yscale() == "log"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [f"{r.label}, mid-span"]
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert labels
    assert all("$" not in t for t in labels)  # plain text, no TeX
    ax_db = r.plot(db=True)
    assert ax_db.get_yscale() == "linear"
    assert ax_db.get_ylabel() == "Receptance [dB re 1 m/N]"
    y = ax_db.get_lines()[0].get_ydata()
    np.testing.assert_allclose(y, 20 * np.log10(np.abs(r.values)))
    plt.close("all")
    ds = _reference_like()
    fig, _ = draw._receptance_by_support(0)(ds, draw.PlotStyle(receptance_db=True))
    try:
        assert fig.axes[0].get_ylabel() == "Receptance [dB re 1 m/N]"
    finally:
        figures.close(fig)


def test_decay_rate_plot_keeps_its_x_label_in_the_saved_figure(tmp_path: Path) -> None:
    rate = td.track_decay_rate(td.reference_track(), "midspan", partition_extent_bays=8)
    ax = rate.plot()
    ax.figure.savefig(tmp_path / "tdr.png")
    renderer = ax.figure.canvas.get_renderer()
    label = ax.xaxis.label.get_window_extent(renderer)
    assert label.y0 >= 0
    assert ax.get_legend().get_texts()[0].get_text() == rate.label
    plt.close("all")


def _captured_figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the commands save, in order (a command imports ``save_figure`` from
    :mod:`trackdecay.io` when it writes its files)."""
    import trackdecay.io

    saved: list[Any] = []
    monkeypatch.setattr(
        trackdecay.io, "save_figure", lambda fig, path, files=None: saved.append(fig)
    )
    return saved


def test_damper_phase_is_unwrapped_as_in_the_report(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """The command line's damper figure draws the phase of the report (unwrapped; the
    undamped one as its light-damping limit), on a log frequency axis."""
    saved = _captured_figures(monkeypatch)
    monkeypatch.setattr(plt, "close", lambda *a: None)
    args = ["damper", "--df", "5", "-o", str(tmp_path / "d.csv"), "--plot", str(tmp_path / "d.png")]
    assert cli.main(args) == 0
    fig = saved[0]
    f = np.arange(10.0, 2501.0, 5.0)
    h = np.stack(
        [
            RAIL_DAMPER.transfer_functions(2 * np.pi * f, damped=True),
            RAIL_DAMPER.transfer_functions(2 * np.pi * f, damped=False),
        ]
    )
    phase_lines = fig.axes[1].get_lines()
    drawn = {
        ln.get_label(): ln.get_ydata() for ln in phase_lines if not ln.get_label().startswith("_")
    }
    np.testing.assert_allclose(drawn["H1 (mass 1), damped"], plotting.phase_deg(h[0, 0]))
    np.testing.assert_allclose(drawn["H2 (mass 2), undamped"], plotting.phase_deg(h[1, 1]))
    assert drawn["H2 (mass 2), damped"].min() < -270  # unwrapped below -180
    np.testing.assert_allclose(draw._real_phase_deg(h[1, 1]), plotting.phase_deg(h[1, 1]))
    assert fig.axes[1].get_xscale() == "log"
    plt.close(fig)


def test_cli_legends_read_and_sit_clear(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """Legends say 'mid-span', the free-wave title gives the frequency, the snapshot legend
    and the dispersion legend sit outside the axes."""
    monkeypatch.setattr(plt, "close", lambda *a: None)
    saved = _captured_figures(monkeypatch)
    out = tmp_path
    assert (
        cli.main(
            ["receptance", "--df", "20", "-o", str(out / "r.csv"), "--plot", str(out / "r.png")]
        )
        == 0
    )
    assert (
        cli.main(
            ["tdr", "--extent-bays", "8", "-o", str(out / "t.csv"), "--plot", str(out / "t.png")]
        )
        == 0
    )
    assert (
        cli.main(
            [
                "waves",
                "--free",
                "--frequency",
                "800",
                "--points",
                "61",
                "-o",
                str(out / "w.csv"),
                "--plot",
                str(out / "w.png"),
            ]
        )
        == 0
    )
    assert (
        cli.main(
            ["dispersion", "--df", "20", "-o", str(out / "d.csv"), "--plot", str(out / "d.png")]
        )
        == 0
    )
    names = ("receptance", "tdr", "waves", "dispersion")  # in the order they ran
    got = {name: [fig] for name, fig in zip(names, saved, strict=True)}
    rec = got["receptance"][0].axes[0]
    assert rec.get_legend().get_texts()[0].get_text().endswith(", mid-span")
    legend = [t.get_text() for t in got["tdr"][0].axes[0].get_legend().get_texts()]
    assert legend == ["mid-span", "above sleeper"]
    waves_fig = got["waves"][0]
    assert "800 Hz" in waves_fig.get_suptitle()
    assert waves_fig.legends
    assert not any(ax.get_legend() for ax in waves_fig.axes)
    disp = got["dispersion"][0]
    disp.canvas.draw()
    renderer = disp.canvas.get_renderer()
    legend_box = disp.axes[0].get_legend().get_window_extent(renderer)
    assert legend_box.x0 >= disp.axes[0].get_window_extent(renderer).x1
    plt.close("all")


def test_en15461_model_figure_shows_its_own_series_on_top(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 10 items 9 and 13: the EN 15461 series above the side-by-side columns, a y-range
    fitted to the data, the bands beyond the beam model shaded and a validity note."""

    saved = _captured_figures(monkeypatch)
    monkeypatch.setattr(plt, "close", lambda *a: None)
    args = ["en15461", "--model", "--lines-per-band", "4", "-o", str(tmp_path / "e.csv")]
    assert cli.main([*args, "--plot", str(tmp_path / "e.png")]) == 0
    err = capsys.readouterr().err
    for words in ("model validity", "2.5 kHz", "lateral"):
        assert words in err
    ax = saved[0].axes[0]
    main = max(ax.get_lines(), key=lambda ln: ln.get_zorder() if ln.get_linestyle() == "-" else -1)
    assert main.get_linewidth() > 2
    low, high = ax.get_ylim()
    # not the standard's 0.01-100 dB/m, half of it empty
    assert low >= 0.1
    assert high <= 50
    assert any(
        "beyond the vertical beam model" in t.get_text() for t in ax.get_legend().get_texts()
    )
    plt.close("all")
    assert cli.main([*args, "--band-max", "2000", "--force"]) == 0
    assert "model validity" not in capsys.readouterr().err


def test_plot_refused_before_computing_without_matplotlib(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 10 item 10: no CSV written and exit 2 when --plot cannot be drawn."""
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a: None if name == "matplotlib" else real(name, *a),
    )
    out = tmp_path / "r.csv"
    assert cli.main(["receptance", "-o", str(out), "--plot", str(tmp_path / "r.png")]) == 2
    assert "needs matplotlib" in capsys.readouterr().err
    assert not out.exists()


def test_report_figures_are_png_with_a_vector_format_on_request(tmp_path: Path) -> None:
    """Issue 15 item 2: PNG by default, SVG with formats=("png", "svg"); bad formats refused."""
    from trackdecay.errors import UserError
    from trackdecay.report import write_report

    grid = study.ScenarioGrid.from_function(
        {"dampers": ("without", "with")},
        lambda dampers: td.reference_track(dampers=dampers == "with"),
    )
    settings = study.StudySettings(
        frequency=(50.0, 1500.0, 25.0), outputs=("receptance",), positions=("midspan",)
    )
    ds = study.compute_study(grid, settings, progress=False)
    files = write_report(ds, tmp_path / "a", progress=False, formats=("png", "svg"))
    names = {p.name for p in files}
    assert {"receptance.png", "receptance.svg"} <= names
    page = (tmp_path / "a" / "index.html").read_text()
    assert 'href="figures/receptance.svg"' in page
    files = write_report(ds, tmp_path / "b", progress=False)
    assert not any(p.suffix == ".svg" for p in files)
    with pytest.raises(UserError, match="figure formats"):
        write_report(ds, tmp_path / "c", progress=False, formats=("gif",))
    assert not (tmp_path / "c").exists()


def test_user_grid_figures_are_named_after_what_they_show() -> None:
    """Issue 10 item 7: a user's grid with the paper's dims gets no 'fig02' file names."""
    ds = _dataset({"150 MN/m": 150e6}, {"50 MN/m": 50e6}, [0.6], ["midspan"])
    stems = {f.name: f.file_stem(ds) for f in figures.FIGURES}
    assert stems["fig02"] == "receptance_bay600mm"
    assert stems["fig14"] == "tdr_dampers_bay600mm"
    assert stems["fig11"] == "damper_transfer"
    reference = _dataset(
        {k: p.stiffness for k, p in PADS.items()},
        {k: b.stiffness for k, b in BALLASTS.items()},
        [BAYS["short"], BAYS["long"]],
        ["midspan", "above_sleeper"],
    )
    assert all(f.file_stem(reference) == f.name for f in figures.FIGURES)
    by_name = {f.name: f for f in figures.FIGURES}
    assert by_name["fig06"].applies(reference)
    assert not by_name["fig06"].applies(ds)
    assert by_name["supported_waves"].applies(ds)
    assert not by_name["supported_waves"].applies(reference)
    assert dataclasses.replace(by_name["fig02"], stem="").file_stem(ds) == "fig02"


@pytest.mark.parametrize("height", [0.1 + 4.6, 3.0])  # 4.699999... in: a size matplotlib rounds
def test_png_has_the_pixels_of_savefig_without_alpha(tmp_path: Path, height: float) -> None:
    """Issue 15 item 2: the report's PNG (save_png) has the pixels, size, resolution and
    software tag of ``savefig``; an opaque figure is written as RGB, a transparent one keeps
    its alpha channel."""
    from PIL import Image

    fig, ax = plt.subplots(figsize=(3.3, height))
    ax.plot([1, 10, 100], [3, 1, 2], label="β₁, k_p")
    ax.set_xscale("log")
    ax.legend()
    ax.set_title("(a) pad 60 MN/m")
    fig.savefig(tmp_path / "savefig.png", dpi=110)
    plotting.save_png(fig, tmp_path / "ours.png", 110)
    fig.patch.set_alpha(0.0)
    plotting.save_png(fig, tmp_path / "clear.png", 110)
    plt.close(fig)
    reference, ours = Image.open(tmp_path / "savefig.png"), Image.open(tmp_path / "ours.png")
    assert ours.mode == "RGB"  # (a size other than matplotlib's would fall back to RGBA)
    assert ours.size == reference.size
    np.testing.assert_array_equal(np.asarray(ours), np.asarray(reference.convert("RGB")))
    assert np.asarray(reference)[..., 3].min() == 255  # nothing was dropped
    assert ours.info["dpi"] == pytest.approx(reference.info["dpi"])
    assert ours.info["Software"] == reference.info["Software"]
    clear = Image.open(tmp_path / "clear.png")
    assert clear.mode == "RGBA"
    assert np.asarray(clear)[..., 3].min() < 255
