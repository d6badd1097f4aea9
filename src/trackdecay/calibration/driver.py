"""Fit track parameters to measurements: the problem, the search, the result.

:func:`fit` is :func:`build_problem` (every check of the input, nothing computed) followed by
:func:`solve`:

1. *Global stage* over the bounded fit variables: scipy ``differential_evolution`` (Latin
   hypercube start, the start values as one member, ``popsize`` x n members, ``maxiter``
   generations, ``polish=False``), seeded, so a fit is deterministic for a given ``seed``.
2. *Local stage*: bounded ``least_squares`` (``"trf"``) from the best member.
   Both run at the cheap :attr:`FitSettings.inner` settings.
3. *Final stage*: ``least_squares`` again from there at the full :attr:`FitSettings.final`
   settings (the package defaults of the EN 15461 virtual measurement and of the TDR); the
   result reports how far this moved the parameters and what the cheap optimum's residual is
   at the full settings.
4. Uncertainties from a central-difference Jacobian at the optimum
   (:mod:`trackdecay.calibration.uncertainty`).

The search runs in the fit variables of :mod:`trackdecay.calibration.problem` (``ln p`` for
positive parameters).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Collection, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from trackdecay.calibration import parameters, predict, residuals, uncertainty
from trackdecay.calibration.data import Data, DecayRateData, FrequencyResponseData
from trackdecay.calibration.parameters import ParameterPath
from trackdecay.calibration.predict import Accuracy, DecayModel
from trackdecay.calibration.problem import Problem, build_problem
from trackdecay.calibration.result import (
    FitResult,
    FittedParameter,
    ResidualBlock,
    Stage,
    WeakDirection,
)
from trackdecay.calibration.settings import FitSettings
from trackdecay.model import Track
from trackdecay.progress import ProgressBar

#: A parameter within this fraction of its (log) bound range of a bound is "at the bound".
BOUND_TOLERANCE = 1e-3
#: Residual [dB] given to every point of a measurement the model cannot evaluate.
PENALTY_DB = 1.0e3

ProgressCallback = Callable[[str, int, float], None]


# ------------------------------------------------------------------------------ evaluation


class _Evaluator:
    """Residuals of the problem at fit variables ``z``; caches model solves per track.

    A frequency response with more used lines than ``accuracy.response_lines`` is evaluated
    at that many of them, picked evenly in log frequency, their weights raised by
    ``sqrt(n_used / n_picked)`` so that the response keeps its weight in the cost.
    """

    CACHE = 16

    def __init__(self, problem: Problem, report: Callable[[int, float], None]) -> None:
        self.problem = problem
        self.calls = 0
        self.solves = 0
        self.failures = 0
        self._cache: dict[tuple[int, Accuracy, Track], NDArray[Any]] = {}
        self._report = report
        self._weights: dict[Accuracy, NDArray[np.float64]] = {}

    def tracks(self, z: NDArray[np.float64]) -> dict[str, Track]:
        values: dict[str, dict[ParameterPath, float]] = {k: {} for k in self.problem.tracks}
        for variable, zj in zip(self.problem.variables, z, strict=True):
            for label in variable.measurements:
                values[label][variable.path] = variable.decode(float(zj))
        return {
            label: parameters.with_values(track, values[label])
            for label, track in self.problem.tracks.items()
        }

    def points(self, index: int, accuracy: Accuracy) -> NDArray[np.intp]:
        """Indices of the data points of item ``index`` that enter the residuals."""
        used = np.flatnonzero(self.problem.used[index])
        item = self.problem.data[index]
        limit = accuracy.response_lines
        if not isinstance(item, FrequencyResponseData) or limit is None or used.size <= limit:
            return used
        f = item.frequency[used]
        picks = np.searchsorted(f, np.geomspace(f[0], f[-1], limit)).clip(0, f.size - 1)
        return used[np.unique(picks)]

    def _evaluated(self, index: int, accuracy: Accuracy) -> NDArray[np.intp]:
        """Indices of the data axis the model is computed at (all, or the picked lines)."""
        item = self.problem.data[index]
        if isinstance(item, FrequencyResponseData) and accuracy.response_lines is not None:
            return self.points(index, accuracy)
        size = item.band.size if isinstance(item, DecayRateData) else item.frequency.size
        return np.arange(size)

    def prediction(self, index: int, track: Track, accuracy: Accuracy) -> NDArray[Any]:
        """Model values of item ``index`` (decay rate or receptance) at the indices of
        :meth:`_evaluated` (every point at the final settings)."""
        item = self.problem.data[index]
        if isinstance(item, FrequencyResponseData):  # only the line limit matters
            accuracy = Accuracy(response_lines=accuracy.response_lines)
        key = (index, accuracy, track)
        if key in self._cache:
            return self._cache[key]
        self.solves += 1
        if isinstance(item, DecayRateData):
            value: NDArray[Any] = predict.decay_rate(track, item, self.problem.model, accuracy)
        else:
            value = predict.receptance(track, item, self._evaluated(index, accuracy))
        if len(self._cache) >= self.CACHE * len(self.problem.data):
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = value
        return value

    def item_weight(self, index: int, accuracy: Accuracy) -> NDArray[np.float64]:
        """Fit weight of every residual of item ``index`` at ``accuracy``."""
        item = self.problem.data[index]
        full = self.problem.weights(index)
        used = np.flatnonzero(self.problem.used[index])
        points = self.points(index, accuracy)
        if points.size == used.size:
            return full
        w = full[: used.size][np.searchsorted(used, points)] * np.sqrt(used.size / points.size)
        return np.tile(w, 2) if isinstance(item, FrequencyResponseData) and item.phase else w

    def weight(self, accuracy: Accuracy) -> NDArray[np.float64]:
        """Fit weights of all residuals at ``accuracy``, shape (m,)."""
        if accuracy not in self._weights:
            parts = [self.item_weight(i, accuracy) for i in range(len(self.problem.data))]
            self._weights[accuracy] = np.concatenate(parts)
        return self._weights[accuracy]

    def item_residual(self, index: int, track: Track, accuracy: Accuracy) -> NDArray[np.float64]:
        """Unweighted residuals [dB] of item ``index`` at its :meth:`points`."""
        item = self.problem.data[index]
        points = self.points(index, accuracy)
        try:
            model = self.prediction(index, track, accuracy)
            model = model[np.searchsorted(self._evaluated(index, accuracy), points)]
        except (ValueError, np.linalg.LinAlgError):
            model = None
        if model is not None and np.all(np.isfinite(model)):
            if isinstance(item, DecayRateData):
                r = residuals.decay_rate_residual(model, item.decay_rate[points])
            else:
                r = residuals.response_residual(model, item.receptance[points], item.phase)
            if np.all(np.isfinite(r)):
                return r
        self.failures += 1
        return np.full(self.item_weight(index, accuracy).size, PENALTY_DB)

    def unweighted(self, z: NDArray[np.float64], accuracy: Accuracy) -> NDArray[np.float64]:
        tracks = self.tracks(z)
        parts = [
            self.item_residual(i, tracks[item.measurement], accuracy)
            for i, item in enumerate(self.problem.data)
        ]
        return np.concatenate(parts)

    def weighted(self, z: NDArray[np.float64], accuracy: Accuracy) -> NDArray[np.float64]:
        self.calls += 1
        r = self.weight(accuracy) * self.unweighted(z, accuracy)
        self._report(self.calls, float(0.5 * r @ r))
        return r


class _Progress:
    """The fit's progress: a bar on stderr (:class:`~trackdecay.progress.ProgressBar`, only
    on a terminal), ``callback(stage, evaluations, cost)``, or nothing."""

    def __init__(self, progress: bool | ProgressCallback) -> None:
        self.stage = "start"
        self.callback = progress if callable(progress) else None
        self.bar = ProgressBar(None, progress is True, unit="eval", desc="fit")

    def set_stage(self, stage: str) -> None:
        self.stage = stage
        self.bar.describe(f"fit: {stage}")

    def __call__(self, calls: int, cost: float) -> None:
        self.bar.count(f"cost {cost:.4g}")
        if self.callback is not None:
            self.callback(self.stage, calls, cost)

    def close(self) -> None:
        self.bar.close()


# ------------------------------------------------------------------------------ the search


def _least_squares(
    evaluator: _Evaluator,
    z0: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    accuracy: Accuracy,
    max_evaluations: int,
) -> Any:
    from scipy.optimize import least_squares

    return least_squares(
        lambda z: evaluator.weighted(z, accuracy),
        np.clip(z0, lower, upper),
        bounds=(lower, upper),
        method="trf",
        x_scale=1.0,
        ftol=1e-10,
        xtol=1e-10,
        gtol=1e-10,
        max_nfev=max_evaluations,
    )


def _jacobian(
    evaluator: _Evaluator,
    z: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    accuracy: Accuracy,
    step: float,
) -> NDArray[np.float64]:
    """``dr/dz`` of the unweighted residuals, central differences (one-sided at a bound),
    shape (m, n)."""
    columns = []
    for j in range(z.size):
        h = step * max(1.0, abs(z[j])) if not evaluator.problem.variables[j].log else step
        up, down = z.copy(), z.copy()
        up[j] = min(z[j] + h, upper[j])
        down[j] = max(z[j] - h, lower[j])
        if up[j] == down[j]:
            columns.append(np.zeros(evaluator.weight(accuracy).size))
            continue
        evaluator.calls += 2
        r_up = evaluator.unweighted(up, accuracy)
        r_down = evaluator.unweighted(down, accuracy)
        columns.append((r_up - r_down) / (up[j] - down[j]))
    return np.stack(columns, axis=1)


def _rms(r: NDArray[np.float64]) -> float:
    return float(np.sqrt(np.mean(r**2))) if r.size else float("nan")


def solve(
    problem: Problem,
    settings: FitSettings | None = None,
    seed: int = 0,
    progress: bool | ProgressCallback = False,
) -> FitResult:
    """Run the stages of the module docstring on a problem from :func:`build_problem`."""
    from scipy.optimize import differential_evolution

    settings = settings or FitSettings()
    started = time.perf_counter()
    bar = _Progress(progress)
    evaluator = _Evaluator(problem, bar)
    variables = problem.variables
    n = len(variables)
    lower = np.array([v.encode(v.lower) for v in variables])
    upper = np.array([v.encode(v.upper) for v in variables])
    z_start = np.array([v.encode(v.start) for v in variables])
    stages: list[Stage] = []

    def record(name: str, z: NDArray[np.float64], accuracy: Accuracy, t0: float, c0: int) -> None:
        r = evaluator.unweighted(z, accuracy)
        w = evaluator.weight(accuracy) * r
        stages.append(
            Stage(name, evaluator.calls - c0, time.perf_counter() - t0, float(0.5 * w @ w), _rms(r))
        )

    try:
        start_rms = _rms(evaluator.unweighted(z_start, settings.final))
        z = z_start
        t0, c0 = time.perf_counter(), evaluator.calls
        if settings.global_search == "differential_evolution":
            bar.set_stage("global search")
            found = differential_evolution(
                lambda x: 0.5 * float(np.sum(evaluator.weighted(x, settings.inner) ** 2)),
                bounds=list(zip(lower, upper, strict=True)),
                maxiter=settings.maxiter,
                popsize=settings.popsize,
                tol=0.01,
                rng=np.random.default_rng(seed),
                polish=False,
                init="latinhypercube",
                x0=np.clip(z_start, lower, upper),
            )
            z = np.asarray(found.x, dtype=np.float64)
            record("global (differential evolution)", z, settings.inner, t0, c0)
        bar.set_stage("local search")
        t0, c0 = time.perf_counter(), evaluator.calls
        local = _least_squares(
            evaluator, z, lower, upper, settings.inner, settings.local_evaluations * (n + 1)
        )
        z_inner = np.asarray(local.x, dtype=np.float64)
        record("local (least squares, inner settings)", z_inner, settings.inner, t0, c0)
        final_result = local
        z_final = z_inner
        inner_at_final = evaluator.unweighted(z_inner, settings.final)
        if settings.inner != settings.final:
            bar.set_stage("final settings")
            t0, c0 = time.perf_counter(), evaluator.calls
            final_result = _least_squares(
                evaluator,
                z_inner,
                lower,
                upper,
                settings.final,
                settings.local_evaluations * (n + 1),
            )
            z_final = np.asarray(final_result.x, dtype=np.float64)
            record("final (least squares, final settings)", z_final, settings.final, t0, c0)
        bar.set_stage("uncertainty")
        r = evaluator.unweighted(z_final, settings.final)
        jac = _jacobian(evaluator, z_final, lower, upper, settings.final, settings.jacobian_step)
    finally:
        bar.close()

    return _result(
        problem,
        settings,
        seed,
        evaluator,
        z_final,
        z_inner,
        inner_at_final,
        r,
        jac,
        final_result,
        stages,
        start_rms,
        time.perf_counter() - started,
    )


def _result(
    problem: Problem,
    settings: FitSettings,
    seed: int,
    evaluator: _Evaluator,
    z: NDArray[np.float64],
    z_inner: NDArray[np.float64],
    inner_at_final: NDArray[np.float64],
    r: NDArray[np.float64],
    jac: NDArray[np.float64],
    optimum: Any,
    stages: list[Stage],
    start_rms: float,
    seconds: float,
) -> FitResult:
    variables = problem.variables
    weight = evaluator.weight(settings.final)
    std = np.concatenate([problem.std(i) for i in range(len(problem.data))])
    sizes = [problem.weights(i).size for i in range(len(problem.data))]
    block = np.repeat(np.arange(len(sizes)), sizes)
    variance = uncertainty.block_variance(r, weight, block, std, len(variables))
    cov = uncertainty.covariance(jac, weight, variance)
    scale = np.array([v.scale for v in variables])
    found = uncertainty.directions(jac, variance, scale)
    weak = uncertainty.flagged(found)
    fitted = _fitted_parameters(problem, z, z_inner, cov, weak)
    directions = _weak_directions(problem, found)
    tracks = evaluator.tracks(z)
    blocks = _blocks(problem, evaluator, tracks, settings.final, variance)
    sigma_given = bool(np.isfinite(std).all())
    inner_rms = _rms(inner_at_final)
    final_rms = _rms(r)
    notes = _notes(
        problem, settings, evaluator, fitted, directions, r, std, sigma_given, inner_rms, final_rms
    )
    differences = [b.model_difference_db for b in blocks if b.model_difference_db is not None]
    model_difference = (
        float(np.sqrt(np.mean(np.concatenate(differences) ** 2))) if differences else None
    )
    return FitResult(
        parameters=tuple(fitted),
        covariance=cov,
        correlation=uncertainty.correlation(cov),
        directions=directions,
        blocks=blocks,
        tracks=tracks,
        rms_db=final_rms,
        start_rms_db=start_rms,
        inner_rms_db=inner_rms,
        cost=float(0.5 * np.sum((weight * r) ** 2)),
        evaluations=evaluator.calls,
        model_solves=evaluator.solves,
        seconds=seconds,
        message=str(optimum.message),
        success=bool(optimum.success) and not evaluator.failures,
        model=problem.model,
        seed=int(seed),
        settings=settings,
        stages=tuple(stages),
        model_difference_db=model_difference,
        sigma_given=sigma_given,
        notes=tuple(notes),
    )


def _fitted_parameters(
    problem: Problem,
    z: NDArray[np.float64],
    z_inner: NDArray[np.float64],
    cov: NDArray[np.float64],
    weak: NDArray[np.bool_],
) -> list[FittedParameter]:
    """The fitted parameters at fit variables ``z``: value, standard deviation from the
    covariance ``cov`` of ``z``, bound reached, identifiability and change from ``z_inner``."""
    variables = problem.variables
    lower = np.array([v.encode(v.lower) for v in variables])
    upper = np.array([v.encode(v.upper) for v in variables])
    span = upper - lower
    fitted = []
    for j, v in enumerate(variables):
        value = v.decode(float(z[j]))
        sd_z = float(np.sqrt(cov[j, j])) if np.isfinite(cov[j, j]) else math.inf
        at = ""
        if z[j] - lower[j] <= BOUND_TOLERANCE * span[j]:
            at = "lower"
        elif upper[j] - z[j] <= BOUND_TOLERANCE * span[j]:
            at = "upper"
        fitted.append(
            FittedParameter(
                name=v.name,
                path=v.path.name,
                measurements=v.measurements,
                value=value,
                unit=v.unit,
                std=value * sd_z if v.log else sd_z,
                std_log=sd_z if v.log else None,
                lower=v.lower,
                upper=v.upper,
                start=v.start,
                log=v.log,
                at_bound=at,
                identifiable=not bool(weak[j]),
                change_from_inner=(
                    math.expm1(float(z[j] - z_inner[j])) if v.log else float(z[j] - z_inner[j])
                ),
            )
        )
    return fitted


def _weak_directions(
    problem: Problem, found: tuple[uncertainty.Direction, ...]
) -> tuple[WeakDirection, ...]:
    """The directions of parameter space the data resolve worst, each with the parameters
    that make up at least 0.1 of it, largest first."""
    names = [v.name for v in problem.variables]
    return tuple(
        WeakDirection(
            components=tuple(
                (names[j], float(d.vector[j]))
                for j in np.argsort(-np.abs(d.vector))
                if abs(d.vector[j]) >= 0.1
            ),
            singular_value=d.singular_value,
            condition=d.condition,
            extent=d.extent,
            identifiable=d.identifiable,
        )
        for d in found
    )


def _notes(
    problem: Problem,
    settings: FitSettings,
    evaluator: _Evaluator,
    fitted: list[FittedParameter],
    directions: tuple[WeakDirection, ...],
    r: NDArray[np.float64],
    std: NDArray[np.float64],
    sigma_given: bool,
    inner_rms: float,
    final_rms: float,
) -> list[str]:
    """The result's notes, in order: the problem's own, failed evaluations, parameters at a
    bound, directions not identifiable, the reduced chi-square (given standard deviations)
    and what the final stage changed."""
    variables = problem.variables
    notes = list(problem.notes)
    if evaluator.failures:
        notes.append(
            f"the model could not be evaluated {evaluator.failures} times during the search "
            f"(those points got a {PENALTY_DB:g} dB residual)"
        )
    if any(p.at_bound for p in fitted):
        notes.append(
            "at a bound: "
            + ", ".join(f"{p.name} ({p.at_bound})" for p in fitted if p.at_bound)
            + "; its uncertainty is not meaningful and the bound may be too tight"
        )
    bad = [d for d in directions if not d.identifiable]
    for d in bad:
        notes.append(f"not identifiable: {d.describe()}")
    if sigma_given:
        chi2 = float(np.sum((r / std) ** 2)) / (r.size - len(variables))
        notes.append(f"reduced chi-square with the given standard deviations: {chi2:.3g}")
    if settings.inner != settings.final:
        biggest = max(fitted, key=lambda p: abs(p.change_from_inner))
        limited = settings.inner.response_lines is not None and any(
            isinstance(d, FrequencyResponseData) for d in problem.data
        )
        lines = f", at most {settings.inner.response_lines} FRF lines" if limited else ""
        notes.append(
            f"inner settings ({settings.inner.lines_per_band} lines / "
            f"{settings.inner.points_per_band} points per band{lines}) -> final "
            f"({settings.final.lines_per_band} / {settings.final.points_per_band}, every line): "
            f"the inner optimum has rms {inner_rms:.3f} dB at the final settings, the final fit "
            f"{final_rms:.3f} dB; largest parameter change "
            f"{100 * biggest.change_from_inner:+.2f} % ({biggest.name})"
        )
    return notes


def _blocks(
    problem: Problem,
    evaluator: _Evaluator,
    tracks: Mapping[str, Track],
    accuracy: Accuracy,
    variance: NDArray[np.float64],
) -> tuple[ResidualBlock, ...]:
    out = []
    offset = 0
    other: DecayModel = "paper" if problem.model == "en15461" else "en15461"
    for i, item in enumerate(problem.data):
        track = tracks[item.measurement]
        used = problem.used[i]
        size = problem.weights(i).size
        sigma = float(np.sqrt(np.mean(variance[offset : offset + size])))
        offset += size
        model = evaluator.prediction(i, track, accuracy)
        if isinstance(item, DecayRateData):
            residual = residuals.decay_rate_residual(model, item.decay_rate)
            alternative = predict.decay_rate(track, item, other, accuracy)
            paper, en = (alternative, model) if other == "paper" else (model, alternative)
            difference = residuals.decay_rate_residual(paper, en)[used]
            out.append(
                ResidualBlock(
                    measurement=item.measurement,
                    kind="decay_rate",
                    source=item.source,
                    axis=item.band,
                    measured=item.decay_rate,
                    fitted=np.asarray(model, dtype=np.float64),
                    residual_db=residual,
                    used=used,
                    reasons=problem.reasons[i],
                    sigma_db=sigma,
                    alternative=np.asarray(alternative, dtype=np.float64),
                    alternative_model=other,
                    model_difference_db=difference,
                )
            )
        else:
            level = residuals.response_residual(model, item.receptance)
            phase = (
                residuals.response_residual(model, item.receptance, True)[item.frequency.size :]
                if item.complex
                else None
            )
            out.append(
                ResidualBlock(
                    measurement=item.measurement,
                    kind="frequency_response",
                    source=item.source,
                    axis=item.frequency,
                    measured=item.receptance,
                    fitted=np.asarray(model),
                    residual_db=level,
                    used=used,
                    reasons=problem.reasons[i],
                    sigma_db=sigma,
                    phase_residual_db=phase,
                    phase_fitted=item.phase,
                    quantity=item.quantity,
                )
            )
    return tuple(out)


def fit(
    track: Track | Mapping[str, Track],
    data: Data | Sequence[Data],
    free: Sequence[str] | None = None,
    bounds: Mapping[str, object] | None = None,
    shared: bool | Collection[str] = True,
    seed: int = 0,
    *,
    model: DecayModel = "en15461",
    include_unsuitable: bool = False,
    settings: FitSettings | None = None,
    progress: bool | ProgressCallback = False,
) -> FitResult:
    """Fit free track parameters to measured decay rates and frequency responses.

    Parameters
    ----------
    track : Track or mapping of str to Track
        Fixed values and start values; one track for every measurement, or one per
        measurement label (e.g. the bare track and the track with dampers).
    data : DecayRateData, FrequencyResponseData, or a sequence of them
        The measurements; items with the same ``measurement`` label share a track.
    free : sequence of str, optional
        Parameters to fit, by study-file path (:mod:`trackdecay.calibration.parameters`);
        default :data:`~trackdecay.calibration.problem.DEFAULT_FREE` (pad and ballast
        stiffness and loss factor).
    bounds : mapping of str to (lower, upper), optional
        Per parameter, SI numbers or strings with units (``("50 MN/m", "2 GN/m")``); default
        a factor :data:`~trackdecay.calibration.problem.DEFAULT_SPAN` either side of the start
        value.
    shared : bool or collection of str
        ``True``: one value of every parameter for all measurements; ``False``: one value per
        measurement label; a collection: those parameters shared, the others per measurement.
    seed : int
        Seed of the global stage; a fit is deterministic for a given seed.
    model : {"en15461", "paper"}
        Model side of a decay rate: the EN 15461 virtual measurement (default, like with
        like) or the reference study's TDR; the result holds the other one too.
    include_unsuitable : bool
        Keep bands that the measurement flags unsuitable (EN 15461); default: left out.
    settings : FitSettings, optional
    progress : bool or callable
        tqdm bar on stderr (only on a terminal), or ``callback(stage, evaluations, cost)``.

    Returns
    -------
    FitResult
    """
    problem = build_problem(track, data, free, bounds, shared, model, include_unsuitable)
    return solve(problem, settings, seed, progress)
