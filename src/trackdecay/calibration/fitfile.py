"""The ``[fit]`` table of a study file and the tracks of the measurements (layer 3).

Everything is optional::

    [fit]
    free = ["pad.stiffness", "pad.loss_factor", "ballast.stiffness", "ballast.loss_factor"]
    shared = true                   # or false, or the list of the shared parameters
    model = "en15461"               # or "paper"
    seed = 0
    include_unsuitable = false
    position = "midspan"            # force (response point) of the decay rates
    quantity = "receptance"         # of frequency responses without a quantity line
    phase = false                   # fit the phase of complex frequency responses
    receptance_range = ["50 Hz", "3000 Hz"]        # lines of frequency responses used
    band_range = ["100 Hz", "3150 Hz"]             # bands of decay rates used (nominal)
    weights = { tdr = 1.0, receptance = 1.0 }      # factors on each kind's weights
    [fit.bounds]
    "pad.stiffness" = ["50 MN/m", "2000 MN/m"]      # or [fit.bounds.pad] stiffness = [...]
    [fit.settings]                  # FitSettings: popsize, maxiter, lines_per_band, ...
    [fit.measurements.bare]         # a measurement's track: [track] with these keys replaced
    damper = "none"

The rest of the file is an ordinary study file (:mod:`trackdecay.config`); ``[fit]`` is taken
off before it is parsed. Every problem raises :class:`~trackdecay.errors.UserError`.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from trackdecay import config
from trackdecay.calibration.data import QUANTITIES, Data, DecayRateData, FrequencyResponseData
from trackdecay.calibration.predict import DECAY_MODELS, Accuracy
from trackdecay.calibration.residuals import spectrum_weight
from trackdecay.calibration.settings import FitSettings
from trackdecay.config.positions import parse_position
from trackdecay.config.quantities import check_keys
from trackdecay.errors import UserError
from trackdecay.model import Track
from trackdecay.response import Position

FIT_KEYS = (
    "free",
    "shared",
    "bounds",
    "model",
    "seed",
    "include_unsuitable",
    "position",
    "quantity",
    "phase",
    "receptance_range",
    "band_range",
    "weights",
    "settings",
    "measurements",
)
SETTINGS_KEYS = (
    "global_search",
    "popsize",
    "maxiter",
    "local_evaluations",
    "lines_per_band",
    "points_per_band",
    "inner_lines_per_band",
    "inner_points_per_band",
    "inner_response_lines",
)
WEIGHT_KEYS = ("tdr", "receptance")


@dataclass
class FitOptions:
    """What a ``[fit]`` table (and the command line) asks for."""

    free: list[str] | None = None
    shared: bool | list[str] = True
    bounds: dict[str, Any] = field(default_factory=dict)
    model: str = "en15461"
    seed: int = 0
    include_unsuitable: bool = False
    position: Position = "midspan"
    quantity: str | None = None
    phase: bool = False
    receptance_range: tuple[float, float] | None = None
    band_range: tuple[float, float] | None = None
    weights: dict[str, float] = field(default_factory=dict)
    settings: FitSettings = field(default_factory=FitSettings)
    measurements: dict[str, Mapping[str, Any]] = field(default_factory=dict)


def _bool(value: object, where: str) -> bool:
    if not isinstance(value, bool):
        raise UserError(f"{where} = {value!r} must be true or false")
    return value


def _names(value: object, where: str) -> list[str]:
    items = [s.strip() for s in value.split(",")] if isinstance(value, str) else value
    if not isinstance(items, list) or not items or not all(isinstance(i, str) for i in items):
        raise UserError(f"{where} = {value!r} must be a list of parameter names")
    if any(not i for i in items):
        raise UserError(f"{where} = {value!r} has an empty parameter name")
    return list(items)


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, Mapping):
            out.update(_flatten(value, name))
        else:
            out[name] = value
    return out


def _integer(value: object, where: str, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise UserError(f"{where} = {value!r} must be an integer >= {low}")
    return value


def _settings(table: object, where: str) -> FitSettings:
    if not isinstance(table, Mapping):
        raise UserError(f"{where} must be a table")
    check_keys(table, SETTINGS_KEYS, where)
    base = FitSettings()
    numbers = {
        k: _integer(v, f"{where}.{k}", 2 if k in ("popsize", "local_evaluations") else 1)
        for k, v in table.items()
        if k != "global_search"
    }
    search = table.get("global_search", base.global_search)
    if search not in ("differential_evolution", "none"):
        raise UserError(
            f"{where}.global_search = {search!r} is not accepted; accepted: "
            "'differential_evolution', 'none'"
        )
    final = Accuracy(
        numbers.get("lines_per_band", base.final.lines_per_band),
        numbers.get("points_per_band", base.final.points_per_band),
    )
    inner = Accuracy(
        numbers.get("inner_lines_per_band", min(base.inner.lines_per_band, final.lines_per_band)),
        numbers.get(
            "inner_points_per_band", min(base.inner.points_per_band, final.points_per_band)
        ),
        max(10, numbers.get("inner_response_lines", base.inner.response_lines or 400)),
    )
    return FitSettings(
        global_search=search,
        popsize=numbers.get("popsize", base.popsize),
        maxiter=numbers.get("maxiter", base.maxiter),
        local_evaluations=numbers.get("local_evaluations", base.local_evaluations),
        inner=inner,
        final=final,
    )


def _frequency_pair(pair: object, where: str) -> tuple[float, float]:
    if not isinstance(pair, list) or len(pair) != 2:
        raise UserError(f'{where} = {pair!r} must be a pair ["50 Hz", "3000 Hz"]')
    low, high = (
        config.parse_quantity(v, f"{where}[{j}]", config.FREQUENCY) for j, v in enumerate(pair)
    )
    if not low < high:
        raise UserError(f"{where} = {pair!r}: the first frequency must be below the second")
    return low, high


def parse_fit_table(table: object, source: str = "") -> FitOptions:
    """The options of a ``[fit]`` table (module docstring); raises UserError."""
    prefix = f"{source}: " if source else ""
    try:
        return _parse_fit(table)
    except UserError as exc:
        raise UserError(f"{prefix}{exc}") from None


def _parse_fit(table: object) -> FitOptions:
    if not isinstance(table, Mapping):
        raise UserError("fit must be a table ([fit])")
    check_keys(table, FIT_KEYS, "fit")
    out = FitOptions()
    if "free" in table:
        out.free = _names(table["free"], "fit.free")
    if "shared" in table:
        shared = table["shared"]
        out.shared = shared if isinstance(shared, bool) else _names(shared, "fit.shared")
    if "bounds" in table:
        if not isinstance(table["bounds"], Mapping):
            raise UserError("fit.bounds must be a table of [lower, upper] pairs")
        out.bounds = _flatten(table["bounds"])
        for name, pair in out.bounds.items():
            if not isinstance(pair, list) or len(pair) != 2:
                raise UserError(f'fit.bounds."{name}" = {pair!r} must be a pair [lower, upper]')
    if "model" in table:
        if table["model"] not in DECAY_MODELS:
            raise UserError(
                f"fit.model = {table['model']!r} is not accepted; accepted: "
                + ", ".join(map(repr, DECAY_MODELS))
            )
        out.model = table["model"]
    if "seed" in table:
        out.seed = _integer(table["seed"], "fit.seed", 0)
    for key in ("include_unsuitable", "phase"):
        if key in table:
            setattr(out, key, _bool(table[key], f"fit.{key}"))
    if "position" in table:
        out.position = parse_position(table["position"], "fit.position")
    if "quantity" in table:
        if table["quantity"] not in QUANTITIES:
            raise UserError(
                f"fit.quantity = {table['quantity']!r} is not accepted; accepted: "
                + ", ".join(map(repr, QUANTITIES))
            )
        out.quantity = table["quantity"]
    for key in ("receptance_range", "band_range"):
        if key in table:
            setattr(out, key, _frequency_pair(table[key], f"fit.{key}"))
    if "weights" in table:
        weights = table["weights"]
        if not isinstance(weights, Mapping):
            raise UserError("fit.weights must be a table such as { tdr = 1.0, receptance = 0.5 }")
        check_keys(weights, WEIGHT_KEYS, "fit.weights")
        for key, value in weights.items():
            w = config.parse_quantity(
                value, f"fit.weights.{key}", config.Kind("", "weight", "1.0", 0.0, math.inf, False)
            )
            out.weights[key] = w
    if "settings" in table:
        out.settings = _settings(table["settings"], "fit.settings")
    if "measurements" in table:
        given = table["measurements"]
        if not isinstance(given, Mapping):
            raise UserError("fit.measurements must be a table of [track] overrides per label")
        for label, override in given.items():
            if not isinstance(override, Mapping):
                raise UserError(f"fit.measurements.{label} must be a table of [track] keys")
            check_keys(override, config.TRACK_KEYS, f"fit.measurements.{label}")
            out.measurements[str(label)] = override
    return out


@dataclass(frozen=True)
class FitFile:
    """A study file read for fitting: its track table and its ``[fit]`` options."""

    path: str
    track_table: Mapping[str, Any]
    options: FitOptions
    track: Track
    """The track of ``[track]`` (a single track: no grid lists)."""


def load_fit_file(path: str) -> FitFile:
    """Read a study file with an optional ``[fit]`` table; raises UserError."""
    p = Path(path)
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise UserError(f"study file {path!r} does not exist") from None
    except IsADirectoryError:
        raise UserError(f"study file {path!r} is a directory") from None
    except OSError as exc:
        raise UserError(f"study file {path!r} cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise UserError(
            f"{path}: not UTF-8 text (byte {exc.start}); TOML files are UTF-8"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"{path}: malformed TOML: {exc}") from None
    fit_table = data.pop("fit", {})
    options = parse_fit_table(fit_table, path)
    study = config.parse(data, path)
    track = _unnamed(study.single_track(f"{path}: track"), data.get("track", {}))
    return FitFile(path, dict(data.get("track", {})), options, track)


def _unnamed(track: Track, table: Mapping[str, Any]) -> Track:
    """Without the name made from the start values (it would be wrong once fitted)."""
    return track if "name" in table else dataclasses.replace(track, name="")


def _merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def measurement_tracks(file: FitFile, labels: Sequence[str]) -> dict[str, Track]:
    """The start track of every measurement label: ``[track]``, with the overrides of
    ``[fit.measurements.<label>]``; raises UserError."""
    stray = [label for label in file.options.measurements if label not in labels]
    if stray:
        raise UserError(
            f"{file.path}: fit.measurements.{stray[0]} names no measurement of the data; "
            f"the data hold {', '.join(map(repr, labels))}"
        )
    out = {}
    for label in labels:
        override = file.options.measurements.get(label)
        if override is None:
            out[label] = file.track
            continue
        where = f"{file.path}: fit.measurements.{label}"
        merged = _merge(file.track_table, override)
        resolved = config.resolve_track(merged, where)
        out[label] = _unnamed(config.build_track(resolved, where), merged)
    return out


def within_ranges(
    items: Sequence[Data],
    receptance_range: tuple[float, float] | None = None,
    band_range: tuple[float, float] | None = None,
) -> list[Data]:
    """Frequency responses cut to the lines in ``receptance_range`` and decay rates to the
    nominal bands in ``band_range`` [Hz] (both inclusive). Raises UserError when nothing of a
    measurement is left."""

    out: list[Data] = []
    for item in items:
        if isinstance(item, FrequencyResponseData) and receptance_range is not None:
            axis, (low, high), what = item.frequency, receptance_range, "receptance_range"
        elif isinstance(item, DecayRateData) and band_range is not None:
            axis, (low, high), what = item.band, band_range, "band_range"
        else:
            out.append(item)
            continue
        keep = (axis >= low * (1 - 1e-9)) & (axis <= high * (1 + 1e-9))
        if not keep.any():
            raise UserError(
                f"{item.source}: nothing of {item.measurement!r} lies in fit.{what} "
                f"{low:g}-{high:g} Hz"
            )
        cut = {
            name: getattr(item, name)[keep]
            for name in ("frequency", "values", "band", "decay_rate", "suitable")
            if getattr(item, name, None) is not None
        }
        for name in ("std", "weight"):
            value = getattr(item, name)
            cut[name] = None if value is None else value[keep]
        out.append(dataclasses.replace(item, **cut))
    return out


def apply_weights(items: Sequence[Data], weights: Mapping[str, float]) -> list[Data]:
    """The items with their weights multiplied by ``weights["tdr"]`` / ``["receptance"]``
    (frequency responses start from their default weight)."""

    out: list[Data] = []
    for item in items:
        key = "tdr" if isinstance(item, DecayRateData) else "receptance"
        factor = weights.get(key)
        if factor is None or item.std is not None:
            out.append(item)
            continue
        if item.weight is not None:
            base = item.weight
        elif isinstance(item, FrequencyResponseData):
            base = np.full(item.frequency.size, spectrum_weight(item.frequency))
        else:
            base = np.ones(item.band.size)
        out.append(dataclasses.replace(item, weight=base * factor))
    return out
