"""
From decay rates to pass-by noise
=================================

``10 lg(TDR_without / TDR_with)`` is the change of the sound the rail radiates. A passing
train's rolling noise also comes from the wheels, which a track treatment leaves unchanged.
:func:`trackdecay.pass_by_change` splits the CNOSSOS-EU rolling noise into its track and
vehicle terms and applies the decay-rate change to the track term only: the pass-by benefit
(total) is smaller than the rail-only number.
"""

import matplotlib.pyplot as plt

import trackdecay as td

bands = td.third_octave_bands(100, 5000)
without = td.track_decay_rate(td.reference_track(dampers=False), "midspan", bands)
with_dampers = td.track_decay_rate(td.reference_track(dampers=True), "midspan", bands)
change = td.pass_by_change(without, with_dampers, speed=130 / 3.6, track_class="M/S")

fig, (levels, changes) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
change.plot(ax=levels)
change.plot_change(ax=changes)
fig.tight_layout()

# %%
# The A-weighted single numbers (negative = quieter):
print(f"rail-radiated sound only: {change.a_weighted_rail_change:+.2f} dB(A)")
print(f"total pass-by rolling noise: {change.a_weighted_total_change:+.2f} dB(A)")
