"""``exp(-gamma_m d)`` of the wave basis for sets of distances, each distinct one once.

Every exponential of the wave basis (:mod:`trackdecay.periodic`) is ``exp(-gamma_m d)`` with
``d >= 0`` and ``gamma = [beta1, i beta2]`` (frequency last): the distances between a cell's
attachments and ports recur at every point asked for, so a cell keeps them in a
:class:`_DecayTable` and the field, partition and point-response evaluations look them up.
Distances are keyed to 1e-12 m; one that is the sum of two at hand is their product.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class _DecayTable:
    """``exp(-gamma_m d)`` for a set of distances, kept for reuse (frequency last)."""

    keys: NDArray[np.int64]
    """Distinct distances in units of 1e-12 m, ascending, shape (n_d,)."""
    values: ComplexArray
    """Shape (n_d, 2, n_freq)."""


def _distance_keys(distances: FloatArray) -> NDArray[np.int64]:
    return np.asarray(np.round(distances * 1e12).astype(np.int64))


def _decays(
    gamma: ComplexArray,
    distances: ArrayLike,
    known: _DecayTable | None = None,
    extra: dict[int, ComplexArray] | None = None,
) -> ComplexArray:
    """``exp(-gamma_m d)`` for a list of distances, each distinct one (to 1e-12 m) once, and
    none that ``known`` (or ``extra``: key of :func:`_distance_keys` -> value (2, n_freq))
    already holds.

    Of a few distances (at most 8) each is looked up in turn, and one that is the sum of
    two already at hand (held or computed here) is their product, as in
    :func:`_decay_table`: an exponential only for a distance that is neither.

    Parameters
    ----------
    gamma : ndarray of complex, shape (2, n_freq)
    distances : array_like, any shape ``s`` [m], >= 0
    known : _DecayTable, optional
    extra : dict, optional

    Returns
    -------
    ndarray of complex, shape (*s, 2, n_freq)
    """
    d = np.asarray(distances, dtype=np.float64)
    flat = d.ravel()
    key = _distance_keys(flat)
    if key.size <= 8:
        return _few_decays(gamma, d, key.tolist(), known, extra)
    uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    found = np.zeros(uniq.size, dtype=bool)
    at = np.zeros(uniq.size, dtype=np.intp)
    if known is not None and known.keys.size:
        at = np.minimum(np.searchsorted(known.keys, uniq), known.keys.size - 1)
        found = known.keys[at] == uniq
    if uniq.size > 8:  # many distances: one vectorised exponential, then a gather
        table = np.exp(-flat[first][:, None, None] * gamma[None])
        if found.any():
            table[found] = known.values[at[found]]  # type: ignore[union-attr]
        return np.asarray(table[inverse].reshape(*d.shape, *gamma.shape), np.complex128)
    out = np.empty((d.size, *gamma.shape), dtype=np.complex128)
    for u in range(uniq.size):  # one exponential per distinct distance, none if known
        if found[u]:
            value = known.values[at[u]]  # type: ignore[union-attr]
        elif uniq[u] == 0:
            value = np.ones(gamma.shape, dtype=np.complex128)
        else:
            value = np.exp(-flat[first[u]] * gamma)
        out[inverse == u] = value
    return out.reshape(*d.shape, *gamma.shape)


def _few_decays(
    gamma: ComplexArray,
    d: FloatArray,
    keys: list[int],
    known: _DecayTable | None,
    extra: dict[int, ComplexArray] | None,
) -> ComplexArray:
    """:func:`_decays` of a few distinct distances ``d`` with keys ``keys``."""
    held: dict[int, ComplexArray] = {}  # values at hand: known, extra, computed here
    if known is not None:
        held.update(zip(known.keys.tolist(), known.values, strict=True))
    if extra:
        held.update(extra)
    out = np.empty((len(keys), *gamma.shape), dtype=np.complex128)
    done: dict[int, int] = {}  # key -> first row of out that holds it
    for row, key in enumerate(keys):
        if key in done:
            out[row] = out[done[key]]
        elif key in held:
            out[row] = held[key]
        elif key == 0:
            out[row] = 1
        else:
            part = next((k for k in held if k and key - k in held), None)
            if part is None:
                np.exp(-float(d.flat[row]) * gamma, out=out[row])
            else:
                np.multiply(held[part], held[key - part], out=out[row])
            held[key] = out[row]
        done.setdefault(key, row)
    return out.reshape(*d.shape, *gamma.shape)


def _decay_table(gamma: ComplexArray, distances: FloatArray) -> _DecayTable:
    """The :class:`_DecayTable` of some distances [m].

    A distance that is the sum of two others computed by the exponential (to the 1e-12 m of
    the keys, e.g. the period of a cell with an attachment at mid-bay) is their product: one
    complex exponential fewer, two roundings at most.
    """
    keys = np.unique(_distance_keys(np.asarray(distances, dtype=np.float64)))
    values = np.empty((keys.size, *gamma.shape), dtype=np.complex128)
    direct: dict[int, int] = {}  # key -> row, for the keys computed by the exponential
    for i, key in enumerate(keys.tolist()):
        if key == 0:
            values[i] = 1
            continue
        part = next((k for k in direct if key - k in direct), None)
        if part is None:
            values[i] = np.exp(-(key * 1e-12) * gamma)
            direct[key] = i
        else:
            np.multiply(values[direct[part]], values[direct[key - part]], out=values[i])
    return _DecayTable(keys, values)
