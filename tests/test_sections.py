"""The doublet lattice's loads on one section against Theodorsen's two-dimensional ones: they meet as the
aspect ratio grows (steady: lifting-line's 1/A) and as the chord is divided finer (unsteady), in
magnitude and phase."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.special

from aeroflex import ParameterError
from aeroflex.aero.dlm import Planform, panel_grid
from aeroflex.aero.sections import section_loads
from aeroflex.aero.theodorsen import section_coefficients

A = -0.2
"""Theodorsen's a of the tests: the elastic axis a fifth of the semichord ahead of mid-chord."""


def closed_form(k: float, a: float) -> np.ndarray:
    """Lift (up) and moment (nose up, about x = a b) per q c and q c² of heave z = b up and pitch α = 1,
    written out from L = πρb²(ḧ + Uα̇ − baα̈) + 2πρUbC w and its moment with h = −z, ḣ = iωh."""
    c = scipy.special.hankel2(1, k) / (scipy.special.hankel2(1, k) + 1j * scipy.special.hankel2(0, k))
    b, u, rho = 0.7, 3.0, 1.1  # any: the coefficients do not depend on them
    omega, q = k * u / b, 0.5 * rho * u**2
    loads = []
    for h, alpha in ((-b, 0.0), (0.0, 1.0)):
        hdot, hddot, adot, addot = 1j * omega * h, -(omega**2) * h, 1j * omega * alpha, -(omega**2) * alpha
        w = hdot + u * alpha + b * (0.5 - a) * adot
        lift = math.pi * rho * b**2 * (hddot + u * adot - b * a * addot) + 2 * math.pi * rho * u * b * c * w
        moment = (
            math.pi * rho * b**2 * (b * a * hddot - u * b * (0.5 - a) * adot - b**2 * (0.125 + a**2) * addot)
        )
        moment += 2 * math.pi * rho * u * b**2 * (0.5 + a) * c * w
        loads.append([lift / (q * 2 * b), moment / (q * 4 * b**2)])
    return np.array(loads).T


@pytest.mark.parametrize("k", [0.05, 0.5, 2.0, 10.0])
@pytest.mark.parametrize("a", [-0.5, -0.2, 0.4])
def test_the_section_coefficients_are_theodorsens_loads_written_out(k, a):
    assert section_coefficients(k, a)[0] == pytest.approx(closed_form(k, a), rel=1e-12, abs=1e-12)


def test_the_steady_section_coefficients_are_thin_aerofoil_theory():
    steady = section_coefficients(0.0, A)[0]
    assert steady[:, 0] == pytest.approx([0.0, 0.0])
    assert steady[:, 1] == pytest.approx([2 * math.pi, math.pi * (0.5 + A)], rel=1e-14)


def test_the_steady_centre_section_tends_to_two_dimensions_as_one_over_the_aspect_ratio():
    """Square panels, aspect ratio 2, 8 and 32: each fourfold step cuts the error of the centre
    section at least threefold (lifting line: the induced angle falls as 1/A), to 4 % at 32."""
    errors = [
        section_loads(panel_grid(Planform.trapezoid(half, 1.0, 1.0), 4, 4 * half), [0.0], elastic_axis=A)
        .error()
        .max()
        for half in (1, 4, 16)
    ]
    assert errors[0] > 3 * errors[1] > 9 * errors[2]
    assert errors[2] < 0.04


def test_the_unsteady_centre_section_tends_to_theodorsen_as_the_chord_is_divided():
    """Aspect ratio 16 at k = 0.5 and 1: the lift and moment of the centre section, complex (magnitude
    and phase), come closer to Theodorsen's on 8 chordwise panels than on 4; the lift within 2.5 %, the
    moment within 13 % (it converges slowly, first order: the slow test refines further)."""
    coarse, fine = (
        section_loads(
            panel_grid(Planform.trapezoid(8.0, 1.0, 1.0), chordwise, 16), [0.5, 1.0], elastic_axis=A
        ).error()
        for chordwise in (4, 8)
    )
    assert np.all(fine.max(axis=2) < coarse.max(axis=2))
    assert fine[:, 0].max() < 0.025 and fine[:, 1].max() < 0.13


@pytest.mark.slow
def test_the_unsteady_section_loads_converge_in_the_chordwise_panels():
    """16 chordwise panels on square-ish strips: lift within 4 % and moment within 8 % up to k = 2, and
    both closer than on 8."""
    errors = [
        section_loads(
            panel_grid(Planform.trapezoid(4.0, 1.0, 1.0), chordwise, 32), [0.5, 1.0, 2.0], elastic_axis=A
        )
        .error()
        .max(axis=2)
        for chordwise in (8, 16)
    ]
    assert np.all(errors[1] < errors[0])
    assert errors[1][:, 0].max() < 0.04 and errors[1][:, 1].max() < 0.08


def test_section_loads_follow_the_result_protocol():
    loads = section_loads(panel_grid(Planform.trapezoid(4.0, 1.0, 1.0), 4, 8), [0.0, 0.5], elastic_axis=A)
    frame = loads.to_pandas()
    assert list(frame["term"][:4]) == list(loads.terms) and len(frame) == 8
    assert frame["magnitude_ratio"].iloc[5] == pytest.approx(
        abs(loads.lattice[1, 0, 1] / loads.theodorsen[1, 0, 1])
    )
    json.dumps(loads.to_dict(), allow_nan=False)
    assert len(loads.plot().lines[0, 0]) == 8


@pytest.mark.parametrize("station", [-0.1, 1.5, math.nan])
def test_a_station_off_the_half_span_is_one_line(station):
    with pytest.raises(
        ParameterError, match=r"station = .*: must be a fraction of the half span in \[0, 1\]"
    ):
        section_loads(
            panel_grid(Planform.trapezoid(4.0, 1.0, 1.0), 2, 4), [0.0], elastic_axis=A, station=station
        )
