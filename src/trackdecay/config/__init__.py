"""Study files in TOML: a track and a parametric study, to objects and back (layer 3).

A file has two tables, both optional::

    [track]                       # missing parts default to the reference study's
    name = "my track"
    rail = "60E1"                 # a preset name ("49kg", the EN 13674-1 library), or a table
    pad = { preset = "soft", stiffness = "80 MN/m" }   # a preset partly overridden
    sleeper = "B70-beam"          # or { mass = "131 kg" }, { model = "beam", ... }
    ballast = ["tamped", "settled"]                     # a list: a grid axis
    bay = "600 mm"                                      # or "short" / "long"
    damper = "none"               # or "reference", or a table (stages, positions)

    [study]
    outputs = ["receptance", "tdr"]
    positions = ["midspan", "above_sleeper"]
    frequency = { min = "10 Hz", max = "2500 Hz", step = "1 Hz" }

Quantities are plain SI numbers or strings with units (``"60 MN/m"``, ``"544 mm"``), parsed
with pint and checked for their dimension. Any track parameter given as a list becomes an axis
of the scenario grid, named by its path in the track table (``ballast``, ``pad.stiffness``,
``damper.stage1.mass``); lists that are values by nature (``damper.positions``,
``damper.stages``) become axes when given as a list of lists.

Every problem raises :class:`trackdecay.errors.UserError` naming the field, the value and what
is accepted. :func:`load` reads a file, :func:`parse` a mapping, :func:`study_to_config` and
:func:`track_to_config` go back to plain data (``tomli_w.dumps`` of it loads again to the same
objects), :func:`example_config` is the commented reference study written by ``trackdecay init``.

One module per part of a file:

- :mod:`~trackdecay.config.quantities`: numbers with units, and the checks of keys, tables,
  strings and integers;
- :mod:`~trackdecay.config.components`: the rail, pad, sleeper and ballast of ``[track]``,
  by name or table (every model of :mod:`trackdecay.components`, table files relative to
  the study file);
- :mod:`~trackdecay.config.tracks`: the ``[track]`` table (bay, damper, defaults);
- :mod:`~trackdecay.config.grid`: grid axes and the scenarios they span;
- :mod:`~trackdecay.config.settings`: the ``[study]`` table, built directly into a
  :class:`~trackdecay.study.StudySettings`;
- :mod:`~trackdecay.config.positions`: a force or response position (a name or a distance),
  read alike by ``[study]``, ``[design]`` and ``[fit]``;
- :mod:`~trackdecay.config.study_file`: the :class:`Study`, load, parse and dump;
- :mod:`~trackdecay.config.example`: the example of ``trackdecay init``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.config.components import (
        BALLAST_PRESETS,
        ELEMENT_MODELS,
        FIELD_KINDS,
        PAD_PRESETS,
        RAIL_PRESETS,
        SLEEPER_MODELS,
        SLEEPER_PRESETS,
    )
    from trackdecay.config.example import EXAMPLE, EXAMPLES, example_config
    from trackdecay.config.grid import MAX_SCENARIOS, Axis, Scenario, dataset_dims
    from trackdecay.config.quantities import (
        AREA,
        DENSITY,
        FREQUENCY,
        LENGTH,
        LOSS,
        MASS,
        MODULUS,
        SECOND_MOMENT,
        SHEAR_COEFFICIENT,
        STIFFNESS,
        Kind,
        parse_quantity,
    )
    from trackdecay.config.settings import (
        FILE_OUTPUTS,
        METHODS,
        STUDY_KEYS,
        parse_study,
        study_defaults,
        study_to_table,
    )
    from trackdecay.config.study_file import (
        Study,
        dumps,
        load,
        load_track,
        loads,
        parse,
        study_to_config,
    )
    from trackdecay.config.tracks import (
        BAY_PRESETS,
        DAMPER_PRESETS,
        MAX_BAY,
        MIN_BAY,
        MIN_DAMPER_CLEARANCE,
        NO_DAMPER,
        TRACK_DEFAULTS,
        TRACK_KEYS,
        build_track,
        resolve_track,
        track_to_config,
    )

__all__ = [
    "AREA",
    "BALLAST_PRESETS",
    "BAY_PRESETS",
    "DAMPER_PRESETS",
    "DENSITY",
    "ELEMENT_MODELS",
    "EXAMPLE",
    "EXAMPLES",
    "FIELD_KINDS",
    "FILE_OUTPUTS",
    "FREQUENCY",
    "LENGTH",
    "LOSS",
    "MASS",
    "MAX_BAY",
    "MAX_SCENARIOS",
    "METHODS",
    "MIN_BAY",
    "MIN_DAMPER_CLEARANCE",
    "MODULUS",
    "NO_DAMPER",
    "PAD_PRESETS",
    "RAIL_PRESETS",
    "SECOND_MOMENT",
    "SHEAR_COEFFICIENT",
    "SLEEPER_MODELS",
    "SLEEPER_PRESETS",
    "STIFFNESS",
    "STUDY_KEYS",
    "TRACK_DEFAULTS",
    "TRACK_KEYS",
    "Axis",
    "Kind",
    "Scenario",
    "Study",
    "build_track",
    "dataset_dims",
    "dumps",
    "example_config",
    "load",
    "load_track",
    "loads",
    "parse",
    "parse_quantity",
    "parse_study",
    "resolve_track",
    "study_defaults",
    "study_to_config",
    "study_to_table",
    "track_to_config",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "AREA": "trackdecay.config.quantities",
    "BALLAST_PRESETS": "trackdecay.config.components",
    "BAY_PRESETS": "trackdecay.config.tracks",
    "DAMPER_PRESETS": "trackdecay.config.tracks",
    "DENSITY": "trackdecay.config.quantities",
    "ELEMENT_MODELS": "trackdecay.config.components",
    "EXAMPLE": "trackdecay.config.example",
    "EXAMPLES": "trackdecay.config.example",
    "FIELD_KINDS": "trackdecay.config.components",
    "FILE_OUTPUTS": "trackdecay.config.settings",
    "FREQUENCY": "trackdecay.config.quantities",
    "LENGTH": "trackdecay.config.quantities",
    "LOSS": "trackdecay.config.quantities",
    "MASS": "trackdecay.config.quantities",
    "MAX_BAY": "trackdecay.config.tracks",
    "MAX_SCENARIOS": "trackdecay.config.grid",
    "METHODS": "trackdecay.config.settings",
    "MIN_BAY": "trackdecay.config.tracks",
    "MIN_DAMPER_CLEARANCE": "trackdecay.config.tracks",
    "MODULUS": "trackdecay.config.quantities",
    "NO_DAMPER": "trackdecay.config.tracks",
    "PAD_PRESETS": "trackdecay.config.components",
    "RAIL_PRESETS": "trackdecay.config.components",
    "SECOND_MOMENT": "trackdecay.config.quantities",
    "SHEAR_COEFFICIENT": "trackdecay.config.quantities",
    "SLEEPER_MODELS": "trackdecay.config.components",
    "SLEEPER_PRESETS": "trackdecay.config.components",
    "STIFFNESS": "trackdecay.config.quantities",
    "STUDY_KEYS": "trackdecay.config.settings",
    "TRACK_DEFAULTS": "trackdecay.config.tracks",
    "TRACK_KEYS": "trackdecay.config.tracks",
    "Axis": "trackdecay.config.grid",
    "Kind": "trackdecay.config.quantities",
    "Scenario": "trackdecay.config.grid",
    "Study": "trackdecay.config.study_file",
    "build_track": "trackdecay.config.tracks",
    "dataset_dims": "trackdecay.config.grid",
    "dumps": "trackdecay.config.study_file",
    "example_config": "trackdecay.config.example",
    "load": "trackdecay.config.study_file",
    "load_track": "trackdecay.config.study_file",
    "loads": "trackdecay.config.study_file",
    "parse": "trackdecay.config.study_file",
    "parse_quantity": "trackdecay.config.quantities",
    "parse_study": "trackdecay.config.settings",
    "resolve_track": "trackdecay.config.tracks",
    "study_defaults": "trackdecay.config.settings",
    "study_to_config": "trackdecay.config.study_file",
    "study_to_table": "trackdecay.config.settings",
    "track_to_config": "trackdecay.config.tracks",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
