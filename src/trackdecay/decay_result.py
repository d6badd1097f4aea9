"""Track decay rate of a :class:`~trackdecay.model.Track`: the :class:`DecayRate` result
and :func:`track_decay_rate` (layer 2; the arithmetic is in :mod:`trackdecay.decay`).

Numerical settings of the reference study's TDR (model.md §7) and how they were chosen:

* partition step ``L / 32`` (the paper);
* partition extent :data:`PARTITION_EXTENT_BAYS` sleeper bays to one side of the force and
  :data:`POINTS_PER_BAND` trapezoid sub-intervals per band: the paper states neither; both
  come from ``benchmarks/tdr_convergence.py`` (all 32 scenarios, 100-2000 Hz, largest
  relative deviation from 1024 bays / N_f = 256): 128 bays 2.8e-3, 192 bays 1.7e-4;
  N_f = 32 9.9e-3, 48 1.2e-3, 64 7.5e-4. The slowest case is the soft pad's 1000 Hz band
  (0.4 dB/m: 70 m of rail decay by only 28 dB) and the sharp pinned-pinned peak in the
  1250 Hz band;
* IEC 61260-1 base-10 one-third-octave bands 100-2000 Hz (standards.md).
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from trackdecay import decay, periodic
from trackdecay.bands import Bands, third_octave_bands
from trackdecay.model import Track
from trackdecay.response import (
    Method,
    Position,
    SolverInfo,
    TruncationWarning,
    displacement,
    resolve_method,
    resolve_position,
    solve_track,
)

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]
    import xarray as xr
    from matplotlib.axes import Axes

#: Partition step as a fraction of the sleeper bay (the paper: L/32).
PARTITION_STEP_BAYS = 1.0 / 32.0
#: Partition extent to one side of the force [sleeper bays] (convergence study).
PARTITION_EXTENT_BAYS = 192
#: Trapezoid sub-intervals per one-third-octave band, N_f (convergence study).
POINTS_PER_BAND = 64
#: What benchmarks/tdr_convergence.py found (largest relative TDR deviation from 1024 bays /
#: N_f = 256 over all 32 scenarios and bands 100-2000 Hz); quoted in the report.
CONVERGENCE_NOTE = (
    "benchmarks/tdr_convergence.py, all 32 scenarios, 100-2000 Hz, largest deviation from "
    "1024 bays / N_f = 256: extent 64 bays 5.3 %, 128 bays 0.28 %, 192 bays 0.017 %; "
    "N_f = 16 8.5 %, 32 0.99 %, 48 0.12 %, 64 0.075 % (worst: soft pads, 1000-1250 Hz)"
)
#: Extra supports beyond the partition when the truncated solver computes the field.
TRUNCATED_MARGIN_BAYS = 40


@dataclass(frozen=True)
class DecayRate:
    """Track decay rate per one-third-octave band.

    Attributes
    ----------
    band : ndarray of float, shape (n_band,)
        Nominal mid-band frequencies [Hz].
    lower, upper : ndarray of float, shape (n_band,)
        Band edges [Hz].
    values : ndarray of float, shape (n_band,)
        Decay rate [dB/m].
    position : float
        Force position from a support [m].
    position_label : str
        ``"midspan"``, ``"above_sleeper"`` or the position in m.
    settings : dict
        ``partition_step_m``, ``partition_extent_m``, ``points_per_band``, ``weights``,
        ``band_base``.
    solver : SolverInfo
    label : str
    """

    band: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    values: NDArray[np.float64]
    position: float
    position_label: str
    settings: dict[str, Any] = field(default_factory=dict)
    solver: SolverInfo = field(default_factory=lambda: SolverInfo("unknown"))
    label: str = ""

    def __post_init__(self) -> None:
        n = self.band.shape
        if self.values.shape != n or self.lower.shape != n or self.upper.shape != n:
            raise ValueError(
                "DecayRate.values, lower and upper must have the shape (n_band,) of band, "
                f"got {self.values.shape}, {self.lower.shape}, {self.upper.shape} and {n}"
            )

    @property
    def floor(self) -> float:
        """Smallest value the partition can show, ``4.343 / extent`` [dB/m]."""
        return decay.floor_decay_rate(float(self.settings.get("partition_extent_m", math.inf)))

    def plot(self, ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Decay rate [dB/m] against band on log axes; returns the axes."""
        from trackdecay import plotting

        return plotting.plot_decay_rate(self, ax=ax, **kwargs)

    def to_xarray(self) -> xr.Dataset:
        """The decay rate as a Dataset: ``tdr`` [dB/m] over ``band`` (nominal [Hz]) with the
        band edges; position, settings and solver as attributes."""
        import json

        import xarray as xr

        return xr.Dataset(
            {"tdr": ("band", self.values, {"units": "dB/m", "long_name": "track decay rate"})},
            coords={
                "band": ("band", self.band, {"units": "Hz", "long_name": "nominal band"}),
                "band_lower": ("band", self.lower, {"units": "Hz"}),
                "band_upper": ("band", self.upper, {"units": "Hz"}),
            },
            attrs={
                "position_m": float(self.position),
                "position": self.position_label,
                "settings": json.dumps(self.settings, default=str),
                "solver": self.solver.describe(),
                "label": self.label,
            },
        )

    def to_dataframe(self) -> pd.DataFrame:
        """One row per band: index ``band_hz``; columns ``band_lower_hz``,
        ``band_upper_hz``, ``tdr_db_per_m`` (the CSV of ``trackdecay tdr``)."""
        import pandas as pd

        return pd.DataFrame(
            {
                "band_lower_hz": self.lower,
                "band_upper_hz": self.upper,
                "tdr_db_per_m": self.values,
            },
            index=pd.Index(self.band, name="band_hz"),
        )


@functools.lru_cache(maxsize=32)
def _band_frequencies(lower: bytes, upper: bytes, points_per_band: int) -> NDArray[np.float64]:
    """The distinct trapezoid nodes of the bands [Hz] (:func:`trackdecay.decay.band_nodes`,
    :func:`trackdecay.decay.unique_nodes`), kept by band edges (float64 bytes) and
    ``points_per_band``: they depend on nothing else. Read-only."""
    nodes = decay.band_nodes(np.frombuffer(lower), np.frombuffer(upper), points_per_band)
    frequency, _ = decay.unique_nodes(nodes)
    frequency.flags.writeable = False
    return frequency


def _floquet_path(track: Track, method: Method, partition_step_bays: float) -> int | None:
    """Points per period when the closed-form Floquet sum applies, else ``None``."""
    if resolve_method(track, method) != "periodic":
        return None
    per = track.bays_per_period / partition_step_bays
    if abs(per - round(per)) > 1e-9:
        return None
    return round(per)


def decay_rate_values(
    track: Track,
    position: Position,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    partition_extent_bays: float = PARTITION_EXTENT_BAYS,
    partition_step_bays: float = PARTITION_STEP_BAYS,
    points_per_band: int = POINTS_PER_BAND,
    weights: decay.Weights = "paper",
    method: Method = None,
) -> tuple[NDArray[np.float64], SolverInfo, int]:
    """TDR values per band of ``track`` (the work behind :func:`track_decay_rate`).

    With the periodic solver the partition sum is taken in closed form from the two Floquet
    waves ahead of the force on one period (:func:`trackdecay.periodic.partition_amplitudes`,
    :func:`trackdecay.decay.floquet_partition_power`): the cost does not depend on the
    extent, and the Floquet solution of the track on the band nodes (:func:`solve_track`,
    kept between calls) serves every force position. Otherwise (truncated solver) the field
    is evaluated at every partition point, with a supported zone reaching
    :data:`TRUNCATED_MARGIN_BAYS` beyond the partition.

    Returns
    -------
    values : ndarray of float, shape (n_band,) [dB/m]
    solver : SolverInfo
    n_points : int
        Number of partition points ``S``.
    """
    x0, _ = resolve_position(track, position)
    step = partition_step_bays * track.sleeper_bay
    n_points = max(2, round(partition_extent_bays / partition_step_bays))
    frequency = _band_frequencies(
        np.ascontiguousarray(lower, dtype=np.float64).tobytes(),
        np.ascontiguousarray(upper, dtype=np.float64).tobytes(),
        int(points_per_band),
    )
    per = _floquet_path(track, method, partition_step_bays)
    if per is not None and n_points % per == 0:
        solved = solve_track(track, frequency)
        response = solved.point_response(position)
        amplitudes = periodic.partition_amplitudes(response, step, per)
        total = decay.floquet_partition_power(
            amplitudes, response.multipliers[:, :2], n_points // per
        )
        first = np.abs(response.receptance) ** 2
        values = decay.decay_rate_from_power(frequency, total, first, step, lower, upper, weights)
        return values, SolverInfo("periodic"), n_points
    x = decay.partition(x0, step, n_points)
    n_supports = None
    if resolve_method(track, method) == "truncated":
        n_supports = 2 * math.ceil(partition_extent_bays + TRUNCATED_MARGIN_BAYS) + 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncationWarning)
        wave = displacement(
            track, frequency, x, force_position=position, method=method, n_supports=n_supports
        )
    values = decay.decay_rate(frequency, wave.values, step, lower, upper, weights)
    return values, wave.solver, n_points


def track_decay_rate(
    track: Track,
    position: Position = "midspan",
    bands: Bands | None = None,
    partition_extent_bays: float = PARTITION_EXTENT_BAYS,
    partition_step_bays: float = PARTITION_STEP_BAYS,
    points_per_band: int = POINTS_PER_BAND,
    weights: decay.Weights = "paper",
    method: Method = None,
) -> DecayRate:
    """Track decay rate of ``track`` for a force at ``position`` (model.md §7).

    Parameters
    ----------
    track : Track
    position : "midspan", "above_sleeper" or float
        Force position; the partition starts there and runs in +x.
    bands : Bands, optional
        Default: base-10 one-third octaves 100-2000 Hz.
    partition_extent_bays : float
        Length of the partition [sleeper bays].
    partition_step_bays : float
        Partition step [sleeper bays] (the paper: 1/32).
    points_per_band : int
        ``N_f`` trapezoid sub-intervals per band.
    weights : {"paper", "trapezoid"}
        See :func:`trackdecay.decay.decay_rate_from_levels`.
    method : "truncated", "periodic" or None
        Solver of the rail field.

    Returns
    -------
    DecayRate
        ``values`` shape (n_band,) [dB/m].
    """
    bands = bands if bands is not None else third_octave_bands(100, 2000)
    values, solver, n_points = decay_rate_values(
        track,
        position,
        bands.lower,
        bands.upper,
        partition_extent_bays,
        partition_step_bays,
        points_per_band,
        weights,
        method,
    )
    x0, label = resolve_position(track, position)
    step = partition_step_bays * track.sleeper_bay
    settings = {
        "partition_step_m": step,
        "partition_extent_m": n_points * step,
        "partition_extent_bays": n_points * partition_step_bays,
        "points_per_band": int(points_per_band),
        "weights": weights,
        "band_base": bands.base,
    }
    return DecayRate(
        band=bands.nominal,
        lower=bands.lower,
        upper=bands.upper,
        values=values,
        position=x0,
        position_label=label,
        settings=settings,
        solver=solver,
        label=track.name,
    )
