"""Design a rail damper: :func:`design_damper` (composes the search; no physics of its own).

For each mass budget (ascending) the design space (:mod:`trackdecay.design.space`) is searched
by :func:`trackdecay.design.optimiser.minimise` on the objective of
:mod:`trackdecay.design.objectives`, with cheap TDR settings (:class:`SearchSettings`); the
design found is then evaluated again with the study's settings (:class:`TdrSettings`), beside
the reference damper and the STARDAMP-style estimate, and its sensitivity to +-10 % on each
quantity is tabulated. Starts: the reference damper scaled to the budget (same natural
frequencies), when it has the design's layout, else a generic start, and the previous
budget's design scaled up.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.bands import Bands, third_octave_bands
from trackdecay.decay_result import track_decay_rate
from trackdecay.design import inputs
from trackdecay.design.objectives import (
    AGGREGATES,
    CONSTRAINT_PENALTY,
    DEFAULT_OBJECTIVE,
    OBJECTIVES,
    Aggregate,
    Case,
    Objective,
    combine,
)
from trackdecay.design.optimiser import minimise
from trackdecay.design.result import (
    Design,
    DesignResult,
    Evaluated,
    SearchSettings,
    Sensitivity,
    TdrSettings,
    with_damper,
)
from trackdecay.design.space import DesignBounds, DesignSpace, scaled
from trackdecay.design.stardamp import stardamp_estimate
from trackdecay.model import Damper, DamperStage, Track
from trackdecay.noise.components import TreatmentWeights
from trackdecay.noise.settings import PassBySettings
from trackdecay.presets import RAIL_DAMPER
from trackdecay.progress import ProgressBar
from trackdecay.response import Position, resolve_position

#: Relative change of each design quantity in the sensitivity table.
SENSITIVITY_STEP = 0.10
#: Bisection steps of the least-mass repair (relative mass resolution 2^-12 of the range).
REPAIR_STEPS = 12

ProgressCallback = Callable[[str, int, float], None]
"""``progress(budget label, evaluations, best score)`` during a search."""


@dataclass
class _Engine:
    """The tracks, positions and bands a design is judged on, and how it is searched."""

    tracks: tuple[Track, ...]
    positions: tuple[Position, ...]
    bands: Bands
    target: NDArray[np.bool_]
    spectrum: NDArray[np.float64] | None
    objective: Objective
    aggregate: Aggregate
    dampers_per_bay: float
    stages: int
    layout: str
    bounds: DesignBounds
    search: SearchSettings
    settings: TdrSettings
    seed: int
    pass_by: TreatmentWeights

    def __post_init__(self) -> None:
        self.bare = tuple(t.without_dampers() for t in self.tracks)
        s = self.settings
        self.final = (s.points_per_band, s.partition_extent_bays, s.method)
        # the search always uses the periodic solver (exact, and its cost does not depend
        # on the partition extent)
        self.cheap = (self.search.points_per_band, s.partition_extent_bays, None)
        self.without_final = self.tdr(self.bare, *self.final)
        self.without_cheap = self.tdr(self.bare, *self.cheap)

    def tdr(
        self, tracks: Sequence[Track], points_per_band: int, extent: float, method: str | None
    ) -> NDArray[np.float64]:
        """Decay rates, shape (n_track, n_position, n_band) [dB/m]."""
        return np.array(
            [
                [
                    track_decay_rate(
                        track,
                        position,
                        self.bands,
                        partition_extent_bays=extent,
                        points_per_band=points_per_band,
                        method=method,  # type: ignore[arg-type]
                    ).values
                    for position in self.positions
                ]
                for track in tracks
            ]
        )

    def placed(self, damper: Damper, position: float | None) -> list[Track]:
        return [with_damper(t, damper, position) for t in self.tracks]

    def judge(
        self,
        damper: Damper,
        tdr_with: NDArray[np.float64],
        tdr_without: NDArray[np.float64],
        budget: float,
        objective: Objective | None = None,
    ) -> tuple[float, float, NDArray[np.float64], NDArray[np.float64]]:
        """Objective over the set: ``(value, score, values per track, violations per track)``."""
        objective = objective or self.objective
        mass = damper.total_mass * self.dampers_per_bay
        values = np.empty(len(self.tracks))
        violations = np.empty(len(self.tracks))
        for i in range(len(self.tracks)):
            cases = [
                Case(
                    self.bands,
                    tdr_without[i, p],
                    tdr_with[i, p],
                    mass,
                    self.spectrum,
                    self.target,
                    self.pass_by,
                )
                for p in range(len(self.positions))
            ]
            values[i] = np.mean([objective.value(c) for c in cases])
            violations[i] = max(objective.violation(c) for c in cases)
        scores = np.array(
            [objective.scored(v, w, budget) for v, w in zip(values, violations, strict=True)]
        )
        value, score = combine(self.aggregate, values, scores)
        return value, score, values, violations

    def without_feasible(self) -> NDArray[np.bool_]:
        """Per track: the objective's own constraints met without dampers, shape (n_track,)."""
        w = self.without_final
        return np.array(
            [
                all(
                    self.objective.violation(
                        Case(
                            self.bands,
                            w[i, p],
                            w[i, p],
                            0.0,
                            self.spectrum,
                            self.target,
                            self.pass_by,
                        )
                    )
                    == 0
                    for p in range(len(self.positions))
                )
                for i in range(len(self.tracks))
            ]
        )

    def value(self, damper: Damper, position: float | None, budget: float) -> float:
        """Objective at the study settings."""
        tdr = self.tdr(self.placed(damper, position), *self.final)
        return self.judge(damper, tdr, self.without_final, budget)[0]

    def evaluate(self, damper: Damper, position: float | None, budget: float) -> Evaluated:
        """``damper`` on every track at the study settings, with the STARDAMP estimate."""
        placed = self.placed(damper, position)
        tdr = self.tdr(placed, *self.final)
        without = self.without_final
        a_weighted = OBJECTIVES["a_weighted"]
        value, _, values, violations = self.judge(damper, tdr, without, budget)
        _, _, a_values, _ = self.judge(damper, tdr, without, budget, a_weighted)
        estimate = np.array(
            [
                [
                    stardamp_estimate(t, without[i, p], self.bands, self.settings.points_per_band)
                    for p in range(len(self.positions))
                ]
                for i, t in enumerate(placed)
            ]
        )
        _, _, estimate_a, _ = self.judge(damper, estimate, without, budget, a_weighted)
        pass_by = np.array(
            [
                np.mean(
                    [self.pass_by.changes(without[i, p], tdr[i, p]) for p in range(tdr.shape[1])],
                    axis=0,
                )
                for i in range(tdr.shape[0])
            ]
        )  # (n_track, 2): total, rail-only
        f_min = self.bounds.min_resonance
        resonance_ok = f_min is None or damper.natural_frequencies()[0] >= f_min * (1 - 1e-9)
        return Evaluated(
            damper=damper,
            position=position,
            mass_per_bay=damper.total_mass * self.dampers_per_bay,
            value=value,
            values=values,
            a_weighted=a_values,
            feasible=bool(np.all(violations == 0) and resonance_ok),
            tdr=tdr,
            stardamp=estimate,
            stardamp_a_weighted=estimate_a,
            pass_by_total=pass_by[:, 0],
            pass_by_rail=pass_by[:, 1],
        )

    def feasible(self, damper: Damper, position: float | None, budget: float) -> bool:
        """Every constraint met at the study settings."""
        tdr = self.tdr(self.placed(damper, position), *self.final)
        violations = self.judge(damper, tdr, self.without_final, budget)[3]
        f_min = self.bounds.min_resonance
        resonance_ok = f_min is None or damper.natural_frequencies()[0] >= f_min * (1 - 1e-9)
        return bool(np.all(violations == 0) and resonance_ok)

    def repaired(self, damper: Damper, position: float | None, budget: float) -> Damper:
        """A least-mass design found on the search's cheap TDR sits on a constraint and may
        miss it by a hair at the study settings: scale it up (same tuning, :func:`scaled`)
        to the least mass that meets it, by bisection up to the budget; unchanged if it
        meets it already or cannot within the budget."""
        if self.feasible(damper, position, budget):
            return damper
        low, high = damper.total_mass, budget / self.dampers_per_bay
        if high <= low or not self.feasible(scaled(damper, high), position, budget):
            return damper
        for _ in range(REPAIR_STEPS):
            middle = 0.5 * (low + high)
            if self.feasible(scaled(damper, middle), position, budget):
                high = middle
            else:
                low = middle
        return scaled(damper, high)

    def design(
        self,
        budget: float,
        reference: Damper | None,
        previous: Evaluated | None,
        report: ProgressCallback | None,
        sensitivity: bool,
    ) -> Design:
        """Search the best damper at ``budget`` [kg per bay] and evaluate it."""
        start_time = time.perf_counter()
        label = f"{budget:g} kg/bay"
        space = DesignSpace(
            budget / self.dampers_per_bay,
            self.stages,
            self.layout,
            self.bounds,
            free_mass=self.objective.minimises_mass,
        )
        searched = self.bounds.position is not None

        def score(x: NDArray[np.float64]) -> float:
            damper = space.damper(x)
            tdr = self.tdr(self.placed(damper, space.position(x)), *self.cheap)
            _, value, _, _ = self.judge(damper, tdr, self.without_cheap, budget)
            return value + CONSTRAINT_PENALTY * space.violation(damper)

        fits = reference is not None and space.fits(reference)
        start = reference if fits and reference is not None else _generic_start(space, self.bands)
        middle = None if self.bounds.position is None else float(np.mean(self.bounds.position))
        starts = [space.vector(start, middle)]
        if previous is not None:
            starts.append(space.vector(previous.damper, previous.position))

        def tick(evaluations: int, best: float) -> None:
            if report is not None:
                report(label, evaluations, best)

        optimum = minimise(
            score,
            space.lower,
            space.upper,
            starts=starts,
            seed=self.seed,
            population=self.search.population,
            generations=self.search.generations,
            tolerance=self.search.tolerance,
            polish_evaluations=self.search.polish_evaluations,
            progress=tick,
        )
        damper = space.damper(optimum.x)
        position = space.position(optimum.x) if searched else None
        if self.objective.minimises_mass:
            damper = self.repaired(damper, position, budget)
        cheap_tdr = self.tdr(self.placed(damper, position), *self.cheap)
        search_value = self.judge(damper, cheap_tdr, self.without_cheap, budget)[0]
        result = self.evaluate(damper, position, budget)
        rows: tuple[Sensitivity, ...] = ()
        if sensitivity:
            rows = _sensitivity(
                damper,
                position,
                result.value,
                lambda d, p: self.value(d, p, budget),
                searched,
            )
        return Design(
            budget=budget,
            evaluated=result,
            search_value=search_value,
            start_score=optimum.start_value,
            search_score=optimum.value,
            evaluations=optimum.evaluations,
            generations=optimum.generations,
            converged=optimum.converged,
            seconds=time.perf_counter() - start_time,
            sensitivity=rows,
        )


def _generic_start(space: DesignSpace, bands: Bands) -> Damper:
    """Equal masses, stages tuned log-evenly across the bands, loss factors mid-range (log)."""
    n = space.stages
    masses = np.full(n, space.damper_mass / n)
    low, high = float(bands.centre[0]), float(bands.centre[-1])
    tuning = np.geomspace(low, high, n + 2)[1:-1]
    lo, hi = space.bounds.loss_factor
    loss = math.sqrt(lo * hi)
    stages = [
        DamperStage(float(m), float(m * (2 * np.pi * f) ** 2), loss)
        for m, f in zip(masses, tuning, strict=True)
    ]
    if space.layout == "chain":
        return Damper(tuple(stages))
    return Damper((stages[0],), "", tuple((s,) for s in stages[1:]))


def _progress(
    progress: bool | ProgressCallback, total: int
) -> tuple[ProgressCallback | None, ProgressBar | None]:
    """The design's ``report(label, evaluations, best)`` and its bar (one step per budget)."""
    if callable(progress):
        return progress, None
    if not progress:
        return None, None
    bar = ProgressBar(total, True, unit="budget", desc="design")

    def report(label: str, evaluations: int, best: float) -> None:
        bar.describe(f"design {label}")
        bar.status(f"{evaluations} evaluations, score {best:.3f}")

    return report, bar


def _sensitivity(
    damper: Damper,
    position: float | None,
    base_value: float,
    evaluate: Callable[[Damper, float | None], float],
    search_position: bool,
) -> tuple[Sensitivity, ...]:
    rows = []
    flat = [(c, j) for c, chain in enumerate(damper.chains) for j in range(len(chain))]

    def changed(index: int, field: str, factor: float) -> Damper:
        chains = [list(chain) for chain in damper.chains]
        c, j = flat[index]
        stage = chains[c][j]
        values = {
            "mass": stage.mass,
            "stiffness": stage.stiffness,
            "loss_factor": stage.loss_factor,
        }
        values[field] *= factor
        chains[c][j] = DamperStage(**values)
        return Damper(tuple(chains[0]), damper.name, tuple(tuple(ch) for ch in chains[1:]))

    for index in range(len(flat)):
        stage = damper.chains[flat[index][0]][flat[index][1]]
        for field in ("mass", "stiffness", "loss_factor"):
            value = getattr(stage, field)
            minus = evaluate(changed(index, field, 1 - SENSITIVITY_STEP), position) - base_value
            plus = evaluate(changed(index, field, 1 + SENSITIVITY_STEP), position) - base_value
            rows.append(Sensitivity(f"stage{index + 1}.{field}", value, minus, plus))
    if search_position and position is not None:
        minus = evaluate(damper, position * (1 - SENSITIVITY_STEP)) - base_value
        plus = evaluate(damper, position * (1 + SENSITIVITY_STEP)) - base_value
        rows.append(Sensitivity("position", position, minus, plus))
    return tuple(rows)


def design_damper(
    tracks: Track | Sequence[Track],
    mass_budget: float | Sequence[float],
    stages: int = 2,
    bounds: DesignBounds | None = None,
    objective: str | Objective = DEFAULT_OBJECTIVE,
    seed: int = 0,
    *,
    layout: str = "chain",
    aggregate: str = "mean",
    force_positions: Sequence[Position] = ("midspan",),
    bands: Bands | None = None,
    target_bands: ArrayLike | None = None,
    rail_vibration_level: ArrayLike | None = None,
    reference: Damper | None = RAIL_DAMPER,
    search: SearchSettings | None = None,
    settings: TdrSettings | None = None,
    sensitivity: bool = True,
    progress: bool | ProgressCallback = False,
    pass_by: PassBySettings | Mapping[str, Any] | None = None,
) -> DesignResult:
    """Optimise a rail damper for one or more tracks at one or more mass budgets.

    Parameters
    ----------
    tracks : Track or sequence of Track
        The track(s) to design for. Their own dampers are replaced; the design sits at their
        damper positions (mid-bay if they have none). Several tracks make a robust design.
    mass_budget : float or sequence of float
        Damper mass per sleeper bay [kg]; several give the mass-vs-objective front.
    stages : int
        Number of masses, 1 to 3.
    bounds : DesignBounds, optional
        Stiffness, loss-factor, stage-mass, position and first-resonance constraints.
    objective : str or Objective
        A key of :data:`trackdecay.design.objectives.OBJECTIVES`: ``"a_weighted"`` (default,
        rail-radiated noise), ``"pass_by"`` (total pass-by rolling noise, CNOSSOS-EU),
        ``"tdr_gain"``, ``"least_mass"``.
    seed : int
        Seed of the search: the same seed gives the same designs.
    layout : {"chain", "parallel"}
        One chain of stages, or single-stage absorbers in parallel on one clamp.
    aggregate : {"mean", "worst"}
        How the tracks are combined.
    force_positions : sequence of "midspan", "above_sleeper" or float
        Force positions; the objective is their mean.
    bands : Bands, optional
        Design bands (default one-third octaves 100-2000 Hz; 50-5000 Hz accepted).
    target_bands : array_like, optional
        Nominal frequencies [Hz] of the bands ``tdr_gain`` averages (default all).
    rail_vibration_level : array_like, shape (n_band,), optional
        Rail vibration level per band without dampers [dB]; default flat.
    reference : Damper or None
        The damper to compare with (default the reference study's).
    search : SearchSettings, optional
    settings : TdrSettings, optional
        TDR settings of the final evaluation (default the reference study's).
    sensitivity : bool
        Tabulate the objective change for +-10 % on each design quantity.
    progress : bool or callable
        A progress bar on stderr, nothing, or ``progress(label, evaluations, best score)``.
    pass_by : PassBySettings or mapping, optional
        Vehicle, track class, roughness and rail share of the pass-by change (the keywords
        of :func:`trackdecay.pass_by_change`; default its defaults: 130 km/h, M/M, 920 mm
        wheels, rail roughness M, disc-braked wheels). The ``pass_by`` objective optimises
        the A-weighted total change; whatever the objective, each design reports it beside
        the rail-only change (``Evaluated.pass_by_total``, ``pass_by_rail``). A
        per-band ``rail_share`` has one value per design band.

    Returns
    -------
    DesignResult
    """
    track_set = inputs.tracks_of(tracks)
    budgets = inputs.mass_budgets(mass_budget)
    objective = inputs.check_choices(layout, stages, objective, aggregate)
    bounds = bounds or DesignBounds()
    search = search or SearchSettings()
    settings = settings or TdrSettings()
    bands = inputs.design_bands(bands or third_octave_bands(100, 2000), objective)
    target = inputs.target_mask(bands, target_bands)
    spectrum = inputs.rail_spectrum(rail_vibration_level, bands)
    if not force_positions:
        raise ValueError("force_positions must hold at least one position")
    weights = inputs.pass_by_weights(pass_by, bands)
    labels = tuple(resolve_position(track_set[0], p)[1] for p in force_positions)
    dampers_per_bay = inputs.dampers_per_bay(track_set)
    if bounds.position is not None:
        inputs.check_searched_position(track_set, bounds.position)
    engine = _Engine(
        tracks=track_set,
        positions=tuple(force_positions),
        bands=bands,
        target=target,
        spectrum=spectrum,
        objective=objective,
        aggregate=AGGREGATES[aggregate],
        dampers_per_bay=dampers_per_bay,
        stages=stages,
        layout=layout,
        bounds=bounds,
        search=search,
        settings=settings,
        seed=seed,
        pass_by=weights,
    )
    reference_result = None
    if reference is not None:
        reference_result = engine.evaluate(reference, None, float(budgets[-1]))
    designs = _design_each_budget(engine, budgets, reference, progress, sensitivity)
    return _result(engine, designs, labels, reference_result, inputs.pass_by_settings(pass_by))


def _result(
    engine: _Engine,
    designs: tuple[Design, ...],
    labels: tuple[str, ...],
    reference: Evaluated | None,
    pass_by: PassBySettings,
) -> DesignResult:
    """The designs with everything they were judged on (``engine``'s tracks, bands and
    settings), the bare tracks' decay rates and the reference damper's evaluation."""
    return DesignResult(
        designs=designs,
        tracks=engine.tracks,
        track_labels=tuple(t.name or f"track {i + 1}" for i, t in enumerate(engine.tracks)),
        force_positions=labels,
        bands=engine.bands,
        objective=engine.objective,
        aggregate=engine.aggregate,
        tdr_without=engine.without_final,
        reference=reference,
        stages=engine.stages,
        layout=engine.layout,
        bounds=engine.bounds,
        seed=engine.seed,
        search=engine.search,
        settings=engine.settings,
        rail_vibration_level=engine.spectrum,
        target_bands=tuple(float(b) for b in engine.bands.nominal[engine.target]),
        without_feasible=engine.without_feasible(),
        pass_by=pass_by,
    )


def _design_each_budget(
    engine: _Engine,
    budgets: NDArray[np.float64],
    reference: Damper | None,
    progress: bool | ProgressCallback,
    sensitivity: bool,
) -> tuple[Design, ...]:
    """One design per budget, in increasing order (each starts from the one before), with a
    progress bar or callback."""
    report, bar = _progress(progress, budgets.size)
    designs: list[Design] = []
    try:
        for budget in budgets:
            previous = designs[-1].evaluated if designs else None
            designs.append(engine.design(float(budget), reference, previous, report, sensitivity))
            if bar is not None:
                bar.count()
    finally:
        if bar is not None:
            bar.close()
    return tuple(designs)
