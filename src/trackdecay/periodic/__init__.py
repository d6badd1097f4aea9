"""Exact solution of the infinite periodic track: Floquet waves (spec/periodic.md).

State vector and sign convention (written once, used everywhere in this package)
--------------------------------------------------------------------------------
At a rail section the state is ``s = [w, theta, M, Q]``:

* ``w`` displacement [m], positive along the applied force;
* ``theta`` cross-section rotation [rad];
* ``M = E I theta'`` bending moment [N m];
* ``Q = kappa G S (w' - theta)`` shear force [N].

With the beam equations of :mod:`trackdecay.timoshenko` the free rail obeys ``s' = A s``::

    w'     = theta + Q / (kappa G S)
    theta' = M / (E I)
    M'     = -Q - rho I omega^2 theta
    Q'     = -rho S omega^2 w - q

so a point load ``P`` in the ``+w`` direction makes ``Q`` jump by ``-P`` (``w, theta, M``
continuous). An attachment of dynamic stiffness ``k`` pushes back with ``-k w``: ``Q`` jumps by
``+k w``. The time-averaged power flowing towards ``+x`` is
``-omega/2 Im(Q conj(w) + M conj(theta))``.

Reciprocity form and the force response
---------------------------------------
For any two solutions ``s, t`` with no force between the sections compared::

    Omega(s, t) = w_s Q_t - Q_s w_t + theta_s M_t - M_s theta_t

does not depend on ``x``: ``d Omega / dx = 0`` follows from ``s' = A s`` term by term, and an
attachment adds ``k (w_s w_t - w_s w_t) = 0``. There is no complex conjugate, so it holds with
lossy moduli and stiffnesses (the cell transfer matrix is symplectic). Two Floquet waves with
multipliers ``lambda_i lambda_j != 1`` are therefore ``Omega``-orthogonal, and a unit force at
``xi``, ``s(xi+) - s(xi-) = [0, 0, 0, -1]``, excites the pair ``j`` (right wave ``R_j``, its
partner left wave ``L_j`` with ``lambda_Lj = 1 / lambda_Rj``) with the amplitudes
``c_Rj = -w_Lj(xi) / N_j`` and ``c_Lj = -w_Rj(xi) / N_j``, ``N_j = Omega(L_j, R_j)``. The
transfer receptance is::

    G(x, xi) = -sum_j w_Rj(max(x, xi)) w_Lj(min(x, xi)) / N_j

symmetric in ``x, xi`` (reciprocity by construction), with no linear system per force
position: the Floquet waves of a track on a frequency grid are solved once
(:func:`solve_floquet`) and serve every force position (:func:`point_response`). This is the
symplectic orthogonality of the waves of repetitive structures (W. X. Zhong and
F. W. Williams, J. Sound Vib. 181 (1995) 485-501); the derivation above is self-contained.

Free waves
----------
The four free waves are ``exp(eps x)`` with ``eps`` in ``[-beta1, -i beta2, +beta1, +i beta2]``
(the first two decay / travel towards ``+x``). Each is normalised to ``w = 1``; its state is
``[1, r, E I eps r, kappa G S (eps - r)]`` with ``r = eps + rho omega^2 / (kappa G eps)``
(:func:`trackdecay.timoshenko.wave_rotation_factor`). The free-rail Green's function is
``g_T(r) = C1 exp(-beta1 |r|) + C2 exp(-i beta2 |r|)``: a point force radiates the amplitudes
``(C1, C2)`` per newton into both directions. In these amplitudes
``Omega(u, u') = sum_m (a_m b'_m - b_m a'_m) / C_m`` (``a`` the ``+x``, ``b`` the ``-x`` wave of
mode ``m``).

Two bases and the switch between them
-------------------------------------
1. The wave basis (:func:`build_cell`, :func:`floquet_waves`). Inside a cell the field is an
   incoming free-rail solution (right-going amplitudes ``a`` at the cell's left end,
   left-going ``d`` at its right end) plus the waves radiated by the attachments, exactly as
   in the truncated solver (model.md §5) but over one cell only. Every exponential is
   ``exp(-gamma r)`` with ``r >= 0``: nothing grows, however long the period or high the
   frequency. The cell's scattering matrix ``S`` and the Floquet condition give a pencil
   ``Q(lambda) u = 0`` on the port amplitudes ``u = [a, b]``; ``det Q`` is a palindromic
   quartic whose coefficients are principal minors of ``S``, so ``z = lambda + 1/lambda``
   solves a quadratic, and each wave follows from a 2x2 Schur complement: closed forms,
   vectorised over frequency (a frequency where the reduced 2x2 system is not singular to
   :data:`trackdecay.transfer.RESIDUAL_TOLERANCE`, or a wave passes a cell unscattered, is
   redone by LAPACK's QZ). Against 60-digit mpmath on a 6 m period (three 2 m bays with
   dampers) at 1 and 2.5 kHz, where the raw ``T_cell`` loses the small multiplier
   entirely: principal multiplier to 1e-14 relative, the secondary one (1e-11 ... 1e-14) to
   1e-21 absolute. As ``omega -> 0`` this basis degenerates: the four exponents tend to 0
   together, ``C ~ omega^-3/2``, and the field becomes a small difference of large wave
   amplitudes (on one bay 3e-12 at ``max|beta| P = 0.05``, about ``(max|beta| P)^-3``
   times 1e-16; the more attachments a period holds, the faster it grows).
2. The state basis (:mod:`trackdecay.transfer`): ``exp(A l)`` by Cayley-Hamilton from the
   double eigenvalues ``beta1^2, -beta2^2`` of ``A^2``, series of entire functions for small
   arguments: exact and conditioned as ``omega -> 0``, where it tends to the static beam
   (1e-4 Hz: the exact static beam on springs to 4e-12), but a cell's transfer matrix spans
   ``exp(|beta| P)`` and the attenuation between its supports.

:func:`solve_floquet` uses the state basis where ``max(|beta1|, |beta2|) P`` is at most
:func:`state_basis_size` (0.25 for one bay, up to 2 for nine attachments or more) and the
wave basis elsewhere; ``benchmarks/periodic_bases.py`` measures both against the one-bay
description of the same track: 3e-11 or better at every frequency for cells of up to 5
bays with dampers, and the two agree to 1e-11 around the switch
(``tests/test_periodic_static.py``). A 10-bay cell keeps 2e-8 below ``max|beta| P = 2``,
where neither basis does better.

Evaluating a strongly attenuated wave far from where it is normalised is a small
difference of large terms too (the propagating parts radiated by many attachments cancel):
each wave is normalised where it is largest in cell 0, a force at the cell's origin uses the
waves' port vectors directly, and a force inside the cell whose waves would grow by more
than :data:`TRANSPORT_LIMIT` on the way (a long cell at high frequency) is answered by
solving the cell again starting at the force.

Timoshenko cut-off
------------------
At ``f_c`` with a lossless rail ``beta1 = 0`` and ``C1 = 0``: the ``beta1`` waves neither
radiate from the force nor scatter into themselves at the attachments. Their Floquet pair has
``lambda = 1`` twice and ``N = inf``, so it carries no response, which is the limit
``f -> f_c`` of the general case (the response is continuous, with a square-root cusp: the
``beta1`` amplitude ``C1`` grows as ``sqrt(|f - f_c|)``). The ``C_m = 0`` terms of ``Omega``
are dropped for the other waves, whose ``beta1`` content is zero.

Array layout: the public arrays have the frequency as leading axis; internally the wave basis
keeps it last (contiguous per-frequency scalars for the closed forms).

Modules (one concept each; every name is imported here)
-------------------------------------------------------
- :mod:`~trackdecay.periodic.free_waves`: the four free waves as state vectors.
- :mod:`~trackdecay.periodic.exponentials`: ``exp(-gamma d)`` for sets of distances, each
  distinct one once.
- :mod:`~trackdecay.periodic.cell`: one period in the wave basis, its scattering matrix
  (:func:`build_cell`).
- :mod:`~trackdecay.periodic.floquet`: the Floquet waves of a cell, palindromic quartic and
  2x2 Schur complements (:func:`floquet_waves`).
- :mod:`~trackdecay.periodic.tables`: the unit waves inside cell 0 as source tables.
- :mod:`~trackdecay.periodic.solution`: the Floquet waves on a frequency grid, the switch
  between the bases (:func:`solve_floquet`).
- :mod:`~trackdecay.periodic.point_force`: the response to a unit force
  (:func:`point_response`).
- :mod:`~trackdecay.periodic.displacement`: ``w(x)`` anywhere and transfer receptances
  (:func:`field`, :func:`transfer_receptance`, :func:`solve`).
- :mod:`~trackdecay.periodic.partition`: the right waves on a partition ahead of the force,
  what the track decay rate sums (:func:`partition_amplitudes`).
"""

from __future__ import annotations

# ``name as name``: not in __all__, importable from here as before periodic became a
# package (the private ones serve benchmarks/periodic_profile.py)
from trackdecay import transfer as transfer
from trackdecay.periodic.cell import Cell, build_cell
from trackdecay.periodic.cell import _wave_cell as _wave_cell
from trackdecay.periodic.displacement import FIELD_BLOCK as FIELD_BLOCK
from trackdecay.periodic.displacement import field, solve, transfer_receptance
from trackdecay.periodic.floquet import PROPAGATING_TOLERANCE as PROPAGATING_TOLERANCE
from trackdecay.periodic.floquet import BoolArray as BoolArray
from trackdecay.periodic.floquet import ComplexArray as ComplexArray
from trackdecay.periodic.floquet import FloatArray as FloatArray
from trackdecay.periodic.floquet import FloquetWaves, floquet_states, floquet_waves
from trackdecay.periodic.floquet import IntArray as IntArray
from trackdecay.periodic.floquet import _wave_eig as _wave_eig
from trackdecay.periodic.free_waves import free_wave_basis, wave_exponents, wave_states
from trackdecay.periodic.partition import partition_amplitudes
from trackdecay.periodic.point_force import (
    TRANSPORT_LIMIT,
    PointResponse,
    point_response,
    receptance,
    solve_point_force,
)
from trackdecay.periodic.solution import (
    STATE_BASIS_LIMIT,
    FloquetSolution,
    reduce_position,
    solve_floquet,
    state_basis_size,
    unit_waves,
)
from trackdecay.periodic.tables import _wave_tables as _wave_tables
from trackdecay.timoshenko import RailProperties as RailProperties
from trackdecay.timoshenko import green_coefficients as green_coefficients
from trackdecay.timoshenko import wave_rotation_factor as wave_rotation_factor
from trackdecay.transfer import (
    attachment_jump,
    cell_transfer,
    power_flow,
    reciprocity_form,
    segment_transfer,
)

__all__ = [
    "STATE_BASIS_LIMIT",
    "TRANSPORT_LIMIT",
    "Cell",
    "FloquetSolution",
    "FloquetWaves",
    "PointResponse",
    "attachment_jump",
    "build_cell",
    "cell_transfer",
    "field",
    "floquet_states",
    "floquet_waves",
    "free_wave_basis",
    "partition_amplitudes",
    "point_response",
    "power_flow",
    "receptance",
    "reciprocity_form",
    "reduce_position",
    "segment_transfer",
    "solve",
    "solve_floquet",
    "solve_point_force",
    "state_basis_size",
    "transfer_receptance",
    "unit_waves",
    "wave_exponents",
    "wave_states",
]
