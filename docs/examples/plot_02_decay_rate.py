"""
Track decay rate with and without rail dampers
==============================================

The track decay rate (TDR) as the reference study defines it (:spec:`model.md §7`): the
band-averaged field along a partition of 192 bays, per one-third-octave band
100-2000 Hz, for a force at mid-span and above a sleeper. The rail dampers lift the decay
rate around their tuning frequency, where the bare track's waves travel far.
"""

import matplotlib.pyplot as plt
import numpy as np

import trackdecay as td

fig, ax = plt.subplots(figsize=(7, 4.5))
for dampers, style in ((False, "--"), (True, "-")):
    track = td.reference_track(pad="soft", ballast="tamped", bay="short", dampers=dampers)
    for position, colour in (("midspan", "C0"), ("above_sleeper", "C1")):
        tdr = td.track_decay_rate(track, position)
        label = f"{position.replace('_', ' ')}, {'with' if dampers else 'without'} dampers"
        tdr.plot(ax=ax, label=label, linestyle=style, color=colour)
ax.set_title("Soft pad, tamped ballast, 0.544 m bay")
fig.tight_layout()

# %%
# The rail-noise change the dampers promise, ``10 lg(TDR_without / TDR_with)`` per band
# (negative = quieter; the rail-radiated part only, see the pass-by example):
bare = td.track_decay_rate(td.reference_track(dampers=False), "midspan")
damped = td.track_decay_rate(td.reference_track(dampers=True), "midspan")
change = 10 * np.log10(bare.values / damped.values)
for band, value in zip(bare.band, change, strict=True):
    print(f"{band:6.0f} Hz  {value:+5.1f} dB")
