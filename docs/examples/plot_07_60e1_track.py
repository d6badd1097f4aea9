"""
A 60E1 track with a frequency-dependent pad
===========================================

Real components: the 60E1 rail from the library, a rail pad whose stiffness rises with
frequency (a fractional Zener element) on a B70 concrete sleeper. The hysteretic pad of the
same static stiffness and constant loss factor shows what the frequency dependence changes:
a stiffer pad at high frequency moves the pinned-pinned and support resonances.
"""

import matplotlib.pyplot as plt
import numpy as np

import trackdecay as td

zener = td.FractionalZener(
    static_stiffness=150e6, stiffness_ratio=3.0, relaxation_time=2e-5, order=0.5
)
constant = td.RailPad(150e6, 0.25)
frequency = np.arange(20, 3001, 2.0)  # [Hz]

fig, (pad_axes, receptance_axes) = plt.subplots(2, 1, figsize=(7, 7))
stiffness = zener.dynamic_stiffness(2 * np.pi * frequency)
pad_axes.semilogx(frequency, stiffness.real / 1e6, label="Re K (fractional Zener)")
pad_axes.semilogx(frequency, stiffness.imag / 1e6, label="Im K (fractional Zener)")
pad_axes.axhline(150, color="k", linestyle="--", label="Re K (hysteretic pad)")
pad_axes.set_ylabel("Pad stiffness [MN/m]")
pad_axes.grid(True, which="both", alpha=0.3)
pad_axes.legend()

for pad, label in ((constant, "hysteretic pad, 150 MN/m"), (zener, "fractional Zener pad")):
    support = td.Support(pad, td.sleeper("B70"), td.Ballast("100 MN/m", 0.6))
    track = td.Track(td.rail("60E1"), support, "600 mm", name=label)
    td.receptance(track, frequency, "midspan").plot(ax=receptance_axes)
receptance_axes.set_title("60E1 on B70 sleepers, 0.6 m bay, force at mid-span")
fig.tight_layout()
