"""A study's result as plain numpy arrays: the variables of its xarray Dataset, without
xarray (layer 3).

:func:`trackdecay.study.engine.compute_arrays` returns a :class:`StudyArrays`, and
:func:`~trackdecay.study.compute_study` turns it into the Dataset
(:meth:`StudyArrays.to_dataset`). ``trackdecay run`` keeps a scenario in this form from the
engine (on a worker) to its cache file (:mod:`trackdecay.io.cache`) and into the grid's one
Dataset: building an xarray Dataset per scenario cost more than some of its outputs.

The arrays are those the Dataset holds, in its order (coordinates first, as
``Dataset.coords``, then ``Dataset.data_vars``): :meth:`StudyArrays.from_items` takes the
variables as :class:`xarray.Dataset` takes them (``(dims, values, attrs)`` tuples, a list
for a dimension coordinate) and converts each as xarray does (``numpy.asarray``; a test
checks that the cache file of either is the same, byte for byte).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["ArrayVariable", "StudyArrays"]


class ArrayVariable(NamedTuple):
    """One variable: its dims, values and attributes."""

    dims: tuple[str, ...]
    values: np.ndarray
    attrs: dict[str, Any]


def _variable(name: str, item: Any) -> ArrayVariable:
    """A variable given as :class:`xarray.Dataset` takes it: ``(dims, values[, attrs])`` or
    the values of the dimension coordinate ``name``."""
    if isinstance(item, tuple):
        dims, values, *rest = item
        attrs = rest[0] if rest else {}
        dims = (dims,) if isinstance(dims, str) else tuple(dims)
    else:
        dims, values, attrs = (name,), item, {}
    return ArrayVariable(tuple(str(d) for d in dims), np.asarray(values), dict(attrs))


@dataclass(frozen=True)
class StudyArrays:
    """The coordinates, data variables and attributes of a study's Dataset (module docstring).

    Attributes
    ----------
    coords, data : dict of str to ArrayVariable
        In the Dataset's order.
    attrs : dict
    """

    coords: dict[str, ArrayVariable]
    data: dict[str, ArrayVariable]
    attrs: dict[str, Any]

    @classmethod
    def from_items(
        cls, data: Mapping[str, Any], coords: Mapping[str, Any], attrs: Mapping[str, Any]
    ) -> StudyArrays:
        """The arrays of ``xarray.Dataset(data, coords=coords, attrs=attrs)``."""
        return cls(
            {str(n): _variable(str(n), v) for n, v in coords.items()},
            {str(n): _variable(str(n), v) for n, v in data.items()},
            dict(attrs),
        )

    @classmethod
    def from_dataset(cls, ds: xr.Dataset) -> StudyArrays:
        """The arrays of a Dataset (its values read into memory)."""
        every = ds.variables  # Variable objects: no DataArray is built

        def one(name: Any) -> ArrayVariable:
            var = every[name]
            return ArrayVariable(
                tuple(str(d) for d in var.dims), np.asarray(var.values), dict(var.attrs)
            )

        return cls(
            {str(n): one(n) for n in ds.coords},
            {str(n): one(n) for n in ds.data_vars},
            dict(ds.attrs),
        )

    @property
    def variables(self) -> dict[str, ArrayVariable]:
        """Coordinates, then data variables."""
        return {**self.coords, **self.data}

    @property
    def sizes(self) -> dict[str, int]:
        """The length of every dim."""
        sizes: dict[str, int] = {}
        for var in self.variables.values():
            sizes.update(zip(var.dims, var.values.shape, strict=True))
        return sizes

    def __getitem__(self, name: str) -> ArrayVariable:
        return self.variables[name]

    def to_dataset(self) -> xr.Dataset:
        """The xarray Dataset of these arrays."""
        import xarray as xr

        return xr.Dataset(
            {n: tuple(v) for n, v in self.data.items()},
            coords={n: tuple(v) for n, v in self.coords.items()},
            attrs=self.attrs,
        )
