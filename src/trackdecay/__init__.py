"""trackdecay: vibration and decay of bending waves on railway track.

An infinite Timoshenko rail on discrete pad-sleeper-ballast supports, with optional
multi-mass rail dampers: receptance, rail displacement fields, Floquet propagation, track
decay rates (the reference study's and EN 15461's), one-third-octave bands, a library of
track components (rails, frequency-dependent pads and ballast, flexible sleepers), fitting
a track model to measurements, and the pass-by noise change of a treatment (CNOSSOS-EU
rolling noise).

Conventions: time dependence ``exp(+i omega t)``, displacement positive along the force,
hysteretic damping ``k (1 + i eta)``, SI units (receptance in m/N, decay in dB/m).
See :mod:`trackdecay.timoshenko` for the full statement, and ``docs/structure.md`` for how
the package is laid out.
"""

from typing import Any

from trackdecay._version import __version__
from trackdecay.bands import third_octave_bands
from trackdecay.calibration import FitResult, fit
from trackdecay.components.elements import FractionalZener, StiffnessTable, Viscous
from trackdecay.components.flexible_sleepers import BeamSleeper, SleeperReceptance, SleeperSegment
from trackdecay.components.library import PAD_CLASSES, SLEEPERS, classify_pad, pad_class, sleeper
from trackdecay.components.rails import RAILS, rail
from trackdecay.decay_result import DecayRate, track_decay_rate
from trackdecay.design import DesignResult, design_damper
from trackdecay.en15461 import (
    EN15461Result,
    from_transfer_function,
    position_grid,
    virtual_measurement,
)
from trackdecay.model import (
    Ballast,
    Damper,
    DamperStage,
    Rail,
    RailPad,
    Sleeper,
    Support,
    Track,
)
from trackdecay.noise.pass_by import NoiseChange, RoughnessSpectrum, pass_by_change
from trackdecay.presets import reference_track
from trackdecay.propagation import Propagation, propagation
from trackdecay.response import (
    Receptance,
    SolverInfo,
    TruncationWarning,
    WaveField,
    displacement,
    receptance,
)
from trackdecay.units import PlausibilityWarning

__all__ = [
    "PAD_CLASSES",
    "RAILS",
    "SLEEPERS",
    "Ballast",
    "BeamSleeper",
    "Damper",
    "DamperStage",
    "DecayRate",
    "DesignResult",
    "EN15461Result",
    "FitResult",
    "FractionalZener",
    "NoiseChange",
    "PlausibilityWarning",
    "Propagation",
    "Rail",
    "RailPad",
    "Receptance",
    "RoughnessSpectrum",
    "Sleeper",
    "SleeperReceptance",
    "SleeperSegment",
    "SolverInfo",
    "StiffnessTable",
    "Support",
    "Track",
    "TruncationWarning",
    "Viscous",
    "WaveField",
    "__version__",
    "classify_pad",
    "design_damper",
    "displacement",
    "fit",
    "from_transfer_function",
    "pad_class",
    "pass_by_change",
    "position_grid",
    "propagation",
    "rail",
    "read_study",
    "receptance",
    "reference_track",
    "sleeper",
    "third_octave_bands",
    "track_decay_rate",
    "virtual_measurement",
]


#: Names loaded on first use (their modules import xarray).
_LAZY = {"read_study": "trackdecay.io.datasets"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'trackdecay' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The documented API (:data:`__all__`), not the modules imported on the way."""
    return sorted(__all__)


del Any
