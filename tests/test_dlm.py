"""The doublet-lattice grid through panelaero: the steady lift slope against known answers, the
Prandtl–Glauert trend, continuity to the vortex lattice at k = 0, symmetry, and one-line refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aeroflex import ParameterError
from aeroflex.aero.dlm import Planform, lift_slope, panel_grid, pressure_matrix


def helmbold(aspect_ratio: float, mach: float = 0.0) -> float:
    """Helmbold's lift slope of a straight wing, with the Prandtl–Glauert factor: an independent estimate
    that tends to slender-wing theory (π A / 2) and to 2π at the two ends."""
    beta = math.sqrt(1 - mach**2)
    return 2 * math.pi * aspect_ratio / (2 + math.sqrt((aspect_ratio * beta) ** 2 + 4))


def rectangular(aspect_ratio: float) -> Planform:
    return Planform(aspect_ratio / 2, 1.0, 1.0)


def test_the_reference_rectangular_wing_has_the_design_notes_lift_slope():
    """Aspect ratio 6.7 on 4 × 8 panels per half: C_Lα ≈ 4.52 per radian (the design notes' value,
    which also fixes the sign convention: a unit wash is a positive angle of attack)."""
    assert lift_slope(panel_grid(rectangular(6.7), 4, 8)) == pytest.approx(4.52, abs=0.01)


def test_the_lift_slope_converges_in_the_panels():
    slopes = [lift_slope(panel_grid(rectangular(6.7), c, 2 * c)) for c in (4, 8, 16)]
    steps = np.abs(np.diff(slopes))
    assert steps[1] < 0.6 * steps[0] and steps[1] < 0.01 * slopes[-1]


@pytest.mark.parametrize("aspect_ratio", [0.25, 1.0, 3.0, 10.0, 30.0])
def test_the_lift_slope_follows_helmbold_from_slender_to_high_aspect_ratio(aspect_ratio):
    slope = lift_slope(panel_grid(rectangular(aspect_ratio), 8, 16))
    assert slope == pytest.approx(helmbold(aspect_ratio), rel=0.05)
    assert slope < 2 * math.pi


def test_compressibility_follows_prandtl_glauert():
    grid = panel_grid(rectangular(6.7), 4, 8)
    ratio = lift_slope(grid, mach=0.5) / lift_slope(grid)
    assert ratio == pytest.approx(helmbold(6.7, 0.5) / helmbold(6.7), rel=1e-3)


def test_the_doublet_lattice_tends_to_the_vortex_lattice_as_k_falls():
    grid = panel_grid(rectangular(6.7), 4, 8)
    steady = pressure_matrix(grid)
    slow = pressure_matrix(grid, k=1e-4)
    assert np.abs(slow - steady).max() < 1e-4 * np.abs(steady).max()
    assert np.abs(pressure_matrix(grid, k=0.5) - steady).max() > 1e-2 * np.abs(steady).max()


def test_a_symmetric_wash_gives_symmetric_pressures():
    grid = panel_grid(Planform(4.0, 2.0, 1.0, math.radians(20)), 4, 8)
    pressures = pressure_matrix(grid) @ np.ones(grid.size)
    half = grid.size // 2
    left = pressures[:half].reshape(8, 4)[::-1]  # the left half lists its strips from the tip inwards
    np.testing.assert_allclose(left, pressures[half:].reshape(8, 4), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(grid.aerogrid["A"].sum(), 2 * grid.planform.area, rtol=1e-14)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: pressure_matrix(panel_grid(rectangular(6.7), 2, 2), mach=1.0),
            "mach = 1.0: the doublet-lattice",
        ),
        (lambda: panel_grid(rectangular(6.7), 0, 4), "panels_chordwise = 0"),
        (lambda: panel_grid(rectangular(6.7), 100, 100), "more than the 4000 one grid takes"),
        (lambda: Planform(0.0, 1.0, 1.0), "span = 0.0 m"),
        (lambda: pressure_matrix(panel_grid(rectangular(6.7), 2, 2), k=-1.0), "k = -1.0"),
    ],
)
def test_bad_grids_are_one_line(call, message):
    with pytest.raises(ParameterError, match=message):
        call()
