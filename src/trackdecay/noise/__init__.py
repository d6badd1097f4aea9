"""Noise from track decay rates (one concept).

- :mod:`~trackdecay.noise.rail` (layer 1): the change of **rail-radiated** sound from a change
  of track decay rate, ``10 lg(TDR_without / TDR_with)``, and its A-weighted single number.
- :mod:`~trackdecay.noise.rolling` (layer 1): CNOSSOS-EU rolling-noise component levels
  (roughness, contact filter, track and vehicle transfer functions) and the total pass-by
  change when a treatment changes only the track part.
- :mod:`~trackdecay.noise.cnossos_tables` (data): the CNOSSOS-EU railway tables, Directive
  (EU) 2015/996 Annex II as amended by (EU) 2021/1226, cited table by table.
- :mod:`~trackdecay.noise.pass_by` (layer 2): :func:`pass_by_change` and its result
  :class:`NoiseChange`; :class:`PassBySettings` (vehicle, track, roughness) and the
  rolling noise they give without treatment, :class:`RollingNoise`, computed once for many
  treatments (damper design).
- :mod:`~trackdecay.noise.plot` (layer 3): the component and change figures
  (``NoiseChange.plot()``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.noise.pass_by import (
        NoiseChange,
        PassBySettings,
        RollingNoise,
        RoughnessSpectrum,
        TreatmentWeights,
        pass_by_change,
        rolling_noise,
    )
    from trackdecay.noise.rail import a_weighted_change, level_change

__all__ = [
    "NoiseChange",
    "PassBySettings",
    "RollingNoise",
    "RoughnessSpectrum",
    "TreatmentWeights",
    "a_weighted_change",
    "level_change",
    "pass_by_change",
    "rolling_noise",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "NoiseChange": "trackdecay.noise.pass_by",
    "PassBySettings": "trackdecay.noise.pass_by",
    "RollingNoise": "trackdecay.noise.pass_by",
    "RoughnessSpectrum": "trackdecay.noise.pass_by",
    "TreatmentWeights": "trackdecay.noise.pass_by",
    "a_weighted_change": "trackdecay.noise.rail",
    "level_change": "trackdecay.noise.rail",
    "pass_by_change": "trackdecay.noise.pass_by",
    "rolling_noise": "trackdecay.noise.pass_by",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
