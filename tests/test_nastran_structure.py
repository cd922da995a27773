"""A deck's bar structure against the exact cantilever (Euler–Bernoulli bending, uniform torsion), its
convergence in the element count, its independence of the coordinate system, and bad structures
(docs/nastran.md, "The structure")."""

from __future__ import annotations

import numpy as np
import pytest

from aeroflex import NumericalError, ParameterError
from aeroflex.nastran.bulk import read_deck
from aeroflex.nastran.geometry import geometry_of
from aeroflex.nastran.structure import normal_modes, structure_of

SPAN, EI, GJ, MASS, INERTIA = 6.096, 9.77e6, 0.987e6, 35.71, 8.64  # the Goland wing's, per unit span
E, J = 1e9, 1e-3  # the section: I2 = EI / E (vertical bending), I1 = 1e4 I2 (chordwise), G = GJ / J

BENDING = np.array([1.8751040687119611, 4.6940911329741745, 7.8547574382376126]) ** 2 * np.sqrt(
    EI / (MASS * SPAN**4)
)
TORSION = (np.arange(1, 5) - 0.5) * np.pi / SPAN * np.sqrt(GJ / INERTIA)
EXACT = np.sort(np.concatenate([BENDING, TORSION]))[:6]  # bending 1, torsion 1, 2, bending 2, torsion 3, 4


def stick_deck(elements: int, coupled: bool = True, system: str | None = None) -> str:
    """The uniform cantilever along y as CBARs with the orientation vector along the chord (x), its
    torsional inertia as CONM2 I22 at the grids, clamped at the root; `system` (a CORD2R card of id 9)
    to give its grids and orientation in that system instead of the basic one."""
    cp = "9" if system else ""
    lines = [system] if system else []
    lines += [f"PARAM,COUPMASS,{1 if coupled else -1}", f"MAT1,1,{E!r},{GJ / J!r},,{MASS!r}"]
    lines.append(f"PBAR,1,1,1.,{1e4 * EI / E!r},{EI / E!r},{J!r}")
    y = np.linspace(0.0, SPAN, elements + 1)
    for i, yi in enumerate(y.tolist(), start=1):
        lines.append(f"GRID,{i},{cp},0.,{yi!r},0.,{cp}")
        share = float(y[1] - y[0]) * (0.5 if i in (1, elements + 1) else 1.0)
        lines.append(f"CONM2,{100 + i},{i},{cp},0.,,,,,+\n+,0.,,{INERTIA * share!r}")
    lines += [f"CBAR,{1000 + i},1,{i},{i + 1},1.,0.,0." for i in range(1, elements + 1)]
    lines.append("SPC1,1,123456,1")
    return "\n".join(lines) + "\n"


def _modes(tmp_path, text, count=6):
    path = tmp_path / "stick.bdf"
    path.write_text(text)
    deck = read_deck(path)
    return normal_modes(structure_of(deck, geometry_of(deck)), count)


def test_the_stick_model_meets_the_exact_cantilever(tmp_path):
    frequencies, shapes = _modes(tmp_path, stick_deck(40))
    np.testing.assert_allclose(frequencies[[0, 3]], BENDING[:2], rtol=1e-6)  # bending, coupled mass: O(h⁴)
    np.testing.assert_allclose(frequencies[[1, 2, 4, 5]], TORSION, rtol=4e-3)  # lumped inertia: O(h²)
    assert np.all(shapes[:6] == 0.0)  # the clamped root


def test_it_converges_at_the_elements_order(tmp_path):
    """Bending with the coupled mass at h⁴, torsion with inertia lumped at the grids at h²; lumped bar
    mass makes bending h² too."""
    errors = {}
    for coupled in (True, False):
        for n in (8, 16, 32):
            f = _modes(tmp_path, stick_deck(n, coupled))[0]
            errors[coupled, n] = np.abs(f[[0, 1]] - EXACT[[0, 1]]) / EXACT[[0, 1]]
    rate = {key: np.log2(errors[key[0], key[1] // 2] / errors[key]) for key in errors if key[1] > 8}
    assert np.all(rate[True, 32][0] > 3.8) and np.all(abs(rate[True, 32][1] - 2) < 0.1)
    assert abs(rate[False, 32][0] - 2) < 0.1


def test_the_modes_do_not_depend_on_the_coordinate_system(tmp_path):
    """The same wing with its grids, displacements and orientation given in a rotated, shifted system."""
    rotated = "CORD2R,9,,1.,-2.,3.,1.6,-1.2,3.5\n,0.2,-1.7,2.1"
    plain = _modes(tmp_path, stick_deck(10))[0]
    np.testing.assert_allclose(_modes(tmp_path, stick_deck(10, system=rotated))[0], plain, rtol=1e-9)


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda t: t.replace("PBAR,1,1", "PBAR,1,2"),
            r"^PBAR 1 field 3 \(stick.bdf line \d+\): MAT1 2 is not in",
        ),
        (
            lambda t: t.replace("CBAR,1001,1,1,2", "CBAR,1001,1,1,1"),
            r"^CBAR 1001 \(.*\): its grids GA = 1 and GB = 1",
        ),
        (
            lambda t: t.replace("CBAR,1001,1,1,2,1.,0.,0.", "CBAR,1001,1,1,2,0.,1.,0."),
            r"orientation vector lies along",
        ),
        (
            lambda t: t.replace("CBAR,1001,1,1,2", "CBAR,1001,1,1,99"),
            r"^CBAR 1001 field 5 .*: GRID 99 is not in the deck",
        ),
        (lambda t: t.replace("SPC1,1,123456,1", "SPC1,1,1237,1"), r"= '1237': components are digits 1 to 6"),
        (lambda t: t + "SPC1,2,3,2\n", r"^SPC sets 1, 2: the case control selects none"),
    ],
)
def test_a_bad_structure_is_one_line_naming_the_card(tmp_path, change, message):
    path = tmp_path / "stick.bdf"
    path.write_text(change(stick_deck(4)))
    deck = read_deck(path)
    with pytest.raises(ParameterError, match=message):
        structure_of(deck, geometry_of(deck))


def test_an_unconstrained_structure_is_refused(tmp_path):
    with pytest.raises(NumericalError, match="unconstrained or has a mechanism"):
        _modes(tmp_path, stick_deck(4).replace("SPC1,1,123456,1\n", ""))
