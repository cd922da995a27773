"""Where the loop through the flaps is stable: its spectral abscissa against airspeed, its unstable
windows and its flutter speed (docs/flaps.md, "Flutter through the flaps").

A tip law flown through flaps need not be stable at low airspeed: the static allocation grows as 1/q,
and the flaps, apart from the tip where the law measures, can feed a high mode. So the search reports
every unstable window in the range, not only the first crossing.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import scipy.optimize
from control import ControlPlot

from ..core.errors import ParameterError
from ..core.results import Result
from ..model import Model
from ..parameters import Controller, check_speed_range
from ..plotting.flutter import loop_stability_plot
from ..spanwise import Flap
from .allocation import flap_loop
from .plant import flaps_of

__all__ = ["LoopWindow", "LoopStability", "loop_stability", "law_name", "LOWEST_FRACTION"]

LOWEST_FRACTION = 1e-3
"""The scan starts at least at this fraction of the range's top: the allocation grows as 1/q."""

SPEED_TOLERANCE = 1e-6
"""m/s: the edges of the unstable windows, by Brent's method."""


@dataclass(frozen=True)
class LoopWindow:
    """An airspeed interval where the loop is unstable.

    Attributes
    ----------
    start, end : float or None
        m/s; None where it reaches below or beyond the scanned range.
    frequency : float
        |Im| of the rightmost eigenvalue at the window's start (at the range's lowest airspeed if it
        starts below), rad/s.
    """

    start: float | None
    end: float | None
    frequency: float


@dataclass(frozen=True, eq=False)
class LoopStability(Result):
    """The loop through the flaps over a range of airspeeds (`loop_stability`).

    Attributes
    ----------
    airspeeds : ndarray
        The scanned airspeeds, m/s.
    abscissa, frequency : ndarray
        Real part (1/s) and |Im| (rad/s) of the rightmost eigenvalue at each.
    windows : tuple of LoopWindow
    speed_range : tuple of float
        m/s.
    flaps : tuple of Flap
    law : str
        What closes the loop.
    """

    airspeeds: np.ndarray
    abscissa: np.ndarray
    frequency: np.ndarray
    windows: tuple[LoopWindow, ...]
    speed_range: tuple[float, float]
    flaps: tuple[Flap, ...]
    law: str

    @property
    def speed(self) -> float | None:
        """The lowest airspeed (m/s) where the loop, stable just below, loses stability; None if it
        never does in the range."""
        return next((w.start for w in self.windows if w.start is not None), None)

    @property
    def stable_from(self) -> float | None:
        """The lowest airspeed (m/s) of the range where the loop is stable; None if nowhere."""
        first = self.windows[0] if self.windows else None
        if first is None or first.start is not None:
            return float(self.airspeeds[0])
        return first.end

    @property
    def status(self) -> str:
        """One phrase: where the loop is stable."""
        lo, hi = float(self.airspeeds[0]), float(self.airspeeds[-1])
        if not self.windows:
            return f"stable from {lo:g} to {hi:g} m/s"
        if self.stable_from is None:
            return f"unstable from {lo:g} to {hi:g} m/s"
        begin = "" if self.stable_from == lo else f"unstable below {self.stable_from:.6g} m/s; "
        end = "no flutter in range" if self.speed is None else f"flutter at {self.speed:.10g} m/s"
        return f"{begin}{end}"

    def to_frame(self) -> pd.DataFrame:
        """The scan: ``airspeed`` (m/s), ``abscissa`` (1/s), ``frequency`` (rad/s)."""
        return pd.DataFrame(
            {"airspeed": self.airspeeds, "abscissa": self.abscissa, "frequency": self.frequency}
        )

    def to_dict(self) -> dict:
        """``speed, stable_from`` (m/s, null: none), ``status``, ``windows`` (``start, end, frequency``),
        ``speed_range``, ``law``, ``flaps`` and the scan (``airspeed``, ``abscissa``, ``frequency``)."""
        return {
            "speed": self.speed,
            "stable_from": self.stable_from,
            "status": self.status,
            "windows": [vars(w).copy() for w in self.windows],
            "speed_range": list(self.speed_range),
            "law": self.law,
            "flaps": [f.json_data() for f in self.flaps],
            "airspeed": self.airspeeds.tolist(),
            "abscissa": self.abscissa.tolist(),
            "frequency": self.frequency.tolist(),
        }

    def plot(self, ax: plt.Axes | None = None, *, label: str | None = None) -> ControlPlot:
        """The spectral abscissa against airspeed, the unstable windows shaded
        (`aeroflex.plotting.flutter.loop_stability_plot`)."""
        return loop_stability_plot(self, ax, label=label)


def _rightmost(model: Model, airspeed: float, options: dict) -> complex:
    values = np.linalg.eigvals(flap_loop(model, airspeed, **options).A)
    return complex(values[np.argmax(values.real)])


def loop_stability(
    model: Model,
    speed_range: tuple[float, float],
    *,
    points: int = 41,
    controller: Controller | control.StateSpace | None = None,
    flaps=None,
    servos=None,
) -> LoopStability:
    """The loop `flap_loop` (the law `controller` through the flaps and servos) on `points` airspeeds of
    `speed_range` (m/s, from at least `LOWEST_FRACTION` of its top), its unstable windows with edges by
    Brent's method to `SPEED_TOLERANCE`.

    A window narrower than the scan's spacing can be missed; the scan is in the result."""
    lo, hi = check_speed_range(model.parameters, speed_range)
    if not 2 <= points <= 10_000:
        raise ParameterError(f"points = {points}: must be from 2 to 10000")
    flaps = flaps_of(model, flaps)
    options = dict(controller=controller, flaps=flaps, servos=servos)
    speeds = np.linspace(max(lo, LOWEST_FRACTION * hi), hi, points)
    roots = np.array([_rightmost(model, u, options) for u in speeds])
    unstable = roots.real >= 0

    def edge(i: int) -> float:
        return scipy.optimize.brentq(
            lambda u: _rightmost(model, u, options).real, speeds[i - 1], speeds[i], xtol=SPEED_TOLERANCE
        )

    windows, start, frequency = [], None, float(abs(roots[0].imag))
    for i in range(1, speeds.size):
        if unstable[i] and not unstable[i - 1]:
            start = edge(i)
            frequency = abs(_rightmost(model, start, options).imag)
        elif unstable[i - 1] and not unstable[i]:
            windows.append(LoopWindow(start, edge(i), frequency))
    if unstable[-1]:
        windows.append(LoopWindow(start, None, frequency))
    return LoopStability(
        speeds,
        roots.real,
        np.abs(roots.imag),
        tuple(windows),
        (lo, hi),
        tuple(flaps),
        law_name(model, controller),
    )


def law_name(model: Model, controller: Controller | control.StateSpace | None) -> str:
    """What closes a loop through the flaps, in words."""
    if isinstance(controller, control.StateSpace):
        return f"the controller {controller.name} ({controller.nstates} states)"
    c = controller or model.parameters.controller
    return f"the PD law k1 = {c.k1:g} N·s/m, k2 = {c.k2:g} N·m·s/rad by static allocation"
