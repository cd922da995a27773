"""A deck's grids in the basic system through its coordinate systems, against positions and axes worked
out by hand (docs/nastran.md, "Grids and coordinate systems")."""

from __future__ import annotations

import numpy as np
import pytest

from aeroflex import ParameterError
from aeroflex.nastran.bulk import read_deck
from aeroflex.nastran.geometry import geometry_of


def _geometry(tmp_path, text):
    path = tmp_path / "deck.bdf"
    path.write_text(text)
    return geometry_of(read_deck(path))


# System 1: origin (1, 2, 3), z along basic x, C along basic y, so x = basic y and y = z × x = basic z.
# System 2 is the same system given in system 1. System 3 is cylindrical about basic z, 4 spherical.
SYSTEMS = """\
CORD2R,1,0,1.,2.,3.,2.,2.,3.
,1.,3.,3.
CORD2R,2,1,0.,0.,0.,0.,0.,1.
,1.,0.,0.
CORD2C,3,,0.,0.,0.,0.,0.,1.
,1.,0.,0.
CORD2S,4,,0.,0.,0.,0.,0.,1.
,1.,0.,0.
"""


def test_rectangular_systems_and_a_system_given_in_another(tmp_path):
    g = _geometry(
        tmp_path,
        SYSTEMS
        + "GRID,1,1,1.,0.,0.\nGRID,2,1,0.,1.,0.\nGRID,3,1,0.,0.,1.\nGRID,4,2,1.,0.,0.,2\nGRID,5,,4.,5.,6.\n",
    )
    np.testing.assert_allclose(
        g.positions, [[1, 3, 3], [1, 2, 4], [2, 2, 3], [1, 3, 3], [4, 5, 6]], atol=1e-15
    )
    np.testing.assert_allclose(
        g.frames[3], [[0, 0, 1], [1, 0, 0], [0, 1, 0]], atol=1e-15
    )  # CD = 2: columns x, y, z
    np.testing.assert_array_equal(g.frames[4], np.eye(3))
    assert g.index(4) == 3


def test_cylindrical_and_spherical_grids_and_their_local_axes(tmp_path):
    g = _geometry(tmp_path, SYSTEMS + "GRID,1,3,2.,90.,5.,3\nGRID,2,4,2.,90.,0.,4\nGRID,3,4,3.,0.,45.\n")
    np.testing.assert_allclose(g.positions, [[0, 2, 5], [2, 0, 0], [0, 0, 3]], atol=1e-15)
    # at theta = 90 deg: radial = basic y, tangential = -x, axial = z
    np.testing.assert_allclose(g.frames[0], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    # at theta = 90, phi = 0: radial = x, meridional = -z, azimuthal = y
    np.testing.assert_allclose(g.frames[1], [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-15)


def test_a_system_through_three_grids_is_the_one_through_their_points(tmp_path):
    g = _geometry(
        tmp_path,
        SYSTEMS
        + "GRID,10,,1.,2.,3.\nGRID,11,,2.,2.,3.\nGRID,12,,1.,3.,3.\nCORD1R,7,10,11,12\nGRID,20,7,0.5,-2.,1.5\n"
        "GRID,21,1,0.5,-2.,1.5\n",
    )
    np.testing.assert_allclose(g.systems[7].axes, g.systems[1].axes, atol=1e-15)
    np.testing.assert_allclose(g.positions[g.index(20)], g.positions[g.index(21)], atol=1e-15)


def test_the_distances_between_grids_do_not_depend_on_the_systems_rotation(tmp_path):
    rng = np.random.default_rng(11)
    local = rng.uniform(-5.0, 5.0, (6, 3))
    rows = local.tolist()
    a, b, c = rng.uniform(-3.0, 3.0, (3, 3)).tolist()
    lines = [f"CORD2R,9,,{a[0]!r},{a[1]!r},{a[2]!r},{b[0]!r},{b[1]!r},{b[2]!r}\n,{c[0]!r},{c[1]!r},{c[2]!r}"]
    lines += [f"GRID,{i + 1},9,{x!r},{y!r},{z!r}" for i, (x, y, z) in enumerate(rows)]
    g = _geometry(tmp_path, "\n".join(lines) + "\n")
    distances = np.linalg.norm(g.positions[:, None] - g.positions[None], axis=-1)
    np.testing.assert_allclose(distances, np.linalg.norm(local[:, None] - local[None], axis=-1), atol=1e-12)
    axes = g.systems[9].axes
    np.testing.assert_allclose(axes.T @ axes, np.eye(3), atol=1e-14)
    assert np.linalg.det(axes) == pytest.approx(1.0)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "GRID,1,5,0.,0.,0.\n",
            r"^GRID 1 field 3 \(deck.bdf line 1\): coordinate system 5 is not in the deck$",
        ),
        (
            "CORD1R,7,10,11,12\nGRID,10,,0.,0.,0.\n",
            r"^CORD1R 7 field 4 \(deck.bdf line 1\): GRID 11 is not in the deck",
        ),
        (
            "CORD2R,5,5,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\n",
            r"^CORD2R 5 \(deck.bdf line 1\): coordinate system 5 is defined through",
        ),
        (
            "CORD2R,5,,0.,0.,0.,0.,0.,1.\n,0.,0.,2.\n",
            r"coordinate system 5: its points A, B and C lie on one line",
        ),
        (
            "GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n",
            r"^GRID 1 field 2 \(deck.bdf line 2\): GRID 1 is defined twice",
        ),
        ("GRID,1,,0.,x,0.\n", r"^GRID 1 field 5 \(deck.bdf line 1\) = 'x': must be a real number$"),
    ],
)
def test_a_bad_geometry_is_one_line_naming_the_card(tmp_path, text, message):
    with pytest.raises(ParameterError, match=message):
        _geometry(tmp_path, text)
