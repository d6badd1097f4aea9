"""The page machinery shared by every report page (layer 3): text to HTML, the template.

The study report (:mod:`trackdecay.report.page`) and the page of a fit
(:mod:`trackdecay.calibration.page`) build their sections as Markdown and HTML pairs and
put the HTML body into the one template, ``report/template.html``.
"""

from __future__ import annotations

from collections.abc import Sequence
from html import escape
from importlib.resources import files
from string import Template

__all__ = ["html_list", "html_page", "html_text"]


def html_text(text: str) -> str:
    """Minimal Markdown (inline code only) to HTML."""
    parts = escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def html_list(items: Sequence[str]) -> str:
    """A bulleted list of Markdown lines (inline code only) as HTML."""
    return "<ul>" + "".join(f"<li>{html_text(t)}</li>" for t in items) + "</ul>"


def html_page(title: str, body: str) -> str:
    """The whole HTML page: the report template with ``title`` (text, escaped here) and
    ``body`` (HTML)."""
    template = Template(files("trackdecay.report").joinpath("template.html").read_text("utf-8"))
    return template.substitute(title=escape(title), body=body)
