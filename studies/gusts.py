"""Gust and turbulence loads (CS-25.341) on the Goland wing and the paper's wing, open loop against the
PD tip law: tuned 1-cosine gusts, von Kármán turbulence, and what the law takes off."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.loads.alleviation import alleviation_table
from aeroflex.loads.discrete import tuned_gust
from aeroflex.loads.plant import OUTPUT_COLUMNS, gust_loop
from aeroflex.loads.turbulence import turbulence
from aeroflex.parameters import Controller
from aeroflex.plotting.loads import gust_history_plot, load_psd_plot, tuned_search_plot
from aeroflex.reporting.page import Page

TITLE = "Gusts and turbulence: loads, and what the tip law takes off"

GOLAND_LAW = Controller(k1=3000.0, k2=3000.0, eps1=0.0, eps2=0.0)
"""Tip-rate feedback on the Goland wing (the gains of the Goland page's flutter-suppression map)."""
GOLAND_SPEED = 120.0
"""m/s: 0.88 of the open-loop flutter speed, where the time histories and PSDs are drawn."""


def run(page: Page) -> None:
    cfg = page.config
    goland = dataclasses.replace(preset("goland"), controller=GOLAND_LAW)
    page.config = dataclasses.replace(cfg, parameters=goland)
    model = Model.build(goland, cfg.order)
    gradients = 6 if cfg.quick else 20
    page.text(
        "Discrete gusts after CS-25.341(a): 1-cosine profiles w_g = (U_ds/2)(1 − cos(πx/H)) over 2H of "
        "penetration, H from 9 to 107 m, U_ds = U_ref F_g (H/107 m)^(1/6) with U_ref = 17.07 m/s EAS at sea "
        f"level and F_g = 1; the tuned search takes {gradients} gradients. Continuous turbulence after "
        "CS-25.341(b): the von Kármán spectrum, L = 762 m, U_σ = 27.43 m/s TAS at sea level. The gust enters "
        "through Küssner's function (Jones' two lags); the root loads are by force summation. Loads are "
        "increments from level flight.\n\n"
        f"The Goland wing (Theodorsen's loads, ρ = 1.225 kg/m³) flies at {GOLAND_SPEED:g} m/s, below its "
        f"flutter speed, open loop and with the tip-rate law k1 = {GOLAND_LAW.k1:g} N·s/m, "
        f"k2 = {GOLAND_LAW.k2:g} N·m·s/rad. This page uses that preset and law whatever the report's parameters; "
        "its last table repeats the comparison on the report's own parameter set."
    )
    _histories(page, model, gradients)
    _turbulence(page, model)
    _alleviation(page, model, [60.0, 90.0, 120.0], gradients, "goland", "the Goland wing")
    report_model = Model.build(cfg.parameters, cfg.order)
    u_ref = cfg.parameters.aero.U_ref
    _alleviation(page, report_model, [0.5 * u_ref, u_ref], gradients, "report", f"{cfg.parameters.name}")
    page.text(f"> The last table uses the report's parameter set: {cfg.parameters.note()}")
    _routes(page, goland)


def _histories(page: Page, model: Model, gradients: int) -> None:
    runs = [
        tuned_gust(model, airspeed=GOLAND_SPEED, gradients=gradients, closed_loop=c) for c in (False, True)
    ]
    plot = gust_history_plot([r.history for r in runs])
    plot.figure.suptitle(f"Critical 1-cosine gust for the root bending moment, U = {GOLAND_SPEED:g} m/s")
    page.figure(plot.figure, "tuned", "Tuned gust: gust velocity and root loads, open and closed loop")
    rows = []
    for loop, result in zip(("open", "closed"), runs):
        critical = result.critical()
        rows += [
            {"loop": loop, "output": o, "tuned gradient (m)": h, "peak": p}
            for o, h, p in zip(critical.output, critical.gradient, critical.peak)
        ]
    page.table(pd.DataFrame(rows), "tuned", "Tuned gradient and peak of each output (SI)", floatfmt=".5g")
    fig = tuned_search_plot(runs).figure
    page.figure(fig, "search", "Peak root bending moment against the gust gradient")


def _turbulence(page: Page, model: Model) -> None:
    runs = [turbulence(model, airspeed=GOLAND_SPEED, closed_loop=c) for c in (False, True)]
    exact = [turbulence(model, airspeed=GOLAND_SPEED, closed_loop=c, exact=True) for c in (False, True)]
    plot = load_psd_plot(runs)
    plot.figure.suptitle(f"Von Kármán turbulence, U_σ = 27.43 m/s, U = {GOLAND_SPEED:g} m/s")
    page.figure(plot.figure, "psd", "PSD of the root bending moment and torque in von Kármán turbulence")
    frames = [
        r.to_pandas().assign(loop=loop, A_bar_exact=e.a_bar)
        for loop, r, e in zip(("open", "closed"), runs, exact)
    ]
    table = pd.concat(frames)[["loop", "output", "A_bar", "N0", "design_load", "A_bar_exact"]]
    page.table(
        table,
        "turbulence",
        "Ā (per m/s), N₀ (Hz) and design load U_σ Ā of each output (lag states), and Ā with the exact "
        "C(k) and Sears' function in the frequency domain",
        floatfmt=".5g",
    )


def _alleviation(page: Page, model: Model, airspeeds, gradients: int, stem: str, name: str) -> None:
    table = alleviation_table(model, airspeeds, gradients=gradients)
    page.table(
        table,
        f"alleviation_{stem}",
        f"What the law takes off, {name}: tuned-gust peaks and turbulence Ā of the root loads, open and "
        "closed loop, alleviation in %, and the peak tip effort (N, N·m)",
        floatfmt=".4g",
    )


def _routes(page: Page, params) -> None:
    omega = np.array([0.0, 50.0, 100.0])
    rows = []
    for order in (4, 6, 8, 12):
        model = Model.build(params, order)
        responses = [
            gust_loop(model, GOLAND_SPEED, closed_loop=False, route=r)
            .frequency_response(omega)
            .complex[:3, 0]
            for r in ("force-summation", "mode-displacement")
        ]
        gap = np.abs(responses[0] - responses[1]) / np.abs(responses[0])
        rows.append({"N": order} | {f"{o} gap": g for o, g in zip(OUTPUT_COLUMNS[:3], gap.max(axis=1))})
    page.text(
        "## Two routes to the root loads\n\nForce summation (aerodynamic and tip loads minus inertia, summed "
        "over the span) against mode displacement (EI ω_yy(0), −EI ω_yyy(0), GJ φ_y(0)): the largest relative "
        "gap of the gust frequency responses at ω = 0, 50 and 100 rad/s, open loop. They converge to each "
        "other as N grows; force summation matches the closed-form static aeroelastic loads to round-off "
        "at every N (tests/test_loads.py)."
    )
    page.table(
        pd.DataFrame(rows),
        "routes",
        "Relative gap between the two load routes",
        floatfmt=("g", ".2e", ".2e", ".2e"),
    )
