"""The vehicle, track and roughness of a pass-by change (layer 3): one parser for the
``[design.pass_by]`` table of a study file and the options of ``trackdecay noise``,
``trackdecay en15461`` and ``trackdecay design``.

::

    [design.pass_by]                 # every key optional; the defaults of pass_by_change
    speed = "130 km/h"               # (0, 540] km/h
    track_class = "M/M"              # Table G-3: M/S, M/M, M/H, B/S, B/M, B/H, W, D
    wheel_diameter = "920 mm"        # 680, 840, 920 or 1200 mm
    wheel_load = "50 kN"             # 25, 50, 100 kN (wheels > 800 mm), else 50 kN
    rail_roughness = "M"             # E, M or a CSV wavelength_mm,level_db
    wheel_roughness = "n"            # c, k, n or a CSV wavelength_mm,level_db
    roughness = "combined.csv"       # measured wheel + rail roughness (replaces both)
    rail_share = 1.0                 # (0, 1], or one per design band
    axles_per_metre = 0.2
    superstructure = false
    interpolation = "energy"         # or "level"
    a_weighted_over = "all"          # or "treated"

:func:`parse_pass_by` checks the values one by one (naming the key, or the command-line
option), :func:`build_pass_by` makes the :class:`~trackdecay.noise.PassBySettings` and names
whatever its own checks refuse in the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from trackdecay.config.quantities import LENGTH, Kind, check_keys, parse_quantity, shown
from trackdecay.errors import UserError
from trackdecay.io.measurements import ROUGHNESS_HEADER, read_roughness

if TYPE_CHECKING:
    from trackdecay.noise.pass_by import PassBySettings

#: The keys of ``[design.pass_by]`` and the fields of PassBySettings.
KEYS = (
    "speed",
    "track_class",
    "wheel_diameter",
    "wheel_load",
    "rail_roughness",
    "wheel_roughness",
    "roughness",
    "rail_share",
    "axles_per_metre",
    "superstructure",
    "interpolation",
    "a_weighted_over",
)
#: The command-line option of each key.
FLAGS = {
    "speed": "--speed",
    "track_class": "--track",
    "wheel_diameter": "--wheel",
    "wheel_load": "--wheel-load",
    "rail_roughness": "--rail-roughness",
    "wheel_roughness": "--wheel-roughness",
    "roughness": "--roughness",
    "rail_share": "--rail-share",
    "axles_per_metre": "--axles-per-metre",
    "superstructure": "--superstructure",
    "interpolation": "--interpolation",
    "a_weighted_over": "--over",
}
#: The argparse destination of each key (``args.<dest>``).
DESTINATIONS = {
    "speed": "speed",
    "track_class": "track",
    "wheel_diameter": "wheel",
    "wheel_load": "wheel_load",
    "rail_roughness": "rail_roughness",
    "wheel_roughness": "wheel_roughness",
    "roughness": "roughness",
    "rail_share": "rail_share",
    "axles_per_metre": "axles_per_metre",
    "superstructure": "superstructure",
    "interpolation": "interpolation",
    "a_weighted_over": "over",
}


def _speed_kind() -> Kind:
    from trackdecay.noise.pass_by import MAX_SPEED

    return Kind("m/s", "speed", '"130 km/h"', 0.0, MAX_SPEED)


FORCE = Kind("N", "force", '"50 kN"')


def name_of(key: str, where: str | None) -> str:
    """How messages name ``key``: ``<where>.<key>``, or its option when ``where`` is None."""
    return FLAGS[key] if where is None else f"{where}.{key}"


def _said(key: str, value: str, where: str | None) -> str:
    return f"{FLAGS[key]} {value}" if where is None else f"{where}.{key} = {value}"


def _path(value: object, base: Path) -> Path:
    path = Path(str(value))
    return path if path.is_absolute() else base / path


def _roughness(
    key: str, value: object, where: str | None, base: Path, codes: tuple[str, ...]
) -> Any:
    if not isinstance(value, str) or not value.strip():
        raise UserError(
            f"{_said(key, shown(value), where)} is not accepted; accepted: "
            f"{', '.join(codes)} or a CSV {','.join(ROUGHNESS_HEADER)}"
        )
    if value in codes:
        return value
    path = _path(value, base)
    if path.is_file():
        return read_roughness(str(path), name_of(key, where))
    raise UserError(
        f"{_said(key, repr(value), where)} is neither a class nor a file; accepted: "
        f"{', '.join(codes)} or a CSV {','.join(ROUGHNESS_HEADER)}"
    )


def _number(key: str, value: object, where: str | None, low: float, high: float) -> float:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        number = float(value)
        if math.isfinite(number) and low < number <= high:
            return number
        text = f"{number:g}"
    else:
        text = shown(value)
    unit = " per m" if key == "axles_per_metre" else ""
    raise UserError(
        f"{_said(key, text, where)} is out of range; accepted: ({low:g}, {high:g}]{unit}"
    )


def parse_pass_by(
    values: Mapping[str, Any], where: str | None = None, base: Path = Path()
) -> dict[str, Any]:
    """Check the given values and convert them to the fields of ``PassBySettings``.

    Parameters
    ----------
    values : mapping
        Keys of :data:`KEYS`: quantities as numbers (SI) or strings with units, class codes,
        file paths (relative to ``base``).
    where : str or None
        The table (``"design.pass_by"``) the values come from, or ``None``: command-line
        options (messages name :data:`FLAGS`).
    base : Path
        Folder relative file paths are taken from.

    Returns
    -------
    dict
        The fields given, converted (quantities in SI units, roughness files read).
    """
    from trackdecay.noise import cnossos_tables as tables
    from trackdecay.noise.pass_by import A_WEIGHTED_OVER, track_class_code
    from trackdecay.noise.rolling import INTERPOLATIONS

    if where is not None:
        check_keys(values, KEYS, where)
    out: dict[str, Any] = {}
    for key, value in values.items():
        name = name_of(key, where)
        if key == "speed":
            out[key] = parse_quantity(value, name, _speed_kind())
        elif key == "wheel_diameter":
            out[key] = parse_quantity(value, name, LENGTH)
        elif key == "wheel_load":
            out[key] = parse_quantity(value, name, FORCE)
        elif key == "track_class":
            try:
                out[key] = track_class_code(str(value))
            except ValueError as exc:
                raise UserError(f"{name}: {exc}") from None
        elif key == "rail_roughness":
            out[key] = _roughness(key, value, where, base, tables.RAIL_ROUGHNESS.codes)
        elif key == "wheel_roughness":
            out[key] = _roughness(key, value, where, base, tables.WHEEL_ROUGHNESS.codes)
        elif key == "roughness":
            if not isinstance(value, str) or not _path(value, base).is_file():
                raise UserError(
                    f"{_said(key, shown(value), where)} is not a file; accepted: a CSV "
                    f"{','.join(ROUGHNESS_HEADER)}"
                )
            out[key] = read_roughness(str(_path(value, base)), name)
        elif key == "rail_share":
            if isinstance(value, list):
                if not value:
                    raise UserError(f"{name} = [] must give a number or one per design band")
                shares = []
                for j, v in enumerate(value):
                    number = isinstance(v, (int, float)) and not isinstance(v, bool)
                    if not number or not (math.isfinite(v) and 0 < v <= 1):
                        raise UserError(
                            f"{name}[{j}] = {shown(v)} is out of range; accepted: (0, 1]"
                        )
                    shares.append(float(v))
                out[key] = tuple(shares)
            else:
                out[key] = _number(key, value, where, 0.0, 1.0)
        elif key == "axles_per_metre":
            out[key] = _number(key, value, where, 0.0, 10.0)
        elif key == "superstructure":
            if not isinstance(value, bool):
                raise UserError(f"{_said(key, shown(value), where)} must be true or false")
            out[key] = value
        else:
            choices = INTERPOLATIONS if key == "interpolation" else A_WEIGHTED_OVER
            if value not in choices:
                raise UserError(
                    f"{_said(key, shown(value), where)} is not accepted; accepted: "
                    f"{', '.join(map(repr, choices))}"
                )
            out[key] = value
    return out


def build_pass_by(fields: Mapping[str, Any], names: Mapping[str, str | None]) -> PassBySettings:
    """``PassBySettings(**fields)``; a refusal becomes a ``UserError`` naming the key as
    ``names[key]`` gives its source (a table name, or ``None``: the option).

    Returns
    -------
    PassBySettings
    """
    from trackdecay.noise.pass_by import PassBySettings

    try:
        return PassBySettings(**fields)
    except ValueError as exc:
        message = str(exc)
        for key in KEYS:
            if message.startswith(f"{key} ="):
                where = names.get(key)
                prefix = FLAGS[key] if where is None else f"{where}.{key} ="
                message = prefix + message[len(f"{key} =") :]
                break
        raise UserError(message) from None


def cli_values(args: Any) -> dict[str, Any]:
    """The pass-by options given on the command line (those not ``None``)."""
    out = {}
    for key, dest in DESTINATIONS.items():
        value = getattr(args, dest, None)
        if value is not None:
            out[key] = value
    return out
