"""An aeroflex wing written as a NASTRAN stick and read back: its frequencies against the Galerkin
beam's, converging as the elements are refined (docs/nastran.md, "Writing a wing as a deck")."""

from __future__ import annotations

import numpy as np
import pytest

from aeroflex import Model, ParameterError, preset
from aeroflex.nastran.bulk import read_deck
from aeroflex.nastran.geometry import geometry_of
from aeroflex.nastran.structure import normal_modes, structure_of
from aeroflex.nastran.write import stick_deck
from aeroflex.spanwise import PointMass


def deck_frequencies(tmp_path, parameters, elements: int, count: int = 4) -> np.ndarray:
    path = tmp_path / "wing.bdf"
    path.write_text(stick_deck(parameters, elements))
    deck = read_deck(path)
    return normal_modes(structure_of(deck, geometry_of(deck)), count)[0]


def native(parameters, count: int = 4) -> np.ndarray:
    return Model.build(parameters.replace(basis="elements"), 16).frequencies[:count]


@pytest.mark.parametrize("name", ["goland", "paper", "tapered"])
def test_a_written_wing_read_back_converges_to_the_galerkin_beams_frequencies(tmp_path, name):
    """The lumped masses and element-midpoint tables of the stick converge at h² to the beam the
    Galerkin basis resolves (bending-torsion coupled by x_c, the tip store, the tapered wing's engine)."""
    p = preset(name)
    exact = native(p)
    errors = [np.abs(deck_frequencies(tmp_path, p, n) / exact - 1).max() for n in (20, 40, 80)]
    assert errors[2] < 2e-3
    rates = np.log2(np.array(errors[:2]) / np.array(errors[1:]))
    assert np.all(rates > 1.8), (errors, rates)


def test_a_rigid_body_off_its_station_is_written_with_nastrans_signs(tmp_path):
    """A mass ahead, outboard and below its station with roll and pitch inertia and a product: the
    CONM2's offsets and inertia (I21 = -P, x aft) give the beam's frequencies."""
    body = PointMass(
        3.0,
        60.0,
        inertia=4.0,
        offset=0.3,
        span_offset=0.4,
        height=-0.5,
        roll_inertia=3.0,
        inertia_product=2.0,
    )
    p = preset("goland").replace(masses=[body])
    flipped = p.replace(masses=[PointMass(**{**body.__dict__, "inertia_product": -2.0})])
    found = deck_frequencies(tmp_path, p, 160)
    np.testing.assert_allclose(found, native(p), rtol=5e-4)
    assert np.abs(native(flipped) / found - 1).max() > 10 * np.abs(native(p) / found - 1).max()


def test_a_bad_stick_is_one_line():
    with pytest.raises(ParameterError, match=r"^elements = 0: must be"):
        stick_deck(preset("goland"), 0)
    with pytest.raises(ParameterError, match=r"^parameters = 'goland': must be a Parameters"):
        stick_deck("goland")
