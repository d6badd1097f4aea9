"""
Receptance of the reference track
=================================

The point receptance ``w(x_F) / F`` of the reference study's track (soft pad, tamped
ballast, 0.544 m bay, with rail dampers), for a force at mid-span and above a sleeper, as in
the paper's Fig. 2. The exact periodic (Floquet) solver computes the 2491-line sweep in a few
tens of milliseconds.
"""

import matplotlib.pyplot as plt
import numpy as np

import trackdecay as td

track = td.reference_track(pad="soft", ballast="tamped", bay="short", dampers=True)
frequency = np.arange(10, 2501, 1.0)  # [Hz]

fig, ax = plt.subplots(figsize=(7, 4))
for position in ("midspan", "above_sleeper"):
    r = td.receptance(track, frequency, position=position)
    r.plot(ax=ax, label=position.replace("_", " "))
ax.set_title("Reference track with rail dampers")
fig.tight_layout()

# %%
# The result carries the frequency [Hz], the complex values [m/N] and how they were
# computed:
r = td.receptance(track, frequency, position="midspan")
print(r.solver.describe())
print(f"|alpha| at 100 Hz: {abs(r.values[90]):.3e} m/N")
