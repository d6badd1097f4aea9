"""Measured transfer functions and spectra from CSV files (layer 3).

The file formats of ``trackdecay en15461``: long-form CSV, one row per position and frequency
line, lines starting with ``#`` ignored, a UTF-8 byte-order mark accepted, with one of the
headers

    position_m,frequency_hz,real,imag    narrow-band transfer function (mobility, receptance
                                         or accelerance: only ratios matter)
    position_m,band_hz,level             one-third-octave band magnitude (linear, > 0)

positions [m] measured from the response point, starting at 0 and increasing, the same
frequency axis at every position; a rail vibration spectrum ``band_hz,level_db``; and a
roughness spectrum ``wavelength_mm,level_db`` (:func:`read_roughness`).
Every problem raises :class:`~trackdecay.errors.UserError` naming the file, the line and the
column.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from trackdecay.errors import UserError

if TYPE_CHECKING:
    from trackdecay.noise.pass_by import RoughnessSpectrum

ROUGHNESS_HEADER = ("wavelength_mm", "level_db")

__all__ = [
    "BAND_HEADER",
    "NARROW_HEADER",
    "ROUGHNESS_HEADER",
    "Measurement",
    "csv_number",
    "csv_rows",
    "read_measurement",
    "read_rail_spectrum",
    "read_roughness",
]

NARROW_HEADER = ("position_m", "frequency_hz", "real", "imag")
BAND_HEADER = ("position_m", "band_hz", "level")
#: Farthest measurement position accepted [m]; beyond it the positions are not in metres.
MAX_POSITION = 250.0


@dataclass(frozen=True)
class Measurement:
    """Transfer functions read from a CSV file."""

    kind: str
    """``"narrow"`` (complex lines) or ``"band"`` (band magnitudes)."""
    positions: NDArray[np.float64]
    """Distances from the response point [m], shape (n_pos,)."""
    axis: NDArray[np.float64]
    """Frequency lines or nominal bands [Hz], shape (n_axis,)."""
    values: NDArray[Any]
    """Complex lines or real band magnitudes, shape (n_axis, n_pos)."""


def csv_number(text: str, column: str, line: int, path: str) -> float:
    """A finite number from a CSV cell; else an error naming the file, line and column."""
    try:
        value = float(text)
    except ValueError:
        raise UserError(
            f"{path}, line {line}: {text.strip()!r} in column {column} is not a number"
        ) from None
    if not math.isfinite(value):
        raise UserError(f"{path}, line {line}: {column} is {text.strip()} (NaN or infinite)")
    return value


def csv_rows(path: str) -> Iterable[tuple[int, list[str]]]:
    """Non-blank, non-comment rows of a CSV file with their line numbers."""
    try:
        with open(path, encoding="utf-8-sig", newline="") as handle:
            text = handle.read()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise UserError(f"cannot read {path}: {reason}") from None
    reader = csv.reader(text.splitlines())
    for row in reader:
        line = reader.line_num
        if not row or all(not cell.strip() for cell in row) or row[0].lstrip().startswith("#"):
            continue
        yield line, row


def _header(path: str, row: list[str], choices: Sequence[Sequence[str]]) -> list[str]:
    names = [cell.strip() for cell in row]
    expected = " or ".join(",".join(c) for c in choices)
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise UserError(f"{path}: column {dup[0]} appears twice in the header")
    for choice in choices:
        if set(names) == set(choice):
            return names
    known = set().union(*map(set, choices))
    unknown = [n for n in names if n not in known]
    if unknown:
        raise UserError(f"{path}: unknown column {unknown[0]!r}; expected the header {expected}")
    best = max(choices, key=lambda c: len(set(c) & set(names)))
    missing = [c for c in best if c not in names]
    raise UserError(f"{path}: missing column {', '.join(missing)}; expected the header {expected}")


def read_measurement(path: str) -> Measurement:
    """Parse and check a measurement CSV (see the module docstring).

    Parameters
    ----------
    path : str

    Returns
    -------
    Measurement
        ``values`` shape (n_axis, n_pos): complex lines or real band magnitudes.

    Raises
    ------
    UserError
        Naming the file, the line and what is wrong.
    """
    rows = iter(csv_rows(path))
    first = next(rows, None)
    if first is None:
        raise UserError(f"{path}: empty file; expected the header {','.join(NARROW_HEADER)}")
    names = _header(path, first[1], (NARROW_HEADER, BAND_HEADER))
    kind = "narrow" if "frequency_hz" in names else "band"
    axis_name = "frequency_hz" if kind == "narrow" else "band_hz"
    col = {n: i for i, n in enumerate(names)}

    positions: list[float] = []
    axes: list[list[float]] = []
    values: list[list[complex]] = []
    starts: list[int] = []
    for line, row in rows:
        if len(row) != len(names):
            raise UserError(f"{path}, line {line}: {len(row)} fields, the header has {len(names)}")
        num = {n: csv_number(row[i], n, line, path) for n, i in col.items()}
        x, a = num["position_m"], num[axis_name]
        if x < 0:
            raise UserError(
                f"{path}, line {line}: position {x:g} m is negative; positions are distances "
                "from the response point"
            )
        if a < 0 or (kind == "band" and a <= 0):
            raise UserError(f"{path}, line {line}: {axis_name} must be > 0, got {a:g}")
        if kind == "narrow":
            value = complex(num["real"], num["imag"])
            if value == 0 and a > 0:
                raise UserError(
                    f"{path}, line {line}: the transfer function is 0 at {a:g} Hz, position "
                    f"{x:g} m (magnitudes must be > 0)"
                )
        else:
            value = complex(num["level"])
            if num["level"] <= 0:
                raise UserError(
                    f"{path}, line {line}: level must be a linear band magnitude > 0, got "
                    f"{num['level']:g}"
                )
        if not positions or x > positions[-1]:
            positions.append(x)
            axes.append([a])
            values.append([value])
            starts.append(line)
            continue
        if x < positions[-1]:
            raise UserError(
                f"{path}, line {line}: positions must be sorted in increasing order; "
                f"{x:g} m comes after {positions[-1]:g} m"
            )
        block = axes[-1]
        if a <= block[-1]:
            if a == block[0]:
                raise UserError(
                    f"{path}, line {line}: duplicate position {x:g} m (its data start "
                    f"again; first on line {starts[-1]})"
                )
            raise UserError(
                f"{path}, line {line}: {axis_name} must increase within a position; "
                f"{a:g} follows {block[-1]:g} at {x:g} m"
            )
        block.append(a)
        values[-1].append(value)
    if not positions:
        raise UserError(f"{path}: no data rows after the header")
    if positions[0] != 0:
        raise UserError(
            f"{path}: position 0 m (the response point) is missing; positions are distances "
            f"from it and start at {positions[0]:g} m here"
        )
    if len(positions) < 2:
        raise UserError(f"{path}: only position 0 m is given; at least two positions are needed")
    if max(positions) > MAX_POSITION:
        raise UserError(
            f"{path}: position {max(positions):g} m is beyond {MAX_POSITION:g} m; positions "
            "are distances in m from the response point (mm values?)"
        )
    reference = np.asarray(axes[0])
    for x, block in zip(positions[1:], axes[1:], strict=True):
        here = np.asarray(block)
        if here.size != reference.size or not np.allclose(here, reference, rtol=1e-9, atol=0):
            raise UserError(
                f"{path}: the {axis_name} axis at position {x:g} m ({here.size} values, "
                f"{here[0]:g}-{here[-1]:g}) differs from that at 0 m ({reference.size} "
                f"values, {reference[0]:g}-{reference[-1]:g})"
            )
    data = np.array(values).T
    if kind == "band":
        data = data.real.astype(np.float64)
    return Measurement(kind, np.asarray(positions), reference, data)


def read_rail_spectrum(path: str, bands: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rail vibration level [dB] per band from a CSV ``band_hz,level_db``.

    Parameters
    ----------
    path : str
    bands : ndarray of float, shape (n_band,)
        Nominal bands [Hz] that must all be present.

    Returns
    -------
    ndarray of float, shape (n_band,)
        Level [dB] of each band of ``bands``.
    """
    rows = iter(csv_rows(path))
    first = next(rows, None)
    if first is None:
        raise UserError(f"{path}: empty file; expected the header band_hz,level_db")
    names = _header(path, first[1], (("band_hz", "level_db"),))
    col = {n: i for i, n in enumerate(names)}
    table: dict[float, float] = {}
    for line, row in rows:
        if len(row) != len(names):
            raise UserError(f"{path}, line {line}: {len(row)} fields, the header has 2")
        band = csv_number(row[col["band_hz"]], "band_hz", line, path)
        table[band] = csv_number(row[col["level_db"]], "level_db", line, path)
    missing = [b for b in bands if float(b) not in table]
    if missing:
        raise UserError(f"{path}: no level for the {missing[0]:g} Hz band")
    return np.array([table[float(b)] for b in bands])


def read_roughness(path: str, what: str) -> RoughnessSpectrum:
    """A roughness spectrum from a CSV ``wavelength_mm,level_db`` [dB re 1 um] (the EN 15610
    one-third-octave form); ``what`` names it in messages (an option or a key)."""
    from pathlib import Path

    from trackdecay.noise.pass_by import RoughnessSpectrum

    rows = ((line, [c.strip() for c in row]) for line, row in csv_rows(path))
    first = next(rows, None)
    header = ",".join(ROUGHNESS_HEADER)
    if first is None or set(first[1]) != set(ROUGHNESS_HEADER):
        got = "an empty file" if first is None else ",".join(first[1])
        raise UserError(f"{what} {path}: expected the header {header}, got {got}")
    col = {n: i for i, n in enumerate(first[1])}
    lam, level = [], []
    for line, row in rows:
        if len(row) != 2:
            raise UserError(f"{path}, line {line}: {len(row)} fields, the header has 2")
        lam.append(csv_number(row[col["wavelength_mm"]], "wavelength_mm", line, path) / 1000)
        level.append(csv_number(row[col["level_db"]], "level_db", line, path))
    try:
        return RoughnessSpectrum(np.array(lam), np.array(level), label=Path(path).name)
    except ValueError as exc:
        raise UserError(f"{what} {path}: {exc}") from None
