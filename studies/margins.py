"""Gain, phase and disk margins of the two tip loops against airspeed."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from aeroflex import Model
from aeroflex.analysis.margins import margins_table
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
    fig, axes = plt.subplots(1, 3, figsize=(16, 4))
    u = table["airspeed"]
    axes[0].plot(u, table["L_phase_margin_deg"], "o-", label="L loop (k1)")
    axes[0].plot(
        u,
        np.where(np.isfinite(table["M_phase_margin_deg"]), table["M_phase_margin_deg"], np.nan),
        "s-",
        label="M loop (k2)",
    )
    axes[0].set(ylabel="phase margin (deg)", title="Phase margin")
    axes[1].plot(u, table["spectral_abscissa"], "o-")
    axes[1].set(ylabel="spectral abscissa (1/s)", title="Spectral abscissa")
    axes[2].plot(u, table["min_damping_ratio"], "o-", label="min damping ratio")
    axes[2].plot(u, table["disk_margin"], "s-", label="disk margin")
    axes[2].set(title="Minimum damping ratio and disk margin")
    for ax in axes:
        ax.set_xlabel("airspeed U (m/s)")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    axes[2].legend()
    fig.tight_layout()
    page.figure(fig, "plot", "Margins, spectral abscissa and damping against airspeed")
