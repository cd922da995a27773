"""The paper's tip law and an LQG design flown through an outboard aileron and its servo on the Goland
wing: flutter with and without the servo's lag, the deflection, rate and hinge-moment budget against
airspeed, gust alleviation with saturation, and the aileron's reversal speed."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.actuation.allocation import flap_loop
from aeroflex.actuation.lattice import lattice_flutter
from aeroflex.actuation.limits import limited_response
from aeroflex.actuation.stability import loop_stability
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.analysis.pk import pk_flutter
from aeroflex.analysis.reversal import reversal
from aeroflex.design.checks import verify_design
from aeroflex.design.synthesis import Weights, design
from aeroflex.loads.cs25 import design_gust_velocity, true_gust_velocity
from aeroflex.loads.discrete import one_minus_cosine
from aeroflex.reporting.page import Page
from aeroflex.spanwise import Flap

TITLE = "Flaps and servos: the paper's law and an LQG design through an aileron"

LAW = dict(k1=3000.0, k2=3000.0)
"""The tip law of the gust page (N·s/m, N·m·s/rad)."""
AILERON = Flap(
    "aileron",
    4.5,
    6.096,
    0.25,
    max_deflection=np.radians(2.0),
    max_rate=np.radians(20.0),
    max_hinge_moment=200.0,
)
"""The outer quarter span, 25 % chord, its servo the assumed 30 Hz; its limits assumed: 2°, 20°/s, 200 N·m."""
SPEED_RANGE = (0.0, 300.0)
LOOP_RANGE = (30.0, 300.0)
"""m/s: the loops through the aileron, whose static allocation grows as 1/q towards zero airspeed."""
GRADIENT = 30.0
"""m: the 1-cosine gust's gradient H."""
GUST_SPEED = 120.0
LQG = dict(modes=2, airspeed=150.0, weights=Weights(sensor_noise=1.0))
"""The LQG design on the aileron's command: two in-vacuo modes at 150 m/s, above the open loop's flutter,
with a sensor noise of the tip response's size (a filter slow enough to leave the residual modes alone);
the aileron's limits are its budgets."""


def run(page: Page) -> None:
    cfg = page.config
    goland = preset("goland").replace(**LAW)
    page.config = dataclasses.replace(cfg, parameters=goland)
    model = Model.build(goland, cfg.order)
    page.text(
        f"The Goland wing under the paper's law (k1 = {LAW['k1']:g} N·s/m, k2 = {LAW['k2']:g} N·m·s/rad), its "
        "tip force and moment made by one aileron on the outer quarter span (25 % chord): each airspeed's static "
        "allocation, the least-squares inverse of the aileron's steady lift and moment, sends the command to a "
        "second-order servo; Theodorsen's flap loads (T-functions, Jones' lags) act on the wing. The servo's "
        "30 Hz and damping 0.7 and the limits (2°, 20°/s, 200 N·m) are assumed values. Beside the paper's law, an "
        "LQG design commands the aileron itself. This page uses the preset whatever the report's parameters."
    )
    lqg = design(model, "lqg", flaps=[AILERON], **LQG)
    laws = {"the paper's law": None, "LQG": lqg.controller}
    _flutter(page, model, laws)
    _design(page, model, lqg)
    _budget(page, model, laws)
    _gust(page, model, laws)
    _reversal(page, model)


def _below(found) -> str:
    """What the table says of the airspeeds below a loop's stable window."""
    if found.stable_from is None:
        return "unstable everywhere"
    if found.stable_from == found.airspeeds[0]:
        return "stable"
    if found.lower_edge_resolved:
        return "unstable"
    return f"not resolved (a mode at k = {found.windows[0].reduced_frequency:.2g})"


def _flutter(page: Page, model: Model, laws: dict) -> None:
    tip = flutter_analysis(model, SPEED_RANGE)
    rows = [
        {
            "loop": "open loop",
            "stable from (m/s)": 0.0,
            "state space (m/s)": flutter_analysis(model, SPEED_RANGE, closed_loop=False).speed,
            "p-k (m/s)": pk_flutter(model, SPEED_RANGE).speed,
        },
        {
            "loop": f"the paper's law on the tip force and moment ({tip.kind})",
            "stable from (m/s)": 0.0,
            "state space (m/s)": tip.speed,
            "p-k (m/s)": tip.speed if tip.kind == "divergence" else np.nan,  # static: C(0) = 1 exactly
        },
    ]
    figure, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained", sharey=True)
    for ax, (name, law) in zip(axes, laws.items()):
        for hertz in (5.0, 10.0, 30.0, 300.0):
            flap = dataclasses.replace(AILERON, servo_bandwidth=2 * np.pi * hertz)
            found = loop_stability(model, LOOP_RANGE, controller=law, flaps=[flap], exact=True)
            found.plot(ax, label=f"servo {hertz:g} Hz")
            rows.append(
                {
                    "loop": f"{name} through the aileron, servo {hertz:g} Hz",
                    "stable from (m/s)": found.stable_from if found.lower_edge_resolved else np.nan,
                    "state space (m/s)": found.speed,
                    "p-k (m/s)": found.exact_speed,
                    "below": _below(found),
                }
            )
        ax.set_yscale("symlog", linthresh=1.0)
        ax.set_title(name)
    rows += _lattice_rows(model)
    page.text(
        "One aileron cannot make the tip force and the moment apart, so it realizes the paper's law only in part; "
        "the servo's lag costs more margin as its bandwidth falls towards the flutter frequency (about 11 Hz). The "
        "allocation grows as 1/q: at low airspeed the law, measured at the tip and acting inboard of it, "
        "destabilizes a high mode (about 470 Hz at N = 8). That mode lies at k ≈ 90, far beyond where strip theory "
        "holds (k ≤ 3), and its edge is not converged in N (70.4, 72.9 and 69.7 m/s at N = 8, 12 and 16, where the "
        "unstable mode is at 416 000 rad/s): the table marks it not resolved and states no lower edge for it. The LQG design, which has the 30 Hz servo in its model, "
        "suppresses flutter far better; a faster servo than it was designed for passes that high mode, and at "
        "300 Hz either loop is unstable everywhere."
    )
    page.table(
        pd.DataFrame(rows),
        "flutter",
        "Where each loop is stable: from the lowest stable airspeed (the aileron's searched from 30 m/s; NaN: "
        "nowhere, or below it a mode the aerodynamics does not resolve, as the last column says) to its flutter speed, in the state space (Jones' lags) and by p-k with Theodorsen's exact C(k) (for the loops "
        "through the aileron each edge solved with the lag form made exact on the imaginary axis); under the "
        "doublet lattice, the aileron the rotation of its panels (p-k on the tabulated forces)",
        floatfmt=".5g",
    )
    page.figure(
        figure, "stability", "Spectral abscissa of the loops through the aileron, unstable airspeeds shaded"
    )


def _lattice_rows(model: Model) -> list[dict]:
    """The open wing and the paper's law through the aileron (30 Hz) under the doublet lattice: in the
    state space (the fitted forces) and by p-k (the tables)."""
    lattice = Model.build(model.parameters.replace(aerodynamics="dlm"), model.order)
    flap = dataclasses.replace(AILERON, max_deflection=None, max_rate=None, max_hinge_moment=None)
    through = loop_stability(lattice, LOOP_RANGE, flaps=[flap])
    return [
        {
            "loop": "open loop, doublet lattice",
            "stable from (m/s)": 0.0,
            "state space (m/s)": flutter_analysis(lattice, SPEED_RANGE, closed_loop=False).speed,
            "p-k (m/s)": pk_flutter(lattice, SPEED_RANGE).speed,
        },
        {
            "loop": "the paper's law through the aileron, servo 30 Hz, doublet lattice",
            "stable from (m/s)": through.stable_from,
            "state space (m/s)": through.speed,
            "p-k (m/s)": lattice_flutter(lattice, LOOP_RANGE, flaps=[flap]).speed,
        },
    ]


def _design(page: Page, model: Model, lqg) -> None:
    check = verify_design(lqg, model)
    page.text(
        f"The LQG design: {check.describe()}. Its weights are the wing's energy and the aileron's deflection and "
        "rate over their budgets (the limits); its Kalman filter hears the tip measurements with noise of the tip "
        "response's size. On the full models it stays stable, though residual modes lose damping:"
    )
    page.table(check.to_pandas(), "lqg_spillover", "The LQG design on full models at 150 m/s", floatfmt=".4g")
    page.table(
        check.budget,
        "lqg_budget",
        "What the LQG design demands of the aileron in the tuned design gusts at 150 m/s, linear: far beyond "
        "its limits, which the gust section below then imposes",
        floatfmt=".4g",
    )


def _gust_history(model: Model, airspeed: float):
    times = np.arange(0.0, 2 * GRADIENT / airspeed + 1.0, 5e-4)
    amplitude = true_gust_velocity(design_gust_velocity(GRADIENT, 0.0, 1.0), model)
    return times, one_minus_cosine(times, airspeed, GRADIENT, amplitude), amplitude


def _budget(page: Page, model: Model, laws: dict) -> None:
    rows = []
    for name, law in laws.items():
        for airspeed in (60.0, 80.0, 100.0, 120.0, 140.0):
            times, gust, _ = _gust_history(model, airspeed)
            loop = flap_loop(model, airspeed, controller=law, flaps=[AILERON])
            peaks = limited_response(loop, [AILERON], gust, times, limits=False).activity()
            peaks = peaks.set_index("quantity")["peak"]
            rows.append(
                {
                    "law": name,
                    "airspeed (m/s)": airspeed,
                    "deflection (deg)": np.degrees(peaks["deflection"]),
                    "rate (deg/s)": np.degrees(peaks["rate"]),
                    "hinge moment (N·m)": peaks["hinge_moment"],
                }
            )
    page.table(
        pd.DataFrame(rows),
        "budget",
        f"What each law demands of the aileron in the design 1-cosine gust (H = {GRADIENT:g} m, CS-25.341(a), sea "
        "level), without limits: peak deflection, rate and hinge moment",
        floatfmt=".4g",
    )


def _gust(page: Page, model: Model, laws: dict) -> None:
    times, gust, amplitude = _gust_history(model, GUST_SPEED)
    rows, limited = [], {}
    for name, law in laws.items():
        loop = flap_loop(model, GUST_SPEED, controller=law, flaps=[AILERON])
        limited[name], linear = (
            limited_response(loop, [AILERON], gust, times, limits=on) for on in (True, False)
        )
        for label, response in (("linear", linear), ("with the limits", limited[name])):
            rows.append({"response": f"{name}, {label}", "peak": _peak(response)})
    free = limited_response(
        flap_loop(model, GUST_SPEED, controller=preset("goland").controller, flaps=[AILERON]),
        [AILERON],
        gust,
        times,
        limits=False,
    )
    rows.insert(0, {"response": "open loop", "peak": _peak(free)})
    table = pd.DataFrame(rows).rename(columns={"peak": "peak root bending moment (N·m)"})
    table["alleviation"] = 1 - table.iloc[:, 1] / _peak(free)
    page.table(
        table,
        "gust",
        f"Design 1-cosine gust of {amplitude:.3g} m/s at {GUST_SPEED:g} m/s: the alleviation with and without the limits",
        floatfmt=".4g",
    )
    for name, response in limited.items():
        stem = "limits" if name == "the paper's law" else "lqg_limits"
        page.table(
            response.activity(), stem, f"{name}: when and how long each limit acted (s)", floatfmt=".4g"
        )
    figure, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ax, (name, response) in zip(axes, limited.items()):
        response.plot(ax)
        ax.set_title(name)
    page.figure(figure, "aileron", "The aileron's command and deflection in the gust, its limits dashed")


def _peak(response) -> float:
    return float(np.abs(response.outputs["root_bending_moment"]).max())


def _reversal(page: Page, model: Model) -> None:
    found = reversal(model, AILERON, SPEED_RANGE)
    lattice = reversal(
        Model.build(model.parameters.replace(aerodynamics="dlm"), model.order), AILERON, SPEED_RANGE
    )
    figure, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    found.plot(ax, label="strip theory")
    lattice.plot(ax, label="vortex lattice, the aileron's panels turned")
    page.figure(
        figure,
        "reversal",
        f"The aileron's static effectiveness: it reverses at {found.speed:.5g} m/s by strip theory and at "
        f"{lattice.speed:.5g} m/s by the vortex lattice ({lattice.method.split('; ')[1]})",
    )
