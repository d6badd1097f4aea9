"""Results of a damper design: :class:`Design` per mass budget and :class:`DesignResult`.

Layer 2: data with units and shapes, a ``.plot()`` that imports plotting lazily, and plain-data
views (:meth:`DesignResult.front`, :meth:`DesignResult.summary`, :meth:`DesignResult.to_toml`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from trackdecay.bands import Bands
from trackdecay.decay_result import PARTITION_EXTENT_BAYS, POINTS_PER_BAND
from trackdecay.design.objectives import Aggregate, Objective
from trackdecay.design.space import DesignBounds
from trackdecay.model import Damper, Track
from trackdecay.noise.settings import PassBySettings

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    from matplotlib.axes import Axes

    from trackdecay.config import Study


@dataclass(frozen=True)
class SearchSettings:
    """How the design space is searched (the inner loop)."""

    population: int = 8
    """Members per search variable of the global stage (differential evolution)."""
    generations: int = 60
    """Largest number of generations of the global stage."""
    tolerance: float = 5e-3
    """The global stage stops when its population's objective values spread by less than
    this (standard deviation) [objective unit]."""
    polish_evaluations: int | None = None
    """Evaluations of the local polish (Nelder-Mead); default ``40 n_var + 40``."""
    points_per_band: int = 8
    """Trapezoid sub-intervals per band of the TDR inside the search (the final designs are
    evaluated again with :class:`TdrSettings`)."""

    def __post_init__(self) -> None:
        for name in ("population", "generations", "points_per_band"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"SearchSettings.{name} must be an integer >= 1, got {value!r}")
        if not (isinstance(self.tolerance, (int, float)) and self.tolerance >= 0):
            raise ValueError(f"SearchSettings.tolerance must be >= 0, got {self.tolerance!r}")
        if self.polish_evaluations is not None and (
            not isinstance(self.polish_evaluations, int) or self.polish_evaluations < 0
        ):
            raise ValueError(
                "SearchSettings.polish_evaluations must be an integer >= 0, got "
                f"{self.polish_evaluations!r}"
            )


@dataclass(frozen=True)
class TdrSettings:
    """TDR settings of the final evaluation (the study's; the reference study by default)."""

    points_per_band: int = POINTS_PER_BAND
    """Trapezoid sub-intervals per band."""
    partition_extent_bays: float = PARTITION_EXTENT_BAYS
    """Partition length to one side of the force [sleeper bays]."""
    method: str | None = None
    """Solver: ``"periodic"``, ``"truncated"`` or ``None`` (the package default)."""


@dataclass(frozen=True)
class Sensitivity:
    """Objective change for a +-10 % change of one design quantity (study settings)."""

    variable: str
    """``"stage1.mass"``, ``"stage2.stiffness"``, ``"position"``, ..."""
    value: float
    """The design's value [SI unit of the quantity: kg, N/m, -, m]."""
    minus: float
    """Objective change for -10 % [objective unit]."""
    plus: float
    """Objective change for +10 % [objective unit]."""


@dataclass(frozen=True)
class Evaluated:
    """A damper evaluated on the design's tracks at the study settings.

    Attributes
    ----------
    damper : Damper
    position : float or None
        Damper position from a support [m] when searched; ``None``: each track's own.
    mass_per_bay : float
        Damper mass per sleeper bay [kg].
    value : float
        Objective over the track set (mean or worst case) [objective unit].
    values : ndarray of float, shape (n_track,)
        Objective per track (mean over the force positions).
    a_weighted : ndarray of float, shape (n_track,)
        A-weighted rail-noise change per track [dB] (whatever the objective).
    feasible : bool
        Whether every constraint of the objective and the space is met.
    tdr : ndarray of float, shape (n_track, n_position, n_band)
        Decay rate with the damper [dB/m].
    stardamp : ndarray of float, shape (n_track, n_position, n_band)
        STARDAMP-style estimate ``TDR_without + DR_dampers`` [dB/m].
    stardamp_a_weighted : ndarray of float, shape (n_track,)
        A-weighted change from the estimate instead of the full model [dB].
    pass_by_total : ndarray of float, shape (n_track,)
        A-weighted change of the TOTAL pass-by rolling noise per track [dB] (CNOSSOS-EU
        track + vehicle, ``DesignResult.pass_by``; mean over the force positions),
        whatever the objective: ``a_weighted_total_change_db`` of ``trackdecay noise``.
    pass_by_rail : ndarray of float, shape (n_track,)
        A-weighted change of the rail-radiated sound alone, weighted by the CNOSSOS-EU track
        term over 50 Hz - 10 kHz [dB]: ``a_weighted_rail_change_db`` of ``trackdecay noise``
        (``a_weighted`` weights the design bands by the rail vibration and ``1 / TDR``).
    """

    damper: Damper
    position: float | None
    mass_per_bay: float
    value: float
    values: NDArray[np.float64]
    a_weighted: NDArray[np.float64]
    feasible: bool
    tdr: NDArray[np.float64]
    stardamp: NDArray[np.float64]
    stardamp_a_weighted: NDArray[np.float64]
    pass_by_total: NDArray[np.float64]
    pass_by_rail: NDArray[np.float64]


@dataclass(frozen=True)
class Design:
    """The best damper found at one mass budget.

    Attributes
    ----------
    budget : float
        Mass budget per sleeper bay [kg].
    evaluated : Evaluated
        The design at the study settings.
    search_value : float
        Its objective with the search's TDR settings.
    start_score, search_score : float
        Score (what the search minimises) of the best start and of the design, search
        settings; ``search_score <= start_score`` always.
    evaluations, generations : int
        Objective evaluations (both stages) and generations of the global stage.
    converged : bool
        Whether the global stage met its tolerance.
    seconds : float
        Wall time of the search and evaluation [s].
    sensitivity : tuple of Sensitivity
    """

    budget: float
    evaluated: Evaluated
    search_value: float
    start_score: float
    search_score: float
    evaluations: int
    generations: int
    converged: bool
    seconds: float
    sensitivity: tuple[Sensitivity, ...]

    @property
    def damper(self) -> Damper:
        return self.evaluated.damper

    @property
    def value(self) -> float:
        """Objective at the study settings [objective unit]."""
        return self.evaluated.value


@dataclass(frozen=True)
class DesignResult:
    """Damper designs over a list of mass budgets, from :func:`trackdecay.design_damper`.

    Attributes
    ----------
    designs : tuple of Design
        One per budget, ascending.
    tracks : tuple of Track
        The tracks designed for (their own dampers, if any, are replaced).
    track_labels : tuple of str
    force_positions : tuple of str
        Labels of the force positions, shape (n_position,).
    bands : Bands
        Design bands, shape (n_band,).
    objective : Objective
    aggregate : Aggregate
    tdr_without : ndarray of float, shape (n_track, n_position, n_band)
        Decay rate without dampers [dB/m].
    reference : Evaluated or None
        The reference damper on the same tracks.
    stages : int
    layout : str
    bounds : DesignBounds
    seed : int
    search : SearchSettings
    settings : TdrSettings
    rail_vibration_level : ndarray of float, shape (n_band,), or None
    target_bands : tuple of float
        Nominal frequencies of the target bands (objectives restricted to them) [Hz].
    without_feasible : ndarray of bool, shape (n_track,)
        Whether each track already meets the objective's own constraints without dampers
        (``least_mass``: the EN ISO 3095 limits; then no damper is needed).
    pass_by : PassBySettings
        Vehicle, track class and roughness of the pass-by numbers (and of the ``pass_by``
        objective).
    """

    designs: tuple[Design, ...]
    tracks: tuple[Track, ...]
    track_labels: tuple[str, ...]
    force_positions: tuple[str, ...]
    bands: Bands
    objective: Objective
    aggregate: Aggregate
    tdr_without: NDArray[np.float64]
    reference: Evaluated | None
    stages: int
    layout: str
    bounds: DesignBounds
    seed: int
    search: SearchSettings
    settings: TdrSettings
    rail_vibration_level: NDArray[np.float64] | None = None
    target_bands: tuple[float, ...] = ()
    without_feasible: NDArray[np.bool_] | None = None
    pass_by: PassBySettings = dataclasses.field(default_factory=PassBySettings)

    def __post_init__(self) -> None:
        want = (len(self.tracks), len(self.force_positions), len(self.bands))
        if self.tdr_without.shape != want:
            raise ValueError(f"DesignResult.tdr_without must have shape {want}")

    def design(self, budget: float | None = None) -> Design:
        """The design at the budget nearest to ``budget`` [kg per bay] (default: the largest)."""
        if budget is None:
            return self.designs[-1]
        return min(self.designs, key=lambda d: abs(d.budget - float(budget)))

    def design_track(self, budget: float | None = None, track: int = 0) -> Track:
        """Track ``track`` of the set fitted with the design at ``budget``."""
        design = self.design(budget)
        return with_damper(self.tracks[track], design.damper, design.evaluated.position)

    def front(self) -> pd.DataFrame:
        """The mass-vs-objective front: one row per budget.

        Columns ``objective_name, objective_unit, budget_kg_per_bay, mass_kg_per_bay,
        objective, a_weighted_change_db, a_weighted_total_change_db,
        a_weighted_rail_change_db, reference_objective, reference_a_weighted_change_db,
        reference_a_weighted_total_change_db, reference_a_weighted_rail_change_db, feasible,
        search_objective, evaluations, seconds`` (``objective`` is the
        ``objective`` named in the first column, in its unit; the A-weighted changes are
        the mean over the tracks: ``a_weighted_change_db`` the rail-noise change of the
        ``a_weighted`` objective, ``a_weighted_total_change_db`` the total pass-by change and
        ``a_weighted_rail_change_db`` the rail-only change as ``trackdecay noise`` reports
        them).
        """
        import pandas as pd

        ref = self.reference

        def mean(item: Evaluated | None, name: str) -> float:
            return float(np.mean(getattr(item, name))) if item is not None else np.nan

        rows = [
            {
                "objective_name": self.objective.name,
                "objective_unit": self.objective.unit,
                "budget_kg_per_bay": d.budget,
                "mass_kg_per_bay": d.evaluated.mass_per_bay,
                "objective": d.value,
                "a_weighted_change_db": mean(d.evaluated, "a_weighted"),
                "a_weighted_total_change_db": mean(d.evaluated, "pass_by_total"),
                "a_weighted_rail_change_db": mean(d.evaluated, "pass_by_rail"),
                "reference_objective": ref.value if ref else np.nan,
                "reference_a_weighted_change_db": mean(ref, "a_weighted"),
                "reference_a_weighted_total_change_db": mean(ref, "pass_by_total"),
                "reference_a_weighted_rail_change_db": mean(ref, "pass_by_rail"),
                "feasible": d.evaluated.feasible,
                "search_objective": d.search_value,
                "evaluations": d.evaluations,
                "seconds": d.seconds,
            }
            for d in self.designs
        ]
        return pd.DataFrame(rows)

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """The front: objective against damper mass per bay, the reference damper marked."""
        from trackdecay.design import plotting

        return plotting.plot_front(self, ax=ax, **kwargs)

    def plot_tdr(
        self, ax: Axes | None = None, budget: float | None = None, track: int = 0, position: int = 0
    ) -> Axes:
        """TDR without dampers, with the reference damper and with the design (and the
        STARDAMP-style estimate) for one track and force position."""
        from trackdecay.design import plotting

        return plotting.plot_tdr(self, ax=ax, budget=budget, track=track, position=position)

    def to_toml(
        self, budget: float | None = None, track: int = 0, study: Study | None = None
    ) -> str:
        """A study file (TOML text) that ``trackdecay run`` accepts: the track with the design.

        With ``study`` (the parsed file the tracks came from) its whole grid and ``[study]``
        table are kept and only the damper is replaced; otherwise track ``track`` with the
        default ``[study]``.
        """
        from trackdecay.design import files

        return files.study_text(self, self.design(budget), study=study, track=track)

    def summary(self) -> dict[str, Any]:
        """Plain data (JSON-ready) of the whole result."""
        from trackdecay.design import files

        return files.summary(self)


def with_damper(track: Track, damper: Damper, position: float | None = None) -> Track:
    """``track`` with ``damper`` at its own damper positions (mid-bay if it has none), or at
    ``position`` from a support (one damper per period)."""
    if position is not None:
        positions: tuple[float, ...] | None = (float(position),)
    elif track.has_dampers:
        positions = track.damper_positions
    else:
        positions = None
    return dataclasses.replace(track, damper=damper, damper_positions=positions)
