"""Start-up of the command line and the lazy package faces (issue 15 item 3).

``trackdecay --help`` builds the parser without numpy and the model; the package faces
(``trackdecay``, ``trackdecay.calibration``, ...) import a name the first time it is used.
These tests assert on what is imported, not on time (``benchmarks/startup.py`` times it).
"""

from __future__ import annotations

import importlib
import pickle
import subprocess
import sys
import textwrap

import pytest

import trackdecay
from trackdecay.commands import _choices

FACES = [
    "trackdecay",
    "trackdecay.calibration",
    "trackdecay.components",
    "trackdecay.config",
    "trackdecay.design",
    "trackdecay.en15461",
    "trackdecay.io",
    "trackdecay.irregular",
    "trackdecay.noise",
    "trackdecay.study",
]


def _fresh(code: str) -> str:
    """Standard output of ``code`` run in a new interpreter."""
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    return done.stdout.strip()


def test_help_imports_neither_numpy_nor_the_model() -> None:
    out = _fresh(
        """
        import contextlib, io, sys
        from trackdecay.cli import main
        with contextlib.redirect_stdout(io.StringIO()) as text:
            try:
                main(["--help"])
            except SystemExit:
                pass
        assert text.getvalue().startswith("usage: trackdecay"), text.getvalue()
        heavy = ("numpy", "scipy", "xarray", "pandas", "matplotlib")
        model = ("calibration", "design", "periodic", "model", "response", "truncated")
        loaded = [m for m in heavy if m in sys.modules]
        loaded += [m for m in sys.modules if m.split(".")[1:2] and m.split(".")[1] in model]
        print(sorted(loaded))
        """
    )
    assert out == "[]"


@pytest.mark.parametrize("command", ["receptance", "tdr", "design", "en15461", "noise"])
def test_a_command_help_imports_no_model(command: str) -> None:
    out = _fresh(
        f"""
        import contextlib, io, sys
        from trackdecay.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            try:
                main([{command!r}, "--help"])
            except SystemExit:
                pass
        print(sorted(m for m in ("numpy", "trackdecay.model") if m in sys.modules))
        """
    )
    assert out == "[]"


def test_import_trackdecay_imports_no_submodule_of_the_model() -> None:
    out = _fresh(
        """
        import sys
        import trackdecay
        print(sorted(m for m in sys.modules if m.startswith(("trackdecay.", "numpy"))))
        """
    )
    assert out == "['trackdecay._lazy', 'trackdecay._version']"


@pytest.mark.parametrize(
    ("copy", "owner", "name"),
    [
        ("POSITIONS", "trackdecay.response", "NAMED_POSITIONS"),
        ("POINTS_PER_BAND", "trackdecay.decay_result", "POINTS_PER_BAND"),
        ("PARTITION_EXTENT_BAYS", "trackdecay.decay_result", "PARTITION_EXTENT_BAYS"),
        ("OBJECTIVES", "trackdecay.design.objectives", "OBJECTIVES"),
        ("AGGREGATES", "trackdecay.design.objectives", "AGGREGATES"),
        ("LAYOUTS", "trackdecay.design.space", "LAYOUTS"),
        ("MAX_STAGES", "trackdecay.design.space", "MAX_STAGES"),
    ],
)
def test_the_parsers_copies_of_model_constants_agree(copy: str, owner: str, name: str) -> None:
    value = getattr(importlib.import_module(owner), name)
    if isinstance(value, dict):
        value = tuple(value)
    assert getattr(_choices, copy) == value


@pytest.mark.parametrize("face", FACES)
def test_a_lazy_face_exports_exactly_its_table(face: str) -> None:
    module = importlib.import_module(face)
    table = module._EXPORTS
    assert set(table) == set(module.__all__) - {"__version__"}
    assert dir(module) == sorted(module.__all__)
    for name, home in table.items():
        assert getattr(module, name) is getattr(importlib.import_module(home), name), name
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        module.no_such_name  # noqa: B018


def test_a_submodule_imported_first_does_not_hide_the_function_of_its_name() -> None:
    """``trackdecay.propagation`` is the function, also when the module of that name was
    imported before the package's face resolved it."""
    out = _fresh(
        """
        import trackdecay.propagation
        import trackdecay
        from trackdecay import propagation
        print(callable(trackdecay.propagation), trackdecay.propagation is propagation,
              type(propagation).__name__)
        """
    )
    assert out == "True True function"


def test_every_exported_name_imports_with_from() -> None:
    out = _fresh(
        """
        from trackdecay import *
        import trackdecay
        missing = [n for n in trackdecay.__all__ if n not in globals()]
        print(missing)
        """
    )
    assert out == "[]"


def test_objects_from_lazy_names_pickle() -> None:
    """What the Dask workers receive: the task function and a track (by module path)."""
    from trackdecay.runner import compute_task

    track = trackdecay.reference_track(dampers=True)
    assert pickle.loads(pickle.dumps(track)) == track
    assert pickle.loads(pickle.dumps(compute_task)) is compute_task


def test_python_m_trackdecay_help() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "trackdecay", "--help"],
        capture_output=True,
        text=True,
        check=False,
        timeout=120,
    )
    assert done.returncode == 0
    assert "receptance" in done.stdout


def test_running_one_command_imports_no_other_command() -> None:
    out = _fresh(
        """
        import contextlib, io, sys
        from trackdecay.cli import main
        with contextlib.redirect_stdout(io.StringIO()):
            try:
                main(["receptance", "--help"])
            except SystemExit:
                pass
        print(sorted(m for m in sys.modules if m.startswith("trackdecay.commands.")))
        """
    )
    assert (
        out == "['trackdecay.commands._choices', 'trackdecay.commands._common', "
        "'trackdecay.commands.receptance']"
    )
