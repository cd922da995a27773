"""Theodorsen's flap functions against independent answers: the flap of the whole chord is the section
pitching about its leading edge; the lift integrals of the flap's upwash by quadrature; the apparent
mass from the potential of the plate in normal motion, integrated numerically; the steady hinge moment
from Glauert's series; and the flap of no chord, which makes nothing."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.integrate

from aeroflex.aero.flaps import flap_functions, flap_section_coefficients
from aeroflex.aero.theodorsen import section_coefficients

KS = np.array([0.0, 0.05, 0.3, 1.2, 4.0])


def quad(f, lo, hi, points=None) -> float:
    return scipy.integrate.quad(f, lo, hi, points=points, limit=200, epsabs=1e-13)[0]


@pytest.mark.parametrize("a", [-0.6, 0.0, 0.4])
def test_a_flap_of_the_whole_chord_is_the_section_pitching_about_its_leading_edge(a):
    """At c = −1 a flap rotation δ is a pitch δ about the leading edge: pitch δ about a and a heave
    z = −b(1 + a)δ. Its hinge moment is the moment about the leading edge, c_m − (1 + a)c_l/2."""
    flap, rigid = flap_section_coefficients(KS, a, -1.0), section_coefficients(KS, a)
    column = rigid[:, :, 1] - (1 + a) * rigid[:, :, 0]
    np.testing.assert_allclose(flap[:, :2, :2], rigid, atol=1e-13)
    np.testing.assert_allclose(flap[:, :2, 2], column, atol=1e-13)
    about_leading_edge = flap[:, 1, :] - 0.5 * (1 + a) * flap[:, 0, :]
    np.testing.assert_allclose(flap[:, 2, :], about_leading_edge, atol=1e-12)


@pytest.mark.parametrize("c", [-0.7, 0.0, 0.5, 0.9])
def test_the_lift_functions_are_the_integrals_of_the_flaps_upwash(c):
    """The flap's upwash is U δ + b δ̇ (x − c) aft of the hinge: the non-circulatory lift takes
    2∫√(1 − x²)(·) (T₄, T₁) and the circulatory one (1/π)∫√((1 + x)/(1 − x))(·) (T₁₀, T₁₁)."""
    t = flap_functions(c)
    ellipse, weight = (lambda x: math.sqrt(1 - x * x)), (lambda x: math.sqrt((1 + x) / (1 - x)))
    assert -t["T4"] == pytest.approx(2 * quad(ellipse, c, 1), rel=1e-11)
    assert -t["T1"] == pytest.approx(2 * quad(lambda x: (x - c) * ellipse(x), c, 1), rel=1e-11)
    assert t["T10"] == pytest.approx(quad(weight, c, 1), rel=1e-9)
    assert t["T11"] == pytest.approx(2 * quad(lambda x: (x - c) * weight(x), c, 1), rel=1e-9)


def kernel(x: float, s: float) -> float:
    """The potential jump at x of a unit normal velocity at s of the plate (b = 1), times π/2."""
    roots = math.sqrt(max(1 - x * x, 0.0)) * math.sqrt(max(1 - s * s, 0.0))
    return math.log(abs((1 - x * s + roots) / (x - s)))


def potential(upwash, lo: float, hi: float):
    """Δφ(x) = (2/π)∫ K(x, s) w(s) ds of an upwash w on [lo, hi]: the flow without circulation."""

    def at(x):
        inside = [x] if lo < x < hi else None
        return 2 / math.pi * quad(lambda s: kernel(x, s) * upwash(s), lo, hi, inside)

    return at


def test_the_flaps_apparent_lift_is_the_potential_of_the_plate_in_normal_motion():
    """The default run's share of the next test: the lift ρb∫Δφ_t of the accelerated flap against T₁."""
    c = 0.4
    flap = potential(lambda s: s - c, c, 1.0)
    assert quad(flap, -1, 1, [c]) == pytest.approx(-flap_functions(c, -0.3)["T1"], rel=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize("c, a", [(0.4, -0.3), (-0.2, 0.25)])
def test_the_apparent_mass_is_the_potential_of_the_plate_in_normal_motion(c, a):
    """The terms in the accelerations (k² in the coefficients): lift ρb∫Δφ_t, moment −ρb²∫Δφ_t (x − a)
    and hinge moment −ρb²∫_c^1 Δφ_t (x − c) of the potential of the accelerated plate, integrated
    numerically, against T₁, T₇ + (c − a)T₁, T₃/π and T₁₃. The kernel is checked on the plunge first."""
    plunge = potential(lambda s: 1.0, -1.0, 1.0)
    assert plunge(0.3) == pytest.approx(2 * math.sqrt(1 - 0.09), rel=1e-10)
    t = flap_functions(c, a)
    flap, pitch = potential(lambda s: s - c, c, 1.0), potential(lambda s: s - a, -1.0, 1.0)
    assert quad(flap, -1, 1, [c]) == pytest.approx(-t["T1"], rel=1e-8)
    assert -quad(lambda x: flap(x) * (x - a), -1, 1, [c]) == pytest.approx(
        t["T7"] + (c - a) * t["T1"], rel=1e-8
    )
    assert -quad(lambda x: flap(x) * (x - c), c, 1) == pytest.approx(t["T3"] / math.pi, rel=1e-8)
    assert -quad(lambda x: plunge(x) * (x - c), c, 1) == pytest.approx(t["T1"], rel=1e-8)
    assert -quad(lambda x: pitch(x) * (x - c), c, 1) == pytest.approx(-2 * t["T13"], rel=1e-8)


@pytest.mark.parametrize(
    "c", [-0.5, pytest.param(0.2, marks=pytest.mark.slow), pytest.param(0.6, marks=pytest.mark.slow)]
)
def test_the_steady_hinge_moment_is_glauerts_series(c):
    """A steady flap: the camber slope −δ aft of θ_h gives A₀ = (π − θ_h)/π and Aₙ = 2 sin(nθ_h)/(nπ), so
    Δp/q = 4[A₀ cot(θ/2) + Σ Aₙ sin nθ]; the hinge moment −∫_c^1 Δp (x − c) b² dx, summed over 20 000
    terms, against c_h = −[T₅ − T₄T₁₀ + T₁₀T₁₂]/2π."""
    hinge = math.acos(-c)
    n = np.arange(1, 20001)
    a0, an = (math.pi - hinge) / math.pi, 2 / (n * math.pi) * np.sin(n * hinge)
    x, w = np.polynomial.legendre.leggauss(400)
    theta = 0.5 * (math.pi - hinge) * x + 0.5 * (math.pi + hinge)
    pressure = 4 * (a0 / np.tan(theta / 2) + np.sin(np.outer(theta, n)) @ an)
    series = -0.5 * (math.pi - hinge) * np.sum(w * pressure * (-np.cos(theta) - c) * np.sin(theta)) / 4
    steady = flap_section_coefficients([0.0], 0.1, c)[0]
    t = flap_functions(c)
    closed = -(t["T5"] - t["T4"] * t["T10"] + t["T10"] * t["T12"]) / (2 * math.pi)
    assert steady[2, 2].real == pytest.approx(closed, rel=1e-13)
    assert steady[2, 2].real == pytest.approx(
        series, rel=5e-6
    )  # the series converges as 1/n: 3e-7 to 1e-6 here


def test_a_flap_of_no_chord_makes_nothing_and_the_functions_broadcast():
    t = flap_functions(np.array([1.0, 1.0 - 1e-12]), np.array([0.2, -0.4]))
    for name in (f"T{i}" for i in range(1, 14)):
        assert t[name].shape == (2,) and np.all(np.abs(t[name]) < 1e-5), name  # T₁₀ ~ √(2ε)
    np.testing.assert_allclose(flap_section_coefficients(KS, 0.2, 1.0)[:, :, 2], 0, atol=1e-15)
    np.testing.assert_allclose(flap_section_coefficients(KS, 0.2, 1.0)[:, 2, :], 0, atol=1e-15)
