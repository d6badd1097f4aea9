"""The unit Floquet waves inside cell 0 as source tables (wave basis).

Each wave is an incoming free-rail solution plus the waves radiated by the attachments: a
table of source amplitudes ``[x = 0, x = P, p_0, ..., p_(n-1)]`` from which its displacement
at any point of the cell (:func:`_wave_values`) and its local free-wave amplitudes
(:func:`_wave_amplitudes`, what the point response needs at the force) follow.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from trackdecay.periodic.cell import _WaveCell
from trackdecay.periodic.exponentials import _decays, _DecayTable

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.intp]


@dataclass(frozen=True)
class _WaveTables:
    """Unit Floquet waves in the wave basis, each as a field inside cell 0: incoming free
    waves plus the waves radiated by the attachments (frequency last).

    A right wave is normalised at ``x = 0`` (it decays towards ``+x``), a left wave at
    ``x = P`` (it decays towards ``-x``): no wave is large anywhere in the cell, and no
    multiplier enters the field near the force (a small multiplier has only absolute
    accuracy, so ``1 / lambda`` of it none).

    ``w_k(eta) = sum_m a_mk exp(-gamma_m eta) + d_mk exp(-gamma_m (P - eta))
    + sum_j sum_m radiated_jmk exp(-gamma_m |eta - p_j|)``.
    """

    rows: IntArray
    """Frequency rows of the solution, shape (n_w,)."""
    gamma: ComplexArray
    """Decay exponents ``[beta1, i beta2]`` [1/m], shape (2, n_w)."""
    radiation: ComplexArray
    """``[C1, C2]`` [m/N], shape (2, n_w)."""
    sources: ComplexArray
    """Amplitudes at the sources ``[x = 0, x = P, p_0, ..., p_(n-1)]``: ``a``, ``d`` and
    ``C_m F_j``, shape (n_att + 2, 2 modes, 4 waves, n_w)."""
    decays: _DecayTable | None
    """``exp(-gamma d)`` of the cell's own distances (reused for points on them)."""


def _wave_tables(
    cell: _WaveCell, lam: ComplexArray, vec: ComplexArray, rows: IntArray
) -> _WaveTables:
    """Source amplitudes of the unit waves (``vec`` (4, 4, n), ``lam`` (4, n)) in cell 0:
    right waves ``a(0) = a``, ``d(P) = lambda b``; left waves, whose port vector is taken at
    ``x = P``: ``a(0) = a / lambda_L = lambda_R a``, ``d(P) = b``."""
    n_att = cell.positions.size
    n = lam.shape[-1]
    sources = np.empty((n_att + 2, 2, 4, n), dtype=np.complex128)
    a, d = sources[0], sources[1]
    a[...] = vec[:2]
    d[...] = vec[2:]
    for w in range(2):
        a[:, 2 + w] *= lam[w]  # 1 / lambda_L = lambda_R of the partner, |lambda_R| <= 1
        d[:, w] *= lam[w]
    # incident displacement at the attachments, then their forces F = -Y u_inc (the four
    # waves at once: (4 waves, n) arrays)
    u_inc = []
    for j in range(n_att):
        u = cell.to_left[j, 0] * a[0]
        u += cell.to_left[j, 1] * a[1]
        u += cell.to_right[j, 0] * d[0]
        u += cell.to_right[j, 1] * d[1]
        u_inc.append(u)
    outward = -cell.radiation  # (2, n)
    for j in range(n_att):
        force = cell.admittance[j, 0] * u_inc[0]
        for k in range(1, n_att):
            force += cell.admittance[j, k] * u_inc[k]
        np.multiply(outward[0], force, out=sources[2 + j, 0])  # C_m F_j
        np.multiply(outward[1], force, out=sources[2 + j, 1])
    return _WaveTables(rows, cell.gamma, cell.radiation, sources, cell.decays)


def _wave_values(tables: _WaveTables, decays: ComplexArray) -> ComplexArray:
    """``w`` of the unit waves from ``exp(-gamma |eta - source|)`` (n_src, n_x, 2, n_w),
    shape (n_w, n_x, 4)."""
    out = np.zeros((decays.shape[1], 4, decays.shape[-1]), dtype=np.complex128)
    for src in range(decays.shape[0]):
        for m in range(2):
            out += decays[src, :, m, None, :] * tables.sources[src, m, None, :, :]
    return np.moveaxis(out, -1, 0)


def _wave_amplitudes(
    tables: _WaveTables, period: float, positions: FloatArray, eta: float
) -> tuple[ComplexArray, ComplexArray]:
    """Local free-wave amplitudes of the unit waves at ``eta`` (just right of an attachment
    there): right-going ``a`` from the sources at or left of ``eta``, left-going ``b`` from
    those right of it. Shapes (2 modes, 4 waves, n_w) each."""
    src = _source_positions(period, positions)
    left_of = src <= eta
    left_of[1] = False  # x = P feeds only the left-going wave (d)
    left_of[0] = True  # x = 0 feeds only the right-going wave (a)
    decays = _decays(tables.gamma, np.abs(eta - src), tables.decays)  # (n_src, 2, n)
    n = tables.gamma.shape[-1]
    a = np.zeros((2, 4, n), dtype=np.complex128)
    b = np.zeros((2, 4, n), dtype=np.complex128)
    for k in range(src.size):
        target = a if left_of[k] else b
        target += decays[k][:, None, :] * tables.sources[k]  # (2 modes, 4 waves, n)
    return a, b


def _source_positions(period: float, positions: FloatArray) -> FloatArray:
    return np.concatenate([[0.0, period], positions])
