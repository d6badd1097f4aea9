"""The ``[study]`` table: what to compute and how finely, as a :class:`StudySettings` (layer 3).

:func:`parse_study` checks the table (units, ranges, the limits of
:mod:`trackdecay.study.settings`) and builds the settings directly; what the table leaves out
takes the reference study's values (:func:`study_defaults`). :func:`study_to_table` goes back
to plain data.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cache
from typing import Any

from trackdecay.config.grid import Scenario
from trackdecay.config.positions import parse_positions
from trackdecay.config.quantities import (
    FREQUENCY,
    LENGTH,
    Kind,
    as_integer,
    as_string,
    as_table,
    check_keys,
    nominal_band,
    parse_quantity,
    shown,
)
from trackdecay.config.random_table import parse_random, random_to_table
from trackdecay.errors import UserError
from trackdecay.study.settings import (
    DEFAULT_OUTPUTS,
    FEATURE_OUTPUTS,
    FILE_NAMES,
    MAX_EXTENT_BAYS,
    MAX_FREQUENCIES,
    MAX_POINTS_PER_BAND,
    MAX_WAVE_HALF_LENGTH,
    MIN_FEATURE_FREQUENCIES,
    MIN_FREQUENCIES,
    OUTPUTS,
    StudySettings,
    coordinate_label,
    sweep_size,
)

#: Outputs as a study file names them (``frequencies`` for the engine's ``main_frequencies``).
FILE_OUTPUTS = tuple(FILE_NAMES.get(o, o) for o in OUTPUTS)
#: Solver choices (``"auto"``: the package default for the track).
METHODS = ("auto", "truncated", "periodic")

STUDY_KEYS = ("name", "outputs", "positions", "frequency", "method", "tdr", "waves", "random")


@cache
def study_defaults() -> dict[str, Any]:
    """The reference study's settings (those of ``trackdecay paper``), for whatever
    ``[study]`` leaves out."""
    paper = StudySettings()
    fmin, fmax, step = paper.frequency
    return {
        "name": "",
        "outputs": [FILE_NAMES.get(o, o) for o in DEFAULT_OUTPUTS],
        "positions": list(paper.positions),
        "frequency": {"min": fmin, "max": fmax, "step": step},
        "method": "auto",
        "tdr": {
            "min": paper.band_min,
            "max": paper.band_max,
            "points_per_band": int(paper.points_per_band),
            "extent_bays": float(paper.partition_extent_bays),
        },
        "waves": {
            "frequencies": list(paper.wave_frequencies),
            "free_frequency": paper.free_wave_frequency,
            "half_length": paper.wave_half_length,
        },
    }


def _frequency_range(
    value: object, where: str, what: str = "receptance"
) -> tuple[float, float, float]:
    given = as_table(value, where, 'a table {min = "10 Hz", max = "2500 Hz", step = "1 Hz"}')
    check_keys(given, ["min", "max", "step"], where)
    table = {**study_defaults()["frequency"], **given}  # what it leaves out: the defaults
    low = parse_quantity(table["min"], f"{where}.min", FREQUENCY)
    high = parse_quantity(table["max"], f"{where}.max", FREQUENCY)
    step = parse_quantity(table["step"], f"{where}.step", FREQUENCY)
    if high <= low:
        raise UserError(
            f"{where}.max = {shown(table['max'])} must be above {where}.min = "
            f"{shown(table['min'])} (frequencies go from min up to max)"
        )
    n = sweep_size(low, high, step)
    if n < MIN_FREQUENCIES:
        raise UserError(
            f"{where}.step = {shown(table['step'])} is too coarse: it gives {n} frequenc"
            f"{'y' if n == 1 else 'ies'} in "
            f"{low:g}-{high:g} Hz, a {what} sweep needs at least {MIN_FREQUENCIES} "
            f"(step <= {(high - low) / (MIN_FREQUENCIES - 1):g} Hz)"
        )
    if n > MAX_FREQUENCIES:
        raise UserError(
            f"{where}.step = {shown(table['step'])} gives {n} frequencies; at most "
            f"{MAX_FREQUENCIES} are accepted (step >= {(high - low) / MAX_FREQUENCIES:.3g} Hz)"
        )
    return low, high, step


def _positions(value: object, where: str) -> tuple[str, ...]:
    """The positions as :class:`StudySettings` holds them: names, and distances as labels."""
    return tuple(coordinate_label(p) for p in parse_positions(value, where))


def _tdr(value: object, where: str) -> tuple[tuple[float, float], int, float]:
    table = as_table(value, where, 'a table {min = "100 Hz", max = "2000 Hz"}')
    check_keys(table, ["min", "max", "points_per_band", "extent_bays"], where)
    merged = {**study_defaults()["tdr"], **table}
    out = [nominal_band(merged[key], f"{where}.{key}") for key in ("min", "max")]
    if out[1] < out[0]:
        raise UserError(
            f"{where}.max = {shown(merged['max'])} is below {where}.min = {shown(merged['min'])}"
        )
    points = as_integer(
        merged["points_per_band"], f"{where}.points_per_band", 1, MAX_POINTS_PER_BAND
    )
    bays = Kind("", "number of bays", "96", 0, MAX_EXTENT_BAYS)
    extent = parse_quantity(merged["extent_bays"], f"{where}.extent_bays", bays)
    if extent <= 1 / 32:
        raise UserError(
            f"{where}.extent_bays = {shown(merged['extent_bays'])} is shorter than the partition "
            f"step L/32; accepted: a number of sleeper bays in (1/32, {MAX_EXTENT_BAYS:g}]"
        )
    return (out[0], out[1]), points, extent


def _waves(value: object, where: str) -> tuple[tuple[float, ...], float, float]:
    table = as_table(value, where, 'a table {frequencies = [...], half_length = "3 m"}')
    check_keys(table, ["frequencies", "free_frequency", "half_length"], where)
    merged = {**study_defaults()["waves"], **table}
    freqs = merged["frequencies"]
    items = freqs if isinstance(freqs, list) else [freqs]
    if not items or len(items) > 100:
        raise UserError(f"{where}.frequencies must list 1 to 100 frequencies, got {freqs!r}")
    parsed = tuple(
        parse_quantity(f, f"{where}.frequencies[{j}]", FREQUENCY) for j, f in enumerate(items)
    )
    if len(set(parsed)) != len(parsed):
        raise UserError(f"{where}.frequencies = {freqs!r} repeats a frequency")
    free = parse_quantity(merged["free_frequency"], f"{where}.free_frequency", FREQUENCY)
    half = parse_quantity(merged["half_length"], f"{where}.half_length", LENGTH)
    if half > MAX_WAVE_HALF_LENGTH:
        raise UserError(
            f"{where}.half_length = {shown(merged['half_length'])} is out of range; "
            f"accepted: a length in (0, {MAX_WAVE_HALF_LENGTH:g}] m"
        )
    return parsed, free, half


def _outputs(
    value: object, given: bool, scenarios: Sequence[Scenario], random: bool = False
) -> tuple[str, ...]:
    """The engine names of ``study.outputs`` (``"all"``, or a list of file names);
    ``random``: the file has a ``[study.random]`` table."""
    items = value if isinstance(value, list) else [value]
    if items == ["all"] or (random and not given):
        items = [o for o in FILE_OUTPUTS if o != "random" or random]
    if not items:
        raise UserError(f"study.outputs is empty; accepted: {', '.join(map(repr, FILE_OUTPUTS))}")
    names = tuple(as_string(o, f"study.outputs[{j}]", FILE_OUTPUTS) for j, o in enumerate(items))
    if len(set(names)) != len(names):
        raise UserError(f"study.outputs = {value!r} repeats an output")
    no_damper = not any(s.track.has_dampers for s in scenarios)
    if "damper" in names and no_damper and not given:
        names = tuple(o for o in names if o != "damper")  # default "all": none to draw
    if "damper" in names and no_damper:
        raise UserError(
            "study.outputs asks for 'damper' but no track of the grid has a damper; set "
            "track.damper (e.g. 'reference') or drop 'damper' from study.outputs"
        )
    if ("random" in names) != random:
        raise UserError(
            "study.outputs lists 'random' but there is no [study.random] table; add one (see "
            "'trackdecay init')"
            if not random
            else "study has a [study.random] table but study.outputs does not list 'random'; "
            "add it, or drop the table"
        )
    engine = {FILE_NAMES.get(o, o): o for o in OUTPUTS}
    return tuple(engine[n] for n in names)


def parse_study(
    table: Mapping[str, Any], scenarios: Sequence[Scenario]
) -> tuple[str, StudySettings]:
    """The study's name and settings from its ``[study]`` table.

    Parameters
    ----------
    table : mapping
        The ``[study]`` table as read (keys already checked against :data:`STUDY_KEYS`).
    scenarios : sequence of Scenario
        The grid (``damper`` needs a track with a damper).

    Returns
    -------
    name : str
    settings : StudySettings
    """
    merged = {**study_defaults(), **table}
    name = as_string(merged["name"], "study.name")
    outputs = _outputs(merged["outputs"], "outputs" in table, scenarios, "random" in table)
    random = parse_random(table["random"], scenarios) if "random" in table else None
    method = as_string(merged["method"], "study.method", METHODS)
    low, high, step = _frequency_range(merged["frequency"], "study.frequency")
    n_freq = sweep_size(low, high, step)
    needs = [FILE_NAMES.get(o, o) for o in OUTPUTS if o in outputs and o in FEATURE_OUTPUTS]
    if needs and n_freq < MIN_FEATURE_FREQUENCIES:
        raise UserError(
            f"study.frequency.step = {shown(step)} Hz is "
            f"too coarse for {' and '.join(needs)}: {n_freq} frequencies cannot resolve the "
            f"resonances; at least {MIN_FEATURE_FREQUENCIES} are needed (step <= "
            f"{(high - low) / (MIN_FEATURE_FREQUENCIES - 1):.3g} Hz)"
        )
    tdr_bands, points, extent = _tdr(merged["tdr"], "study.tdr")
    wave_frequencies, free, half = _waves(merged["waves"], "study.waves")
    positions = _positions(merged["positions"], "study.positions")
    try:
        settings = StudySettings(
            frequency=(low, high, step),
            band_min=tdr_bands[0],
            band_max=tdr_bands[1],
            positions=positions,
            points_per_band=points,
            partition_extent_bays=extent,
            method=None if method == "auto" else method,  # type: ignore[arg-type]
            wave_frequencies=wave_frequencies,
            free_wave_frequency=free,
            wave_half_length=half,
            outputs=outputs,
            random=random,
        )
    except ValueError as exc:  # the engine's own checks, should the file's have missed one
        raise UserError(f"study: {exc}") from None
    return name, settings


#: Outputs that evaluate the supports over the receptance sweep.
_SWEEP_OUTPUTS = ("receptance", "main_frequencies", "regimes", "propagation", "support_stiffness")


def evaluated_spans(settings: StudySettings) -> list[tuple[float, float, str]]:
    """The frequency spans [Hz] at which a study evaluates the supports, each with the
    settings that ask for it: the receptance sweep, the TDR bands' edges, the snapshots."""
    from trackdecay.bands import third_octave_bands

    spans = []
    if any(o in settings.outputs for o in _SWEEP_OUTPUTS):
        fmin, fmax, _ = settings.frequency
        spans.append((fmin, fmax, "study.frequency"))
    if "tdr" in settings.outputs:
        bands = third_octave_bands(
            settings.band_min,
            settings.band_max,
            settings.band_base,  # type: ignore[arg-type]
        )
        spans.append((float(bands.lower[0]), float(bands.upper[-1]), "study.tdr band edges"))
    if "waves" in settings.outputs and settings.wave_frequencies:
        waves = settings.wave_frequencies
        spans.append((min(waves), max(waves), "study.waves.frequencies"))
    return spans


def study_to_table(name: str, settings: StudySettings) -> dict[str, Any]:
    """Plain data of a ``[study]`` table that :func:`parse_study` turns back into ``settings``."""
    fmin, fmax, step = settings.frequency
    random = {"random": random_to_table(settings.random)} if settings.random is not None else {}
    return {
        "name": name,
        "outputs": [FILE_NAMES.get(o, o) for o in settings.outputs],
        "positions": list(settings.positions),
        "frequency": {"min": fmin, "max": fmax, "step": step},
        "method": settings.method or "auto",
        "tdr": {
            "min": settings.band_min,
            "max": settings.band_max,
            "points_per_band": settings.points_per_band,
            "extent_bays": settings.partition_extent_bays,
        },
        "waves": {
            "frequencies": list(settings.wave_frequencies),
            "free_frequency": settings.free_wave_frequency,
            "half_length": settings.wave_half_length,
        },
        **random,
    }
