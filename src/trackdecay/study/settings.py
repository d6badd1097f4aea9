"""What a study computes and how finely: :class:`StudySettings` and its vocabulary (layer 3).

One home for the words every front end of a study shares (the study files of
:mod:`trackdecay.config`, the commands, the report):

- the outputs a study can compute (:data:`OUTPUTS`, in the order they are computed; each
  has one function in :mod:`trackdecay.study.outputs`);
- the force and response positions: the two named ones of :data:`NAMED_POSITIONS` (from
  :data:`trackdecay.response.NamedPosition`) and distances from a support, written
  :func:`position_label` as coordinates;
- the linear frequency sweep (:func:`sweep_size`, :func:`frequency_sweep`) and the limits
  every sweep and snapshot frequency obeys (:data:`MAX_FREQUENCY`, :data:`MAX_FREQUENCIES`,
  :data:`MIN_FREQUENCIES`, :data:`MIN_FEATURE_FREQUENCIES`), and the limits of the TDR
  partition and the snapshots (:data:`MAX_POINTS_PER_BAND`, :data:`MAX_EXTENT_BAYS`,
  :data:`MAX_WAVE_HALF_LENGTH`).

No TOML and no files here: :mod:`trackdecay.config` turns a ``[study]`` table into a
:class:`StudySettings`.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, cast

import numpy as np
from numpy.typing import NDArray

from trackdecay.decay_result import PARTITION_EXTENT_BAYS, PARTITION_STEP_BAYS, POINTS_PER_BAND
from trackdecay.response import NAMED_POSITIONS, Method, Position, position_text

if TYPE_CHECKING:  # imported on use: the command line's frequency checks need none of it
    import trackdecay.irregular

__all__ = [
    "DEFAULT_OUTPUTS",
    "FEATURE_OUTPUTS",
    "FILE_NAMES",
    "MAX_EXTENT_BAYS",
    "MAX_FREQUENCIES",
    "MAX_FREQUENCY",
    "MAX_POINTS_PER_BAND",
    "MAX_REALISATIONS",
    "MAX_WAVE_HALF_LENGTH",
    "MIN_FEATURE_FREQUENCIES",
    "MIN_FREQUENCIES",
    "NAMED_POSITIONS",
    "OUTPUTS",
    "PERCENTILES",
    "WAVE_FREQUENCIES",
    "RandomSettings",
    "StudySettings",
    "as_position",
    "coordinate_label",
    "frequency_sweep",
    "position_from_label",
    "position_label",
    "position_text",
    "sweep_size",
]

# --------------------------------------------------------------------------------------------
# Outputs

#: Everything a study can compute, in the order it is computed (the one list; each name has
#: one function in :data:`trackdecay.study.outputs.REGISTRY`).
OUTPUTS = (
    "receptance",
    "tdr",
    "main_frequencies",
    "regimes",
    "propagation",
    "waves",
    "damper",
    "support_stiffness",
    "random",
)
#: What a study computes when it does not say: everything but the Monte Carlo study, which
#: needs its :class:`RandomSettings`.
DEFAULT_OUTPUTS = tuple(o for o in OUTPUTS if o != "random")
#: Study-file spelling of the outputs that have one (``outputs = ["frequencies"]``).
FILE_NAMES = {"main_frequencies": "frequencies"}
#: Outputs read off resonance peaks: they need :data:`MIN_FEATURE_FREQUENCIES`.
FEATURE_OUTPUTS = ("main_frequencies", "regimes")

# --------------------------------------------------------------------------------------------
# The frequency sweep and its limits

#: Highest frequency of any sweep or snapshot [Hz]: the beam model of the rail means nothing
#: far beyond its shear cut-off (about 6 kHz).
MAX_FREQUENCY = 20_000.0
#: Largest number of frequencies of a sweep (a study's receptance holds 16 bytes per
#: frequency, position and scenario; a single command's field far more).
MAX_FREQUENCIES = 200_000
#: Fewest frequencies of a study's receptance sweep.
MIN_FREQUENCIES = 3
#: Fewest frequencies for the main frequencies and wave regimes to mean anything: fewer
#: cannot resolve the resonance peaks.
MIN_FEATURE_FREQUENCIES = 50


def sweep_size(minimum: float, maximum: float, step: float) -> int:
    """Number of frequencies of the sweep ``minimum, minimum + step, … <= maximum``.

    A maximum within ``1e-9`` steps of a grid point counts as reached (``10 .. 2500`` in steps
    of 1 Hz has 2491 points, whatever the rounding of ``2490 / 1``).

    Parameters
    ----------
    minimum, maximum, step : float
        [Hz], with ``step > 0``.

    Returns
    -------
    int
    """
    return math.floor((maximum - minimum) / step + 1e-9) + 1


def frequency_sweep(minimum: float, maximum: float, step: float) -> NDArray[np.float64]:
    """The frequencies ``minimum, minimum + step, … <= maximum`` [Hz].

    Returns
    -------
    ndarray of float, shape (n_freq,)
        ``n_freq = sweep_size(minimum, maximum, step)``.
    """
    n = sweep_size(minimum, maximum, step)
    return np.asarray(minimum + step * np.arange(n), dtype=np.float64)


#: Most trapezoid sub-intervals per TDR band.
MAX_POINTS_PER_BAND = 1000
#: Longest TDR partition to one side of the force [sleeper bays].
MAX_EXTENT_BAYS = 1000.0
#: Longest half length of the bending-wave snapshots [m].
MAX_WAVE_HALF_LENGTH = 1000.0


# --------------------------------------------------------------------------------------------
# Positions

#: How the named positions read: in a legend, and in a sentence after "force".


def position_label(distance: float) -> str:
    """Coordinate label of a position given as a distance from a support [m] (``"0.136 m"``)."""
    return f"{float(distance):.6g} m"


def position_from_label(label: str) -> float | None:
    """The distance [m] of a :func:`position_label`, ``None`` if ``label`` is not one."""
    text = str(label)
    if not text.endswith(" m"):
        return None
    try:
        value = float(text[:-2])
    except ValueError:
        return None
    return value if np.isfinite(value) else None


def coordinate_label(position: Position) -> str:
    """The coordinate label of a position, the inverse of :func:`as_position`: a name as it
    is, a distance from a support [m] as its :func:`position_label`."""
    return position if isinstance(position, str) else position_label(position)


def as_position(label: str) -> Position:
    """The :data:`~trackdecay.response.Position` of a coordinate label.

    Parameters
    ----------
    label : str
        A named position or a :func:`position_label`.

    Returns
    -------
    str or float
        The name, or the distance from a support [m].
    """
    if label in NAMED_POSITIONS:
        return cast(Position, label)
    distance = position_from_label(label)
    if distance is None:
        raise ValueError(f"position {label!r} is neither named nor a distance such as '0.1 m'")
    return distance


# --------------------------------------------------------------------------------------------
# Random tracks

#: Most realisations of a Monte Carlo study (per scenario).
MAX_REALISATIONS = 100_000
#: Percentiles of a Monte Carlo study's statistics [%].
PERCENTILES = (5.0, 50.0, 95.0)
#: Wanted computing time of one task of realisations [s] (the Dask tasks' grain).
TASK_SECONDS = 1.0
#: Estimated time of one (frequency x point) of the zone's sweep [s], from
#: benchmarks/bench_random.py (0.12 s for 2491 frequencies, 41 points); only the task size
#: follows from it, never a number.
SWEEP_SECONDS = 1.2e-6


def _default_zone() -> trackdecay.irregular.RandomZone:
    from trackdecay.irregular import RandomZone

    return RandomZone()


@dataclass(frozen=True)
class RandomSettings:
    """A Monte Carlo study: how the random zone scatters and how many realisations.

    Realisation ``i`` depends only on ``(seed, i)``
    (:func:`trackdecay.irregular.realisation_generator`), so the task size
    (``realisations_per_task``) and the number of workers do not change any number.
    """

    zone: trackdecay.irregular.RandomZone = dataclasses.field(default_factory=_default_zone)
    """The zone's bays and their scatter."""
    realisations: int = 100
    """Number of realisations per scenario."""
    seed: int = 0
    """Seed of the whole study (recorded with every realisation)."""
    force_bays: tuple[int, ...] = ()
    """Bays of the zone where the force acts (``()``: the middle bay ``n_bays // 2``)."""
    tdr: bool = True
    """Compute each realisation's track decay rate (besides its receptance)."""
    realisations_per_task: int = 0
    """Realisations per task of ``trackdecay run`` (``0``: about :data:`TASK_SECONDS` each)."""
    samples: tuple[int, int] | None = None
    """The realisations ``start .. stop - 1`` of one task (set by ``trackdecay run``);
    ``None``: all of them (and their statistics)."""

    def __post_init__(self) -> None:
        from trackdecay.irregular import RandomZone

        if not isinstance(self.zone, RandomZone):
            raise ValueError(f"RandomSettings.zone must be a RandomZone, got {self.zone!r}")
        for name, low, high in (
            ("realisations", 1, MAX_REALISATIONS),
            ("seed", 0, 2**63 - 1),
            ("realisations_per_task", 0, MAX_REALISATIONS),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise ValueError(f"RandomSettings.{name} must be an integer, got {value!r}")
            if not low <= int(value) <= high:
                raise ValueError(f"RandomSettings.{name} must be in [{low}, {high}], got {value!r}")
            object.__setattr__(self, name, int(value))
        bays = tuple(int(b) for b in self.force_bays) or (self.zone.n_bays // 2,)
        for b in bays:
            if not 0 <= b < self.zone.n_bays:
                raise ValueError(
                    f"RandomSettings.force_bays: bay {b} is outside the zone's bays "
                    f"0..{self.zone.n_bays - 1}"
                )
        if len(set(bays)) != len(bays):
            raise ValueError(f"RandomSettings.force_bays repeats a bay: {bays}")
        object.__setattr__(self, "force_bays", bays)
        if self.samples is not None:
            start, stop = (int(v) for v in self.samples)
            if not 0 <= start < stop <= self.realisations:
                raise ValueError(
                    f"RandomSettings.samples must be (start, stop) with 0 <= start < stop <= "
                    f"{self.realisations}, got {self.samples!r}"
                )
            object.__setattr__(self, "samples", (start, stop))

    @property
    def sample_range(self) -> range:
        """The realisations this run computes."""
        start, stop = self.samples if self.samples is not None else (0, self.realisations)
        return range(start, stop)


# --------------------------------------------------------------------------------------------
# The settings

#: Supported-rail snapshot frequencies of the paper's Figs. 6 and 7 [Hz].
WAVE_FREQUENCIES = (50.0, 110.0, 185.0, 600.0, 1135.0, 1500.0, 160.0, 200.0, 220.0, 240.0)


@dataclass(frozen=True)
class StudySettings:
    """Numerical settings of a study; the defaults are the reference study's choices.

    Every front end builds one of these: ``trackdecay paper`` the defaults, a study file's
    ``[study]`` table through :mod:`trackdecay.config`, the ``frequencies`` command its flags.
    A bad value raises ``ValueError`` naming the field.
    """

    frequency: tuple[float, float, float] = (10.0, 2500.0, 1.0)
    """Receptance sweep ``(minimum, maximum, step)`` [Hz] (:func:`frequency_sweep`)."""
    band_min: float = 100.0
    """Nominal frequency of the first TDR band [Hz]."""
    band_max: float = 2000.0
    """Nominal frequency of the last TDR band [Hz]."""
    band_base: int = 10
    """IEC 61260-1 base (10 or 2)."""
    positions: tuple[str, ...] = NAMED_POSITIONS
    """Force / response positions: names or :func:`position_label` distances."""
    partition_step_bays: float = PARTITION_STEP_BAYS
    """TDR partition step [sleeper bays]."""
    partition_extent_bays: float = PARTITION_EXTENT_BAYS
    """TDR partition length to one side of the force [sleeper bays]."""
    points_per_band: int = POINTS_PER_BAND
    """``N_f``: trapezoid sub-intervals per band."""
    tdr_weights: str = "paper"
    """``"paper"`` (dx for every point) or ``"trapezoid"`` (dx/2 at the force)."""
    method: Method = None
    """Solver for every response (``None``: the default solver of each track)."""
    wave_frequencies: tuple[float, ...] = WAVE_FREQUENCIES
    """Supported-rail snapshot frequencies [Hz]."""
    free_wave_frequency: float = 1000.0
    """Free-rail snapshot frequency [Hz]."""
    wave_half_length: float = 3.0
    """Snapshots span ``-L_w .. +L_w`` around the force [m]."""
    wave_points: int = 601
    """Number of snapshot positions."""
    outputs: tuple[str, ...] = DEFAULT_OUTPUTS
    """What to compute: names of :data:`OUTPUTS`."""
    random: RandomSettings | None = None
    """The Monte Carlo study of the ``random`` output (``None``: none)."""

    def __post_init__(self) -> None:
        fmin, fmax, step = (float(v) for v in self.frequency)
        if not (0 < fmin < fmax <= MAX_FREQUENCY and step > 0):
            raise ValueError(
                "StudySettings.frequency must be (fmin, fmax, step) with 0 < fmin < fmax <= "
                f"{MAX_FREQUENCY:g} Hz and step > 0, got {self.frequency!r}"
            )
        n = sweep_size(fmin, fmax, step)
        least = MIN_FEATURE_FREQUENCIES if set(FEATURE_OUTPUTS) & set(self.outputs) else 1
        least = max(least, MIN_FREQUENCIES)
        if not least <= n <= MAX_FREQUENCIES:
            raise ValueError(
                f"StudySettings.frequency {self.frequency!r} gives {n} frequencies; "
                f"accepted: {least} to {MAX_FREQUENCIES}"
            )
        object.__setattr__(self, "frequency", (fmin, fmax, step))
        unknown = set(self.outputs) - set(OUTPUTS)
        if unknown:
            raise ValueError(
                f"StudySettings.outputs: unknown {sorted(unknown)}; accepted: {', '.join(OUTPUTS)}"
            )
        if ("random" in self.outputs) != (self.random is not None):
            raise ValueError(
                "StudySettings: the 'random' output and the random settings go together: "
                f"outputs {self.outputs!r}, random {self.random!r}"
            )
        if self.random is not None and not isinstance(self.random, RandomSettings):
            raise ValueError(f"StudySettings.random must be RandomSettings, got {self.random!r}")
        for p in self.positions:
            if p not in NAMED_POSITIONS and position_from_label(p) is None:
                raise ValueError(
                    f"StudySettings.positions: {p!r} is not 'midspan', 'above_sleeper' or a "
                    "distance from a support such as '0.136 m'"
                )
        for f in (*self.wave_frequencies, self.free_wave_frequency):
            if not 0 < f <= MAX_FREQUENCY:
                raise ValueError(
                    f"StudySettings: snapshot frequency {f!r} Hz is outside (0, "
                    f"{MAX_FREQUENCY:g}] Hz"
                )
        if not 1 <= int(self.points_per_band) <= MAX_POINTS_PER_BAND:
            raise ValueError(
                f"StudySettings.points_per_band must be in [1, {MAX_POINTS_PER_BAND}], got "
                f"{self.points_per_band!r}"
            )
        if not MAX_EXTENT_BAYS >= self.partition_extent_bays > self.partition_step_bays > 0:
            raise ValueError(
                "StudySettings: need partition_extent_bays > partition_step_bays > 0 and "
                f"partition_extent_bays <= {MAX_EXTENT_BAYS:g}"
            )
        if not 0 < self.wave_half_length <= MAX_WAVE_HALF_LENGTH:
            raise ValueError(
                f"StudySettings.wave_half_length must be in (0, {MAX_WAVE_HALF_LENGTH:g}] m, got "
                f"{self.wave_half_length!r}"
            )

    @classmethod
    def quick(cls) -> StudySettings:
        """A reduced grid for tests: 5 Hz steps, 8-bay partition, 2 points per band."""
        return cls(
            frequency=(10.0, 2500.0, 5.0),
            partition_extent_bays=8,
            points_per_band=2,
            wave_frequencies=(110.0, 200.0),
            wave_points=121,
        )

    def realisations_per_task(self) -> int:
        """Realisations per task of the Monte Carlo study: as set, or about
        :data:`TASK_SECONDS` of estimated work (a function of the settings only, so that the
        tasks and their cache keys do not depend on the machine)."""
        random = self.random
        if random is None:
            return 0
        if random.realisations_per_task:
            return random.realisations_per_task
        forces = len(random.force_bays) * len(self.positions)
        points = 2 * random.zone.n_bays + forces  # supports, dampers, forces
        work = float(self.frequency_grid().size * points)
        if random.tdr:
            nodes = self._band_count() * self.points_per_band
            # the partition runs to the zone's end point by point, then three periods
            partition = points + (random.zone.n_bays / 2 + 3) / self.partition_step_bays
            work += nodes * forces * partition
        seconds = SWEEP_SECONDS * float(work)
        return max(1, min(random.realisations, math.floor(TASK_SECONDS / seconds)))

    def _band_count(self) -> int:
        return round(10 * math.log10(self.band_max / self.band_min)) + 1

    def frequency_grid(self) -> NDArray[np.float64]:
        """Receptance frequencies [Hz], shape (n_freq,)."""
        return frequency_sweep(*self.frequency)

    def to_json(self) -> str:
        """Every field as JSON (the ``settings`` attribute of a study Dataset)."""
        return json.dumps(dataclasses.asdict(self))
