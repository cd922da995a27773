"""A deck's CAERO1 boxes against aeroflex's own lattice of the same planform, their numbering and
divisions, and bad lifting surfaces (docs/nastran.md, "Lifting surfaces")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroflex import ParameterError
from aeroflex.aero.dlm import Planform, panel_grid
from aeroflex.nastran.aerodynamics import boxes_of
from aeroflex.nastran.bulk import read_deck
from aeroflex.nastran.geometry import geometry_of

KEYS = ("offset_P1", "offset_P3", "offset_l", "offset_j", "offset_k", "N", "A", "l")


def _boxes(tmp_path, text):
    path = tmp_path / "aero.bdf"
    path.write_text(text)
    deck = read_deck(path)
    return boxes_of(deck, geometry_of(deck))


def caero1(span, root, tip, sweep, nspan="16", nchord="8", lspan="", lchord="", symxz=1) -> str:
    tip_x = span * math.tan(sweep)
    return (
        f"AERO,,,{root!r},1.225,{symxz}\nPAERO1,1\n"
        f"CAERO1,1001,1,,{nspan},{nchord},{lspan},{lchord},1\n,0.,0.,0.,{root!r},{tip_x!r},{span!r},0.,{tip!r}\n"
    )


def _sorted(grid: dict) -> dict:
    order = np.lexsort((grid["offset_k"][:, 0], grid["offset_k"][:, 1]))
    return {key: np.asarray(grid[key])[order] for key in KEYS}


@pytest.mark.parametrize(
    "span, root, tip, sweep", [(6.096, 1.8288, 1.8288, 0.0), (10.0, 3.0, 1.2, math.radians(30.0))]
)
def test_the_boxes_of_a_caero1_are_aeroflexs_lattice_of_its_planform(tmp_path, span, root, tip, sweep):
    """The Goland planform and a swept, tapered one, as a half-model CAERO1 with SYMXZ = 1: every box's
    points, normal, area and chord are those `aeroflex.aero.dlm.panel_grid` makes of both halves."""
    boxes = _boxes(tmp_path, caero1(span, root, tip, sweep))
    own = panel_grid(Planform.trapezoid(span, root, tip, sweep), 8, 16, full_span=True).aerogrid
    assert boxes.aerogrid["n"] == own["n"] == 256 and boxes.mirrored and boxes.reference_chord == root
    found, expected = _sorted(boxes.aerogrid), _sorted(own)
    for key in KEYS:
        np.testing.assert_allclose(found[key], expected[key], atol=1e-12, err_msg=key)
    np.testing.assert_array_equal(boxes.ids, 1001 + np.arange(128))


def test_aefact_divisions_number_the_boxes_chordwise_first(tmp_path):
    text = caero1(4.0, 1.0, 1.0, 0.0, nspan="", nchord="", lspan="10", lchord="20", symxz=0)
    text += "AEFACT,10,0.,0.1,0.5,1.\nAEFACT,20,0.,.25,1.\n"
    boxes = _boxes(tmp_path, text)
    assert boxes.size == 6 and not boxes.mirrored
    assert boxes.aerogrid["A"].sum() == pytest.approx(4.0, rel=1e-14)
    np.testing.assert_allclose(boxes.corners[1, 0], [0.25, 0.0, 0.0])  # box 1002: the root's second box
    np.testing.assert_allclose(boxes.corners[2, 0], [0.0, 0.4, 0.0])  # box 1003: the next strip's first
    np.testing.assert_allclose(boxes.aerogrid["A"][:2], [0.1, 0.3])


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda t: t.replace("PAERO1,1\n", ""),
            r"^CAERO1 1001 field 3 \(aero.bdf line 2\): PAERO1 1 is not in",
        ),
        (lambda t: t.replace(",16,8,,,1", ",,8,77,,1"), r"AEFACT 77 is not in the deck"),
        (lambda t: t.replace("1.225,1", "1.225,-1"), r"= -1: only symmetric \(1\) or no \(0\) xz symmetry"),
        (lambda t: t.replace("AERO,", "AEROX,"), r"^the deck has 0 AERO and AEROS cards"),
        (lambda t: t.replace("PAERO1,1", "PAERO1,1,5"), r"bodies on a PAERO1 are not read yet"),
        (lambda t: t.replace(",16,8,", ",0,8,"), r"= 0: must be at least 1 box"),
    ],
)
def test_a_bad_lifting_surface_is_one_line_naming_the_card(tmp_path, change, message):
    with pytest.raises(ParameterError, match=message):
        _boxes(tmp_path, change(caero1(6.096, 1.8288, 1.8288, 0.0)))


def _plate_deck(grid_rows: int = 3) -> str:
    """A 2 x 1 panel of 4 x 4 boxes over a 4 x `grid_rows` array of grids (off the panel's corners too),
    tied by a SPLINE1."""
    grids = [
        f"GRID,{10 * i + j + 1},,{-0.2 + 0.8 * i!r},{-0.1 + 0.55 * j!r},0."
        for i in range(4)
        for j in range(grid_rows)
    ]
    return (
        "AERO,,,1.,1.225,0\nPAERO1,1\nCAERO1,1001,1,,4,4,,,1\n,0.,0.,0.,2.,0.,1.,0.,2.\n"
        + "\n".join(grids)
        + "\nSET1,5,1,THRU,40\nSPLINE1,2001,1001,1001,1016,5\n"
    )


def test_the_plate_spline_reproduces_a_plane_exactly(tmp_path):
    """Grid displacements w = c0 + c1 x + c2 y (normal to the panel) move every box's points on that
    plane, with slope c1, to round-off: the infinite plate spline holds the linear functions exactly."""
    from aeroflex.nastran.splines import splines_of

    path = tmp_path / "plate.bdf"
    path.write_text(_plate_deck())
    deck = read_deck(path)
    geometry = geometry_of(deck)
    boxes = boxes_of(deck, geometry)
    splined = splines_of(deck, geometry, boxes)
    c0, c1, c2 = 0.3, -0.7, 0.45
    u = np.zeros(6 * geometry.ids.size)
    u[2::6] = c0 + c1 * geometry.positions[:, 0] + c2 * geometry.positions[:, 1]
    for points, z in (
        (boxes.aerogrid["offset_j"], splined.downwash_z @ u),
        (boxes.aerogrid["offset_l"], splined.doublet_z @ u),
    ):
        np.testing.assert_allclose(z, c0 + c1 * points[:, 0] + c2 * points[:, 1], atol=1e-12)
    np.testing.assert_allclose(splined.downwash_slope @ u, c1, atol=1e-12)


def test_a_plate_spline_on_a_line_of_grids_is_refused(tmp_path):
    from aeroflex.nastran.splines import splines_of

    path = tmp_path / "plate.bdf"
    path.write_text(_plate_deck(grid_rows=1))
    deck = read_deck(path)
    geometry = geometry_of(deck)
    with pytest.raises(ParameterError, match="the plate spline's grids lie on one line"):
        splines_of(deck, geometry, boxes_of(deck, geometry))


@pytest.mark.parametrize(
    "aelist",
    [
        "AELIST,7,1001,THRU,1016",
        "AELIST,7,1001,1002,1003,1004,1005,1006,1007,+\n+,1008,1009,1010,1011,1012,1013,1014,1015,+\n+,1016",
    ],
)
def test_a_spline4_on_an_aelist_is_the_plate_spline_of_its_boxes(tmp_path, aelist):
    """SPLINE4 (IPS) over an AELIST of the panel's boxes moves them as the SPLINE1 over the same boxes."""
    from aeroflex.nastran.splines import splines_of

    matrices = []
    for text in (
        _plate_deck(),
        _plate_deck().replace("SPLINE1,2001,1001,1001,1016,5", f"{aelist}\nSPLINE4,2001,1001,7,,5"),
    ):
        path = tmp_path / "plate.bdf"
        path.write_text(text)
        deck = read_deck(path)
        geometry = geometry_of(deck)
        splined = splines_of(deck, geometry, boxes_of(deck, geometry))
        matrices.append([splined.downwash_z, splined.downwash_slope, splined.doublet_z])
    for four, one in zip(*matrices):
        np.testing.assert_array_equal(four, one)
    assert np.abs(matrices[0][0]).max() > 0


@pytest.mark.parametrize(
    "spline, message",
    [
        ("SPLINE4,2001,1001,8,,5", r"^SPLINE4 2001 field 4 .*: AELIST 8 is not in the deck"),
        (
            "AELIST,7,1001,1017\nSPLINE4,2001,1001,7,,5",
            r"^AELIST 7 field 3 .*: box 1017 is not a box of CAERO1 1001",
        ),
        ("AELIST,7,1001,1016\nSPLINE4,2001,1001,7,,5,,TPS", r"METH = TPS: only DZ = 0 and IPS are read yet"),
        (
            "AELIST,7,1001,1016\nSPLINE4,2001,1001,7,,5,,,FORCE",
            r"USAGE = FORCE: only BOTH \(the default\) is read",
        ),
        ("SPLINE1,2001,1001,1001,1016,5,,,DISP", r"USAGE = DISP: only BOTH"),
    ],
)
def test_a_bad_spline4_is_one_line(tmp_path, spline, message):
    from aeroflex.nastran.splines import splines_of

    path = tmp_path / "plate.bdf"
    path.write_text(_plate_deck().replace("SPLINE1,2001,1001,1001,1016,5", spline))
    deck = read_deck(path)
    geometry = geometry_of(deck)
    with pytest.raises(ParameterError, match=message):
        splines_of(deck, geometry, boxes_of(deck, geometry))
