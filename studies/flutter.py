"""Flutter and divergence boundaries, open and closed loop, and over a (k1, k2) grid."""

from __future__ import annotations

import numpy as np
import pandas as pd

from aeroflex import Model
from aeroflex.analysis.flutter import boundary_map, flutter_boundary
from aeroflex.parameters import SPEED_RANGE_FACTOR
from aeroflex.reporting.page import Page

TITLE = "Flutter and divergence boundaries"


def run(page: Page) -> None:
    cfg = page.config
    p = cfg.parameters
    model = Model.build(p, cfg.order)
    top = p.default_speed_range()[1]
    rows = []
    for closed in (False, True):
        b = flutter_boundary(model, (0.0, top), closed_loop=closed)
        rows.append(
            dict(
                loop="closed" if closed else "open",
                status=b.status,
                speed=b.speed,
                kind=b.kind,
                frequency=b.frequency,
                mode=b.mode,
                windows="; ".join(
                    f"{w.mode}: {w.start or 0:.6g} to {'beyond' if w.end is None else f'{w.end:.6g}'}"
                    for w in b.windows
                ),
            )
        )
    page.text(
        f"Speed range 0 to {top:g} m/s ({SPEED_RANGE_FACTOR:g} U_ref). Crossings refined to 1e-8 relative."
    )
    page.table(pd.DataFrame(rows), "boundaries", "Lowest crossing and unstable windows (m/s, rad/s)")
    n = 3 if cfg.quick else 7
    k1 = np.linspace(0.0, 2 * p.controller.k1, n)
    k2 = np.linspace(0.0, 2 * p.controller.k2, n)
    grid = boundary_map(model, k1, k2, (0.0, top))
    page.table(
        grid.to_pandas(), "gain_grid", "Closed-loop boundary over a (k1, k2) grid (NaN: none in range)"
    )
    plot = grid.plot(mark=(p.controller.k1, p.controller.k2))
    page.figure(plot.figure, "gain_grid", "Closed-loop flutter speed against k1 and k2 (★ the paper's gains)")
