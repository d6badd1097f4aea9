"""The named force and response positions: their names, where they lie in a sleeper bay, and
how far from the origin a distance may be (layer 2, vocabulary; one home, imported wherever a
position is named).

It imports nothing of the model or numpy, so that the command line's parser can offer the
names without loading the model (:mod:`trackdecay.commands._choices`). A study file and the
command line's ``--position`` name a position (a name or a distance) by the one rule of
:mod:`trackdecay.config.positions`.
"""

from __future__ import annotations

from typing import Literal, get_args

#: A position with a name of its own: mid-span between two supports, or above a support.
NamedPosition = Literal["midspan", "above_sleeper"]
#: The named positions, in this order wherever the package lists them.
NAMED_POSITIONS: tuple[NamedPosition, ...] = get_args(NamedPosition)
#: Where each named position lies: its distance from a support as a fraction of the sleeper
#: bay [-].
BAY_FRACTION: dict[NamedPosition, float] = dict(zip(NAMED_POSITIONS, (0.5, 0.0), strict=True))
#: Largest distance of a position from the origin [m]: a double resolves 1e-10 m there (the
#: engine's limit, :func:`trackdecay.response.check_distance`).
POSITION_LIMIT = 1e6
