"""A named position or a distance: one rule for the three kinds of study file.

``[study] positions``, ``[design] force_positions`` and ``[fit] position`` go through
:mod:`trackdecay.config.positions`; these tests hold the three to the same answers and the
same messages, and check the command line's handling of a bad value for each. The command
line's ``--position`` goes through the same rule: the same answers, the same messages after
argparse's naming of the option.
"""

from __future__ import annotations

import argparse
import csv
import math
from collections.abc import Callable
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.test_cli_commands import _user_error
from tests.test_cli_design import STUDY as DESIGN_STUDY
from tests.test_cli_design import _write_study
from tests.test_cli_fit import GOOD_TDR, START_TRACK
from trackdecay import config, response
from trackdecay.calibration.fitfile import parse_fit_table
from trackdecay.cli import _command_modules, main
from trackdecay.commands._common import position_arg
from trackdecay.config.positions import ACCEPTED, parse_position, parse_position_text
from trackdecay.config.quantities import shown
from trackdecay.design.table import parse_design
from trackdecay.errors import UserError
from trackdecay.positions import NAMED_POSITIONS, POSITION_LIMIT
from trackdecay.study import position_from_label

SOURCE = "s.toml"


def _study(value: object) -> object:
    positions = config.parse({"study": {"positions": [value]}}, SOURCE).settings.positions
    label = positions[0]
    return label if label in NAMED_POSITIONS else position_from_label(label)


def _design(value: object) -> object:
    return parse_design({"force_positions": [value]}).force_positions[0]


def _fit(value: object) -> object:
    return parse_fit_table({"position": value}, SOURCE).position


#: Each kind of file: how it reads one position, and the key path it names for it.
KINDS: dict[str, tuple[Callable[[object], object], str]] = {
    "study": (_study, "study.positions[0]"),
    "design": (_design, "design.force_positions[0]"),
    "fit": (_fit, "fit.position"),
}


def _outcome(kind: str, value: object) -> tuple[str, object]:
    """``("ok", position)`` or ``("error", message)`` with the file name and key path taken
    out, so that the three kinds can be compared."""
    read, key = KINDS[kind]
    try:
        return "ok", read(value)
    except UserError as exc:
        message = str(exc).removeprefix(f"{SOURCE}: ")
        assert message.startswith(f"{key} = "), message
        return "error", message.replace(key, "<key>", 1)


def _same_everywhere(value: object) -> tuple[str, object]:
    outcomes = {kind: _outcome(kind, value) for kind in KINDS}
    status = {o[0] for o in outcomes.values()}
    assert len(status) == 1, outcomes
    if status == {"ok"}:
        points = [o[1] for o in outcomes.values()]
        if isinstance(points[0], str):
            assert points == [points[0]] * 3, outcomes
        else:  # the study keeps a label of 6 significant digits
            assert all(isinstance(p, float) for p in points), outcomes
            assert points[1] == points[2], outcomes
            assert points[0] == pytest.approx(points[1], rel=1e-5, abs=1e-300), outcomes
    else:
        messages = {o[1] for o in outcomes.values()}
        assert len(messages) == 1, outcomes
    return outcomes["fit"]


@pytest.mark.parametrize("name", NAMED_POSITIONS)
def test_every_named_position_is_accepted_by_every_kind(name: str) -> None:
    assert _same_everywhere(name) == ("ok", name)


@given(
    distance=st.floats(-POSITION_LIMIT, POSITION_LIMIT),
    unit=st.sampled_from([("m", 1.0), ("mm", 1e-3), ("cm", 1e-2), ("km", 1e3), (None, 1.0)]),
)
def test_distances_in_range_are_accepted_alike(
    distance: float, unit: tuple[str | None, float]
) -> None:
    """A number is in m; a string carries its unit. Within the limit, every kind takes it."""
    name, scale = unit
    value: object = distance if name is None else f"{distance / scale!r} {name}"
    status, point = _same_everywhere(value)
    assert status == "ok"
    assert point == pytest.approx(distance, rel=1e-12, abs=1e-300)


@given(
    distance=st.one_of(
        st.floats(min_value=POSITION_LIMIT, exclude_min=True),
        st.floats(max_value=-POSITION_LIMIT, exclude_max=True),
    ),
    as_text=st.booleans(),
)
def test_distances_beyond_the_limit_are_refused_alike(distance: float, as_text: bool) -> None:
    """Beyond the engine's limit (where it would refuse the position only once computing) the
    file is refused, the same way in every kind."""
    value: object = f"{distance!r} m" if as_text else distance
    status, message = _same_everywhere(value)
    assert status == "error"
    assert isinstance(message, str)
    assert message.endswith(f"; accepted: {ACCEPTED}")


def test_the_limit_itself_is_inside() -> None:
    """The bounds are closed, as the engine's :func:`~trackdecay.response.check_distance`."""
    for bound in (POSITION_LIMIT, -POSITION_LIMIT):
        assert _same_everywhere(bound) == ("ok", bound)
        assert _same_everywhere(f"{bound / 1e3:g} km") == ("ok", bound)
        beyond = math.nextafter(bound, math.copysign(math.inf, bound))
        assert _same_everywhere(beyond)[0] == "error"
    assert f"[{-POSITION_LIMIT:g}, {POSITION_LIMIT:g}] m" in ACCEPTED


BAD = [
    "mid-span",
    "Midspan",
    "above sleeper",
    "between",
    "0.136",
    "5 kg",
    "1,5 m",
    "nan m",
    "1e999 m",
    math.nan,
    math.inf,
    True,
    {"x": 1},
    [],
    "",
]


@pytest.mark.parametrize("value", BAD, ids=repr)
def test_a_bad_value_gets_the_same_one_line_message_in_every_kind(value: object) -> None:
    """The message names the key, the value, and what is accepted (names and range)."""
    status, message = _same_everywhere(value)
    assert status == "error"
    assert isinstance(message, str)
    shown = repr(value)
    assert message.startswith(f"<key> = {shown}"), message
    assert message.endswith(f"accepted: {ACCEPTED}"), message
    assert message.count("accepted:") == 1, message
    assert "\n" not in message
    for name in NAMED_POSITIONS:
        assert repr(name) in ACCEPTED


@given(st.text(alphabet=st.characters(blacklist_categories=("Cc", "Cs")), max_size=12))
def test_any_text_gets_one_answer_in_every_kind(text: str) -> None:
    """Whatever a file holds, the three kinds agree: the same position, or the same message."""
    status, outcome = _same_everywhere(text)
    if status == "error":
        assert isinstance(outcome, str)
        assert outcome.endswith(f"accepted: {ACCEPTED}")


@pytest.mark.parametrize(
    ("near", "name"),
    [("mid-span", "midspan"), ("MIDSPAN", "midspan"), ("Above Sleeper", "above_sleeper")],
)
def test_a_near_miss_of_a_name_is_named(near: str, name: str) -> None:
    assert f"did you mean {name!r}?" in str(_same_everywhere(near)[1])


@pytest.mark.parametrize(
    ("parse", "key"),
    [
        (lambda v: config.parse({"study": {"positions": v}}, SOURCE), "study.positions"),
        (lambda v: parse_design({"force_positions": v}), "design.force_positions"),
    ],
    ids=["study", "design"],
)
def test_lists_of_positions(parse: Callable[[object], object], key: str) -> None:
    """A list names each item by its index, a single value by the key alone; a repeat (the
    same distance in other units) and an empty list are refused, naming the key."""
    with pytest.raises(UserError, match=rf"^(s\.toml: )?{key} = 'midspam' is not a named"):
        parse("midspam")
    with pytest.raises(UserError, match=rf"{key}\[1\] = 'midspam' is not a named"):
        parse(["midspan", "midspam"])
    with pytest.raises(UserError, match=rf"{key}\[2\] = 0.136 repeats {key}\[0\] = '136 mm'"):
        parse(["136 mm", "above_sleeper", 0.136])
    with pytest.raises(UserError, match=rf"{key}\[1\] = 'midspan' repeats {key}\[0\]"):
        parse(["midspan", "midspan"])
    with pytest.raises(UserError, match=rf"{key} is empty; accepted: a list of positions"):
        parse([])


def test_design_takes_at_most_ten_force_positions() -> None:
    many = [f"{k} mm" for k in range(11)]
    assert len(parse_design({"force_positions": many[:10]}).force_positions) == 10
    with pytest.raises(UserError, match=r"design\.force_positions lists 11 positions"):
        parse_design({"force_positions": many})


# --------------------------------------------------------------------------------------------
# Through the command line: exit status 2, one line, nothing written


def test_run_refuses_a_bad_position(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Review: a position beyond the engine's limit passed the file and failed the run
    (exit 1, a traceback's last line, an output folder left behind)."""
    study = tmp_path / "bad.toml"
    study.write_text('[study]\npositions = ["midspan", "2000 km"]\n', encoding="utf-8")
    message = f"study.positions[1] = '2000 km' is out of range; accepted: {ACCEPTED}"
    _user_error(["run", str(study), "-o", str(tmp_path / "out")], message, tmp_path, capsys)


def test_design_refuses_a_bad_force_position(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = DESIGN_STUDY.replace("stages = 1", 'stages = 1\nforce_positions = "mid-span"', 1)
    study = _write_study(tmp_path, text)
    message = (
        "design.force_positions = 'mid-span' is not a named position; did you mean 'midspan'? "
        f"accepted: {ACCEPTED}"
    )
    argv = ["design", str(study), "-o", str(tmp_path / "out"), "--no-progress"]
    _user_error(argv, message, tmp_path, capsys)


def test_fit_refuses_a_bad_position(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    study = tmp_path / "track.toml"
    study.write_text(START_TRACK + '[fit]\nposition = "136 kg"\n', encoding="utf-8")
    (tmp_path / "tdr.csv").write_text(GOOD_TDR, encoding="utf-8")
    message = "fit.position = '136 kg' has dimension [mass]"
    argv = ["fit", str(study), "--tdr", str(tmp_path / "tdr.csv"), "-o", str(tmp_path / "out")]
    _user_error(argv, message, tmp_path, capsys)
    _user_error(argv, f"accepted: {ACCEPTED}", tmp_path, capsys)


# --------------------------------------------------------------------------------------------
# The command line's --position: the same rule, as argparse's error (exit 2, nothing written)


def test_the_limit_has_one_home() -> None:
    """``response.POSITION_LIMIT`` (the engine's check) is the vocabulary's constant."""
    assert response.POSITION_LIMIT is POSITION_LIMIT
    with pytest.raises(ValueError, match=r"within \+-1e\+06 m"):
        response.check_distance("x", math.nextafter(POSITION_LIMIT, math.inf))


def _position_options() -> dict[str, argparse.Action]:
    """Each command's ``--position`` option, by command name."""
    options = {}
    for module in _command_modules():
        parser = argparse.ArgumentParser()
        module.register(parser)
        for action in parser._actions:
            if "--position" in action.option_strings:
                options[module.NAME] = action
    return options


#: Commands whose --position is a force or response position (``noise`` picks one of the
#: positions a decay-rate file holds, by its label: any text, checked against the file).
POSITION_COMMANDS = sorted(set(_position_options()) - {"noise"})


def test_every_position_option_takes_the_rule() -> None:
    options = _position_options()
    assert {"fit", "receptance", "tdr", "waves"} <= set(POSITION_COMMANDS)
    for name in POSITION_COMMANDS:
        assert options[name].type is position_arg, name
    assert options["noise"].type is None


def _as_in_a_file(text: str) -> object:
    """What a file writes for the command line's ``text``: a plain number is a number."""
    try:
        return float(text)
    except ValueError:
        return text


def _command_line_and_file_agree(text: str) -> None:
    """``--position text`` and the file's value give the same position, or the same message
    after the value (the command line shows it as typed, without a key)."""
    value = _as_in_a_file(text)
    try:
        expected: object = parse_position(value, "key")
    except UserError as exc:
        expected = exc
    if not isinstance(expected, UserError):
        assert position_arg(text) == expected
        assert parse_position_text(text) == expected
        return
    head = f"key = {shown(value)}"
    assert str(expected).startswith(head), expected
    with pytest.raises(argparse.ArgumentTypeError) as refused:
        position_arg(text)
    assert str(refused.value) == repr(text) + str(expected).removeprefix(head)
    assert str(refused.value).endswith(f"accepted: {ACCEPTED}")


CLI_TEXTS = [
    *NAMED_POSITIONS,
    "0.136",
    " 0.136 ",
    "-0.272",
    "136 mm",
    "136mm",
    "13.6 cm",
    "1000 km",
    "1e6",
    "-1e6",
    "1000.001 km",
    "1e17",
    "-2e6",
    "1e999",
    "nan",
    "inf",
    "-infinity",
    "mid-span",
    "Midspan",
    "above sleeper",
    "between",
    "5 kg",
    "1,5 m",
    "nan m",
    "",
    " ",
]


@pytest.mark.parametrize("text", CLI_TEXTS, ids=repr)
def test_the_command_line_takes_what_a_file_takes(text: str) -> None:
    _command_line_and_file_agree(text)


@given(st.text(alphabet=st.characters(blacklist_categories=("Cc", "Cs")), max_size=12))
def test_any_text_gets_the_files_answer_on_the_command_line(text: str) -> None:
    _command_line_and_file_agree(text)


@given(st.floats(allow_nan=False), st.sampled_from(["", " m", " mm", " km"]))
def test_any_distance_gets_the_files_answer_on_the_command_line(distance: float, unit: str) -> None:
    _command_line_and_file_agree(f"{distance!r}{unit}")


@pytest.mark.parametrize("command", POSITION_COMMANDS)
@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("mid-span", "is not a named position; did you mean 'midspan'? "),
        ("Above_Sleeper", "is not a named position; did you mean 'above_sleeper'? "),
        ("2000 km", "is out of range; "),
        ("-1e17", "is out of range; "),
        ("nan", "is not finite; "),
        ("136 kg", "has dimension [mass], but a distance from a support in m is needed; "),
    ],
)
def test_each_command_refuses_a_bad_position(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    command: str,
    text: str,
    problem: str,
) -> None:
    """Exit status 2, one line naming the option, the value, the problem and what is
    accepted; nothing written (the value is refused while the command line is read)."""
    monkeypatch.chdir(tmp_path)
    message = (
        f"error: trackdecay {command}: argument --position: {text!r} {problem}accepted: {ACCEPTED}"
    )
    argv = [command, f"--position={text}", "-o", str(tmp_path / "out")]
    _user_error(argv, message, tmp_path, capsys)


def test_receptance_takes_a_position_with_its_unit(tmp_path: Path) -> None:
    """``--position "136 mm"`` computes what ``--position 0.136`` does."""
    tables = []
    for text in ("136 mm", "0.136"):
        out = tmp_path / f"{text}.csv"
        argv = ["receptance", "--position", text, "--fmin", "100", "--fmax", "300"]
        assert main([*argv, "--df", "100", "-o", str(out)]) == 0
        with out.open(newline="") as handle:
            tables.append(list(csv.reader(handle)))
    assert tables[0] == tables[1]
    assert len(tables[0]) == 4
