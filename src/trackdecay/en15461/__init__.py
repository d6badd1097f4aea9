"""Track decay rate per EN 15461 from measured or model transfer functions (one concept).

- :mod:`~trackdecay.en15461.physics` (layer 1): the standard's procedure on arrays: the
  measurement positions, band levels, the decay rate of Eq. (1) and its quality checks.
- :mod:`~trackdecay.en15461.result` (layer 2): :class:`EN15461Result` and the three ways to
  obtain it, :func:`from_transfer_function` (narrow-band measurement),
  :func:`from_band_levels` (band magnitudes) and :func:`virtual_measurement` (a model
  track), with the ISO 3095 limit and :func:`with_rail_noise_change`.
- :mod:`~trackdecay.en15461.plot` (layer 3): the EN 15461 §9.2 figure (``result.plot()``).

The measurement files are read by :mod:`trackdecay.io.measurements`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.en15461.physics import (
        DB_PER_NEPER,
        FAR_FIELD_DROP,
        FLOOR_FACTOR,
        POSITIONS_IN_BAYS,
        UNSUPPORTED_BAY,
        above_floor,
        band_mean_square,
        check_positions,
        decay_rate,
        decay_rate_floor,
        far_field_drop,
        far_field_ok,
        position_grid,
        position_weights,
        single_wave_decay_rate,
    )
    from trackdecay.en15461.result import (
        DEFAULT_FMAX,
        DEFAULT_FMIN,
        DEFAULT_LINES_PER_BAND,
        SUPPORT_MARGIN_BAYS,
        EN15461Result,
        band_lines,
        from_band_levels,
        from_transfer_function,
        model_supports,
        principal_wave_band_rate,
        virtual_measurement,
        with_rail_noise_change,
    )

__all__ = [
    "DB_PER_NEPER",
    "DEFAULT_FMAX",
    "DEFAULT_FMIN",
    "DEFAULT_LINES_PER_BAND",
    "FAR_FIELD_DROP",
    "FLOOR_FACTOR",
    "POSITIONS_IN_BAYS",
    "SUPPORT_MARGIN_BAYS",
    "UNSUPPORTED_BAY",
    "EN15461Result",
    "above_floor",
    "band_lines",
    "band_mean_square",
    "check_positions",
    "decay_rate",
    "decay_rate_floor",
    "far_field_drop",
    "far_field_ok",
    "from_band_levels",
    "from_transfer_function",
    "model_supports",
    "position_grid",
    "position_weights",
    "principal_wave_band_rate",
    "single_wave_decay_rate",
    "virtual_measurement",
    "with_rail_noise_change",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "DB_PER_NEPER": "trackdecay.en15461.physics",
    "DEFAULT_FMAX": "trackdecay.en15461.defaults",
    "DEFAULT_FMIN": "trackdecay.en15461.defaults",
    "DEFAULT_LINES_PER_BAND": "trackdecay.en15461.defaults",
    "FAR_FIELD_DROP": "trackdecay.en15461.physics",
    "FLOOR_FACTOR": "trackdecay.en15461.physics",
    "POSITIONS_IN_BAYS": "trackdecay.en15461.physics",
    "SUPPORT_MARGIN_BAYS": "trackdecay.en15461.result",
    "UNSUPPORTED_BAY": "trackdecay.en15461.physics",
    "EN15461Result": "trackdecay.en15461.result",
    "above_floor": "trackdecay.en15461.physics",
    "band_lines": "trackdecay.en15461.result",
    "band_mean_square": "trackdecay.en15461.physics",
    "check_positions": "trackdecay.en15461.physics",
    "decay_rate": "trackdecay.en15461.physics",
    "decay_rate_floor": "trackdecay.en15461.physics",
    "far_field_drop": "trackdecay.en15461.physics",
    "far_field_ok": "trackdecay.en15461.physics",
    "from_band_levels": "trackdecay.en15461.result",
    "from_transfer_function": "trackdecay.en15461.result",
    "model_supports": "trackdecay.en15461.result",
    "position_grid": "trackdecay.en15461.physics",
    "position_weights": "trackdecay.en15461.physics",
    "principal_wave_band_rate": "trackdecay.en15461.result",
    "single_wave_decay_rate": "trackdecay.en15461.physics",
    "virtual_measurement": "trackdecay.en15461.result",
    "with_rail_noise_change": "trackdecay.en15461.result",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
