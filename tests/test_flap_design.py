"""Designs on flap commands and the loops through the flaps: the LQG separation principle on the flap
plant, the bisected H∞ optimum against slycot's own, the budgets as weights, the unstable windows of a
loop against its eigenvalues either side of each edge, and the command line."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from helpers import run, strict

from aeroflex import Model, preset
from aeroflex.actuation.allocation import flap_loop
from aeroflex.actuation.gusts import flap_gust
from aeroflex.actuation.stability import loop_stability
from aeroflex.design.checks import budget_check
from aeroflex.design.synthesis import (
    Weights,
    _flap_problem,
    _generalized_plant,
    _hinf,
    _regulator,
    _tip_problem,
    design,
)
from aeroflex.loads.plant import gust_lag_size
from aeroflex.spanwise import Flap

AILERON = Flap("aileron", 4.5, 6.096, 0.25, max_deflection=math.radians(5.0), max_rate=math.radians(60.0))


@pytest.fixture(scope="module")
def goland():
    return Model.build(preset("goland"), 4)


def test_an_lqg_design_on_the_flap_obeys_the_separation_principle(goland):
    """Closed through the flap plant by `flap_loop`, the LQG's eigenvalues are the regulator's, the
    filter's and the gust lags' (which neither reaches)."""
    d = design(goland, "lqg", modes=2, airspeed=150.0, flaps=[AILERON])
    problem = _flap_problem(d.reduced, 150.0, Weights(), (AILERON,), None)
    a, b, c = problem.reduced()
    k, ell = d.controller.C, d.controller.B
    n = d.reduced.state_size
    lags = problem.plant.A[n : n + gust_lag_size(d.reduced), n : n + gust_lag_size(d.reduced)]
    expected = np.concatenate(
        [np.linalg.eigvals(a - b @ k), np.linalg.eigvals(a - ell @ c), np.linalg.eigvals(lags)]
    )
    closed = np.linalg.eigvals(flap_loop(d.reduced, 150.0, controller=d.controller, flaps=[AILERON]).A)
    assert closed.size == expected.size
    distance = max(np.min(np.abs(closed - e)) / max(abs(e), 1.0) for e in expected)
    assert distance < 1e-6
    assert list(d.controller.output_labels) == ["aileron_command"] and d.to_dict()["flaps"] == ["aileron"]


@pytest.mark.parametrize("airspeed", [20.0, 150.0, 250.0])
def test_an_lqr_design_on_the_flap_has_the_regulators_poles(goland, airspeed):
    """The LQR through the flap reads the modal state from the tip measurements and carries the states
    they miss (lags, servo) as their own model: closed through the flap plant, its eigenvalues are
    the full-state regulator's, the carried states' own and the gust lags', at every airspeed (the
    static law had been unstable on its design model above 20 m/s)."""
    d = design(goland, "lqr", modes=2, airspeed=airspeed, flaps=[AILERON])
    problem = _flap_problem(d.reduced, airspeed, Weights(), (AILERON,), None)
    a, b, _ = problem.reduced()
    carried = np.arange(problem.structural, a.shape[0])
    n = d.reduced.state_size
    lags = problem.plant.A[n : n + gust_lag_size(d.reduced), n : n + gust_lag_size(d.reduced)]
    expected = np.concatenate(
        [
            np.linalg.eigvals(a - b @ _regulator(problem)),
            np.linalg.eigvals(a[np.ix_(carried, carried)]),
            np.linalg.eigvals(lags),
        ]
    )
    closed = np.linalg.eigvals(flap_loop(d.reduced, airspeed, controller=d.controller, flaps=[AILERON]).A)
    assert closed.size == expected.size and d.controller.nstates == carried.size
    distance = max(np.min(np.abs(closed - e)) / max(abs(e), 1.0) for e in expected)
    assert distance < 1e-6 and closed.real.max() < 0


def test_the_bisected_hinf_optimum_is_slycots_where_slycots_is_regular():
    """On the paper's wing slycot's own estimate of γ_opt (sb10ad) is regular: the verified bisection
    finds the same level."""
    from slycot import sb10ad

    model = Model.build(preset("paper"), 6, modes=2)
    problem = _tip_problem(model, 100.0, Weights())
    p = _generalized_plant(problem).system
    estimate = float(sb10ad(p.nstates, p.ninputs, p.noutputs, 2, 4, 1e100, p.A, p.B, p.C, p.D, job=1)[0])
    _, achieved, optimum = _hinf(problem)
    assert optimum == pytest.approx(estimate, rel=1e-4)
    assert optimum < achieved <= 1.1 * optimum * (1 + 1e-6)


@pytest.mark.slow
def test_an_hinf_design_on_the_flap_is_verified_and_well_posed(goland):
    d = design(goland, "hinf", modes=2, airspeed=130.0, flaps=[AILERON])  # refused if ill-posed
    assert d.gamma_optimal < d.gamma <= 1.1 * d.gamma_optimal * (1 + 1e-6)
    assert d.reduced_abscissa() < 0


@pytest.mark.slow
def test_a_tighter_rate_budget_costs_the_design_rate(goland):
    """The budgets weight the design: a quarter of the rate budget lowers the peak rate the LQG demands
    in the tuned gusts."""
    peaks = []
    for rate in (60.0, 15.0):
        flap = dataclasses.replace(AILERON, max_rate=math.radians(rate))
        d = design(goland, "lqg", modes=2, airspeed=120.0, flaps=[flap], weights=Weights(sensor_noise=1.0))
        table = budget_check(d, goland).set_index("quantity")
        peaks.append(table.at["rate", "peak"])
        assert table.at["rate", "ratio"] == pytest.approx(table.at["rate", "peak"] / math.radians(rate))
    assert peaks[1] < 0.8 * peaks[0]


def test_each_unstable_window_edge_is_a_zero_of_the_spectral_abscissa(goland):
    """The paper's law through the aileron with a 30 Hz servo: unstable at low airspeed (a high mode) and
    above flutter; just inside each edge the loop is unstable, just outside stable."""
    model = Model.build(preset("goland").replace(k1=3000.0, k2=3000.0), 8)
    found = loop_stability(model, (30.0, 300.0), flaps=[AILERON])
    assert len(found.windows) == 2 and found.windows[0].start is None and found.windows[1].end is None
    for edge, inside in ((found.windows[0].end, -1e-3), (found.windows[1].start, 1e-3)):
        for shift, unstable in ((inside, True), (-inside, False)):
            values = np.linalg.eigvals(flap_loop(model, edge + shift, flaps=[AILERON]).A)
            assert (values.real.max() >= 0) == unstable
    assert found.stable_from == found.windows[0].end and found.speed == found.windows[1].start
    assert found.windows[0].frequency > 10 * found.windows[1].frequency  # a high mode, then flutter
    # that high mode lies at k = ωb/U ≈ 90 at the scan's 30 m/s, far past strip theory: not a finding
    low, flutter = found.windows
    assert low.reduced_frequency == pytest.approx(low.frequency * model.semichord / 30.0, rel=1e-12)
    assert not low.resolved and flutter.resolved and flutter.reduced_frequency < 1.0
    assert not found.lower_edge_resolved and "not resolved" in found.status
    assert found.to_dict()["lower_edge_resolved"] is False


@pytest.mark.slow
def test_the_high_modes_lower_edge_does_not_converge_in_the_order():
    """The convergence study behind `resolved`: the lower edge moves by several m/s from N = 8 to 12 to 16
    (and its mode's frequency by two orders at N = 16), while the flutter edge holds to 1e-7."""
    p = preset("goland").replace(k1=3000.0, k2=3000.0)
    found = [loop_stability(Model.build(p, n), (30.0, 200.0), flaps=[AILERON]) for n in (8, 12, 16)]
    lower = np.array([f.stable_from for f in found])
    assert np.abs(np.diff(lower)).min() > 1.0
    flutter = np.array([f.speed for f in found])
    assert np.ptp(flutter) < 1e-7 * flutter[0]


def test_limits_out_of_reach_leave_the_gust_loads_linear():
    goland = Model.build(preset("goland").replace(k1=3000.0, k2=3000.0), 4)
    found = flap_gust(goland, "1-cos", airspeed=120.0, flaps=[AILERON], limits=(1.5, 1e3), gradient=30.0)
    table = found.to_pandas().set_index("output")
    np.testing.assert_allclose(table["limited"], table["linear"], rtol=1e-9)
    assert not found.critical.clipped.any()
    tight = flap_gust(goland, "1-cos", airspeed=120.0, flaps=[AILERON], limits=(1e-3, 1e-2), gradient=30.0)
    sent = np.abs(tight.critical.outputs["aileron_command"]).max()  # the limits act on the servo's command
    assert tight.critical.clipped.any() and sent <= 1e-3 * (1 + 1e-9)


FLAP_FILE = """preset = "goland"
k1 = 3000.0
k2 = 3000.0
[[flaps]]
name = "aileron"
y1 = 4.5
y2 = 6.096
chord_fraction = 0.25
servo_bandwidth = 188.5
servo_damping = 0.7
max_deflection = 0.0349
max_rate = 0.349
max_hinge_moment = 200.0
"""


@pytest.fixture
def flap_file(tmp_path):
    path = tmp_path / "flaps.toml"
    path.write_text(FLAP_FILE)
    return str(path)


@pytest.mark.parametrize(
    "command",
    [
        pytest.param(["spectrum", "--count", "3"], marks=pytest.mark.slow),
        pytest.param(["flutter", "--speed-range", "0:300"], marks=pytest.mark.slow),
        pytest.param(["margins", "--speeds", "50:150:3"], marks=pytest.mark.slow),
        pytest.param(["locus", "--vary", "k1", "--out", "{tmp}/locus.png"], marks=pytest.mark.slow),
        pytest.param(["gust", "--profile", "1-cos", "--airspeed", "120"], marks=pytest.mark.slow),
        pytest.param(["design", "--method", "pd"], marks=pytest.mark.slow),
        pytest.param(["reversal", "--speed-range", "0:300"], marks=pytest.mark.slow),
        pytest.param(["flutter", "--through-flaps", "--speed-range", "30:300"], marks=pytest.mark.slow),
        ["spectrum", "--through-flaps", "--airspeed", "120"],
        pytest.param(
            ["gust", "--saturation", "--profile", "1-cos", "--airspeed", "120"], marks=pytest.mark.slow
        ),
        ["design", "--method", "lqg", "--through-flaps", "--airspeed", "150"],
    ],
)
def test_a_parameter_file_with_flaps_and_servos_runs_in_every_subcommand(
    capsys, tmp_path, flap_file, command
):
    command = [part.format(tmp=tmp_path) for part in command]
    json = [] if command[0] in ("locus", "margins") else ["--json"]
    status, out, err = run(capsys, *command, "--params", flap_file, "--order", "4", *json)
    assert status == 0, err
    if command[0] == "spectrum" and "--through-flaps" in command:
        flaps = [f["name"] for f in strict(out)["parameters"]["flaps"]]
        assert flaps == ["aileron"] and len(strict(out)["eigenvalues"]) > 0
    elif "--through-flaps" in command or "--saturation" in command:
        flaps = strict(out)["flaps"]
        assert [f if isinstance(f, str) else f["name"] for f in flaps] == ["aileron"]


@pytest.mark.slow
def test_flutter_through_the_flaps_prints_the_librarys_windows(capsys, flap_file):
    status, out, err = run(
        capsys, "flutter", "--params", flap_file, "--through-flaps", "--speed-range", "30:300"
    )
    assert status == 0, err
    flap = dataclasses.replace(
        AILERON, max_deflection=0.0349, max_rate=0.349, servo_bandwidth=188.5, servo_damping=0.7
    )
    model = Model.build(preset("goland").replace(k1=3000.0, k2=3000.0), 8)
    found = loop_stability(model, (30.0, 300.0), flaps=[flap])
    assert found.status in out and f"{found.windows[-1].start:.10g} m/s" in out


@pytest.mark.parametrize(
    "args, message",
    [
        (["flutter", "--through-flaps", "--open-loop"], "--open-loop does not apply with --through-flaps"),
        (["flutter", "--through-flaps", "--method", "k"], "--method k does not apply with --through-flaps"),
        (["gust", "--saturation", "--profile", "turbulence"], "--profile turbulence does not apply"),
        (
            ["gust", "--saturation", "0:1"],
            "--saturation MAX_DEFLECTION = 0.0: must lie from 1e-09 to 1.570796327 rad",
        ),
        (
            ["gust", "--saturation", "0.1:1e308"],
            "--saturation MAX_RATE = 1e+308: must lie from 1e-09 to 10000 rad/s",
        ),
        (["gust", "--saturation", "1e309:1"], "MAX_DEFLECTION = inf: must lie"),
        (["gust", "--saturation", "a:b"], "expected MAX_DEFLECTION:MAX_RATE"),
        (["gust", "--through-flaps", "--flap", "flap2"], "--flap 'flap2': not a flap of the parameter set"),
        (["reversal", "--flap", "aileron", "--flap", "a:0:1:0.2"], "reversal takes one flap; got 2"),
        (["design", "--method", "lqg", "--through-flaps", "--flap", "a:0:7:0.2"], "leaves the wing"),
        (["flutter", "--through-flaps", "--flap", "a:0:3:0.2", "--flap", "b:2:4:0.2"], "overlap"),
    ],
)
def test_bad_flap_options_are_one_line(capsys, flap_file, args, message):
    status, out, err = run(capsys, *args, "--params", flap_file)
    assert status == 2 and out == "" and message in err and len(err.strip().splitlines()) == 1, err
