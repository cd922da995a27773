"""The paper's simulations (its Figures 1–3): open- and closed-loop responses over span and time,
and the tip control effort, from a documented initial condition."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aeroflex import Model
from aeroflex.analysis.simulate import response, static_state
from aeroflex.plotting.responses import effort_plot, energy_plot, field_map_plot
from aeroflex.reporting.page import Page

TITLE = "Paper simulations: open and closed loop"

TIP_FORCE, TIP_MOMENT = 1.0e4, 5.0e3
"""Static tip loads of the initial condition: N and N·m."""


def simulate(model: Model, duration: float, samples: int) -> dict:
    """Open- and closed-loop responses from the released static deflection, and the tip effort."""
    x0 = static_state(model, TIP_FORCE, TIP_MOMENT, airspeed=0.0)
    times = np.linspace(0.0, duration, samples)
    out = {"times": times, "x0": x0}
    for loop in ("open", "closed"):
        result = response(model, x0, times, closed_loop=loop == "closed")
        out[loop] = result.states.T
        out[f"{loop}_response"] = result
    out["effort"] = result.inputs  # [L_tip, M_tip](t) of the closed loop
    return out


def run(page: Page) -> None:
    cfg = page.config
    model = Model.build(cfg.parameters, cfg.order)
    duration = 4.0 if cfg.quick else 10.0
    sim = simulate(model, duration, 201 if cfg.quick else 1001)
    t = sim["times"]
    c = cfg.parameters.controller
    page.text(
        f"Initial condition: the wing at rest in its static deflection under a tip force of {TIP_FORCE:g} N "
        f"and a tip moment of {TIP_MOMENT:g} N·m (computed without aerodynamics), released at t = 0; this "
        "state lies in the domain of the operator. The paper gives no initial condition. Airspeed: "
        f"U_ref = {cfg.parameters.aero.U_ref:g} m/s. Closed loop: k1 = {c.k1:g}, k2 = {c.k2:g}, "
        f"ε1 = {c.eps1:g}, ε2 = {c.eps2:g}. Time responses by the exact matrix exponential."
    )
    fig, axes = plt.subplots(2, 2, figsize=(13, 8), sharex=True, layout="constrained")
    for row, loop in enumerate(("open", "closed")):
        field_map_plot(model, sim[f"{loop}_response"], axes[row], title=f"{loop} loop: ")
    page.figure(
        fig, "fields", "Bending and twist over span and time, open loop (top) and closed loop (bottom)"
    )
    plot = effort_plot(sim["closed_response"])
    page.figure(plot.figure, "effort", "Tip control effort of the closed loop (the paper's Figure 3)")
    responses = [sim["open_response"], sim["closed_response"]]
    plot = energy_plot(model, responses, labels=["open loop", "closed loop"])
    plot.axes[0, 0].set_title("Energy of the paper")
    page.figure(plot.figure, "energy", "Energy E(t)/E(0), open and closed loop")
    energy = {loop: model.energy(sim[loop]) for loop in ("open", "closed")}
    picks = np.searchsorted(t, [0.0, 1.0, 2.0, duration])
    page.table(
        pd.DataFrame(
            {
                "t (s)": t[picks],
                "E_open / E(0)": energy["open"][picks] / energy["open"][0],
                "E_closed / E(0)": energy["closed"][picks] / energy["closed"][0],
                "max |L_tip| so far (N)": [np.abs(sim["effort"][0][: i + 1]).max() for i in picks],
                "max |M_tip| so far (N·m)": [np.abs(sim["effort"][1][: i + 1]).max() for i in picks],
            }
        ),
        "energy",
        "Energy and peak effort at a few times",
    )
