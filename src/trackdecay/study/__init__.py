"""Parametric studies over scenario grids, returned as labelled xarray data (layer 3).

The engine behind ``trackdecay paper`` (the reference study) and ``trackdecay run
STUDY.toml`` (users' own grids): both build a :class:`ScenarioGrid` and a
:class:`StudySettings`, call :func:`compute_study` and hand the Dataset to
:func:`trackdecay.report.write_report`, so both produce the same tables, figures and report.
No TOML, no files and no physics here: it composes the layer-1/2 functions.

- :mod:`~trackdecay.study.settings`: :class:`StudySettings` and the vocabulary every front
  end shares (the output names, the positions, the frequency sweep and its limits).
- :mod:`~trackdecay.study.grid`: :class:`ScenarioGrid`, :func:`reference_grid`,
  :data:`PAPER_DIMS`.
- :mod:`~trackdecay.study.outputs`: one function per output, in a registry.
- :mod:`~trackdecay.study.computations`: what the outputs share: :func:`decay_rates` of one
  track, the :func:`snapshot_field` of the bending waves, the light-damping receptance.
- :mod:`~trackdecay.study.engine`: :func:`compute_study`, a loop over that registry.
- :mod:`~trackdecay.study.arrays`: :class:`~trackdecay.study.arrays.StudyArrays`, the
  Dataset's variables as numpy arrays (what ``trackdecay run`` keeps of each scenario).

Stable interface (other commands code against it)
-------------------------------------------------

``ScenarioGrid(dims, coords, tracks)``
    ``dims``: tuple of grid dimension names, e.g. ``("pad", "ballast", "bay", "dampers")``.
    ``coords``: mapping dim -> tuple of coordinate values (str or float); a dim called ``bay``
    holds the sleeper bay in metres (float) and is written ``bay_m`` in CSV tables; a dim called
    ``dampers`` holds ``"without"`` / ``"with"``.
    ``tracks``: mapping from the coordinate tuple (in ``dims`` order) to a
    :class:`~trackdecay.model.Track`; every combination must be present.
    ``ScenarioGrid.from_function(axes, make_track)`` builds it from ``axes`` (dim -> values)
    and ``make_track(**labels) -> Track``. :func:`reference_grid` is the paper's
    ``pad x ballast x bay x dampers`` = 2 x 2 x 2 x 2 grid (``bay`` in ``(0.544, 0.595)``).

``StudySettings(...)``  (frozen dataclass, every field has a default = the paper's choice)
    ``frequency``: receptance grid [Hz], default 10-2500 Hz step 1 Hz.
    ``band_min``, ``band_max`` [Hz nominal], ``band_base`` (10 or 2): TDR bands, 100-2000 Hz.
    ``positions``: force/response positions, default ``("midspan", "above_sleeper")``; a
    distance from a support is written ``position_label(x)``, e.g. ``"0.136 m"`` (damped
    extrema are NaN there: they belong to the two named positions).
    ``partition_step_bays`` (1/32), ``partition_extent_bays`` (from the convergence study),
    ``points_per_band`` (N_f sub-intervals of the trapezoid rule, from the convergence study).
    ``method``: solver passed to :func:`trackdecay.displacement` (``None``: default solver).
    ``wave_frequencies``: supported-rail snapshot frequencies [Hz]; ``free_wave_frequency``
    [Hz]; ``wave_half_length`` [m] (snapshots on ``-L_w .. +L_w`` around the force).
    ``outputs``: subset of :data:`OUTPUTS` = ``("receptance", "tdr", "main_frequencies",
    "regimes", "propagation", "waves", "damper", "random")`` to compute (default: all but
    ``random``, which needs ``random``: a :class:`~trackdecay.study.settings.RandomSettings`
    of a Monte Carlo study of random tracks).
    ``StudySettings.quick()`` is a reduced grid for tests (coarse frequency step, short
    partition, few points per band).

``compute_study(grid, settings, progress=True, title=..., executor=None) -> xarray.Dataset``
    ``progress``: ``True`` (tqdm bar on stderr), ``False``, or a callable ``(n_done, n_total,
    label)``. ``executor``: where the per-scenario computations run (an
    :class:`~trackdecay.scaleout.Executor`; ``None``: this process), the same numbers bit
    for bit. Returns one Dataset; ``G`` below stands for the grid dims in ``grid.dims`` order.

    Coordinates: every grid dim; ``position`` (str); ``frequency`` [Hz]; ``band`` (nominal
    [Hz]) with ``band_lower``, ``band_upper``, ``band_centre`` (band) [Hz]; ``feature`` =
    ``("low_resonance", "antiresonance_midspan", "antiresonance_above_sleeper",
    "high_resonance", "pinned_pinned")``; ``damped_feature`` = ``("low_resonance",
    "antiresonance", "high_resonance", "pinned_pinned")``; ``wave`` = ``("beta1", "beta2")``;
    ``stage`` (1, 2, ...), ``damping`` = ``("damped", "undamped")``; ``part`` =
    ``("propagative", "evanescent", "both")``; ``time`` (``j`` of ``t = j T / 12``, 0..6);
    ``x`` [m] (snapshot positions from the force); ``wave_frequency`` [Hz]; when the grid has
    a ``pad`` / ``ballast`` dim, ``pad_stiffness`` (pad) / ``ballast_stiffness`` (ballast)
    [N/m] (the values the labels stand for).

    Data variables (present when their output is requested)::

        ``receptance``            (*G, position, frequency)  complex [m/N]  study damping
        ``tdr``                   (*G, position, band)       float [dB/m]   model.md §7
        ``principal_decay_rate``  (*G, frequency)            float [dB/m]   Floquet 8.686 Re(mu)/L
        ``main_frequency``        (*G, feature)              float [Hz]     light-damping values of
                                  the bare track (dampers removed; identical along ``dampers``)
        ``damped_main_frequency`` (*G, position, damped_feature) float [Hz] extrema of the damped
                                  curve of each scenario's own track, with its dampers where
                                  it has them (NaN where the extremum vanished)
        ``wave_regime``           (*G, frequency)            int8   1 = propagative (pass band),
                                  0 = standing/attenuated (stop band), bare undamped track
        ``free_wavenumber``       (wave, frequency)          complex [1/m]  free rail, eta = 0
        ``damper_transfer``       (damping, stage, frequency) complex [-]  H_j = z_j / w of the
                                  damper of the first scenario that has one
        ``free_wave``             (part, time, x)            float [m/N]   free rail, eta = 0, at
                                  ``free_wave_frequency``
        ``supported_wave``        (wave_frequency, time, x)  float [m/N]   first scenario without
                                  dampers and all loss factors ~0
        ``random_receptance``     (*G, sample, force_bay, position, frequency) complex [m/N]  each
                                  realisation of the random zone (coords ``sample``,
                                  ``sample_seed``, ``force_bay``)
        ``random_tdr``            (*G, sample, force_bay, position, band) float [dB/m]
        ``random_<x>_mean``, ``random_<x>_std`` (*G, force_bay, position, frequency|band) and
        ``random_<x>_percentile`` (percentile, *G, force_bay, position, frequency|band): their
                                  statistics (of ``|receptance|``), ``percentile`` = 5, 50, 95

    Attributes: ``title``, ``solver`` (SolverInfo.describe()), ``settings`` (JSON of
    StudySettings), ``partition`` (text), ``band_definition`` (text), ``choices`` (JSON list of
    ``{"question", "choice", "reason"}``), ``damper_natural_frequencies_hz``,
    ``damper_antiresonance_hz``, ``trackdecay_version``, ``tracks`` (JSON: label -> parameters),
    ``scenarios`` (JSON list of ``{"coords": {dim: value}, "track": parameters}``).

``trackdecay.report.write_report(dataset, out_dir, *, force=False, progress=True, notes=None)``
    Writes ``out_dir/tables/*.csv|*.md``, ``out_dir/data/*.nc|*.csv`` (the data of every
    figure), ``out_dir/figures/figNN.png|svg``, ``out_dir/index.html`` and ``index.md``;
    everything is first written into a temporary folder beside ``out_dir`` and renamed into
    place; an existing non-empty ``out_dir`` raises :class:`~trackdecay.errors.UserError`
    unless ``force``. Figures whose dims are absent from the grid are skipped. ``notes``:
    extra ``(heading, markdown text)`` sections (the paper command adds the paper's slips).
    Returns the files written (``list[pathlib.Path]``, relative to ``out_dir``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from trackdecay import _lazy

if TYPE_CHECKING:
    from trackdecay.progress import ProgressCallback
    from trackdecay.study.arrays import StudyArrays
    from trackdecay.study.computations import (
        LIGHT_DAMPING_SUPPORTS,
        SNAPSHOT_RAIL_LOSS,
        decay_rates,
        snapshot_field,
    )
    from trackdecay.study.engine import compute_arrays, compute_study, study_attrs, study_choices
    from trackdecay.study.grid import PAPER_DIMS, Label, ScenarioGrid, reference_grid
    from trackdecay.study.outputs import REGISTRY, Output, StudyRun
    from trackdecay.study.settings import (
        FILE_NAMES,
        MAX_FREQUENCIES,
        MAX_FREQUENCY,
        MIN_FEATURE_FREQUENCIES,
        MIN_FREQUENCIES,
        NAMED_POSITIONS,
        OUTPUTS,
        WAVE_FREQUENCIES,
        StudySettings,
        as_position,
        frequency_sweep,
        position_from_label,
        position_label,
        position_text,
        sweep_size,
    )

__all__ = [
    "FILE_NAMES",
    "LIGHT_DAMPING_SUPPORTS",
    "MAX_FREQUENCIES",
    "MAX_FREQUENCY",
    "MIN_FEATURE_FREQUENCIES",
    "MIN_FREQUENCIES",
    "NAMED_POSITIONS",
    "OUTPUTS",
    "PAPER_DIMS",
    "REGISTRY",
    "SNAPSHOT_RAIL_LOSS",
    "WAVE_FREQUENCIES",
    "Label",
    "Output",
    "ProgressCallback",
    "ScenarioGrid",
    "StudyArrays",
    "StudyRun",
    "StudySettings",
    "as_position",
    "compute_arrays",
    "compute_study",
    "decay_rates",
    "frequency_sweep",
    "position_from_label",
    "position_label",
    "position_text",
    "reference_grid",
    "snapshot_field",
    "study_attrs",
    "study_choices",
    "sweep_size",
]

#: Exported name -> the module that defines it, imported on first use (:mod:`trackdecay._lazy`).
_EXPORTS = {
    "FILE_NAMES": "trackdecay.study.settings",
    "LIGHT_DAMPING_SUPPORTS": "trackdecay.study.computations",
    "MAX_FREQUENCIES": "trackdecay.study.settings",
    "MAX_FREQUENCY": "trackdecay.study.settings",
    "MIN_FEATURE_FREQUENCIES": "trackdecay.study.settings",
    "MIN_FREQUENCIES": "trackdecay.study.settings",
    "NAMED_POSITIONS": "trackdecay.study.settings",
    "OUTPUTS": "trackdecay.study.settings",
    "PAPER_DIMS": "trackdecay.study.grid",
    "REGISTRY": "trackdecay.study.outputs",
    "SNAPSHOT_RAIL_LOSS": "trackdecay.study.computations",
    "WAVE_FREQUENCIES": "trackdecay.study.settings",
    "Label": "trackdecay.study.grid",
    "Output": "trackdecay.study.outputs",
    "ProgressCallback": "trackdecay.progress",
    "ScenarioGrid": "trackdecay.study.grid",
    "StudyArrays": "trackdecay.study.arrays",
    "StudyRun": "trackdecay.study.outputs",
    "StudySettings": "trackdecay.study.settings",
    "as_position": "trackdecay.study.settings",
    "compute_arrays": "trackdecay.study.engine",
    "compute_study": "trackdecay.study.engine",
    "decay_rates": "trackdecay.study.computations",
    "frequency_sweep": "trackdecay.study.settings",
    "position_from_label": "trackdecay.study.settings",
    "position_label": "trackdecay.study.settings",
    "position_text": "trackdecay.study.settings",
    "reference_grid": "trackdecay.study.grid",
    "snapshot_field": "trackdecay.study.computations",
    "study_attrs": "trackdecay.study.engine",
    "study_choices": "trackdecay.study.engine",
    "sweep_size": "trackdecay.study.settings",
}

if not TYPE_CHECKING:  # type checkers see the imports above
    __getattr__, __dir__ = _lazy.attach(__name__, _EXPORTS, __all__)
