"""The computations the study's outputs (and ``trackdecay waves``) share: the TDR of one
track in band groups that fit the memory limit, the bending-wave snapshot field, the
light-damping receptance (layer 3).

No physics here: they compose the layer-1/2 functions (:mod:`trackdecay.decay_result`,
:mod:`trackdecay.response`) with the study's settings. :mod:`trackdecay.study.outputs`
exports them as before.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from typing import cast

import numpy as np
from numpy.typing import NDArray

from trackdecay import decay
from trackdecay.decay_result import decay_rate_values
from trackdecay.model import Track
from trackdecay.response import (
    Method,
    Position,
    TruncationWarning,
    WaveField,
    displacement,
    receptance,
    resolve_method,
    resolve_position,
)
from trackdecay.study.settings import StudySettings, as_position
from trackdecay.timoshenko import RailProperties

__all__ = ["LIGHT_DAMPING_SUPPORTS", "SNAPSHOT_RAIL_LOSS", "decay_rates", "snapshot_field"]


#: Loss factor left on the rail for the "undamped" supported-rail snapshots when the truncated
#: solver draws them: a finite supported zone needs a trace of damping to keep the end
#: reflections down. The periodic solver takes every loss factor exactly 0 (model.md §8; the
#: outgoing Floquet wave of a pass band is then picked by its power flow). Near a band edge
#: the difference is not small: 19 % of max|w| at 1135 Hz, 1.4 Hz below the pinned-pinned edge.
SNAPSHOT_RAIL_LOSS = 1e-3
#: Number of supports of the truncated solver for the light-damping receptances (with
#: ``method="truncated"``); truncation ripples stay far below the 3 dB prominence.
LIGHT_DAMPING_SUPPORTS = 201


def light_receptance(
    track: Track, frequency: NDArray[np.float64], position: str, method: Method
) -> NDArray[np.complex128]:
    """Light-damping point receptance (model.md §9): supports' loss factors 0, rail's kept."""
    light = track.light_damping()
    n = LIGHT_DAMPING_SUPPORTS if resolve_method(light, method) == "truncated" else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncationWarning)
        values = receptance(
            light, frequency, as_position(position), method=method, n_supports=n
        ).values
    return values


def decay_rates(
    track: Track,
    position: str,
    settings: StudySettings,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> tuple[NDArray[np.float64], str]:
    """The study's TDR of one track at one force position (model.md §7).

    Parameters
    ----------
    track : Track
    position : str
        A named position or a :func:`~trackdecay.study.settings.position_label`.
    settings : StudySettings
        Partition, points per band, weights and solver.
    lower, upper : ndarray of float, shape (n_band,)
        Band edges [Hz].

    Returns
    -------
    values : ndarray of float, shape (n_band,)
        Decay rate [dB/m].
    solver : str
        How the field was computed.
    """
    from trackdecay.study import resources

    # bands in groups whose fields fit the memory limit (one group as a rule)
    n_points = max(2, round(settings.partition_extent_bays / settings.partition_step_bays))
    lines = settings.points_per_band + 1
    _, work = resources.field_bytes(1, n_points)
    parts = [
        decay_rate_values(
            track,
            as_position(position),
            lower[piece],
            upper[piece],
            settings.partition_extent_bays,
            settings.partition_step_bays,
            settings.points_per_band,
            cast(decay.Weights, settings.tdr_weights),
            settings.method,
        )
        for piece in resources.frequency_chunks(
            lower.size,
            0,
            work * lines,
            "study.tdr (points_per_band, extent_bays)",
            f"{lines} frequencies x {n_points} partition points per band",
        )
    ]
    return np.concatenate([v for v, _, _ in parts]), parts[0][1].describe()


def snapshot_field(
    track: Track,
    frequency: NDArray[np.float64],
    offsets: NDArray[np.float64],
    force_position: Position,
    method: Method,
    damped: bool = False,
) -> WaveField:
    """Rail field for bending-wave snapshots (model.md §8), at ``offsets`` from the force [m].

    Without ``damped`` every loss factor is 0 with the periodic solver; the truncated solver
    keeps :data:`SNAPSHOT_RAIL_LOSS` on the rail against reflections from the ends of its
    supported zone, which then covers the snapshot range plus 60 bays each side.

    Returns
    -------
    WaveField
        ``values`` shape (n_freq, n_x) [m/N].
    """
    truncated = resolve_method(track, method) == "truncated"
    quiet = track if damped else track.light_damping(SNAPSHOT_RAIL_LOSS if truncated else 0.0)
    x_force, _ = resolve_position(quiet, force_position)
    n_supports = None
    if truncated:
        half = float(np.max(np.abs(offsets)))
        n_supports = 2 * math.ceil(half / quiet.sleeper_bay) + 121
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncationWarning)
        return displacement(
            quiet,
            frequency,
            offsets + x_force,
            force_position=force_position,
            method=method,
            n_supports=n_supports,
        )


def zero_loss_rail(track: Track) -> RailProperties:
    """The track's rail properties with loss factor 0 (the free-rail wavenumbers of the waves)."""
    return dataclasses.replace(track.rail.properties, loss_factor=0.0)
