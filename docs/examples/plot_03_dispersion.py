"""
Floquet dispersion of the periodic track
========================================

The exact periodic solver describes the infinite track by its Floquet waves: per period a
wave is multiplied by ``exp(-mu)``. The least attenuated (principal) wave decays by
``8.686 Re(mu) / L`` dB/m; where the undamped track has no propagating wave (a stop band,
shaded) even the principal wave is evanescent. Dampers add a broad attenuation around their
tuning.
"""

import matplotlib.pyplot as plt
import numpy as np

import trackdecay as td

frequency = np.arange(10, 2501, 2.0)  # [Hz]
fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
for dampers in (False, True):
    track = td.reference_track(dampers=dampers)
    waves = td.propagation(track, frequency)
    label = "with dampers" if dampers else "without dampers"
    waves.plot(ax=top, label=label)
    bottom.plot(frequency, waves.wavenumber, label=label)
top.set_xlabel("")
bottom.set_xlabel("Frequency [Hz]")
bottom.set_ylabel("Wavenumber Im(mu)/L [rad/m]")
bottom.grid(True, alpha=0.3)
bottom.legend()
fig.tight_layout()

# %%
# The stop bands of the bare track (pinned-pinned and support resonances):
waves = td.propagation(td.reference_track(dampers=False), frequency)
start = None
for f, stop in zip(frequency, waves.stop_band, strict=True):
    if stop and start is None:
        start = f
    elif not stop and start is not None:
        print(f"stop band {start:6.0f} - {f:6.0f} Hz")
        start = None
