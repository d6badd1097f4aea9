"""The commented example study files that ``trackdecay init`` writes.

``reference`` (the default) reproduces the reference study; ``60e1`` is a 60E1 track with a
rail pad read from a stiffness table beside the study file (:data:`PAD_TABLE`, shipped in the
package data: an *illustrative* table, not a measurement) and shows every kind of component.
"""

from __future__ import annotations

from collections.abc import Sequence
from importlib.resources import files

#: File name of the illustrative pad table the ``60e1`` example reads (in the package data,
#: and written beside the study file by ``trackdecay init --example 60e1``).
PAD_TABLE = "example_pad_table.csv"

EXAMPLE = """\
# trackdecay study file (TOML). Run it with:  trackdecay run {name}
#
# This example reproduces the reference study: Fologea, Mazilu, Gheti, Apostol, "Parametric
# Study on the Effect of Rail Dampers on Track Decay Rate", Appl. Sci. 14(20), 9541 (2024).
# Edit it to describe your own track. Quantities are plain SI numbers (N/m, kg, m, Pa, Hz) or
# strings with units: "60 MN/m", "544 mm", "1.825 kg", "210 GPa"; a string needs its unit,
# and frequencies are in Hz (not rad/s). Loss factors are plain numbers. Any track parameter
# written as a list becomes an axis of the scenario grid: this file makes the study's
# 2 x 2 x 2 x 2 = 16 tracks.

[track]
# name = "my track"             # a label for tables and figures (one track only)

# Rail pads: presets "soft" (60 MN/m) and "stiff" (300 MN/m), loss factor 0.35; or a table,
#   pad = {{ stiffness = "150 MN/m", loss_factor = 0.25, label = "medium" }}
#   pad = {{ preset = "soft", stiffness = ["60 MN/m", "120 MN/m"] }}   # grid axis pad.stiffness
# Frequency-dependent pads, the CNOSSOS-EU classes and measured tables: trackdecay init
# --example 60e1 writes a study file that shows them all.
pad = ["soft", "stiff"]

# Ballast: presets "tamped" (40 MN/m) and "settled" (100 MN/m), loss factor 0.6.
ballast = ["tamped", "settled"]

# Sleeper bay (support spacing): "short" (0.544 m), "long" (0.595 m) or a length, "600 mm".
bay = ["short", "long"]

# Rail damper: "none", "reference" (the study's two-mass rubber-oil damper, one pair at the
# middle of every bay), or a table with its stages (rail side first) and positions measured
# from a support, inside the bay:
#   damper = {{ preset = "reference", positions = ["200 mm"] }}
#   damper = {{ stages = [ {{ mass = "3.65 kg", stiffness = "50.62 MN/m", loss_factor = 0.35 }},
#                         {{ mass = "3.514 kg", stiffness = "5.617 MN/m", loss_factor = 0.25 }} ] }}
# A damper every second bay: make the repeating period two bays long and give the positions
# inside it (from a support, in (0, 2 x bay)); here one damper in the middle of the first bay:
#   bays_per_period = 2
#   damper = {{ preset = "reference", positions = ["272 mm"] }}
damper = ["none", "reference"]

# The rail: preset "49kg" (the study's 49 kg/m rail), a library rail ("49E1", "54E1", "60E1"
# or UIC60, "60E2"), a table of every field, or a preset partly overridden (uncomment a line
# to override that field; mass_per_length sets the translational mass apart from rho S).
[track.rail]
preset = "49kg"
# youngs_modulus = "210 GPa"
# shear_modulus = "81 GPa"
# density = "7850 kg/m^3"
# area = "62.92 cm^2"
# second_moment = "1816 cm^4"
# shear_coefficient = 0.4
# loss_factor = 0.01

# The half sleeper under one rail: a rigid mass, or a preset ("B70", "timber", the beams
# "B70-beam", "timber-beam"; see trackdecay init --example 60e1).
[track.sleeper]
mass = "131 kg"

[study]
name = "{title}"
# What to compute: receptance, tdr (track decay rate), frequencies (main frequencies),
# regimes (wave regimes), propagation (decay rate of the principal Floquet wave, periodic
# solver), waves (free-rail propagation constants and bending-wave snapshots), damper (the
# damper's transfer functions H1, H2), support_stiffness (dynamic stiffness of the pad, the
# sleeper on its ballast and the whole support); random (a Monte Carlo study of random
# tracks: it needs a [study.random] table, see docs/random.toml).
outputs = [
    "receptance", "tdr", "frequencies", "regimes", "propagation", "waves", "damper",
    "support_stiffness",
]
# Force (and response) positions: "midspan" (between sleepers), "above_sleeper", or a
# distance from a support such as "136 mm" (main-frequency extrema are read at the named two).
positions = ["midspan", "above_sleeper"]
# Solver: "auto" (the package default), "truncated" or "periodic".
method = "auto"

# Receptance sweep (also used for main frequencies, wave regimes, propagation, damper).
[study.frequency]
min = "10 Hz"
max = "2500 Hz"
step = "1 Hz"

# Track decay rate: nominal centres of the first and last one-third-octave band, trapezoid
# sub-intervals per band, and partition length to one side of the force in sleeper bays.
[study.tdr]
min = "100 Hz"
max = "2000 Hz"
points_per_band = {points_per_band}
extent_bays = {extent_bays}

# Bending-wave snapshots (t = 0 .. 6T/12) of the supported rail without damping (first
# track of the grid) and of the free rail, over +-half_length around the force.
[study.waves]
frequencies = [{wave_frequencies}]
free_frequency = "{free_frequency:g} Hz"
half_length = "{half_length:g} m"
"""


EXAMPLE_60E1 = """\
# trackdecay study file (TOML): a 60E1 track with a rail pad given by a stiffness table.
# Run it with:  trackdecay run {name}
#
# The pad's storage stiffness and loss factor versus frequency are read from {pad_table}
# (columns frequency_hz, stiffness_n_per_m, loss_factor; interpolated in log frequency; an
# error outside the table unless extrapolate = true). The table written with this file is
# ILLUSTRATIVE: synthetic values (a fractional Zener law), NOT a measurement of a product.
# Replace it by your pad's test result (EN 13146-9 / EN 17495 style). Paths are relative to
# this file. Quantities are SI numbers or strings with units ("60 MN/m", "600 mm").

[track]
name = "60E1, B70, illustrative pad table"

# Rail: the EN 13674-1 library "49E1", "54E1", "60E1" (alias "UIC60"), "60E2" (each with
# E = 210 GPa, G = 81 GPa, kappa = 0.4, eta = 0.02 and its nominal mass per length as the
# translational mass), the reference study's "49kg", or a preset partly overridden:
#   rail = {{ preset = "60E1", loss_factor = 0.01 }}
rail = "60E1"

# Rail pad: the table, with a label for tables and figures. Other pads:
#   pad = "cnossos-medium"     # CNOSSOS-EU classes: "cnossos-soft", "cnossos-medium",
#                              # "cnossos-hard" (the class's typical pad, loss factor 0.25)
#   pad = {{ stiffness = "150 MN/m", loss_factor = 0.25, label = "medium" }}
#   pad = {{ model = "viscous", stiffness = "150 MN/m", damping = "30 kN*s/m" }}
#   pad = {{ model = "zener", static_stiffness = "90 MN/m", stiffness_ratio = 3,
#           relaxation_time = "100 us", order = 0.5 }}     # fractional Zener law
#   # ... at another temperature (WLF shift): temperature = "0 degC",
#   #     reference_temperature = "20 degC"
# A list of pads of any models is a grid axis, one scenario each:
#   pad = ["cnossos-soft", "cnossos-hard", {{ table = "{pad_table}", label = "tabulated" }}]
pad = {{ table = "{pad_table}", extrapolate = false, label = "illustrative table" }}

# Sleeper: "B70" (a rigid half of the DB B70, 140 kg), "timber", "reference" (131 kg), the
# flexible "B70-beam" (a Timoshenko beam on the ballast), a beam of your own,
#   sleeper = {{ model = "beam", length = "2.6 m", area = "0.0431 m^2",
#               second_moment = "1.23e-4 m^4", youngs_modulus = "38 GPa",
#               density = "2500 kg/m^3", rail_seat = "0.75 m" }}
# or a measured rail-seat receptance of the free sleeper (frequency_hz,real,imag):
#   sleeper = {{ receptance = "seat.csv" }}
sleeper = "B70"

# Ballast under a half sleeper: like a pad (every model), presets "tamped", "settled".
ballast = {{ stiffness = "100 MN/m", loss_factor = 1.0 }}
bay = "600 mm"
damper = "none"

[study]
name = "60E1 track, tabulated pad"
outputs = ["receptance", "tdr", "frequencies", "regimes", "propagation", "support_stiffness"]
positions = ["midspan", "above_sleeper"]
method = "auto"

[study.frequency]
min = "10 Hz"
max = "2500 Hz"
step = "1 Hz"

[study.tdr]
min = "100 Hz"
max = "2000 Hz"
"""

#: The examples of ``trackdecay init --example``.
EXAMPLES = ("reference", "60e1")


def example_files(example: str) -> dict[str, str]:
    """Files an example needs beside the study file: name -> text (the ``60e1`` example's
    illustrative pad table)."""
    if example == "60e1":
        return {PAD_TABLE: files("trackdecay").joinpath("data", PAD_TABLE).read_text("utf-8")}
    return {}


def _wrapped(items: Sequence[str], per_line: int = 6) -> str:
    lines = [", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line)]
    return "\n    " + ",\n    ".join(lines) + ",\n" if len(lines) > 1 else ", ".join(items)


def example_config(
    name: str = "study.toml",
    title: str = "reference study",
    example: str = "reference",
    pad_table: str = PAD_TABLE,
) -> str:
    """The commented example study written by ``trackdecay init``: the reference study, or
    (``example="60e1"``) a 60E1 track reading its pad from ``pad_table``."""
    if example not in EXAMPLES:
        raise ValueError(f"example must be one of {EXAMPLES}, got {example!r}")
    if example == "60e1":
        return EXAMPLE_60E1.format(name=name, pad_table=pad_table.replace("\\", "/"))
    from trackdecay.config.settings import study_defaults  # the model: not for --help

    d = study_defaults()
    return EXAMPLE.format(
        name=name,
        title=title.replace('"', "'").replace("{", "(").replace("}", ")"),
        points_per_band=d["tdr"]["points_per_band"],
        extent_bays=f"{d['tdr']['extent_bays']:g}",
        wave_frequencies=_wrapped([f'"{f:g} Hz"' for f in d["waves"]["frequencies"]]),
        free_frequency=d["waves"]["free_frequency"],
        half_length=d["waves"]["half_length"],
    )
