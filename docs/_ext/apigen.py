"""Write the API reference pages from the package's export lists.

One page per namespace (``docs/api/<name>.rst``, generated at every build and not
committed): the namespace's docstring, then tables of its classes, functions and warnings
(each with a page of its own, written by autosummary) and its documented constants. A
namespace's names are its ``__all__``; a module without one exports the public functions and
classes it defines and the constants it documents with a ``#:`` comment.

Every function and class is documented once, under the first namespace of :data:`SECTIONS`
that exports it (``trackdecay.receptance``, not ``trackdecay.response.receptance``); the other
namespaces that export it link to that page.
"""

from __future__ import annotations

import importlib
import inspect
import pathlib
import sys
from types import ModuleType
from typing import Any

import numpy as np
from sphinx.pycode import ModuleAnalyzer

#: The reference's sections, in order: (heading, text, namespaces).
SECTIONS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    (
        "The package",
        "Everything a user of the Python API needs, importable as ``trackdecay.NAME``.",
        ("trackdecay",),
    ),
    (
        "Studies, files and the report (layer 3)",
        "Scenario grids and their engine, study files, file formats, the report; no physics.",
        (
            "trackdecay.study",
            "trackdecay.config",
            "trackdecay.io",
            "trackdecay.report",
            "trackdecay.progress",
            "trackdecay.errors",
        ),
    ),
    (
        "Concepts with several modules",
        "Each package's page says which of its modules holds which layer.",
        (
            "trackdecay.en15461",
            "trackdecay.components",
            "trackdecay.noise",
            "trackdecay.irregular",
            "trackdecay.calibration",
            "trackdecay.design",
        ),
    ),
    (
        "Model objects and results (layer 2)",
        "Frozen, validated dataclasses and the functions that return result objects.",
        (
            "trackdecay.model",
            "trackdecay.presets",
            "trackdecay.units",
            "trackdecay.positions",
            "trackdecay.response",
            "trackdecay.decay_result",
            "trackdecay.propagation",
        ),
    ),
    (
        "Physics (layer 1)",
        "Pure functions on numpy arrays in SI units; each equation is marked with its "
        "section of the :doc:`specification <../specification>`.",
        (
            "trackdecay.timoshenko",
            "trackdecay.supports",
            "trackdecay.viscoelastic",
            "trackdecay.sleepers",
            "trackdecay.dampers",
            "trackdecay.truncated",
            "trackdecay.semiseparable",
            "trackdecay.periodic",
            "trackdecay.irregular.physics",
            "trackdecay.bands",
            "trackdecay.decay",
            "trackdecay.features",
            "trackdecay.waves",
            "trackdecay.standards",
            "trackdecay.noise.rail",
            "trackdecay.noise.rolling",
            "trackdecay.noise.cnossos_tables",
            "trackdecay.en15461.physics",
        ),
    ),
)

#: Values shown on the page only when their ``repr`` is at most this long.
MAX_VALUE_REPR = 60


def _is_routine(obj: object) -> bool:
    return inspect.isfunction(obj) or inspect.isbuiltin(obj)


def _attribute_docs(module: ModuleType) -> dict[str, list[str]]:
    """The ``#:`` comments (and docstrings after assignments) of ``module``'s globals."""
    try:
        docs = ModuleAnalyzer.for_module(module.__name__).find_attr_docs()
    except Exception:  # a module without source: no comments
        return {}
    return {name: list(lines) for (scope, name), lines in docs.items() if not scope}


def _exports(module: ModuleType) -> list[str]:
    """The names ``module`` exports, in its own order."""
    if hasattr(module, "__all__"):
        return [name for name in module.__all__ if not name.startswith("__")]
    documented = _attribute_docs(module)
    names = []
    for name, obj in vars(module).items():
        if name.startswith("_"):
            continue
        if inspect.isclass(obj) or _is_routine(obj):
            if getattr(obj, "__module__", None) == module.__name__:
                names.append(name)
        elif name in documented:
            names.append(name)
    return names


def _constant_doc(name: str, obj: object, home: ModuleType) -> list[str]:
    """The ``#:`` comment of constant ``name``, found in the module that defines it."""
    candidates = [home] + [
        module
        for key, module in sorted(sys.modules.items())
        if key.startswith("trackdecay.") and module is not home
    ]
    for module in candidates:
        if getattr(module, name, None) is obj:
            lines = _attribute_docs(module).get(name)
            if lines:
                return lines
    return []


def _value_option(obj: object) -> str | None:
    if isinstance(obj, np.generic):
        obj = obj.item()
    text = repr(obj)
    if isinstance(obj, int | float | str | bool | tuple) and len(text) <= MAX_VALUE_REPR:
        return text
    return None


def _namespaces() -> list[str]:
    return [name for _, _, names in SECTIONS for name in names]


def primary_names() -> dict[int, str]:
    """``id(object)`` -> the one name a function or class is documented under."""
    primary: dict[int, str] = {}
    for namespace in _namespaces():
        module = importlib.import_module(namespace)
        for name in _exports(module):
            obj = getattr(module, name)
            if inspect.isclass(obj) or _is_routine(obj):
                primary.setdefault(id(obj), f"{namespace}.{name}")
    return primary


def _table(title: str, names: list[str], toctree: bool, intro: str = "") -> list[str]:
    if not names:
        return []
    lines = [title, "-" * len(title), ""]
    if intro:
        lines += [intro, ""]
    lines += [".. autosummary::"]
    if toctree:
        lines += ["   :toctree: generated/"]
    lines += ["   :nosignatures:", ""]
    lines += [f"   {name}" for name in names]
    return [*lines, ""]


def namespace_page(namespace: str, primary: dict[int, str]) -> str:
    """The reST source of one namespace's page."""
    module = importlib.import_module(namespace)
    classes, warnings_, functions, elsewhere, constants = [], [], [], [], []
    for name in _exports(module):
        obj = getattr(module, name)
        if inspect.isclass(obj) or _is_routine(obj):
            home = primary[id(obj)]
            if home != f"{namespace}.{name}":
                elsewhere.append(home)
            elif inspect.isclass(obj) and issubclass(obj, BaseException):
                warnings_.append(name)
            elif inspect.isclass(obj):
                classes.append(name)
            else:
                functions.append(name)
        else:
            constants.append(name)
    lines = [namespace, "=" * len(namespace), ""]
    lines += [f".. automodule:: {namespace}"]
    if namespace in primary.values():  # trackdecay.propagation: the function, not the module
        lines += ["   :no-index:"]
    lines += ["", f".. currentmodule:: {namespace}", ""]
    lines += _table("Classes", classes, toctree=True)
    lines += _table("Functions", functions, toctree=True)
    lines += _table("Exceptions and warnings", warnings_, toctree=True)
    lines += _table(
        "Also exported here",
        elsewhere,
        toctree=False,
        intro="These names are documented where the reference lists them first.",
    )
    if constants:
        lines += ["Constants", "---------", ""]
        for name in constants:
            obj = getattr(module, name)
            lines += [f".. py:data:: {name}"]
            value = _value_option(obj)
            if value is not None:
                lines += [f"   :value: {value}"]
            lines += [""]
            doc = _constant_doc(name, obj, module)
            lines += [f"   {line}" if line.strip() else "" for line in doc] or [
                f"   ``{type(obj).__name__}``"
            ]
            lines += [""]
    return "\n".join(lines) + "\n"


def index_page() -> str:
    """The reST source of the reference's front page."""
    title = "API reference"
    lines = [title, "=" * len(title), ""]
    lines += [
        "Generated from the docstrings (numpydoc). Shapes and units are in every "
        "``Returns``; equations cite the :doc:`specification <../specification>` "
        "(``model.md §n``). The layers and each module's job: :doc:`../structure`.",
        "",
    ]
    for heading, text, namespaces in SECTIONS:
        lines += [heading, "-" * len(heading), "", text, ""]
        lines += [".. toctree::", "   :maxdepth: 1", ""]
        lines += [f"   {namespace}" for namespace in namespaces]
        lines += [""]
    return "\n".join(lines)


def _write_if_changed(path: pathlib.Path, text: str) -> None:
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def write(api_dir: pathlib.Path) -> None:
    """Write ``api_dir``: the index and one page per namespace (unchanged pages are left
    alone, so that an incremental build stays incremental)."""
    api_dir.mkdir(parents=True, exist_ok=True)
    primary = primary_names()
    pages = {"index": index_page()}
    pages.update({namespace: namespace_page(namespace, primary) for namespace in _namespaces()})
    for stale in api_dir.glob("*.rst"):
        if stale.stem not in pages:
            stale.unlink()
    for name, text in pages.items():
        _write_if_changed(api_dir / f"{name}.rst", text)


# --- Cross-references to where a name is documented ----------------------------------------


def _import(name: str) -> tuple[bool, object]:
    """``(found, object)`` for a dotted name: the longest importable module, then attributes."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        try:
            for part in parts[cut:]:
                obj = getattr(obj, part)
        except AttributeError:
            return False, None
        return True, obj
    return False, None


def documented_name(name: str, primary: dict[int, str]) -> str | None:
    """The name under which the reference documents what ``name`` refers to, if another.

    ``trackdecay.decay_result.track_decay_rate`` -> ``trackdecay.track_decay_rate``; a member
    of a class -> the same member of the class's documented name; a constant -> the first
    namespace that exports it; a module that has no page -> the namespace page it belongs to.
    """
    if not name.startswith("trackdecay"):
        return None
    found, obj = _import(name)
    if not found:  # a dataclass field without a default is no class attribute
        owner, _, attribute = name.rpartition(".")
        found, owner_obj = _import(owner)
        fields = getattr(owner_obj, "__dataclass_fields__", {}) if found else {}
        if attribute in fields and id(owner_obj) in primary:
            return f"{primary[id(owner_obj)]}.{attribute}"
        return None
    if isinstance(obj, ModuleType):
        homes = [ns for ns in _namespaces() if name == ns or name.startswith(ns + ".")]
        return max(homes, key=len) if homes else None
    if id(obj) in primary:
        return primary[id(obj)]
    owner, _, attribute = name.rpartition(".")
    found, owner_obj = _import(owner)
    if found and inspect.isclass(owner_obj) and id(owner_obj) in primary:
        return f"{primary[id(owner_obj)]}.{attribute}"
    for namespace in _namespaces():
        module = importlib.import_module(namespace)
        if attribute in _exports(module) and getattr(module, attribute) is obj:
            return f"{namespace}.{attribute}"
    # a constant no namespace exports: the page of the namespace its module belongs to
    return documented_name(owner, primary) if found and isinstance(owner_obj, ModuleType) else None


def resolve_elsewhere(app: Any, env: Any, node: Any, contnode: Any) -> Any:
    """``missing-reference``: a Python name written where it is defined (or relative to the
    current module) links to where the reference documents it."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip(".")
    module, owner = node.get("py:module"), node.get("py:class")
    candidates = [target]
    if module:
        candidates.append(f"{module}.{target}")
        if owner:
            candidates.append(f"{module}.{owner}.{target}")
    # a docstring's relative name is relative to the module that defines the documented
    # object (``trackdecay.en15461.result`` for the page of ``trackdecay.virtual_measurement``)
    found, page_object = _import(node["refdoc"].rpartition("/")[2])
    home = getattr(page_object, "__module__", None) if found else None
    if home and home != module:
        candidates.append(f"{home}.{target}")
    candidates.append(f"trackdecay.{target}")  # a bare name of the package's main API
    primary = _primary_cache(env)
    domain = env.domains["py"]
    for candidate in candidates:
        name = documented_name(candidate, primary)
        if name is None or name == node["reftarget"]:
            continue
        resolved = domain.resolve_xref(
            env, node["refdoc"], app.builder, "obj", name, node, contnode
        )
        if resolved is not None:
            return resolved
    return None


def _primary_cache(env: Any) -> dict[int, str]:
    cache = getattr(env, "_trackdecay_primary", None)
    if cache is None:
        cache = primary_names()
        env._trackdecay_primary = cache
    return cache


def setup(app: Any) -> dict[str, Any]:
    app.connect("missing-reference", resolve_elsewhere)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
