"""Constants of the model that the parser shows (choices, defaults), written out here so that
building the parser (``trackdecay --help``) imports neither numpy nor the model.

The named positions are imported from their home, :mod:`trackdecay.positions`, which imports
nothing heavy. Each other one is a copy of a constant of a module that imports numpy:
``tests/test_startup.py`` checks it against the module that owns it (named in its comment), so
that the two cannot drift apart.
"""

from trackdecay.positions import NAMED_POSITIONS as POSITIONS

__all__ = [
    "AGGREGATES",
    "LAYOUTS",
    "MAX_STAGES",
    "OBJECTIVES",
    "PARTITION_EXTENT_BAYS",
    "POINTS_PER_BAND",
    "POSITIONS",
]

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
