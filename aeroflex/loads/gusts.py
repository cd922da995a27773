"""Certification gusts and continuous turbulence on the wing (CS-25.341; docs/loads.md).

* Discrete gusts, CS-25.341(a): the 1-cosine profile ``w_g = (U_ds/2)(1 − cos(π x / H))`` over
  ``0 ≤ x ≤ 2H`` of penetration x = U t, gradients H from 9 m to 107 m, design gust velocity
  ``U_ds = U_ref F_g (H / 107 m)^(1/6)`` with U_ref 17.07 m/s EAS at sea level, 13.41 m/s EAS at 4 572 m
  and 6.36 m/s EAS at 18 288 m (linear in between); the tuned search over gradients; and the
  sharp-edged (step) gust.
* Continuous turbulence, CS-25.341(b): the von Kármán spectrum with L = 762 m and, as a rational
  shaping filter, Dryden's; U_σref 27.43 m/s TAS at sea level, 24.08 m/s at 7 315 m, constant above.
  For each load ``Ā = σ_load / σ_w``, Rice's characteristic frequency N₀ and the design value U_σ Ā:
  by a Lyapunov equation for Dryden, by frequency-domain integration for von Kármán.

Gust velocities in EAS become TAS at the model's air density (``√(ρ₀/ρ)``, ρ₀ = 1.225 kg/m³); the
paper's coefficient law has no air density and takes EAS as TAS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import pandas as pd
import scipy.linalg

from ..analysis.simulate import convolve, hold_kernel
from ..core.errors import NumericalError
from ..core.limits import check_memory
from ..core.quadrature import integrate_half_line
from ..core.results import Result
from ..model import INPUTS, Model
from ..parameters import MAX_MAGNITUDE, Controller, ParameterError
from ..plotting.loads import gust_history_plot, load_psd_plot
from .plant import LOADS, exact_gust_response, gust_loop

__all__ = [
    "PROFILES",
    "SPECTRA",
    "OUTPUT_COLUMNS",
    "GRADIENT_RANGE",
    "SCALE_LENGTH",
    "reference_gust_velocity",
    "design_gust_velocity",
    "turbulence_intensity",
    "true_gust_velocity",
    "one_minus_cosine",
    "sample_interval",
    "resolved_frequency",
    "GustHistory",
    "TunedGust",
    "Turbulence",
    "gust_history",
    "tuned_gust",
    "von_karman",
    "dryden",
    "dryden_filter",
    "turbulence",
    "turbulence_record",
    "alleviation_table",
]

PROFILES = ("step", "1-cos", "tuned", "turbulence")
SPECTRA = ("von-karman", "dryden")
OUTPUT_COLUMNS = (*LOADS, *INPUTS)
"""The outputs of a gust response: the loads, then the tip effort of the law."""

SEA_LEVEL_DENSITY = 1.225
"""ρ₀, kg/m³: the density of equivalent airspeed."""
GRADIENT_RANGE = (9.0, 107.0)
"""Gust gradients H of CS-25.341(a), m."""
DESIGN_GUST_REFERENCE = ((0.0, 17.07), (4572.0, 13.41), (18288.0, 6.36))
"""(altitude m, U_ref m/s EAS) of CS-25.341(a)(5), linear in between."""
TURBULENCE_REFERENCE = ((0.0, 27.43), (7315.0, 24.08))
"""(altitude m, U_σref m/s TAS) of CS-25.341(b), linear in between and constant above."""
MAX_ALTITUDE = 18288.0
"""Highest altitude of the gust definitions, m."""
SCALE_LENGTH = 762.0
"""Turbulence scale length L of CS-25.341(b), m."""
TUNED_GRADIENTS = 20
"""Gradients of the tuned search, spread logarithmically over `GRADIENT_RANGE`."""
MAX_SAMPLES = 1_000_000
"""Most time samples of one gust response."""
SAMPLES_PER_PERIOD = 16
"""Samples per period of the sixth in-vacuo mode (the highest a span-uniform gust excites much)."""
SAMPLES_PER_GUST = 50
"""Samples over the 2H of a 1-cosine gust."""


def _check_altitude(altitude: float) -> float:
    altitude = float(altitude)
    if not 0 <= altitude <= MAX_ALTITUDE:
        raise ParameterError(
            f"altitude = {altitude:g} m: the CS-25.341 gust definitions cover 0 to {MAX_ALTITUDE:g} m"
        )
    return altitude


def _check_factor(factor: float) -> float:
    factor = float(factor)
    if not 0 < factor <= 1:
        raise ParameterError(f"flight_profile_factor = {factor:g}: F_g must lie in (0, 1]")
    return factor


def _check_gradient(gradient: float) -> float:
    gradient = float(gradient)
    lo, hi = GRADIENT_RANGE
    if not lo <= gradient <= hi:
        raise ParameterError(
            f"gradient = {gradient:g} m: CS-25.341(a) gradients H lie from {lo:g} to {hi:g} m"
        )
    return gradient


def reference_gust_velocity(altitude: float = 0.0) -> float:
    """U_ref of CS-25.341(a) at an altitude (m): m/s EAS."""
    heights, values = zip(*DESIGN_GUST_REFERENCE)
    return float(np.interp(_check_altitude(altitude), heights, values))


def design_gust_velocity(gradient: float, altitude: float = 0.0, flight_profile_factor: float = 1.0) -> float:
    """``U_ds = U_ref F_g (H / 107 m)^(1/6)`` of a gust of gradient H (m) at an altitude (m): m/s EAS."""
    gradient = _check_gradient(gradient)
    factor = _check_factor(flight_profile_factor)
    return reference_gust_velocity(altitude) * factor * (gradient / GRADIENT_RANGE[1]) ** (1 / 6)


def turbulence_intensity(altitude: float = 0.0, flight_profile_factor: float = 1.0) -> float:
    """``U_σ = U_σref F_g`` of CS-25.341(b) at an altitude (m): m/s TAS."""
    heights, values = zip(*TURBULENCE_REFERENCE)
    return float(np.interp(_check_altitude(altitude), heights, values)) * _check_factor(flight_profile_factor)


def true_gust_velocity(equivalent: float, model: Model) -> float:
    """A gust velocity in m/s EAS as TAS at the model's air density (EAS itself without one)."""
    density = model.parameters.aero.air_density
    return equivalent * math.sqrt(SEA_LEVEL_DENSITY / density) if density > 0 else equivalent


def one_minus_cosine(times, airspeed: float, gradient: float, amplitude: float) -> np.ndarray:
    """The 1-cosine gust velocity (m/s) at times (s) for a wing at airspeed U (m/s) entering it at t = 0."""
    x = airspeed * np.asarray(times, dtype=float)
    inside = (x >= 0) & (x <= 2 * gradient)
    return np.where(inside, 0.5 * amplitude * (1 - np.cos(np.pi * x / gradient)), 0.0)


# --- time histories ---------------------------------------------------------------------------------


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

    def to_frame(self) -> pd.DataFrame:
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


GUST_BANDWIDTH = 30.0
"""A 1-cosine gust of length 2H excites modes dynamically up to this many times its own frequency
2πU/(2H) (its spectrum falls as ω⁻³ beyond it); modes above follow it quasi-statically, and the
first-order hold resolves that part with the gust's own samples."""


def sample_interval(model: Model, airspeed: float, gradient: float | None = None) -> float:
    """Default time step (s), from what the output must resolve: `SAMPLES_PER_PERIOD` per period of
    the highest mode that responds dynamically (for a 1-cosine gust those below `GUST_BANDWIDTH`
    times its frequency, at most the sixth; for the step, the sixth) and `SAMPLES_PER_GUST` over a
    1-cosine gust; for the step, five per semichord time b/U, the rise of Küssner's lift. The
    discretization is exact for inputs linear between samples, so nothing faster needs sampling."""
    modes = model.frequencies[: min(6, model.size)]
    step = math.inf
    if gradient is None:
        step = 2 * math.pi / (SAMPLES_PER_PERIOD * modes[-1])
        if model.strip is not None:
            step = min(step, model.strip.semichord / airspeed / 5)
    else:
        passage = 2 * gradient / airspeed
        responding = modes[modes <= GUST_BANDWIDTH * 2 * math.pi / passage]
        if responding.size:
            step = 2 * math.pi / (SAMPLES_PER_PERIOD * responding[-1])
        step = min(step, passage / SAMPLES_PER_GUST)
    return step


def resolved_frequency(step: float) -> float:
    """The highest frequency (rad/s) a time step samples `SAMPLES_PER_PERIOD` times per period."""
    return 2 * math.pi / (SAMPLES_PER_PERIOD * step)


def default_duration(model: Model, airspeed: float, gradient: float | None = None) -> float:
    """Twenty periods of the first in-vacuo mode after the gust has passed (s)."""
    passage = 0.0 if gradient is None else 2 * gradient / airspeed
    return passage + 20 * 2 * math.pi / model.frequencies[0]


def _times(
    duration: float | None, step: float | None, airspeed: float, default: tuple[float, float]
) -> np.ndarray:
    """Sample times of a history: `duration` and `step` (s), each defaulting to `default`'s. A grid
    over `MAX_SAMPLES` names what set it: the options given, or else the airspeed whose time scales
    set the defaults."""
    given = duration is not None or step is not None
    duration = default[0] if duration is None else duration
    step = default[1] if step is None else step
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError(f"duration = {duration!r} s: must be a finite number > 0")
    if not (math.isfinite(step) and step > 0):
        raise ParameterError(f"time_step = {step!r} s: must be a finite number > 0")
    count = math.floor(duration / step + 1e-9) + 1
    if count > MAX_SAMPLES and given:
        raise ParameterError(
            f"duration = {duration:g} s at a time step of {step:.3g} s (airspeed {airspeed:g} m/s) is {count:.3g} "
            f"samples, more than the {MAX_SAMPLES} one response takes; shorten the duration or lengthen the step"
        )
    if count > MAX_SAMPLES:
        raise ParameterError(
            f"airspeed = {airspeed:g} m/s: its gust history ({duration:.3g} s of the slowest mode at steps of "
            f"{step:.3g} s for the fastest the gust excites) is {count:.3g} samples, more than the {MAX_SAMPLES} "
            "one response takes; give --duration and --time-step, or a lower airspeed (or U_ref)"
        )
    return np.arange(max(count, 2)) * step


MIN_GUST_SPEED_RATIO = 1e-6
"""Slowest airspeed of a gust analysis, in U_ref: below it the gust's time scales (2H/U, L/U) leave
floating point against the wing's."""


def gust_airspeed(model: Model, airspeed: float | None) -> float:
    """The airspeed (m/s; None: U_ref) of a gust analysis, checked: from `MIN_GUST_SPEED_RATIO`
    U_ref to the model's largest airspeed."""
    u_ref = model.parameters.aero.U_ref
    airspeed = u_ref if airspeed is None else float(airspeed)
    model.speed_ratio(airspeed)
    if not airspeed >= MIN_GUST_SPEED_RATIO * u_ref:
        raise ParameterError(
            f"airspeed = {airspeed:g} m/s: a gust needs an airspeed of at least {MIN_GUST_SPEED_RATIO:g} U_ref "
            f"= {MIN_GUST_SPEED_RATIO * u_ref:g} m/s"
        )
    return airspeed


def _respond(loop: control.StateSpace, gusts: np.ndarray, step: float, airspeed: float) -> np.ndarray:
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


def _check_amplitude(amplitude: float) -> float:
    amplitude = float(amplitude)
    if not (math.isfinite(amplitude) and abs(amplitude) <= MAX_MAGNITUDE):
        raise ParameterError(
            f"amplitude = {amplitude:g} m/s: must be finite, magnitude at most {MAX_MAGNITUDE:g}"
        )
    return amplitude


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
    gradient = _check_gradient(gradient if profile == "1-cos" else GRADIENT_RANGE[1])
    if amplitude is None:
        amplitude = true_gust_velocity(design_gust_velocity(gradient, altitude, flight_profile_factor), model)
    amplitude = _check_amplitude(amplitude)
    shape = gradient if profile == "1-cos" else None
    default = (default_duration(model, airspeed, shape), sample_interval(model, airspeed, shape))
    times = _times(duration, time_step, airspeed, default)
    step = times[1] - times[0]
    gust = one_minus_cosine(times, airspeed, gradient, amplitude) if shape else np.full(times.size, amplitude)
    outputs = _respond(loop, gust[None], step, airspeed)[0]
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

    def to_frame(self) -> pd.DataFrame:
        """Columns ``gradient, gust_velocity`` and the peak of each of `OUTPUT_COLUMNS`."""
        data = {"gradient": self.gradients, "gust_velocity": self.velocities}
        return pd.DataFrame(data | dict(zip(OUTPUT_COLUMNS, self.peaks.T)))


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
    if (
        isinstance(gradients, bool)
        or not isinstance(gradients, (int, np.integer))
        or not 2 <= gradients <= 1000
    ):
        raise ParameterError(f"gradients = {gradients!r}: must be an integer from 2 to 1000")
    airspeed = gust_airspeed(model, airspeed)
    loop = gust_loop(model, airspeed, controller=controller, closed_loop=closed_loop)
    grid = np.geomspace(*GRADIENT_RANGE, int(gradients))
    if amplitude is None:
        velocities = np.array(
            [
                true_gust_velocity(design_gust_velocity(h, altitude, flight_profile_factor), model)
                for h in grid
            ]
        )
    else:
        velocities = np.full(grid.size, _check_amplitude(amplitude))
    default = (default_duration(model, airspeed, grid[-1]), sample_interval(model, airspeed, grid[0]))
    times = _times(duration, time_step, airspeed, default)
    step = times[1] - times[0]
    gusts = np.stack([one_minus_cosine(times, airspeed, h, v) for h, v in zip(grid, velocities)])
    outputs = _respond(loop, gusts, step, airspeed)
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


# --- continuous turbulence --------------------------------------------------------------------------


def von_karman(omega, airspeed: float, sigma: float = 1.0, scale: float = SCALE_LENGTH) -> np.ndarray:
    """One-sided von Kármán PSD of the vertical gust in time frequency ω (rad/s) at airspeed U (m/s):
    ``Φ(ω) = Φ_w(ω/U)/U`` with ``Φ_w(Ω) = σ² (L/π)[1 + (8/3)(1.339 L Ω)²] / [1 + (1.339 L Ω)²]^(11/6)``,
    (m/s)² per rad/s; its integral over ω ≥ 0 is σ²."""
    x = (1.339 * scale / airspeed) * np.asarray(omega, dtype=float)
    return sigma**2 * scale / (math.pi * airspeed) * (1 + (8 / 3) * x**2) / (1 + x**2) ** (11 / 6)


def dryden(omega, airspeed: float, sigma: float = 1.0, scale: float = SCALE_LENGTH) -> np.ndarray:
    """One-sided Dryden PSD of the vertical gust, ``σ² (L/(πU)) (1 + 3 T²ω²) / (1 + T²ω²)²``, T = L/U."""
    x = (scale / airspeed) * np.asarray(omega, dtype=float)
    return sigma**2 * scale / (math.pi * airspeed) * (1 + 3 * x**2) / (1 + x**2) ** 2


def dryden_filter(airspeed: float, sigma: float = 1.0, scale: float = SCALE_LENGTH) -> control.StateSpace:
    """The shaping filter ``σ √(L/U) (1 + √3 T s) / (1 + T s)²`` (T = L/U) whose output, driven by
    white noise of unit intensity, has the one-sided PSD `dryden` (variance σ²)."""
    t = scale / airspeed
    gain = sigma * math.sqrt(t)
    a = np.array([[-2 / t, -1 / t**2], [1.0, 0.0]])
    b = np.array([[1.0], [0.0]])
    c = gain * np.array([[math.sqrt(3) / t, 1 / t**2]])
    return control.ss(a, b, c, 0.0, inputs=["noise"], outputs=["w_gust"], name="dryden")


@dataclass(frozen=True, eq=False)
class Turbulence(Result):
    """Continuous-turbulence statistics of each output (`OUTPUT_COLUMNS`).

    Attributes
    ----------
    a_bar : ndarray, shape (7,)
        ``Ā = σ_y / σ_w``: per m/s of gust RMS (N·m, N, N·m, m, rad, N, N·m per m/s).
    n0 : ndarray, shape (7,)
        Rice's characteristic frequency ``σ_ẏ / (2π σ_y)``, Hz (inf where the load follows the gust
        without lag, so that σ_ẏ is unbounded).
    intensity : float
        U_σ, m/s TAS.
    spectrum, method : str
    frequencies : ndarray, shape (F,)
        rad/s, where `psd` is given.
    gust_psd : ndarray, shape (F,)
        One-sided PSD of the gust at U_σ, (m/s)² per rad/s.
    psd : ndarray, shape (F, 7)
        One-sided PSD of each output at U_σ, (unit)² per rad/s.
    airspeed : float
    closed_loop : bool
    """

    a_bar: np.ndarray
    n0: np.ndarray
    intensity: float
    spectrum: str
    method: str
    frequencies: np.ndarray
    gust_psd: np.ndarray
    psd: np.ndarray
    airspeed: float
    closed_loop: bool

    def psd_frame(self) -> pd.DataFrame:
        """Columns ``frequency`` (rad/s), ``gust_velocity`` and `OUTPUT_COLUMNS`: one-sided PSDs at U_σ,
        (unit)² per rad/s."""
        data = {"frequency": self.frequencies, "gust_velocity": self.gust_psd}
        return pd.DataFrame(data | dict(zip(OUTPUT_COLUMNS, self.psd.T)))

    @property
    def design_load(self) -> np.ndarray:
        """``U_σ Ā`` of each output."""
        return self.intensity * self.a_bar

    def to_dict(self) -> dict:
        """``profile, airspeed, closed_loop, spectrum, method, intensity`` and per output ``A_bar``, ``N0``,
        ``design_load``; ``peaks`` are the design loads (and U_σ for the gust velocity)."""
        frame = self.to_frame().set_index("output")
        design = frame["design_load"].to_dict()
        return {
            "profile": "turbulence",
            "airspeed": self.airspeed,
            "closed_loop": self.closed_loop,
            "spectrum": self.spectrum,
            "method": self.method,
            "intensity": self.intensity,
            "A_bar": frame["A_bar"].to_dict(),
            "N0": frame["N0"].to_dict(),
            "design_load": design,
            "peaks": {"gust_velocity": self.intensity} | design,
        }

    def to_frame(self) -> pd.DataFrame:
        """Columns ``output, A_bar, N0, design_load``."""
        return pd.DataFrame(
            {
                "output": list(OUTPUT_COLUMNS),
                "A_bar": self.a_bar,
                "N0": self.n0,
                "design_load": self.design_load,
            }
        )

    def plot(self, ax=None):
        """The PSD of the root loads (`aeroflex.plotting.loads.load_psd_plot`)."""
        return load_psd_plot([self], ax=ax)


def _shaped(
    loop: control.StateSpace, shaping: control.StateSpace
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C)`` of the loop in series after the shaping filter: white noise in, outputs out, the
    gust velocity as the last output."""
    a, b, c, d = loop.A, loop.B, loop.C, loop.D
    af, bf, cf = shaping.A, shaping.B, shaping.C
    m, f = a.shape[0], af.shape[0]
    big_a = np.block([[a, b @ cf], [np.zeros((f, m)), af]])
    big_b = np.vstack([np.zeros((m, 1)), bf])
    big_c = np.vstack([np.hstack([c, d @ cf]), np.hstack([np.zeros((1, m)), cf])])
    return big_a, big_b, big_c


def _lyapunov(loop: control.StateSpace, shaping: control.StateSpace) -> tuple[np.ndarray, np.ndarray]:
    """σ_y and σ_ẏ (inf where unbounded) of the loop driven by the shaping filter's output."""
    big_a, big_b, big_c = _shaped(loop, shaping)
    big_c = big_c[:-1]
    cov = scipy.linalg.solve_continuous_lyapunov(big_a, -big_b @ big_b.T)
    sigma = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", big_c, cov, big_c), 0.0))
    rate_c = big_c @ big_a
    rate = np.sqrt(np.maximum(np.einsum("ij,jk,ik->i", rate_c, cov, rate_c), 0.0))
    direct = np.abs(big_c @ big_b)[:, 0] > 1e-12 * np.maximum(
        np.abs(big_c).max(axis=1) * np.abs(big_b).max(), 1e-300
    )
    return sigma, np.where(direct, np.inf, rate)


def _frequency_grid(poles: np.ndarray, airspeed: float, scale: float) -> np.ndarray:
    """Log-spaced rad/s from well below the gust's corner to well above the fastest of the loop's
    `poles`, refined around every lightly damped one (points ``Im λ + |Re λ| tan θ``), so resonances
    are resolved."""
    low = 1e-3 * airspeed / scale
    high = 1e2 * max(np.abs(poles).max(), airspeed / scale)
    grid = [np.geomspace(low, high, 2000)]
    theta = np.linspace(-1.55, 1.55, 61)
    for pole in poles[poles.imag > 0]:
        points = pole.imag + abs(pole.real) * np.tan(theta)
        grid.append(points[(points > low) & (points < high)])
    return np.unique(np.concatenate(grid))


TURBULENCE_RTOL = 1e-6
"""Relative accuracy of the frequency integrals of σ and σ_ẏ (adaptive Gauss–Kronrod)."""


def _breakpoints(poles: np.ndarray, airspeed: float, scale: float) -> np.ndarray:
    """Where the turbulence integrands change fast, rad/s: around every oscillatory pole of the loop
    (``Im λ + j |Re λ|``, j = 0, ±1, ±3, ±10), at the gust's corner U/L, and the start of the tail."""
    corner = airspeed / scale
    oscillatory = poles[poles.imag > 0]
    around = (
        oscillatory.imag[:, None] + np.abs(oscillatory.real)[:, None] * np.array([-10, -3, -1, 0, 1, 3, 10])
    ).ravel()
    high = 1e2 * max(np.abs(poles).max(), corner)
    points = np.concatenate([around, corner * np.array([0.1, 1.0, 10.0]), [high]])
    return points[(points > 0) & (points <= high)]


def _statistics(response, gust_shape, breakpoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """σ and σ_ẏ per unit gust RMS of each output: ``∫₀^∞ |H|² Φ dω`` and ``∫₀^∞ ω² |H|² Φ dω``,
    square-rooted, to `TURBULENCE_RTOL` (inf where the integral diverges)."""

    def density(omega: np.ndarray) -> np.ndarray:
        weighted = response(omega) * gust_shape(omega)[:, None]
        return np.hstack([weighted, weighted * (omega**2)[:, None]])

    integrals = integrate_half_line(density, breakpoints, rtol=TURBULENCE_RTOL)
    k = integrals.size // 2
    return np.sqrt(integrals[:k]), np.sqrt(integrals[k:])


def turbulence(
    model: Model,
    *,
    airspeed: float | None = None,
    spectrum: str = "von-karman",
    altitude: float = 0.0,
    flight_profile_factor: float = 1.0,
    intensity: float | None = None,
    scale: float = SCALE_LENGTH,
    controller: Controller | control.StateSpace | None = None,
    closed_loop: bool = True,
    psd: bool = True,
    exact: bool = False,
) -> Turbulence:
    """Ā, N₀ and the design loads U_σ Ā of CS-25.341(b) at airspeed U (m/s).

    ``spectrum="dryden"`` solves a Lyapunov equation of the loop with the rational shaping filter
    (exact); ``"von-karman"`` integrates ``|H(iω)|² Φ(ω)`` over frequency on a grid that resolves every
    resonance. With ``exact=True`` H is the exact-aerodynamics response (Theodorsen's C(k) and Sears'
    function, `aeroflex.loads.plant.exact_gust_response`) and both spectra are integrated. `intensity`
    overrides U_σ (m/s TAS). The wing must be stable at U. ``psd=False`` skips the PSDs of a Dryden
    (the statistics do not need them; `Turbulence.frequencies` and `Turbulence.psd` are then empty).
    """
    if spectrum not in SPECTRA:
        raise ParameterError(f"spectrum = {spectrum!r}: must be one of {', '.join(SPECTRA)}")
    airspeed = gust_airspeed(model, airspeed)
    loop = gust_loop(model, airspeed, controller=controller, closed_loop=closed_loop)
    poles = np.linalg.eigvals(loop.A)
    abscissa = poles.real.max()
    if abscissa >= 0:
        raise ParameterError(
            f"airspeed = {airspeed:g} m/s: the wing is not stable there (spectral abscissa {abscissa:.3g} 1/s); "
            "turbulence statistics need a stable loop"
        )
    u_sigma = (
        turbulence_intensity(altitude, flight_profile_factor)
        if intensity is None
        else _check_amplitude(intensity)
    )
    if not u_sigma > 0:
        raise ParameterError(f"intensity = {u_sigma:g} m/s: a turbulence RMS U_sigma must be > 0")
    integrate = exact or spectrum == "von-karman"

    def response(omega: np.ndarray) -> np.ndarray:
        if exact:
            return (
                np.abs(
                    exact_gust_response(
                        model, airspeed, omega, controller=controller, closed_loop=closed_loop
                    )
                )
                ** 2
            )
        return np.abs(loop.frequency_response(omega, squeeze=False).complex[:, 0, :].T) ** 2

    def gust_shape(omega: np.ndarray) -> np.ndarray:
        return (von_karman if spectrum == "von-karman" else dryden)(omega, airspeed, 1.0, scale)

    if integrate:
        sigma, rate = _statistics(response, gust_shape, _breakpoints(poles, airspeed, scale))
        method = "frequency-domain integration" + (", exact C(k) and Sears" if exact else "")
    else:
        sigma, rate = _lyapunov(loop, dryden_filter(airspeed, 1.0, scale))
        method = "Lyapunov equation"
    omega = _frequency_grid(poles, airspeed, scale) if psd else np.zeros(0)
    shape = gust_shape(omega)
    psd = (response(omega) if omega.size else np.zeros((0, 7))) * (u_sigma**2 * shape)[:, None]
    gust_psd = u_sigma**2 * shape
    with np.errstate(divide="ignore", invalid="ignore"):
        n0 = np.where(sigma > 0, rate / (2 * math.pi * sigma), np.nan)
    return Turbulence(sigma, n0, u_sigma, spectrum, method, omega, gust_psd, psd, airspeed, closed_loop)


def turbulence_record(
    model: Model,
    *,
    airspeed: float | None = None,
    duration: float = 600.0,
    time_step: float = 0.01,
    records: int = 1,
    seed: int = 0,
    intensity: float = 1.0,
    scale: float = SCALE_LENGTH,
    controller: Controller | None = None,
    closed_loop: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Simulated records of Dryden turbulence of RMS `intensity` (m/s) and the wing's outputs.

    The loop with the shaping filter is sampled exactly: ``z_{k+1} = e^{AΔt} z_k + n_k`` with ``n_k``
    Gaussian of the covariance ``∫₀^Δt e^{As} B Bᵀ e^{Aᵀs} ds`` (Van Loan's matrix exponential), so every
    sample has the statistics of the continuous process whatever the step; the records start at rest.

    Returns
    -------
    gust : ndarray, shape (records, T)
        m/s.
    outputs : ndarray, shape (records, 7, T)
        `OUTPUT_COLUMNS`.
    """
    airspeed = gust_airspeed(model, airspeed)
    loop = gust_loop(model, airspeed, controller=controller, closed_loop=closed_loop)
    big_a, big_b, big_c = _shaped(loop, dryden_filter(airspeed, intensity, scale))
    times = _times(duration, time_step, airspeed, (duration, time_step))
    size = big_a.shape[0]
    check_memory(8.0 * times.size * records * (big_c.shape[0] + size), "this turbulence record")
    van_loan = scipy.linalg.expm(
        np.block([[-big_a, big_b @ big_b.T], [np.zeros((size, size)), big_a.T]]) * time_step
    )
    transition = van_loan[size:, size:].T
    covariance = transition @ van_loan[:size, size:]
    values, vectors = np.linalg.eigh(0.5 * (covariance + covariance.T))
    root = vectors * np.sqrt(np.clip(values, 0.0, None))
    rng = np.random.default_rng(seed)
    state = np.zeros((size, records))
    out = np.empty((times.size, big_c.shape[0], records))
    for k in range(times.size):
        out[k] = big_c @ state
        state = transition @ state + root @ rng.standard_normal((size, records))
    out = np.moveaxis(out, 0, -1)  # (outputs, records, T)
    return out[-1], np.moveaxis(out[:-1], 1, 0)


# --- what the controller takes off ------------------------------------------------------------------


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
