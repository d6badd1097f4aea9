"""The grid Dataset stacked with numpy from the scenarios' arrays (what
:func:`xarray.combine_nested` gives in the runner's use of it, in a fraction of its time).

Layer 3, no physics (part of :mod:`trackdecay.runner`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from trackdecay.study.arrays import StudyArrays

if TYPE_CHECKING:  # xarray is imported once the workers compute
    import xarray as xr


def _dataset(result: StudyArrays | xr.Dataset) -> xr.Dataset:
    """A task's result as a Dataset (a cached or computed task is kept as arrays)."""
    return result.to_dataset() if isinstance(result, StudyArrays) else result


def _arrays(result: StudyArrays | xr.Dataset) -> StudyArrays:
    """A task's result as arrays."""
    return result if isinstance(result, StudyArrays) else StudyArrays.from_dataset(result)


def _nest(items: list[xr.Dataset], shape: Sequence[int]) -> Any:
    if not shape:
        return items[0]
    if len(shape) == 1:
        return list(items)
    step = len(items) // shape[0]
    return [_nest(items[i * step : (i + 1) * step], shape[1:]) for i in range(shape[0])]


def _equal(a: Any, b: Any) -> bool:
    """Attribute or coordinate values alike (arrays element by element, NaN equal to NaN)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
            return False
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    return type(a) is type(b) and bool(a == b)


def _common_attrs(every: Sequence[Mapping[Any, Any]]) -> dict[Any, Any]:
    """The attributes every mapping has alike (``combine_attrs="drop_conflicts"``)."""
    first = every[0]
    return {k: v for k, v in first.items() if all(k in o and _equal(v, o[k]) for o in every[1:])}


def _stack_grid(
    pieces: Sequence[StudyArrays], dims: tuple[str, ...], shape: Sequence[int]
) -> xr.Dataset | None:
    """The grid Dataset of the scenarios' arrays (in grid order, each with the grid dims of
    length one), built with numpy: what :func:`xarray.combine_nested` gives of their
    Datasets in the runner's use of it, in a fraction of its time, with one Dataset built
    instead of one per scenario; ``None`` when the pieces do not all have the same layout
    (then combine_nested decides)."""
    import xarray as xr

    first = pieces[0]
    names = list(first.variables)
    grid = dict(zip(dims, shape, strict=True))
    sizes = first.sizes
    if any(list(p.variables) != names for p in pieces) or any(sizes.get(d) != 1 for d in dims):
        return None
    position = np.unravel_index(np.arange(len(pieces)), tuple(shape))
    at = dict(zip(dims, position, strict=True))
    variables: dict[Any, xr.Variable] = {}
    every_variables = [p.variables for p in pieces]
    for name in names:
        every = [v[name] for v in every_variables]
        head = every[0]
        own = [d for d in head.dims if d in grid]
        rest = head.dims[len(own) :]
        if tuple(head.dims[: len(own)]) != tuple(own) or any(d in grid for d in rest):
            return None  # grid dims not leading
        if any(v.dims != head.dims or v.values.shape != head.values.shape for v in every[1:]):
            return None
        if name in first.data and len(own) != len(dims):
            return None  # combine_nested would add the missing grid dims
        values = [v.values for v in every]
        if len({v.dtype.kind for v in values}) != 1:
            return None
        # one piece per combination of the variable's own grid dims; the others must agree
        key = [tuple(int(at[d][j]) for d in own) for j in range(len(pieces))]
        chosen: dict[tuple[int, ...], int] = {}
        for j, k in enumerate(key):
            if k not in chosen:
                chosen[k] = j
            elif not _equal(values[chosen[k]], values[j]):
                return None  # differs along a grid dim it does not have
        ordered = [values[chosen[k]] for k in sorted(chosen)]
        stacked = np.stack(ordered).reshape(
            tuple(grid[d] for d in own) + tuple(head.values.shape[len(own) :])
        )
        attrs = _common_attrs([v.attrs for v in every])
        variables[name] = xr.Variable(head.dims, stacked, attrs)
    coords = {n: variables[n] for n in names if n in first.coords}
    data = {n: variables[n] for n in names if n in first.data}
    return xr.Dataset(data, coords=coords, attrs=_common_attrs([p.attrs for p in pieces]))
