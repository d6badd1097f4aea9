"""Main frequencies, pinned-pinned check and wave regimes (spec/model.md §9-10)."""

from __future__ import annotations

import warnings
from functools import cache

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import trackdecay as td
from trackdecay import features
from trackdecay.presets import RAIL_49, RAIL_DAMPER, SHORT_BAY
from trackdecay.response import TruncationWarning, resolve_method

FREQ = np.arange(10.0, 1400.0, 1.0)


@cache
def _light_curves(pad: str, ballast: str) -> tuple[np.ndarray, np.ndarray]:
    track = td.reference_track(pad, ballast, "short").light_damping()
    n = 81 if resolve_method(track, None) == "truncated" else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncationWarning)
        mid = td.receptance(track, FREQ, "midspan", n_supports=n).values
        above = td.receptance(track, FREQ, "above_sleeper", n_supports=n).values
    return mid, above


def test_simply_supported_span_tends_to_euler_bernoulli() -> None:
    """A 20 m span is slender: Timoshenko = (pi/L)^2 sqrt(EI/m) / 2pi within 0.1 %."""
    rail = RAIL_49.properties
    span = 20.0
    eb = (
        (np.pi / span) ** 2
        * np.sqrt(rail.youngs_modulus * rail.second_moment / rail.translational_mass)
        / (2 * np.pi)
    )
    assert features.simply_supported_frequency(rail, span) == pytest.approx(eb, rel=1e-3)
    # shear and rotary inertia lower it on a sleeper bay: by 20-30 % here
    short = features.simply_supported_frequency(rail, SHORT_BAY)
    eb_short = eb * (span / SHORT_BAY) ** 2
    assert 0.7 * eb_short < short < 0.8 * eb_short


@pytest.mark.parametrize(("pad", "ballast"), [("soft", "tamped"), ("stiff", "settled")])
def test_pinned_pinned_equals_simply_supported_span(pad: str, ballast: str) -> None:
    """model.md §9: the extracted pinned-pinned frequency of the light-damping mid-span
    receptance equals the first natural frequency of a simply supported Timoshenko span of
    length L (1136 Hz for 0.544 m) within 1 %."""
    mid, above = _light_curves(pad, ballast)
    found = features.main_frequencies(FREQ, mid, above)
    expected = features.simply_supported_frequency(RAIL_49.properties, SHORT_BAY)
    assert found.pinned_pinned == pytest.approx(expected, rel=0.01)


@pytest.mark.parametrize(("pad", "ballast"), [("soft", "tamped"), ("stiff", "settled")])
def test_main_frequencies_match_independent_physics(pad: str, ballast: str) -> None:
    """Light-damping extrema vs independent results: the resonances are the lower edges of the
    undamped Floquet pass bands, pinned-pinned opens the stop band above them, and above a
    sleeper the anti-resonance is where the sleeper pins the rail, k_p + k_b = w^2 M_t
    (within 1 %); order low < anti < high < pinned-pinned."""
    mid, above = _light_curves(pad, ballast)
    found = features.main_frequencies(FREQ, mid, above)
    track = td.reference_track(pad, ballast, "short").light_damping(0.0)
    omega = 2 * np.pi * FREQ
    mu = features.point_support_floquet(
        track.rail.properties, omega, track.support.dynamic_stiffness(omega), SHORT_BAY
    )
    intervals = features.regime_intervals(FREQ, features.propagating(mu))
    passing = [lo for lo, _, flag in intervals if flag]
    stopping = [lo for lo, _, flag in intervals if not flag]
    assert found.low_resonance == pytest.approx(passing[0], rel=0.01)
    assert found.high_resonance == pytest.approx(passing[1], rel=0.01)
    assert found.pinned_pinned == pytest.approx(stopping[2], rel=0.01)  # stop band above it
    support = track.support
    pinned = np.sqrt((support.pad.stiffness + support.ballast.stiffness) / support.sleeper.mass)
    assert found.antiresonance_above_sleeper == pytest.approx(pinned / (2 * np.pi), rel=0.01)
    values = found.as_array()
    assert values[0] < values[1] < values[3] < values[4]
    assert values[0] < values[2] < values[3]


def test_floquet_has_pinned_pinned_band_edge() -> None:
    """At the simply-supported-span frequency cosh(mu) = -1 is a root (mu = i pi), 1e-6."""
    track = td.reference_track("soft", "tamped", "short").light_damping(0.0)
    f_pp = features.simply_supported_frequency(track.rail.properties, SHORT_BAY)
    omega = np.array([2 * np.pi * f_pp])
    mu = features.point_support_floquet(
        track.rail.properties, omega, track.support.dynamic_stiffness(omega), SHORT_BAY
    )
    assert np.min(np.abs(np.cosh(mu) + 1)) < 1e-6


def test_damped_extrema_near_light_values_or_nan() -> None:
    """Peaks of a synthetic curve are found to 1 Hz near the light values; a missing one is NaN."""
    f = np.arange(10.0, 1500.0, 1.0)
    curve = 1.0 / np.abs(f**2 - 100.0**2 + 20j * f) + 1.0 / np.abs(f**2 - 300.0**2 + 60j * f)
    light = features.MainFrequencies(100.0, 200.0, 200.0, 300.0, 1100.0)
    got = features.damped_extrema(f, curve, light, "midspan")
    for j, (lo, hi) in ((0, (50, 150)), (2, (250, 350))):
        inside = (f > lo) & (f < hi)
        peak = f[inside][np.argmax(curve[inside])]
        assert got[j] == pytest.approx(peak, abs=1.0)
    assert np.isnan(got[3])  # no pinned-pinned peak in this curve


def test_regime_from_field_agrees_with_floquet_bands() -> None:
    """model.md §10, two independent classifications: the decay of w(x) over 10 m of a
    lightly damped track (loss factors 1e-3 on the rail only) and the Floquet stop / pass
    bands agree at 13 frequencies spread over every regime of the soft-pad track."""
    track = td.reference_track().light_damping(1e-3)
    f = np.array([50, 85, 110, 130, 160, 185, 200, 240, 270, 600, 1100, 1190, 1500.0])
    x = 0.5 * SHORT_BAY + np.linspace(0.0, 10.0, 1500)
    field = td.displacement(track, f, x, force_position="midspan").values
    from_field = features.regime_from_field(field, x, SHORT_BAY)
    assert from_field.tolist() == (~td.propagation(track, f).stop_band).tolist()


def test_damper_natural_and_antiresonance_frequencies() -> None:
    """Damper.natural_frequencies(): eigenvalues of the blocked 2-DOF chain (1e-9);
    antiresonance_frequencies(): H1 = 0 at sqrt(k2 / M2) (1e-9)."""
    (m1, m2), (k1, k2) = RAIL_DAMPER.masses, [s.stiffness for s in RAIL_DAMPER.stages]
    stiff = np.array([[k1 + k2, -k2], [-k2, k2]])
    mass = np.diag([m1, m2])
    eig = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(mass, stiff)).real)) / (2 * np.pi)
    np.testing.assert_allclose(RAIL_DAMPER.natural_frequencies(), eig, rtol=1e-9)
    anti = RAIL_DAMPER.antiresonance_frequencies()
    np.testing.assert_allclose(anti, [np.sqrt(k2 / m2) / (2 * np.pi)], rtol=1e-9)
    h1 = RAIL_DAMPER.transfer_functions(2 * np.pi * anti, damped=False)[0]
    assert np.abs(h1).max() < 1e-9


def test_point_support_floquet_matches_the_periodic_solver() -> None:
    """The scalar point-support dispersion relation (features) and the transfer-matrix Floquet
    solver (trackdecay.propagation) agree: principal Re(mu) to 1e-9 with the study damping,
    and the same pass / stop bands undamped (every frequency 10-2500 Hz, 5 Hz steps)."""
    f = np.arange(10.0, 2500.0, 5.0)
    omega = 2 * np.pi * f
    for pad in ("soft", "stiff"):
        track = td.reference_track(pad, "tamped", "short")
        prop = td.propagation(track, f)
        mu = features.point_support_floquet(
            track.rail.properties, omega, track.support.dynamic_stiffness(omega), SHORT_BAY
        )
        np.testing.assert_allclose(mu[:, 0].real, prop.mu[:, 0].real, rtol=1e-9, atol=1e-12)
        undamped = track.light_damping(0.0)
        mu0 = features.point_support_floquet(
            undamped.rail.properties, omega, undamped.support.dynamic_stiffness(omega), SHORT_BAY
        )
        assert np.array_equal(features.propagating(mu0), ~prop.stop_band)


def _scipy_peaks(signal: np.ndarray, prominence: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy.signal import find_peaks

    idx, props = find_peaks(signal, prominence=prominence)
    return idx, props["prominences"]


@settings(max_examples=150, deadline=None)
@given(
    values=hnp.arrays(
        np.float64,
        st.integers(0, 60),
        # few distinct levels: flat tops, plateaus at the ends and equal neighbours are common
        elements=st.sampled_from([-3.0, -1.0, 0.0, 0.5, 1.0, 2.0, 7.0, np.nan, np.inf]),
    ),
    prominence=st.sampled_from([0.0, 0.5, 1.0, 3.0]),
)
def test_peaks_and_prominences_are_those_of_scipy(values: np.ndarray, prominence: float) -> None:
    """The peak finder of the main frequencies (no scipy.signal import) finds the peaks and
    prominences of ``scipy.signal.find_peaks`` on signals with plateaus, NaN and inf."""
    idx = features._local_maxima(values)
    prom = features._prominences(values, idx)
    keep = prom >= prominence
    want_idx, want_prom = _scipy_peaks(values, prominence)
    np.testing.assert_array_equal(idx[keep], want_idx)
    np.testing.assert_array_equal(prom[keep], want_prom)


def test_extrema_of_a_receptance_match_scipy() -> None:
    """On a light-damping receptance (dB), peaks and dips with 3 dB and 0.05 dB prominence:
    the same samples and prominences as scipy.signal.find_peaks."""
    mid, above = _light_curves("soft", "tamped")
    for curve in (mid, above):
        level = features._level_db(curve)
        for kind, signal in (("max", level), ("min", -level)):
            for prominence in (features.LIGHT_PROMINENCE_DB, features.DAMPED_PROMINENCE_DB):
                idx = features._local_maxima(signal)
                prom = features._prominences(signal, idx)
                want_idx, want_prom = _scipy_peaks(signal, prominence)
                assert want_idx.size > 0
                np.testing.assert_array_equal(idx[prom >= prominence], want_idx)
                np.testing.assert_allclose(prom[prom >= prominence], want_prom, rtol=0, atol=0)
                _, _, got = features._extrema(FREQ, level, prominence, kind)
                np.testing.assert_array_equal(got, want_prom)
