"""Frequency blocks of the periodic solver and of the TDR's partition sums (issue 15 item 1):
every step is per frequency, so a block gives the same numbers, bit for bit unless it leaves
a single frequency to a basis (numpy's loops for one element round differently)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from trackdecay import decay, periodic
from trackdecay.model import Track
from trackdecay.presets import RAIL_49, RAIL_DAMPER, reference_track

RAIL = RAIL_49.properties


@pytest.mark.parametrize("bays", [1, 10])
def test_blocks_change_no_result(bays: int) -> None:
    """Blocks of 1, 7 and more than the grid (23 frequencies, 2 Hz to 2.5 kHz: state- and
    wave-basis rows; a 10-bay cell with dampers also has rows solved again at the force)
    give the solution and the partition sums of one block exactly (blocks of 1: to 1e-11,
    rounding amplified near the switch of bases), and these equal the closed-form sum of the
    amplitudes of one period."""
    track = Track(RAIL_49, reference_track().support, 0.6, RAIL_DAMPER, None, bays)
    omega = 2 * np.pi * np.geomspace(2.0, 2500.0, 23)
    positions, stiffness = track.cell_attachments(omega)
    step, count, force = track.sleeper_bay / 32, 32 * bays, 0.222
    whole = periodic.solve_floquet(RAIL, omega, positions, stiffness, track.period, block=23)
    response = periodic.point_response(whole, force)
    assert whole.state_rows.size
    assert whole.wave.rows.size
    assert (response.shifted is not None) == (bays == 10)
    amplitudes = periodic.partition_amplitudes(response, step, count)
    expected = (
        decay.floquet_partition_power(amplitudes, whole.multipliers[:, :2], 3),
        np.abs(response.receptance) ** 2,
    )
    for block in (1, 7, 30):
        solution = periodic.solve_floquet(
            RAIL, omega, positions, stiffness, track.period, block=block
        )
        got = periodic.partition_power(solution, force, step, count, 3, block=block)
        if block == 1:  # one element at a time: to rounding, times the conditioning of the
            # 10-bay cell's wave basis near the switch (periodic.md: 2e-8 there)
            for value, reference in zip(got, expected, strict=True):
                np.testing.assert_allclose(value, reference, rtol=1e-11)
            continue
        np.testing.assert_array_equal(solution.multipliers, whole.multipliers)
        np.testing.assert_array_equal(solution.ports, whole.ports)
        np.testing.assert_array_equal(solution.wave.sources, whole.wave.sources)
        np.testing.assert_array_equal(solution.state.starts, whole.state.starts)
        for value, reference in zip(got, expected, strict=True):
            np.testing.assert_array_equal(value, reference)


def test_blocks_cover_the_grid_evenly() -> None:
    """Blocks of at most ``block`` frequencies, in order, sizes within one of each other."""
    for n, block in ((897, 64), (23, 7), (5, 30), (1, 1)):
        blocks = periodic.frequency_blocks(n, block)
        sizes = [b.stop - b.start for b in blocks]
        assert blocks[0].start == 0
        assert blocks[-1].stop == n
        assert all(a.stop == b.start for a, b in itertools.pairwise(blocks))
        assert max(sizes) <= block
        assert max(sizes) - min(sizes) <= 1


def test_block_must_hold_a_frequency() -> None:
    """A block of no frequency is refused (ValueError naming the value)."""
    with pytest.raises(ValueError, match="block must be >= 1"):
        periodic.frequency_blocks(10, 0)
