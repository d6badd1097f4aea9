"""Files of a damper design (layer 3): ``summary.json``, tables, figures and study files.

:func:`write_outputs` writes the whole folder (to a temporary name, renamed into place):

    summary.json            every budget: mass, objective, the A-weighted rail-noise change
                            of the ``a_weighted`` objective, the total pass-by change and
                            the rail-only change as ``trackdecay noise`` reports them
                            (:data:`DEFINITIONS`), stages, the reference damper on the same
                            tracks, search statistics, the STARDAMP-style estimate and its
                            error, the sensitivity table
    front.csv, front.png    the mass-vs-objective front (and front.svg)
    tdr.csv, tdr.png        TDR without dampers / with the reference damper / with each design,
                            with the STARDAMP-style estimate and its error
    sensitivity.csv         objective change for -10 % / +10 % on every design quantity
    designs/design-<m>kg.toml   the best design at each budget as a study file for
                            ``trackdecay run``
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from trackdecay.io.atomic import publish
from trackdecay.noise.change import VALIDITY

if TYPE_CHECKING:
    import pandas as pd  # type: ignore[import-untyped]

    from trackdecay.config import Study
    from trackdecay.design.result import Design, DesignResult, Evaluated
    from trackdecay.model import Damper


#: What each change in ``summary.json`` is (negative = quieter, every one).
DEFINITIONS = {
    "objective": "the number the design optimised (see objective.name; its unit)",
    "a_weighted_change_db": "rail-radiated sound only, over the design bands: the "
    "'a_weighted' objective (10 lg(TDR_without/TDR_with) per band, weighted by the rail "
    "vibration spectrum and 1/TDR_without, A-weighted)",
    "a_weighted_total_change_db": "TOTAL pass-by rolling noise (CNOSSOS-EU track + vehicle "
    "terms, settings under pass_by): the 'pass_by' objective; as 'trackdecay noise'",
    "a_weighted_rail_change_db": "rail-radiated sound only, weighted by the CNOSSOS-EU track "
    "term (settings under pass_by); as 'trackdecay noise'",
    "sign": "negative = quieter",
}


def _number(value: float) -> float | None:
    return float(value) if math.isfinite(float(value)) else None


def _stages(damper: Damper) -> list[dict[str, Any]]:
    return [
        {
            "chain": c + 1,
            "mass_kg": s.mass,
            "stiffness_n_per_m": s.stiffness,
            "loss_factor": s.loss_factor,
        }
        for c, chain in enumerate(damper.chains)
        for s in chain
    ]


def _evaluated(item: Evaluated) -> dict[str, Any]:
    error = item.stardamp - item.tdr
    return {
        "mass_kg_per_bay": item.mass_per_bay,
        "objective": _number(item.value),
        "objective_per_track": [_number(v) for v in item.values],
        "a_weighted_change_db": float(np.mean(item.a_weighted)),
        "a_weighted_change_db_per_track": [float(v) for v in item.a_weighted],
        "a_weighted_total_change_db": float(np.mean(item.pass_by_total)),
        "a_weighted_rail_change_db": float(np.mean(item.pass_by_rail)),
        "a_weighted_total_change_db_per_track": [float(v) for v in item.pass_by_total],
        "a_weighted_rail_change_db_per_track": [float(v) for v in item.pass_by_rail],
        "feasible": item.feasible,
        "stages": _stages(item.damper),
        "natural_frequencies_hz": [float(v) for v in item.damper.natural_frequencies()],
        "position_m": item.position,
        "stardamp": {
            "a_weighted_change_db_per_track": [float(v) for v in item.stardamp_a_weighted],
            "a_weighted_error_db_per_track": [
                float(v) for v in item.stardamp_a_weighted - item.a_weighted
            ],
            "tdr_rms_error_db_per_m": float(np.sqrt(np.mean(error**2))),
            "tdr_max_abs_error_db_per_m": float(np.max(np.abs(error))),
        },
    }


def design_file_name(design: Design) -> str:
    """``design-<budget>kg.toml``."""
    return f"design-{design.budget:g}kg.toml"


def summary(result: DesignResult) -> dict[str, Any]:
    """Plain data (JSON-ready) of ``result``; see the module docstring."""
    from trackdecay import __version__

    ref = result.reference
    budgets = []
    for design in result.designs:
        entry = {"budget_kg_per_bay": design.budget, **_evaluated(design.evaluated)}
        if ref is not None:
            entry["reference_objective"] = _number(ref.value)
            entry["reference_a_weighted_change_db"] = float(np.mean(ref.a_weighted))
            entry["a_weighted_change_vs_reference_db"] = float(
                np.mean(design.evaluated.a_weighted) - np.mean(ref.a_weighted)
            )
            entry["reference_a_weighted_total_change_db"] = float(np.mean(ref.pass_by_total))
            entry["reference_a_weighted_rail_change_db"] = float(np.mean(ref.pass_by_rail))
            entry["a_weighted_total_change_vs_reference_db"] = float(
                np.mean(design.evaluated.pass_by_total) - np.mean(ref.pass_by_total)
            )
        entry["search"] = {
            "objective": _number(design.search_value),
            "study_minus_search_objective": _number(design.value - design.search_value),
            "start_score": _number(design.start_score),
            "score": _number(design.search_score),
            "evaluations": design.evaluations,
            "generations": design.generations,
            "converged": design.converged,
            "seconds": design.seconds,
        }
        entry["sensitivity"] = [
            {
                "variable": row.variable,
                "value": row.value,
                "objective_change_minus_10_percent": _number(row.minus),
                "objective_change_plus_10_percent": _number(row.plus),
            }
            for row in design.sensitivity
        ]
        entry["study_file"] = f"designs/{design_file_name(design)}"
        budgets.append(entry)
    bounds = result.bounds
    return {
        "trackdecay_version": __version__,
        "objective": {
            "name": result.objective.name,
            "description": result.objective.description,
            "unit": result.objective.unit,
        },
        "definitions": DEFINITIONS,
        "pass_by": {
            **result.pass_by.rolling_noise().describe(),
            "validity": VALIDITY,
        },
        "aggregate": result.aggregate.name,
        "layout": result.layout,
        "stages": result.stages,
        "seed": result.seed,
        "tracks": list(result.track_labels),
        "force_positions": list(result.force_positions),
        "bands_hz": [float(b) for b in result.bands.nominal],
        "target_bands_hz": list(result.target_bands),
        "rail_vibration_level": "flat"
        if result.rail_vibration_level is None
        else [float(v) for v in result.rail_vibration_level],
        "bounds": {
            "stiffness_n_per_m": list(bounds.stiffness),
            "loss_factor": list(bounds.loss_factor),
            "min_mass_fraction": bounds.min_mass_fraction,
            "position_m": None if bounds.position is None else list(bounds.position),
            "min_resonance_hz": bounds.min_resonance,
        },
        "search_settings": {
            "population": result.search.population,
            "generations": result.search.generations,
            "tolerance": result.search.tolerance,
            "points_per_band": result.search.points_per_band,
        },
        "study_settings": {
            "points_per_band": result.settings.points_per_band,
            "partition_extent_bays": result.settings.partition_extent_bays,
            "method": result.settings.method or "auto",
        },
        "tdr_without_db_per_m": result.tdr_without.tolist(),
        "without_dampers_meets_constraints": None
        if result.without_feasible is None
        else [bool(v) for v in result.without_feasible],
        "reference": None if ref is None else _evaluated(ref),
        "budgets": budgets,
    }


def study_text(
    result: DesignResult, design: Design, study: Study | None = None, track: int = 0
) -> str:
    """A study file with the design (see :meth:`DesignResult.to_toml`)."""
    from trackdecay import config

    evaluated = design.evaluated
    if study is None:
        table: dict[str, Any] = config.track_to_config(result.design_track(design.budget, track))
        data: dict[str, Any] = {"track": table}
    else:
        table = dict(study.track)
        given = table.get("damper")
        positions: Any = None
        if evaluated.position is not None:
            positions = [evaluated.position]
        elif isinstance(given, dict) and "positions" in given:
            positions = given["positions"]
        damper_table = config.tracks.damper_to_config(evaluated.damper)
        if positions is not None:
            damper_table["positions"] = positions
        table["damper"] = damper_table
        data = {"track": table, "study": config.study_to_config(study)["study"]}
    parsed = config.parse(data, "design")
    header = (
        f"# Rail damper designed by trackdecay design: {result.objective.description} "
        f"{design.value:.2f} {result.objective.unit} at {design.budget:g} kg per bay "
        f"(seed {result.seed}).\n# Run it with: trackdecay run {design_file_name(design)}\n"
    )
    return header + config.dumps(parsed)


def tdr_table(result: DesignResult) -> pd.DataFrame:
    """Tidy TDR table: without dampers, with the reference damper and with every design.

    Columns ``track, force_position, band_hz, damper, budget_kg_per_bay, tdr_db_per_m,
    stardamp_db_per_m, stardamp_error_db_per_m``.
    """
    import pandas as pd

    rows = []
    curves: list[tuple[str, float, Any]] = [("without", math.nan, None)]
    if result.reference is not None:
        curves.append(("reference", math.nan, result.reference))
    curves += [(f"design {d.budget:g} kg", d.budget, d.evaluated) for d in result.designs]
    for name, budget, item in curves:
        for i, track in enumerate(result.track_labels):
            for p, position in enumerate(result.force_positions):
                for b, band in enumerate(result.bands.nominal):
                    tdr = result.tdr_without[i, p, b] if item is None else item.tdr[i, p, b]
                    estimate = math.nan if item is None else item.stardamp[i, p, b]
                    rows.append(
                        {
                            "track": track,
                            "force_position": position,
                            "band_hz": band,
                            "damper": name,
                            "budget_kg_per_bay": budget,
                            "tdr_db_per_m": tdr,
                            "stardamp_db_per_m": estimate,
                            "stardamp_error_db_per_m": estimate - tdr,
                        }
                    )
    return pd.DataFrame(rows)


def sensitivity_table(result: DesignResult) -> pd.DataFrame:
    """Columns ``budget_kg_per_bay, variable, value, objective_change_minus_10_percent,
    objective_change_plus_10_percent`` (objective in its unit, value in SI)."""
    import pandas as pd

    return pd.DataFrame(
        [
            {
                "budget_kg_per_bay": d.budget,
                "variable": row.variable,
                "value": row.value,
                "objective_change_minus_10_percent": row.minus,
                "objective_change_plus_10_percent": row.plus,
            }
            for d in result.designs
            for row in d.sensitivity
        ],
        columns=[
            "budget_kg_per_bay",
            "variable",
            "value",
            "objective_change_minus_10_percent",
            "objective_change_plus_10_percent",
        ],
    )


def write_outputs(
    result: DesignResult,
    out_dir: str | os.PathLike[str],
    *,
    study: Study | None = None,
    force: bool = False,
    figures: bool = True,
) -> list[Path]:
    """Write the design folder (module docstring); returns the files, relative to it.

    Everything is written to a temporary folder beside ``out_dir`` and renamed into place;
    a non-empty ``out_dir`` is replaced only with ``force``.
    """
    from trackdecay.report import check_output_dir

    out = check_output_dir(out_dir, force).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    tmp: Path | None = None
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
        publish(tmp)

        def text(name: str, content: str) -> None:
            path = tmp / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(content, encoding="utf-8")
            written.append(Path(name))

        text("summary.json", json.dumps(summary(result), indent=2) + "\n")
        csv = {"float_format": "%.9g", "lineterminator": "\n", "index": False}
        text("front.csv", result.front().to_csv(**csv))
        text("tdr.csv", tdr_table(result).to_csv(**csv))
        text("sensitivity.csv", sensitivity_table(result).to_csv(**csv))
        for design in result.designs:
            text(f"designs/{design_file_name(design)}", study_text(result, design, study))
        if figures:
            written += _figures(result, tmp)
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, old / "previous")
        os.replace(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    return written


def _figures(result: DesignResult, folder: Path) -> list[Path]:
    from trackdecay.design import plotting

    written = []
    for name, fig in (
        ("front", plotting.front_figure(result)),
        ("tdr", plotting.tdr_figure(result)),
    ):
        for ext in ("png", "svg"):
            fig.savefig(folder / f"{name}.{ext}", dpi=150 if ext == "png" else None)
            written.append(Path(f"{name}.{ext}"))
        plotting.close(fig)
    return written
