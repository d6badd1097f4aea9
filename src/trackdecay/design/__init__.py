"""Design a rail damper (issue 14): optimised stages, mass-vs-objective front, robust design.

``design_damper(tracks, mass_budget, stages=2, bounds=..., objective="a_weighted", seed=0)``
searches damper masses, stiffnesses and loss factors (and optionally the position in the bay)
for the best objective at each mass budget, and returns a :class:`DesignResult` with the
front, the designs as study files, the reference damper on the same tracks, the
STARDAMP-style estimate beside the full model and a sensitivity table.

Modules: :mod:`~trackdecay.design.optimiser` (seeded global search and local polish, generic),
:mod:`~trackdecay.design.space` (variables and bounds), :mod:`~trackdecay.design.objectives`
(the objectives table), :mod:`~trackdecay.design.stardamp` (the quick estimate),
:mod:`~trackdecay.design.inputs` (the arguments checked), :mod:`~trackdecay.design.search`
(the engine), :mod:`~trackdecay.design.result`,
:mod:`~trackdecay.design.files` and :mod:`~trackdecay.design.plotting` (outputs).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.design.objectives import AGGREGATES, OBJECTIVES, Case, Objective
    from trackdecay.design.optimiser import Optimum, minimise
    from trackdecay.design.result import (
        Design,
        DesignResult,
        Evaluated,
        SearchSettings,
        Sensitivity,
        TdrSettings,
    )
    from trackdecay.design.search import design_damper
    from trackdecay.design.space import LAYOUTS, DesignBounds, DesignSpace
    from trackdecay.design.stardamp import damper_decay_rate, stardamp_estimate

__all__ = [
    "AGGREGATES",
    "LAYOUTS",
    "OBJECTIVES",
    "Case",
    "Design",
    "DesignBounds",
    "DesignResult",
    "DesignSpace",
    "Evaluated",
    "Objective",
    "Optimum",
    "SearchSettings",
    "Sensitivity",
    "TdrSettings",
    "damper_decay_rate",
    "design_damper",
    "minimise",
    "stardamp_estimate",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "AGGREGATES": "trackdecay.design.objectives",
    "LAYOUTS": "trackdecay.design.space",
    "OBJECTIVES": "trackdecay.design.objectives",
    "Case": "trackdecay.design.objectives",
    "Design": "trackdecay.design.result",
    "DesignBounds": "trackdecay.design.space",
    "DesignResult": "trackdecay.design.result",
    "DesignSpace": "trackdecay.design.space",
    "Evaluated": "trackdecay.design.result",
    "Objective": "trackdecay.design.objectives",
    "Optimum": "trackdecay.design.optimiser",
    "SearchSettings": "trackdecay.design.result",
    "Sensitivity": "trackdecay.design.result",
    "TdrSettings": "trackdecay.design.result",
    "damper_decay_rate": "trackdecay.design.stardamp",
    "design_damper": "trackdecay.design.search",
    "minimise": "trackdecay.design.optimiser",
    "stardamp_estimate": "trackdecay.design.stardamp",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
