"""The closed loop with the servos' limits: saturation and rate limiting of the flap commands, in the
exact-hold scheme of the linear responses (docs/flaps.md, "Limits").

The loop (`aeroflex.actuation.allocation.flap_loop`) is linear; the limits act on each servo's command
r as its saturation to ±δ_max and its rate limiter, ``|c_{k+1} − c_k| ≤ δ̇_max Δt``. The limited command
enters as the loop's own command plus the correction ``s = c − r``, which is zero while no limit acts,
so the response is then the linear one exactly. Inputs are linear between samples (first-order hold,
`aeroflex.analysis.simulate`); at each step the correction solves ``s = Lim(r̂ + M s) − (r̂ + M s)``
by fixed-point iteration, M the O(Δt) effect of s on r within the step. The hinge-moment limit is a
check: the time above it is reported, the servo is not made to stall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from control import ControlPlot

from ..analysis.simulate import hold_maps
from ..core.errors import NumericalError
from ..core.results import Result
from ..plotting.responses import limited_response_plot
from ..spanwise import Flap
from .plant import command_name

__all__ = ["LimitedResponse", "limited_response", "LIMIT_NAMES"]

LIMIT_NAMES = ("deflection", "rate", "hinge_moment")


@dataclass(frozen=True, eq=False)
class LimitedResponse(Result):
    """The loop's response with its limits (`limited_response`).

    Attributes
    ----------
    times : ndarray, shape (T,)
        s.
    outputs : pandas.DataFrame
        The loop's outputs at the samples, one column each.
    flaps : tuple of Flap
    limited : bool
        Whether the limits acted on the commands (False: the linear loop).
    clipped : ndarray of bool, shape (T, flaps, 2)
        Where the saturation (``[..., 0]``) and the rate limiter (``[..., 1]``) cut each command.
    """

    times: np.ndarray
    outputs: pd.DataFrame
    flaps: tuple[Flap, ...]
    limited: bool
    clipped: np.ndarray

    def to_pandas(self) -> pd.DataFrame:
        """``time`` (s), then the outputs."""
        return pd.concat([pd.DataFrame({"time": self.times}), self.outputs], axis=1)

    def activity(self) -> pd.DataFrame:
        """Per flap and limit: the ``limit``, the ``peak`` magnitude of the flap's deflection, rate and
        hinge moment (rad, rad/s, N·m), the time ``active`` (s) the limiter cut the command (for the hinge
        moment: the time above its limit) and when that first happened, ``onset`` (s; NaN: never)."""
        step = self.times[1] - self.times[0] if self.times.size > 1 else 0.0
        rows = []
        for j, flap in enumerate(self.flaps):
            for i, name in enumerate(LIMIT_NAMES):
                values = np.abs(self.outputs[f"{flap.name}_{name}"].to_numpy())
                limit = flap.limits[name]
                if i < 2:
                    beyond = self.clipped[:, j, i]
                else:
                    beyond = values > limit if limit is not None else np.zeros(values.size, bool)
                rows.append(
                    {
                        "flap": flap.name,
                        "quantity": name,
                        "limit": np.nan if limit is None else limit,
                        "peak": float(values.max()),
                        "active": float(beyond.sum() * step),
                        "onset": float(self.times[beyond][0]) if beyond.any() else np.nan,
                    }
                )
        return pd.DataFrame(rows)

    def overshoot_notes(self) -> list[str]:
        """Where a flap's deflection or rate (the servo's output) passes its limit by more than `OVERSHOOT`
        of it, more than a servo's own overshoot of a limited command: the limits hold on the command at
        the samples, and between them the loop moves on by O(Δt²), which a limit near zero makes large
        against it."""
        if not self.limited:
            return []
        notes = []
        for row in self.activity().itertuples():
            if (
                row.quantity != "hinge_moment"
                and np.isfinite(row.limit)
                and row.peak > (1 + OVERSHOOT) * row.limit
            ):
                notes.append(
                    f"flap {row.flap}: the limited {row.quantity} peaks at {row.peak:.4g}, {row.peak / row.limit:.3g} "
                    f"times its limit {row.limit:.4g}, more than a servo overshoots a limited command: the limits "
                    "hold on the command at the samples, and between them the loop moves on by O(time step²); a "
                    "smaller time step brings it down (halving the step quarters it)."
                )
        return notes

    def to_dict(self) -> dict:
        """``limited``, ``activity`` (records of `activity`, NaN as null) and the ``peaks`` of the outputs."""
        table = self.activity()
        activity = table.astype(object).where(table.notna(), None)
        return {
            "limited": self.limited,
            "activity": activity.to_dict(orient="records"),
            "peaks": {name: float(np.abs(self.outputs[name]).max()) for name in self.outputs.columns},
        }

    def plot(self, ax=None, *, flap: str | None = None) -> ControlPlot:
        """A flap's deflection and command against time, with its limit
        (`aeroflex.plotting.responses.limited_response_plot`)."""
        return limited_response_plot(self, flap or self.flaps[0].name, ax)


def _limiter(flaps) -> tuple[np.ndarray, np.ndarray]:
    """The deflection and rate limits of each flap's command (inf where none)."""
    bound = [np.inf if f.max_deflection is None else f.max_deflection for f in flaps]
    rate = [np.inf if f.max_rate is None else f.max_rate for f in flaps]
    return np.array(bound), np.array(rate)


MAX_ITERATIONS = 100

OVERSHOOT = 0.25
"""A limited deflection or rate more than this fraction above its limit is named (`overshoot_notes`): a
servo's own overshoot of a limited command stays below it (under 10 % at damping 0.7 in the gusts of
the tests)."""


def limited_response(
    loop,
    flaps,
    gust: np.ndarray,
    times: np.ndarray,
    *,
    commands: np.ndarray | None = None,
    limits: bool = True,
) -> LimitedResponse:
    """The response of `loop` (`flap_loop`, from rest) to the gust history `gust` (m/s) at uniformly
    spaced `times` (s), with `commands` (rad, shape (T, flaps), default none) added to the law's, the
    sum limited by the flaps' ``max_deflection`` and ``max_rate`` (or not, ``limits=False``)."""
    times, gust = np.asarray(times, dtype=float), np.asarray(gust, dtype=float)
    step = float(times[1] - times[0])
    names = [command_name(f) for f in flaps]
    columns = [loop.input_labels.index(n) for n in names]
    sent = [loop.output_labels.index(n) for n in names]
    a, b, c, d = loop.A, loop.B, loop.C, loop.D
    phi, gamma0, gamma1 = hold_maps(a, b, step)
    bound, rate = _limiter(flaps)
    active = limits and bool(np.isfinite(bound).any() or np.isfinite(rate).any())
    count = len(flaps)
    given = np.zeros((times.size, b.shape[1]))
    given[:, 0] = gust
    if commands is not None:
        given[:, columns] = np.asarray(commands, dtype=float).reshape(times.size, count)
    inputs = given.copy()
    feed = (
        c[sent] @ gamma1[:, columns] + d[np.ix_(sent, columns)] - np.eye(count)
    )  # s -> the unlimited command
    states = np.zeros((times.size, a.shape[0]))
    clipped = np.zeros((times.size, count, 2), dtype=bool)
    correction, previous = np.zeros(count), np.zeros(count)
    for k in range(1, times.size):
        drift = phi @ states[k - 1] + gamma0 @ inputs[k - 1]
        if active:
            free = c[sent] @ (drift + gamma1 @ given[k]) + d[sent] @ given[k]
            correction, previous, clipped[k] = _settle(
                free, feed, correction, previous, bound, rate * step, times[k]
            )
            inputs[k, columns] = given[k, columns] + correction
        states[k] = drift + gamma1 @ inputs[k]
    outputs = states @ c.T + inputs @ d.T
    if not np.isfinite(outputs).all():
        raise NumericalError(
            "the limited response leaves floating point: the loop is unstable at this airspeed"
        )
    frame = pd.DataFrame(outputs, columns=list(loop.output_labels))
    return LimitedResponse(times, frame, tuple(flaps), active, clipped)


def _settle(free, feed, correction, previous, bound, change, time):
    """The correction s with ``s = Lim(r) − r``, ``r = free + feed s``, by fixed-point iteration from the
    last step's; returns it, the limited command and which limits cut it, shape (flaps, 2)."""
    for _ in range(MAX_ITERATIONS):
        raw = free + feed @ correction
        saturated = np.clip(raw, -bound, bound)
        limited = np.clip(saturated, previous - change, previous + change)
        new = limited - raw
        if np.allclose(new, correction, rtol=1e-12, atol=1e-15 * max(1.0, float(np.abs(limited).max()))):
            return new, limited, np.stack([saturated != raw, limited != saturated], axis=-1)
        correction = new
    raise NumericalError(f"the limited command did not settle at t = {time:g} s; use a smaller time step")
