"""The report's tables: the damper-effect threshold and summary per bay, the paper's printed
numbers beside ours, the damped track's extrema, the choices of a user's study.

Source: issue 10 items 2, 3, 6, 7 (a new user reading the report against the paper)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from trackdecay import features, study
from trackdecay.model import Rail
from trackdecay.presets import reference_track
from trackdecay.report import paper_values, tables
from trackdecay.response import receptance

BANDS = [400.0, 500.0, 630.0, 800.0, 1000.0]


def _effect_dataset(without: list[list[float]], with_: list[list[float]]) -> xr.Dataset:
    """A ``tdr`` (bay, pad, dampers, position, band) with the given rows per bay."""
    tdr = np.stack([np.array(without), np.array(with_)], axis=1)  # (bay, dampers, band)
    values = tdr[:, None, :, None, :]  # pad, position of length one
    return xr.Dataset(
        {"tdr": (("bay", "pad", "dampers", "position", "band"), values)},
        coords={
            "bay": [0.544, 0.595],
            "pad": ["stiff"],
            "dampers": ["without", "with"],
            "position": ["midspan"],
            "band": BANDS,
        },
        attrs={"grid_dims": json.dumps(["pad", "bay", "dampers"])},
    )


def test_threshold_counts_either_criterion_and_is_stated() -> None:
    gain = np.array([0.3, 0.9, 1.0, 0.2, -0.5])
    ratio = np.array([1.3, 1.1, 1.05, 1.24, 0.9])
    assert list(tables.RaiseThreshold().raised(gain, ratio)) == [True, False, True, False, False]
    both = tables.RaiseThreshold(rule="both")
    assert not both.raised(gain, ratio).any()
    only_ratio = tables.RaiseThreshold(increase=None, ratio=1.2)
    assert list(only_ratio.raised(gain, ratio)) == [True, False, False, True, False]
    assert tables.RaiseThreshold().describe() == "by at least 1 dB/m or 25 %"
    assert tables.RaiseThreshold(rule="both").describe() == "by at least 1 dB/m and 25 %"
    for bad in ({"increase": None, "ratio": None}, {"ratio": 0.9}, {"rule": "any"}):
        with pytest.raises(ValueError, match="RaiseThreshold"):
            tables.RaiseThreshold(**bad)  # type: ignore[arg-type]


def test_damper_effect_follows_the_threshold_and_reports_each_bay() -> None:
    """A gain of 0.1 dB/m on 2 dB/m (+5 %) is not 'raised'; the largest increase is given per
    bay (the pooled 4.5 dB/m of the second bay does not stand for the first)."""
    without = [[2.0, 2.0, 8.0, 4.0, 2.0], [2.0, 2.0, 7.0, 4.0, 2.0]]
    with_ = [[2.1, 2.8, 11.9, 6.0, 2.05], [2.1, 2.1, 11.5, 5.2, 2.0]]
    effect = tables.damper_effect_table(_effect_dataset(without, with_))
    first = effect[effect["bay_m"] == 0.544].iloc[0]
    assert first["bands_raised"] == "500 630 800"
    assert (first["raised_from_hz"], first["raised_to_hz"]) == (500.0, 800.0)
    assert first["max_increase_db_per_m"] == pytest.approx(3.9)
    assert first["raise_criterion"] == "by at least 1 dB/m or 25 %"
    second = effect[effect["bay_m"] == 0.595].iloc[0]
    assert second["bands_raised"] == "630 800"
    lines = tables.damper_summary(effect)
    assert len(lines) == 2
    assert lines[0].startswith("Bay 0.544 m, stiff pads, force at mid-span:")
    assert "from 500 to 800 Hz" in lines[0]
    assert "3.90 dB/m" in lines[0]
    assert lines[1].startswith("Bay 0.595 m")
    assert "4.50 dB/m" in lines[1]
    strict = tables.damper_effect_table(
        _effect_dataset(without, with_), tables.RaiseThreshold(increase=5.0, ratio=None)
    )
    assert strict["bands_raised"].tolist() == ["", ""]
    assert "in no band" in tables.damper_summary(strict)[0]


@pytest.fixture(scope="module")
def reference_ds() -> xr.Dataset:
    """The reference grid, quick settings, receptance / TDR / main frequencies."""
    settings = dataclasses.replace(
        study.StudySettings.quick(), outputs=("receptance", "tdr", "main_frequencies")
    )
    return study.compute_study(study.reference_grid(), settings, progress=False)


def test_paper_tables_put_the_printed_values_beside_ours(reference_ds: xr.Dataset) -> None:
    """Every cell of Tables 2-3 has a row (printed: not available, with the file to fill);
    the pinned-pinned slip is named with its numbers; the printed 4.09 dB/m stands beside
    our largest stiff-pad increase on the 0.544 m bay with the difference."""
    main = tables.paper_main_frequencies(reference_ds)
    assert len(main) == 2 * 2 * 2 * 5 == len(paper_values.MAIN_FREQUENCIES)
    assert (main["printed_source"] == tables.NOT_AVAILABLE_TEXT).all()
    assert main["printed_hz"].isna().all()
    light = reference_ds["main_frequency"].isel(dampers=0)
    row = main[(main["pad"] == "stiff") & (main["frequency"] == "high resonance")].iloc[0]
    assert row["computed_hz"] == pytest.approx(
        float(light.sel(bay=0.544, pad="stiff", ballast="tamped", feature="high_resonance"))
    )
    pinned = tables.paper_pinned_pinned(reference_ds)
    short = pinned[pinned["bay_m"] == 0.544]
    assert (short["printed_table_hz"] == 1353.0).all()
    assert (short["printed_text_hz"] == 1135.5).all()
    # the text and ours agree within 0.2 %, the Table 2 cell is 19 % off: named a slip
    assert np.all(np.abs(short["difference_text_hz"]) < 0.002 * 1135.5)
    assert all("Table 2 prints 1353 Hz" in n and "slip" in n for n in short["note"])
    # the simply supported span is the analytic check (model.md §9): within 2 %
    assert np.allclose(pinned["computed_hz"], pinned["simply_supported_span_hz"], rtol=0.02)
    assert pinned[pinned["bay_m"] == 0.595]["printed_table_hz"].isna().all()
    effect = tables.damper_effect_table(reference_ds)
    damper = tables.paper_damper_effect(reference_ds, effect)
    stated = damper[damper["position"] == "not stated"].iloc[0]
    assert stated["pad"] == "stiff"
    assert stated["printed_max_increase_db_per_m"] == 4.09
    on_bay = effect[(effect["bay_m"] == 0.544) & (effect["pad"] == "stiff")]
    assert stated["computed_max_increase_db_per_m"] == on_bay["max_increase_db_per_m"].max()
    assert stated["difference_db_per_m"] == pytest.approx(
        stated["computed_max_increase_db_per_m"] - 4.09
    )
    assert (damper["printed_raised"] == "400 to 1250-1600 Hz").all()
    assert len(damper) == 2 * 2 + 1


def test_damped_extrema_are_the_damped_tracks_own(reference_ds: xr.Dataset) -> None:
    """Issue 10 item 6: the 'with dampers' extrema come from the curve with dampers (they
    move), the bare rows stay the bare track's; the light-damping values are the bare
    track's and say so."""
    damped = reference_ds["damped_main_frequency"]
    sel = {"pad": "stiff", "ballast": "tamped", "bay": 0.544, "position": "midspan"}
    bare, with_ = (damped.sel(**sel, dampers=d) for d in ("without", "with"))
    assert not np.allclose(bare.values, with_.values, equal_nan=True)
    frequency = reference_ds["frequency"].values
    track = reference_track(pad="stiff", ballast="tamped", bay="short", dampers=True)
    light = features.main_frequencies(
        frequency,
        *(
            receptance(track.without_dampers().light_damping(), frequency, p).values
            for p in ("midspan", "above_sleeper")
        ),
    )
    own = features.damped_extrema(
        frequency, receptance(track, frequency, "midspan").values, light, "midspan"
    )
    np.testing.assert_allclose(with_.values, own, equal_nan=True)
    main = reference_ds["main_frequency"]
    assert "bare track" in main.attrs["long_name"]
    assert "the same along dampers" in main.attrs["comment"]
    frame = tables.damped_frequency_table(reference_ds)
    assert list(frame.columns[:5]) == ["bay_m", "pad", "ballast", "position", "dampers"]
    assert len(frame) == 2 * 2 * 2 * 2 * 2


def test_choices_describe_the_users_study() -> None:
    """Issue 10 item 7: the choices list only the outputs asked for, and the light-damping
    choice states the study's own rail loss factor (0.02 here, not the paper's 0.01)."""
    base = reference_track()
    rail = Rail(**{**dataclasses.asdict(base.rail), "loss_factor": 0.02})
    track = dataclasses.replace(base, rail=rail)
    only_tdr = study.study_choices(study.StudySettings(outputs=("tdr",)), [track])
    questions = [c["question"] for c in only_tdr]
    assert "Main frequencies: which curve and which damping" not in questions
    assert not any("snapshot" in q.lower() for q in questions)
    assert "TDR sum weights" in questions
    frequencies = study.study_choices(study.StudySettings(outputs=("main_frequencies",)), [track])
    text = next(c["choice"] for c in frequencies if c["question"].startswith("Main frequencies"))
    assert "rail loss factor 0.02 kept" in text
    assert "0.01" not in text
    assert not any("Fig." in c["question"] for c in frequencies)


def test_markdown_and_html_cells_read_dashes_for_missing_values() -> None:
    frame = pd.DataFrame({"printed_hz": [np.nan, 1353.0], "pad": ["soft", "stiff"]})
    md = tables.markdown(frame, 1)
    assert "| – | soft |" in md
    assert "| 1353.0 | stiff |" in md
