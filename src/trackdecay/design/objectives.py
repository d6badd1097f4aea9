"""What a damper design optimises: a table of objectives (like the report's figure table).

Each :class:`Objective` turns one :class:`Case` (a track, a force position, the decay rates
without and with the damper) into a number; the search averages it over the force positions,
then combines the tracks with an entry of :data:`AGGREGATES` (mean or worst case). Adding an
objective is one entry in :data:`OBJECTIVES`.

Objectives
----------
``a_weighted`` (default)
    A-weighted change of rail-radiated sound power [dB] as the package defines it
    (:func:`trackdecay.noise.a_weighted_change` of :func:`trackdecay.noise.level_change`,
    each band weighted by ``1 / TDR_without``), flat rail vibration spectrum unless one is
    given; lower (more negative) is better.
``tdr_gain``
    Mean increase of the decay rate over the target bands [dB/m]; higher is better.
``least_mass``
    Damper mass per bay [kg] subject to the EN ISO 3095:2013 vertical decay-rate limits in
    every design band that has one; lower is better, designs that miss a limit rank after
    every design that meets them all.
``pass_by``
    A-weighted change of the TOTAL pass-by rolling noise [dB], CNOSSOS-EU track + vehicle
    terms with the damper changing the rail's share of the track term
    (``NoiseChange.a_weighted_total_change`` of :func:`trackdecay.noise.pass_by_change`, for
    the vehicle, track class and roughness of :class:`trackdecay.noise.PassBySettings`);
    lower is better. The rolling-noise terms do not depend on the damper: they are computed
    once per design (:meth:`trackdecay.noise.RollingNoise.weights`) and reach the objective
    in :attr:`Case.pass_by`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from trackdecay import noise
from trackdecay.bands import Bands
from trackdecay.noise.components import TreatmentWeights
from trackdecay.standards import DEFAULT_LIMITS

#: Score added per unit of constraint violation (a relative shortfall, see
#: :meth:`trackdecay.design.space.DesignSpace.violation`) [objective unit].
CONSTRAINT_PENALTY = 100.0


@dataclass(frozen=True)
class Case:
    """One track and force position, seen by an objective.

    Attributes
    ----------
    bands : Bands
        The design bands, shape (n_band,).
    tdr_without, tdr_with : ndarray of float, shape (n_band,)
        Decay rate without and with the damper [dB/m].
    mass_per_bay : float
        Damper mass per sleeper bay [kg].
    rail_vibration_level : ndarray of float, shape (n_band,), or None
        Rail vibration level per band without treatment [dB]; ``None``: flat.
    target : ndarray of bool, shape (n_band,)
        Bands an objective restricted to target bands uses.
    pass_by : TreatmentWeights or None
        The rolling noise of the design's vehicle and track over ``bands``, precomputed
        (:meth:`trackdecay.noise.RollingNoise.weights`); ``None``: not available.
    """

    bands: Bands
    tdr_without: NDArray[np.float64]
    tdr_with: NDArray[np.float64]
    mass_per_bay: float
    rail_vibration_level: NDArray[np.float64] | None
    target: NDArray[np.bool_]
    pass_by: TreatmentWeights | None = None


def _no_violation(case: Case) -> float:
    return 0.0


def _signed(lower_is_better: bool) -> Callable[[float, float, float], float]:
    sign = 1.0 if lower_is_better else -1.0

    def score(value: float, violation: float, budget: float) -> float:
        return sign * value + CONSTRAINT_PENALTY * violation

    return score


@dataclass(frozen=True)
class Objective:
    """One entry of :data:`OBJECTIVES`."""

    name: str
    """Key in the table and in study files (``[design] objective``)."""
    description: str
    """One line for tables, figures and ``--help``."""
    unit: str
    """Unit of :attr:`value`, e.g. ``"dB"``."""
    value: Callable[[Case], float]
    """The number reported for a case."""
    lower_is_better: bool = True
    """Direction of :attr:`value`."""
    minimises_mass: bool = False
    """Whether the damper's mass is a search variable (bounded by the budget)."""
    violation: Callable[[Case], float] = _no_violation
    """How far a case misses the objective's own constraints, >= 0 (0: met)."""
    score: Callable[[float, float, float], float] | None = None
    """``score(value, violation, budget)`` minimised by the search; default ``+-value + 100
    violation``."""

    def scored(self, value: float, violation: float, budget: float) -> float:
        """The number the search minimises."""
        rule = self.score or _signed(self.lower_is_better)
        return float(rule(value, violation, budget))

    @property
    def label(self) -> str:
        """Axis label: description and unit."""
        return f"{self.description} [{self.unit}]"


def a_weighted_change(case: Case) -> float:
    """A-weighted rail-noise change [dB] (module docstring)."""
    change = noise.level_change(case.tdr_without, case.tdr_with)
    return noise.a_weighted_change(
        change, case.bands.centre, case.rail_vibration_level, tdr_without=case.tdr_without
    )


def pass_by_total_change(case: Case) -> float:
    """A-weighted total pass-by rolling-noise change [dB] (module docstring)."""
    if case.pass_by is None:
        raise ValueError("the pass_by objective needs Case.pass_by (RollingNoise.weights)")
    return case.pass_by.changes(case.tdr_without, case.tdr_with)[0]


def mean_tdr_gain(case: Case) -> float:
    """Mean of ``TDR_with - TDR_without`` over the target bands [dB/m]."""
    gain = case.tdr_with - case.tdr_without
    return float(np.mean(gain[case.target]))


def iso3095_shortfall(case: Case) -> float:
    """Sum over the bands with an EN ISO 3095 vertical limit of ``max(0, 10 lg(limit / TDR))``
    [dB]: 0 when the track with the damper meets every limit."""
    limit = DEFAULT_LIMITS.limit(case.bands.nominal, "vertical")
    has = np.isfinite(limit)
    short = 10 * np.log10(limit[has] / case.tdr_with[has])
    return float(np.sum(np.maximum(short, 0.0)))


def damper_mass(case: Case) -> float:
    """Damper mass per bay [kg]."""
    return float(case.mass_per_bay)


def _mass_score(value: float, violation: float, budget: float) -> float:
    # feasible designs score mass / budget <= 1; infeasible ones more than 1
    return value / budget + (1.0 + violation if violation > 0 else 0.0)


OBJECTIVES: dict[str, Objective] = {
    o.name: o
    for o in (
        Objective(
            "a_weighted",
            "A-weighted change of rail-radiated sound power",
            "dB",
            a_weighted_change,
        ),
        Objective(
            "tdr_gain",
            "mean track decay rate gain over the target bands",
            "dB/m",
            mean_tdr_gain,
            lower_is_better=False,
        ),
        Objective(
            "least_mass",
            f"damper mass per bay meeting the {DEFAULT_LIMITS.edition} vertical limits",
            "kg",
            damper_mass,
            minimises_mass=True,
            violation=iso3095_shortfall,
            score=_mass_score,
        ),
        Objective(
            "pass_by",
            "A-weighted change of the total pass-by rolling noise (CNOSSOS-EU)",
            "dB",
            pass_by_total_change,
        ),
    )
}
#: Objective used unless another is asked for.
DEFAULT_OBJECTIVE = "a_weighted"


@dataclass(frozen=True)
class Aggregate:
    """How the tracks of a robust design are combined."""

    name: str
    description: str
    pick: Callable[[NDArray[np.float64]], int | None]
    """Index of the track that stands for the set (worst case), or ``None`` (the mean)."""


def _mean(scores: NDArray[np.float64]) -> int | None:
    return None


def _worst(scores: NDArray[np.float64]) -> int | None:
    return int(np.argmax(scores))


AGGREGATES: dict[str, Aggregate] = {
    a.name: a
    for a in (
        Aggregate("mean", "mean over the tracks", _mean),
        Aggregate("worst", "worst track", _worst),
    )
}


def combine(
    aggregate: Aggregate, values: NDArray[np.float64], scores: NDArray[np.float64]
) -> tuple[float, float]:
    """The set's value and score from per-track values and scores, shape (n_track,).

    ``mean``: the means; ``worst``: the track with the highest score.
    """
    index = aggregate.pick(scores)
    if index is None:
        return float(np.mean(values)), float(np.mean(scores))
    return float(values[index]), float(scores[index])


def has_iso3095_limit(bands: Bands) -> bool:
    """Whether any of ``bands`` has an EN ISO 3095 vertical limit."""
    return bool(np.any(np.isfinite(DEFAULT_LIMITS.limit(bands.nominal, "vertical"))))
