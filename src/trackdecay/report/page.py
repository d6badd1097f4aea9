"""The report's page: its sections in Markdown and HTML, from a study Dataset (layer 3).

:func:`compose` returns ``index.md`` and the body of ``index.html``: the heading and a table
of contents (every section, table and figure linked), then one function per section
(summary, parameters, numerical settings, tables, the paper's numbers beside ours on the
reference study, figures, the choices made, extra notes). Each section function returns its
Markdown and its HTML, so the two pages always hold the same sections in the same order;
every heading carries an anchor (``#tables``, ``#table-damper_effect``, ``#fig-fig14``) and
a link back to the contents.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from html import escape
from typing import Any, NamedTuple

import pandas as pd  # type: ignore[import-untyped]
import xarray as xr

from trackdecay.report import tables
from trackdecay.report.markup import html_text as _html_text

__all__ = [
    "Block",
    "FigureEntry",
    "Note",
    "compose",
    "parameter_tables",
    "track_quantities",
]

#: An extra section: ``(heading, Markdown text)``.
Note = tuple[str, str]
#: Markdown and HTML of one section.
Section = tuple[str, str]
#: Tables whose rows compare with the paper: a section of their own.
PAPER_TABLES = ("paper_main_frequencies", "paper_pinned_pinned", "paper_damper_effect")


class Block(NamedTuple):
    """A table of the report."""

    name: str
    """File stem in ``tables/`` and anchor ``#table-<name>``."""
    heading: str
    frame: pd.DataFrame
    digits: int
    """Decimals of the numbers shown."""
    note: str = ""
    """A sentence under the heading (Markdown, inline code only)."""


class FigureEntry(NamedTuple):
    """A figure of the report: its file stem, caption and the formats written."""

    stem: str
    caption: str
    formats: tuple[str, ...] = ("png",)


def _g(value: float, scale: float = 1.0, unit: str = "") -> str:
    return f"{value / scale:.4g} {unit}".strip()


def _element_quantities(part: dict[str, Any], what: str, sub: str) -> dict[str, str]:
    """Model and parameters of a pad or the ballast (a record of :mod:`dataclasses`)."""
    if "static_stiffness" in part:  # FractionalZener
        out = {
            f"{what} model": "fractional Zener k₀(1 + a(iωτ)^α)/(1 + (iωτ)^α)"
            + (" (storage part only)" if part.get("storage_only") else ""),
            f"{what} static stiffness k₀": _g(part["static_stiffness"], 1e6, "MN/m"),
            f"{what} high-frequency stiffness a k₀": _g(
                part["stiffness_ratio"] * part["static_stiffness"], 1e6, "MN/m"
            ),
            f"{what} relaxation time τ": _g(part["relaxation_time"], 1e-6, "µs"),
            f"{what} fractional order α": _g(part["order"]),
        }
        if part.get("temperature") is not None:
            out[f"{what} temperature (WLF reference)"] = (
                f"{part['temperature']:g} °C ({part['reference_temperature']:g} °C)"
            )
        return out
    if "damping" in part:  # Viscous
        return {
            f"{what} model": "viscous k + iωc",
            f"{what} stiffness k_{sub}": _g(part["stiffness"], 1e6, "MN/m"),
            f"{what} damping c_{sub}": _g(part["damping"], 1e3, "kN s/m"),
        }
    if "storage_stiffness" in part:  # StiffnessTable
        f, k, eta = part["frequency"], part["storage_stiffness"], part["loss_factor"]
        name = f" {part['name']}" if part.get("name") else ""
        return {
            f"{what} model": f"table{name}, k(f)(1 + iη(f)) in log f"
            + (", end values held outside" if part.get("extrapolate") else ""),
            f"{what} table frequencies": f"{f[0]:g}-{f[-1]:g} Hz ({len(f)} rows)",
            f"{what} storage stiffness k_{sub}(f)": f"{min(k) / 1e6:.4g}-{max(k) / 1e6:.4g} MN/m",
            f"{what} loss factor η_{sub}(f)": f"{min(eta):.4g}-{max(eta):.4g}",
        }
    return {  # RailPad, Ballast: hysteretic
        f"{what} stiffness k_{sub}": _g(part["stiffness"], 1e6, "MN/m"),
        f"{what} loss factor η_{sub}": _g(part["loss_factor"]),
    }


def _sleeper_quantities(part: dict[str, Any]) -> dict[str, str]:
    """Model and parameters of the sleeper."""
    if "segments" in part:  # BeamSleeper
        pieces = part["segments"]
        half = sum(p["length"] for p in pieces)
        mass = sum(p["density"] * p["area"] * p["length"] for p in pieces)
        theory = "Timoshenko" if part["theory"] == "timoshenko" else "Euler-Bernoulli"
        out = {
            "sleeper model": f"{theory} beam on {part['foundation'].replace('_', '-')} ballast"
            + (f", {len(pieces)} pieces" if len(pieces) > 1 else ""),
            "sleeper length": _g(2 * half, 1, "m"),
            "half-sleeper mass M_t": _g(mass, 1, "kg"),
            "rail seat from the sleeper's centre": _g(part["rail_seat"], 1, "m"),
            "sleeper loss factor": _g(part["loss_factor"]),
        }
        first = pieces[0]
        label = " (centre piece)" if len(pieces) > 1 else ""
        out[f"sleeper Young's modulus E{label}"] = _g(first["youngs_modulus"], 1e9, "GPa")
        out[f"sleeper second moment of area I{label}"] = _g(first["second_moment"], 1e-8, "cm⁴")
        out[f"sleeper cross-section area A{label}"] = _g(first["area"], 1e-4, "cm²")
        return out
    if "receptance" in part:  # SleeperReceptance: receptance as [real, imag] pairs
        f = part["frequency"]
        name = f" {part['name']}" if part.get("name") else ""
        re0 = part["receptance"][0][0]
        w0 = 2 * math.pi * f[0]
        return {
            "sleeper model": f"rail-seat receptance table{name} of the free sleeper, ballast "
            "as a spring under the seat",
            "sleeper table frequencies": f"{f[0]:g}-{f[-1]:g} Hz ({len(f)} rows)",
            "half-sleeper apparent mass at the first row": _g(-1 / (w0**2 * re0), 1, "kg"),
        }
    return {"half-sleeper mass M_t": _g(part["mass"], 1, "kg")}


def track_quantities(record: dict[str, Any]) -> dict[str, str]:
    """Readable ``quantity -> value with unit`` of one track record (dataclasses.asdict):
    every component's model and its parameters."""
    rail, support = record["rail"], record["support"]
    out = {}
    if rail.get("name"):
        out["rail"] = str(rail["name"])
    out |= {
        "rail Young's modulus E": _g(rail["youngs_modulus"], 1e9, "GPa"),
        "rail shear modulus G": _g(rail["shear_modulus"], 1e9, "GPa"),
        "rail density ρ": _g(rail["density"], 1, "kg/m³"),
        "rail cross-section area S": _g(rail["area"], 1e-4, "cm²"),
        "rail second moment of area I": _g(rail["second_moment"], 1e-8, "cm⁴"),
    }
    if rail.get("mass_per_length") is not None:
        out["rail mass per length m (translational)"] = _g(rail["mass_per_length"], 1, "kg/m")
    else:
        out["rail mass per length m = ρS"] = _g(rail["density"] * rail["area"], 1, "kg/m")
    out |= {
        "rail shear coefficient κ": _g(rail["shear_coefficient"]),
        "rail loss factor η": _g(rail["loss_factor"]),
    }
    out |= _element_quantities(support["pad"], "pad", "p")
    out |= _sleeper_quantities(support["sleeper"])
    out |= _element_quantities(support["ballast"], "ballast", "b")
    out["sleeper bay L"] = _g(record["sleeper_bay"], 1, "m")
    damper = record.get("damper")
    if damper:
        for j, stage in enumerate(damper["stages"], start=1):
            out[f"damper mass M_{j}"] = _g(stage["mass"], 1, "kg")
            out[f"damper stiffness k_{j}"] = _g(stage["stiffness"], 1e6, "MN/m")
            out[f"damper loss factor η_{j}"] = _g(stage["loss_factor"])
        positions = ", ".join(f"{a:.4g}" for a in record.get("damper_positions", []))
        out["damper positions from a support"] = f"{positions} m"
    else:
        out["rail dampers"] = "none"
    return out


def parameter_tables(ds: xr.Dataset) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Parameters common to every scenario, and per grid coordinate the ones it sets.

    Returns
    -------
    common : pandas.DataFrame
        Columns ``quantity, value``.
    varying : pandas.DataFrame
        Columns ``dimension, value, sets``.
    """
    scenarios = json.loads(ds.attrs.get("scenarios", "[]"))
    if not scenarios:
        empty = pd.DataFrame(columns=["quantity", "value"])
        return empty, pd.DataFrame(columns=["dimension", "value", "sets"])
    table = [(sc["coords"], track_quantities(sc["track"])) for sc in scenarios]
    names: list[str] = []
    for _, q in table:
        names += [n for n in q if n not in names]
    common, varying = [], []
    for n in names:
        values = {q.get(n, "–") for _, q in table}
        if len(values) == 1:
            common.append({"quantity": n, "value": values.pop()})
        else:
            varying.append(n)
    rows = []
    for dim in tables.grid_dims(ds):
        for value in ds[dim].values.tolist():
            members = [q for c, q in table if c.get(dim) == value]
            fixed = []
            for n in varying:
                vals = {q.get(n, "–") for q in members}
                if len(vals) == 1 and (v := vals.pop()) != "–":
                    fixed.append(f"{n} = {v}")
            label = f"{value:g} m" if dim == "bay" and isinstance(value, float) else str(value)
            rows.append({"dimension": dim, "value": label, "sets": "; ".join(fixed)})
    return pd.DataFrame(common), pd.DataFrame(rows, columns=["dimension", "value", "sets"])


def compose(
    ds: xr.Dataset,
    blocks: Sequence[Block],
    figure_entries: Sequence[FigureEntry],
    notes: Sequence[Note],
) -> tuple[str, str]:
    """The report of ``ds`` as Markdown and as the body of an HTML page.

    Parameters
    ----------
    ds : xarray.Dataset
        The study.
    blocks : sequence of Block
        The tables written (see :func:`trackdecay.report.write_report`).
    figure_entries : sequence of FigureEntry
        The figures drawn, in report order.
    notes : sequence of Note
        Extra sections, last.

    Returns
    -------
    markdown : str
        ``index.md``.
    html : str
        The body of ``index.html``.
    """
    from trackdecay.report.figures import is_reference

    choices_heading = (
        "Choices left open by the paper" if is_reference(ds) else "Modelling and numerical choices"
    )
    plain = [b for b in blocks if b.name not in PAPER_TABLES]
    paper = [b for b in blocks if b.name in PAPER_TABLES]
    # (anchor, heading, sub-entries (anchor, text)) of the table of contents
    contents: list[tuple[str, str, list[tuple[str, str]]]] = [
        ("summary", "Summary", []),
        ("parameters", "Parameters", []),
        ("settings", "Numerical settings", []),
        ("tables", "Tables", [(f"table-{b.name}", b.heading) for b in plain]),
    ]
    if paper:
        contents.append(
            (
                "paper",
                "The paper's numbers beside ours",
                [(f"table-{b.name}", b.heading) for b in paper],
            )
        )
    contents += [
        (
            "figures",
            "Figures",
            [(f"fig-{e.stem}", _short_caption(e.caption)) for e in figure_entries],
        ),
        ("choices", choices_heading, []),
        *((f"note{i}", heading, []) for i, (heading, _) in enumerate(notes)),
    ]
    sections = [
        _heading(ds, contents),
        _summary(ds, blocks),
        _parameters(ds),
        _settings(ds),
        _tables(plain, "tables", "Tables"),
    ]
    if paper:
        sections.append(_tables(paper, "paper", "The paper's numbers beside ours"))
    sections += [
        _figures(figure_entries),
        _choices(ds, choices_heading),
        *(_note(i, heading, text) for i, (heading, text) in enumerate(notes)),
    ]
    md = "\n\n".join(m for m, _ in sections) + "\n"
    html = "\n".join(h for _, h in sections)
    return md, html


def _short_caption(caption: str) -> str:
    """The caption up to its first colon: ``Fig. 2 of the paper``, ``TDR without dampers``."""
    head = caption.split(": ", 1)[0]
    return head if len(head) <= 90 else head[:87] + "..."


def _h2(anchor: str, text: str) -> str:
    """A section heading with its anchor link and a link back to the contents."""
    return (
        f'<h2 id="{anchor}">{escape(text)} <a class="anchor" href="#{anchor}" '
        f'aria-label="link to this section">#</a><a class="top" href="#contents">contents</a></h2>'
    )


def _heading(ds: xr.Dataset, contents: Sequence[tuple[str, str, list[tuple[str, str]]]]) -> Section:
    title = ds.attrs.get("title", "Track decay study")
    version = ds.attrs.get("trackdecay_version", "")
    items = []
    md_items = []
    for anchor, name, subs in contents:
        sub_html = ""
        if subs:
            sub_html = (
                "<ul>"
                + "".join(f'<li><a href="#{a}">{escape(t)}</a></li>' for a, t in subs)
                + "</ul>"
            )
        items.append(f'<li><a href="#{anchor}">{escape(name)}</a>{sub_html}</li>')
        md_items.append(f"- [{name}](#{anchor})")
        md_items += [f"  - [{t}](#{a})" for a, t in subs]
    html = (
        f"<h1>{escape(title)}</h1><p class='sub'>Generated by trackdecay {escape(version)}. "
        "Tables as CSV in <code>tables/</code>, the data of every figure in "
        "<code>data/</code>.</p>\n"
        '<nav id="contents" aria-label="contents"><h2 class="toc">Contents</h2><ul>'
        + "".join(items)
        + "</ul></nav>"
    )
    md = f"# {title}\n\nGenerated by trackdecay {version}.\n\n## Contents\n\n" + "\n".join(md_items)
    return md, html


def _md_h2(anchor: str, text: str) -> str:
    return f'<a id="{anchor}"></a>\n\n## {text}'


def _summary(ds: xr.Dataset, blocks: Sequence[Block]) -> Section:
    summary: list[str] = []
    effect = next((b.frame for b in blocks if b.name == "damper_effect"), None)
    if effect is not None:
        summary = tables.damper_summary(effect)
    nat = json.loads(ds.attrs.get("damper_natural_frequencies_hz", "[]"))
    anti = json.loads(ds.attrs.get("damper_antiresonance_hz", "[]"))
    if nat:
        summary.insert(
            0,
            "Damper (on a blocked rail): resonances "
            + ", ".join(f"{v:.1f}" for v in nat)
            + " Hz; anti-resonance of the first "
            "mass " + ", ".join(f"{v:.1f}" for v in anti) + " Hz.",
        )
    if not summary:
        summary = ["Tables and figures below; no damper comparison in this study."]
    md = _md_h2("summary", "Summary") + "\n\n" + "\n".join(f"- {s}" for s in summary)
    html = (
        _h2("summary", "Summary")
        + "<ul>"
        + "".join(f"<li>{_html_text(s)}</li>" for s in summary)
        + "</ul>"
    )
    return md, html


def _parameters(ds: xr.Dataset) -> Section:
    common, varying = parameter_tables(ds)
    md = (
        _md_h2("parameters", "Parameters")
        + "\n\nCommon to every scenario:\n\n"
        + tables.markdown(common)
        + "\n\nScenario grid (every combination is computed):\n\n"
        + tables.markdown(varying)
    )
    html = (
        _h2("parameters", "Parameters")
        + "<p>Common to every scenario:</p>"
        + tables.html(common)
        + "<p>Scenario grid (every combination is computed):</p>"
        + tables.html(varying)
    )
    return md, html


def _settings(ds: xr.Dataset) -> Section:
    settings = json.loads(ds.attrs.get("settings", "{}"))
    rows = [
        ("solver", ds.attrs.get("solver", "")),
        ("receptance grid", "{} - {} Hz, step {} Hz".format(*settings.get("frequency", ["?"] * 3))),
        ("TDR partition", ds.attrs.get("partition", "")),
        (
            "points per band",
            f"N_f = {ds.attrs.get('points_per_band', '')} trapezoid "
            "sub-intervals (band edges included)",
        ),
        ("TDR sum weights", settings.get("tdr_weights", "")),
        ("band definition", ds.attrs.get("band_definition", "")),
        ("positions", ", ".join(settings.get("positions", []))),
    ]
    frame = pd.DataFrame(rows, columns=["setting", "value"])
    md = _md_h2("settings", "Numerical settings") + "\n\n" + tables.markdown(frame)
    return md, _h2("settings", "Numerical settings") + tables.html(frame)


def _tables(blocks: Sequence[Block], anchor: str, heading: str) -> Section:
    md = [_md_h2(anchor, heading)]
    html = [_h2(anchor, heading)]
    for block in blocks:
        frame = block.frame
        if block.name == "damper_effect":  # the full band list stays in the CSV
            frame = frame.drop(columns=["bands_raised", "raise_criterion"], errors="ignore")
        note_md = f"{block.note}\n\n" if block.note else ""
        note_html = f"<p>{_html_text(block.note)}</p>" if block.note else ""
        md.append(
            f'<a id="table-{block.name}"></a>\n\n### {block.heading}\n\n{note_md}'
            f"File: `tables/{block.name}.csv`\n\n" + tables.markdown(frame, block.digits)
        )
        html.append(
            f'<h3 id="table-{block.name}">{escape(block.heading)}</h3>{note_html}'
            f"<p class='file'>File: <code>tables/{block.name}.csv</code></p>"
            + tables.html(frame, block.digits)
        )
    return "\n\n".join(md), "\n".join(html)


def _figures(figure_entries: Sequence[FigureEntry]) -> Section:
    md = [_md_h2("figures", "Figures")]
    html = [_h2("figures", "Figures")]
    if figure_entries:
        html.append(
            "<p class='hint'>On a narrow screen a figure scrolls sideways; tap it for the "
            "full-size image.</p>"
        )
    for entry in figure_entries:
        stem, caption = entry.stem, entry.caption
        shown = "png" if "png" in entry.formats else entry.formats[0]
        others = [f for f in entry.formats if f != shown]
        extra_md = "".join(f", {f.upper()}: `figures/{stem}.{f}`" for f in others)
        extra_html = "".join(f', <a href="figures/{stem}.{f}">{f.upper()}</a>' for f in others)
        md.append(
            f'<a id="fig-{stem}"></a>\n\n![{caption}](figures/{stem}.{shown})\n\n*{caption}* '
            f"(data: `data/{stem}.csv`{extra_md})"
        )
        html.append(
            f'<figure id="fig-{stem}"><div class="figure-wrap"><a href="figures/{stem}.{shown}">'
            f'<img src="figures/{stem}.{shown}" alt="{escape(caption)}" loading="lazy"></a></div>'
            f"<figcaption>{escape(caption)} "
            f'<a class="anchor" href="#fig-{stem}" aria-label="link to this figure">#</a> - data: '
            f'<a href="data/{stem}.csv">data/{stem}.csv</a>{extra_html}</figcaption></figure>'
        )
    return "\n\n".join(md), "\n".join(html)


def _choices(ds: xr.Dataset, heading: str) -> Section:
    choices = json.loads(ds.attrs.get("choices", "[]"))
    frame = pd.DataFrame(choices, columns=["question", "choice", "reason"])
    md = _md_h2("choices", heading) + "\n\n" + tables.markdown(frame)
    return md, _h2("choices", heading) + tables.html(frame)


def _note(i: int, heading: str, text: str) -> Section:
    items = [line[2:] for line in text.splitlines() if line.startswith("- ")]
    body = (
        ("<ul>" + "".join(f"<li>{_html_text(t)}</li>" for t in items) + "</ul>")
        if items
        else f"<p>{_html_text(text)}</p>"
    )
    md = _md_h2(f"note{i}", heading) + f"\n\n{text}"
    return md, _h2(f"note{i}", heading) + f'<div class="note">{body}</div>'
