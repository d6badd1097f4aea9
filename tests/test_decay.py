"""Track decay rate from a rail field (spec/model.md §7, standards.md single-wave decay)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from trackdecay import decay
from trackdecay.bands import third_octave_bands

BANDS = third_octave_bands(100, 2000)


def _single_wave(beta: float, step: float, n_points: int, n_sub: int = 8) -> tuple:
    """Field exp(-(beta + i k) x) on a partition, same decay in every band."""
    nodes = decay.band_nodes(BANDS.lower, BANDS.upper, n_sub)
    frequency, _ = decay.unique_nodes(nodes)
    x = decay.partition(0.0, step, n_points)
    k = 2 * np.pi * frequency / 300.0  # any phase, it must not matter
    field = np.exp(-(beta + 1j * k[:, None]) * x[None, :])
    return frequency, field


@pytest.mark.parametrize("beta", [0.02, 0.1, 0.3])
def test_single_wave_gives_8686_beta(beta: float) -> None:
    """standards.md: a wave exp(-beta x) decays at 8.686 beta dB/m; paper weights, L/32 step,
    partition long enough for 60 dB of decay: within 1 %."""
    step = 0.544 / 32
    n = int(np.ceil(60 / (8.686 * beta) / step))
    frequency, field = _single_wave(beta, step, n)
    tdr = decay.decay_rate(frequency, field, step, BANDS.lower, BANDS.upper)
    assert tdr.shape == (len(BANDS),)
    np.testing.assert_allclose(tdr, 8.686 * beta, rtol=0.01)


def test_trapezoid_weights_remove_the_left_sum_bias() -> None:
    """With dx/2 at x_0 a strongly decaying wave (20 dB/m) is right to 0.1 %; the paper's
    left Riemann sum is low by about beta dx (here 3.9 %)."""
    beta, step = 20 / 8.686, 0.544 / 32
    frequency, field = _single_wave(beta, step, 400)
    trap = decay.decay_rate(frequency, field, step, BANDS.lower, BANDS.upper, "trapezoid")
    paper = decay.decay_rate(frequency, field, step, BANDS.lower, BANDS.upper, "paper")
    np.testing.assert_allclose(trap, 20.0, rtol=1e-3)
    np.testing.assert_allclose(paper, 20.0 / (1 + beta * step), rtol=0.003)


@given(
    scale=st.complex_numbers(
        min_magnitude=1e-12, max_magnitude=1e6, allow_nan=False, allow_infinity=False
    )
)
def test_tdr_unchanged_by_scale_factor(scale: complex) -> None:
    """TDR depends only on ratios: any complex factor on w leaves it unchanged (1e-10)."""
    rng = np.random.default_rng(3)
    frequency, field = _single_wave(0.2, 0.02, 200, 4)
    field = field * (1 + 0.3 * rng.standard_normal(field.shape))
    ref = decay.decay_rate(frequency, field, 0.02, BANDS.lower, BANDS.upper)
    got = decay.decay_rate(frequency, scale * field, 0.02, BANDS.lower, BANDS.upper)
    np.testing.assert_allclose(got, ref, rtol=1e-10)


def test_no_decay_gives_the_floor() -> None:
    """A field that does not decay gives 4.343 / extent (EN 15461 DR_min), 1e-12."""
    frequency, field = _single_wave(0.0, 0.05, 100, 2)
    tdr = decay.decay_rate(frequency, field, 0.05, BANDS.lower, BANDS.upper)
    np.testing.assert_allclose(tdr, decay.floor_decay_rate(100 * 0.05), rtol=1e-12)


def test_band_mean_square_of_constant_and_linear_power() -> None:
    """Trapezoid band average: |w|^2 = a + b omega is integrated exactly; <w^2> has the 1/2."""
    nodes = decay.band_nodes([100.0], [200.0], 3)
    omega = 2 * np.pi * nodes[0]
    field = np.sqrt(2.0 + 1e-3 * omega)[:, None]
    got = decay.band_mean_square(nodes[0], field, [100.0], [200.0])
    expected = 0.5 * (2.0 + 1e-3 * 2 * np.pi * 150.0)
    np.testing.assert_allclose(got, [[expected]], rtol=1e-12)


def test_unique_nodes_share_band_edges() -> None:
    """Contiguous base-10 bands share their edges: 14 bands x 8 intervals -> 113 nodes."""
    nodes = decay.band_nodes(BANDS.lower, BANDS.upper, 8)
    frequency, index = decay.unique_nodes(nodes)
    assert frequency.size == 14 * 8 + 1
    np.testing.assert_allclose(frequency[index], nodes, rtol=1e-12)


def test_errors_name_the_problem() -> None:
    with pytest.raises(ValueError, match="fewer than 2 frequencies"):
        decay.band_mean_square([150.0], np.ones((1, 3)), [100.0], [200.0])
    with pytest.raises(ValueError, match="step must be > 0"):
        decay.partition(0.0, 0.0, 10)
    with pytest.raises(ValueError, match="weights"):
        decay.decay_rate_from_levels(np.ones((1, 3)), 0.1, "simpson")  # type: ignore[arg-type]


@pytest.mark.parametrize("position", ["midspan", "above_sleeper", 0.13])
def test_floquet_closed_form_equals_the_direct_partition_sum(position: str | float) -> None:
    """The closed-form Floquet partition sum (one period of two Floquet waves, geometric
    series) gives the same TDR as summing the periodic field at all 1024 points of a 32-bay
    partition (1e-10), with dampers, at mid-span, above a sleeper and 0.13 m from it."""
    import trackdecay as td
    from trackdecay.decay_result import decay_rate_values
    from trackdecay.response import resolve_position

    track = td.reference_track("soft", "tamped", "short", dampers=True)
    bands = third_octave_bands(500, 1250)
    fast, _, n = decay_rate_values(track, position, bands.lower, bands.upper, 32, 1 / 32, 3)
    x0, _ = resolve_position(track, position)
    step = track.sleeper_bay / 32
    frequency, _ = decay.unique_nodes(decay.band_nodes(bands.lower, bands.upper, 3))
    field = td.displacement(track, frequency, decay.partition(x0, step, n), x0).values
    direct = decay.decay_rate(frequency, field, step, bands.lower, bands.upper)
    np.testing.assert_allclose(fast, direct, rtol=1e-10)


def test_geometric_sum_near_one() -> None:
    """sum_{m<N} q^m from ln q: (q^N - 1)/(q - 1) for |ln q| from 1e-14 to 10 (1e-13, against
    the direct sum), N where q = 1 (an undamped wave)."""
    logs = np.array([0.0, -1e-14 + 1e-15j, -1e-8 + 0.3j, -0.01 - 2.0j, -10.0 + 1.0j])
    got = decay.geometric_sum(logs, 192)
    direct = np.array([np.sum(np.exp(z * np.arange(192))) for z in logs])
    np.testing.assert_allclose(got, direct, rtol=1e-13)
    assert got[0] == 192


def test_track_decay_rate_result() -> None:
    """DecayRate wiring: shapes (n_band,), settings, floor 4.343/extent, TDR above the floor,
    and dampers raise the soft-pad TDR in the 630 Hz band (by > 1 dB/m)."""
    import trackdecay as td

    bands = third_octave_bands(400, 1000)
    bare = td.track_decay_rate(td.reference_track(), "above_sleeper", bands, points_per_band=4)
    damped = td.track_decay_rate(
        td.reference_track(dampers=True), "above_sleeper", bands, points_per_band=4
    )
    assert bare.values.shape == bare.band.shape == (5,)
    assert bare.position == 0.0
    assert bare.position_label == "above_sleeper"
    assert bare.settings["partition_extent_bays"] == pytest.approx(192)
    assert bare.floor == pytest.approx(4.343 / (192 * 0.544), rel=1e-3)
    assert np.all(bare.values > bare.floor)
    i630 = list(bands.nominal).index(630)
    assert damped.values[i630] - bare.values[i630] > 1.0


def test_decay_rate_plot_draws_one_line() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import trackdecay as td

    result = td.track_decay_rate(
        td.reference_track(), bands=third_octave_bands(400, 500), points_per_band=2
    )
    ax = result.plot()
    assert len(ax.lines) == 1
    assert ax.get_ylabel() == "Track decay rate [dB/m]"
    plt.close("all")


@pytest.mark.slow
def test_default_partition_and_points_per_band_are_converged() -> None:
    """benchmarks/tdr_convergence.py in short: doubling the default partition extent and N_f
    changes the TDR of all 32 scenarios of the reference study, 100-2000 Hz, by < 0.1 %."""
    from trackdecay import study
    from trackdecay.decay_result import PARTITION_EXTENT_BAYS, POINTS_PER_BAND

    grid = study.reference_grid()
    default = study.StudySettings()
    finer = study.StudySettings(
        partition_extent_bays=2 * PARTITION_EXTENT_BAYS, points_per_band=2 * POINTS_PER_BAND
    )
    for key, track in grid.tracks.items():
        for pos in default.positions:
            a, _ = study.decay_rates(track, pos, default, BANDS.lower, BANDS.upper)
            b, _ = study.decay_rates(track, pos, finer, BANDS.lower, BANDS.upper)
            np.testing.assert_allclose(a, b, rtol=1e-3, err_msg=f"{key} {pos}")
