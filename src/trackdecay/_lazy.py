"""Lazy package faces (PEP 562): a package's exported names are imported on first use.

A package ``__init__`` lists its names in ``__all__`` and in a table name -> submodule, and
imports them under ``if TYPE_CHECKING:`` so that type checkers and IDEs see them; at run time
:func:`attach` gives it the module ``__getattr__`` and ``__dir__`` that resolve a name from
the table the first time it is asked for. ``import trackdecay`` therefore costs only what the
caller uses (the command line's ``--help`` imports none of the physics).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from types import ModuleType
from typing import Any


class _Face(ModuleType):
    """A package whose exported names win over its submodules of the same name.

    Importing a submodule sets it as an attribute of its package; when the package exports a
    function of that name (``trackdecay.propagation``), the function stays the attribute.
    """

    _shadowed: frozenset[str] = frozenset()

    def __setattr__(self, name: str, value: Any) -> None:
        if name in type(self)._shadowed and isinstance(value, ModuleType):
            return
        super().__setattr__(name, value)


def attach(
    package: str, table: Mapping[str, str], exported: list[str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of package ``package``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    table : Mapping[str, str]
        Exported name -> the module that defines it (absolute dotted name).
    exported : list of str
        The package's ``__all__``: what ``dir(package)`` lists.

    Returns
    -------
    (__getattr__, __dir__)
        Functions to assign to the package's module globals.
    """
    module = sys.modules[package]
    shadowed = frozenset(name for name, home in table.items() if home == f"{package}.{name}")
    shadowed |= frozenset(name for name in table if f"{package}.{name}" in table.values())
    if shadowed:
        face = type("_Face", (_Face,), {"_shadowed": shadowed, "__module__": __name__})
        module.__class__ = face

    def __getattr__(name: str) -> Any:
        home = table.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(home), name)
        ModuleType.__setattr__(module, name, value)  # later look-ups skip __getattr__
        return value

    def __dir__() -> list[str]:
        return sorted(exported)

    return __getattr__, __dir__
