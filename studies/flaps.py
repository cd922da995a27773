"""The paper's tip law flown through an outboard aileron and its servo on the Goland wing: flutter with
and without the servo's lag, the deflection, rate and hinge-moment budget against airspeed, gust
alleviation with saturation, and the aileron's reversal speed."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.actuation.allocation import flap_loop, loop_flutter_speed
from aeroflex.actuation.limits import limited_response
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.analysis.reversal import reversal
from aeroflex.loads.cs25 import design_gust_velocity, true_gust_velocity
from aeroflex.loads.discrete import one_minus_cosine
from aeroflex.reporting.page import Page
from aeroflex.spanwise import Flap

TITLE = "Flaps and servos: the paper's law through an aileron"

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
        "30 Hz and damping 0.7 and the limits (2°, 20°/s, 200 N·m) are assumed values. This page uses the preset "
        "whatever the report's parameters."
    )
    _flutter(page, model)
    _budget(page, model)
    _gust(page, model)
    _reversal(page, model)


def _flutter(page: Page, model: Model) -> None:
    rows = [
        {
            "loop": "open loop",
            "flutter speed (m/s)": flutter_analysis(model, SPEED_RANGE, closed_loop=False).speed,
        },
        {
            "loop": "the tip law (tip force and moment)",
            "flutter speed (m/s)": flutter_analysis(model, SPEED_RANGE).speed,
        },
    ]
    for hertz in (5.0, 10.0, 30.0, 300.0):
        flap = dataclasses.replace(AILERON, servo_bandwidth=2 * np.pi * hertz)
        speed = loop_flutter_speed(model, LOOP_RANGE, flaps=[flap])
        rows.append({"loop": f"through the aileron, servo {hertz:g} Hz", "flutter speed (m/s)": speed})
    page.text(
        "One aileron cannot make the tip force and the moment apart, so it realizes the law only in part; the "
        "servo's lag costs more margin as its bandwidth falls towards the flutter frequency (about 11 Hz)."
    )
    page.table(
        pd.DataFrame(rows),
        "flutter",
        "Flutter speed of each loop (the aileron's searched from 30 m/s; NaN: unstable already there)",
        floatfmt=".5g",
    )


def _gust_history(model: Model, airspeed: float):
    times = np.arange(0.0, 2 * GRADIENT / airspeed + 1.0, 5e-4)
    amplitude = true_gust_velocity(design_gust_velocity(GRADIENT, 0.0, 1.0), model)
    return times, one_minus_cosine(times, airspeed, GRADIENT, amplitude), amplitude


def _budget(page: Page, model: Model) -> None:
    rows = []
    for airspeed in (60.0, 80.0, 100.0, 120.0, 140.0):
        times, gust, _ = _gust_history(model, airspeed)
        linear = limited_response(
            flap_loop(model, airspeed, flaps=[AILERON]), [AILERON], gust, times, limits=False
        )
        peaks = linear.activity().set_index("quantity")["peak"]
        rows.append(
            {
                "airspeed (m/s)": airspeed,
                "deflection (deg)": np.degrees(peaks["deflection"]),
                "rate (deg/s)": np.degrees(peaks["rate"]),
                "hinge moment (N·m)": peaks["hinge_moment"],
            }
        )
    page.table(
        pd.DataFrame(rows),
        "budget",
        f"What the law demands of the aileron in the design 1-cosine gust (H = {GRADIENT:g} m, CS-25.341(a), sea "
        "level), without limits: peak deflection, rate and hinge moment",
        floatfmt=".4g",
    )


def _gust(page: Page, model: Model) -> None:
    times, gust, amplitude = _gust_history(model, GUST_SPEED)
    loop = flap_loop(model, GUST_SPEED, flaps=[AILERON])
    limited, linear = (limited_response(loop, [AILERON], gust, times, limits=on) for on in (True, False))
    open_loop = flap_loop(model, GUST_SPEED, flaps=[AILERON], controller=preset("goland").controller)
    free = limited_response(open_loop, [AILERON], gust, times, limits=False)
    peak = {
        name: float(np.abs(r.outputs["root_bending_moment"]).max())
        for name, r in (("open loop", free), ("linear loop", linear), ("with the limits", limited))
    }
    rows = [
        {
            "response": name,
            "peak root bending moment (N·m)": value,
            "alleviation": 1 - value / peak["open loop"],
        }
        for name, value in peak.items()
    ]
    page.table(
        pd.DataFrame(rows),
        "gust",
        f"Design 1-cosine gust of {amplitude:.3g} m/s at {GUST_SPEED:g} m/s: the alleviation with and without the limits",
        floatfmt=".4g",
    )
    page.table(limited.activity(), "limits", "When and how long each limit acted (s)", floatfmt=".4g")
    figure, ax = plt.subplots(figsize=(8, 4), layout="constrained")
    limited.plot(ax)
    page.figure(figure, "aileron", "The aileron's command and deflection in the gust, its limits dashed")


def _reversal(page: Page, model: Model) -> None:
    found = reversal(model, AILERON, SPEED_RANGE)
    figure, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    found.plot(ax)
    page.figure(
        figure, "reversal", f"The aileron's static effectiveness: it reverses at {found.speed:.5g} m/s"
    )
