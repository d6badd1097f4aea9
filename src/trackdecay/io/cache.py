"""The per-scenario cache files of ``trackdecay run``: a Dataset (or its
:class:`~trackdecay.study.arrays.StudyArrays`) as an uncompressed ``.npz`` (layer 3).

NetCDF is the format of the results a user reads; the cache is read back only by the
runner, and an ``.npz`` archive is written and read about 50 times faster than a NetCDF file
of the same small Dataset. One archive holds every coordinate and data variable as a plain
array (complex kept complex, text as fixed-width unicode; no pickled objects), and a JSON
header with the dims, the attributes and the key the file was written for:
:func:`load_cache` returns ``None`` (recompute) for a file that is damaged (the archive's
CRC of each member), was written by another layout, or holds the result of another key
(files swapped or copied by hand). A file is read back as a
:class:`~trackdecay.study.arrays.StudyArrays` (no xarray Dataset is built per scenario).
"""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from trackdecay.study.arrays import ArrayVariable, StudyArrays

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["CACHE_FORMAT", "SUFFIX", "dump_cache", "load_cache", "sha256_of"]

#: Layout of the archive; a file of another layout is not read.
CACHE_FORMAT = 1
#: File suffix of a cache file.
SUFFIX = ".npz"
_HEADER = "header"


def sha256_of(data: bytes) -> str:
    """Hex SHA-256 of ``data`` (the checksums of the run manifest)."""
    return hashlib.sha256(data).hexdigest()


def _plain(value: Any) -> Any:
    """An attribute as JSON data; arrays and numpy scalars tagged so they come back as such."""
    if isinstance(value, np.ndarray):
        return {"__array__": value.tolist(), "dtype": value.dtype.str}
    if isinstance(value, np.generic):
        return {"__scalar__": value.item(), "dtype": value.dtype.str}
    if isinstance(value, (list, tuple)):
        return {"__list__": [_plain(v) for v in value]}
    return value


def _restore(value: Any) -> Any:
    if isinstance(value, dict):
        if "__array__" in value:
            return np.asarray(value["__array__"], dtype=np.dtype(value["dtype"]))
        if "__scalar__" in value:
            return np.dtype(value["dtype"]).type(value["__scalar__"])
        if "__list__" in value:
            return [_restore(v) for v in value["__list__"]]
    return value


def _array(values: np.ndarray) -> tuple[np.ndarray, str]:
    """A plain array for the archive and the dtype to restore (text objects become unicode)."""
    if values.dtype.kind == "O":
        return np.asarray(values.astype(str)), "object"
    return values, ""


def dump_cache(ds: xr.Dataset | StudyArrays, key: str) -> bytes:
    """The cache file of ``ds`` written for ``key``, as bytes (write them atomically).

    Parameters
    ----------
    ds : xarray.Dataset or StudyArrays
        A task's result (:func:`trackdecay.study.engine.compute_arrays`); a Dataset and its
        :meth:`~trackdecay.study.arrays.StudyArrays.from_dataset` give the same bytes.
    key : str
        The task's cache key, stored in the file and checked on reading.

    Returns
    -------
    bytes
    """
    result = ds if isinstance(ds, StudyArrays) else StudyArrays.from_dataset(ds)
    arrays: dict[str, np.ndarray] = {}
    variables: list[dict[str, Any]] = []
    for kind, group in (("coord", result.coords), ("data", result.data)):
        for j, (name, var) in enumerate(group.items()):
            values, restore = _array(var.values)
            label = f"{kind}{j}"
            arrays[label] = values
            variables.append(
                {
                    "kind": kind,
                    "name": str(name),
                    "array": label,
                    "dims": [str(d) for d in var.dims],
                    "attrs": {str(k): _plain(v) for k, v in var.attrs.items()},
                    "restore": restore,
                }
            )
    header = {
        "format": CACHE_FORMAT,
        "key": key,
        "attrs": {str(k): _plain(v) for k, v in result.attrs.items()},
        "variables": variables,
    }
    arrays[_HEADER] = np.asarray(json.dumps(header))
    buffer = io.BytesIO()
    np.savez(buffer, allow_pickle=False, **arrays)
    return buffer.getvalue()


def load_cache(path: str | Path, key: str, checksum: str | None = None) -> StudyArrays | None:
    """The arrays of a cache file, or ``None`` when it cannot be trusted (then recompute).

    Parameters
    ----------
    path : path
    key : str
        The key the file must have been written for.
    checksum : str, optional
        The SHA-256 the run manifest recorded for the file; a file that differs is not read.

    Returns
    -------
    StudyArrays or None
        ``None`` for a missing, damaged, foreign or mismatching file.
    """
    try:
        data = Path(path).read_bytes()
    except OSError:
        return None
    if checksum is not None and sha256_of(data) != checksum:
        return None
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as archive:
            header = json.loads(str(archive[_HEADER][()]))
            if header.get("format") != CACHE_FORMAT or header.get("key") != key:
                return None
            coords: dict[str, ArrayVariable] = {}
            data_vars: dict[str, ArrayVariable] = {}
            for var in header["variables"]:
                values = archive[var["array"]]
                if var["restore"] == "object":
                    values = values.astype(object)
                attrs = {k: _restore(v) for k, v in var["attrs"].items()}
                target = coords if var["kind"] == "coord" else data_vars
                target[var["name"]] = ArrayVariable(tuple(var["dims"]), values, attrs)
            attrs = {k: _restore(v) for k, v in header["attrs"].items()}
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile, EOFError):
        return None
    return StudyArrays(coords, data_vars, attrs)
