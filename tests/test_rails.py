"""Rail library and the translational mass per length (rails.py, timoshenko.py, library.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import trackdecay as td
from trackdecay import features, timoshenko
from trackdecay.components import library
from trackdecay.presets import RAIL_49

#: EN 13674-1:2011 Annex A, as cited in rails.py: area [m^2], I [m^4], I_z [m^4], kg/m.
EN_13674_1 = {
    "49E1": (62.92e-4, 1816e-8, 319.0e-8, 49.39),
    "54E1": (69.77e-4, 2338e-8, 419.2e-8, 54.77),
    "60E1": (76.70e-4, 3038.3e-8, 512.3e-8, 60.21),
    "60E2": (76.48e-4, 3022e-8, 510.5e-8, 60.03),
}

#: Rolland (TU Berlin) test fixture: the UIC60 rail and the discretely supported ballasted
#: track of tests/test_analytical_methods.py, method TSBDiscr2L, 241 supports 0.6 m apart,
#: force and response above the central support; |mobility| [m/(N s)] from
#: tests/data/data_analytical_methods.csv (column TSDiscr2LSupp), github.com/mantelmax/rolland.
ROLLAND_FREQUENCY = np.array(
    [99.51967978652435, 499.10607071380923, 1000.0800533689127, 2000.0400266844565]
)
ROLLAND_MOBILITY = np.array(
    [4.973058124362972e-06, 1.339287236609339e-05, 3.2282725452964466e-06, 3.91157520190703e-06]
)


def _rolland_track(mass_per_length: float | None) -> td.Track:
    """E 210 GPa, G 81 GPa, kappa 0.4, rho 7850 kg/m^3, I 3038.30 cm^4, A 76.70 cm^2,
    m 60.2 kg/m, eta 0.02; pad 300 MN/m eta 0.25, sleeper 162 kg, ballast 50 MN/m eta 1."""
    rail = td.Rail(210e9, 81e9, 7850.0, 76.70e-4, 3038.30e-8, 0.4, 0.02, "UIC60", mass_per_length)
    support = td.Support(td.RailPad(300e6, 0.25), td.Sleeper(162.0), td.Ballast(50e6, 1.0))
    return td.Track(rail, support, 0.6)


def _mobility(track: td.Track) -> np.ndarray:
    r = td.receptance(
        track,
        ROLLAND_FREQUENCY,
        "above_sleeper",
        method="truncated",
        n_supports=241,
        tolerance=0.5,
    )
    return 2 * np.pi * ROLLAND_FREQUENCY * np.abs(r.values)


def test_mass_per_length_reproduces_rolland_uic60() -> None:
    """With m = 60.2 kg/m apart from rho S = 60.21 kg/m the truncated solver at N = 241
    reproduces Rolland's published mobilities within 1e-6; with rho S it misses them."""
    np.testing.assert_allclose(_mobility(_rolland_track(60.2)), ROLLAND_MOBILITY, rtol=1e-6)
    assert np.max(np.abs(_mobility(_rolland_track(None)) / ROLLAND_MOBILITY - 1)) > 1e-4


def test_default_mass_is_rho_s_bit_for_bit() -> None:
    """A rail given mass_per_length = rho S computes exactly what the default (None) does."""
    explicit = dataclasses.replace(RAIL_49, mass_per_length=RAIL_49.density * RAIL_49.area)
    f = np.array([50.0, 700.0, 2400.0])
    for position in ("midspan", "above_sleeper"):
        a = td.receptance(td.reference_track(), f, position).values
        b = td.receptance(
            dataclasses.replace(td.reference_track(), rail=explicit), f, position
        ).values
        assert np.array_equal(a, b)
    assert RAIL_49.translational_mass == RAIL_49.density * RAIL_49.area
    assert RAIL_49.rotary_inertia == RAIL_49.density * RAIL_49.second_moment


def test_mass_enters_translation_and_not_rotation() -> None:
    """m scales the Euler-Bernoulli wavenumber (m w^2 / EI)^(1/4) at low frequency; the
    Timoshenko cut-off sqrt(kGS / (rho I)) stays; the simply supported span frequency solves
    the free-wave dispersion with beta2 = pi / L (two independent formulas)."""
    plain = dataclasses.replace(RAIL_49, loss_factor=0.0)
    heavy = dataclasses.replace(plain, mass_per_length=1.3 * plain.translational_mass).properties
    w = 2 * np.pi * np.array([0.01])  # shear and rotary corrections below 1e-6 here
    _, beta2 = timoshenko.wavenumbers(heavy, w)
    eb = (heavy.translational_mass * w**2 / (heavy.youngs_modulus * heavy.second_moment)) ** 0.25
    np.testing.assert_allclose(beta2.real, eb, rtol=1e-5)
    _, light = timoshenko.wavenumbers(plain.properties, w)
    np.testing.assert_allclose(beta2.real / light.real, 1.3**0.25, rtol=1e-5)
    assert heavy.cutoff_frequency == RAIL_49.properties.cutoff_frequency
    span = 0.6
    f_ss = features.simply_supported_frequency(heavy, span)
    _, b2 = timoshenko.wavenumbers(
        dataclasses.replace(heavy, loss_factor=0.0), 2 * np.pi * np.array([f_ss])
    )
    assert b2[0].real == pytest.approx(np.pi / span, rel=1e-10)


def test_library_matches_en_13674_1() -> None:
    """Every profile carries the cited table's values, the common steel constants, and a
    nominal mass equal to S x 7850 kg/m^3 within 0.02 % (how EN 13674-1 states it)."""
    assert set(td.RAILS) == set(EN_13674_1)
    for name, (area, second, lateral, mass) in EN_13674_1.items():
        rail = td.rail(name)
        assert rail.name == name
        assert (rail.area, rail.second_moment) == (area, second)
        assert rail.lateral_second_moment == lateral
        assert rail.mass_per_length == mass
        assert rail.area * 7850 == pytest.approx(mass, rel=2e-4)
        assert (rail.youngs_modulus, rail.shear_modulus, rail.density) == (210e9, 81e9, 7850.0)
        assert (rail.shear_coefficient, rail.loss_factor) == (0.4, 0.02)
        assert td.Rail(**rail.as_dict()) == rail
    assert td.rail("UIC60") is td.RAILS["60E1"]
    assert td.rail("S49") is td.RAILS["49E1"]
    # the reference study's 49 kg/m rail has the 49E1 section
    assert (RAIL_49.area, RAIL_49.second_moment) == (
        td.rail("49E1").area,
        td.rail("49E1").second_moment,
    )
    with pytest.raises(ValueError, match=r"rail must be one of '49E1', '54E1'.*got '60E3'"):
        td.rail("60E3")


def test_pad_classes_match_cnossos() -> None:
    """CNOSSOS-EU Table [2.3.b]: soft 150-250, medium 250-800, hard 800-1000 MN/m (pad codes
    S/M/H); classify_pad puts the
    reference study's pads (60 and 300 MN/m) in soft and medium."""
    assert dict(library.PAD_CLASS_RANGES) == {
        "soft": (150e6, 250e6),
        "medium": (250e6, 800e6),
        "hard": (800e6, 1000e6),
    }
    for name, (low, high) in library.PAD_CLASS_RANGES.items():
        c = td.pad_class(name)
        assert td.classify_pad(math.sqrt(low * high)) == name
        assert c.low <= low
        assert high <= c.high
    assert td.classify_pad(60e6) == "soft"
    assert td.classify_pad(300e6) == "medium"
    assert td.classify_pad(1200e6) == "hard"
    assert td.pad_class("medium").typical(0.2) == td.RailPad(math.sqrt(250e6 * 800e6), 0.2)
    with pytest.raises(ValueError, match="pad class must be one of"):
        td.pad_class("stiff")


def test_sleeper_presets_match_their_sources() -> None:
    """Masses from the cited figures: reference 131 kg, B70 280 kg / 2, timber
    2.6 x 0.26 x 0.15 m at 750 kg/m^3 / 2; each beam model has its rigid twin's mass."""
    assert td.sleeper("reference").mass == 131.0
    assert td.sleeper("B70").mass == 140.0
    assert td.sleeper("timber").mass == pytest.approx(2.6 * 0.26 * 0.15 * 750 / 2, rel=1e-14)
    assert td.sleeper("B70-beam").mass == pytest.approx(140.0, rel=1e-14)
    assert td.sleeper("timber-beam").mass == pytest.approx(td.sleeper("timber").mass, rel=1e-14)
    assert set(library.SLEEPER_SOURCES) == set(td.SLEEPERS)
    with pytest.raises(ValueError, match="sleeper must be one of"):
        td.sleeper("B91")
