"""Gain, phase and disk margins of the two tip loops against airspeed."""

from __future__ import annotations

import numpy as np

from aeroflex import Model
from aeroflex.analysis.margins import margins_table
from aeroflex.plotting.margins import margins_plot
from aeroflex.reporting.page import Page

TITLE = "Margins against airspeed"


def run(page: Page) -> None:
    cfg = page.config
    model = Model.build(cfg.parameters, cfg.order)
    airspeeds = cfg.parameters.aero.U_ref * np.linspace(0.0, 4.0, 3 if cfg.quick else 9)
    table = margins_table(model, airspeeds, disk=not cfg.quick)
    page.text(
        "Each loop is broken at the plant input with the other closed. `*_wcg` is the gain-crossover "
        "frequency (where the phase margin is read), `*_wcp` the phase-crossover frequency (gain margin), "
        "rad/s. `inf`: no crossover; `NaN`: undefined. The disk margin is the balanced (skew 0) margin of "
        "both loops perturbed at once."
        + (" (Disk margin skipped in the quick configuration.)" if cfg.quick else "")
    )
    page.table(table, "table", "Margins against airspeed", floatfmt=".5g")
    fig = margins_plot(table).figure
    page.figure(fig, "plot", "Margins, spectral abscissa and damping against airspeed")
