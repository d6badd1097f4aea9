"""Constants of the model that the parser shows (choices, defaults), written out here so that
building the parser (``trackdecay --help``) imports neither numpy nor the model.

Each one is a copy: ``tests/test_startup.py`` checks it against the module that owns it
(named in its comment), so that the two cannot drift apart.
"""

from typing import Literal

#: :data:`trackdecay.response.NAMED_POSITIONS`.
POSITIONS: tuple[Literal["midspan", "above_sleeper"], ...] = ("midspan", "above_sleeper")
#: :data:`trackdecay.decay_result.POINTS_PER_BAND`.
POINTS_PER_BAND = 64
#: :data:`trackdecay.decay_result.PARTITION_EXTENT_BAYS`.
PARTITION_EXTENT_BAYS = 192
#: The keys of :data:`trackdecay.design.objectives.OBJECTIVES`.
OBJECTIVES = ("a_weighted", "tdr_gain", "least_mass", "pass_by")
#: The keys of :data:`trackdecay.design.objectives.AGGREGATES`.
AGGREGATES = ("mean", "worst")
#: :data:`trackdecay.design.space.LAYOUTS`.
LAYOUTS = ("chain", "parallel")
#: :data:`trackdecay.design.space.MAX_STAGES`.
MAX_STAGES = 3
