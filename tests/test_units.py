"""Unit-safe constructors and unit-slip warnings (units.py, model.py)."""

from __future__ import annotations

import re
import warnings

import pint
import pytest

import trackdecay as td
from trackdecay import units
from trackdecay.presets import HALF_SLEEPER, RAIL_49, SOFT_PAD, TAMPED_BALLAST

SUPPORT = td.Support(SOFT_PAD, HALF_SLEEPER, TAMPED_BALLAST)


def test_strings_and_quantities_convert_to_si() -> None:
    """A unit string or a pint quantity (of any registry) gives the SI value; plain numbers
    stay SI."""
    assert td.RailPad("150 MN/m", 0.25).stiffness == pytest.approx(150e6, rel=1e-15)
    assert td.RailPad(pint.UnitRegistry().Quantity(150, "kN/mm")).stiffness == pytest.approx(
        150e6, rel=1e-15
    )
    assert td.RailPad(150e6, "25 %").loss_factor == pytest.approx(0.25)
    assert td.Sleeper("0.131 t").mass == pytest.approx(131.0)
    assert td.Track(RAIL_49, SUPPORT, "600 mm").sleeper_bay == pytest.approx(0.6)
    rail = td.Rail("210 GPa", "81 GPa", "7.85 g/cm^3", "76.70 cm^2", "3038.3 cm^4", 0.4)
    assert rail.second_moment == pytest.approx(3038.3e-8, rel=1e-14)
    assert rail.density == pytest.approx(7850.0, rel=1e-14)
    assert td.RailPad(60e6, 0.35) == SOFT_PAD  # plain SI numbers as before


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: td.RailPad("150", 0.25), r"RailPad.stiffness = '150' has no unit"),
        (lambda: td.RailPad("150 kg", 0.25), r"RailPad.stiffness = '150 kg' has dimension"),
        (lambda: td.RailPad("150 MN", 0.25), r"but a stiffness in N/m is needed"),
        (lambda: td.RailPad("1,5 MN/m", 0.25), r"use a decimal point, not a comma"),
        (lambda: td.RailPad("150 blorps/m", 0.25), r"is not a quantity with known units"),
        (lambda: td.Track(RAIL_49, SUPPORT, "0.6 rad"), r"has an angle unit"),
        (lambda: td.Sleeper(True), r"Sleeper.mass must be a number, got True"),
    ],
)
def test_unit_errors(make: object, message: str) -> None:
    """Bad quantities raise ValueError naming the field, the value and what is accepted."""
    with pytest.raises(ValueError, match=message):
        make()  # type: ignore[operator]


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: td.RailPad(150, 0.25), "RailPad.stiffness = 150 N/m"),
        (lambda: td.Ballast(40, 0.6), "Ballast.stiffness = 40 N/m"),
        (lambda: td.Track(RAIL_49, SUPPORT, 6), "Track.sleeper_bay = 6 m"),
        (lambda: td.Sleeper(131_000), "Sleeper.mass = 131000 kg"),
        (
            lambda: td.Rail(210e9, 81e9, 7850, 76.7e-4, 3038.3e-6, 0.4),
            "Rail.second_moment = 0.0030383 m^4",
        ),
        (lambda: td.Rail(5e9, 81e9, 7850, 76.7e-4, 3038.3e-8, 0.4), "Rail.youngs_modulus"),
        (lambda: td.DamperStage(2.0, 50.0), "DamperStage.stiffness = 50 N/m"),
        (lambda: td.Viscous(150.0, 1e3), "Viscous.stiffness = 150 N/m"),
    ],
)
def test_unit_slips_warn_at_the_callers_line(make: object, field: str) -> None:
    """A value outside PLAUSIBLE gives one PlausibilityWarning naming the field and value,
    attributed to the line that built the object (this file)."""
    with pytest.warns(units.PlausibilityWarning, match=re.escape(field)) as record:
        make()  # type: ignore[operator]
    assert all(w.filename == __file__ for w in record)


def test_reference_and_library_components_are_plausible() -> None:
    """No warning for the reference study's tracks and the library's rails and sleepers."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for pad in ("soft", "stiff"):
            for ballast in ("tamped", "settled"):
                td.reference_track(pad=pad, ballast=ballast, bay="long", dampers=True)
        for name in td.RAILS:
            td.Track(td.rail(name), SUPPORT, 0.6)
        for sleeper in td.SLEEPERS.values():
            td.Support(SOFT_PAD, sleeper, TAMPED_BALLAST)


def test_plausibility_table_is_consistent() -> None:
    """Every rule has low < high, an SI unit pint knows and a reason; the field exists."""
    owners = {
        "Rail": td.Rail,
        "RailPad": td.RailPad,
        "Ballast": td.Ballast,
        "Sleeper": td.Sleeper,
        "Track": td.Track,
        "DamperStage": td.DamperStage,
        "Viscous": td.Viscous,
        "FractionalZener": td.FractionalZener,
        "StiffnessTable": td.StiffnessTable,
        "SleeperSegment": td.SleeperSegment,
        "BeamSleeper": td.BeamSleeper,
    }
    for key, rule in units.PLAUSIBLE.items():
        owner, field = key.split(".")
        assert field in owners[owner].__dataclass_fields__, key
        assert 0 < rule.valid_low <= rule.low < rule.high <= rule.valid_high, key
        assert rule.reason
        assert rule.valid_reason
        units.registry().Quantity(1.0, rule.unit)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: td.Track(RAIL_49, SUPPORT, 600), r"Track.sleeper_bay = 600 m is out of range"),
        (
            lambda: td.Rail(210, 81e9, 7850, 76.7e-4, 3038.3e-8, 0.4),
            r"Rail.youngs_modulus = 210 Pa is out of range; accepted: \[1e\+08, 1e\+13\] Pa",
        ),
        (lambda: td.RailPad(1e308, 0.25), r"RailPad.stiffness = 1e\+308 N/m is out of range"),
        (lambda: td.Sleeper(1e308), r"Sleeper.mass = 1e\+308 kg is out of range"),
    ],
)
def test_values_beyond_the_valid_range_are_refused(make: object, message: str) -> None:
    """Beyond the valid range of PLAUSIBLE a value is refused (ValueError), not warned about."""
    with pytest.raises(ValueError, match=message):
        make()  # type: ignore[operator]


def test_decimal_units_convert_as_pint_does() -> None:
    """The units converted without pint (DECIMAL_UNITS) give pint's value bit for bit, also
    written with spaces or ``**``; pint's registry is what a value of any other unit meets."""
    magnitudes = ("60", "0.544", "1816", "7.85", "1e-3", "123.456", "-5", "3.3e2", ".5")
    for (unit, written), _ in units.DECIMAL_UNITS.items():
        for magnitude in magnitudes:
            text = f"{magnitude} {written}"
            fast = units.parse_text(text, unit, "x")
            quantity = units.registry().Quantity(float(magnitude), written)
            by_pint = units._convert(quantity, unit, "x", repr(text), "quantity", "")
            assert fast == by_pint, (text, unit, fast, by_pint)
    assert units.parse_text("150 kN / mm", "N/m", "x") == units.parse_text("150 MN/m", "N/m", "x")
    assert units.parse_text("1816 cm ** 4", "m^4", "x") == units.parse_text("1816 cm^4", "m^4", "x")
    with pytest.raises(ValueError, match="is not finite"):
        units.parse_text("1e999 MN/m", "N/m", "x")
    with pytest.raises(ValueError, match="has dimension"):  # a known unit for another quantity
        units.parse_text("150 mm", "N/m", "x")
