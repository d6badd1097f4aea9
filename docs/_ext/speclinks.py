"""Link the docstrings' citations of the specification to its pages.

Docstrings cite the specification as plain text, ``model.md §7``, ``spec/model.md §3``,
``docs/components.md §4`` or a whole page, ``periodic.md``. This extension turns each such
citation (outside literal text) into a link to the page, and for ``§n`` to the section whose
title starts with ``n.``. A citation of a section that does not exist is a build warning
(an error with ``-W``), so the citations are checked at every build.
"""

from __future__ import annotations

import re
from typing import Any

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.transforms.post_transforms import SphinxPostTransform
from sphinx.util import logging

logger = logging.getLogger(__name__)

#: Cited page -> its document name in the site.
PAGES = {
    "model": "spec/model",
    "periodic": "spec/periodic",
    "irregular": "spec/irregular",
    "standards": "spec/standards",
    "study": "spec/study",
    "components": "components",
    "structure": "structure",
}

CITATION = re.compile(
    r"(?<![\w/`.])(?:docs/)?(?:spec/)?(?P<page>" + "|".join(PAGES) + r")\.md"
    r"(?: §(?P<section>\d+))?(?![\w`])"
)
INLINE_LITERAL = re.compile(r"``.*?``|`[^`]*`")
UNDERLINE = re.compile(r"([-=~^*+#\"'])\1{2,}")


class spec_citation(nodes.Inline, nodes.TextElement):
    """A citation of the specification, resolved to a link after every page is read."""


def spec_role(
    name: str,
    rawtext: str,
    text: str,
    lineno: int,
    inliner: Any,
    options: dict[str, Any] | None = None,
    content: list[str] | None = None,
) -> tuple[list[nodes.Node], list[nodes.system_message]]:
    """``:spec:`model.md §7``` -> a citation node."""
    match = CITATION.fullmatch(text)
    if match is None:
        message = inliner.reporter.error(f"not a specification citation: {text!r}", line=lineno)
        return [inliner.problematic(rawtext, rawtext, message)], [message]
    node = spec_citation(rawtext, text, page=match["page"], section=match["section"] or "")
    return [node], []


def _link_line(line: str) -> str:
    """``line`` with its citations (outside inline literals) written as ``:spec:`` roles."""
    pieces, start = [], 0
    for literal in INLINE_LITERAL.finditer(line):
        pieces.append(CITATION.sub(r":spec:`\g<0>`", line[start : literal.start()]))
        pieces.append(literal.group(0))
        start = literal.end()
    pieces.append(CITATION.sub(r":spec:`\g<0>`", line[start:]))
    return "".join(pieces)


def link_citations(
    app: Sphinx, what: str, name: str, obj: object, options: object, lines: list[str]
) -> None:
    """``autodoc-process-docstring``: citations become links; literal blocks, the content of
    directives and doctest lines stay as they are."""
    literal_from: int | None = None  # indentation of the line that opened a literal block
    for i, line in enumerate(lines):
        stripped = line.strip()
        if not stripped:
            continue
        indent = len(line) - len(line.lstrip())
        if literal_from is not None:
            if indent > literal_from:
                continue
            literal_from = None
        if stripped.endswith("::"):
            literal_from = indent
            if stripped.startswith(".."):
                continue
        if stripped.startswith((">>>", "...")):
            continue
        if i + 1 < len(lines) and UNDERLINE.fullmatch(lines[i + 1].strip()):
            continue  # a section title: a role would make it longer than its underline
        lines[i] = _link_line(line)


class ResolveCitations(SphinxPostTransform):
    """Replace every citation node by a reference to its page (and section)."""

    default_priority = 5

    def run(self, **kwargs: Any) -> None:
        env = self.env
        builder = self.app.builder
        for node in list(self.document.findall(spec_citation)):
            docname = PAGES[node["page"]]
            text = node.astext()
            if docname not in env.all_docs:
                logger.warning("%s: cited page %s is not in the site", text, docname, location=node)
                node.replace_self(nodes.Text(text))
                continue
            anchor = ""
            if node["section"]:
                anchor = _section_anchor(env, docname, node["section"])
                if anchor is None:
                    logger.warning(
                        "%s: %s has no section %s.", text, docname, node["section"], location=node
                    )
                    node.replace_self(nodes.Text(text))
                    continue
            try:
                uri = builder.get_relative_uri(env.docname, docname)
            except Exception:  # builders without URIs (e.g. text): keep the text
                node.replace_self(nodes.Text(text))
                continue
            reference = nodes.reference("", "", internal=True, refuri=uri + anchor)
            reference += nodes.Text(text)
            node.replace_self(reference)


_ANCHORS: dict[tuple[str, str], str | None] = {}


def _section_anchor(env: Any, docname: str, section: str) -> str | None:
    """``#id`` of the section of ``docname`` whose title starts with ``section.``."""
    key = (docname, section)
    if key not in _ANCHORS:
        doctree = env.get_doctree(docname)
        _ANCHORS[key] = None
        for candidate in doctree.findall(nodes.section):
            title = candidate.next_node(nodes.title)
            if title is not None and re.match(rf"{section}\.\s", title.astext()):
                _ANCHORS[key] = "#" + candidate["ids"][0]
                break
    return _ANCHORS[key]


_BUILDERS = ("html", "latex", "text", "man", "texinfo")


def _visit_text(translator: Any, node: nodes.Node) -> None:
    """Render an unresolved citation as its text (its children)."""


def _depart_text(translator: Any, node: nodes.Node) -> None:
    """Nothing to close."""


def setup(app: Sphinx) -> dict[str, Any]:
    app.setup_extension("sphinx.ext.autodoc")
    # resolved before writing; where a page is rendered in part (titles), the text shows
    app.add_node(spec_citation, **dict.fromkeys(_BUILDERS, (_visit_text, _depart_text)))
    app.add_role("spec", spec_role)
    # after numpydoc (priority 500) has turned the sections into reST
    app.connect("autodoc-process-docstring", link_citations, priority=600)
    app.add_post_transform(ResolveCitations)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
