"""Irregular tracks, layer 2 (src/trackdecay/irregular_track.py, irregular_response.py):
validation, the zone's point changes, the regular-zone limits of receptance and TDR, the
truncated solver with the same layout (irregular.md: <= 0.1 %), passivity of random zones,
and the reusable background of the Monte Carlo API."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import trackdecay as td
from trackdecay import truncated
from trackdecay.irregular import response as ir
from trackdecay.irregular import track as it
from trackdecay.model import Ballast, RailPad, Support
from trackdecay.presets import HALF_SLEEPER, RAIL_DAMPER

TRACK = td.reference_track(dampers=True)
BAY = TRACK.sleeper_bay


def _soft(support: Support, factor: float) -> Support:
    return dataclasses.replace(
        support, pad=RailPad(support.pad.stiffness * factor, support.pad.loss_factor)
    )


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (
            lambda: it.IrregularTrack(TRACK, 1.0, 0.5, (), ()),
            r"IrregularTrack.end must be > start = 1 m, got 0.5",
        ),
        (
            lambda: it.IrregularTrack(TRACK, 0.0, 1.0, (0.2, 0.4), (TRACK.support,)),
            r"IrregularTrack.supports must hold one entry per position: 2 positions, 1 supports",
        ),
        (
            lambda: it.IrregularTrack(TRACK, 0.0, 1.0, (1.2,), (TRACK.support,)),
            r"support_positions: 1.2 m is outside the zone \[0, 1\) m",
        ),
        (
            lambda: it.IrregularTrack(TRACK, 0.0, 1.0, (0.2,), (RAIL_DAMPER,)),  # type: ignore[arg-type]
            r"IrregularTrack.supports must hold Support objects or None",
        ),
        (
            lambda: it.IrregularTrack(
                TRACK, 0.0, 1.0, (0.2,), (TRACK.support,), (0.2 + 1e-8,), (RAIL_DAMPER,)
            ),
            r"two attachments at 0.2 m and 0.20000001 m",
        ),
        (
            # a zone support next to the regular support just outside the zone
            lambda: it.IrregularTrack(TRACK, 0.0, BAY, (BAY - 1e-8,), (TRACK.support,)),
            r"two attachments at",
        ),
        (lambda: it.zone(TRACK, 0, 0), r"zone: n_bays must be an integer >= 1, got 0"),
        (
            lambda: it.zone(TRACK, 0, 3, support_offsets=[0.0, 0.6, 0.0]),
            r"support_offsets must keep the supports in their order",
        ),
        (
            lambda: it.zone(TRACK, 0, 3, supports=[TRACK.support]),
            r"zone: supports must hold 3 entries, got 1",
        ),
        (
            lambda: it.zone(TRACK, 0, 3, dampers=[None]),
            r"zone: dampers must hold 3 entries \(one per regular damper in the zone\)",
        ),
        (
            lambda: it.zone(TRACK, 2, 3, support_offsets=[-0.3, 0.0, 0.0]),
            r"past the attachment at 0.816 m of the previous bay",
        ),
    ],
)
def test_validation_names_the_problem(make, message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match=message):
        make()


def test_zone_changes_relative_to_the_regular_track() -> None:
    """The regular zone has no change (or K = 0 changes kept with keep_zero); a hanging
    sleeper is -k_t at its support; a moved support is -k_t at the old place and +k_t at the
    new one, and the damper of each bay next to it keeps its fraction of the bay; a missing
    damper is -k_d; a softer pad is k_t,new - k_t (irregular.md)."""
    omega = 2 * np.pi * np.array([80.0, 900.0])
    kt = TRACK.support.dynamic_stiffness(omega)
    assert TRACK.damper is not None
    kd = TRACK.damper.dynamic_stiffness(omega)
    regular = it.zone(TRACK, 2, 4)
    assert regular.changes(omega)[0].size == 0
    x, dk = regular.changes(omega, keep_zero=True)
    np.testing.assert_allclose(x, (2 + np.arange(8) / 2) * BAY)
    assert not dk.any()
    soft = _soft(TRACK.support, 0.5)
    zone = it.zone(
        TRACK,
        2,
        4,
        support_offsets=[0.0, 0.0, 0.02, 0.0],
        supports=[TRACK.support, None, soft, TRACK.support],
        dampers=[TRACK.damper, TRACK.damper, None, TRACK.damper],
    )
    x, dk = zone.changes(omega)
    new_support = 4 * BAY + 0.02
    moved_damper = 3.5 * BAY + 0.01  # bay 3 now ends at the moved support
    np.testing.assert_allclose(
        x, [3 * BAY, 3.5 * BAY, moved_damper, 4 * BAY, new_support, 4.5 * BAY]
    )
    soft_k = soft.dynamic_stiffness(omega)
    np.testing.assert_allclose(dk, np.stack([-kt, -kd, kd, -kt, soft_k, -kd], axis=1))
    # layout: the regular track outside, the zone inside
    lx, lk = zone.layout(omega, 0.0, 8 * BAY)
    assert 3 * BAY not in lx
    np.testing.assert_allclose(lk[:, np.isclose(lx, new_support)][:, 0], soft_k)
    assert lx.size == 16 - 1 - 1  # one hanging sleeper, one missing damper


def test_regular_zone_gives_the_periodic_receptance_and_tdr() -> None:
    """A zone of 10 bays with the track's own layout (and one with every pad replaced by an
    identical one) gives the periodic receptance to 1e-12 and the periodic TDR
    (trackdecay.track_decay_rate, same settings) to 1e-10 at mid-span and above a sleeper."""
    f = np.arange(10.0, 2501.0, 20.0)
    zone = it.zone(TRACK, 0, 10, supports=[dataclasses.replace(TRACK.support)] * 10)
    for label, x in (("midspan", 0.5 * BAY), ("above_sleeper", 0.0)):
        got = ir.receptance(zone, f, x)
        want = td.receptance(TRACK, f, label)  # type: ignore[arg-type]
        np.testing.assert_allclose(got.values, want.values, rtol=1e-12)
    tdr = ir.track_decay_rates(zone, [0.5 * BAY, 0.0])
    for got, label in zip(tdr, ("midspan", "above_sleeper"), strict=True):
        want = td.track_decay_rate(TRACK, label)  # type: ignore[arg-type]
        np.testing.assert_allclose(got.values, want.values, rtol=1e-10)
        assert got.settings == want.settings


def _irregular_zone() -> it.IrregularTrack:
    """10 bays: spacing scatter, a hanging sleeper, a soft and a stiff pad, two missing
    dampers and one damper added off the regular places."""
    rng = np.random.default_rng(7)
    supports = [TRACK.support] * 10
    supports[3] = None
    supports[5] = _soft(TRACK.support, 0.4)
    supports[6] = _soft(TRACK.support, 3.0)
    dampers = [TRACK.damper] * 10
    dampers[1] = dampers[7] = None
    base = it.zone(
        TRACK,
        -5,
        10,
        support_offsets=rng.normal(0, 0.02, 10) * (np.arange(10) > 0),
        supports=supports,
        dampers=dampers,
    )
    return dataclasses.replace(
        base,
        damper_positions=(*base.damper_positions, -1.0 * BAY + 0.1),
        dampers=(*base.dampers, RAIL_DAMPER),
    )


def test_against_the_truncated_solver_with_the_same_layout() -> None:
    """The same irregular layout in the truncated solver with N = 1201 supports (the zone is
    10 bays of 650 m of supported rail): point receptance at three positions (in, at the
    edge of and beside the zone) and the field 5 m either side agree within 1e-6 from 10 to
    2500 Hz (irregular.md asks 0.1 %; measured 6e-12, the truncated solver is converged
    there: its regular-track error against the periodic one is checked below 1e-4)."""
    zone = _irregular_zone()
    f = np.arange(10.0, 2501.0, 7.0)
    omega = 2 * np.pi * f
    n = 1201
    lo, hi = -(n // 2) * BAY, (n // 2 + 1) * BAY
    pos, stiff = zone.layout(omega, lo, hi)
    reg_pos, reg_stiff = it.regular_attachments(TRACK, omega, lo, hi)
    rail = TRACK.rail.properties
    background = ir.prepare(TRACK, f)
    for xf in (-2.1, 0.5 * BAY - 5 * BAY, 3.0):
        xr = np.array([xf, xf - 5.0, xf + 5.0])
        exact = ir.displacement(zone, background, xr, xf).values
        trunc = truncated.solve(rail, omega, pos, stiff, xf, xr).response
        assert np.max(np.abs(trunc / exact - 1)) < 1e-6  # irregular.md asks 1e-3
        regular = truncated.solve(rail, omega, reg_pos, reg_stiff, xf, [xf]).response[:, 0]
        periodic = td.receptance(TRACK, f, xf).values
        assert np.max(np.abs(regular / periodic - 1)) < 1e-4


@st.composite
def _random_zones(draw: st.DrawFn) -> it.IrregularTrack:
    """Random passive zones of 1-12 bays on a random reference track."""
    track = td.reference_track(
        pad=draw(st.sampled_from(["soft", "stiff"])), dampers=draw(st.booleans())
    )
    k = draw(st.integers(1, 12))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    supports = [
        None
        if rng.random() < 0.2
        else Support(
            RailPad(track.support.pad.stiffness * rng.lognormal(0, 0.5), rng.uniform(0, 0.5)),
            HALF_SLEEPER,
            Ballast(40e6 * rng.lognormal(0, 0.5), rng.uniform(0, 1)),
        )
        for _ in range(k)
    ]
    n_dampers = k if track.has_dampers else 0
    dampers = [None if rng.random() < 0.3 else track.damper for _ in range(n_dampers)]
    offsets = rng.uniform(-0.05, 0.05, k) * (np.arange(k) > 0)
    return it.zone(track, 0, k, support_offsets=offsets, supports=supports, dampers=dampers)


@settings(max_examples=20, deadline=None)
@given(_random_zones(), st.lists(st.floats(10, 3000), min_size=1, max_size=5), st.floats(-1, 7))
def test_passivity_of_random_zones(
    zone: it.IrregularTrack, frequency: list[float], x: float
) -> None:
    """Any zone of passive components (pads, ballast, hanging sleepers, missing dampers,
    scattered spacing): Im(point receptance) <= 0 anywhere (model.md §1), to 1e-9 of |alpha|."""
    alpha = ir.receptance(zone, np.sort(frequency), x).values
    assert np.all(np.isfinite(alpha))
    assert np.all(alpha.imag <= 1e-9 * np.abs(alpha))


def test_background_reuse_and_bounded_cache() -> None:
    """The Monte Carlo call with a prepared background equals the one-off call; offsets that
    recur are kept, offsets met once are not, and the cache never holds more than
    CACHE_OFFSETS offsets."""
    f = np.arange(50.0, 2001.0, 50.0)
    background = ir.prepare(TRACK, f)
    zone = _irregular_zone()
    fresh = np.stack([ir.receptance(zone, f, x).values for x in (0.1, -1.4)], axis=1)
    for _ in range(3):
        got = ir.receptance_values(zone, background, [0.1, -1.4])
        np.testing.assert_allclose(got, fresh, rtol=1e-13)
    cache = background._cache
    assert 0 < len(cache.row) <= ir.CACHE_OFFSETS
    rng = np.random.default_rng(0)
    for _ in range(4):  # scattered spacing: new offsets every time
        z = it.zone(TRACK, 0, 40, support_offsets=rng.normal(0, 0.01, 40))
        ir.receptance_values(z, background, [5.0])
    assert len(cache.row) <= ir.CACHE_OFFSETS
    kept = len(cache.row)
    z = it.zone(TRACK, 0, 40, support_offsets=rng.normal(0, 0.01, 40))
    ir.receptance_values(z, background, [5.0])
    assert len(cache.row) == kept  # offsets seen once are not kept
    with pytest.raises(ValueError, match="another track"):
        ir.receptance_values(it.zone(td.reference_track(), 0, 2), background, [0.0])
    with pytest.raises(ValueError, match="band nodes"):
        ir.decay_rate_values(zone, background, [0.0])


def test_results_shapes_and_labels() -> None:
    """Receptance (n_freq,), WaveField (n_freq, n_x), one DecayRate (n_band,) per force, all
    labelled with the solver; the decay rate of a zone without dampers over 10 bays is lower
    than the regular track's in the 500-1000 Hz bands where the dampers act."""
    f = np.array([100.0, 500.0, 1000.0])
    zone = it.zone(TRACK, 0, 10, dampers=[None] * 10, name="no dampers")
    r = ir.receptance(zone, f, 0.272)
    assert r.values.shape == (3,)
    assert r.solver.method == "irregular"
    assert r.label == "no dampers"
    w = ir.displacement(zone, f, np.linspace(-2, 8, 11), 0.272)
    assert w.values.shape == (3, 11)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tdr = ir.track_decay_rates(zone, [0.272, 2.0], bands=td.bands.third_octave_bands(400, 1250))
    assert len(tdr) == 2
    assert tdr[0].values.shape == (6,)
    regular = td.track_decay_rate(TRACK, "midspan", bands=td.bands.third_octave_bands(400, 1250))
    assert np.all(tdr[0].values[1:5] < regular.values[1:5])


def test_spacing_scatter_lowers_the_pinned_pinned_peak() -> None:
    """10 % random sleeper spacing over 40 bays of the soft-pad track (zone length kept):
    the mid-span receptance peak near the pinned-pinned frequency, averaged over 10 seeded
    realisations, is at least 10 % below the regular track's (issue 16; Wu & Thompson,
    Acustica 86, 2000: spacing scatter suppresses the pinned-pinned resonance)."""
    track = td.reference_track()
    bay = track.sleeper_bay
    f = np.arange(700.0, 1500.0, 2.0)
    regular = td.receptance(track, f, "midspan").magnitude.max()
    background = ir.prepare(track, f)
    rng = np.random.default_rng(3)
    n = 40
    peaks = []
    for _ in range(10):
        edges = np.concatenate([[0.0], np.cumsum(bay * (1 + 0.1 * rng.standard_normal(n)))])
        x = edges[:n] * (n * bay / edges[n])
        zone = it.zone(track, 0, n, support_offsets=x - np.arange(n) * bay)
        mid = 0.5 * (zone.support_positions[20] + zone.support_positions[21])
        peaks.append(np.abs(ir.receptance_values(zone, background, [mid])).max())
    assert np.mean(peaks) < 0.9 * regular


def test_tdr_direct_partition_sum_equals_the_closed_form(monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the closed-form Floquet sum past the zone is refused (forced here for every
    other frequency), the partition is summed point by point: the same TDR to 1e-9."""
    zone = _irregular_zone()
    bands = td.bands.third_octave_bands(200, 1600)
    background = ir.prepare(TRACK, ir.decay_frequencies(bands))
    closed = ir.decay_rate_values(zone, background, [-2.1, 3.0], bands)
    original = td.decay.partition_power_from_periods
    refused = []

    def refuse_some(periods, multipliers, n_periods, tolerance=1e-6):  # type: ignore[no-untyped-def]
        power, ok = original(periods, multipliers, n_periods, tolerance)
        refused.append(ok.size // 2)
        ok = ok & (np.arange(ok.size) % 2 == 0)
        return np.where(ok[:, None], power, np.nan), ok

    monkeypatch.setattr(td.decay, "partition_power_from_periods", refuse_some)
    direct = ir.decay_rate_values(zone, background, [-2.1, 3.0], bands)
    assert len(refused) == 2
    np.testing.assert_allclose(direct, closed, rtol=1e-9)
