"""The outputs of a study: one small function per output, in one registry (layer 3).

Each name of :data:`~trackdecay.study.settings.OUTPUTS` has an :class:`Output` in
:data:`REGISTRY`: the function that computes it into a :class:`StudyRun` (the grid, the
settings, the frequency and band axes, and the Dataset being built), the number of progress
steps it takes, the outputs it needs first, and, for an output that belongs to one scenario
of the grid rather than to each (bending waves, damper), which scenario that is.
:func:`trackdecay.study.compute_study` runs the requested ones in registry order.

Adding an output is one function and one entry::

    def _noise(run: StudyRun) -> None:
        values = ...  # shape (n_scenario, n_band)
        run.add_per_scenario("rail_noise", ("band",), values, {"units": "dB"})

    Output("noise", _noise, tasks=lambda run: len(run.keys))   # in REGISTRY

and its name in :data:`~trackdecay.study.settings.OUTPUTS` (the list the study files and
the settings check names against).

No physics here: the functions compose the layer-1/2 functions (response, decay, features,
waves, propagation) and label their arrays.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from trackdecay import decay, features, waves
from trackdecay.bands import Bands, third_octave_bands
from trackdecay.model import Track
from trackdecay.progress import ProgressBar
from trackdecay.propagation import floquet_constants, propagation
from trackdecay.response import (
    NAMED_POSITIONS,
    Method,
    receptance,
)
from trackdecay.study.computations import (
    LIGHT_DAMPING_SUPPORTS,
    SNAPSHOT_RAIL_LOSS,
    decay_rates,
    light_receptance,
    snapshot_field,
    zero_loss_rail,
)
from trackdecay.study.grid import Label, ScenarioGrid
from trackdecay.study.settings import OUTPUTS, StudySettings, as_position
from trackdecay.timoshenko import wavenumbers

if TYPE_CHECKING:
    from trackdecay.scaleout import Executor

T = TypeVar("T")
R = TypeVar("R")

__all__ = [
    "LIGHT_DAMPING_SUPPORTS",
    "REGISTRY",
    "SNAPSHOT_RAIL_LOSS",
    "SUPPORT_PARTS",
    "Output",
    "StudyRun",
    "decay_rates",
    "selected",
    "snapshot_field",
]

# --------------------------------------------------------------------------------------------
# What an output function gets


@dataclass
class StudyRun:
    """One run of the engine: what every output function reads, and the Dataset it fills.

    Attributes
    ----------
    grid : ScenarioGrid
    settings : StudySettings
    keys : list of tuple
        The grid's coordinate tuples, in C order of its dims (scenario ``i`` is ``keys[i]``).
    frequency : ndarray of float, shape (n_freq,)
        The receptance sweep [Hz].
    bands : Bands
        The TDR bands.
    bare : dict of tuple to Track
        Each scenario's track without dampers and without its name, so that a damped
        scenario and its undamped twin share the main frequencies and wave regimes.
    bar : ProgressBar
        Where the outputs count their steps (set by the engine).
    data, coords : dict
        Variables and coordinates of the Dataset, as ``xarray.Dataset`` takes them.
    solvers : set of str
        :meth:`~trackdecay.response.SolverInfo.describe` of every response computed.
    receptance : ndarray of complex, shape (n_scenario, n_position, n_freq), or None
        The study-damping receptance, once the ``receptance`` output has run [m/N].
    executor : Executor, optional
        Where :meth:`each` runs the outputs' per-scenario (and per-track) computations
        (:mod:`trackdecay.scaleout`; ``None``: in this process, in order).
    """

    grid: ScenarioGrid
    settings: StudySettings
    keys: list[tuple[Label, ...]]
    frequency: NDArray[np.float64]
    bands: Bands
    bare: dict[tuple[Label, ...], Track]
    bar: ProgressBar = field(default_factory=lambda: ProgressBar(0, False))
    data: dict[str, Any] = field(default_factory=dict)
    coords: dict[str, Any] = field(default_factory=dict)
    solvers: set[str] = field(default_factory=set)
    receptance: NDArray[np.complex128] | None = None
    executor: Executor | None = None

    @classmethod
    def start(cls, grid: ScenarioGrid, settings: StudySettings) -> StudyRun:
        """The run of ``settings`` over ``grid``, with the coordinates every Dataset has."""
        keys = grid.keys()
        frequency = settings.frequency_grid()
        bands = third_octave_bands(
            settings.band_min, settings.band_max, cast(Any, settings.band_base)
        )
        bare = {k: dataclasses.replace(grid.tracks[k].without_dampers(), name="") for k in keys}
        run = cls(grid, settings, keys, frequency, bands, bare)
        coords = run.coords
        coords.update({d: list(grid.coords[d]) for d in grid.dims})
        coords["position"] = list(settings.positions)
        coords["frequency"] = ("frequency", frequency, {"units": "Hz"})
        coords["band"] = (
            "band",
            bands.nominal,
            {"units": "Hz", "long_name": "nominal mid-band frequency"},
        )
        coords["band_lower"] = ("band", bands.lower, {"units": "Hz"})
        coords["band_upper"] = ("band", bands.upper, {"units": "Hz"})
        coords["band_centre"] = ("band", bands.centre, {"units": "Hz"})
        # physical values behind the labels, when a label fixes them (pad, ballast)
        for dim, getter in (
            ("pad", lambda t: t.support.pad.stiffness),
            ("ballast", lambda t: t.support.ballast.stiffness),
        ):
            if dim in grid.dims:
                axis = grid.dims.index(dim)
                values = {k[axis]: getter(grid.tracks[k]) for k in keys}
                coords[f"{dim}_stiffness"] = (
                    dim,
                    [values[v] for v in grid.coords[dim]],
                    {"units": "N/m"},
                )
        return run

    @property
    def tracks(self) -> list[Track]:
        """Each scenario's track, in the order of ``keys``."""
        return [self.grid.tracks[k] for k in self.keys]

    @property
    def positions(self) -> tuple[str, ...]:
        return self.settings.positions

    @property
    def bare_tracks(self) -> list[Track]:
        """The distinct bare tracks of the grid, in scenario order."""
        return list(dict.fromkeys(self.bare.values()))

    def each(
        self, function: Callable[[T], R], items: Sequence[T], labels: Sequence[str] | None = None
    ) -> list[R]:
        """``function(item)`` for every item, on the run's ``executor``, in the order of ``items``.

        ``function`` is a module-level function and the items plain picklable values, so
        that a result computed on another process is the same, bit for bit. With ``labels``
        every item that finishes is one progress step of that label.
        """
        found: Iterator[tuple[int, R]]
        if self.executor is None:
            found = enumerate(map(function, items))
        else:
            found = self.executor.map_as_completed(function, items)
        results: dict[int, R] = {}
        for index, value in found:
            results[index] = value
            if labels is not None:
                self.bar.step(labels[index])
        return [results[i] for i in range(len(items))]

    def add(self, name: str, dims: Sequence[str], values: Any, attrs: dict[str, Any]) -> None:
        """A data variable over ``dims`` (none of them a grid dim)."""
        self.data[name] = (tuple(dims), values, attrs)

    def add_per_scenario(
        self, name: str, dims: Sequence[str], values: Any, attrs: dict[str, Any]
    ) -> None:
        """A data variable with one row per scenario: ``values`` shape ``(n_scenario, *dims)``.

        Stored over the grid dims followed by ``dims``.
        """
        array = np.asarray(values)
        shaped = array.reshape(*self.grid.shape, *array.shape[1:])
        self.data[name] = ((*self.grid.dims, *dims), shaped, attrs)


@dataclass(frozen=True)
class Output:
    """One output of a study: its name, how to compute it, and what it costs."""

    name: str
    """One of :data:`~trackdecay.study.settings.OUTPUTS`."""
    compute: Callable[[StudyRun], None]
    """Adds the output's variables (and coordinates) to the run."""
    tasks: Callable[[StudyRun], int] = lambda run: 0
    """Progress steps the output takes (each step calls ``run.bar.step``)."""
    requires: tuple[str, ...] = ()
    """Outputs computed first because this one reads them."""
    scenario: Callable[[Sequence[Track]], int | None] | None = None
    """For an output of one scenario, not of each: which one (``None`` from it: none fits,
    the output is skipped). ``trackdecay run`` computes and caches it once."""

    @property
    def shared(self) -> bool:
        """Whether the output belongs to one scenario of the grid rather than to each."""
        return self.scenario is not None


# --------------------------------------------------------------------------------------------
# The outputs


def _per_scenario_and_position(run: StudyRun) -> int:
    return len(run.keys) * len(run.positions)


def _receptance_of(
    item: tuple[Track, NDArray[np.float64], str, Method],
) -> tuple[NDArray[np.complex128], str]:
    """Point receptance of ``(track, frequency, position, method)`` and its solver."""
    track, frequency, position, method = item
    r = receptance(track, frequency, as_position(position), method=method)
    return r.values, r.solver.describe()


def _receptance(run: StudyRun) -> None:
    rec = np.full((len(run.keys), len(run.positions), run.frequency.size), np.nan + 0j)
    pairs = [(i, j) for i in range(len(run.keys)) for j in range(len(run.positions))]
    found = run.each(
        _receptance_of,
        [
            (run.grid.tracks[run.keys[i]], run.frequency, run.positions[j], run.settings.method)
            for i, j in pairs
        ],
        [f"receptance {run.keys[i]} {run.positions[j]}" for i, j in pairs],
    )
    for (i, j), (values, solver) in zip(pairs, found, strict=True):
        rec[i, j] = values
        run.solvers.add(solver)
    run.receptance = rec
    run.add_per_scenario(
        "receptance",
        ("position", "frequency"),
        rec,
        {"units": "m/N", "long_name": "point receptance"},
    )


def _decay_rates_of(
    item: tuple[Track, str, StudySettings, NDArray[np.float64], NDArray[np.float64]],
) -> tuple[NDArray[np.float64], str]:
    return decay_rates(*item)


def _tdr(run: StudyRun) -> None:
    tdr = np.empty((len(run.keys), len(run.positions), len(run.bands)))
    pairs = [(i, j) for i in range(len(run.keys)) for j in range(len(run.positions))]
    found = run.each(
        _decay_rates_of,
        [
            (
                run.grid.tracks[run.keys[i]],
                run.positions[j],
                run.settings,
                run.bands.lower,
                run.bands.upper,
            )
            for i, j in pairs
        ],
        [f"TDR {run.keys[i]} {run.positions[j]}" for i, j in pairs],
    )
    for (i, j), (values, solver) in zip(pairs, found, strict=True):
        tdr[i, j] = values
        run.solvers.add(solver)
    run.add_per_scenario(
        "tdr", ("position", "band"), tdr, {"units": "dB/m", "long_name": "track decay rate"}
    )


def _light_main_frequencies(
    item: tuple[Track, NDArray[np.float64], Method],
) -> features.MainFrequencies:
    """Main frequencies of ``(track, frequency, method)`` from its light-damping curves."""
    track, frequency, method = item
    midspan, above_sleeper = (
        light_receptance(track, frequency, pos, method) for pos in NAMED_POSITIONS
    )
    span = features.simply_supported_frequency(track.rail.properties, track.sleeper_bay)
    return features.main_frequencies(frequency, midspan, above_sleeper, span_frequency=span)


def _main_frequencies(run: StudyRun) -> None:
    frequency, method = run.frequency, run.settings.method
    bare = run.bare_tracks
    found = run.each(
        _light_main_frequencies,
        [(track, frequency, method) for track in bare],
        ["main frequencies"] * len(bare),
    )
    light_of = dict(zip(bare, found, strict=True))
    main = np.array([light_of[run.bare[k]].as_array() for k in run.keys])
    run.add_per_scenario(
        "main_frequency",
        ("feature",),
        main,
        {
            "units": "Hz",
            "long_name": "main frequencies, light damping, bare track",
            "comment": "the bare track's values (dampers removed), the same along dampers; "
            "the extrema with the dampers are damped_main_frequency",
        },
    )
    run.coords["feature"] = list(features.FEATURES)
    # extrema of each scenario's own damped curve (with its dampers, if any), next to its
    # bare track's light-damping values: the dampers move them, or level them (NaN)
    assert run.receptance is not None  # "receptance" is required
    damped = np.full((len(run.keys), len(run.positions), len(features.DAMPED_FEATURES)), np.nan)
    for i, key in enumerate(run.keys):
        for j, pos in enumerate(run.positions):
            if pos not in NAMED_POSITIONS:
                continue  # the extrema are defined at mid-span and above a sleeper
            light = light_of[run.bare[key]]
            damped[i, j] = features.damped_extrema(frequency, run.receptance[i, j], light, pos)
    run.add_per_scenario(
        "damped_main_frequency",
        ("position", "damped_feature"),
        damped,
        {
            "units": "Hz",
            "long_name": "extrema of the damped receptance of the scenario's track",
            "comment": "with its dampers where it has them; NaN where the damping (or a "
            "damper) removed the extremum",
        },
    )
    run.coords["damped_feature"] = list(features.DAMPED_FEATURES)


def _pass_band(item: tuple[Track, NDArray[np.float64]]) -> NDArray[np.bool_]:
    """Whether each frequency of ``(track, frequency)`` is in a pass band, shape (n_freq,)."""
    track, frequency = item
    return ~np.asarray(propagation(track, frequency).stop_band)


def _regimes(run: StudyRun) -> None:
    # pass bands of the bare undamped track from the Floquet solution (model.md §10)
    bare = run.bare_tracks
    found = run.each(_pass_band, [(t, run.frequency) for t in bare])
    flags = dict(zip(bare, found, strict=True))
    regime = np.array([flags[run.bare[k]] for k in run.keys]).astype(np.int8)
    run.add_per_scenario(
        "wave_regime",
        ("frequency",),
        regime,
        {
            "long_name": "wave regime of the bare undamped track",
            "flag_values": "0 1",
            "flag_meanings": "standing propagative",
        },
    )


def _principal_decay_rate(item: tuple[Track, NDArray[np.float64]]) -> NDArray[np.float64]:
    """Principal Floquet wave's decay 8.686 Re(mu) / period of ``(track, omega)`` [dB/m],
    shape (n_freq,) (periodic.md), damped track."""
    track, omega = item
    mu = floquet_constants(track, omega)
    values: NDArray[np.float64] = decay.DB_PER_NEPER * mu[:, 0].real / track.period
    return values


def _propagation(run: StudyRun) -> None:
    omega = 2 * np.pi * run.frequency
    decay_db = np.empty((len(run.keys), run.frequency.size))
    found = run.each(_principal_decay_rate, [(track, omega) for track in run.tracks])
    for i, values in enumerate(found):
        decay_db[i] = values
    run.add_per_scenario(
        "principal_decay_rate",
        ("frequency",),
        decay_db,
        {"units": "dB/m", "long_name": "principal Floquet wave decay 8.686 Re(mu)/L"},
    )


def _first(tracks: Sequence[Track]) -> int | None:
    return 0 if tracks else None


def _first_with_damper(tracks: Sequence[Track]) -> int | None:
    return next((i for i, t in enumerate(tracks) if t.damper is not None), None)


def _waves(run: StudyRun) -> None:
    settings = run.settings
    first = run.tracks[0]
    rail0 = zero_loss_rail(first)
    b1, b2 = wavenumbers(rail0, 2 * np.pi * run.frequency)
    run.coords["wave"] = ["beta1", "beta2"]
    run.add(
        "free_wavenumber",
        ("wave", "frequency"),
        np.stack([b1, b2]),
        {"units": "1/m", "long_name": "free-rail wavenumbers, η = 0"},
    )
    x = np.linspace(-settings.wave_half_length, settings.wave_half_length, settings.wave_points)
    run.coords["x"] = ("x", x, {"units": "m", "long_name": "distance from the force"})
    run.coords["time"] = ("time", list(waves.SNAPSHOT_STEPS), {"long_name": "j of t = j T / 12"})
    run.coords["part"] = list(waves.PARTS)
    parts = waves.free_wave_parts(rail0, 2 * np.pi * settings.free_wave_frequency, x)
    run.add(
        "free_wave",
        ("part", "time", "x"),
        waves.snapshots(parts),
        {"units": "m/N", "long_name": f"free rail at {settings.free_wave_frequency:g} Hz, η = 0"},
    )
    base = first.without_dampers()
    wf = np.asarray(settings.wave_frequencies, dtype=np.float64)
    field_ = snapshot_field(base, wf, x, "midspan", settings.method)
    run.coords["wave_frequency"] = ("wave_frequency", wf, {"units": "Hz"})
    run.add(
        "supported_wave",
        ("wave_frequency", "time", "x"),
        waves.snapshots(field_.values),
        {
            "units": "m/N",
            "long_name": f"supported rail without damping ({base.name}), force at mid-span",
        },
    )
    run.bar.step("bending waves")


def _damper(run: StudyRun) -> None:
    index = _first_with_damper(run.tracks)
    if index is None:
        return
    damper = run.tracks[index].damper
    assert damper is not None
    omega = 2 * np.pi * run.frequency
    run.coords["stage"] = list(range(1, len(damper.masses) + 1))
    run.coords["damping"] = ["damped", "undamped"]
    run.add(
        "damper_transfer",
        ("damping", "stage", "frequency"),
        np.stack([damper.transfer_functions(omega, True), damper.transfer_functions(omega, False)]),
        {"long_name": "damper transfer functions H_j = z_j / w"},
    )


def _realisations(run: StudyRun) -> int:
    random = run.settings.random
    return len(run.keys) * len(random.sample_range) if random is not None else 0


def _step(run: StudyRun, key: tuple[Label, ...], index: int) -> None:
    run.bar.step(f"realisation {index} {key}")


def _random(run: StudyRun) -> None:
    """Every realisation of the Monte Carlo study, per scenario (irregular.md); the
    statistics over them are :func:`trackdecay.study.statistics.add_statistics`."""
    random = run.settings.random
    assert random is not None  # StudySettings checks that the two go together
    samples = random.sample_range
    from trackdecay.irregular.random_zone import DecaySettings, monte_carlo

    decay_settings = DecaySettings(
        run.bands,
        run.settings.partition_extent_bays,
        run.settings.partition_step_bays,
        run.settings.points_per_band,
        cast(decay.Weights, run.settings.tdr_weights),
    )
    positions = [as_position(p) for p in run.positions]
    receptance: list[NDArray[np.complex128]] = []
    tdr: list[NDArray[np.float64]] = []
    for key in run.keys:
        result = monte_carlo(
            random.zone,
            run.grid.tracks[key],
            run.frequency,
            samples,
            random.seed,
            random.force_bays,
            positions,
            decay_settings,
            tdr=random.tdr,
            progress=functools.partial(_step, run, key),
        )
        receptance.append(result.receptance)
        if result.tdr is not None:
            tdr.append(result.tdr)
    run.solvers.add("irregular zone embedded in the periodic track (irregular.md)")
    run.coords["sample"] = (
        "sample",
        np.asarray(samples, dtype=np.int64),
        {
            "long_name": "realisation index i",
            "generator": "numpy.random.default_rng(numpy.random.SeedSequence(seed)"
            ".spawn(i + 1)[i])",
        },
    )
    run.coords["sample_seed"] = (
        "sample",
        np.full(len(samples), random.seed, dtype=np.int64),
        {"long_name": "seed of the realisation's SeedSequence (with its index)"},
    )
    run.coords["force_bay"] = (
        "force_bay",
        np.asarray(random.force_bays, dtype=np.int64),
        {"long_name": "bay of the random zone where the force acts (0 = first)"},
    )
    dims = ("sample", "force_bay", "position")
    run.add_per_scenario(
        "random_receptance",
        (*dims, "frequency"),
        np.stack(receptance),
        {"units": "m/N", "long_name": "point receptance of each realisation"},
    )
    if random.tdr:
        run.add_per_scenario(
            "random_tdr",
            (*dims, "band"),
            np.stack(tdr),
            {"units": "dB/m", "long_name": "track decay rate of each realisation"},
        )


#: The parts of a support whose dynamic stiffness ``support_stiffness`` holds: the pad, the
#: sleeper on its ballast (rail-seat stiffness K_s) and the whole support in series (k_t).
SUPPORT_PARTS = ("pad", "sleeper_on_ballast", "support")


def _support_stiffness(run: StudyRun) -> None:
    # model.md §3 / components.md §2: k_p(omega), K_s(omega) and k_t = k_p K_s / (k_p + K_s)
    omega = 2 * np.pi * run.frequency
    parts: dict[Track, NDArray[np.complex128]] = {}
    for track in run.bare_tracks:
        support = track.support
        parts[track] = np.stack(
            [
                support.pad.dynamic_stiffness(omega),
                support.seat_stiffness(omega),
                support.dynamic_stiffness(omega),
            ]
        )
    run.coords["support_part"] = list(SUPPORT_PARTS)
    run.add_per_scenario(
        "support_stiffness",
        ("support_part", "frequency"),
        np.array([parts[run.bare[k]] for k in run.keys]),
        {
            "units": "N/m",
            "long_name": "dynamic stiffness of the pad, the sleeper on its ballast and the "
            "whole support",
        },
    )


#: Every output, in the order of :data:`~trackdecay.study.settings.OUTPUTS`.
REGISTRY: dict[str, Output] = {
    o.name: o
    for o in (
        Output("receptance", _receptance, tasks=_per_scenario_and_position),
        Output("tdr", _tdr, tasks=_per_scenario_and_position),
        Output(
            "main_frequencies",
            _main_frequencies,
            tasks=lambda run: len(run.bare_tracks),
            requires=("receptance",),
        ),
        Output("regimes", _regimes),
        Output("propagation", _propagation),
        Output("waves", _waves, tasks=lambda run: 1, scenario=_first),
        Output("damper", _damper, scenario=_first_with_damper),
        Output("support_stiffness", _support_stiffness),
        Output("random", _random, tasks=_realisations),
    )
}
if tuple(REGISTRY) != OUTPUTS:  # pragma: no cover - a slip when adding an output
    raise ImportError(f"study.outputs.REGISTRY {tuple(REGISTRY)} does not match OUTPUTS")


def selected(names: Sequence[str]) -> list[Output]:
    """The outputs of ``names`` and those they require, in registry order."""
    wanted: set[str] = set()
    todo = list(names)
    while todo:
        name = todo.pop()
        if name not in wanted:
            wanted.add(name)
            todo.extend(REGISTRY[name].requires)
    return [output for name, output in REGISTRY.items() if name in wanted]
