"""Time grids of gust responses: the step from what the gust excites, the duration from the slowest mode,
and the airspeeds a gust analysis accepts."""

from __future__ import annotations

import math

import numpy as np

from ..model import Model
from ..parameters import MAX_MAGNITUDE, ParameterError

__all__ = [
    "MAX_SAMPLES",
    "SAMPLES_PER_PERIOD",
    "SAMPLES_PER_GUST",
    "GUST_BANDWIDTH",
    "sample_interval",
    "resolved_frequency",
    "default_duration",
]


MAX_SAMPLES = 1_000_000
"""Most time samples of one gust response."""


SAMPLES_PER_PERIOD = 16
"""Samples per period of the sixth in-vacuo mode (the highest a span-uniform gust excites much)."""


SAMPLES_PER_GUST = 50
"""Samples over the 2H of a 1-cosine gust."""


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
        if model.semichord is not None:
            step = min(step, model.semichord / airspeed / 5)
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


def time_grid(
    duration: float | None, step: float | None, airspeed: float, default: tuple[float, float]
) -> np.ndarray:
    """Sample times of a history: `duration` and `step` (s), each defaulting to `default`'s. A grid
    over `MAX_SAMPLES` names what set it: the options given, or else the airspeed whose time scales
    set the defaults."""
    given = [name for name, value in (("duration", duration), ("time_step", step)) if value is not None]
    duration = default[0] if duration is None else duration
    step = default[1] if step is None else step
    if not (math.isfinite(duration) and duration > 0):
        raise ParameterError(f"duration = {duration!r} s: must be a finite number > 0")
    if not (math.isfinite(step) and step > 0):
        raise ParameterError(f"time_step = {step!r} s: must be a finite number > 0")
    count = math.floor(duration / step + 1e-9) + 1
    if count > MAX_SAMPLES and given:
        what = {"duration": f"duration = {duration:g} s", "time_step": f"time_step = {step:.3g} s"}
        other = {
            "duration": f"at a time step of {step:.3g} s",
            "time_step": f"over a duration of {duration:g} s",
        }
        shown = " and ".join(what[n] for n in given) + (
            "" if len(given) == 2 else f" {other[given[0]]} (the default)"
        )
        raise ParameterError(
            f"{shown} (airspeed {airspeed:g} m/s) is {count:.3g} samples, more than the {MAX_SAMPLES} one response "
            "takes; shorten the duration or lengthen the step"
        )
    if count > MAX_SAMPLES:
        raise ParameterError(
            f"airspeed = {airspeed:g} m/s: its gust history ({duration:.3g} s of the slowest mode at steps of "
            f"{step:.3g} s for the fastest the gust excites) is {count:.3g} samples, more than the {MAX_SAMPLES} "
            "one response takes; give its duration and time step, or a lower airspeed (or U_ref)"
        )
    return np.arange(max(count, 2)) * step


def check_amplitude(amplitude: float) -> float:
    amplitude = float(amplitude)
    if not (math.isfinite(amplitude) and abs(amplitude) <= MAX_MAGNITUDE):
        raise ParameterError(
            f"amplitude = {amplitude:g} m/s: must be finite, magnitude at most {MAX_MAGNITUDE:g}"
        )
    return amplitude
