"""The report page of a fit (layer 3): ``index.md`` and ``index.html`` of ``trackdecay fit``.

In the style of the study report (:mod:`trackdecay.report.page`): one function per section,
each returning its Markdown and its HTML, so that the two pages hold the same sections in
the same order; the HTML body goes into the report's template
(:func:`trackdecay.report.markup.html_page`). Sections: the heading and summary, warnings,
the fitted parameters (with notable correlations and the directions the data do not fix),
the fitted track, the figure, the residuals, the settings (with what the re-evaluation at
the final settings changed), the notes of the fit and how to reproduce it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from html import escape

import numpy as np
import pandas as pd  # type: ignore[import-untyped]

from trackdecay.calibration.result import DISPLAY_UNITS, FitResult, ResidualBlock
from trackdecay.report import tables
from trackdecay.report.markup import html_list, html_page, html_text
from trackdecay.report.page import track_quantities
from trackdecay.study.engine import track_record

__all__ = ["NOTABLE_CORRELATION", "compose", "page_files"]

#: Correlations of two fitted parameters listed as worth noting: ``|rho| >=`` this [-].
NOTABLE_CORRELATION = 0.7
#: Markdown and HTML of one section.
Section = tuple[str, str]
_MODEL_NAMES = {"en15461": "EN 15461 virtual measurement", "paper": "paper-style TDR"}
#: (anchor, heading) of every section, in page order.
_SECTIONS = (
    ("summary", "Summary"),
    ("warnings", "Warnings"),
    ("parameters", "Fitted parameters"),
    ("track", "Fitted track"),
    ("figures", "Figure"),
    ("residuals", "Residuals"),
    ("settings", "Settings"),
    ("notes", "Notes of the fit"),
    ("reproduce", "How to reproduce"),
)


def page_files(
    result: FitResult,
    files: Mapping[str, str],
    figures: Sequence[str] = (),
    *,
    title: str | None = None,
    command: str | None = None,
) -> dict[str, str]:
    """``index.md`` and ``index.html`` of a fit's output folder.

    Parameters
    ----------
    result : FitResult
    files : mapping of str to str
        The text files of the folder (name -> content), as
        :func:`trackdecay.calibration.outputs.output_files` makes them.
    figures : sequence of str
        Names of the figure files in the folder (``fit.png``, ``fit.svg``); the PNG is
        embedded, the SVG linked.
    title : str, optional
        What was fitted (the track file's name); default ``"Fit of a track model"``.
    command : str, optional
        The command line that made the folder.

    Returns
    -------
    dict of str to str
        File name -> content.
    """
    names = list(dict.fromkeys(t.name for t in result.tracks.values() if t.name))
    what = ", ".join(names)
    if title:
        what = f"{what} ({title})" if what else title
    heading = f"Fit of {what}" if what else "Fit of a track model"
    markdown, body = compose(result, files, figures, title=heading, command=command)
    return {"index.md": markdown, "index.html": html_page(heading, body)}


def compose(
    result: FitResult,
    files: Mapping[str, str],
    figures: Sequence[str] = (),
    *,
    title: str = "Fit of a track model",
    command: str | None = None,
) -> tuple[str, str]:
    """The page of a fit as Markdown and as the body of an HTML page.

    Parameters are those of :func:`page_files` (``title`` is the page's heading).

    Returns
    -------
    markdown : str
        ``index.md``.
    html : str
        The body of ``index.html``.
    """
    sections = [
        _heading(result, title),
        _summary(result),
        _warnings(result),
        _parameters(result),
        _track(result, files),
        _figures(result, figures),
        _residuals(result, files),
        _settings(result),
        _notes(result),
        _reproduce(result, files, command),
    ]
    md = "\n\n".join(m for m, _ in sections) + "\n"
    html = "\n".join(h for _, h in sections)
    return md, html


# ------------------------------------------------------------------------------ helpers


def _number(value: float, unit: str, digits: int = 4) -> str:
    """``value`` [SI ``unit``] as a number in the shown unit (see :data:`DISPLAY_UNITS`)."""
    factor = DISPLAY_UNITS.get(unit, (unit, 1.0))[1]
    if not math.isfinite(value):
        return "–" if math.isnan(value) else "inf"
    return f"{value * factor:.{digits}g}"


def _unit(unit: str) -> str:
    return DISPLAY_UNITS.get(unit, (unit, 1.0))[0] or "–"


def _table(heading_md: str, frame: pd.DataFrame, digits: int = 3) -> Section:
    return (
        (f"{heading_md}\n\n" if heading_md else "") + tables.markdown(frame, digits),
        (f"<p>{html_text(heading_md)}</p>" if heading_md else "") + tables.html(frame, digits),
    )


def _section(anchor: str, parts: Sequence[Section]) -> Section:
    name = dict(_SECTIONS)[anchor]
    md = "\n\n".join([f"## {name}", *(m for m, _ in parts)])
    html = f'<h2 id="{anchor}">{escape(name)}</h2>' + "".join(h for _, h in parts)
    return md, html


def _paragraph(text: str) -> Section:
    return text, f"<p>{html_text(text)}</p>"


def _bullets(items: Sequence[str]) -> Section:
    return "\n".join(f"- {t}" for t in items), html_list(items)


def _tdr_difference(block: ResidualBlock) -> float:
    """Rms of fitted minus measured decay rate over the used bands [dB/m]."""
    used = block.used
    if block.kind != "decay_rate" or not used.any():
        return math.nan
    diff = np.asarray(block.fitted, dtype=float)[used] - np.asarray(block.measured, float)[used]
    return float(np.sqrt(np.mean(diff**2)))


def _labels(result: FitResult) -> list[str]:
    return list(dict.fromkeys(b.measurement for b in result.blocks))


# ------------------------------------------------------------------------------ sections


def _heading(result: FitResult, title: str) -> Section:
    from trackdecay import __version__

    md = f"# {title}\n\nGenerated by trackdecay {__version__} (`trackdecay fit`)."
    toc = "".join(f'<li><a href="#{a}">{escape(n)}</a></li>' for a, n in _SECTIONS)
    html = (
        f"<h1>{escape(title)}</h1><p class='sub'>Generated by trackdecay "
        f"{escape(__version__)} (<code>trackdecay fit</code>). The tables as CSV beside this "
        "page: <code>parameters.csv</code>, <code>correlation.csv</code>, "
        "<code>residuals.csv</code>; everything as data in <code>summary.json</code>.</p>\n"
        f"<nav><ul>{toc}</ul></nav>"
    )
    return md, html


def _summary(result: FitResult) -> Section:
    labels = _labels(result)
    kinds = {"decay_rate": "decay rate", "frequency_response": "frequency response"}
    items = [
        f"{len(labels)} measurement{'s' if len(labels) != 1 else ''} "
        f"({', '.join(f'`{x}`' for x in labels)}), {len(result.blocks)} data item"
        f"{'s' if len(result.blocks) != 1 else ''}: "
        + "; ".join(
            f"{b.measurement} {b.quantity or kinds.get(b.kind, b.kind)} "
            f"({int(b.used.sum())} of {b.used.size} "
            f"{'bands' if b.kind == 'decay_rate' else 'lines'} used)"
            for b in result.blocks
        ),
        f"{len(result.parameters)} fitted parameter{'s' if len(result.parameters) != 1 else ''}"
        f": {', '.join(f'`{p.name}`' for p in result.parameters)}",
        f"rms residual {result.rms_db:.3f} dB (start {result.start_rms_db:.3f} dB), over every "
        "used band and line at the final settings",
    ]
    differences = [
        (b.measurement, _tdr_difference(b)) for b in result.blocks if b.kind == "decay_rate"
    ]
    if differences:
        items.append(
            "rms difference of fitted and measured decay rates: "
            + ", ".join(f"{m} {d:.3f} dB/m" for m, d in differences)
        )
    model = _MODEL_NAMES.get(result.model, result.model)
    items.append(
        f"model side of the decay rates: {model}; {result.evaluations} evaluations in "
        f"{result.seconds:.1f} s; search {'converged' if result.success else 'NOT converged'}"
        f" ({result.message})"
    )
    return _section("summary", [_bullets(items)])


def _warnings(result: FitResult) -> Section:
    items = []
    if not result.success:
        items.append(
            f"The search did not end successfully ({result.message}); the values may not be "
            "an optimum."
        )
    weak = [d for d in result.directions if not d.identifiable]
    if weak:
        items.append(
            "Under-determined: the data do not fix "
            + ("these combinations" if len(weak) > 1 else "this combination")
            + " of parameters (fix one of them, or add a measurement that separates them): "
            + "; ".join(d.describe() for d in weak)
        )
    for p in result.parameters:
        if p.at_bound:
            bound = p.lower if p.at_bound == "lower" else p.upper
            items.append(
                f"`{p.name}` is at its {p.at_bound} bound ({_number(bound, p.unit)} "
                f"{_unit(p.unit)}): the bound may be too tight, and its uncertainty is not "
                "meaningful."
            )
    n = len(result.parameters)
    for i in range(n):
        for j in range(i + 1, n):
            rho = float(result.correlation[i, j])
            if abs(rho) >= 0.95:
                items.append(
                    f"`{result.parameters[i].name}` and `{result.parameters[j].name}` are "
                    f"correlated at {rho:+.3f}: the data fix mainly a combination of the two."
                )
    if not items:
        return _section("warnings", [_paragraph("None: every parameter is fixed by the data.")])
    md, html = _bullets(items)
    return _section("warnings", [(md, f'<div class="note">{html}</div>')])


def _parameters(result: FitResult) -> Section:
    rows = []
    for p in result.parameters:
        low, high = p.interval
        rows.append(
            {
                "parameter": p.name,
                "value": _number(p.value, p.unit, 5),
                "unit": _unit(p.unit),
                "std (1σ)": _number(p.std, p.unit, 3),
                "1σ interval": f"{_number(low, p.unit, 4)} – {_number(high, p.unit, 4)}",
                "start": _number(p.start, p.unit, 4),
                "lower": _number(p.lower, p.unit, 4),
                "upper": _number(p.upper, p.unit, 4),
                "at bound": p.at_bound or "no",
                "identifiable": "yes" if p.identifiable else "NO",
                "measurements": ", ".join(p.measurements),
            }
        )
    frame = pd.DataFrame(rows)
    basis = (
        "absolute, from the given standard deviations"
        if result.sigma_given
        else "from the scatter of the residuals"
    )
    parts = [
        _paragraph(
            f"Uncertainties {basis}; a parameter fitted in log has the 1σ interval "
            "value ÷ exp(σ) … value × exp(σ) (file: `parameters.csv`)."
        ),
        _table("", frame),
    ]
    names = [p.name for p in result.parameters]
    pairs = sorted(
        (
            (names[i], names[j], float(result.correlation[i, j]))
            for i in range(len(names))
            for j in range(i + 1, len(names))
            if abs(result.correlation[i, j]) >= NOTABLE_CORRELATION
        ),
        key=lambda t: -abs(t[2]),
    )
    if pairs:
        notable = pd.DataFrame(pairs, columns=["parameter", "with", "correlation"])
        parts.append(
            _table(
                f"Correlations worth noting (|ρ| ≥ {NOTABLE_CORRELATION:g}; the whole matrix is "
                "in `correlation.csv`):",
                notable,
            )
        )
    else:
        parts.append(
            _paragraph(
                f"No two parameters are correlated by |ρ| ≥ {NOTABLE_CORRELATION:g} (the whole "
                "matrix is in `correlation.csv`)."
            )
        )
    if result.directions:
        directions = pd.DataFrame(
            [
                {
                    "combination [nepers]": " ".join(f"{c:+.2f} {n}" for n, c in d.components),
                    "1σ extent [nepers]": d.extent,
                    "condition number": f"{d.condition:.3g}",
                    "fixed by the data": "yes" if d.identifiable else "NO",
                }
                for d in result.directions
            ]
        )
        parts.append(_table("Directions of the parameter space, the weakest first:", directions, 3))
    return _section("parameters", parts)


def _track(result: FitResult, files: Mapping[str, str]) -> Section:
    labels = list(result.tracks)
    quantities = {label: track_quantities(track_record(t)) for label, t in result.tracks.items()}
    names: list[str] = []
    for q in quantities.values():
        names += [n for n in q if n not in names]
    distinct = len(set(result.tracks.values())) > 1
    columns = dict(zip(labels, labels, strict=True)) if distinct else {"value": labels[0]}
    frame = pd.DataFrame(
        [
            {"quantity": n, **{c: quantities[lab].get(n, "–") for c, lab in columns.items()}}
            for n in names
        ]
    )
    studies = [n for n in files if n.startswith("fit-") and n.endswith(".toml")]
    shown = ", ".join(f"`{n}`" for n in (studies if distinct and studies else ["fit.toml"]))
    text = (
        "Every quantity of the fitted track"
        + (" of each measurement" if distinct else "")
        + f" (as a study file: {shown})."
    )
    return _section("track", [_paragraph(text), _table("", frame)])


def _figures(result: FitResult, figures: Sequence[str]) -> Section:
    png = next((f for f in figures if f.endswith(".png")), None)
    if png is None:
        return _section("figures", [_paragraph("No figure was drawn.")])
    svg = next((f for f in figures if f.endswith(".svg")), None)
    what = "; ".join(
        f"{b.measurement}: {'decay rate' if b.kind == 'decay_rate' else b.quantity}"
        for b in result.blocks
    )
    caption = (
        "Measured against fitted, the residuals [dB] below with the band of ±1 standard "
        f"deviation; open grey markers were left out of the fit. One column per data item "
        f"({what})."
    )
    vector = f", vector: `{svg}`" if svg else ""
    md = f"## Figure\n\n![{caption}]({png})\n\n*{caption}* (data: `residuals.csv`{vector})"
    image = f'<img src="{escape(png)}" alt="{escape(caption)}">'
    if svg:
        image = f'<a href="{escape(svg)}">{image}</a>'
    html = (
        f'<h2 id="figures">Figure</h2><figure id="fit">{image}<figcaption>'
        f'{escape(caption)} - data: <a href="residuals.csv">residuals.csv</a></figcaption>'
        "</figure>"
    )
    return md, html


def _residuals(result: FitResult, files: Mapping[str, str]) -> Section:
    overview = pd.DataFrame(
        [
            {
                "measurement": b.measurement,
                "data": "decay rate" if b.kind == "decay_rate" else (b.quantity or "response"),
                "source": b.source,
                "used": f"{int(b.used.sum())} of {b.used.size}",
                "rms residual [dB]": b.rms_db,
                "σ [dB]": b.sigma_db,
                "rms TDR difference [dB/m]": _tdr_difference(b),
            }
            for b in result.blocks
        ]
    )
    parts = [
        _paragraph(
            "Decay rates: 10 lg(TDR fitted / TDR measured) per band; frequency responses: "
            "20 lg|fitted / measured| per line (levels only; the phase in "
            "`receptance_residuals.csv`). σ is the standard deviation the uncertainties are "
            "scaled with."
        ),
        _table("", overview),
    ]
    for b in result.blocks:
        if b.kind != "decay_rate":
            continue
        frame = pd.DataFrame(
            {
                "band_hz": b.axis.astype(float),
                "measured [dB/m]": np.asarray(b.measured, float),
                "fitted [dB/m]": np.asarray(b.fitted, float),
                "residual [dB]": b.residual_db,
                "used": ["yes" if u else "no" for u in b.used],
                "left out because": list(b.reasons),
            }
        )
        if not any(b.reasons):
            frame = frame.drop(columns=["left out because"])
        parts.append(_table(f"Decay rate of `{b.measurement}` (file: `residuals.csv`):", frame))
    if "receptance_residuals.csv" in files:
        parts.append(
            _paragraph("The residuals of every frequency line are in `receptance_residuals.csv`.")
        )
    return _section("residuals", parts)


def _accuracy_text(lines: int, points: int, response: int | None) -> str:
    cap = "every line" if response is None else f"at most {response} lines"
    return (
        f"{lines} lines per band (EN 15461), {points} points per band (paper TDR), "
        f"frequency responses: {cap}"
    )


def _settings(result: FitResult) -> Section:
    s = result.settings
    rows = [
        ("model side of the decay rates", _MODEL_NAMES.get(result.model, result.model)),
        (
            "global search",
            f"differential evolution, {s.popsize} members per variable, at most {s.maxiter} "
            "generations"
            if s.global_search == "differential_evolution"
            else "none (local search from the start values)",
        ),
        ("seed", str(result.seed)),
        (
            "local search",
            f"bounded least squares, at most {s.local_evaluations} evaluations "
            "per variable and stage",
        ),
        (
            "inner settings (search)",
            _accuracy_text(s.inner.lines_per_band, s.inner.points_per_band, s.inner.response_lines),
        ),
        (
            "final settings (reported values)",
            _accuracy_text(s.final.lines_per_band, s.final.points_per_band, s.final.response_lines),
        ),
        ("Jacobian step", f"{s.jacobian_step:g} (nepers for log parameters)"),
        ("evaluations", f"{result.evaluations} ({result.model_solves} model solves)"),
        ("wall time", f"{result.seconds:.1f} s"),
        ("last stage", result.message),
    ]
    parts = [_table("", pd.DataFrame(rows, columns=["setting", "value"]))]
    if result.stages:
        stages = pd.DataFrame(
            [
                {
                    "stage": st.name,
                    "evaluations": st.evaluations,
                    "seconds": st.seconds,
                    "rms residual [dB] (its settings)": st.rms_db,
                }
                for st in result.stages
            ]
        )
        parts.append(_table("Stages of the search:", stages, 3))
    if s.inner != s.final:
        parts.append(
            _paragraph(
                "Re-evaluation at the final settings: the optimum of the inner settings has "
                f"rms residual {result.inner_rms_db:.3f} dB at the final settings; the final "
                f"fit {result.rms_db:.3f} dB. Change of each parameter from the inner optimum:"
            )
        )
        change = pd.DataFrame(
            [
                {
                    "parameter": p.name,
                    "change": f"{100 * p.change_from_inner:+.3f} %"
                    if p.log
                    else f"{_number(p.change_from_inner, p.unit, 3)} {_unit(p.unit)}",
                }
                for p in result.parameters
            ]
        )
        parts.append(_table("", change))
    else:
        parts.append(
            _paragraph("The inner and the final settings are the same: nothing was re-evaluated.")
        )
    return _section("settings", parts)


def _notes(result: FitResult) -> Section:
    if not result.notes:
        return _section("notes", [_paragraph("None.")])
    return _section("notes", [_bullets(list(result.notes))])


def _reproduce(result: FitResult, files: Mapping[str, str], command: str | None) -> Section:
    parts = []
    if command:
        parts.append(_paragraph("The command that wrote this folder (the seed it used included):"))
        parts.append((f"```bash\n{command}\n```", f"<pre><code>{escape(command)}</code></pre>"))
    fitted = files.get("fit.toml", result.to_toml())
    parts.append(
        _paragraph(
            "The fitted track is the study file `fit.toml`; `trackdecay run fit.toml` computes "
            "with it (predictions for another pad or a damper: edit its `[track]`):"
        )
    )
    parts.append((f"```toml\n{fitted.rstrip()}\n```", f"<pre><code>{escape(fitted)}</code></pre>"))
    return _section("reproduce", parts)
