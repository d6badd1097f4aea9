"""EN 15461 decay rate (trackdecay.en15461: physics and result) against closed forms.

Source of every formula: spec/standards.md (EN 15461:2008+A1:2010).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from trackdecay import displacement, en15461, reference_track, truncated
from trackdecay.bands import third_octave_bands
from trackdecay.en15461 import (
    EN15461Result,
    band_lines,
    from_band_levels,
    from_transfer_function,
    model_supports,
    principal_wave_band_rate,
    virtual_measurement,
    with_rail_noise_change,
)
from trackdecay.standards import ISO_3095_2013

C = 10 / math.log(10)  # 4.343 dB per neper of power


# ---------------------------------------------------------------- grid and weights


def test_position_grid_for_a_0_6_m_bay() -> None:
    """29 positions, 0 to 66 bays = 39.6 m for the 0.6 m bay of an unsupported rail."""
    x = en15461.position_grid(0.6)
    assert x.shape == (29,)
    assert x[0] == 0
    assert x[-1] == pytest.approx(39.6, abs=1e-12)
    assert x[10] == pytest.approx(1.5, abs=1e-12)  # 2.5 bays
    with pytest.raises(ValueError, match="sleeper_bay"):
        en15461.position_grid(0.0)


def test_weights_for_a_0_6_m_bay_checked_by_hand() -> None:
    """dx_n by hand for the 0.6 m grid [m], tolerance 1e-12 m; their sum is
    x_last + (x_last - x_prev) / 2 = 39.6 + 3.6 = 43.2 m."""
    by_hand = (
        [0.075]
        + [0.15] * 9
        + [
            0.225,
            0.3,
            0.3,
            0.45,
            0.6,
            0.6,
            0.6,
            0.9,
            1.2,
            1.8,
            2.4,
            2.4,
            3.0,
            3.6,
            3.6,
            3.6,
            3.6,
            5.4,
            7.2,
        ]
    )
    dx = en15461.position_weights(en15461.position_grid(0.6))
    np.testing.assert_allclose(dx, by_hand, rtol=0, atol=1e-12)
    assert dx.sum() == pytest.approx(43.2, abs=1e-12)


@pytest.mark.parametrize(
    ("positions", "message"),
    [
        ([0.0], "at least 2"),
        ([0.1, 0.2], "start at 0"),
        ([0, 0.2, 0.2], "increasing"),
        ([0, np.nan], "finite"),
    ],
)
def test_bad_positions_are_rejected(positions: list[float], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        en15461.position_weights(positions)


# ---------------------------------------------------------------- decay rate


@given(
    q=st.floats(min_value=0.05, max_value=0.99),
    n=st.integers(min_value=1, max_value=60),
    step=st.floats(min_value=0.01, max_value=2.0),
)
def test_uniform_grid_gives_a_geometric_series(q: float, n: int, step: float) -> None:
    """x_n = n h, |A_n|^2 / |A_0|^2 = q^n: sum = h (1/2 + q (1 - q^n) / (1 - q)) since the
    last weight is h too; DR = 4.343 / sum, relative tolerance 1e-10."""
    x = step * np.arange(n + 1)
    ms = q ** np.arange(n + 1)
    expected = C / (step * (0.5 + q * (1 - q**n) / (1 - q)))
    assert en15461.decay_rate(ms[None, :], x)[0] == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("beta", [0.05, 0.3, 1.0, 4.0])
def test_dense_grid_recovers_8_686_beta(beta: float) -> None:
    """One wave |A|^2 = exp(-2 beta x) on a fine (h = 1 mm), long (beta x_max = 20) grid:
    DR = 8.686 beta within 0.01 %."""
    x = np.arange(0, 20 / beta, 1e-3)
    ms = np.exp(-2 * beta * x)[None, :]
    rate = en15461.decay_rate(ms, x)[0]
    assert rate == pytest.approx(2 * C * beta, rel=1e-4)
    assert en15461.single_wave_decay_rate(beta) == pytest.approx(8.6859 * beta, rel=1e-4)


@pytest.mark.parametrize("rate", [0.5, 1.0, 2.0, 5.0])
def test_en15461_grid_measures_a_single_wave_within_1_percent(rate: float) -> None:
    """On the 29-point grid (0.6 m bay) a single wave of 0.5-5 dB/m is measured within 1 %
    (the grid's discretisation error; it over-reads slow waves, 0.314 for 0.3 dB/m, as the
    grid ends, and under-reads steep ones, 19.2 for 20 dB/m)."""
    x = en15461.position_grid(0.6)
    ms = 10 ** (-rate * x / 10)[None, :]
    assert en15461.decay_rate(ms, x)[0] == pytest.approx(rate, rel=0.01)


def test_decay_rate_rejects_non_positive_levels_and_bad_shapes() -> None:
    x = [0, 1.0]
    with pytest.raises(ValueError, match="> 0"):
        en15461.decay_rate([[1.0, 0.0]], x)
    with pytest.raises(ValueError, match="> 0"):
        en15461.decay_rate([[1.0, np.nan]], x)
    with pytest.raises(ValueError, match="positions"):
        en15461.decay_rate([[1.0, 0.5, 0.2]], x)


@given(scale=st.floats(min_value=1e-12, max_value=1e12))
def test_decay_rate_depends_on_ratios_only(scale: float) -> None:
    """Scaling the transfer function (any unit) leaves DR unchanged (rel 1e-12)."""
    x = en15461.position_grid(0.6)
    ms = np.exp(-0.2 * x)[None, :]
    a, b = en15461.decay_rate(ms, x), en15461.decay_rate(scale * ms, x)
    np.testing.assert_allclose(a, b, rtol=1e-12)


# ---------------------------------------------------------------- floor and checks


def test_floor_and_suitability_boundary() -> None:
    """DR_min = 4.343 / x_max = 0.10967 dB/m for the 0.6 m grid; DR = 2 DR_min is suitable,
    just below it is not."""
    x = en15461.position_grid(0.6)
    floor = en15461.decay_rate_floor(x)
    assert floor == pytest.approx(4.343 / 39.6, rel=1e-4)
    assert floor == pytest.approx(0.10967, abs=1e-5)
    edge = 2 * floor
    flags = en15461.above_floor([edge, edge * (1 - 1e-9), 10.0], x)
    assert flags.tolist() == [True, False, True]
    # A constant response (no decay at all) reads 4.343 / sum(dx) = 0.1005 dB/m < DR_min:
    flat = en15461.decay_rate(np.ones((1, 29)), x)[0]
    assert flat == pytest.approx(C / 43.2, rel=1e-12)
    assert not en15461.above_floor(flat, x)


def test_far_field_boundary_is_10_db() -> None:
    """Drop 10 lg(<A0^2>/<A_last^2>): exactly 10 dB passes, 9.99 dB fails."""
    ms = np.array([[1.0, 0.5, 0.1], [1.0, 0.5, 10**-0.999], [2.0, 1.0, 1e-4]])
    drop = en15461.far_field_drop(ms)
    np.testing.assert_allclose(drop, [10.0, 9.99, 43.0103], atol=1e-4)
    assert en15461.far_field_ok(drop).tolist() == [True, False, True]


def test_single_wave_just_above_2_dr_min_still_fails_the_far_field_check() -> None:
    """For one wave the far-field check (drop = DR x_max >= 10 dB) is stricter than
    DR >= 2 DR_min: on the 0.6 m grid it needs 10/39.6 = 0.2525 dB/m (0.1 dB/m tolerance
    of the boundary irrelevant: 0.24 fails, 0.26 passes)."""
    x = en15461.position_grid(0.6)
    for rate, ok in ((0.24, False), (0.26, True)):
        ms = 10 ** (-rate * x / 10)[None, :]
        result = from_band_levels([1000], np.sqrt(ms), x)
        assert bool(result.above_floor[0])
        assert bool(result.far_field_ok[0]) is ok
        assert bool(result.suitable[0]) is ok


# ---------------------------------------------------------------- band levels


def test_band_mean_square_is_the_energy_mean_of_the_lines_in_the_band() -> None:
    """Mean of |A|^2 over the lines with lower <= f < upper, each line weighted by the band
    width it covers (equal on equally spaced lines); NaN for an empty band."""
    bands = third_octave_bands(800, 1250)  # 800: 707.9-891.3, 1000: 891.3-1122, 1250
    f = np.array([700.0, 750.0, 850.0, bands.lower[1], 1000.0, 1010.0, 2000.0])
    a = np.array([[99.0], [1.0], [1j * 3.0], [2.0], [-4.0], [5.0], [99.0]])
    ms = en15461.band_mean_square(f, a, bands)
    assert ms.shape == (3, 1)
    assert ms[0, 0] == pytest.approx((1 + 9) / 2, rel=1e-12)  # two lines: equal widths
    # 891.3, 1000, 1010 Hz: widths 108.7, (108.7 + 10) / 2, 10
    d1, d2 = 1000.0 - bands.lower[1], 10.0
    weights = np.array([d1, (d1 + d2) / 2, d2])
    assert ms[1, 0] == pytest.approx(weights @ [4, 16, 25] / weights.sum(), rel=1e-12)
    assert np.isnan(ms[2, 0])


def test_mobility_accelerance_receptance_identical_when_the_shape_is_separable() -> None:
    """A(x, f) = g(f) h_band(x): the in-band frequency weighting cancels in the ratio, so
    receptance, mobility (i omega) and accelerance (-omega^2) give the same DR (rel 1e-12)."""
    bands = third_octave_bands(250, 2000)
    f = band_lines(bands, 12)
    x = en15461.position_grid(0.6)
    band = np.repeat(np.arange(len(bands)), 12)
    rate = 0.3 + 0.5 * band  # dB/m per band
    alpha = (1 + 0.3j * np.sin(f / 37))[:, None] * 10 ** (-rate[:, None] * x[None, :] / 20)
    omega = 2 * np.pi * f[:, None]
    dr = [
        from_transfer_function(f, a, x, bands=bands).decay_rate
        for a in (alpha, 1j * omega * alpha, -(omega**2) * alpha)
    ]
    np.testing.assert_allclose(dr[1], dr[0], rtol=1e-12)
    np.testing.assert_allclose(dr[2], dr[0], rtol=1e-12)


def test_mobility_and_accelerance_of_a_model_track_agree_within_10_percent() -> None:
    """On a real track the ratio varies inside a band, and the omega^2 (omega^4) weighting of
    mobility (accelerance) shifts the band mean: measured up to 4 % (8 %) over 100-5000 Hz
    for the stiff-pad track with dampers; here 250-1000 Hz, 8 lines, tolerance 10 %."""
    track = reference_track(pad="stiff", dampers=True)
    bands = third_octave_bands(250, 1000)
    f = band_lines(bands, 8)
    x = en15461.position_grid(track.sleeper_bay)
    n = model_supports(track.sleeper_bay, x)
    w = displacement(track, f, 0.5 * track.sleeper_bay + x, n_supports=n).values
    omega = 2 * np.pi * f[:, None]
    dr = [
        from_transfer_function(f, a, x, bands=bands).decay_rate
        for a in (w, 1j * omega * w, -(omega**2) * w)
    ]
    np.testing.assert_allclose(dr[1], dr[0], rtol=0.10)
    np.testing.assert_allclose(dr[2], dr[0], rtol=0.10)


def test_from_transfer_function_picks_the_bands_the_axis_spans() -> None:
    f = np.arange(0.0, 2501.0, 5.0)
    x = en15461.position_grid(0.6)
    a = np.exp(-0.1 * x)[None, :] * np.ones((f.size, 1))
    result = from_transfer_function(f, a, x)
    assert result.band.tolist()[0] == 100
    assert result.band.tolist()[-1] == 2000
    with pytest.raises(ValueError, match="no complete"):
        from_transfer_function(f[:5], a[:5], x)


# ---------------------------------------------------------------- result and limits


def test_result_limit_and_meets_limit() -> None:
    """ISO 3095:2013 vertical: no limit at 200 Hz, 2.0 at 250, 6.0 at 500 Hz."""
    x = en15461.position_grid(0.6)
    rate = np.array([1.0, 2.0, 5.0])
    ms = 10 ** (-rate[:, None] * x[None, :] / 10)
    result = from_band_levels([200, 250, 500], np.sqrt(ms), x)
    assert result.limits is ISO_3095_2013
    np.testing.assert_allclose(result.limit, [np.nan, 2.0, 6.0])
    assert result.has_limit.tolist() == [False, True, True]
    # 2.0 dB/m measured as 1.985 on this grid (single-wave discretisation): below 2.0.
    assert result.meets_limit.tolist() == [False, False, False]
    lateral = from_band_levels([200, 250, 500], np.sqrt(ms), x, direction="lateral")
    assert lateral.meets_limit.tolist() == [False, False, True]  # 4.97 >= 0.64
    with pytest.raises(ValueError, match="nominal"):
        from_band_levels([200, 251], np.sqrt(ms[:2]), x)


def test_reciprocity_justifies_one_force_at_mid_span() -> None:
    """Exciting at x_n and measuring at x_0 equals exciting at x_0 and measuring at x_n
    (Maxwell-Betti) for one and the same model (same attachments), relative tolerance
    1e-9; and the public solver, whose zone is centred on the force, agrees to 5e-4 with
    the zone length the virtual measurement uses (153 supports for 66 bays)."""
    track = reference_track(dampers=True)
    x0 = 0.5 * track.sleeper_bay
    xn = x0 + 2.5 * track.sleeper_bay
    f = np.array([300.0, 1000.0, 3000.0])
    omega = 2 * np.pi * f
    points, stiffness, _ = track.truncated_attachments(omega, 41, x0)
    rail = track.rail.properties
    a = truncated.solve(rail, omega, points, stiffness, x0, [xn]).response[:, 0]
    b = truncated.solve(rail, omega, points, stiffness, xn, [x0]).response[:, 0]
    np.testing.assert_allclose(b, a, rtol=1e-9)
    n = model_supports(track.sleeper_bay, en15461.position_grid(track.sleeper_bay))
    assert n >= 2 * 66 + 1
    a = displacement(track, f, [xn], force_position=x0, n_supports=n).values[:, 0]
    b = displacement(track, f, [x0], force_position=xn, n_supports=n).values[:, 0]
    np.testing.assert_allclose(b, a, rtol=5e-4)  # 0.004 dB


def test_virtual_measurement_shapes_and_solver() -> None:
    """Virtual measurement 250-400 Hz, 6 lines a band, truncated solver: shapes (n_band,), the
    29-point grid of the 0.544 m bay, a supported zone longer than the grid, decay within
    0.1-100 dB/m."""
    track = reference_track()
    result = virtual_measurement(track, fmin=250, fmax=400, lines_per_band=6, method="truncated")
    assert result.band.tolist() == [250, 315, 400]
    assert result.decay_rate.shape == (3,)
    assert result.band_mean_square.shape == (3, 29)
    assert result.positions[-1] == pytest.approx(66 * 0.544, abs=1e-12)
    assert result.solver is not None
    assert result.solver.n_supports is not None
    assert result.solver.n_supports * track.sleeper_bay / 2 > result.positions[-1]
    assert np.all((result.decay_rate > 0.1) & (result.decay_rate < 100))
    assert result.suitable.all()


def test_virtual_measurement_truncated_and_periodic_agree_within_0_5_percent() -> None:
    """Cross-check of two independent solvers: the EN 15461 value of the track with dampers
    at 630 Hz (damper band) and 2000 Hz, truncated (>= 153 supports) against the exact
    periodic solution, relative tolerance 0.5 %."""
    track = reference_track(dampers=True)
    options = {"fmin": 630.0, "fmax": 2000.0, "lines_per_band": 6}
    try:
        exact = virtual_measurement(track, method="periodic", **options)  # type: ignore[arg-type]
    except NotImplementedError:  # pragma: no cover - before the periodic solver existed
        pytest.skip("periodic solver not available")
    cut = virtual_measurement(track, method="truncated", **options)  # type: ignore[arg-type]
    np.testing.assert_allclose(cut.decay_rate, exact.decay_rate, rtol=0.005)


def test_principal_wave_band_rate_is_a_weighted_harmonic_mean() -> None:
    """DR_band = sum p / sum (p / DR): two lines of 1 and 3 dB/m, equal power -> 1.5 dB/m."""
    bands = third_octave_bands(1000, 1000)
    value = principal_wave_band_rate([950.0, 1050.0], [1.0, 3.0], [1.0, 1.0], bands)
    assert value[0] == pytest.approx(1.5, rel=1e-12)


def test_with_rail_noise_change_adds_columns_single_number_and_validity() -> None:
    """Decay rate doubled in every band: dL = -3.01 dB a band and -3.01 dB(A) overall
    (0.01 dB, the grid reads 1.985 for 2 dB/m and 0.993 for 1); the note says where it holds;
    different bands are refused."""
    x = en15461.position_grid(0.6)
    bands = [250, 500, 1000]

    def result(rate: float) -> EN15461Result:
        return from_band_levels(bands, np.sqrt(10 ** (-rate * x / 10)) * np.ones((3, 1)), x)

    both = with_rail_noise_change(result(2.0), result(1.0))
    np.testing.assert_allclose(both.extra["rail_noise_change_db"], -3.01, atol=0.01)
    assert both.rail_noise_change_a == pytest.approx(-3.01, abs=0.01)
    assert any("rail dominates" in note for note in both.notes)
    assert "rail dominates" in " ".join((EN15461Result.__doc__ or "").split())
    other = from_band_levels([250, 500], np.ones((2, 29)) * np.sqrt(10 ** (-x / 10)), x)
    with pytest.raises(ValueError, match="bands with and without"):
        with_rail_noise_change(result(2.0), other)


def test_virtual_measurement_lengthens_the_zone_until_the_tolerance_is_met() -> None:
    """Truncated solver at 3150 Hz with tolerance 1e-4: the zone grows past 153 supports
    (no TruncationWarning left) and then matches the periodic solution to 1e-4 relative."""
    track = reference_track(dampers=True)
    options = {"fmin": 3150.0, "fmax": 3150.0, "lines_per_band": 4}
    cut = virtual_measurement(track, method="truncated", tolerance=1e-4, **options)  # type: ignore[arg-type]
    assert cut.solver is not None
    assert cut.solver.n_supports is not None
    assert cut.solver.n_supports > 153
    assert cut.solver.error_estimate is not None
    assert cut.solver.error_estimate <= 1e-4
    try:
        exact = virtual_measurement(track, method="periodic", **options)  # type: ignore[arg-type]
    except NotImplementedError:  # pragma: no cover
        pytest.skip("periodic solver not available")
    np.testing.assert_allclose(cut.decay_rate, exact.decay_rate, rtol=1e-4)
