"""Gain design: the spectral abscissa over (k1, k2) at U_ref and at a higher airspeed, and the gains
that maximise the decay rate under a bound on the tip effort."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aeroflex import Model
from aeroflex.analysis.simulate import peak_effort, static_state
from aeroflex.analysis.sweep import abscissa_map
from aeroflex.reporting.page import Page
from aeroflex.studies.simulation import TIP_FORCE, TIP_MOMENT

TITLE = "Gain design under a tip-effort bound"

HIGH_SPEED_RATIO = 2.0
EFFORT_FACTOR = 2.0
"""Effort bound: peak |L_tip| and |M_tip| at most this many times those of the paper's gains."""


def _peaks(model: Model, k1: float, k2: float) -> np.ndarray:
    """Peak |L_tip| (N) and |M_tip| (N·m) over 3 s from the released static deflection of the
    simulation study."""
    controller = dataclasses.replace(model.parameters.controller, k1=k1, k2=k2)
    x0 = static_state(model, TIP_FORCE, TIP_MOMENT, airspeed=0.0)
    return peak_effort(model, x0, np.linspace(0.0, 3.0, 601), controller)


def run(page: Page) -> None:
    cfg = page.config
    p = cfg.parameters
    ctrl, scale = p.controller, p.controller.scales()
    model = Model.build(p, cfg.order)
    n = 15 if cfg.quick else 41
    k1 = np.linspace(0.0, 4 * scale.k1, n)
    k2 = np.linspace(0.0, 4 * scale.k2, n)
    g1, g2 = np.meshgrid(k1, k2, indexing="ij")
    speeds = p.aero.U_ref * np.array([1.0, HIGH_SPEED_RATIO])
    maps = {u: abscissa_map(model, airspeed=u, k1=g1, k2=g2) for u in speeds}
    coarse = slice(None, None, 4 if not cfg.quick else 2)
    c1, c2 = k1[coarse], k2[coarse]
    efforts = np.array([[_peaks(model, a, b) for b in c2] for a in c1])
    limit = EFFORT_FACTOR * _peaks(model, ctrl.k1, ctrl.k2)
    allowed = np.all(efforts <= limit, axis=-1)
    abscissa = maps[speeds[0]].abscissa[coarse, coarse]
    best = np.unravel_index(np.argmin(np.where(allowed, abscissa, np.inf)), abscissa.shape)
    fig, axes = plt.subplots(1, 2, figsize=(13, 5), layout="constrained")
    m1, m2 = np.meshgrid(c1, c2, indexing="ij")
    for ax, (u, found) in zip(axes, maps.items()):
        found.plot(ax)
        ax.contour(m1, m2, allowed.astype(float), levels=[0.5], colors="tab:red", linewidths=1.2)
        ax.plot(ctrl.k1, ctrl.k2, "r*", ms=12, label="paper's gains")
        ax.plot(c1[best[0]], c2[best[1]], "wo", ms=8, mfc="none", mew=2, label="best under the effort bound")
        ax.set_title(f"Spectral abscissa at U = {u:g} m/s")
        ax.legend(fontsize=8, loc="upper right")
    page.figure(
        fig,
        "maps",
        "Spectral abscissa over the gains (white line: its zero, where it crosses); red line: the effort bound",
    )
    rows = []
    for label, a, b in (("paper", ctrl.k1, ctrl.k2), ("best under the bound", c1[best[0]], c2[best[1]])):
        sa = abscissa_map(model, airspeed=speeds, k1=a, k2=b).abscissa
        peaks = _peaks(model, a, b)
        rows.append(
            {
                "gains": label,
                "k1": a,
                "k2": b,
                "abscissa at U_ref (1/s)": sa[0],
                f"abscissa at {HIGH_SPEED_RATIO:g} U_ref (1/s)": sa[1],
                "energy decay rate at U_ref (1/s)": -2 * sa[0],
                "peak |L_tip| (N)": peaks[0],
                "peak |M_tip| (N·m)": peaks[1],
            }
        )
    page.text(
        f"The effort bound: peak |L_tip| ≤ {limit[0]:.4g} N and peak |M_tip| ≤ {limit[1]:.4g} N·m "
        f"({EFFORT_FACTOR:g} times the peaks of the paper's gains) over 3 s from the released static deflection "
        "of the simulation study. The search runs on the coarse grid where the effort is simulated."
    )
    page.table(pd.DataFrame(rows), "best", "The paper's gains against the best gains under the effort bound")
