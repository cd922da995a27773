"""Discrete gusts (CS-25.341(a)): the 1-cosine and the sharp-edged gust, their load histories, and the
tuned search over gradients.

The 1-cosine profile is ``w_g = (U_ds/2)(1 − cos(π x / H))`` over ``0 ≤ x ≤ 2H`` of penetration x = U t
(`aeroflex.loads.cs25` gives U_ds). Responses are exact for gusts linear between samples (docs/loads.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import pandas as pd
from control import ControlPlot

from ..analysis.simulate import convolve, hold_kernel
from ..core.errors import NumericalError
from ..core.limits import check_integer, check_memory
from ..core.results import Result
from ..model import Model
from ..parameters import Controller, ParameterError
from ..plotting.loads import gust_history_plot, tuned_search_plot
from .cs25 import GRADIENT_RANGE, check_gradient, design_gust_velocity, true_gust_velocity
from .plant import OUTPUT_COLUMNS, gust_airspeed, gust_loop
from .sampling import (
    SAMPLES_PER_PERIOD,
    check_amplitude,
    default_duration,
    resolved_frequency,
    sample_interval,
    time_grid,
)

__all__ = [
    "TUNED_GRADIENTS",
    "one_minus_cosine",
    "GustSet",
    "gust_set",
    "respond",
    "GustHistory",
    "gust_history",
    "TunedGust",
    "tuned_gust",
]


TUNED_GRADIENTS = 20
"""Gradients of the tuned search, spread logarithmically over `GRADIENT_RANGE`."""


MAX_TUNED_GRADIENTS = 1000
"""Most gradients of one tuned search."""


def one_minus_cosine(times, airspeed: float, gradient: float, amplitude: float) -> np.ndarray:
    """The 1-cosine gust velocity (m/s) at times (s) for a wing at airspeed U (m/s) entering it at t = 0."""
    x = airspeed * np.asarray(times, dtype=float)
    inside = (x >= 0) & (x <= 2 * gradient)
    return np.where(inside, 0.5 * amplitude * (1 - np.cos(np.pi * x / gradient)), 0.0)


@dataclass(frozen=True, eq=False)
class GustHistory(Result):
    """The response of the wing to one gust.

    Attributes
    ----------
    times : ndarray, shape (T,)
        s.
    gust : ndarray, shape (T,)
        Gust velocity w_g, m/s TAS.
    outputs : ndarray, shape (7, T)
        `OUTPUT_COLUMNS`: root bending moment (N·m), shear (N), torque (N·m), tip deflection (m),
        tip twist (rad), ``L_tip`` (N), ``M_tip`` (N·m).
    profile : str
    airspeed : float
        m/s.
    gradient : float or None
        H of a 1-cosine gust, m.
    amplitude : float
        Peak gust velocity, m/s TAS.
    closed_loop : bool
    """

    times: np.ndarray
    gust: np.ndarray
    outputs: np.ndarray
    profile: str
    airspeed: float
    gradient: float | None
    amplitude: float
    closed_loop: bool

    def to_pandas(self) -> pd.DataFrame:
        """Columns ``time, gust_velocity`` and `OUTPUT_COLUMNS` (SI)."""
        data = {"time": self.times, "gust_velocity": self.gust}
        return pd.DataFrame(data | dict(zip(OUTPUT_COLUMNS, self.outputs)))

    def peaks(self) -> dict[str, float]:
        """Largest magnitude of the gust velocity and of each output."""
        return {"gust_velocity": float(np.abs(self.gust).max())} | {
            name: float(np.abs(row).max()) for name, row in zip(OUTPUT_COLUMNS, self.outputs)
        }

    def extremes(self) -> dict[str, tuple[float, float]]:
        """Least and greatest value of each output."""
        return {name: (float(row.min()), float(row.max())) for name, row in zip(OUTPUT_COLUMNS, self.outputs)}

    def to_dict(self) -> dict:
        """``profile, airspeed, gradient, amplitude, duration, time_step, resolved_frequency`` (rad/s,
        `resolved_frequency`), ``closed_loop, peaks, extremes``."""
        return {
            "profile": self.profile,
            "airspeed": self.airspeed,
            "gradient": self.gradient,
            "amplitude": self.amplitude,
            "duration": float(self.times[-1]),
            "time_step": float(self.times[1] - self.times[0]),
            "resolved_frequency": resolved_frequency(float(self.times[1] - self.times[0])),
            "closed_loop": self.closed_loop,
            "peaks": self.peaks(),
            "extremes": {name: list(pair) for name, pair in self.extremes().items()},
        }

    def plot(self, ax=None):
        """The gust and the root loads against time (`aeroflex.plotting.loads.gust_history_plot`)."""
        return gust_history_plot([self], ax=ax)


def respond(loop: control.StateSpace, gusts: np.ndarray, step: float, airspeed: float) -> np.ndarray:
    """Outputs (k, 7, T) of the gust loop from rest for gust histories (k, T): one response kernel
    for all of them, then a convolution each (superposition, exact for inputs linear between samples).
    A response that leaves floating point (a wing unstable at the airspeed, over the duration) is a
    `NumericalError` naming the airspeed."""
    k, count = gusts.shape
    m, o, p = loop.nstates, loop.noutputs, loop.ninputs
    # the kernel's state columns and outputs (count × (m + o) × 2p), their FFTs, and the k responses
    needed = 8.0 * count * (2 * p * (m + o) + 8 * o * p + 4 * k * o)
    check_memory(needed, f"this gust response ({count} samples of {m} states)")
    with np.errstate(all="ignore"):
        outputs = convolve(hold_kernel(loop.A, loop.B, loop.C, loop.D, step, count), gusts[:, None, :])
    if not np.isfinite(outputs).all():
        abscissa = np.linalg.eigvals(loop.A).real.max()
        raise NumericalError(
            f"airspeed = {airspeed:g} m/s: the gust response leaves floating point within {count * step:.3g} s "
            f"(spectral abscissa of the loop {abscissa:.3g} 1/s); a shorter duration or a lower airspeed"
        )
    return outputs


@dataclass(frozen=True, eq=False)
class GustSet:
    """Discrete gusts on one time grid (`gust_set`).

    Attributes
    ----------
    times : ndarray, shape (T,)
        s.
    gusts : ndarray, shape (k, T)
        Gust velocities, m/s TAS.
    gradients : ndarray, shape (k,)
        H of each 1-cosine gust, m (NaN for the sharp-edged gust).
    velocities : ndarray, shape (k,)
        The peak gust velocity of each, m/s TAS.
    """

    times: np.ndarray
    gusts: np.ndarray
    gradients: np.ndarray
    velocities: np.ndarray

    @property
    def step(self) -> float:
        """The time step, s."""
        return float(self.times[1] - self.times[0])


def gust_set(
    model: Model,
    profile: str,
    airspeed: float,
    *,
    gradient: float = GRADIENT_RANGE[1],
    gradients: int = TUNED_GRADIENTS,
    amplitude: float | None = None,
    altitude: float = 0.0,
    flight_profile_factor: float = 1.0,
    duration: float | None = None,
    time_step: float | None = None,
    shortest_period: float = np.inf,
) -> GustSet:
    """The gusts of a discrete profile at airspeed U (m/s): ``"step"``, one ``"1-cos"`` of `gradient`
    (m), or ``"tuned"``, `gradients` 1-cosine gusts from 9 m to 107 m; each at its design velocity at
    `altitude` (m) with F_g, or all at `amplitude` (m/s TAS). `duration` and `time_step` (s) default to
    `default_duration` and `sample_interval`, the step at most `shortest_period` (s) over
    `SAMPLES_PER_PERIOD`."""
    if profile == "tuned":
        gradients = check_integer("gradients", gradients, 2, MAX_TUNED_GRADIENTS)
        grid = np.geomspace(*GRADIENT_RANGE, int(gradients))
    elif profile in ("1-cos", "step"):
        grid = np.array([check_gradient(gradient if profile == "1-cos" else GRADIENT_RANGE[1])])
    else:
        raise ParameterError(f"profile = {profile!r}: the discrete gusts are 1-cos, step and tuned")
    if amplitude is None:
        velocities = np.array(
            [
                true_gust_velocity(design_gust_velocity(h, altitude, flight_profile_factor), model)
                for h in grid
            ]
        )
    else:
        velocities = np.full(grid.size, check_amplitude(amplitude))
    shape = None if profile == "step" else grid
    step = min(
        sample_interval(model, airspeed, None if shape is None else shape[0]),
        shortest_period / SAMPLES_PER_PERIOD,
    )
    default = (default_duration(model, airspeed, None if shape is None else shape[-1]), step)
    times = time_grid(duration, time_step, airspeed, default)
    if shape is None:
        return GustSet(times, np.full((1, times.size), velocities[0]), np.array([np.nan]), velocities)
    gusts = np.stack([one_minus_cosine(times, airspeed, h, v) for h, v in zip(grid, velocities)])
    return GustSet(times, gusts, grid, velocities)


def gust_history(
    model: Model,
    profile: str = "1-cos",
    *,
    airspeed: float | None = None,
    gradient: float = GRADIENT_RANGE[1],
    amplitude: float | None = None,
    altitude: float = 0.0,
    flight_profile_factor: float = 1.0,
    duration: float | None = None,
    time_step: float | None = None,
    controller: Controller | None = None,
    closed_loop: bool = True,
) -> GustHistory:
    """The response to a 1-cosine (``"1-cos"``) or sharp-edged (``"step"``) gust.

    Parameters
    ----------
    model : Model
    profile : {"1-cos", "step"}
    airspeed : float, optional
        m/s (default U_ref).
    gradient : float
        H of the 1-cosine gust, m, 9 to 107.
    amplitude : float, optional
        Peak gust velocity, m/s TAS; default the design gust velocity U_ds of `gradient` at
        `altitude` (for the step: of H = 107 m) in TAS.
    altitude, flight_profile_factor : float
        m, and F_g in (0, 1].
    duration, time_step : float, optional
        s; defaults `default_duration` and `sample_interval`.
    controller : Controller, optional
    closed_loop : bool
    """
    if profile not in ("1-cos", "step"):
        raise ParameterError(f"profile = {profile!r}: gust_history takes 1-cos or step")
    airspeed = gust_airspeed(model, airspeed)
    loop = gust_loop(model, airspeed, controller=controller, closed_loop=closed_loop)
    gusts = gust_set(
        model,
        profile,
        airspeed,
        gradient=gradient,
        amplitude=amplitude,
        altitude=altitude,
        flight_profile_factor=flight_profile_factor,
        duration=duration,
        time_step=time_step,
    )
    times, gust, amplitude = gusts.times, gusts.gusts[0], float(gusts.velocities[0])
    shape = float(gusts.gradients[0]) if profile == "1-cos" else None
    outputs = respond(loop, gusts.gusts, gusts.step, airspeed)[0]
    return GustHistory(times, gust, outputs, profile, airspeed, shape, amplitude, closed_loop)


@dataclass(frozen=True, eq=False)
class TunedGust(Result):
    """The tuned 1-cosine search: the peak of each output for each gradient, and the worst history.

    Attributes
    ----------
    gradients : ndarray, shape (G,)
        m.
    velocities : ndarray, shape (G,)
        Design gust velocity of each gradient, m/s TAS.
    peaks : ndarray, shape (G, 7)
        Largest magnitude of each of `OUTPUT_COLUMNS` for each gradient.
    history : GustHistory
        At the gradient that maximises the root bending moment.
    """

    gradients: np.ndarray
    velocities: np.ndarray
    peaks: np.ndarray
    history: GustHistory

    def critical(self) -> pd.DataFrame:
        """Per output: the critical (tuned) gradient and the peak it gives."""
        worst = np.argmax(self.peaks, axis=0)
        return pd.DataFrame(
            {
                "output": list(OUTPUT_COLUMNS),
                "gradient": self.gradients[worst],
                "peak": self.peaks[worst, np.arange(len(OUTPUT_COLUMNS))],
            }
        )

    def to_dict(self) -> dict:
        """The worst history's `GustHistory.to_dict`, with ``tuned``: per output its critical gradient
        (m) and peak."""
        critical = self.critical().set_index("output")
        tuned = {name: {"gradient": row.gradient, "peak": row.peak} for name, row in critical.iterrows()}
        return self.history.to_dict() | {"tuned": tuned}

    def to_pandas(self) -> pd.DataFrame:
        """Columns ``gradient, gust_velocity`` and the peak of each of `OUTPUT_COLUMNS`."""
        data = {"gradient": self.gradients, "gust_velocity": self.velocities}
        return pd.DataFrame(data | dict(zip(OUTPUT_COLUMNS, self.peaks.T)))

    def plot(self, ax=None) -> ControlPlot:
        """The peak root bending moment against the gradient (`aeroflex.plotting.loads.tuned_search_plot`)."""
        return tuned_search_plot([self], ax)


def tuned_gust(
    model: Model,
    *,
    airspeed: float | None = None,
    gradients: int = TUNED_GRADIENTS,
    altitude: float = 0.0,
    flight_profile_factor: float = 1.0,
    amplitude: float | None = None,
    duration: float | None = None,
    time_step: float | None = None,
    controller: Controller | None = None,
    closed_loop: bool = True,
) -> TunedGust:
    """The tuned search of CS-25.341(a): 1-cosine gusts of `gradients` gradients from 9 m to 107 m,
    each at its design velocity (or all at `amplitude`, m/s TAS), simulated together on one time grid
    (one matrix exponential and one pass for all of them); `time_step` (s) defaults to
    `sample_interval` of the shortest gust."""
    airspeed = gust_airspeed(model, airspeed)
    loop = gust_loop(model, airspeed, controller=controller, closed_loop=closed_loop)
    found = gust_set(
        model,
        "tuned",
        airspeed,
        gradients=gradients,
        amplitude=amplitude,
        altitude=altitude,
        flight_profile_factor=flight_profile_factor,
        duration=duration,
        time_step=time_step,
    )
    times, gusts, grid, velocities = found.times, found.gusts, found.gradients, found.velocities
    outputs = respond(loop, gusts, found.step, airspeed)
    peaks = np.abs(outputs).max(axis=2)
    worst = int(np.argmax(peaks[:, 0]))
    history = GustHistory(
        times,
        gusts[worst],
        outputs[worst],
        "tuned",
        airspeed,
        float(grid[worst]),
        velocities[worst],
        closed_loop,
    )
    return TunedGust(grid, velocities, peaks, history)
