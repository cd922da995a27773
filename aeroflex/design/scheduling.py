"""Gain scheduling over airspeed: static tip laws ``u = −K(U) y`` designed at grid airspeeds and
interpolated linearly between them (docs/synthesis.md).

* `pd_schedule`: at each grid airspeed the paper's PD gains (k1, k2; ε as the set's) that give the
  fastest decay (least spectral abscissa) on a gain grid;
* `lqr_schedule`: at each grid airspeed the static LQR law of `aeroflex.design.synthesis` on r modes.

The scheduled closed loop is not polynomial in the airspeed any more, so its first crossing is found
on a scan of the spectral abscissa, refined by Brent's method.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ..analysis.sweep import abscissa_map
from ..model import Model
from ..parameters import ParameterError
from .synthesis import Weights, design

__all__ = [
    "Schedule",
    "fixed_schedule",
    "pd_schedule",
    "lqr_schedule",
    "envelope_table",
    "crossing_table",
    "first_crossing",
]


@dataclass(frozen=True, eq=False)
class Schedule:
    """Static output-feedback gains against airspeed.

    Attributes
    ----------
    airspeeds : ndarray, shape (G,)
        Grid airspeeds, m/s, ascending.
    gains : ndarray, shape (G, 2, 4)
        ``K`` of ``[L_tip, M_tip] = −K [ω(l), φ(l), ω_t(l), φ_t(l)]`` at each grid airspeed.
    name : str
    """

    airspeeds: np.ndarray
    gains: np.ndarray
    name: str

    def gain(self, airspeed: float) -> np.ndarray:
        """K at an airspeed (m/s): linear between grid points, constant beyond the ends."""
        flat = self.gains.reshape(len(self.airspeeds), -1)
        return np.array([np.interp(airspeed, self.airspeeds, column) for column in flat.T]).reshape(2, 4)

    def state_matrix(self, model: Model, airspeed: float) -> np.ndarray:
        """The closed loop under the scheduled law at airspeed U (m/s)."""
        a = model.state_matrix(airspeed, closed_loop=False)
        return a - model.state_input_matrix @ self.gain(airspeed) @ model.output_matrix

    def abscissa(self, model: Model, airspeed: float) -> float:
        """Spectral abscissa of the scheduled closed loop at airspeed U (m/s), 1/s."""
        return float(np.linalg.eigvals(self.state_matrix(model, airspeed)).real.max())


def fixed_schedule(model: Model) -> Schedule:
    """The parameter set's PD law at every airspeed."""
    return Schedule(np.array([0.0]), model.feedback_gain()[None], "fixed PD law")


def _check_grid(airspeeds) -> np.ndarray:
    grid = np.asarray(airspeeds, dtype=float)
    if grid.ndim != 1 or grid.size < 2 or not np.all(np.diff(grid) > 0) or grid[0] < 0:
        raise ParameterError("airspeeds: need at least two ascending airspeeds >= 0 m/s")
    return grid


def pd_schedule(model: Model, airspeeds, *, points: int = 21, span: float = 4.0) -> Schedule:
    """PD gains of least spectral abscissa at each grid airspeed (m/s), searched on a `points` ×
    `points` grid from 0 to `span` times the set's gains (or the paper's where they are zero)."""
    grid = _check_grid(airspeeds)
    scale = model.parameters.controller.scales()
    k1 = np.linspace(0.0, span * scale.k1, points)
    k2 = np.linspace(0.0, span * scale.k2, points)
    g1, g2 = np.meshgrid(k1, k2, indexing="ij")
    gains = []
    for u in grid:
        values = abscissa_map(model, airspeed=u, k1=g1, k2=g2).abscissa
        i, j = np.unravel_index(np.argmin(values), values.shape)
        best = dataclasses.replace(model.parameters.controller, k1=k1[i], k2=k2[j])
        gains.append(model.feedback_gain(best))
    return Schedule(grid, np.array(gains), "scheduled PD law")


def lqr_schedule(model: Model, airspeeds, *, modes: int = 2, weights: Weights | None = None) -> Schedule:
    """The static LQR law on `modes` modes designed at each grid airspeed (m/s)."""
    grid = _check_grid(airspeeds)
    gains = [design(model, "lqr", modes=modes, airspeed=u, weights=weights).controller.D for u in grid]
    return Schedule(grid, np.array(gains), f"scheduled LQR ({modes} modes)")


def first_crossing(
    model: Model, schedule: Schedule, speed_range: tuple[float, float], points: int = 121
) -> float | None:
    """Lowest airspeed (m/s) in the range where the scheduled closed loop's abscissa reaches zero,
    on a scan of `points` airspeeds refined by Brent's method to 1e-8 relative (None: none in range)."""
    grid = np.linspace(*speed_range, points)
    values = np.array([schedule.abscissa(model, u) for u in grid])
    if values[0] >= 0:
        return float(grid[0])
    up = np.flatnonzero((values[:-1] < 0) & (values[1:] >= 0))
    if not up.size:
        return None
    i = int(up[0])
    return float(brentq(lambda u: schedule.abscissa(model, u), grid[i], grid[i + 1], rtol=1e-8))


def envelope_table(model: Model, schedules: list[Schedule], airspeeds) -> pd.DataFrame:
    """Spectral abscissa (1/s) of each schedule's closed loop at each airspeed (m/s): columns
    ``airspeed`` and one per schedule name."""
    data = {"airspeed": np.asarray(airspeeds, dtype=float)}
    for schedule in schedules:
        data[schedule.name] = [schedule.abscissa(model, u) for u in data["airspeed"]]
    return pd.DataFrame(data)


def crossing_table(model: Model, schedules: list[Schedule], speed_range: tuple[float, float]) -> pd.DataFrame:
    """First crossing (m/s; NaN: none in range) of each schedule."""
    rows = []
    for schedule in schedules:
        speed = first_crossing(model, schedule, speed_range)
        rows.append({"law": schedule.name, "first_crossing": math.nan if speed is None else speed})
    return pd.DataFrame(rows)
