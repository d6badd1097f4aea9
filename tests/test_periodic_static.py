"""The periodic solver from the static limit up (issue 11 item 1; src/trackdecay/periodic.py,
src/trackdecay/transfer.py).

Sources of the checks: an independent static solution (exact Timoshenko beam elements on
springs, ``tests/static_beam.py``), the truncated Green's-function solver (model.md §5),
50-digit mpmath eigenvalues of the cell transfer matrix, and the agreement of the two bases
of the periodic solver where both are conditioned (periodic.py module docstring). Passivity
and reciprocity at 0.01-3 Hz are property tests in ``tests/test_periodic.py``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

import trackdecay as td
from tests.mp_transfer import cell_transfer_eigenvalues
from tests.static_beam import static_displacement
from tests.strategies import tracks
from trackdecay import periodic, transfer, truncated
from trackdecay.model import Track
from trackdecay.presets import RAIL_49, RAIL_DAMPER, reference_track
from trackdecay.response import solve_track
from trackdecay.timoshenko import wavenumbers

RAIL = RAIL_49.properties
LOW = np.array([1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0])


def _solve(track: Track, f: np.ndarray, x_force: float, x: np.ndarray, **kw: float) -> np.ndarray:
    omega = 2 * np.pi * f
    pos, k = track.cell_attachments(omega)
    solution = periodic.solve_floquet(track.rail.properties, omega, pos, k, track.period, **kw)
    response = periodic.point_response(solution, x_force)
    return periodic.field(response, x - x_force)


def _truncated(track: Track, f: np.ndarray, n: int, x_force: float, x: np.ndarray) -> np.ndarray:
    omega = 2 * np.pi * f
    pos, k, _ = track.truncated_attachments(omega, n, x_force)
    return truncated.solve(track.rail.properties, omega, pos, k, x_force, x).response


def _static_stiffness(track: Track) -> complex:
    return complex(track.support.dynamic_stiffness(np.array([0.0]))[0])


STUDY_TRACKS = [
    reference_track(),
    reference_track("stiff", "settled", "long", True),
    reference_track("soft", "tamped", "short", True),
]
STUDY_IDS = ["soft", "stiff-settled-long-dampers", "soft-dampers"]


@pytest.mark.parametrize("track", STUDY_TRACKS, ids=STUDY_IDS)
def test_static_limit_equals_the_exact_static_beam(track: Track) -> None:
    """At 1e-4 Hz the receptance and the field 4 m around the force equal the static
    Timoshenko beam on springs (exact elements, 161 supports; dampers have no static
    stiffness) to 1e-9: the dynamic correction there is about 1e-12 (it grows as f^2: 3.5e-10
    at 1e-3 Hz on the soft track)."""
    for x_force in (0.0, 0.5 * track.sleeper_bay, 0.1):
        x = x_force + np.array([0.0, 0.05, -0.3, 1.7, -4.1])
        exact = static_displacement(
            track.rail.properties, _static_stiffness(track), track.sleeper_bay, x_force, x
        )
        got = _solve(track, np.array([1e-4]), x_force, x)[0]
        np.testing.assert_allclose(got, exact, rtol=1e-9)


@pytest.mark.parametrize("track", STUDY_TRACKS, ids=STUDY_IDS)
def test_low_frequencies_match_the_truncated_solver(track: Track) -> None:
    """1e-4 ... 3 Hz, mid-span and above a sleeper: periodic = truncated (N = 121) to 1e-5
    of the receptance, the truncated solver's own accuracy at 1e-4 Hz (its Green's matrix is
    about 1e9 times the answer there); the receptance is passive (issue 11: 0.0316 + 0.0461i
    m/N at 1e-3 Hz and -989 - 1145i at 1e-4 Hz before)."""
    for x_force in (0.0, 0.5 * track.sleeper_bay):
        x = x_force + np.array([0.0, 0.4, -1.1])
        got = _solve(track, LOW, x_force, x)
        ref = _truncated(track, LOW, 121, x_force, x)
        assert np.all(np.abs(got - ref) <= 1e-5 * np.abs(ref[:, :1]))
        assert np.all(got[:, 0].imag <= 0)


def test_reported_values() -> None:
    """The issue's reproducer: receptance 1e-3 ... 1e-2 Hz on the default track is about
    1.36e-8 - 4.6e-9i m/N (mid-span), within 1e-3 of the static value."""
    track = reference_track()
    r = td.receptance(track, [0.001, 0.004, 0.007, 0.01], "midspan").values
    static = static_displacement(
        track.rail.properties, _static_stiffness(track), track.sleeper_bay, 0.272, [0.272]
    )[0]
    np.testing.assert_allclose(r, static, rtol=1e-3)
    assert abs(static - (1.36e-8 - 4.6e-9j)) < 0.01 * abs(static)


def test_both_bases_agree_where_both_hold() -> None:
    """Around the switch (0.7 to 2 times periodic.state_basis_size: 0.35-1 for one bay,
    0.9-2.5 for a three-bay cell with two dampers) the state basis and the wave basis give
    the same field (receptance and 3 m either side) to 1e-11 of the receptance, on the
    study's tracks and the three-bay cell."""
    three_bays = Track(RAIL_49, reference_track().support, 0.6, RAIL_DAMPER, (0.2, 1.1), 3)
    for track in [*STUDY_TRACKS, three_bays]:
        n_att = track.cell_attachments(np.array([1.0]))[0].size
        switch = periodic.state_basis_size(n_att)
        f = np.geomspace(0.05, 5000, 600)
        beta1, beta2 = wavenumbers(track.rail.properties, 2 * np.pi * f)
        size = np.maximum(np.abs(beta1), np.abs(beta2)) * track.period
        f = f[(size >= 0.7 * switch) & (size <= 2 * switch)]
        assert f.size > 10
        x_force = 0.37 * track.period
        x = x_force + np.array([0.0, 0.3, -0.7, 3.0, -3.0])
        wave = _solve(track, f, x_force, x, state_basis_limit=0.0)
        state = _solve(track, f, x_force, x, state_basis_limit=np.inf)
        assert np.all(np.abs(wave - state) <= 1e-11 * np.abs(state[:, :1]))


def test_state_basis_multipliers_against_mpmath() -> None:
    """At 0.01 and 1 Hz the state-basis multipliers equal the eigenvalues of the cell transfer
    matrix computed with mpmath at 50 digits (1e-13 relative), with dampers."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 50
    track = reference_track("stiff", "settled", "long", True)
    for f in (0.01, 1.0):
        omega = np.array([2 * np.pi * f])
        pos, k = track.cell_attachments(omega)
        solution = periodic.solve_floquet(RAIL, omega, pos, k, track.period)
        assert solution.state_basis[0]
        lam = solution.multipliers[0]
        ev = cell_transfer_eigenvalues(RAIL, f, pos, k[0], track.period)
        for value in lam:
            assert min(abs(value - e) for e in ev) < 1e-13 * abs(value)


def test_segment_transfer_at_the_static_limit_and_the_cut_off() -> None:
    """exp(A l) by Cayley-Hamilton equals scipy's expm at 1e-4 Hz (where the free-wave basis
    is singular to working precision) and exactly at the Timoshenko cut-off of a lossless
    rail (beta1 = 0), in a scaled norm, to 1e-12."""
    lossless = dataclasses.replace(RAIL, loss_factor=0.0)
    for rail, f in ((RAIL, 1e-4), (lossless, lossless.cutoff_frequency), (RAIL, 300.0)):
        omega = 2 * np.pi * f
        t = transfer.segment_transfer(rail, [omega], 0.6)[0]
        ei, kgs = rail.bending_stiffness, rail.shear_stiffness
        a = np.array(
            [
                [0, 1, 0, 1 / kgs],
                [0, 0, 1 / ei, 0],
                [0, -rail.density * rail.second_moment * omega**2, 0, -1],
                [-rail.translational_mass * omega**2, 0, 0, 0],
            ],
            dtype=complex,
        )
        ref = expm(a * 0.6)
        scale = np.abs(ref).max(axis=1, keepdims=True)
        np.testing.assert_allclose(t / scale, ref / scale, atol=1e-12)


@settings(max_examples=15, deadline=None)
@given(track=tracks(), fraction=st.floats(0.0, 0.999), frequency=st.floats(0.1, 3.0))
def test_random_tracks_match_truncated_at_low_frequency(
    track: Track, fraction: float, frequency: float
) -> None:
    """Random tracks, 0.1-3 Hz: periodic = truncated (N = 121) to 1e-6 at the force and 1 m
    away (issue 11: 42 of 230 random tracks were more than 1 % off at 0.1 Hz)."""
    x_force = fraction * track.period
    x = x_force + np.array([0.0, 1.0])
    f = np.array([frequency])
    np.testing.assert_allclose(
        _solve(track, f, x_force, x), _truncated(track, f, 121, x_force, x), rtol=1e-6
    )


@settings(max_examples=15, deadline=None)
@given(track=tracks(), fraction=st.floats(0.0, 0.999))
def test_random_tracks_static_limit(track: Track, fraction: float) -> None:
    """Random tracks at 1e-3 Hz: the receptance equals the exact static beam on springs to
    1e-6 (the dynamic correction is below 1e-7 there)."""
    x_force = fraction * track.period
    exact = static_displacement(
        track.rail.properties, _static_stiffness(track), track.sleeper_bay, x_force, [x_force]
    )
    got = _solve(track, np.array([1e-3]), x_force, np.array([x_force]))[0]
    np.testing.assert_allclose(got, exact, rtol=1e-6)


def _lossless_track() -> Track:
    """The hypothesis example of the static-limit failure: a lossless soft track."""
    rail = td.Rail(
        youngs_modulus=150e9,
        shear_modulus=60e9,
        density=7000.0,
        area=0.0078125,
        second_moment=3.768474737119e-05,
        shear_coefficient=0.5,
        loss_factor=0.0,
    )
    support = td.Support(
        pad=td.RailPad(stiffness=20e6, loss_factor=0.0),
        sleeper=td.Sleeper(mass=50.0),
        ballast=td.Ballast(stiffness=20e6, loss_factor=0.0),
    )
    return Track(rail=rail, support=support, sleeper_bay=0.5)


#: Force positions a tiny distance from a support, as fractions of the bay (either side).
NEAR_SUPPORT = np.array([1e-11, 2.3e-10, 1e-9, 1e-8, 1e-7, 1e-6, 1 - 1e-10, 1 - 1e-8])


def test_static_limit_next_to_a_support() -> None:
    """The lossless track of test_random_tracks_static_limit's failure, force 5e-12 ... 5e-7 m
    from a sleeper on either side, 1e-3 Hz: receptance = exact static beam to 1e-9 (its
    dynamic correction is 1.2e-10 there). The float64 static beam lost 1e-4 at 1e-11 of a
    bay and 2e-5 at 1 - 1e-10 (its element between force and sleeper is ~1e20 N/m stiff);
    the solver never did."""
    track = _lossless_track()
    k = _static_stiffness(track)
    for fraction in NEAR_SUPPORT:
        x_force = float(fraction * track.period)
        exact = static_displacement(track.rail.properties, k, track.sleeper_bay, x_force, [x_force])
        got = td.receptance(track, np.array([1e-3]), position=x_force).values
        np.testing.assert_allclose(got, exact, rtol=1e-9)


@pytest.mark.parametrize("lossy", [False, True], ids=["lossless", "reference"])
def test_receptance_kink_at_a_support(lossy: bool) -> None:
    """A force a distance ``d`` beside a support of a symmetric cell, 1e-3 Hz ... 2 kHz (both
    bases): ``G(d) / G(0) - 1 = k d / (kappa G S)`` to 1e-12, ``k`` the support's dynamic
    stiffness. With the force at the support, symmetry gives ``theta = 0`` and shear forces
    ``-+(1 - k G0) / 2`` either side; moved by ``d -> 0+`` past it, the shear between support
    and force becomes ``(1 + k G0) / 2``, so ``w' = theta + Q / (kappa G S)`` gives
    ``dG/dd = w'(d-) + w'(d+) = k G0 / (kappa G S)`` (the same from the other side)."""
    track = reference_track() if lossy else _lossless_track()
    f = np.array([1e-3, 1.0, 10.0, 100.0, 300.0, 1000.0, 2000.0])
    omega = 2 * np.pi * f
    solution = solve_track(track, f)
    assert solution.floquet.state_basis.any()  # both bases answer
    assert not solution.floquet.state_basis.all()
    k = track.support.dynamic_stiffness(omega)
    at_support = solution.receptance(0.0).values
    for fraction in NEAR_SUPPORT[NEAR_SUPPORT != 1e-6]:  # 1e-6: (beta d)^2 reaches 1e-13
        x_force = float(fraction * track.period)
        d = min(x_force, track.period - x_force)
        got = solution.receptance(x_force).values
        linear = k * d / track.rail.properties.shear_stiffness
        assert np.all(np.abs(got / at_support - 1 - linear) <= 1e-12)
