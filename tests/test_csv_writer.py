"""io.write_csv writes what ``DataFrame.to_csv(index=False, float_format=...)`` writes, byte
for byte (the report's figure data and tables; issue 15 item 2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd  # type: ignore[import-untyped]
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from trackdecay.io import write_csv


def _both(frame: pd.DataFrame, tmp_path: Path, float_format: str = "%.6g") -> tuple[str, str]:
    ours, theirs = tmp_path / "ours.csv", tmp_path / "pandas.csv"
    write_csv(frame, ours, float_format)
    frame.to_csv(theirs, index=False, float_format=float_format)
    return ours.read_text(encoding="utf-8"), theirs.read_text(encoding="utf-8")


def test_mixed_columns_as_pandas_writes_them(tmp_path: Path) -> None:
    """Floats (NaN, inf, -0.0, huge and tiny), ints, bools, text that needs quoting, a
    missing label, and a header that needs quoting."""
    frame = pd.DataFrame(
        {
            "pad": ["soft", "stiff", 'say "hi"', "a,b", "two\nlines", None],
            "bay, m": [0.544, 0.544, 0.595, np.nan, -0.0, 0.0],
            "value": [1.23456789e-9, -np.inf, np.inf, 123456789.0, 5e-324, -0.0],
            "n": np.arange(6, dtype=np.int64),
            "u": np.arange(6, dtype=np.uint8),
            "flag": [True, False, True, True, False, False],
            "single": np.array([0.1, 0.2, 0.3, 0.4, 0.5, np.nan], dtype=np.float32),
            "empty": ["", "x", "", "x", "", "x"],
        }
    )
    ours, theirs = _both(frame, tmp_path)
    assert ours == theirs
    assert ours.endswith("\n,0,-0,5,5,False,,x\n")  # 0.0 and -0.0 each keep their sign


def test_a_tidy_figure_table(tmp_path: Path) -> None:
    """A long table whose grid columns repeat (as the figure data do)."""
    rng = np.random.default_rng(3)
    n = 5000
    frame = pd.DataFrame(
        {
            "pad": np.repeat(["soft", "stiff"], n // 2),
            "frequency": np.tile(np.linspace(10, 2500, n // 10), 10),
            "receptance_magnitude_m_per_n": 10 ** rng.uniform(-11, -7, n),
            "phase_deg": rng.uniform(-180, 180, n),
        }
    )
    ours, theirs = _both(frame, tmp_path, "%.9g")
    assert ours == theirs
    assert len(ours.splitlines()) == n + 1


def test_other_kinds_are_left_to_pandas(tmp_path: Path) -> None:
    """Dates, complex numbers and numbers in an object column: the pandas text."""
    frame = pd.DataFrame(
        {
            "when": pd.to_datetime(["2024-01-01", "2024-06-30"]),
            "z": [1 + 2j, 3 - 4j],
            "mixed": np.array([1.5, "a"], dtype=object),
        }
    )
    ours, theirs = _both(frame, tmp_path)
    assert ours == theirs


@settings(max_examples=40, deadline=None)
@given(
    values=hnp.arrays(
        np.float64,
        st.integers(0, 40),
        elements=st.floats(allow_nan=True, allow_infinity=True, width=64),
    ),
    labels=st.lists(st.text(max_size=6), min_size=1, max_size=4),
    digits=st.sampled_from(["%.6g", "%.9g", "%.3f"]),
)
def test_any_floats_and_labels(
    values: np.ndarray, labels: list[str], digits: str, tmp_path_factory: pytest.TempPathFactory
) -> None:
    """Random floats and random text: the same bytes as pandas."""
    text = [labels[k % len(labels)] for k in range(values.size)]
    frame = pd.DataFrame({"label": pd.Series(text, dtype=object), "value": values})
    ours, theirs = _both(frame, tmp_path_factory.mktemp("csv"), digits)
    assert ours == theirs


def test_an_open_text_file_gets_the_same_text() -> None:
    """Into an open text file (the commands' atomic files), also for a kind left to pandas."""
    import io

    frame = pd.DataFrame({"pad": ["soft", "a,b"], "k": [1.5e8, -0.0], "n": [1, 2]})
    mixed = frame.assign(when=pd.to_datetime(["2026-01-01", "2026-01-02"]))
    for table in (frame, mixed):
        handle = io.StringIO()
        write_csv(table, handle, "%.9g")
        assert handle.getvalue() == table.to_csv(index=False, float_format="%.9g")
