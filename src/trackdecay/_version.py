"""The package's version (recorded in every study Dataset and run folder).

The one place it is written: ``pyproject.toml`` reads it from here (``attr``), so that the
command line need not import ``importlib.metadata`` to know it.
"""

from __future__ import annotations

__version__ = "0.1.0"
