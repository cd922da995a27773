"""Spectrum: open and closed loop, the Kelvin–Voigt accumulation, convergence in N, modal reduction."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from aeroflex import Model, convergence_table, spectrum_of
from aeroflex.analysis.spectrum import kelvin_voigt_cutoff, modal_convergence, order_convergence
from aeroflex.reporting.page import Page

TITLE = "Spectrum, convergence and modal reduction"


def run(page: Page) -> None:
    cfg = page.config
    p = cfg.parameters
    model = Model.build(p, cfg.order)
    cutoff = kelvin_voigt_cutoff(p)
    opened, closed = spectrum_of(model, closed_loop=False), spectrum_of(model)
    fine = spectrum_of(Model.build(p, 3 * cfg.order))
    plot = fine.plot(color="0.7", marker=".", mfc=None, ms=4, title="Eigenvalues at U_ref")
    opened.plot(plot.axes[0, 0])
    closed.plot(plot.axes[0, 0])
    fig = plot.figure
    page.figure(
        fig, "eigenvalues", "Open- and closed-loop eigenvalues; grey: a finer basis shows the accumulation"
    )
    shown = pd.concat([opened.to_pandas().assign(loop="open"), closed.to_pandas().assign(loop="closed")])
    shown = shown[shown["real"] > cutoff]
    page.table(
        shown[["loop", "real", "imag", "frequency", "damping_ratio"]],
        "eigenvalues",
        "Converged eigenvalues right of −1/(2η) (1/s, rad/s)",
    )
    table = convergence_table(p, cfg.order)
    page.table(
        pd.DataFrame(
            {
                "eigenvalue at N": table["eigenvalue_N"].map(lambda z: f"{z:.10g}"),
                "eigenvalue at 2N": table["eigenvalue_2N"].map(lambda z: f"{z:.10g}"),
                "estimated relative error": table["relative_error"],
            }
        ),
        "convergence",
        f"Closed-loop eigenvalues at N = {cfg.order} and 2N",
        floatfmt=".2e",
    )
    orders = list(range(2, 11 if cfg.quick else 15))
    in_order = order_convergence(p, orders, reference=32)
    modes = list(range(2, 4 * cfg.order // 2 + 1, 2))
    full = Model.build(p, max(cfg.order, 12))
    reduced = modal_convergence(full, modes)
    modal = reduced.errors.tolist()
    fig, (ax_n, ax_r) = plt.subplots(1, 2, figsize=(12, 4), layout="constrained")
    in_order.plot(ax_n, title="Convergence in N (against N = 32): exponential")
    reduced.plot(ax_r, title=f"Modal reduction of the N = {full.order} model", marker="s", color="tab:orange")
    page.figure(
        fig, "convergence", "Error of the eigenvalues right of −1/(2η): Galerkin order and modal reduction"
    )
    page.table(
        pd.DataFrame({"modes r": modes, "states": [2 * r for r in modes], "max relative error": modal}),
        "modal_reduction",
        "Modal reduction against the full model",
        floatfmt=".2e",
    )
