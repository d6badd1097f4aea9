"""An irregular zone embedded exactly in the infinite periodic track (one concept,
spec/irregular.md).

- :mod:`~trackdecay.irregular.physics` (layer 1): the periodic track's transfer receptance
  ``G(x, xi)`` from its Floquet waves and the zone's correction system
  ``(I + G_zz dK) w_z = g_F`` (Eq. 2), solved in O(K) with the semiseparable sweeps of
  :mod:`trackdecay.semiseparable` (or densely, as a reference).
- :mod:`~trackdecay.irregular.track` (layer 2): :class:`IrregularTrack` (supports and dampers
  of the zone, each with its own component; ``None`` for a hanging sleeper or a missing
  damper) and :func:`zone` (changes relative to the regular layout).
- :mod:`~trackdecay.irregular.response` (layer 2): :func:`receptance`, :func:`displacement`,
  :func:`track_decay_rates`, and for Monte Carlo drivers :func:`prepare` (a
  :class:`Background` reused across realisations) with the array functions
  :func:`receptance_values` and :func:`decay_rate_values`.
- :mod:`~trackdecay.irregular.random_zone` (layer 2): random tracks: :class:`Scatter` and
  :class:`RandomZone` (how the zone's supports and dampers scatter), its seeded realisations
  and :func:`monte_carlo` (receptance and decay rate of many realisations).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.irregular.physics import AccuracyWarning
    from trackdecay.irregular.random_zone import (
        DecaySettings,
        MonteCarloResult,
        RandomZone,
        Scatter,
        monte_carlo,
        realisation_generator,
    )
    from trackdecay.irregular.response import (
        Background,
        decay_rate_values,
        displacement,
        prepare,
        receptance,
        receptance_values,
        track_decay_rates,
    )
    from trackdecay.irregular.track import IrregularTrack, zone

__all__ = [
    "AccuracyWarning",
    "Background",
    "DecaySettings",
    "IrregularTrack",
    "MonteCarloResult",
    "RandomZone",
    "Scatter",
    "decay_rate_values",
    "displacement",
    "monte_carlo",
    "prepare",
    "realisation_generator",
    "receptance",
    "receptance_values",
    "track_decay_rates",
    "zone",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "AccuracyWarning": "trackdecay.irregular.physics",
    "Background": "trackdecay.irregular.response",
    "DecaySettings": "trackdecay.irregular.random_zone",
    "IrregularTrack": "trackdecay.irregular.track",
    "MonteCarloResult": "trackdecay.irregular.random_zone",
    "RandomZone": "trackdecay.irregular.random_zone",
    "Scatter": "trackdecay.irregular.random_zone",
    "decay_rate_values": "trackdecay.irregular.response",
    "displacement": "trackdecay.irregular.response",
    "monte_carlo": "trackdecay.irregular.random_zone",
    "prepare": "trackdecay.irregular.response",
    "realisation_generator": "trackdecay.irregular.random_zone",
    "receptance": "trackdecay.irregular.response",
    "receptance_values": "trackdecay.irregular.response",
    "track_decay_rates": "trackdecay.irregular.response",
    "zone": "trackdecay.irregular.track",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
