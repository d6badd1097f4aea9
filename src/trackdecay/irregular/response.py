"""Receptance, rail displacement and decay rate of an irregular track (layer 2,
spec/irregular.md): the zone of an :class:`~trackdecay.irregular.track.IrregularTrack`
embedded exactly in its infinite periodic track (:mod:`trackdecay.irregular.physics`).

One-off use
-----------
::

    zone = irregular_track.zone(track, 0, 40, supports=[...], dampers=[...])
    alpha = receptance(zone, frequency, position=10.2)            # Receptance
    field = displacement(zone, frequency, x, force_position=10.2)  # WaveField
    tdr = track_decay_rates(zone, [5.0, 10.2])                     # one DecayRate per force

API for repeated use (Monte Carlo)
----------------------------------
The regular track's part of the work does not depend on the zone: prepare it once per track
and frequency grid, then each realisation is one call returning plain arrays::

    background = prepare(track, frequency)                 # one periodic (Floquet) solve
    decay_background = prepare(track, decay_frequencies())  # the TDR's band nodes
    for draw in realisations:                              # draw from the distributions
        zone = irregular_track.zone(track, 0, 40, support_offsets=..., supports=[...],
                                    dampers=[...])
        alpha = receptance_values(zone, background, positions)       # (n_freq, n_force)
        tdr = decay_rate_values(zone, decay_background, positions)   # (n_force, n_band)

A :class:`Background` keeps the periodic solution and the Floquet wave shapes (the generators
of ``G``) of the cell offsets that recur (the regular places, fixed force and response
positions; at most :data:`CACHE_OFFSETS`): realisations that share positions (only
stiffnesses drawn) reuse them, and an offset met once (a randomly moved support) costs two
exponentials per frequency and is not kept. The cost
of a realisation is then :meth:`~trackdecay.irregular.track.IrregularTrack.changes` (one
``dynamic_stiffness`` call per distinct component) plus the O(K) sweep over the zone's K
changes; it does not depend on any truncation length. A background is not shared between
threads (its cache is a dict); each Dask worker builds its own (one periodic solve).

Decay rate
----------
:func:`decay_rate_values` follows :func:`trackdecay.decay_result.track_decay_rate`: the
partition starts at the force and runs ``partition_extent_bays`` to ``+x``, step
``partition_step_bays``, ``points_per_band`` trapezoid sub-intervals per band, the same
defaults. The partition runs through the zone into the regular track; past the last change
the field is the sum of the two ``+x``-decaying Floquet waves, so that part of the partition
is summed in closed form (:func:`trackdecay.decay.partition_power_from_periods`) from three
periods of field, and the rest point by point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay import decay
from trackdecay.bands import Bands, third_octave_bands
from trackdecay.decay_result import (
    PARTITION_EXTENT_BAYS,
    PARTITION_STEP_BAYS,
    POINTS_PER_BAND,
    DecayRate,
)
from trackdecay.irregular import physics as irregular
from trackdecay.irregular.track import IrregularTrack
from trackdecay.model import Track
from trackdecay.response import Receptance, SolverInfo, WaveField, as_frequency

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: How the solver is described in results.
SOLVER = "irregular"


@dataclass(frozen=True)
class Background:
    """The regular track's transfer receptance prepared for one frequency grid.

    Built by :func:`prepare`; reused for every zone in that track.
    """

    track: Track
    """The regular track."""
    frequency: FloatArray
    """Frequency grid [Hz], shape (n_freq,)."""
    green: irregular.PeriodicGreen
    """``G(x, xi)`` of the regular track (one periodic solve)."""
    _cache: _ShapeCache = field(default_factory=lambda: _ShapeCache(), repr=False, compare=False)

    @property
    def omega(self) -> FloatArray:
        """Angular frequency [rad/s], shape (n_freq,)."""
        return self.green.omega

    def generators(self, x: ArrayLike) -> irregular.Generators:
        """Generators of ``G`` at positions ``x`` (shapes cached per cell offset).

        Returns
        -------
        irregular.Generators
            ``upper`` and ``lower`` shape (n_freq, m, 2).
        """
        cell, offset = irregular.cell_coordinates(self.green, x)
        upper, lower = self._cache.shapes(self.green, offset)
        return irregular.Generators(cell, upper, lower)


#: Largest number of cell offsets whose wave shapes a background keeps.
CACHE_OFFSETS = 256
#: Offsets counted (to find the ones that recur) before the count starts afresh.
CACHE_COUNTED = 100_000


class _ShapeCache:
    """Wave shapes of recurring cell offsets.

    An offset's shapes are kept from the second call that asks for it (the regular places,
    fixed force and response positions), up to :data:`CACHE_OFFSETS` offsets; offsets met
    once (randomly moved supports) are computed and dropped, so memory stays bounded however
    many realisations run. Tables are offset-major, ``(rows, n_freq, 2)``, so that gathering
    the rows of many points copies whole rows.
    """

    def __init__(self) -> None:
        self.row: dict[int, int] = {}
        self.seen: dict[int, int] = {}
        self.upper = np.zeros((0, 0, 2), dtype=np.complex128)
        self.lower = np.zeros((0, 0, 2), dtype=np.complex128)

    def shapes(
        self, green: irregular.PeriodicGreen, offset: FloatArray
    ) -> tuple[ComplexArray, ComplexArray]:
        """``U`` and ``V`` of Eq. (G') at the offsets, shape (n_freq, m, 2) each (views of
        point-major arrays)."""
        key = np.round(offset / irregular.OFFSET_RESOLUTION).astype(np.int64)
        uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        keys = uniq.tolist()
        if self.upper.shape[1] != green.n_freq:
            self.row.clear()
            self.upper = np.zeros((0, green.n_freq, 2), dtype=np.complex128)
            self.lower = np.zeros((0, green.n_freq, 2), dtype=np.complex128)
        # per distinct offset: its row in the table, or -1 - (its place among the new ones)
        new = [i for i, k in enumerate(keys) if k not in self.row]
        slot = np.array([self.row.get(k, -1) for k in keys], dtype=np.intp)
        slot[new] = -1 - np.arange(len(new))
        where = slot[inverse]
        held = where >= 0
        upper = np.empty((offset.size, green.n_freq, 2), dtype=np.complex128)
        lower = np.empty_like(upper)
        if held.any():
            upper[held], lower[held] = self.upper[where[held]], self.lower[where[held]]
        if new:
            right, left = irregular.wave_shapes(green, offset[first[new]])
            fresh_upper = np.ascontiguousarray(np.swapaxes(right, 0, 1))
            fresh_lower = np.ascontiguousarray(np.swapaxes(-left / green.norm[:, None, :], 0, 1))
            fresh = -1 - where[~held]
            upper[~held], lower[~held] = fresh_upper[fresh], fresh_lower[fresh]
            self._keep([keys[i] for i in new], fresh_upper, fresh_lower)
        return np.swapaxes(upper, 0, 1), np.swapaxes(lower, 0, 1)

    def _keep(self, keys: list[int], upper: ComplexArray, lower: ComplexArray) -> None:
        """Count the new offsets; keep those seen before (up to CACHE_OFFSETS)."""
        if len(self.seen) > CACHE_COUNTED:
            self.seen.clear()
        keep: list[int] = []
        for j, k in enumerate(keys):
            self.seen[k] = self.seen.get(k, 0) + 1
            if self.seen[k] >= 2 and len(self.row) + len(keep) < CACHE_OFFSETS:
                keep.append(j)
        if keep:
            base = self.upper.shape[0]
            self.upper = np.concatenate([self.upper, upper[keep]], axis=0)
            self.lower = np.concatenate([self.lower, lower[keep]], axis=0)
            for n, j in enumerate(keep):
                self.row[keys[j]] = base + n


def prepare(track: Track, frequency: ArrayLike) -> Background:
    """The regular track's background for a frequency grid (one periodic solve).

    Parameters
    ----------
    track : Track
    frequency : array_like, shape (n_freq,)
        Frequencies [Hz], > 0.

    Returns
    -------
    Background
    """
    if not isinstance(track, Track):
        raise ValueError(f"track must be a Track, got {track!r}")
    f = as_frequency(frequency)
    omega = 2 * np.pi * f
    positions, stiffness = track.cell_attachments(omega)
    green = irregular.periodic_green(
        track.rail.properties, omega, positions, stiffness, track.period
    )
    return Background(track, f, green)


def _background(zone: IrregularTrack, frequency: ArrayLike | Background) -> Background:
    if not isinstance(zone, IrregularTrack):
        raise ValueError(f"zone must be an IrregularTrack, got {zone!r}")
    if isinstance(frequency, Background):
        if frequency.track != zone.track:
            raise ValueError("the background was prepared for another track than the zone's")
        return frequency
    return prepare(zone.track, frequency)


def _positions(name: str, values: ArrayLike) -> FloatArray:
    x = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be a non-empty 1-D array of finite positions [m]")
    return x


def _solve(
    zone: IrregularTrack,
    background: Background,
    force_positions: FloatArray,
    response_positions: FloatArray,
    changes: tuple[FloatArray, ComplexArray] | None = None,
) -> irregular.ZoneSolution:
    points, delta = changes if changes is not None else zone.changes(background.omega)
    return irregular.solve(
        background.green,
        points,
        delta,
        force_positions,
        response_positions,
        shapes=background.generators,
        zone_displacement=False,
    )


def receptance_values(
    zone: IrregularTrack, background: Background, force_positions: ArrayLike
) -> ComplexArray:
    """Point receptance ``w(x_F) / F`` at each force position [m/N] (the Monte Carlo call).

    Parameters
    ----------
    zone : IrregularTrack
    background : Background
        From :func:`prepare` for ``zone.track``.
    force_positions : array_like, shape (n_force,)
        Force (and response) positions along the rail [m].

    Returns
    -------
    ndarray of complex, shape (n_freq, n_force)
    """
    bg = _background(zone, background)
    xf = _positions("force_positions", force_positions)
    return _solve(zone, bg, xf, np.empty(0)).point


def receptance(
    zone: IrregularTrack, frequency: ArrayLike | Background, position: float
) -> Receptance:
    """Point receptance of the irregular track for a force at ``position`` (irregular.md).

    Parameters
    ----------
    zone : IrregularTrack
    frequency : array_like, shape (n_freq,), or Background
        Frequencies [Hz], or a background prepared for ``zone.track``.
    position : float
        Force and response position along the rail [m].

    Returns
    -------
    Receptance
        ``values`` shape (n_freq,) [m/N].
    """
    bg = _background(zone, frequency)
    x = float(_positions("position", position)[0])
    values = receptance_values(zone, bg, [x])[:, 0]
    return Receptance(
        frequency=bg.frequency,
        values=values,
        position=x,
        position_label=f"{x:g} m",
        solver=SolverInfo(SOLVER),
        label=zone.name or zone.track.name,
    )


def displacement(
    zone: IrregularTrack, frequency: ArrayLike | Background, x: ArrayLike, force_position: float
) -> WaveField:
    """Rail displacement ``w(x) / F`` anywhere for a force at ``force_position``, Eq. (1).

    Parameters
    ----------
    zone : IrregularTrack
    frequency : array_like, shape (n_freq,), or Background
    x : array_like, shape (n_x,)
        Positions along the rail [m] (in or outside the zone).
    force_position : float
        Where the unit force acts [m].

    Returns
    -------
    WaveField
        ``values`` shape (n_freq, n_x) [m/N].
    """
    bg = _background(zone, frequency)
    xs = _positions("x", x)
    xf = float(_positions("force_position", force_position)[0])
    sol = _solve(zone, bg, np.array([xf]), xs)
    return WaveField(bg.frequency, xs, sol.response[:, :, 0], xf, SolverInfo(SOLVER))


def decay_frequencies(
    bands: Bands | None = None, points_per_band: int = POINTS_PER_BAND
) -> FloatArray:
    """The frequency grid of the decay rate: the bands' trapezoid nodes, each once.

    Returns
    -------
    ndarray of float, shape (n_freq,) [Hz]
    """
    bands = bands if bands is not None else third_octave_bands(100, 2000)
    frequency, _ = decay.unique_nodes(decay.band_nodes(bands.lower, bands.upper, points_per_band))
    return frequency


def decay_rate_values(
    zone: IrregularTrack,
    background: Background,
    force_positions: ArrayLike,
    bands: Bands | None = None,
    partition_extent_bays: float = PARTITION_EXTENT_BAYS,
    partition_step_bays: float = PARTITION_STEP_BAYS,
    points_per_band: int = POINTS_PER_BAND,
    weights: decay.Weights = "paper",
) -> FloatArray:
    """Track decay rate per band for a force at each position (model.md §7, irregular.md).

    Parameters
    ----------
    zone : IrregularTrack
    background : Background
        Prepared on :func:`decay_frequencies` ``(bands, points_per_band)``.
    force_positions : array_like, shape (n_force,)
        Force positions [m]; each partition starts there and runs towards ``+x``.
    bands, partition_extent_bays, partition_step_bays, points_per_band, weights
        As for :func:`trackdecay.decay_result.track_decay_rate` (same defaults).

    Returns
    -------
    ndarray of float, shape (n_force, n_band) [dB/m]
    """
    bg = _background(zone, background)
    bands = bands if bands is not None else third_octave_bands(100, 2000)
    nodes = decay_frequencies(bands, points_per_band)
    if bg.frequency.shape != nodes.shape or not np.allclose(bg.frequency, nodes, rtol=1e-12):
        raise ValueError(
            "the background's frequencies are not the band nodes of these bands: prepare it "
            "on decay_frequencies(bands, points_per_band)"
        )
    xf = _positions("force_positions", force_positions)
    track = zone.track
    step = partition_step_bays * track.sleeper_bay
    if not step > 0:
        raise ValueError(f"partition_step_bays must be > 0, got {partition_step_bays!r}")
    n_points = max(2, round(partition_extent_bays / partition_step_bays))
    per = track.bays_per_period / partition_step_bays
    per_period = round(per) if abs(per - round(per)) < 1e-9 else 0
    points, delta = zone.changes(bg.omega)
    last = max(float(points.max()) if points.size else -math.inf, float(xf.max()))
    # partition point index from which every point lies past the last change
    plans = []
    for x0 in xf:
        free = max(0, math.ceil((last - x0) / step - 1e-9))
        closed = 0
        if per_period:
            closed = (n_points - free) // per_period  # whole periods summed in closed form
            closed = closed if closed >= 3 else 0
        direct = n_points - closed * per_period
        plans.append((x0, direct, closed))
    xs = [
        x0 + step * np.arange(direct + (3 * per_period if closed else 0))
        for x0, direct, closed in plans
    ]
    sol = _solve(zone, bg, xf, np.concatenate(xs), (points, delta))
    out = np.empty((xf.size, bands.lower.size))
    start = 0
    for r, ((x0, direct, closed), x) in enumerate(zip(plans, xs, strict=True)):
        w = sol.response[:, start : start + x.size, r]
        start += x.size
        total = np.sum(np.abs(w[:, :direct]) ** 2, axis=1)
        if closed:
            periods = w[:, direct:].reshape(w.shape[0], 3, per_period)
            power, ok = decay.partition_power_from_periods(periods, bg.green.multipliers, closed)
            total += np.sum(np.where(ok[:, None], power, 0.0), axis=1)
            if not ok.all():  # sum the field directly where the decomposition is doubtful
                bad = np.flatnonzero(~ok)
                tail = x0 + step * np.arange(direct, n_points)
                sub = irregular.solve(
                    irregular.at_frequencies(bg.green, bad),
                    points,
                    delta[bad],
                    [x0],
                    tail,
                    zone_displacement=False,
                )
                total[bad] += np.sum(np.abs(sub.response[:, :, 0]) ** 2, axis=1)
        first = np.abs(sol.point[:, r]) ** 2
        out[r] = decay.decay_rate_from_power(
            bg.frequency, total, first, step, bands.lower, bands.upper, weights
        )
    return out


def track_decay_rates(
    zone: IrregularTrack,
    force_positions: ArrayLike,
    bands: Bands | None = None,
    partition_extent_bays: float = PARTITION_EXTENT_BAYS,
    partition_step_bays: float = PARTITION_STEP_BAYS,
    points_per_band: int = POINTS_PER_BAND,
    weights: decay.Weights = "paper",
    background: Background | None = None,
) -> tuple[DecayRate, ...]:
    """Track decay rate of the irregular track for a force at each position.

    Parameters
    ----------
    zone : IrregularTrack
    force_positions : array_like, shape (n_force,)
        Force positions [m].
    bands, partition_extent_bays, partition_step_bays, points_per_band, weights
        As for :func:`trackdecay.decay_result.track_decay_rate`.
    background : Background, optional
        Prepared on :func:`decay_frequencies`; built here when not given.

    Returns
    -------
    tuple of DecayRate
        One per force position, ``values`` shape (n_band,) [dB/m].
    """
    bands = bands if bands is not None else third_octave_bands(100, 2000)
    bg = background
    if bg is None:
        bg = prepare(zone.track, decay_frequencies(bands, points_per_band))
    xf = _positions("force_positions", force_positions)
    values = decay_rate_values(
        zone,
        bg,
        xf,
        bands,
        partition_extent_bays,
        partition_step_bays,
        points_per_band,
        weights,
    )
    step = partition_step_bays * zone.track.sleeper_bay
    n_points = max(2, round(partition_extent_bays / partition_step_bays))
    settings = {
        "partition_step_m": step,
        "partition_extent_m": n_points * step,
        "partition_extent_bays": n_points * partition_step_bays,
        "points_per_band": int(points_per_band),
        "weights": weights,
        "band_base": bands.base,
    }
    return tuple(
        DecayRate(
            band=bands.nominal,
            lower=bands.lower,
            upper=bands.upper,
            values=values[r],
            position=float(x0),
            position_label=f"{x0:g} m",
            settings=dict(settings),
            solver=SolverInfo(SOLVER),
            label=zone.name or zone.track.name,
        )
        for r, x0 in enumerate(xf)
    )
