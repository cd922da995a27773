"""The wing flown through a flap and its servo, against the exact frequency response of Theodorsen's
loads with the flap (C(k) itself, not Jones' lags) and against the tip laws it realizes."""

from __future__ import annotations

import control
import numpy as np
import pytest

from aeroflex import Model, ParameterError, preset
from aeroflex.actuation.plant import flap_plant
from aeroflex.actuation.servo import servo_block
from aeroflex.aero.flaps import flap_strip
from aeroflex.aero.theodorsen import theodorsen
from aeroflex.spanwise import Flap

AILERON = Flap("aileron", 4.5, 6.096, 0.25)


def exact_response(model: Model, airspeed: float, flap: Flap, omega: np.ndarray, function=theodorsen) -> np.ndarray:
    """Tip deflection, tip twist and hinge moment per radian of command, shape (F, 3): per frequency
    ``(s² M + s D + K − F_a) q = F_δ δ`` on the raw coefficients, Theodorsen's loads with the wing's and
    the flap's circulation through `function` (default the exact C(k)), δ = G_servo(iω)."""
    p, raw, assembly = model.parameters, model._raw, model.assembly
    rho, strip = p.aero.air_density, model.strip
    options = dict(air_density=rho, chord=p.aero.chord, elastic_axis=p.aero.elastic_axis, lift_slope=p.aero.lift_slope)
    f = flap_strip(assembly.galerkin, assembly.basis, flap, **options)
    b, u = strip.semichord, airspeed
    k = omega * b / u
    servo = servo_block(flap).frequency_response(omega, squeeze=False).complex[0, 0]
    out = []
    for w, c, delta in zip(omega, function(k), servo):
        s = 1j * w
        aero = s**2 * strip.mass + s * u * strip.damping - u * c * strip.circulation @ (s * strip.rate + u * strip.displacement)
        dynamic = s**2 * raw["mass"] + s * raw["kelvin_voigt"] + raw["stiffness"] + aero
        circulation = c * (u * f.t10 + s * b * f.t11)
        load = u**2 * f.g2 + s * u * f.g1 + s**2 * f.g0 + u * f.gc * circulation
        q = np.linalg.solve(dynamic, load * delta)
        wash = (s * strip.rate + u * strip.displacement) @ q
        hinge = (u**2 * f.h2 + s * u * f.h1 + s**2 * f.h0 + u * f.hc * circulation) * delta
        hinge += u * f.hc * c * (f.wash @ wash) + s**2 * (f.acceleration @ q) + s * u * (f.rate @ q)
        tip = raw["tip"].T @ q
        out.append([tip[0], tip[1], hinge])
    return np.array(out)


OMEGA = np.array([5.0, 30.0, 60.0, 120.0, 300.0])


def plant_response(model: Model, airspeed: float) -> np.ndarray:
    plant = flap_plant(model, airspeed, flaps=[AILERON])
    outputs = ["omega_tip", "phi_tip", "aileron_hinge_moment"]
    return np.array(
        [plant[o, "aileron_command"].frequency_response(OMEGA, squeeze=False).complex[0, 0] for o in outputs]
    ).T


@pytest.mark.parametrize("airspeed", [60.0, 130.0])
def test_the_flap_plant_is_theodorsens_loads_with_jones_lags_and_meets_the_exact_ck_within_their_error(airspeed):
    """With Jones' C(s̄) in the frequency-domain solve the plant is exact (round-off); with C(k) itself
    it differs by Jones' error: up to 4 % of each output's peak at 60 m/s, 7 % at 130 m/s, where the
    lightly damped flutter mode (at 137 m/s) amplifies it."""
    model = Model.build(preset("goland"), 6)
    state_space = plant_response(model, airspeed)
    jones = exact_response(model, airspeed, AILERON, OMEGA, model.lag)
    np.testing.assert_allclose(state_space, jones, rtol=1e-8)
    exact = exact_response(model, airspeed, AILERON, OMEGA)
    error = np.abs(state_space - exact) / np.abs(exact).max(axis=0)
    assert 1e-4 < error.max() < 0.1, error
