"""Noise from track decay rates (one concept).

- :mod:`~trackdecay.noise.rail` (layer 1): the change of **rail-radiated** sound from a change
  of track decay rate, ``10 lg(TDR_without / TDR_with)``, and its A-weighted single number.
- :mod:`~trackdecay.noise.rolling` (layer 1): CNOSSOS-EU rolling-noise component levels
  (roughness, contact filter, track and vehicle transfer functions) and the total pass-by
  change when a treatment changes only the track part.
- :mod:`~trackdecay.noise.cnossos_tables` (data): the CNOSSOS-EU railway tables, Directive
  (EU) 2015/996 Annex II as amended by (EU) 2021/1226, cited table by table.
- :mod:`~trackdecay.noise.settings` (layer 2): :class:`PassBySettings` (vehicle, track,
  roughness, model choices) and :class:`RoughnessSpectrum`, checked against the CNOSSOS-EU
  tables.
- :mod:`~trackdecay.noise.components` (layer 2): the rolling noise the settings give without
  treatment, :func:`rolling_noise` / :class:`RollingNoise`, computed once for many
  treatments, and :class:`TreatmentWeights` (damper design).
- :mod:`~trackdecay.noise.change` (layer 2): the result :class:`NoiseChange`.
- :mod:`~trackdecay.noise.pass_by` (layer 2): :func:`pass_by_change`, one call from decay
  rates to the :class:`NoiseChange`.
- :mod:`~trackdecay.noise.plot` (layer 3): the component and change figures
  (``NoiseChange.plot()``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.noise.change import NoiseChange
    from trackdecay.noise.components import RollingNoise, TreatmentWeights, rolling_noise
    from trackdecay.noise.pass_by import pass_by_change
    from trackdecay.noise.rail import a_weighted_change, level_change
    from trackdecay.noise.settings import PassBySettings, RoughnessSpectrum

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
    "NoiseChange": "trackdecay.noise.change",
    "PassBySettings": "trackdecay.noise.settings",
    "RollingNoise": "trackdecay.noise.components",
    "RoughnessSpectrum": "trackdecay.noise.settings",
    "TreatmentWeights": "trackdecay.noise.components",
    "a_weighted_change": "trackdecay.noise.rail",
    "level_change": "trackdecay.noise.rail",
    "pass_by_change": "trackdecay.noise.pass_by",
    "rolling_noise": "trackdecay.noise.components",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
