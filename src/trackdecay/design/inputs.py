"""The arguments of :func:`trackdecay.design.design_damper` checked and resolved: the tracks
and their damper layout, the mass budgets, the named choices, the design and target bands, the
rail vibration spectrum, a searched damper position and the pass-by settings (layer 3; each
raises ``ValueError`` naming the argument, its value and what is accepted).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from trackdecay.bands import Bands
from trackdecay.design import objectives as objectives_module
from trackdecay.design.objectives import AGGREGATES, OBJECTIVES, Objective
from trackdecay.design.result import with_damper
from trackdecay.design.space import LAYOUTS, MAX_STAGES
from trackdecay.model import Track
from trackdecay.noise.components import TreatmentWeights
from trackdecay.noise.settings import PassBySettings
from trackdecay.presets import RAIL_DAMPER

#: Most budgets of one front.
MAX_BUDGETS = 20


def tracks_of(value: Track | Sequence[Track]) -> tuple[Track, ...]:
    """``value`` as a non-empty tuple of tracks (else ``ValueError``)."""
    items = (value,) if isinstance(value, Track) else tuple(value)
    if not items or not all(isinstance(t, Track) for t in items):
        raise ValueError("tracks must be a Track or a non-empty sequence of Track objects")
    return items


def dampers_per_bay(tracks: Sequence[Track]) -> float:
    """Dampers per sleeper bay, the same for every track (else ``ValueError``)."""
    per_bay = set()
    for track in tracks:
        count = len(track.damper_positions or ()) if track.has_dampers else track.bays_per_period
        per_bay.add(round(count / track.bays_per_period, 12))
    if len(per_bay) != 1:
        raise ValueError(
            f"the tracks have {sorted(per_bay)} dampers per bay; a design needs one damper "
            "layout for every track"
        )
    return float(per_bay.pop())


def mass_budgets(mass_budget: float | Sequence[float]) -> NDArray[np.float64]:
    """The mass budgets [kg per bay], checked (1 to ``MAX_BUDGETS``, > 0, distinct), sorted.

    Returns
    -------
    ndarray of float, shape (n_budget,)
    """
    budgets = np.atleast_1d(np.asarray(mass_budget, dtype=np.float64))
    if budgets.ndim != 1 or budgets.size == 0 or budgets.size > MAX_BUDGETS:
        raise ValueError(f"mass_budget must hold 1 to {MAX_BUDGETS} budgets, got {budgets.size}")
    if not np.all(np.isfinite(budgets)) or np.any(budgets <= 0):
        raise ValueError(f"mass_budget must be > 0 kg per bay, got {budgets.tolist()}")
    if np.unique(budgets).size != budgets.size:
        raise ValueError(f"mass_budget repeats a budget: {budgets.tolist()}")
    return np.sort(budgets)


def check_choices(
    layout: str, stages: int, objective: str | Objective, aggregate: str
) -> Objective:
    """The named choices of a design checked against their tables; the objective resolved."""
    if layout not in LAYOUTS:
        raise ValueError(f"layout must be one of {LAYOUTS}, got {layout!r}")
    if isinstance(stages, bool) or stages not in range(1, MAX_STAGES + 1):
        raise ValueError(f"stages must be an integer in [1, {MAX_STAGES}], got {stages!r}")
    if isinstance(objective, str):
        if objective not in OBJECTIVES:
            raise ValueError(f"objective must be one of {tuple(OBJECTIVES)}, got {objective!r}")
        objective = OBJECTIVES[objective]
    if aggregate not in AGGREGATES:
        raise ValueError(f"aggregate must be one of {tuple(AGGREGATES)}, got {aggregate!r}")
    return objective


def design_bands(bands: Bands, objective: Objective) -> Bands:
    """``bands`` if they lie within 50-5000 Hz and suit ``objective`` (else ``ValueError``)."""
    if bands.nominal[0] < 50 or bands.nominal[-1] > 5000:
        raise ValueError(
            f"bands must lie within 50-5000 Hz, got {bands.nominal[0]:g}-{bands.nominal[-1]:g} Hz"
        )
    if objective.name == "least_mass" and not objectives_module.has_iso3095_limit(bands):
        raise ValueError("least_mass needs a design band with an EN ISO 3095 limit (250-5000 Hz)")
    return bands


def target_mask(bands: Bands, target_bands: ArrayLike | None) -> NDArray[np.bool_]:
    """Which design bands ``tdr_gain`` averages: ``target_bands`` [Hz] (default all).

    Returns
    -------
    ndarray of bool, shape (n_band,)
    """
    target = np.ones(len(bands), dtype=bool)
    if target_bands is not None:
        wanted = np.atleast_1d(np.asarray(target_bands, dtype=np.float64))
        target = np.isin(bands.nominal, wanted)
        if not np.all(np.isin(wanted, bands.nominal)) or not target.any():
            raise ValueError(
                f"target_bands {wanted.tolist()} must be nominal frequencies of the design bands"
            )
    return target


def rail_spectrum(
    rail_vibration_level: ArrayLike | None, bands: Bands
) -> NDArray[np.float64] | None:
    """The rail vibration level without dampers [dB], shape (n_band,), checked; or ``None``."""
    if rail_vibration_level is None:
        return None
    spectrum = np.asarray(rail_vibration_level, dtype=np.float64)
    if spectrum.shape != (len(bands),) or not np.all(np.isfinite(spectrum)):
        raise ValueError(
            f"rail_vibration_level must be finite with shape ({len(bands)},), got {spectrum.shape}"
        )
    return spectrum


def check_searched_position(tracks: Sequence[Track], ends: tuple[float, float]) -> None:
    """A searched damper position needs one damper per period, and both ends of its range
    [m] must be a damper position of every track (else ``ValueError``)."""
    for track in tracks:
        n = len(track.damper_positions or ()) if track.has_dampers else track.bays_per_period
        if n != 1:
            raise ValueError(
                f"a searched damper position needs one damper per period; a track has {n}"
            )
        for end in ends:
            with_damper(track, RAIL_DAMPER, end)  # raises if outside the period / on a support


def pass_by_settings(pass_by: PassBySettings | Mapping[str, Any] | None) -> PassBySettings:
    """``pass_by`` as :class:`PassBySettings` (a mapping: its keywords)."""
    if pass_by is None:
        return PassBySettings()
    if isinstance(pass_by, PassBySettings):
        return pass_by
    if isinstance(pass_by, Mapping):
        known = {f.name for f in dataclasses.fields(PassBySettings)}
        unknown = sorted(str(k) for k in pass_by if k not in known)
        if unknown:
            raise ValueError(
                f"pass_by has no field {unknown[0]!r}; accepted: {', '.join(sorted(known))}"
            )
        return PassBySettings(**pass_by)
    raise ValueError(
        f"pass_by must be a PassBySettings or a mapping of its fields, got {pass_by!r}"
    )


def pass_by_weights(
    pass_by: PassBySettings | Mapping[str, Any] | None, bands: Bands
) -> TreatmentWeights:
    """The rolling noise of ``pass_by`` over the design bands, computed once per design."""
    settings = pass_by_settings(pass_by)
    share = np.asarray(settings.rail_share)
    if share.ndim == 1 and share.size != len(bands):
        raise ValueError(
            f"pass_by.rail_share has {share.size} values; accepted: one number or one per "
            f"design band ({len(bands)} bands, {bands.nominal[0]:g}-{bands.nominal[-1]:g} Hz)"
        )
    return settings.rolling_noise().weights(bands.nominal)
