"""Three-dimensional unsteady aerodynamics: the doublet-lattice method against strip theory on the Goland
and HALE wings, flutter by p-k and by the state space of the rational fit, and the fit itself."""

from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.aero.dlm import Planform, panel_grid
from aeroflex.aero.sections import section_loads, span_load
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.analysis.pk import dlm_aerodynamics, pk_flutter
from aeroflex.reporting.page import Page

TITLE = "Doublet-lattice aerodynamics: Goland and HALE"

WINGS = {
    "goland": dict(speed_range=(0.0, 300.0), panels=(8, 16)),
    "hale": dict(speed_range=(0.0, 60.0), panels=(4, 32)),
}
"""Each wing's flutter search range (m/s) and lattice (chordwise × spanwise per half): the HALE wing's
panels are as wide as its chord is long, 16 m over 32."""

DENSITY = {"goland": [(4, 8), (6, 12), (8, 16)], "hale": [(4, 16), (4, 32)]}
"""The lattices of the panel-density study."""


def run(page: Page) -> None:
    cfg = page.config
    page.text(
        "Strip theory treats each section as part of an infinite wing; the doublet-lattice method (panelaero, "
        "as NASTRAN's SOL 145 uses it) lets the air flow round the tip. The Goland wing (aspect ratio 3.3 per "
        "side) and the HALE wing of Patil, Hodges & Cesnik (32 per side) at their presets' air density; the "
        "state space runs on Roger's rational fit of the lattice's forces (4 lags, docs/aerodynamics.md). "
        "This page uses the presets whatever the report's parameters."
    )
    models = {}
    rows = []
    for name, setup in WINGS.items():
        chordwise, spanwise = setup["panels"]
        params = preset(name)
        strip = Model.build(params, cfg.order)
        lattice = Model.build(
            params.replace(aerodynamics="dlm", panels_chordwise=chordwise, panels_spanwise=spanwise),
            cfg.order,
        )
        models[name] = (strip, lattice)
        rows += _flutter_rows(name, strip, lattice, setup["speed_range"])
    page.config = dataclasses.replace(cfg, parameters=models["goland"][1].parameters)
    page.table(
        pd.DataFrame(rows), "flutter", "Flutter by strip theory and by the doublet lattice", floatfmt=".5g"
    )
    _vgf(page, models["goland"], WINGS["goland"]["speed_range"])
    _density(page, models, cfg.quick)
    _span_loads(page)
    _section_loads(page)
    _fit(page, models["goland"][1])
    _fit_by_mach(page)


def _flutter_rows(name: str, strip: Model, lattice: Model, speed_range) -> list[dict]:
    results = {
        "strip theory, p-k": flutter_analysis(strip, speed_range, method="pk"),
        "doublet lattice, p-k": flutter_analysis(lattice, speed_range, method="pk"),
        "doublet lattice, state space (rational fit)": flutter_analysis(lattice, speed_range),
    }
    base = results["strip theory, p-k"].speed
    return [
        {
            "wing": name,
            "method": method,
            "flutter speed (m/s)": r.speed,
            "frequency (rad/s)": r.frequency,
            "against strip p-k": r.speed / base - 1,
        }
        for method, r in results.items()
    ]


def _vgf(page: Page, models: tuple[Model, Model], speed_range) -> None:
    figure, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for column, (model, label) in enumerate(zip(models, ("strip theory", "doublet lattice"))):
        pk_flutter(model, (5.0, speed_range[1])).plot(axes[:, column], title=f"Goland, {label}")
    page.figure(
        figure, "vgf", "V-g-f of the Goland wing: strip theory (left) and the doublet lattice (right)"
    )


def _density(page: Page, models: dict, quick: bool) -> None:
    rows = []
    for name, lattices in DENSITY.items():
        strip, lattice = models[name]
        speed_range = WINGS[name]["speed_range"]
        for chordwise, spanwise in lattices[-2:] if quick else lattices:
            aero = dlm_aerodynamics(lattice, chordwise=chordwise, spanwise=spanwise)
            rows.append(
                {
                    "wing": name,
                    "panels per half": f"{chordwise} x {spanwise}",
                    "flutter speed (m/s)": pk_flutter(aero, speed_range).speed,
                }
            )
    page.text(
        "The Goland wing's flutter speed rises with the panels towards the three-dimensional answers and the "
        "state space of the fit follows p-k to 0.1 %. The HALE wing's lattice is far from converged on 32 "
        "spanwise panels: refined (4 x 64: 30.4 m/s, 8 x 64: 31.5 m/s, read linearly; docs/aerodynamics.md) it rises "
        "towards strip theory's 32.5 m/s, as a wing of aspect ratio 32 should."
    )
    page.table(
        pd.DataFrame(rows),
        "density",
        "p-k flutter speed against panel density (docs/aerodynamics.md: the finer lattices)",
        floatfmt=".5g",
    )


def _span_loads(page: Page) -> None:
    figure, ax = plt.subplots(figsize=(7, 4))
    for name, setup in WINGS.items():
        params = preset(name)
        planform = Planform.trapezoid(params.wing.l, params.aero.chord, params.aero.chord)
        load = span_load(panel_grid(planform, *setup["panels"]), strip_slope=params.aero.lift_slope)
        load.plot(ax, label=f"{name}: C_Lα = {load.lift_slope:.3f}/rad")
    page.figure(
        figure, "span", "Steady section lift slope along the span: the tip loss against strip theory's 2π"
    )


SECTION_WING = dict(half_span=8.0, panels=(8, 32), elastic_axis=-0.2)
"""The wing of the section-load figure: chord 1 m, aspect ratio 16, panels a quarter chord wide."""


def _section_loads(page: Page) -> None:
    ks = np.concatenate([[0.0], np.geomspace(0.05, 2.0, 9)])
    wing = SECTION_WING
    loads = section_loads(
        panel_grid(Planform.trapezoid(wing["half_span"], 1.0, 1.0), *wing["panels"]),
        ks,
        elastic_axis=wing["elastic_axis"],
    )
    page.figure(
        loads.plot().figure,
        "section",
        "Lift and moment of the centre section of a rectangular wing of aspect ratio 16 (8 x 32 panels per half, "
        "a = -0.2) in rigid heave and pitch: the doublet lattice against Theodorsen's two-dimensional loads",
    )
    table = loads.to_pandas()
    worst = table.groupby("term", sort=False)["error"].max()
    page.text(
        "Largest error of each load over k, relative to the largest Theodorsen load of its row: "
        + ", ".join(f"{term} {error:.1%}" for term, error in worst.items())
        + ". The lift converges fast; the moment slowly, first order in the chordwise panels (docs/aerodynamics.md)."
    )


def _fit(page: Page, lattice: Model) -> None:
    fit = lattice.modal_rational
    page.figure(
        fit.plot().figure,
        "fit",
        "The Goland wing's modal forces Q(k) of the doublet lattice (points) and Roger's fit (lines)",
    )
    table = fit.to_pandas()
    low = set(lattice.mode_labels[:4])
    table = table[table["row"].isin(low) & table["column"].isin(low)]
    page.table(
        table.rename(columns={"relative": "error / largest force of its row"}),
        "fit",
        "Error of the fit per term over the four lowest modes (weighted 1/max(k, 0.3)²)",
        floatfmt=".3g",
    )


FIT_MACH = (0.0, 0.5, 0.7)
"""Mach numbers of the fit's flutter error (Goland at 1.02 kg/m³, 4 x 8 panels per half: the lattice's cost
small)."""

FIT_BOUND = {0.0: 0.01, 0.5: 0.01, 0.7: 0.02}
"""The fit's flutter error, relative, that `tests/test_rational.py` holds at each Mach number."""


def _fit_by_mach(page: Page) -> None:
    rows = []
    for mach in FIT_MACH:
        params = preset("goland").replace(
            aerodynamics="dlm", mach=mach, air_density=1.02, panels_chordwise=4, panels_spanwise=8
        )
        model = Model.build(params, page.config.order)
        pk, state_space = (flutter_analysis(model, (0.0, 300.0), method=m) for m in ("pk", "state-space"))
        rows.append(
            {
                "Mach": mach,
                "p-k on the table (m/s)": pk.speed,
                "state space on the fit (m/s)": state_space.speed,
                "fit's flutter error": state_space.speed / pk.speed - 1,
                "bound held by the tests": FIT_BOUND[mach],
                "fit error of the forces": state_space.to_dict()["fit_error"],
            }
        )
    page.text(
        "The state space flies Roger's fit, p-k the table itself: their flutter speeds differ by the fit's own "
        "error, which grows with the Mach number (the compressible forces have more lag than four roots follow). "
        "Below, on 4 x 8 panels per half at 1.02 kg/m3; on 8 x 16 the errors are +0.03 %, +0.50 % and +1.37 % "
        "(docs/aerodynamics.md)."
    )
    page.table(
        pd.DataFrame(rows),
        "fit_mach",
        "The rational fit's flutter error against Mach (Goland)",
        floatfmt=".4g",
    )
