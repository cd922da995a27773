"""A wing whose sections vary along the span, with an engine on it: the `tapered` preset against its
uniform equivalent (every table at its span average, the engine kept), and the basis each needs."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.analysis.pk import pk_flutter
from aeroflex.loads.discrete import tuned_gust
from aeroflex.loads.plant import LOADS
from aeroflex.reporting.page import Page

TITLE = "A tapered wing with an engine against its uniform equivalent"

SPEED_RANGE = (0.0, 400.0)
"""m/s: the flutter searches."""
GUST_SPEED = 120.0
"""m/s: the tuned gusts, below both wings' flutter speeds."""
ORDERS = (4, 8, 16)
"""The orders of the convergence table."""


def run(page: Page) -> None:
    cfg = page.config
    tapered = preset("tapered")
    uniform = tapered.span_averaged()
    page.config = dataclasses.replace(cfg, parameters=tapered)
    page.text(
        "The `tapered` preset is the Goland wing tapered linearly to half its root chord, stiffness and mass "
        "per length, with a 40 kg engine at 35 % span (assumed values, docs/model.md). Its uniform equivalent "
        "has every table at its span average and the same engine. Theodorsen's loads at sea level: on the "
        "tapered wing section by section, tabulated over k, in the state space by their rational fit; on the "
        "uniform one by Jones' lags. This page uses the preset whatever the report's parameters."
    )
    models = {
        "tapered": Model.build(tapered, cfg.order),
        "uniform equivalent": Model.build(uniform, cfg.order),
    }
    _convergence(page, tapered)
    _modes(page, models)
    _flutter(page, models)
    _gusts(page, models, 6 if cfg.quick else 20)


def _convergence(page: Page, tapered) -> None:
    reference = Model.build(tapered, 24).frequencies[:6]
    rows = []
    for basis in ("legendre", "elements"):
        for order in ORDERS:
            model = Model.build(tapered.replace(basis=basis), order)
            found = model.frequencies[:6]
            rows.append(
                {
                    "basis": basis,
                    "order N": order,
                    "functions per field": model.basis_size,
                    "largest error, first six frequencies": float(np.abs(found / reference - 1).max()),
                }
            )
    page.text(
        "The engine puts a jump in the shear force at 35 % span: a polynomial over the whole span converges "
        "there only algebraically, elements joined at the engine exponentially (the reference: elements of "
        "order 24). The preset uses the elements."
    )
    page.table(
        pd.DataFrame(rows),
        "convergence",
        "In-vacuo frequencies against the order and the basis",
        floatfmt=".3g",
    )


def _modes(page: Page, models: dict) -> None:
    rows = []
    for name, model in models.items():
        for label, frequency in zip(model.mode_labels[:6], model.frequencies[:6]):
            rows.append({"wing": name, "mode": label, "frequency (rad/s)": frequency})
    table = pd.DataFrame(rows).pivot(index="mode", columns="wing", values="frequency (rad/s)")
    table = table.reindex(models["tapered"].mode_labels[:6])
    page.table(table.reset_index(), "modes", "In-vacuo frequencies (rad/s)", floatfmt=".5g")


def _flutter(page: Page, models: dict) -> None:
    figure, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    rows = []
    for column, (name, model) in enumerate(models.items()):
        pk = pk_flutter(model, (5.0, SPEED_RANGE[1]))
        pk.plot(axes[:, column], title=name)
        state_space = flutter_analysis(model, SPEED_RANGE)
        for method, result in (("p-k (exact loads)", pk), ("state space", state_space)):
            rows.append(
                {
                    "wing": name,
                    "method": method,
                    "flutter speed (m/s)": result.speed,
                    "frequency (rad/s)": result.frequency,
                }
            )
    page.figure(figure, "vgf", "V-g-f: the tapered wing (left) and its uniform equivalent (right)")
    page.table(pd.DataFrame(rows), "flutter", "Flutter by p-k and by the state space", floatfmt=".5g")


def _gusts(page: Page, models: dict, gradients: int) -> None:
    rows = []
    for name, model in models.items():
        found = tuned_gust(model, airspeed=GUST_SPEED, gradients=gradients, closed_loop=False).critical()
        found = found[found["output"].isin(LOADS)]
        rows += [{"wing": name, **row} for row in found.to_dict("records")]
    page.table(
        pd.DataFrame(rows),
        "gusts",
        f"Tuned 1-cosine gusts (CS-25.341(a), {gradients} gradients) at {GUST_SPEED:g} m/s, open loop: the root "
        "loads' peaks and the gradients that give them",
        floatfmt=".5g",
    )
