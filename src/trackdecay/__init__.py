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

from typing import TYPE_CHECKING

from trackdecay import _lazy
from trackdecay._version import __version__

if TYPE_CHECKING:
    from trackdecay.bands import third_octave_bands
    from trackdecay.calibration import FitResult, fit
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
    from trackdecay.decay_result import DecayRate, track_decay_rate
    from trackdecay.design import DesignResult, design_damper
    from trackdecay.en15461 import (
        EN15461Result,
        from_transfer_function,
        position_grid,
        virtual_measurement,
    )
    from trackdecay.io.datasets import read_study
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
    from trackdecay.noise.change import NoiseChange
    from trackdecay.noise.pass_by import pass_by_change
    from trackdecay.noise.settings import PassBySettings, RoughnessSpectrum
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
    "PassBySettings",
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

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "Ballast": "trackdecay.model",
    "BeamSleeper": "trackdecay.components.flexible_sleepers",
    "Damper": "trackdecay.model",
    "DamperStage": "trackdecay.model",
    "DecayRate": "trackdecay.decay_result",
    "DesignResult": "trackdecay.design",
    "EN15461Result": "trackdecay.en15461",
    "FitResult": "trackdecay.calibration",
    "FractionalZener": "trackdecay.components.elements",
    "NoiseChange": "trackdecay.noise.change",
    "PAD_CLASSES": "trackdecay.components.library",
    "PassBySettings": "trackdecay.noise.settings",
    "PlausibilityWarning": "trackdecay.units",
    "Propagation": "trackdecay.propagation",
    "RAILS": "trackdecay.components.rails",
    "Rail": "trackdecay.model",
    "RailPad": "trackdecay.model",
    "Receptance": "trackdecay.response",
    "RoughnessSpectrum": "trackdecay.noise.settings",
    "SLEEPERS": "trackdecay.components.library",
    "Sleeper": "trackdecay.model",
    "SleeperReceptance": "trackdecay.components.flexible_sleepers",
    "SleeperSegment": "trackdecay.components.flexible_sleepers",
    "SolverInfo": "trackdecay.response",
    "StiffnessTable": "trackdecay.components.elements",
    "Support": "trackdecay.model",
    "Track": "trackdecay.model",
    "TruncationWarning": "trackdecay.response",
    "Viscous": "trackdecay.components.elements",
    "WaveField": "trackdecay.response",
    "classify_pad": "trackdecay.components.library",
    "design_damper": "trackdecay.design",
    "displacement": "trackdecay.response",
    "fit": "trackdecay.calibration",
    "from_transfer_function": "trackdecay.en15461",
    "pad_class": "trackdecay.components.library",
    "pass_by_change": "trackdecay.noise.pass_by",
    "position_grid": "trackdecay.en15461",
    "propagation": "trackdecay.propagation",
    "rail": "trackdecay.components.rails",
    "read_study": "trackdecay.io.datasets",
    "receptance": "trackdecay.response",
    "reference_track": "trackdecay.presets",
    "sleeper": "trackdecay.components.library",
    "third_octave_bands": "trackdecay.bands",
    "track_decay_rate": "trackdecay.decay_result",
    "virtual_measurement": "trackdecay.en15461",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
