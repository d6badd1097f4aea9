"""The output folder of a fit (layer 3): the fitted study file, CSV tables, JSON, figure,
report page.

Written whole or not at all: into a temporary folder beside the target, renamed into place.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from trackdecay import config
from trackdecay.calibration.result import FitResult, display
from trackdecay.errors import UserError
from trackdecay.io.atomic import publish


def _slug(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", label).strip("-") or "measurement"


def study_text(result: FitResult, measurement: str | None = None) -> str:
    """TOML study file of a fitted track, with the fit as comments (``trackdecay run``
    reads it)."""
    from trackdecay import __version__

    label = measurement if measurement is not None else next(iter(result.tracks))
    if label not in result.tracks:
        raise ValueError(
            f"no measurement {label!r}; the fit has {', '.join(map(repr, result.tracks))}"
        )
    track = result.tracks[label]
    study = config.parse({"track": config.track_to_config(track)}, "fitted track")
    model = "EN 15461 virtual measurement" if result.model == "en15461" else "paper-style TDR"
    lines = [
        f"# Track fitted by trackdecay {__version__} (trackdecay fit) to measurement {label!r}",
        f"# model side of the decay rates: {model}; rms residual {result.rms_db:.3f} dB",
        "# fitted parameters (1 sigma):",
    ]
    for p in result.parameters:
        if label not in p.measurements:
            continue
        flags = (f" [at {p.at_bound} bound]" if p.at_bound else "") + (
            "" if p.identifiable else " [not identifiable]"
        )
        value, std = display(p.value, p.unit, 6), display(p.std, p.unit, 3)
        lines.append(f"#   {p.path} = {value} +- {std}{flags}")
    lines.append("# Run it with:  trackdecay run <this file>")
    return "\n".join(lines) + "\n\n" + config.dumps(study)


def _csv_text(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_format(v) for v in row])
    return buffer.getvalue()


def _format(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else (f"{value:.9g}" if math.isfinite(value) else "inf")
    return str(value)


def parameters_csv(result: FitResult) -> str:
    """``name,value,unit,std,lower,upper,at_bound`` then ``bound,identifiable,start,std_log,
    measurements`` per fitted parameter."""
    rows = [
        (
            p.name,
            p.value,
            p.unit,
            p.std,
            p.lower,
            p.upper,
            bool(p.at_bound),
            p.at_bound,
            p.identifiable,
            p.start,
            math.nan if p.std_log is None else p.std_log,
            ";".join(p.measurements),
        )
        for p in result.parameters
    ]
    header = (
        "name,value,unit,std,lower,upper,at_bound,bound,identifiable,start,std_log,measurements"
    )
    return _csv_text(header.split(","), rows)


def correlation_csv(result: FitResult) -> str:
    names = [p.name for p in result.parameters]
    rows = [(n, *map(float, result.correlation[i])) for i, n in enumerate(names)]
    return _csv_text(["name", *names], rows)


def residuals_csv(result: FitResult) -> str:
    """Decay-rate residuals, one row per band of every measured decay rate."""
    other = "en15461" if result.model == "paper" else "paper"
    header = [
        "measurement",
        "band_hz",
        "measured_db_per_m",
        "fitted_db_per_m",
        "residual_db",
        "used",
        "left_out_because",
        f"{other}_db_per_m",
    ]
    rows = []
    for b in result.blocks:
        if b.kind != "decay_rate":
            continue
        alt = b.alternative if b.alternative is not None else np.full(b.axis.size, np.nan)
        for i in range(b.axis.size):
            rows.append(
                (
                    b.measurement,
                    f"{b.axis[i]:g}",
                    float(b.measured[i]),
                    float(b.fitted[i]),
                    float(b.residual_db[i]),
                    bool(b.used[i]),
                    b.reasons[i],
                    float(alt[i]),
                )
            )
    return _csv_text(header, rows)


def response_residuals_csv(result: FitResult) -> str | None:
    """Frequency-response residuals (levels in dB re 1 m/N), or None without any."""
    header = [
        "measurement",
        "frequency_hz",
        "measured_db",
        "fitted_db",
        "residual_db",
        "measured_phase_deg",
        "fitted_phase_deg",
        "phase_residual_db",
        "used",
    ]
    rows = []
    for b in result.blocks:
        if b.kind != "frequency_response":
            continue
        complex_data = np.iscomplexobj(b.measured)
        for i in range(b.axis.size):
            rows.append(
                (
                    b.measurement,
                    float(b.axis[i]),
                    float(20 * np.log10(np.abs(b.measured[i]))),
                    float(20 * np.log10(np.abs(b.fitted[i]))),
                    float(b.residual_db[i]),
                    float(np.degrees(np.angle(b.measured[i]))) if complex_data else math.nan,
                    float(np.degrees(np.angle(b.fitted[i]))),
                    float(b.phase_residual_db[i]) if b.phase_residual_db is not None else math.nan,
                    bool(b.used[i]),
                )
            )
    return _csv_text(header, rows) if rows else None


def summary(result: FitResult) -> dict[str, Any]:
    """Everything about the fit as plain data (``summary.json``)."""
    from trackdecay import __version__

    def finite(x: float | None) -> float | None:
        return None if x is None or not math.isfinite(x) else float(x)

    s = result.settings
    return {
        "trackdecay": __version__,
        "rms_db": finite(result.rms_db),
        "start_rms_db": finite(result.start_rms_db),
        "inner_optimum_rms_db_at_final_settings": finite(result.inner_rms_db),
        "cost": finite(result.cost),
        "evaluations": result.evaluations,
        "model_solves": result.model_solves,
        "seconds": round(result.seconds, 3),
        "message": result.message,
        "success": result.success,
        "seed": result.seed,
        "model": result.model,
        "model_difference_rms_db": finite(result.model_difference_db),
        "uncertainty": "absolute (given std)" if result.sigma_given else "from residual scatter",
        "settings": {
            "global_search": s.global_search,
            "popsize": s.popsize,
            "maxiter": s.maxiter,
            "local_evaluations": s.local_evaluations,
            "inner": {
                "lines_per_band": s.inner.lines_per_band,
                "points_per_band": s.inner.points_per_band,
            },
            "final": {
                "lines_per_band": s.final.lines_per_band,
                "points_per_band": s.final.points_per_band,
            },
            "jacobian_step": s.jacobian_step,
        },
        "stages": [
            {
                "name": st.name,
                "evaluations": st.evaluations,
                "seconds": round(st.seconds, 3),
                "rms_db": finite(st.rms_db),
            }
            for st in result.stages
        ],
        "parameters": [
            {
                "name": p.name,
                "path": p.path,
                "measurements": list(p.measurements),
                "value": p.value,
                "unit": p.unit,
                "std": finite(p.std),
                "std_log": finite(p.std_log),
                "interval_1sigma": [finite(v) for v in p.interval],
                "lower": p.lower,
                "upper": p.upper,
                "start": p.start,
                "log": p.log,
                "at_bound": p.at_bound or None,
                "identifiable": p.identifiable,
                "change_from_inner": p.change_from_inner,
            }
            for p in result.parameters
        ],
        "correlation": [[finite(float(c)) for c in row] for row in result.correlation],
        "directions": [
            {
                "components": dict(d.components),
                "singular_value": finite(d.singular_value),
                "condition": finite(d.condition),
                "extent_nepers": finite(d.extent),
                "identifiable": d.identifiable,
            }
            for d in result.directions
        ],
        "measurements": [
            {
                "measurement": b.measurement,
                "kind": b.kind,
                "source": b.source,
                "rms_db": finite(b.rms_db),
                "sigma_db": finite(b.sigma_db),
                "points": int(b.used.size),
                "used": int(b.used.sum()),
                "left_out": {
                    f"{b.axis[i]:g}": b.reasons[i] for i in range(b.axis.size) if not b.used[i]
                },
            }
            for b in result.blocks
        ],
        "notes": list(result.notes),
    }


def output_files(result: FitResult) -> dict[str, str]:
    """Text files of the output folder: name -> content."""
    files = {
        "fit.toml": study_text(result),
        "parameters.csv": parameters_csv(result),
        "correlation.csv": correlation_csv(result),
        "residuals.csv": residuals_csv(result),
        "summary.json": json.dumps(summary(result), indent=1, allow_nan=False) + "\n",
    }
    response = response_residuals_csv(result)
    if response is not None:
        files["receptance_residuals.csv"] = response
    if len(set(result.tracks.values())) > 1:
        for label in result.tracks:
            files[f"fit-{_slug(label)}.toml"] = study_text(result, label)
    return files


def check_output_dir(out: str, force: bool) -> Path:
    """The output folder, refusing a non-empty one unless ``force``; raises UserError."""
    path = Path(out)
    if path.exists() and not path.is_dir():
        raise UserError(f"output {out!r} exists and is not a folder")
    if path.is_dir() and any(path.iterdir()) and not force:
        raise UserError(f"output folder {out!r} is not empty; use --force to replace it")
    return path


def write_outputs(
    result: FitResult,
    out: str,
    force: bool = False,
    figure: bool = True,
    *,
    report: bool = True,
    title: str | None = None,
    command: str | None = None,
) -> list[str]:
    """Write the output folder whole or not at all (a temporary folder renamed into place).

    Parameters
    ----------
    result : FitResult
    out : str
        The folder.
    force : bool
        Replace a non-empty folder.
    figure : bool
        Draw ``fit.png`` and ``fit.svg``.
    report : bool
        Write the report page ``index.html`` / ``index.md``
        (:mod:`trackdecay.calibration.page`).
    title, command : str, optional
        What was fitted (the track file's name) and the command line, for the page.

    Returns
    -------
    list of str
        The file names written.
    """
    target = check_output_dir(out, force).resolve()
    target.parent.mkdir(parents=True, exist_ok=True)
    texts = output_files(result)
    tmp: Path | None = None
    try:
        tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
        publish(tmp)
        for name, text in texts.items():
            (tmp / name).write_text(text, encoding="utf-8")
            publish(tmp / name)
        names = list(texts)
        if figure:
            import matplotlib.pyplot as plt

            fig = result.plot()
            try:
                for suffix in ("png", "svg"):
                    fig.savefig(tmp / f"fit.{suffix}", format=suffix, dpi=150)
                    publish(tmp / f"fit.{suffix}")
                    names.append(f"fit.{suffix}")
            finally:
                plt.close(fig)
        if report:
            from trackdecay.calibration import page

            figures = [n for n in names if n.startswith("fit.") and n != "fit.toml"]
            for name, text in page.page_files(
                result, texts, figures, title=title, command=command
            ).items():
                (tmp / name).write_text(text, encoding="utf-8")
                publish(tmp / name)
                names.append(name)
        old = None
        if target.exists():
            old = Path(
                tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent)
            )
            os.replace(target, old / "previous")
        os.replace(tmp, target)
        tmp = None
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return names
