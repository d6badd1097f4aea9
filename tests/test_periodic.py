"""Exact infinite periodic-track solver (src/trackdecay/periodic.py, spec/periodic.md).

Sources of the checks: periodic.md "Checks it must pass" (truncated solver of model.md §5 with
many supports, far-field slope, scalar dispersion equation, periodicity, reciprocity,
behaviour past the Timoshenko cut-off), model.md §1 (passivity ``Im alpha <= 0``) and the
beam equations (transfer matrix = exp(A l)).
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
from tests.strategies import tracks
from trackdecay import periodic, truncated
from trackdecay.model import Track
from trackdecay.presets import RAIL_49, RAIL_DAMPER, reference_track
from trackdecay.timoshenko import green_coefficients

RAIL = RAIL_49.properties


def _periodic(track: Track, f: np.ndarray, x_force: float, x: np.ndarray) -> np.ndarray:
    omega = 2 * np.pi * f
    pos, k = track.cell_attachments(omega)
    return periodic.solve(track.rail.properties, omega, pos, k, track.period, x_force, x)


def _truncated(track: Track, f: np.ndarray, n: int, x_force: float, x: np.ndarray) -> np.ndarray:
    omega = 2 * np.pi * f
    pos, k, _ = track.truncated_attachments(omega, n, x_force)
    return truncated.solve(track.rail.properties, omega, pos, k, x_force, x).response


def _state_matrix(omega: float) -> np.ndarray:
    """``s' = A s`` for s = [w, theta, M, Q] (periodic.py module docstring)."""
    ei, kgs = RAIL.bending_stiffness, RAIL.shear_stiffness
    rho_s = RAIL.density * RAIL.area
    rho_i = RAIL.density * RAIL.second_moment
    return np.array(
        [
            [0, 1, 0, 1 / kgs],
            [0, 0, 1 / ei, 0],
            [0, -rho_i * omega**2, 0, -1],
            [-rho_s * omega**2, 0, 0, 0],
        ],
        dtype=complex,
    )


# ---------------------------------------------------------------------------- layer 1a


def test_segment_transfer_is_exp_of_state_matrix() -> None:
    """T_b(l) from the four free waves equals expm(A l) (beam equations), rel. 1e-9."""
    f = np.array([50.0, 800.0, 3000.0, 7000.0])
    t = periodic.segment_transfer(RAIL, 2 * np.pi * f, 0.3)
    for i, fi in enumerate(f):
        ref = expm(_state_matrix(2 * np.pi * fi) * 0.3)
        # compare in a scaled norm: entries carry different units
        scale = np.abs(ref).max(axis=1, keepdims=True)
        np.testing.assert_allclose(t[i] / scale, ref / scale, atol=1e-9)


def test_attachment_jump_and_cell_determinant() -> None:
    """Q jumps by +k w; det T_cell = 1 (reciprocal system), to 1e-8."""
    jump = periodic.attachment_jump(np.array([2e7 + 1e6j]))
    s = np.array([1e-9, 2e-9, 3.0, 4.0])
    np.testing.assert_allclose(jump[0] @ s, [1e-9, 2e-9, 3.0, 4.0 + (2e7 + 1e6j) * 1e-9])
    track = reference_track(dampers=True)
    omega = 2 * np.pi * np.array([100.0, 1000.0, 2500.0])
    pos, k = track.cell_attachments(omega)
    cell = periodic.cell_transfer(RAIL, omega, pos, k, track.period)
    np.testing.assert_allclose(np.linalg.det(cell), 1.0, atol=1e-8)


def test_free_wave_power_flow_direction() -> None:
    """A propagating free wave exp(-i beta2 x) carries power towards +x (positive)."""
    rail = dataclasses.replace(RAIL, loss_factor=0.0)
    omega = 2 * np.pi * np.array([200.0, 2000.0])
    _, phi = periodic.free_wave_basis(rail, omega)
    flux = periodic.power_flow(omega, phi)
    assert np.all(flux[:, 1] > 0)  # -i beta2: towards +x
    assert np.all(flux[:, 3] < 0)  # +i beta2: towards -x
    assert np.all(np.abs(flux[:, [0, 2]]) < 1e-12 * np.abs(flux[:, [1]]))


@pytest.mark.parametrize("dampers", [False, True])
def test_wave_basis_multipliers_match_transfer_matrix(dampers: bool) -> None:
    """Floquet multipliers of the wave-basis formulation = eigenvalues of T_cell (rel 1e-9)."""
    track = reference_track(dampers=dampers)
    omega = 2 * np.pi * np.array([30.0, 400.0, 1130.0, 2500.0, 5000.0, 7000.0])
    pos, k = track.cell_attachments(omega)
    waves = periodic.floquet_waves(RAIL, periodic.build_cell(RAIL, omega, pos, k, track.period))
    eig = np.linalg.eigvals(periodic.cell_transfer(RAIL, omega, pos, k, track.period))
    for got, ref in zip(waves.multipliers, eig, strict=True):
        for lam in got:
            assert np.min(np.abs(ref - lam)) < 1e-9 * max(1.0, abs(lam))
    # the port states are eigenvectors of T_cell: T s = lambda s
    states = periodic.floquet_states(RAIL, omega, waves)
    t_cell = periodic.cell_transfer(RAIL, omega, pos, k, track.period)
    mapped = t_cell @ states
    scale = np.abs(states).max(axis=2, keepdims=True)  # per state component (units differ)
    np.testing.assert_allclose(
        mapped / scale, waves.multipliers[:, None, :] * states / scale, atol=1e-8
    )
    # pairs lambda, 1/lambda; the first two decay towards +x
    np.testing.assert_allclose(waves.multipliers[:, :2] * waves.multipliers[:, 2:], 1, rtol=1e-9)
    assert np.all(np.abs(waves.multipliers[:, :2]) < 1)


# a 3 m bay, deliberately implausible (a PlausibilityWarning)
@pytest.mark.filterwarnings("ignore::trackdecay.units.PlausibilityWarning")
def test_long_period_stays_well_conditioned() -> None:
    """A 3 m period (exp(beta1 P) ~ 1e7): the multipliers of the same track described with a
    6 m cell are the squares of the 3 m ones (principal wave 1e-9 relative; an independent
    cell matrix), and the response matches the truncated solver (N = 121 supports, 363 m) to
    1e-6 relative."""
    from trackdecay.model import Ballast, RailPad, Sleeper, Support

    support = Support(RailPad(200e6, 0.2), Sleeper(150.0), Ballast(80e6, 0.5))
    track = Track(RAIL_49, support, 3.0, RAIL_DAMPER, (0.7, 1.9))
    f = np.array([200.0, 1500.0, 2500.0])
    omega = 2 * np.pi * f
    pos, k = track.cell_attachments(omega)
    waves = periodic.floquet_waves(RAIL, periodic.build_cell(RAIL, omega, pos, k, track.period))
    double = Track(RAIL_49, support, 3.0, RAIL_DAMPER, (0.7, 1.9, 3.7, 4.9), bays_per_period=2)
    pos2, k2 = double.cell_attachments(omega)
    waves2 = periodic.floquet_waves(RAIL, periodic.build_cell(RAIL, omega, pos2, k2, double.period))
    principal = waves.multipliers[np.arange(f.size), np.argmax(np.abs(waves.multipliers[:, :2]), 1)]
    principal2 = waves2.multipliers[
        np.arange(f.size), np.argmax(np.abs(waves2.multipliers[:, :2]), 1)
    ]
    np.testing.assert_allclose(principal2, principal**2, rtol=1e-9)
    x = np.array([1.0, 2.5, -4.0])
    per = _periodic(track, f, 1.0, x)
    tru = _truncated(track, f, 121, 1.0, x)
    np.testing.assert_allclose(per, tru, rtol=1e-6)


# ---------------------------------------------------------------------------- vs truncated


@pytest.mark.parametrize("position", ["midspan", "above_sleeper"])
def test_matches_long_truncated_to_machine_precision(position: str) -> None:
    """Soft pads, no dampers (slowest convergence), incl. pinned-pinned 1130 Hz and past the
    cut-off (6.0 kHz): truncated N = 1201 vs periodic, rel. 1e-7."""
    track = reference_track()
    x_force = 0.0 if position == "above_sleeper" else track.sleeper_bay / 2
    f = np.array([1130.0, 3000.0, 5000.0, 6100.0, 7000.0])
    x = np.array([x_force, x_force + 1.3])
    np.testing.assert_allclose(
        _periodic(track, f, x_force, x), _truncated(track, f, 1201, x_force, x), rtol=1e-7
    )


@pytest.mark.parametrize("pad", ["soft", "stiff"])
@pytest.mark.parametrize("dampers", [False, True])
def test_matches_truncated_where_converged(pad: str, dampers: bool) -> None:
    """Reference tracks, mid-span and above sleeper, 10-2500 Hz (coarse grid): where the
    truncated receptance has converged (N and 2N differ < 1e-5; N = 201 with dampers, 401
    without) it agrees with the periodic one to < 0.1 %; convergence holds on most of the
    grid."""
    track = reference_track(pad=pad, dampers=dampers)  # type: ignore[arg-type]
    f = np.geomspace(10, 2500, 9)
    n = 201 if dampers else 401
    for x_force in (0.0, track.sleeper_bay / 2):
        per = _periodic(track, f, x_force, np.array([x_force]))[:, 0]
        short = _truncated(track, f, n, x_force, np.array([x_force]))[:, 0]
        long = _truncated(track, f, 2 * n - 1, x_force, np.array([x_force]))[:, 0]
        converged = np.abs(short - long) < 1e-5 * np.abs(long)
        assert converged.mean() > 0.75
        err = np.abs(per - long) / np.abs(per)
        assert np.all(err[converged] < 1e-3), (f[converged], err[converged])


@pytest.mark.parametrize("dampers", [False, True])
def test_far_field_slope_equals_floquet_decay(dampers: bool) -> None:
    """Slope of 20 log10 |w| of the truncated solution (N = 401) at equivalent points of
    cells 10-40 equals 8.686 Re(mu)/L within 0.5 % (periodic.md)."""
    track = reference_track(dampers=dampers)
    f = np.array([300.0, 800.0, 2000.0])
    bay = track.sleeper_bay
    x_force = bay / 2
    x = x_force + bay * np.arange(10, 41)
    w = _truncated(track, f, 401, x_force, x)
    slope = -np.polyfit(x, 20 * np.log10(np.abs(w)).T, 1)[0]
    expected = td.propagation(track, f).decay_rate
    np.testing.assert_allclose(slope, expected, rtol=5e-3)


def test_field_far_from_force_matches_truncated() -> None:
    """w at 30 m from the force (and -30 m) equals the truncated solution (N = 401) there,
    rel. 1e-4, with dampers (frequencies where |w(30 m)| is above round-off, > 1e-12 |w(0)|)."""
    track = reference_track(dampers=True)
    f = np.array([700.0, 1500.0, 2500.0])
    x_force = track.sleeper_bay / 2
    x = x_force + np.array([-30.0, 29.9, 30.0])
    np.testing.assert_allclose(
        _periodic(track, f, x_force, x), _truncated(track, f, 401, x_force, x), rtol=1e-4
    )


@pytest.mark.parametrize(
    ("bays", "dampers_at"), [(2, (0.272,)), (1, (0.136, 0.408)), (2, (0.2, 0.5, 0.9))]
)
def test_multi_attachment_periods(bays: int, dampers_at: tuple[float, ...]) -> None:
    """A period of two bays with one damper, two dampers at quarter points, three dampers in two
    bays: periodic vs truncated N = 241 at three positions, rel. 1e-4 (truncation)."""
    base = reference_track()
    track = Track(base.rail, base.support, base.sleeper_bay, RAIL_DAMPER, dampers_at, bays)
    f = np.array([100.0, 650.0, 1100.0, 2400.0])
    for x_force in (0.0, 0.272, 0.7):
        x = np.array([x_force, x_force + 0.9, x_force - 2.1])
        np.testing.assert_allclose(
            _periodic(track, f, x_force, x), _truncated(track, f, 241, x_force, x), rtol=1e-4
        )


# ---------------------------------------------------------------------------- dispersion


def test_scalar_dispersion_equation_point_supports() -> None:
    """Point supports only: both +x-decaying mu solve
    1 + k_t sum_j A_j i sin(k_j L) / (cos(k_j L) - cosh mu) = 0 (periodic.md), to 1e-8."""
    track = reference_track(pad="stiff")
    f = np.geomspace(10, 7000, 60)
    omega = 2 * np.pi * f
    mu = td.propagation(track, f).mu
    c1, c2, beta1, beta2 = green_coefficients(RAIL, omega)
    kt = track.support.dynamic_stiffness(omega)
    big_l = track.sleeper_bay
    # g_T = C1 exp(-beta1 r) + C2 exp(-i beta2 r) = sum_j A_j exp(-i k_j r)
    amp = np.stack([c1, c2], axis=-1)[:, None, :]
    kj = np.stack([-1j * beta1, beta2], axis=-1)[:, None, :]
    terms = amp * 1j * np.sin(kj * big_l) / (np.cos(kj * big_l) - np.cosh(mu)[..., None])
    residual = 1 + kt[:, None] * terms.sum(axis=-1)
    scale = 1 + np.abs(kt[:, None, None] * terms).sum(axis=-1)
    assert np.all(np.abs(residual) < 1e-8 * scale)


# ---------------------------------------------------------------------------- invariants


@settings(max_examples=20, deadline=None)
@given(
    track=tracks(),
    fraction=st.floats(0.0, 0.999),
    frequency=st.floats(10.0, 8000.0),
)
def test_one_bay_periodicity(track: Track, fraction: float, frequency: float) -> None:
    """Receptance (and the field around the force) at x_F and x_F + L are identical, rel 1e-9."""
    x_force = fraction * track.period
    d = np.array([0.0, 0.31, -0.77])
    f = np.array([frequency])
    a = _periodic(track, f, x_force, x_force + d)
    b = _periodic(track, f, x_force + track.period, x_force + track.period + d)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9 * np.abs(a[0, 0]))


#: Frequencies of the property tests: the static range (issue 11) and the audio range [Hz].
FREQUENCIES = st.one_of(st.floats(0.01, 3.0), st.floats(10.0, 8000.0))


@settings(max_examples=30, deadline=None)
@given(
    track=tracks(),
    x1=st.floats(-1.5, 1.5),
    x2=st.floats(-1.5, 1.5),
    frequency=FREQUENCIES,
)
def test_reciprocity(track: Track, x1: float, x2: float, frequency: float) -> None:
    """alpha(x2; x1) = alpha(x1; x2) (Maxwell-Betti), rel. 1e-8 of the larger point value,
    0.01-3 Hz (issue 11: broken there before) and 10 Hz - 8 kHz."""
    f = np.array([frequency])
    a12 = _periodic(track, f, x1, np.array([x2, x1]))[0]
    a21 = _periodic(track, f, x2, np.array([x1, x2]))[0]
    scale = max(abs(a12[1]), abs(a21[1]))
    assert abs(a12[0] - a21[0]) < 1e-8 * scale


@settings(max_examples=30, deadline=None)
@given(
    track=tracks(),
    fraction=st.floats(0.0, 0.999),
    frequency=st.lists(FREQUENCIES, min_size=1, max_size=8),
)
def test_passivity(track: Track, fraction: float, frequency: list[float]) -> None:
    """Point receptance is finite with Im(alpha) <= 0 (model.md §1), to 1e-9 of |alpha|
    (round-off allowance: in a stop band of an undamped track alpha is real), 0.01-3 Hz
    (issue 11: Im alpha > 0 on random tracks at 0.1 Hz before) and 10 Hz - 8 kHz."""
    x_force = fraction * track.period
    alpha = _periodic(track, np.asarray(frequency), x_force, np.array([x_force]))[:, 0]
    assert np.all(np.isfinite(alpha))
    assert np.all(alpha.imag <= 1e-9 * np.abs(alpha))


def test_undamped_track_radiation_condition() -> None:
    """All loss factors zero: passband waves are chosen by power flow; the receptance equals
    the limit of vanishing damping (loss factors 1e-7) to 1e-4 and is passive."""
    track = reference_track(dampers=True).light_damping(0.0)
    lossy = reference_track(dampers=True).light_damping(1e-7)
    f = np.array([120.0, 300.0, 800.0, 1500.0, 2400.0, 4000.0])
    x_force = track.sleeper_bay / 2
    x = np.array([x_force, x_force + 5.0])
    # light_damping keeps the stages' damper loss factors at 0 in both tracks: only the rail
    # loss differs; the limit is continuous
    a = _periodic(track, f, x_force, x)
    b = _periodic(lossy, f, x_force, x)
    np.testing.assert_allclose(a, b, rtol=1e-4)
    assert np.all(a[:, 0].imag <= 0)


def test_stable_to_8_khz_and_past_cutoff() -> None:
    """10 Hz - 8 kHz in 1 Hz steps (cut-off 6.0 kHz): finite, passive, and continuous (no
    step between neighbouring frequencies larger than 10 % of |alpha|)."""
    for dampers in (False, True):
        track = reference_track(pad="stiff", dampers=dampers)
        f = np.arange(10.0, 8001.0)
        for x_force in (0.0, track.sleeper_bay / 2):
            alpha = _periodic(track, f, x_force, np.array([x_force]))[:, 0]
            assert np.all(np.isfinite(alpha))
            assert np.all(alpha.imag <= 1e-9 * np.abs(alpha))
            jump = np.abs(np.diff(alpha)) / np.abs(alpha[1:])
            assert jump.max() < 0.1, f[1:][np.argmax(jump)]


def test_response_wiring_default_is_periodic() -> None:
    """receptance/displacement default to the periodic solver; shapes (n_freq,), (n_freq, n_x)."""
    track = reference_track(dampers=True)
    r = td.receptance(track, [100.0, 1000.0], "above_sleeper")
    assert r.solver.method == "periodic"
    assert r.values.shape == (2,)
    ref = _periodic(track, np.array([100.0, 1000.0]), 0.0, np.array([0.0]))[:, 0]
    np.testing.assert_allclose(r.values, ref, rtol=1e-12)
    field = td.displacement(track, [100.0, 1000.0, 2000.0], np.linspace(-3, 3, 7), 0.1)
    assert field.values.shape == (3, 7)
    assert field.solver.method == "periodic"
    assert "exact" in field.solver.describe()


def test_multipliers_against_high_precision_transfer_matrix() -> None:
    """6 m period (3 bays of 2 m, one damper), where exp(beta1 P) reaches 1e22 and the raw
    double-precision T_cell loses the small multiplier completely: the wave-basis multipliers
    equal the eigenvalues of T_cell computed with mpmath at 60 digits (principal wave rel.
    1e-12; second wave abs. 1e-15, its size being 1e-11..1e-14)."""
    mp = pytest.importorskip("mpmath")
    from trackdecay.model import Ballast, RailPad, Sleeper, Support

    mp.mp.dps = 60
    support = Support(RailPad(200e6, 0.2), Sleeper(150.0), Ballast(80e6, 0.5))
    track = Track(RAIL_49, support, 2.0, RAIL_DAMPER, (1.0,), 3)
    for f in (1000.0, 2500.0):
        omega = np.array([2 * np.pi * f])
        pos, k = track.cell_attachments(omega)
        cell = periodic.build_cell(RAIL, omega, pos, k, track.period)
        lam = periodic.floquet_waves(RAIL, cell).multipliers[0]
        ev = cell_transfer_eigenvalues(RAIL, f, pos, k[0], track.period)
        assert abs(lam[0] - complex(ev[1])) < 1e-12 * abs(complex(ev[1]))
        assert abs(lam[1] - complex(ev[0])) < 1e-15
        # the raw double-precision transfer matrix gets the small multiplier wrong
        raw = np.linalg.eigvals(periodic.cell_transfer(RAIL, omega, pos, k, track.period))[0]
        assert np.min(np.abs(raw - complex(ev[0]))) > 1e3 * abs(lam[1] - complex(ev[0]))


def test_field_hundreds_of_metres_away_without_overflow() -> None:
    """w(x) up to 1 km either side of the force: finite, no overflow warning (warnings are
    errors here), and |w| falls with distance at the Floquet decay rate within 1 % (the
    unused growing waves are never evaluated)."""
    track = td.reference_track(dampers=True)
    f = np.array([100.0, 1000.0, 2500.0])
    x = np.array([0.5 * track.sleeper_bay + k * track.sleeper_bay for k in (-1800, 300, 600)])
    field = td.displacement(track, f, x)
    assert np.all(np.isfinite(field.values))
    rate = td.propagation(track, f).decay_rate
    slope = 20 * np.log10(np.abs(field.values[:, 1] / field.values[:, 2])) / (x[2] - x[1])
    big = np.abs(field.values[:, 2]) > 1e-250
    np.testing.assert_allclose(slope[big], rate[big], rtol=0.01)


# ---------------------------------------------------------------------------- fast paths


REFERENCE_TRACKS = [
    reference_track(),
    reference_track("stiff", "settled", "long", True),
    reference_track(dampers=True).light_damping(0.0),
    Track(RAIL_49, reference_track().support, 0.6, RAIL_DAMPER, (0.2, 0.5, 0.9), 2),
]


@pytest.mark.parametrize(
    "track", REFERENCE_TRACKS, ids=["soft", "stiff-dampers", "lossless", "2bay"]
)
def test_fast_paths_equal_the_reference_path(track: Track) -> None:
    """Closed-form Floquet waves, bi-orthogonal coefficients, one solution for every force
    position and the unit-wave field equal the simple path (tests/periodic_reference.py: QZ
    per frequency, 4x4 jump system, field summed per point) to 1e-10 of the receptance,
    10-2500 Hz (every 7 Hz), at three force positions and five points each."""
    from tests import periodic_reference

    f = np.arange(10.0, 2501.0, 7.0)
    omega = 2 * np.pi * f
    pos, k = track.cell_attachments(omega)
    solution = periodic.solve_floquet(
        RAIL if track.rail == RAIL_49 else track.rail.properties, omega, pos, k, track.period
    )
    for x_force in (0.0, 0.5 * track.sleeper_bay, 0.37 * track.period):
        x = x_force + np.array([0.0, 0.13, -0.41, 2.7, -5.3])
        response = periodic.point_response(solution, x_force)
        fast = periodic.field(response, x - x_force)
        ref = periodic_reference.solve(
            track.rail.properties, omega, pos, k, track.period, x_force, x
        )
        scale = np.abs(ref[:, :1])
        assert np.all(np.abs(fast - ref) <= 1e-10 * scale), np.max(np.abs(fast - ref) / scale)
        np.testing.assert_allclose(response.receptance, ref[:, 0], rtol=1e-10)


@settings(max_examples=15, deadline=None)
@given(track=tracks(), fraction=st.floats(0.0, 0.999), frequency=st.floats(10.0, 8000.0))
def test_fast_paths_equal_the_reference_on_random_tracks(
    track: Track, fraction: float, frequency: float
) -> None:
    """Random tracks, 10 Hz - 8 kHz: the same agreement, 1e-9 of the receptance."""
    from tests import periodic_reference

    omega = 2 * np.pi * np.array([frequency])
    pos, k = track.cell_attachments(omega)
    x_force = fraction * track.period
    x = x_force + np.array([0.0, 0.3, -1.1])
    fast = periodic.solve(track.rail.properties, omega, pos, k, track.period, x_force, x)
    ref = periodic_reference.solve(track.rail.properties, omega, pos, k, track.period, x_force, x)
    assert np.all(np.abs(fast - ref) <= 1e-9 * np.abs(ref[:, :1]))


def test_partition_amplitudes_reproduce_the_field() -> None:
    """One period of Floquet amplitudes gives the field at every partition point of three
    periods (w(x_F + i dx + m P) = sum_j A_ij lambda_j^m), force mid-span and at 0.13 m, to
    1e-12 of the receptance; the closed-form partition sum equals the direct sum."""
    from trackdecay import decay

    track = reference_track(dampers=True)
    f = np.array([100.0, 630.0, 1130.0, 2000.0])
    omega = 2 * np.pi * f
    pos, k = track.cell_attachments(omega)
    solution = periodic.solve_floquet(RAIL, omega, pos, k, track.period)
    step = track.sleeper_bay / 32
    for x_force in (0.5 * track.sleeper_bay, 0.13):
        response = periodic.point_response(solution, x_force)
        amps = periodic.partition_amplitudes(response, step, 32)
        lam = solution.multipliers[:, :2]
        predicted = np.concatenate(
            [np.sum(amps * lam[:, None, :] ** m, axis=-1) for m in range(3)], axis=1
        )
        direct = periodic.field(response, step * np.arange(96))
        scale = np.abs(response.receptance)[:, None]
        assert np.all(np.abs(predicted - direct) <= 1e-12 * scale)
        total = decay.floquet_partition_power(amps, lam, 3)
        np.testing.assert_allclose(total, np.sum(np.abs(direct) ** 2, axis=1), rtol=1e-12)


def test_transfer_receptance_is_symmetric() -> None:
    """G(x_i, xi_j) = G(xi_j, x_i) from one solution (reciprocity by construction, 1e-12) and
    equals the field of a force at xi_j; with dampers, 5 points over 3 periods."""
    track = reference_track(dampers=True)
    omega = 2 * np.pi * np.array([80.0, 700.0, 2400.0])
    pos, k = track.cell_attachments(omega)
    solution = periodic.solve_floquet(RAIL, omega, pos, k, track.period)
    points = np.array([0.0, 0.1, 0.272, 0.9, 1.55])
    g = periodic.transfer_receptance(solution, points, points)
    np.testing.assert_allclose(g, np.swapaxes(g, 1, 2), rtol=1e-12, atol=0)
    alone = periodic.solve(RAIL, omega, pos, k, track.period, 0.9, points)
    np.testing.assert_allclose(g[:, :, 3], alone, rtol=1e-12)


def test_long_cells_keep_accuracy_at_high_frequency() -> None:
    """A cell of 10 bays with dampers (20 attachments): its secondary wave decays by 1e-13
    over a period at 1.5 kHz, where answering a force inside the cell from waves normalised
    at the cell's ends would lose 6 digits; the field equals that of the one-bay description
    of the same track to 1e-12 from 300 Hz to 2.5 kHz (the cell is solved again at the force
    where the growth exceeds periodic.TRANSPORT_LIMIT)."""
    support = reference_track().support
    long_cell = Track(RAIL_49, support, 0.6, RAIL_DAMPER, None, 10)
    one_bay = Track(RAIL_49, support, 0.6, RAIL_DAMPER, None, 1)
    f = np.array([300.0, 1500.0, 2500.0])
    x_force = 0.222
    x = x_force + np.array([0.0, 0.3, -0.7, 3.0, -3.0])
    a = _periodic(long_cell, f, x_force, x)
    b = _periodic(one_bay, f, x_force, x)
    assert np.all(np.abs(a - b) <= 1e-12 * np.abs(b[:, :1]))


@pytest.mark.parametrize("dampers", [False, True])
def test_continuous_across_the_timoshenko_cut_off(dampers: bool) -> None:
    """Lossless rail exactly at f_c (beta1 = 0, C1 = 0: issue 11, LinAlgError before): both
    solvers give a finite receptance, passive, within 1e-5 of the values at f_c (1 +- 1e-9)
    and within 1e-7 at f_c (1 +- 1e-12) (the beta1 amplitude grows as sqrt|f - f_c|)."""
    track = reference_track(dampers=dampers).light_damping(0.0)
    fc = track.rail.properties.cutoff_frequency
    offsets = np.array([-1e-9, -1e-12, 0.0, 1e-12, 1e-9])
    f = fc * (1 + offsets)
    for values in (
        td.receptance(track, f, "midspan").values,
        td.receptance(track, f, "midspan", "truncated", n_supports=81, tolerance=0.5).values,
    ):
        assert np.all(np.isfinite(values))
        assert np.all(values.imag <= 1e-12 * np.abs(values))
        jump = np.abs(values / values[2] - 1)
        assert np.all(jump[[0, 4]] < 1e-5), jump
        assert np.all(jump[[1, 3]] < 1e-7), jump


def test_point_response_exposes_its_waves_and_cell() -> None:
    """PointResponse.waves / .cell (for callers of solve_point_force): the multipliers of
    floquet_waves on the same cell, the port vectors where the wave basis is used (nan in
    the state basis, 5 Hz here)."""
    track = reference_track(dampers=True)
    omega = 2 * np.pi * np.array([5.0, 100.0, 1000.0])
    pos, k = track.cell_attachments(omega)
    response = periodic.solve_point_force(RAIL, omega, pos, k, track.period, 0.272)
    waves = periodic.floquet_waves(RAIL, response.cell)
    np.testing.assert_allclose(response.waves.multipliers[1:], waves.multipliers[1:], rtol=1e-12)
    np.testing.assert_allclose(response.waves.amplitudes[1:], waves.amplitudes[1:], rtol=1e-12)
    assert np.all(np.isnan(response.waves.amplitudes[0]))
