"""Datasets to and from files: NetCDF, tidy CSV and JSON (layer 3).

NetCDF has no complex type, so a complex variable ``v`` is stored as two float variables
``v_real`` and ``v_imag`` (:func:`split_complex`) and joined again on reading
(:func:`join_complex`). The study's files use :func:`save_dataset` / :func:`load_dataset`;
the single computations of the command line use :func:`write_dataset`; ``trackdecay run``
writes each variable as a tidy table (:func:`tidy_tables`); :func:`write_csv` writes a large
table as ``DataFrame.to_csv`` does, in a fraction of its time (the report's figure data).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from collections.abc import Callable
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from trackdecay.errors import UserError
from trackdecay.io.atomic import FileGroup, atomic_open, atomic_write
from trackdecay.io.formats import FORMATS

if TYPE_CHECKING:  # xarray is imported where it is used: the command line starts faster
    import xarray as xr

__all__ = [
    "FORMATS",
    "join_complex",
    "load_dataset",
    "read_study",
    "save_dataset",
    "split_complex",
    "tidy_tables",
    "write_columns",
    "write_csv",
    "write_dataset",
]


def split_complex(dataset: xr.Dataset) -> xr.Dataset:
    """Each complex variable ``v`` as two float variables ``v_real``, ``v_imag``.

    Parameters
    ----------
    dataset : xarray.Dataset

    Returns
    -------
    xarray.Dataset
        A copy; the split variables keep their attributes and come after the others.
    """
    out = dataset.copy()
    for name in [str(v) for v in dataset.data_vars]:
        var = dataset[name]
        if np.iscomplexobj(var.values):
            out = out.drop_vars([name])
            out[f"{name}_real"] = var.real.assign_attrs(var.attrs)
            out[f"{name}_imag"] = var.imag.assign_attrs(var.attrs)
    return out


def join_complex(dataset: xr.Dataset) -> xr.Dataset:
    """Undo :func:`split_complex`: ``v_real`` and ``v_imag`` become the complex ``v``.

    Returns
    -------
    xarray.Dataset
    """
    ds = dataset
    for name in [str(v) for v in ds.data_vars]:
        if name.endswith("_real") and f"{name[:-5]}_imag" in ds.data_vars:
            base = name[:-5]
            attrs = dict(ds[name].attrs)
            ds[base] = (ds[name] + 1j * ds[f"{base}_imag"]).assign_attrs(attrs)
            ds = ds.drop_vars([name, f"{base}_imag"])
    return ds


def save_dataset(ds: xr.Dataset, path: str | os.PathLike[str]) -> None:
    """Write a study Dataset to NetCDF-4 (h5netcdf), complex variables split.

    Integer coordinates are stored as 32-bit integers. Not atomic by itself: wrap it in
    :func:`~trackdecay.io.atomic.atomic_write`.
    """
    out = split_complex(ds)
    for coord in [str(c) for c in out.coords]:
        if out[coord].dtype.kind == "i" and out[coord].dtype.itemsize > 4:
            out[coord] = out[coord].astype("int32")
    for name in [str(v) for v in out.variables]:
        if out[name].dtype.kind in "US":
            # a string width read from another file (a cached scenario's '<U4' for "soft")
            # would cut longer labels ("cnossos-medium" -> "cnos")
            out[name].encoding.pop("dtype", None)
    write_netcdf(out, path)


def write_netcdf(ds: xr.Dataset, path: str | os.PathLike[str]) -> None:
    """Write ``ds`` to NetCDF-4 with the h5netcdf engine: the file ``to_netcdf(path,
    engine="h5netcdf")`` writes, byte for byte, for a Dataset of numpy arrays.

    Written through xarray's documented store (:meth:`xarray.backends.H5NetCDFStore.open`,
    :meth:`xarray.Dataset.dump_to_store`) with ``lock=False``: ``to_netcdf`` asks Dask which
    scheduler is active to choose its lock and whether to close the file between writes,
    and that question imports ``dask.distributed`` where Dask is installed (a third of a
    second); a Dataset in memory, written by one thread, needs neither (h5py serialises
    its own calls). A Dataset holding Dask arrays goes to ``to_netcdf`` (Dask is imported then
    anyway). Not atomic by itself: wrap it in :func:`~trackdecay.io.atomic.atomic_write`.
    """
    from xarray.backends import H5NetCDFStore

    if any(v.chunks is not None for v in ds.variables.values()):
        ds.to_netcdf(path, engine="h5netcdf")
        return
    unlimited = ds.encoding.get("unlimited_dims")
    store = H5NetCDFStore.open(os.fspath(path), mode="w", lock=False)
    try:
        ds.dump_to_store(
            store, unlimited_dims=[unlimited] if isinstance(unlimited, str) else unlimited
        )
    finally:
        store.close()


def load_dataset(path: str | os.PathLike[str]) -> xr.Dataset:
    """Read a file of :func:`save_dataset` into memory, complex variables joined."""
    import xarray as xr

    return join_complex(xr.load_dataset(path, engine="h5netcdf"))


def read_study(path: str | os.PathLike[str]) -> xr.Dataset:
    """Read a study back: ``data/study.nc`` of a report or ``results.nc`` of ``trackdecay run``.

    Complex variables (stored as ``<name>_real`` / ``<name>_imag``, NetCDF having no complex
    type) are joined again, so ``ds["receptance"]`` is the complex receptance [m/N] as
    :func:`trackdecay.study.compute_study` returned it; the Dataset is read into memory (the
    file is closed). The JSON attributes (``settings``, ``scenarios``, ``choices``, ...)
    stay strings: ``json.loads(ds.attrs["settings"])``.

    Parameters
    ----------
    path : path
        The NetCDF file.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    FileNotFoundError
        When ``path`` is not a file.
    ValueError
        When the file is not a NetCDF-4 file.

    Examples
    --------
    >>> ds = read_study("paper-results/data/study.nc")  # doctest: +SKIP
    >>> ds["tdr"].sel(pad="stiff", dampers="with", position="midspan")  # doctest: +SKIP
    """
    target = os.fspath(path)
    if not os.path.isfile(target):
        raise FileNotFoundError(f"no study file {target!r}")
    try:
        return load_dataset(target)
    except OSError as exc:
        raise ValueError(f"{target!r} is not a NetCDF-4 study file: {exc}") from None


def tidy_tables(ds: xr.Dataset) -> dict[str, Any]:
    """Each data variable as a tidy pandas table: its dims and coordinates, then the value.

    A complex variable gives the columns ``<name>_real`` and ``<name>_imag``; a grid dim
    ``bay`` holding metres is written ``bay_m``.

    Returns
    -------
    dict of str to pandas.DataFrame
        One table per data variable, in the Dataset's order.
    """
    import xarray as xr

    tables = {}
    for name in [str(v) for v in ds.data_vars]:
        da = ds[name]
        frame_ds = split_complex(xr.Dataset({name: da}))
        frame = frame_ds.to_dataframe(dim_order=list(da.dims)).reset_index()
        if "bay" in frame.columns and frame["bay"].dtype.kind == "f":
            frame = frame.rename(columns={"bay": "bay_m"})
        tables[name] = frame
    return tables


def _json_ready(value: Any) -> Any:
    """Plain JSON data: NaN/inf become null, numpy scalars become Python numbers."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return _json_ready(value.tolist())
    if isinstance(value, np.generic):
        return _json_ready(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_dataset(
    dataset: xr.Dataset, output: str, fmt: str, files: FileGroup | None = None
) -> None:
    """Write a Dataset of one computation as tidy CSV, JSON or NetCDF (atomically).

    Parameters
    ----------
    dataset : xarray.Dataset
    output : str
        File name, or ``"-"`` for standard output (CSV and JSON only).
    fmt : {"csv", "json", "netcdf"}
        CSV: one row per point of the variables' common dims, the dims first, then the
        variables (complex ones as ``name_real``, ``name_imag``). JSON: ``attrs``, ``coords``
        and ``data`` (``{"dims", "values", "attrs"}`` per variable), NaN as null. NetCDF:
        the h5netcdf engine, complex values split as for CSV.
    files : FileGroup, optional
        Write the file as one of this group's (it appears with the others, see
        :func:`~trackdecay.io.atomic.atomic_files`).
    """
    data = split_complex(dataset)
    if fmt == "csv":
        frame = data.to_dataframe().reset_index()
        dims = [str(d) for d in data.dims]
        extra = [str(c) for c in data.coords if c not in data.dims]
        names = [str(v) for v in data.data_vars]
        frame = frame[[c for c in [*dims, *extra, *names] if c in frame.columns]]

        _emit(output, lambda handle: write_csv(frame, handle, "%.9g"), files)
    elif fmt == "json":
        payload = {
            "attrs": dict(data.attrs),
            "coords": {
                name: {"dims": list(c.dims), "values": c.values.tolist(), "attrs": dict(c.attrs)}
                for name, c in data.coords.items()
            },
            "data": {
                name: {"dims": list(v.dims), "values": v.values.tolist(), "attrs": dict(v.attrs)}
                for name, v in data.data_vars.items()
            },
        }
        text = json.dumps(_json_ready(payload), indent=1, allow_nan=False)

        def write_json(handle: IO[str]) -> None:
            handle.write(text + "\n")

        _emit(output, write_json, files)
    elif fmt == "netcdf":
        if files is None:
            atomic_write(output, lambda tmp: write_netcdf(data, tmp))
        else:
            files.write(output, lambda tmp: write_netcdf(data, tmp))
    else:
        raise UserError(f"--format {fmt!r} is not accepted; accepted: {', '.join(FORMATS)}")


def write_columns(columns: dict[str, Any], output: str, files: FileGroup | None = None) -> None:
    """Write equal-length 1-D columns as CSV, the text :func:`write_dataset` writes for a
    Dataset of one dim, without importing xarray or pandas (a command that needs only this
    starts faster).

    Parameters
    ----------
    columns : dict of str to array_like, each shape (n,)
        Header name -> values (floats as ``%.9g``, NaN as an empty cell).
    output : str
        File name, or ``"-"`` for standard output.
    files : FileGroup, optional
        As for :func:`write_dataset`.
    """
    names = list(columns)
    arrays = [np.asarray(columns[n]) for n in names]

    def cell(value: Any) -> str:
        if isinstance(value, float):
            return "" if math.isnan(value) else f"{value:.9g}"
        return str(value)

    def write(handle: IO[str]) -> None:
        handle.write(",".join(names) + "\n")
        for row in zip(*(a.tolist() for a in arrays), strict=True):
            handle.write(",".join(cell(v) for v in row) + "\n")

    _emit(output, write, files)


def write_csv(
    frame: Any, path: str | os.PathLike[str] | IO[str], float_format: str = "%.6g"
) -> None:
    """Write a pandas table as CSV, the text of ``frame.to_csv(path, index=False,
    float_format=float_format, lineterminator="\\n")`` byte for byte, several times faster on
    a large table.

    pandas formats every float cell in a Python call of its own; here each column's distinct
    values are formatted once (a tidy table repeats its grid coordinates, and often its
    values across the dims a quantity does not depend on) and the rows are joined as text.
    Floats as ``float_format`` (NaN an empty cell, ``-0.0`` keeps its sign), integers and
    booleans as Python writes them, text quoted as the csv module quotes it (minimal). A
    table with columns of other kinds (dates, complex numbers, ...) is left to pandas.

    Parameters
    ----------
    frame : pandas.DataFrame
        Written without its index.
    path : path or text file
        The file, or an open text file to write to; not atomic by itself (the report writes
        into a temporary folder, the commands through :func:`~trackdecay.io.atomic.atomic_open`).
    float_format : str
        ``%``-format of the float cells.
    """
    columns: list[list[str]] = []
    for k in range(frame.shape[1]):
        cells = _csv_cells(frame.iloc[:, k].to_numpy(), float_format)
        if cells is None:  # a kind left to pandas
            break
        columns.append(cells)
    if not columns or len(columns) < frame.shape[1]:
        frame.to_csv(path, index=False, float_format=float_format, lineterminator="\n")
        return
    header = ",".join(_csv_quoted(str(name)) for name in frame.columns)
    # the rows joined in C (map of str.join), not in a Python loop over the rows
    rows = "\n".join(map(",".join, zip(*columns, strict=True)))
    text = f"{header}\n{rows}\n" if rows else f"{header}\n"
    if isinstance(path, (str, os.PathLike)):
        with open(path, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)
        return
    path.write(text)


def _csv_quoted(text: str) -> str:
    """``text`` as one CSV cell: quoted where the csv module quotes it (QUOTE_MINIMAL)."""
    if text == "":
        return ""
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow([text])
    return buffer.getvalue()[:-1]


def _csv_cells(values: np.ndarray, float_format: str) -> list[str] | None:
    """The cells of one column as text (``None``: a kind :func:`write_csv` leaves to pandas)."""
    import pandas as pd  # type: ignore[import-untyped]

    kind = values.dtype.kind
    if kind not in "fiubOUT":
        return None
    codes, distinct = pd.factorize(values)  # missing values (NaN, None) get code -1
    distinct = np.asarray(distinct).tolist()
    if kind == "f":
        texts = _formatted(float_format, distinct)
    elif kind in "iub":
        texts = list(map(str, distinct))
    elif all(isinstance(v, str) for v in distinct):
        texts = [_csv_quoted(v) for v in distinct]
    else:
        return None  # numbers or other objects in an object column
    cells = np.array([*texts, ""], dtype=object)[codes]
    if kind == "f":
        zero = values == 0  # factorize joins -0.0 and 0.0: each keeps its own sign
        if zero.any():
            negative = np.signbit(values)
            cells[zero & negative] = float_format % -0.0
            cells[zero & ~negative] = float_format % 0.0
    return cells.tolist()


def _formatted(float_format: str, values: list[float]) -> list[str]:
    """``[float_format % v for v in values]``, formatted by one ``%`` over all of them."""
    if "\n" in float_format or not values:
        return [float_format % v for v in values]
    return ("\n".join([float_format] * len(values)) % tuple(values)).split("\n")


def _emit(output: str, writer: Callable[[IO[str]], None], files: FileGroup | None) -> None:
    if output == "-":
        writer(sys.stdout)
    elif files is None:
        with atomic_open(output) as handle:
            writer(handle)
    else:
        with files.open(output) as handle:
            writer(handle)
