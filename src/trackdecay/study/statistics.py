"""Statistics of a Monte Carlo study over its realisations (layer 3, no physics).

:func:`add_statistics` adds, for every variable of realisations (``random_receptance``,
``random_tdr``, over the ``sample`` dim), its mean, standard deviation and the percentiles
:data:`~trackdecay.study.settings.PERCENTILES` (5, 50, 95 %) over the realisations, per
scenario, force bay, position and frequency or band. The receptance's statistics are those
of its modulus ``|alpha|`` [m/N] (a percentile of a complex number means nothing; the
percentiles of ``|alpha|`` in dB are the dB of these). The standard deviation is the
sample one (``ddof = 1``; NaN for a single realisation). Percentiles interpolate linearly
between order statistics (numpy's default).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from trackdecay.study.settings import PERCENTILES

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["STATISTICS", "add_statistics"]

#: The variables of realisations and what their statistics are of.
STATISTICS = {
    "random_receptance": ("|receptance|", "m/N"),
    "random_tdr": ("track decay rate", "dB/m"),
}


def add_statistics(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with ``<name>_mean``, ``<name>_std`` and ``<name>_percentile`` of every
    variable of :data:`STATISTICS` it holds (module docstring).

    Returns
    -------
    xarray.Dataset
        ``<name>_percentile`` has the dim ``percentile`` [%] first, then the variable's dims
        without ``sample``.
    """
    import xarray as xr  # imported here: the command line starts faster

    out = ds.copy()
    for name, (what, units) in STATISTICS.items():
        if name not in ds.data_vars:
            continue
        values = ds[name]
        if np.iscomplexobj(values.values):
            values = abs(values)
        n = values.sizes["sample"]
        out[f"{name}_mean"] = values.mean("sample").assign_attrs(
            units=units, long_name=f"mean of the {what} over {n} realisations"
        )
        std = values.std("sample", ddof=1) if n > 1 else xr.full_like(values.isel(sample=0), np.nan)
        out[f"{name}_std"] = std.drop_vars(
            [c for c in ("sample", "sample_seed") if c in std.coords]
        ).assign_attrs(units=units, long_name=f"standard deviation of the {what} (ddof = 1)")
        axis = values.get_axis_num("sample")
        q = np.percentile(values.values, PERCENTILES, axis=axis)
        dims = ("percentile", *(d for d in values.dims if d != "sample"))
        out[f"{name}_percentile"] = (
            dims,
            q,
            {"units": units, "long_name": f"percentiles of the {what} over the realisations"},
        )
    if any(f"{name}_percentile" in out for name in STATISTICS):
        out = out.assign_coords(percentile=("percentile", np.asarray(PERCENTILES), {"units": "%"}))
    return out
