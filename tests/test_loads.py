"""Gust input and load outputs against independent answers: the static aeroelastic solution of the
uniform wing in closed form, Küssner's and Sears' functions, the two load routes against each other,
and python-control's own feedback."""

from __future__ import annotations

import control
import numpy as np
import pytest
from scipy.integrate import quad

from aeroflex import Model, preset
from aeroflex.aero.theodorsen import KUSSNER, sears
from aeroflex.analysis.simulate import convolve, hold_kernel, propagate
from aeroflex.core.errors import ParameterError
from aeroflex.loads.plant import LOADS, gust_loop, gust_plant


def dc_gain(system: control.StateSpace) -> np.ndarray:
    """Steady outputs per unit gust, by solving A x = −B (no python-control helper involved)."""
    return (-system.C @ np.linalg.solve(system.A, system.B) + system.D)[:, 0]


def static_aeroelastic(params, airspeed: float) -> dict[str, float]:
    """Loads of the uniform cantilever under a uniform gust angle w_g/U = 1/U in steady flow, from the
    closed-form twist ``φ = α_g(tan κl sin κy + cos κy − 1)``, ``κ² = e c · ½ρU² c a_W / GJ``."""
    w, a = params.wing, params.aero
    q, c, slope, l = 0.5 * a.air_density * airspeed**2, a.chord, a.lift_slope, w.l
    arm = 0.5 * c * (0.5 + a.elastic_axis)  # lift at the quarter chord, e c ahead of the elastic axis
    kappa = np.sqrt(arm * q * c * slope / w.GJ)
    angle = 1.0 / airspeed

    def twist(y):
        return angle * (np.tan(kappa * l) * np.sin(kappa * y) + np.cos(kappa * y) - 1)

    def lift(y):
        return q * c * slope * (twist(y) + angle)

    def moment(y):
        return quad(lambda e: (e - y) * lift(e), y, l)[0]

    shear = quad(lift, 0, l)[0]
    return {
        "root_bending_moment": quad(lambda y: y * lift(y), 0, l)[0],
        "root_shear": shear,
        "root_torque": arm * shear,
        "tip_deflection": quad(lambda y: moment(y) * (l - y), 0, l)[0] / w.EI,
        "tip_twist": twist(l),
    }


@pytest.mark.parametrize("law", ["theodorsen", "quasi-steady"])
@pytest.mark.parametrize("airspeed", [50.0, 200.0])
def test_steady_gust_loads_are_the_static_aeroelastic_solution(law, airspeed):
    params = preset("goland").replace(aerodynamics=law)
    exact = static_aeroelastic(params, airspeed)
    model = Model.build(params, 8)
    for route, tol in [("force-summation", 1e-9), ("mode-displacement", 2e-6)]:
        steady = dc_gain(gust_loop(model, airspeed, closed_loop=False, route=route))
        for i, name in enumerate(LOADS):
            assert steady[i] == pytest.approx(exact[name], rel=tol), (route, name)


def test_load_routes_converge_to_each_other_in_the_order():
    params = preset("goland")
    omega = np.array([0.0, 30.0, 70.0, 150.0])
    gaps = []
    for order in (4, 8, 12):
        model = Model.build(params, order)
        routes = [
            gust_loop(model, 120.0, closed_loop=False, route=r).frequency_response(omega).complex[:3, 0]
            for r in ("force-summation", "mode-displacement")
        ]
        gaps.append(np.max(np.abs(routes[0] - routes[1]) / np.abs(routes[0])))
    assert gaps[0] > gaps[1] > gaps[2]
    assert gaps[2] < 1e-4


def stiff_goland(factor: float) -> Model:
    p = preset("goland")
    return Model.build(p.replace(EI=p.wing.EI * factor, GJ=p.wing.GJ * factor), 8)


def steady_strip_moment(params, airspeed: float, gust: float) -> float:
    """½ρU²·c·a_W·(w_g/U)·l²/2: uniform lift on a cantilever."""
    a, l = params.aero, params.wing.l
    return 0.5 * a.air_density * airspeed**2 * a.chord * a.lift_slope * (gust / airspeed) * l**2 / 2


def test_stiff_wing_step_gust_follows_kussner():
    from aeroflex.loads.discrete import gust_history

    airspeed = 100.0
    errors = []
    for factor in (1e2, 1e4):
        model = stiff_goland(factor)
        history = gust_history(
            model, "step", airspeed=airspeed, amplitude=1.0, duration=0.3, closed_loop=False
        )
        steady = steady_strip_moment(model.parameters, airspeed, 1.0)
        tau = airspeed * history.times / model.strip.semichord
        errors.append(np.abs(history.outputs[0] - steady * KUSSNER.indicial(tau)).max() / steady)
        assert dc_gain(gust_loop(model, airspeed, closed_loop=False))[0] == pytest.approx(
            steady, rel=0.2 / factor
        )  # twist ∝ 1/GJ
    assert errors[1] < 0.02
    assert errors[1] < errors[0] / 5  # the rigid limit is approached as the wing stiffens


def test_sears_function_limits():
    assert sears(0.0) == pytest.approx(1.0)
    k = 50.0
    assert abs(sears(k)) * np.sqrt(2 * np.pi * k) == pytest.approx(1.0, rel=0.02)  # |S| ~ 1/√(2πk)


def test_kussner_lag_states_against_sears_in_the_frequency_domain():
    """The gust lift of the state space (Jones' Küssner lags) on a near-rigid wing against Sears'
    function referred to the leading edge, S(k) e^{−ik}: Jones' form is good to about 7 % up to k = 0.5."""
    model, airspeed = stiff_goland(1e4), 100.0
    b = model.strip.semichord
    k = np.array([0.02, 0.1, 0.2, 0.35, 0.5])
    response = gust_loop(model, airspeed, closed_loop=False).frequency_response(k * airspeed / b)
    moment = response.complex[0, 0] / steady_strip_moment(model.parameters, airspeed, 1.0)
    exact = sears(k) * np.exp(-1j * k)
    np.testing.assert_allclose(moment, KUSSNER(k), rtol=0.02)  # the plant carries Jones' form
    assert np.all(np.abs(moment - exact) / np.abs(exact) < 0.08)


def test_gust_loop_is_python_controls_feedback():
    model = Model.build(preset("paper"), 6)
    plant = gust_plant(model, 200.0)
    gain = np.zeros((3, 9))
    gain[:2, :4] = model.feedback_gain()  # u = −K y on the tip channels; the gust stays open
    closed = control.feedback(plant, gain)
    omega = np.array([1.0, 10.0, 100.0])
    theirs = closed.frequency_response(omega).complex[4:, 2]
    ours = gust_loop(model, 200.0).frequency_response(omega).complex[:5, 0]
    np.testing.assert_allclose(ours, theirs, rtol=1e-9)


def test_gust_needs_airspeed():
    with pytest.raises(ParameterError, match="airspeed"):
        gust_plant(Model.build(preset("paper"), 4), 0.0)
    with pytest.raises(ParameterError, match="route"):
        gust_plant(Model.build(preset("paper"), 4), 10.0, route="strain gauges")


def test_kernel_convolution_is_the_state_recursion():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(6, 6)) - 4 * np.eye(6)
    b, c, d = rng.normal(size=(6, 2)), rng.normal(size=(3, 6)), rng.normal(size=(3, 2))
    u = rng.normal(size=(300, 2))
    direct = propagate(a, b, np.zeros(6), 0.01, u) @ c.T + u @ d.T
    through = convolve(hold_kernel(a, b, c, d, 0.01, 300), u.T[None])[0].T
    np.testing.assert_allclose(through, direct, atol=1e-12 * np.abs(direct).max())


def test_first_order_hold_is_exact_for_a_ramp():
    times = np.linspace(0.0, 2.0, 5)
    states = propagate(np.array([[-1.0]]), np.array([[1.0]]), np.zeros(1), 0.5, times[:, None])
    np.testing.assert_allclose(states[:, 0], times - 1 + np.exp(-times), atol=1e-15)


def test_exact_response_is_sears_on_a_stiff_wing():
    """With the exact aerodynamics the near-rigid wing's root bending moment is Sears' function times
    the steady strip value (referred to the leading edge), to the wing's flexibility."""
    from aeroflex.loads.plant import exact_gust_response

    model, airspeed = stiff_goland(1e4), 100.0
    b = model.strip.semichord
    k = np.array([0.05, 0.2, 0.5, 1.0, 2.0])
    moment = exact_gust_response(model, airspeed, k * airspeed / b, closed_loop=False)[:, 0]
    expected = sears(k) * np.exp(-1j * k) * steady_strip_moment(model.parameters, airspeed, 1.0)
    np.testing.assert_allclose(moment, expected, rtol=0.01)


@pytest.mark.parametrize("law", ["theodorsen", "quasi-steady"])
def test_exact_response_meets_the_state_space_at_zero_frequency(law):
    from aeroflex.loads.plant import exact_gust_response

    model = Model.build(preset("goland").replace(aerodynamics=law, k1=3000.0, k2=3000.0), 8)
    omega = np.array([0.0])  # C(0) = 1 and S(0) = 1 exactly, as the lag forms have it
    ours = exact_gust_response(model, 120.0, omega)
    state_space = gust_loop(model, 120.0).frequency_response(omega, squeeze=False).complex[:, 0, :].T
    np.testing.assert_allclose(ours[:, :5], state_space[:, :5], rtol=1e-9)
    if law == "quasi-steady":  # no wake memory: the two are the same model at every frequency
        omega = np.array([3.0, 30.0, 300.0])
        np.testing.assert_allclose(
            exact_gust_response(model, 120.0, omega),
            gust_loop(model, 120.0).frequency_response(omega, squeeze=False).complex[:, 0, :].T,
            rtol=1e-9,
        )


def test_exact_turbulence_is_near_the_lag_model():
    from aeroflex.loads.turbulence import turbulence

    model = Model.build(preset("goland"), 8)
    lags = turbulence(model, airspeed=120.0)
    exact = turbulence(model, airspeed=120.0, exact=True)
    np.testing.assert_allclose(exact.a_bar[:5], lags.a_bar[:5], rtol=0.02)  # Jones' Wagner and Küssner forms
