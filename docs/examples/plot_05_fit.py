"""
Fitting a track model to a measured decay rate and mobility
===========================================================

A round trip: a "hidden" track (pad 200 MN/m, loss factor 0.2; ballast 70 MN/m, loss factor
0.9) plays the measured track. Its EN 15461 virtual measurement, with 0.4 dB of noise per
band, is the measured decay rate, and its point mobility at mid-span, with 0.3 dB and 2
degrees of noise per line, the measured mobility. :func:`trackdecay.fit` then finds the pad
and ballast of the reference track that reproduce both, with 1-sigma uncertainties. (The
decay rate alone leaves the ballast poorly determined, try ``td.fit(start, tdr, ...)``; the
mobility pins it down.) A small global search on coarse integration (4 lines per band)
keeps this example short; the final stage and the uncertainties use the package's converged
settings, like with like with the "measurement".
"""

import dataclasses

import numpy as np

import trackdecay as td
from trackdecay.calibration import Accuracy, DecayRateData, FitSettings, FrequencyResponseData

start = td.reference_track(dampers=False)
hidden = dataclasses.replace(
    start,
    support=dataclasses.replace(
        start.support, pad=td.RailPad(200e6, 0.2), ballast=td.Ballast(70e6, 0.9)
    ),
)

measured = td.virtual_measurement(hidden)
rng = np.random.default_rng(2024)
noisy = measured.decay_rate * 10 ** (rng.normal(0, 0.4, measured.band.size) / 10)
tdr = DecayRateData(band=measured.band, decay_rate=noisy, suitable=measured.suitable)

frequency = np.geomspace(50, 3000, 60)  # [Hz]
mobility = 2j * np.pi * frequency * td.receptance(hidden, frequency).values
mobility *= 10 ** (rng.normal(0, 0.3, frequency.size) / 20)
mobility *= np.exp(1j * np.radians(rng.normal(0, 2.0, frequency.size)))
frf = FrequencyResponseData(frequency=frequency, values=mobility, quantity="mobility")

cheap = Accuracy(lines_per_band=4, points_per_band=8)
settings = FitSettings(popsize=4, maxiter=5, inner=cheap)  # final stage: the defaults
result = td.fit(start, [tdr, frf], seed=0, settings=settings)
fig = result.plot()

# %%
# The fitted values against the hidden ones:
print(result.summary())
