"""The study engine: every requested output over a scenario grid, as one Dataset (layer 3).

:func:`compute_study` is a loop over the output registry of :mod:`trackdecay.study.outputs`
(pvlib's ``ModelChain.run_model`` in spirit: each stage one function chosen once), followed
by the attributes that record how the numbers were made (:func:`study_attrs`).
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from trackdecay._version import __version__
from trackdecay.decay_result import CONVERGENCE_NOTE
from trackdecay.model import Track
from trackdecay.progress import Progress, ProgressBar
from trackdecay.study.arrays import StudyArrays
from trackdecay.study.grid import ScenarioGrid
from trackdecay.study.outputs import SNAPSHOT_RAIL_LOSS, StudyRun, selected
from trackdecay.study.settings import StudySettings
from trackdecay.study.statistics import add_statistics

if TYPE_CHECKING:
    import xarray as xr

    from trackdecay.scaleout import Executor

__all__ = ["compute_arrays", "compute_study", "study_attrs", "study_choices", "track_record"]


def compute_study(
    grid: ScenarioGrid,
    settings: StudySettings | None = None,
    progress: Progress = True,
    title: str = "Track decay study",
    executor: Executor | None = None,
) -> xr.Dataset:
    """Run every scenario of ``grid``; see :mod:`trackdecay.study` for the Dataset layout.

    Parameters
    ----------
    grid : ScenarioGrid
    settings : StudySettings, optional
        Default: the reference study's.
    progress : bool or callable
        tqdm bar on stderr, nothing, or ``callback(n_done, n_total, label)``.
    title : str
        Stored as the ``title`` attribute (the report's heading).
    executor : Executor, optional
        Where the outputs' per-scenario computations run (:mod:`trackdecay.scaleout`, or
        :class:`trackdecay.report.FigureWorkers`); the Dataset is the same, bit for bit, as
        the one computed in this process (the default).

    Returns
    -------
    xarray.Dataset
        The grid dims, ``position``, ``frequency``, ``band`` and the variables of the
        requested outputs.
    """
    settings = settings or StudySettings()
    ds = compute_arrays(grid, settings, progress, title, executor).to_dataset()
    if settings.random is not None and settings.random.samples is None:
        ds = add_statistics(ds)  # a task of some realisations leaves them to its caller
    return ds


def compute_arrays(
    grid: ScenarioGrid,
    settings: StudySettings | None = None,
    progress: Progress = True,
    title: str = "Track decay study",
    executor: Executor | None = None,
) -> StudyArrays:
    """The variables of :func:`compute_study`'s Dataset as numpy arrays, without xarray (a
    Monte Carlo study's statistics are left to the Dataset).

    Parameters
    ----------
    grid, settings, progress, title, executor
        As for :func:`compute_study`.

    Returns
    -------
    StudyArrays
    """
    settings = settings or StudySettings()
    outputs = selected(settings.outputs)
    run = StudyRun.start(grid, settings)
    run.executor = executor
    total = sum(output.tasks(run) for output in outputs)
    with ProgressBar(total, progress, unit="task") as run.bar:
        for output in outputs:
            output.compute(run)
    return StudyArrays.from_items(run.data, run.coords, study_attrs(run, title))


def study_attrs(run: StudyRun, title: str) -> dict[str, Any]:
    """The Dataset's attributes: what was computed, how, and on which tracks."""
    settings, grid, keys = run.settings, run.grid, run.keys
    attrs: dict[str, Any] = {
        "title": title,
        "solver": _describe_solvers(run.solvers),
        "settings": settings.to_json(),
        "partition": (
            f"x_i = x_F + i L/{round(1 / settings.partition_step_bays)}, one side of the force, "
            f"{settings.partition_extent_bays:g} sleeper bays"
        ),
        "points_per_band": int(settings.points_per_band),
        "band_definition": (
            f"IEC 61260-1 base-{settings.band_base} one-third octaves, exact mid-band "
            "frequencies and edges f_m 10^(-+1/20), "
            f"{settings.band_min:g}-{settings.band_max:g} Hz nominal"
            if settings.band_base == 10
            else "IEC 61260-1 base-2 one-third octaves "
            f"{settings.band_min:g}-{settings.band_max:g} Hz"
        ),
        "grid_dims": json.dumps(list(grid.dims)),
        "trackdecay_version": __version__,
        "tracks": json.dumps(
            {grid.tracks[k].name or str(k): track_record(grid.tracks[k]) for k in keys}
        ),
        "scenarios": json.dumps(
            [
                {
                    "coords": dict(zip(grid.dims, k, strict=True)),
                    "track": track_record(grid.tracks[k]),
                }
                for k in keys
            ]
        ),
        "choices": json.dumps(study_choices(settings, run.tracks)),
    }
    damper = next((t.damper for t in run.tracks if t.damper is not None), None)
    if damper is not None:
        attrs["damper_natural_frequencies_hz"] = json.dumps(damper.natural_frequencies().tolist())
        attrs["damper_antiresonance_hz"] = json.dumps(damper.antiresonance_frequencies().tolist())
    return attrs


def track_record(track: Track) -> dict[str, Any]:
    """The track's fields as plain JSON data (a complex receptance as ``[real, imag]``)."""
    return _plain(dataclasses.asdict(track))


def _plain(value: Any) -> Any:
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _describe_solvers(solvers: set[str]) -> str:
    """One line for the solver(s) used: the truncated runs' N summarised as a range."""
    if len(solvers) <= 1:
        return next(iter(solvers), "")
    supports = [int(n) for d in solvers for n in re.findall(r"N = (\d+) supports", d)]
    others = sorted(d for d in solvers if not d.startswith("truncated"))
    parts = others
    if supports:
        parts = [
            *others,
            f"truncated Green's-function model, N = {min(supports)}-{max(supports)} supports "
            "depending on scenario and output",
        ]
    return "; ".join(parts)


def study_choices(settings: StudySettings, tracks: Sequence[Track] = ()) -> list[dict[str, str]]:
    """Every numerical choice the reference paper leaves open, and how it is made here, for
    the outputs ``settings`` asks for.

    Parameters
    ----------
    settings : StudySettings
    tracks : sequence of Track
        The study's tracks (their rail loss factors are stated in the light-damping choice).

    Returns
    -------
    list of dict
        ``{"question", "choice", "reason"}`` each (the report's table of choices).
    """
    choices = _all_choices(settings, tracks)
    asked = {o.name for o in selected(settings.outputs)}
    if settings.random is not None and settings.random.tdr:
        asked.add("tdr")  # the realisations' TDR: the same partition, bands and weights
    return [c for output, c in choices if output is None or output in asked]


def _rail_loss_text(tracks: Sequence[Track]) -> str:
    values = sorted({float(t.rail.loss_factor) for t in tracks})
    if not values:
        return "the rail's loss factor kept"
    return f"rail loss factor {' / '.join(f'{v:g}' for v in values)} kept"


def _all_choices(
    settings: StudySettings, tracks: Sequence[Track]
) -> list[tuple[str | None, dict[str, str]]]:
    """``(output it belongs to or None, choice)`` for every choice."""
    solver = (
        "exact infinite periodic (Floquet) solution: no truncation, no reflections"
        if settings.method in (None, "periodic")
        else "truncated Green's-function model (the paper's method), N chosen per frequency "
        "from a 1 % estimated truncation error, N = 2 (extent + 40 bays) + 1 for TDR fields"
    )
    rows: list[tuple[str | None, dict[str, str]]] = [
        (
            None,
            {
                "question": "Solver and number of supports",
                "choice": solver,
                "reason": "the paper's truncated model reflects waves at the ends of the "
                "supported zone; the exact periodic solution removes that error (periodic.md)",
            },
        ),
        (
            "tdr",
            {
                "question": "TDR partition: which side, how far",
                "choice": "one side of the force, x_i = x_F + i L/32, "
                f"{settings.partition_extent_bays:g} bays",
                "reason": "the paper's sum runs over one side; both force positions are "
                "symmetry points; one side gives 8.686 beta for a single wave. Extent: "
                + CONVERGENCE_NOTE,
            },
        ),
        (
            "tdr",
            {
                "question": "Frequency points per band (N_f)",
                "choice": f"N_f = {settings.points_per_band} trapezoid sub-intervals per band, "
                "nodes at the band edges",
                "reason": CONVERGENCE_NOTE,
            },
        ),
        (
            "tdr",
            {
                "question": "Band edges",
                "choice": "IEC 61260-1 base-10 exact mid-band frequencies, edges f_m 10^(-+1/20)"
                if settings.band_base == 10
                else "IEC 61260-1 base-2 one-third octaves",
                "reason": "standards.md; labels are the nominal frequencies "
                f"{settings.band_min:g}-{settings.band_max:g} Hz",
            },
        ),
        (
            "tdr",
            {
                "question": "TDR sum weights",
                "choice": f"'{settings.tdr_weights}' (dx for every point as the paper writes it)"
                if settings.tdr_weights == "paper"
                else "'trapezoid' (dx/2 at the force point)",
                "reason": "the paper's left Riemann sum is low by about beta dx (0.5 % at 5 dB/m)",
            },
        ),
        (
            "main_frequencies",
            {
                "question": "Main frequencies: which curve and which damping",
                "choice": "light damping of the bare track (dampers removed; pad, ballast and "
                f"sleeper loss factors 0, {_rail_loss_text(tracks)}); low and high "
                "resonance = two highest mid-span peaks, anti-resonance = deepest dip between "
                "them per position, pinned-pinned = most prominent mid-span peak above the "
                "high resonance; the extrema of each scenario's damped curve (with its "
                "dampers) reported separately",
                "reason": "model.md §9; checked against the simply supported span and the "
                "Floquet band edges",
            },
        ),
        (
            "regimes",
            {
                "question": "Wave regimes",
                "choice": "pass/stop bands of the undamped track from the Floquet propagation "
                "constant",
                "reason": "model.md §10: computed, not typed in",
            },
        ),
        (
            "waves",
            {
                "question": "Undamped supported-rail snapshots",
                "choice": "all loss factors exactly 0 (periodic solver); with the truncated "
                f"solver the rail keeps {SNAPSHOT_RAIL_LOSS:g}",
                "reason": "the spec asks for no damping; the Floquet solution picks the outgoing "
                "wave of a pass band by its power flow, while a finite supported zone needs a "
                "trace of damping against end reflections",
            },
        ),
        (
            "waves",
            {
                "question": "Period in the snapshots",
                "choice": "T = 2 pi / omega, t = j T/12, j = 0..6",
                "reason": "the paper prints T = omega / 2 pi, a slip",
            },
        ),
    ]
    return rows
