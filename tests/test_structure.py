"""The package's shape: the export list, the output registry, one set of limits, the layers.

docs/structure.md describes what is checked here.
"""

from __future__ import annotations

import ast
from contextlib import nullcontext
from pathlib import Path

import numpy as np
import pytest

import trackdecay
from trackdecay import config, study
from trackdecay.cli import main
from trackdecay.errors import UserError
from trackdecay.presets import reference_track

PACKAGE = Path(trackdecay.__file__).parent
#: Modules of layers 1 and 2 (physics, model objects and results), relative to the package.
LOWER_LAYERS = (
    "bands.py",
    "components/elements.py",
    "components/flexible_sleepers.py",
    "components/library.py",
    "components/rails.py",
    "components/tables.py",
    "dampers.py",
    "decay.py",
    "decay_result.py",
    "en15461/defaults.py",
    "en15461/physics.py",
    "en15461/result.py",
    "errors.py",
    "features.py",
    "irregular/physics.py",
    "irregular/random_zone.py",
    "irregular/response.py",
    "irregular/track.py",
    "model.py",
    "noise/change.py",
    "noise/cnossos_tables.py",
    "noise/components.py",
    "noise/defaults.py",
    "noise/pass_by.py",
    "noise/rail.py",
    "noise/rolling.py",
    "noise/settings.py",
    "periodic/__init__.py",
    "periodic/cell.py",
    "periodic/displacement.py",
    "periodic/exponentials.py",
    "periodic/floquet.py",
    "periodic/free_waves.py",
    "periodic/partition.py",
    "periodic/point_force.py",
    "periodic/solution.py",
    "periodic/tables.py",
    "positions.py",
    "presets.py",
    "propagation.py",
    "response.py",
    "semiseparable.py",
    "sleepers.py",
    "standards.py",
    "supports.py",
    "timoshenko.py",
    "transfer.py",
    "truncated.py",
    "units.py",
    "viscoelastic.py",
    "waves.py",
)
#: Packages and modules of layer 3.
UPPER = (
    "study",
    "config",
    "report",
    "io",
    "runner",
    "plotting",
    "progress",
    "scaleout",
    "calibration",
    "design",
    "cli",
    "commands",
)
#: Figures of a concept package (layer 3, imported lazily by the results' ``.plot()``).
PLOT_MODULES = ("en15461/plot.py", "noise/plot.py")


def _imports(path: Path, top_level_only: bool) -> set[str]:
    tree = ast.parse(path.read_text("utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    found: set[str] = set()
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found.update(f"{node.module}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
    return found


def test_every_exported_name_resolves() -> None:
    for name in trackdecay.__all__:
        assert hasattr(trackdecay, name), name
    assert trackdecay.virtual_measurement is trackdecay.en15461.virtual_measurement
    assert trackdecay.from_transfer_function is trackdecay.en15461.from_transfer_function
    np.testing.assert_allclose(trackdecay.position_grid(0.6)[-1], 66 * 0.6)
    assert list(trackdecay.third_octave_bands(100, 200).nominal) == [100, 125, 160, 200]


def test_lower_layers_import_nothing_above_them() -> None:
    """Layers 1-2 import no layer-3 module at import time (``.plot`` imports lazily)."""
    for rel in LOWER_LAYERS:
        names = _imports(PACKAGE / rel, top_level_only=True)
        above = sorted(n for n in names for u in UPPER if n.startswith(f"trackdecay.{u}"))
        assert not above, f"{rel} imports {above}"


def test_nothing_below_the_command_line_imports_it() -> None:
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] == "commands" or rel.name in ("cli.py", "__main__.py"):
            continue  # the command line itself (``python -m trackdecay`` is cli.main)
        names = _imports(path, top_level_only=False)
        assert not any(n.startswith("trackdecay.commands") for n in names), rel
        assert "trackdecay.cli" not in names, rel


def test_the_registry_has_one_function_per_output() -> None:
    assert tuple(study.REGISTRY) == study.OUTPUTS
    assert tuple(study.FILE_NAMES.get(o, o) for o in study.OUTPUTS) == config.FILE_OUTPUTS
    parsed = config.loads('[study]\noutputs = ["frequencies", "tdr"]\n')
    assert parsed.settings.outputs == ("main_frequencies", "tdr")
    assert 'outputs = [\n    "frequencies",\n    "tdr",\n]' in config.dumps(parsed)


def test_progress_counts_the_registry_tasks() -> None:
    """The bar's total is the sum of the registry's task counts, and every task steps once;
    main frequencies bring the receptance they are read from."""
    grid = study.ScenarioGrid.from_function(
        {"dampers": ("without", "with")},
        lambda dampers: reference_track(dampers=dampers == "with"),
    )
    settings = study.StudySettings(
        frequency=(50.0, 1500.0, 10.0), outputs=("main_frequencies", "waves"), wave_points=41
    )
    calls: list[tuple[int, int, str]] = []
    ds = study.compute_study(grid, settings, progress=lambda *c: calls.append(c))
    # receptance 2 scenarios x 2 positions, main frequencies of the one bare track, waves
    assert [c[0] for c in calls] == list(range(1, 7))
    assert {c[1] for c in calls} == {6}
    assert {"receptance", "main_frequency", "supported_wave"} <= set(ds.data_vars)
    assert "tdr" not in ds


@pytest.mark.parametrize("fmax", [20_000.0, 20_001.0])
def test_one_highest_frequency_everywhere(fmax: float, tmp_path: Path) -> None:
    """Issue 11 item 10: the commands, the study files and the engine share their limits."""
    ok = fmax <= study.MAX_FREQUENCY
    text = f'[study]\noutputs = ["receptance"]\nfrequency = {{ max = "{fmax:g} Hz" }}\n'
    if ok:
        assert config.loads(text).settings.frequency[1] == fmax
    else:
        with pytest.raises(UserError, match=r"study\.frequency\.max.*out of range"):
            config.loads(text)
    waves = f'[study.waves]\nfree_frequency = "{fmax:g} Hz"\n'
    if ok:
        assert config.loads(waves).settings.free_wave_frequency == fmax
    else:
        with pytest.raises(UserError, match="free_frequency"):
            config.loads(waves)
    with pytest.raises(ValueError, match="StudySettings") if not ok else nullcontext():
        study.StudySettings(frequency=(fmax - 100.0, fmax, 1.0))
    with pytest.raises(ValueError, match="snapshot frequency") if not ok else nullcontext():
        study.StudySettings(wave_frequencies=(fmax,))
    if not ok:  # the commands refuse before computing
        out = str(tmp_path / "x.csv")
        args = ["--fmin", "19000", "--fmax", f"{fmax:g}", "--df", "100", "-o", out]
        assert main(["receptance", *args]) == 2
        assert main(["waves", "--frequency", f"{fmax:g}", "-o", out]) == 2
        assert not Path(out).exists()


def test_every_module_of_the_package_is_placed_in_a_layer() -> None:
    """A new module is either in LOWER_LAYERS or under a layer-3 name (so the layer check
    above cannot miss it)."""
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        if path.name == "__init__.py" or rel.startswith("_"):
            continue
        top = rel.split("/")[0].removesuffix(".py")
        assert rel in LOWER_LAYERS or top in UPPER or rel in PLOT_MODULES, rel
