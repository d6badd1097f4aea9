"""Sphinx configuration of the trackdecay documentation.

Build: ``python -m sphinx -W --keep-going -b html docs docs/_build/html`` (warnings are
errors). The API pages (``api/``), the gallery (``auto_examples/``) and the build
(``_build/``) are generated and not committed.
"""

from __future__ import annotations

import pathlib
import sys

import trackdecay

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import apigen  # noqa: E402  (needs the path above)

apigen.write(HERE / "api")

project = "trackdecay"
author = "trackdecay developers"
copyright = "trackdecay developers, MIT licence"
release = trackdecay.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
    "speclinks",
    "apigen",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["_templates"]
exclude_patterns = ["_build", "_templates", "examples"]

# --- API reference --------------------------------------------------------------------------
autosummary_generate = True
autosummary_ignore_module_all = False
autodoc_typehints = "none"  # the numpydoc Parameters sections give the types
autodoc_member_order = "bysource"
autodoc_class_signature = "mixed"
autodoc_inherit_docstrings = False
# numpydoc: members are documented by the class template (autodoc ``:members:``), not as
# numpydoc's autosummary tables, which would need a stub page per attribute.
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
numpydoc_xref_param_type = False
# Checks that hold for every public docstring and catch what renders wrongly or is stale:
# a summary line (SS01), known sections (GL06) in numpydoc's order (GL07), directives with
# "::" (GL10), no documented parameter the signature lacks (PR02), "name : type" (PR10).
# Not checked (style, or not yet met): extended summary, examples, See Also, every
# parameter and return value described (PR01, RT01-RT03; dataclass fields are documented
# as attributes), imperative mood and one-line summaries (SS05, SS06).
numpydoc_validation_checks = {"SS01", "GL06", "GL07", "GL10", "PR02", "PR10"}
# A dataclass field whose default is a lambda is documented as a method, and numpydoc's
# validator, looking for its "def" line, stops with StopIteration: skip that one object.
numpydoc_validation_exclude = {r"^trackdecay\.study\.Output\.tasks$"}
# Every cross-reference must resolve (a stale name fails the build). A name written where it
# is defined (``trackdecay.response.receptance``) or relative to the defining module links to
# where the reference documents it (``trackdecay.receptance``): apigen.resolve_elsewhere.
nitpicky = True
nitpick_ignore = [("py:func", "open")]  # the builtin (no intersphinx: the build is offline)

# --- Markdown pages (README sections, specification, structure, changelog) ----------------
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3

# --- Gallery ------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "within_subsection_order": "FileNameSortKey",
    "doc_module": ("trackdecay",),
    "backreferences_dir": "api/generated/backreferences",
    "reference_url": {"trackdecay": None},
    "remove_config_comments": True,
    "download_all_examples": False,
    "show_memory": False,
    "min_reported_time": 1,
}

# --- HTML ----------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"trackdecay {release}"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "header_links_before_dropdown": 7,
    "secondary_sidebar_items": ["page-toc", "sourcelink"],
}
html_show_sourcelink = False
html_static_path: list[str] = []
