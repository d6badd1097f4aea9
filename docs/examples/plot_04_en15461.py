"""
EN 15461 virtual measurement
============================

EN 15461 measures the decay rate from transfer functions at 29 positions along the rail. On a
model track the same procedure is a "virtual measurement": the model's transfer receptances at
the standard's positions, integrated into one-third-octave bands, then the standard's Eq. (1).
With ``side_by_side=True`` the result also holds the reference study's TDR and the decay of
the principal Floquet wave, so the three definitions can be compared.
"""

import matplotlib.pyplot as plt

import trackdecay as td

track = td.reference_track(pad="soft", ballast="tamped", bay="short", dampers=False)
result = td.virtual_measurement(track, side_by_side=True)

fig, ax = plt.subplots(figsize=(7, 4.5))
result.plot(ax=ax)
ax.semilogy(result.band, result.extra["tdr_paper_db_per_m"], "s--", label="reference study TDR")
ax.semilogy(result.band, result.extra["principal_wave_db_per_m"], ":", label="principal wave")
ax.legend()
fig.tight_layout()

# %%
# Each band is checked as the standard asks (``DR >= 2 DR_min`` and a 10 dB drop to the
# farthest position) and compared with the EN ISO 3095 limit:
print(f"positions: {result.positions.size}, farthest {result.positions[-1]:.2f} m")
print(f"unsuitable bands: {result.band[~result.suitable]}")
print(f"bands below the ISO 3095 limit: {result.band[~result.meets_limit]}")
