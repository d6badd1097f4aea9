"""Calibrate a track model to measurements: ``trackdecay.fit`` (issue 13).

Fits free track parameters, named by their study-file path (``pad.stiffness``,
``ballast.loss_factor``, ``damper.stage1.mass``, ...), to measured EN 15461 decay rates and
measured receptances, mobilities or accelerances, with uncertainties.

Modules: :mod:`.parameters` (names -> the frozen track tree), :mod:`.data` (measurements),
:mod:`.predict` (the model side, like with like), :mod:`.residuals` (dB residuals),
:mod:`.uncertainty` (covariance and identifiability), :mod:`.problem` (variables, checks),
:mod:`.settings` and :mod:`.driver` (the search),
:mod:`.result` (:class:`FitResult`), :mod:`.plotting` (figure), :mod:`.measured` (the
measured CSV files), :mod:`.fitfile` (the ``[fit]`` table), :mod:`.outputs` (the output folder),
:mod:`.page` (its report page).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.calibration.data import DecayRateData, FrequencyResponseData
    from trackdecay.calibration.driver import fit, solve
    from trackdecay.calibration.parameters import fittable
    from trackdecay.calibration.predict import Accuracy
    from trackdecay.calibration.problem import DEFAULT_FREE, Problem, build_problem
    from trackdecay.calibration.result import FitResult, FittedParameter, ResidualBlock
    from trackdecay.calibration.settings import FitSettings

__all__ = [
    "DEFAULT_FREE",
    "Accuracy",
    "DecayRateData",
    "FitResult",
    "FitSettings",
    "FittedParameter",
    "FrequencyResponseData",
    "Problem",
    "ResidualBlock",
    "build_problem",
    "fit",
    "fittable",
    "solve",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "DEFAULT_FREE": "trackdecay.calibration.problem",
    "Accuracy": "trackdecay.calibration.predict",
    "DecayRateData": "trackdecay.calibration.data",
    "FitResult": "trackdecay.calibration.result",
    "FitSettings": "trackdecay.calibration.settings",
    "FittedParameter": "trackdecay.calibration.result",
    "FrequencyResponseData": "trackdecay.calibration.data",
    "Problem": "trackdecay.calibration.problem",
    "ResidualBlock": "trackdecay.calibration.result",
    "build_problem": "trackdecay.calibration.problem",
    "fit": "trackdecay.calibration.driver",
    "fittable": "trackdecay.calibration.parameters",
    "solve": "trackdecay.calibration.driver",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
