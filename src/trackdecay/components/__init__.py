"""Real track components (one concept, layer 2).

- :mod:`~trackdecay.components.rails`: the rail library (EN 13674-1 profiles) with sources.
- :mod:`~trackdecay.components.elements`: frequency-dependent resilient elements for pads and
  ballast (viscous, fractional Zener with a temperature shift, measured tables); the layer-1
  laws are in :mod:`trackdecay.viscoelastic`.
- :mod:`~trackdecay.components.flexible_sleepers`: a beam sleeper on the ballast or a measured
  rail-seat receptance instead of the rigid half mass; the layer-1 beam is in
  :mod:`trackdecay.sleepers`.
- :mod:`~trackdecay.components.library`: named components (sleepers, CNOSSOS-EU pad classes)
  and their plain dict forms.

The hysteretic ``RailPad``, ``Sleeper``, ``Ballast`` and ``Rail`` are in
:mod:`trackdecay.model`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.components.elements import FractionalZener, StiffnessTable, Viscous
    from trackdecay.components.flexible_sleepers import (
        BeamSleeper,
        SleeperReceptance,
        SleeperSegment,
    )
    from trackdecay.components.library import (
        PAD_CLASSES,
        SLEEPERS,
        classify_pad,
        pad_class,
        sleeper,
    )
    from trackdecay.components.rails import RAILS, rail

__all__ = [
    "PAD_CLASSES",
    "RAILS",
    "SLEEPERS",
    "BeamSleeper",
    "FractionalZener",
    "SleeperReceptance",
    "SleeperSegment",
    "StiffnessTable",
    "Viscous",
    "classify_pad",
    "pad_class",
    "rail",
    "sleeper",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "PAD_CLASSES": "trackdecay.components.library",
    "RAILS": "trackdecay.components.rails",
    "SLEEPERS": "trackdecay.components.library",
    "BeamSleeper": "trackdecay.components.flexible_sleepers",
    "FractionalZener": "trackdecay.components.elements",
    "SleeperReceptance": "trackdecay.components.flexible_sleepers",
    "SleeperSegment": "trackdecay.components.flexible_sleepers",
    "StiffnessTable": "trackdecay.components.elements",
    "Viscous": "trackdecay.components.elements",
    "classify_pad": "trackdecay.components.library",
    "pad_class": "trackdecay.components.library",
    "rail": "trackdecay.components.rails",
    "sleeper": "trackdecay.components.library",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
