"""Root loci against k1, k2, the gain ray and airspeed, with the V-g-f view."""

from __future__ import annotations

import matplotlib.pyplot as plt

from aeroflex import Model
from aeroflex.analysis.locus import airspeed_locus, gain_locus
from aeroflex.reporting.page import Page

TITLE = "Root loci against the gains and airspeed"


def run(page: Page) -> None:
    cfg = page.config
    model = Model.build(cfg.parameters, cfg.order)
    c = cfg.parameters.controller
    page.text(
        "Each gain locus breaks one loop at the plant input with the other closed (the ray scales both); "
        "points are eigenvalues of A − κBC with adaptive gain steps. × open loop (κ = 0), ○ zeros where "
        "branches end as κ → ∞, ★ the design point, arrows the direction of growing gain."
    )
    fig, axes = plt.subplots(1, 3, figsize=(19, 6))
    # without a controller the ray has no direction: it follows the reference gains instead
    ray = c if (c.k1 or c.k2) else c.scales()
    for ax, vary in zip(axes, ("k1", "k2", "ray")):
        gain_locus(model, vary, controller=ray if vary == "ray" else None).plot(ax)
    fig.tight_layout()
    page.figure(
        fig,
        "gains",
        f"Loci against k1, k2 (the other loop closed) and κ on the ray (k1, k2) = κ ({ray.k1:g}, {ray.k2:g})",
    )
    top = 4.0 * cfg.parameters.aero.U_ref if cfg.quick else cfg.parameters.default_speed_range()[1]
    for closed in (False, True):
        loop = "closed" if closed else "open"
        locus = airspeed_locus(model, (0.0, top), closed_loop=closed, points=21 if cfg.quick else 61)
        page.figure(
            locus.plot().figure,
            f"airspeed_{loop}",
            f"{loop.capitalize()} loop against airspeed, 0 to {top:g} m/s: branches and V-g-f",
        )
        frame = locus.to_pandas()
        page.table(
            frame,
            f"airspeed_{loop}",
            f"{loop.capitalize()}-loop branches against airspeed (every row in the CSV; a sample shown)",
            every=max(1, len(frame) // 40),
        )
