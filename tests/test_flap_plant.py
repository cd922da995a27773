"""The wing flown through a flap and its servo, against the exact frequency response of Theodorsen's
loads with the flap (C(k) itself, not Jones' lags) and against the tip laws it realizes."""

from __future__ import annotations

import control
import numpy as np
import pytest

from aeroflex import Model, ParameterError, preset
from aeroflex.actuation.allocation import allocation, flap_loop
from aeroflex.actuation.plant import flap_plant
from aeroflex.actuation.servo import servo_block
from aeroflex.actuation.stability import loop_stability
from aeroflex.aero.flaps import flap_strip
from aeroflex.aero.theodorsen import theodorsen
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.spanwise import Flap

AILERON = Flap("aileron", 4.5, 6.096, 0.25)


def exact_response(
    model: Model, airspeed: float, flap: Flap, omega: np.ndarray, function=theodorsen
) -> np.ndarray:
    """Tip deflection, tip twist and hinge moment per radian of command, shape (F, 3): per frequency
    ``(s² M + s D + K − F_a) q = F_δ δ`` on the raw coefficients, Theodorsen's loads with the wing's and
    the flap's circulation through `function` (default the exact C(k)), δ = G_servo(iω)."""
    p, raw, assembly = model.parameters, model._raw, model.assembly
    rho, strip = p.aero.air_density, model.strip
    options = dict(
        air_density=rho, chord=p.aero.chord, elastic_axis=p.aero.elastic_axis, lift_slope=p.aero.lift_slope
    )
    f = flap_strip(assembly.galerkin, assembly.basis, flap, **options)
    b, u = strip.semichord, airspeed
    k = omega * b / u
    servo = servo_block(flap).frequency_response(omega, squeeze=False).complex[0, 0]
    out = []
    for w, c, delta in zip(omega, function(k), servo):
        s = 1j * w
        aero = (
            s**2 * strip.mass
            + s * u * strip.damping
            - u * c * strip.circulation @ (s * strip.rate + u * strip.displacement)
        )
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
def test_the_flap_plant_is_theodorsens_loads_with_jones_lags_and_meets_the_exact_ck_within_their_error(
    airspeed,
):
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


def test_two_tip_flaps_and_fast_servos_realize_the_tip_law_as_their_span_shrinks():
    """Under the coefficient law the flaps' loads are steady, so two flaps on [l − 2ε, l] allocated
    exactly make the tip force and moment as ε → 0, and the servos follow as their bandwidth grows: the
    closed loop's eight slowest eigenvalues converge to the tip law's at first order in ε."""
    goland = preset("goland").replace(aerodynamics="quasi-steady", k1=3000.0, k2=3000.0, eps1=0.5, eps2=0.5)
    model, airspeed, l = Model.build(goland, 6), 120.0, goland.wing.l
    reference = np.linalg.eigvals(model.state_matrix(airspeed))
    reference = reference[np.argsort(np.abs(reference))][:8]
    errors = []
    for eps in (0.05, 0.0125, 0.003125):
        bandwidth = 200.0 / eps
        flaps = [
            Flap("inner", l - 2 * eps, l - eps, 0.2, servo_bandwidth=bandwidth),
            Flap("outer", l - eps, l, 0.6, servo_bandwidth=bandwidth),
        ]
        values = np.linalg.eigvals(flap_loop(model, airspeed, flaps=flaps).A)
        errors.append(max(np.min(np.abs(values - r)) / abs(r) for r in reference))
    assert errors[2] < 0.01
    assert 3.0 < errors[0] / errors[1] < 5.0 and 3.0 < errors[1] / errors[2] < 5.0  # first order: 4 per step


def test_the_flutter_speed_through_two_tip_flaps_converges_to_the_tip_laws():
    """The limit case of the eigenvalue test for the whole search: the flutter speed of the loop through
    two flaps on [l − 2ε, l] converges to `flutter_analysis`'s of the tip law at first order in ε."""
    goland = preset("goland").replace(aerodynamics="quasi-steady", k1=300.0, k2=300.0, eps1=0.5, eps2=0.5)
    model, l = Model.build(goland, 6), goland.wing.l
    exact = flutter_analysis(model, (0.0, 400.0)).speed
    errors = []
    for eps in (0.0125, 0.003125):
        flaps = [
            Flap("inner", l - 2 * eps, l - eps, 0.2, servo_bandwidth=200.0 / eps),
            Flap("outer", l - eps, l, 0.6, servo_bandwidth=200.0 / eps),
        ]
        found = loop_stability(model, (20.0, 400.0), flaps=flaps, points=11)
        assert len(found.windows) == 1 and found.windows[0].end is None and found.stable_from == 20.0
        errors.append(abs(found.speed - exact))
    assert errors[1] < 0.01 and 3.0 < errors[0] / errors[1] < 5.0


def test_the_loop_through_one_aileron_keeps_the_tip_laws_stability_on_goland():
    goland = preset("goland").replace(k1=3000.0, k2=3000.0)
    model = Model.build(goland, 6)
    for airspeed in (140.0,):
        tip = np.linalg.eigvals(model.state_matrix(airspeed)).real.max()
        open_loop = np.linalg.eigvals(model.state_matrix(airspeed, closed_loop=False)).real.max()
        flap = np.linalg.eigvals(flap_loop(model, airspeed, flaps=[AILERON]).A).real.max()
        assert open_loop > 0 > flap > tip  # stable, less damped: one flap cannot make force and moment apart


@pytest.mark.parametrize(
    "servo, message",
    [
        (control.tf2ss(control.tf([1.0], [0.01, 1.0])), "relative degree two or more"),
        (
            control.ss([[-1.0, 0], [0, -2.0]], [[1.0], [1.0]], [[1.0, 0]], [[0]]),
            "relative degree two or more",
        ),
        (control.tf2ss(control.tf([1.0], [1.0, -1.0, 1.0])), "must be finite and stable"),
        (control.rss(2, 2, 1), "one input and one output"),
    ],
)
def test_a_servo_that_cannot_give_the_flaps_rate_and_acceleration_is_one_line(servo, message):
    with pytest.raises(ParameterError, match=message):
        servo_block(AILERON, servo)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("max_rate", -1.0, r"flap aileron: max_rate = -1.0; must be a number from 1e-09 to 10000 rad/s"),
        ("servo_bandwidth", 1e308, r"servo_bandwidth = 1e\+308; must be a number from 0.01 to 100000 rad/s"),
        ("max_deflection", 2.0, r"max_deflection = 2.0; must be a number from 1e-09 to 1.570796327 rad"),
        ("servo_damping", float("nan"), r"servo_damping = nan"),
    ],
)
def test_a_bad_servo_or_limit_is_one_line(field, value, message):
    with pytest.raises(ParameterError, match=message):
        Flap("aileron", 4.5, 6.096, 0.25, **{field: value})


def test_flaps_need_strip_aerodynamics_of_a_constant_chord_over_them():
    with pytest.raises(ParameterError, match="flaps on strips tabulated along the span"):
        flap_plant(Model.build(preset("tapered"), 4), 100.0, flaps=[AILERON])
    with pytest.raises(ParameterError, match="the parameter set has none"):
        flap_plant(Model.build(preset("goland"), 4), 100.0)


def exact_loop_matrix(model: Model, airspeed: float, flap: Flap, omega: float) -> np.ndarray:
    """The loop of the paper's law through the flap by static allocation at s = iω on the raw
    coefficients, Theodorsen's loads with the exact C(k): singular where the loop has the eigenvalue iω."""
    p, raw, assembly = model.parameters, model._raw, model.assembly
    strip = model.strip
    options = dict(
        air_density=p.aero.air_density,
        chord=p.aero.chord,
        elastic_axis=p.aero.elastic_axis,
        lift_slope=p.aero.lift_slope,
    )
    f = flap_strip(assembly.galerkin, assembly.basis, flap, **options)
    b, u, s = strip.semichord, airspeed, 1j * omega
    c = complex(theodorsen(omega * b / u))
    aero = (
        s**2 * strip.mass
        + s * u * strip.damping
        - u * c * strip.circulation @ (s * strip.rate + u * strip.displacement)
    )
    dynamic = s**2 * raw["mass"] + s * raw["kelvin_voigt"] + raw["stiffness"] + aero
    load = u**2 * f.g2 + s * u * f.g1 + s**2 * f.g0 + u * f.gc * c * (u * f.t10 + s * b * f.t11)
    servo = complex(servo_block(flap).frequency_response([omega], squeeze=False).complex[0, 0, 0])
    tip = raw["tip"].T
    command = -(allocation(model, airspeed, [flap]) @ model.feedback_gain() @ np.vstack([tip, s * tip]))[0]
    return dynamic - np.outer(load, servo * command)


def test_the_loop_is_affine_in_the_lag_forms_c_infinity():
    from aeroflex.actuation.stability import _loop_parts
    from aeroflex.aero.theodorsen import RationalLag

    model = Model.build(preset("goland").replace(k1=3000.0, k2=3000.0), 6)
    options = dict(controller=None, flaps=[AILERON], servos=None)
    a0, a1 = _loop_parts(model, 120.0, options)
    lag = model.lag
    for c in (lag.c_inf, -0.7, 2.5):
        moved = model.with_lag(RationalLag(c, lag.gains, lag.poles, "moved"))
        a = flap_loop(moved, 120.0, **options).A
        assert np.abs(a - (a0 + c * a1)).max() <= 1e-12 * np.abs(a).max()


def test_the_exact_flutter_point_through_the_flap_is_a_root_of_the_exact_frequency_domain_loop():
    """`loop_stability(exact=True)` sets the lag form's C∞ so that the lag states make C(k) on the
    imaginary axis: its flutter point (U, ω) must make the loop assembled independently in the frequency
    domain with Theodorsen's C(k) singular, and a point 1 % away must not."""
    model = Model.build(preset("goland").replace(k1=3000.0, k2=3000.0), 6)
    found = loop_stability(model, (100.0, 200.0), flaps=[AILERON], exact=True, points=5)
    speed, omega = found.exact_speed, found.exact_windows[-1].frequency
    assert speed == found.exact_windows[-1].start and abs(speed - found.speed) < 0.05 * speed

    def singularity(u: float) -> float:
        values = np.linalg.svd(exact_loop_matrix(model, u, AILERON, omega), compute_uv=False)
        return values[-1] / values[0]

    assert singularity(speed) < 1e-10 < 1e-4 < singularity(1.01 * speed)


def test_the_exact_edge_of_the_open_loop_is_the_pk_methods_flutter_point():
    """The open wing in the flap loop's layout (the law's gains zero): its exact edge is `pk_flutter`'s,
    an independent p-k on the modal second-order form."""
    from aeroflex.analysis.pk import pk_flutter

    goland = preset("goland")
    model = Model.build(goland, 6)
    still = goland.controller  # k1 = k2 = 0
    found = loop_stability(model, (30.0, 300.0), controller=still, flaps=[AILERON], exact=True, points=7)
    pk = pk_flutter(model, (0.0, 300.0))
    assert found.exact_speed == pytest.approx(pk.speed, rel=1e-7)
    assert found.exact_windows[0].frequency == pytest.approx(pk.frequency, rel=1e-7)
    assert abs(found.speed - pk.speed) > 1e-4 * pk.speed  # Jones' lags do differ


def test_the_lattices_flap_plant_is_its_fits_exactly_and_its_tables_within_the_fits_error():
    """Under the doublet lattice the flap plant's responses to the aileron's command (tip deflection,
    twist, hinge moment) and to the gust (hinge moment) are, at each frequency, the frequency-domain solve
    with the same rational fits (round-off), and within 5 % of the solve with the tabulated forces
    themselves (the fits' error; flutter-range k, which the lattice resolves)."""
    from aeroflex.actuation.lattice_loads import lattice_fits
    from aeroflex.aero.dlm import flap_forces, lattice_of
    from aeroflex.aero.rational import interpolate

    goland = preset("goland").replace(aerodynamics="dlm", panels_chordwise=4, panels_spanwise=8)
    model, airspeed = Model.build(goland, 4), 120.0
    plant, fits = flap_plant(model, airspeed, flaps=[AILERON]), lattice_fits(model, (AILERON,))
    omega = np.array([5.0, 30.0, 60.0, 120.0])
    channels = [("omega_tip", "aileron_command"), ("phi_tip", "aileron_command")]
    channels += [("aileron_hinge_moment", "aileron_command"), ("aileron_hinge_moment", "w_gust")]
    state_space = np.array(
        [plant[o, i].frequency_response(omega, squeeze=False).complex[0, 0] for o, i in channels]
    ).T
    raw, b, n = model._raw, model.semichord, 2 * model.basis_size
    q = 0.5 * goland.aero.air_density * airspeed**2
    servo = servo_block(AILERON).frequency_response(omega, squeeze=False).complex[0, 0]
    wing, ks = model.wing_forces, model.wing_forces.reduced_frequencies
    table = flap_forces(
        lattice_of(goland), model.assembly.basis, goland.aero.elastic_axis, [AILERON], ks, semichord=b
    )

    def forces(k: float, fitted: bool):
        if fitted:
            gust = model.gust_rational(k)[:n]
            return (
                model.rational(k),
                fits.wing(k)[:, 0],
                fits.hinge_motion(k)[0],
                fits.hinge(k)[0, 0],
                gust,
                fits.hinge_gust(k)[0],
            )
        tab = [
            interpolate(ks, t, k)
            for t in (
                wing.motion,
                table.on_wing,
                table.hinge_motion,
                table.hinge,
                wing.gust,
                table.hinge_gust,
            )
        ]
        return tab[0], tab[1][:, 0], tab[2][0], tab[3][0, 0], tab[4], tab[5][0]

    def solve(fitted: bool) -> np.ndarray:
        out = []
        for w, delta in zip(omega, servo):
            s = 1j * w
            motion, turned, hinge_q, hinge_d, gust, hinge_g = forces(w * b / airspeed, fitted)
            dynamic = s**2 * raw["mass"] + s * raw["kelvin_voigt"] + raw["stiffness"] - q * motion
            x = np.linalg.solve(dynamic, q * turned * delta)
            g = np.linalg.solve(dynamic, q * gust / airspeed)  # per m/s of gust
            tip = raw["tip"].T @ x
            out.append(
                [tip[0], tip[1], q * (hinge_q @ x + hinge_d * delta), q * (hinge_q @ g + hinge_g / airspeed)]
            )
        return np.array(out)

    scale = np.abs(state_space).max(axis=0)
    assert np.all(np.abs(state_space - solve(True)).max(axis=0) <= 1e-10 * scale)
    assert np.all(np.abs(state_space - solve(False)).max(axis=0) <= 0.05 * scale)
