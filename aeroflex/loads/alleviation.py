"""What a control law takes off the gust loads: tuned-gust peaks and turbulence Ā, open against closed loop."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..model import Model
from ..parameters import Controller
from .discrete import TUNED_GRADIENTS, tuned_gust
from .plant import LOADS
from .turbulence import turbulence

__all__ = ["alleviation_table"]


def alleviation_table(
    model: Model,
    airspeeds,
    *,
    controller: Controller | None = None,
    altitude: float = 0.0,
    gradients: int = TUNED_GRADIENTS,
) -> pd.DataFrame:
    """Open loop against the law at each airspeed (m/s): tuned-gust peaks and von Kármán Ā of the
    root loads, the alleviation in %, and the peak tip effort the law spends in the tuned gusts.

    One row per airspeed and load; columns ``airspeed, load, tuned_open, tuned_closed,
    tuned_alleviation`` (%), ``A_bar_open, A_bar_closed, A_bar_alleviation`` (%), ``L_tip_peak`` (N),
    ``M_tip_peak`` (N·m).
    """
    rows = []
    for u in np.atleast_1d(np.asarray(airspeeds, dtype=float)):
        tuned = {
            loop: tuned_gust(
                model,
                airspeed=u,
                gradients=gradients,
                altitude=altitude,
                controller=controller,
                closed_loop=loop,
            ).peaks.max(axis=0)
            for loop in (False, True)
        }
        a_bar = {
            loop: turbulence(
                model, airspeed=u, altitude=altitude, controller=controller, closed_loop=loop
            ).a_bar
            for loop in (False, True)
        }
        for i, load in enumerate(LOADS[:3]):
            rows.append(
                {
                    "airspeed": u,
                    "load": load,
                    "tuned_open": tuned[False][i],
                    "tuned_closed": tuned[True][i],
                    "tuned_alleviation": 100 * (1 - tuned[True][i] / tuned[False][i]),
                    "A_bar_open": a_bar[False][i],
                    "A_bar_closed": a_bar[True][i],
                    "A_bar_alleviation": 100 * (1 - a_bar[True][i] / a_bar[False][i]),
                    "L_tip_peak": tuned[True][5],
                    "M_tip_peak": tuned[True][6],
                }
            )
    return pd.DataFrame(rows)
