"""Where the loop through the flaps is stable: its spectral abscissa against airspeed, its unstable
windows and its flutter speed (docs/flaps.md, "Flutter through the flaps").

A tip law flown through flaps need not be stable at low airspeed: the static allocation grows as 1/q,
and the flaps, apart from the tip where the law measures, can feed a high mode. So the search reports
every unstable window in the range, not only the first crossing.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import control
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import scipy.optimize
from control import ControlPlot

from ..aero.theodorsen import RationalLag, theodorsen
from ..analysis.spectrum import Spectrum, kelvin_voigt_cutoff, sort_eigenvalues
from ..core.errors import NumericalError, ParameterError
from ..core.results import Result
from ..model import Model
from ..parameters import Controller, check_speed_range
from ..plotting.flutter import loop_stability_plot
from ..spanwise import Flap
from .allocation import flap_loop
from .plant import flaps_of

__all__ = [
    "LoopWindow",
    "LoopStability",
    "loop_stability",
    "loop_spectrum",
    "exact_edge",
    "law_name",
    "LOWEST_FRACTION",
]

LOWEST_FRACTION = 1e-3
"""The scan starts at least at this fraction of the range's top: the allocation grows as 1/q."""

STRIP_VALID_K = 3.0
"""Highest reduced frequency k = ωb/U at which aeroflex states a finding of strip theory: the table of the
lattice's forces puts its resolution up to k = 3, where wings flutter, and a mode of k ≈ 40 (a 470 Hz
mode at 70 m/s) is a wavelength of a tenth of the chord."""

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
        Magnitude of the imaginary part of the rightmost eigenvalue at the window's start (at the range's lowest airspeed if it
        starts below), rad/s.
    reduced_frequency : float or None
        k = ω b / U of that eigenvalue there (None for the coefficient law, which has no chord).
    resolved : bool
        Whether that k lies where the aerodynamics holds (`valid_reduced_frequency`): a window of a mode
        beyond it is the model's extrapolation, not a finding.
    """

    start: float | None
    end: float | None
    frequency: float
    reduced_frequency: float | None = None
    resolved: bool = True


@dataclass(frozen=True, eq=False)
class LoopStability(Result):
    """The loop through the flaps over a range of airspeeds (`loop_stability`).

    Attributes
    ----------
    airspeeds : ndarray
        The scanned airspeeds, m/s.
    abscissa, frequency : ndarray
        Real part (1/s) and magnitude of the imaginary part (rad/s) of the rightmost eigenvalue at each.
    windows : tuple of LoopWindow
        With the lag states' C(k) (the scan's).
    speed_range : tuple of float
        m/s.
    flaps : tuple of Flap
    law : str
        What closes the loop.
    exact_windows : tuple of LoopWindow, optional
        The same windows with Theodorsen's exact C(k) at each edge (`exact_edge`); None if not computed.
    """

    airspeeds: np.ndarray
    abscissa: np.ndarray
    frequency: np.ndarray
    windows: tuple[LoopWindow, ...]
    speed_range: tuple[float, float]
    flaps: tuple[Flap, ...]
    law: str
    exact_windows: tuple[LoopWindow, ...] | None = None

    @property
    def speed(self) -> float | None:
        """The lowest airspeed (m/s) where the loop, stable just below, loses stability; None if it
        never does in the range."""
        return _first_start(self.windows)

    @property
    def exact_speed(self) -> float | None:
        """`speed` with Theodorsen's exact C(k) (`exact_windows`); None if not computed or none."""
        return None if self.exact_windows is None else _first_start(self.exact_windows)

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
        begin = (
            "" if self.stable_from == lo else f"unstable below {self.stable_from:.6g} m/s{self._lower_note}; "
        )
        end = "no flutter in range" if self.speed is None else f"flutter at {self.speed:.10g} m/s"
        return f"{begin}{end}"

    @property
    def lower_edge_resolved(self) -> bool:
        """Whether the window below `stable_from` (if any) is of a mode the aerodynamics resolves: where it is
        not, `stable_from` is not a finding."""
        first = self.windows[0] if self.windows else None
        return first is None or first.start is not None or first.resolved

    @property
    def _lower_note(self) -> str:
        if self.lower_edge_resolved:
            return ""
        k = self.windows[0].reduced_frequency
        return f" (not resolved: a mode at k = {k:.3g}, beyond where the aerodynamics holds)"

    def to_pandas(self) -> pd.DataFrame:
        """The scan: ``airspeed`` (m/s), ``abscissa`` (1/s), ``frequency`` (rad/s)."""
        return pd.DataFrame(
            {"airspeed": self.airspeeds, "abscissa": self.abscissa, "frequency": self.frequency}
        )

    def to_dict(self) -> dict:
        """``speed, stable_from`` (m/s, null: none), ``lower_edge_resolved``, ``status``, ``windows``
        (``start, end, frequency, reduced_frequency, resolved``),
        ``exact_speed`` and ``exact_windows`` (null: not computed), ``speed_range``, ``law``, ``flaps`` and
        the scan (``airspeed``, ``abscissa``, ``frequency``)."""
        exact = None if self.exact_windows is None else [vars(w).copy() for w in self.exact_windows]
        return {
            "speed": self.speed,
            "exact_speed": self.exact_speed,
            "exact_windows": exact,
            "stable_from": self.stable_from,
            "lower_edge_resolved": self.lower_edge_resolved,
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


def _first_start(windows) -> float | None:
    return next((w.start for w in windows if w.start is not None), None)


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
    exact: bool = False,
) -> LoopStability:
    """The loop `flap_loop` (the law `controller` through the flaps and servos) on `points` airspeeds of
    `speed_range` (m/s, from at least `LOWEST_FRACTION` of its top), refined where the rightmost root
    changes mode (`_scan`), its unstable windows with edges by Brent's method to `SPEED_TOLERANCE`; with
    `exact`, each edge again with Theodorsen's exact C(k) (`exact_edge`).

    A window narrower than the scan's spacing within one mode can be missed; the scan is in the result."""
    lo, hi = check_speed_range(model.parameters, speed_range)
    if not 2 <= points <= 10_000:
        raise ParameterError(f"points = {points}: must be from 2 to 10000")
    flaps = flaps_of(model, flaps)
    options = dict(controller=controller, flaps=flaps, servos=servos)
    speeds, roots = _scan(model, np.linspace(max(lo, LOWEST_FRACTION * hi), hi, points), options)
    unstable = roots.real >= 0

    def edge(i: int) -> float:
        return scipy.optimize.brentq(
            lambda u: _rightmost(model, u, options).real, speeds[i - 1], speeds[i], xtol=SPEED_TOLERANCE
        )

    valid, b = valid_reduced_frequency(model), model.semichord

    def window(start: float | None, end: float | None, frequency: float) -> LoopWindow:
        if b is None:  # the coefficient law has no chord: no k to judge it by
            return LoopWindow(start, end, frequency)
        k = frequency * b / (speeds[0] if start is None else start)
        return LoopWindow(start, end, frequency, float(k), bool(k <= valid))

    windows, start, frequency = [], None, float(abs(roots[0].imag))
    for i in range(1, speeds.size):
        if unstable[i] and not unstable[i - 1]:
            start = edge(i)
            frequency = abs(_rightmost(model, start, options).imag)
        elif unstable[i - 1] and not unstable[i]:
            windows.append(window(start, edge(i), frequency))
    if unstable[-1]:
        windows.append(window(start, None, frequency))
    exact_windows = tuple(_exact_window(model, w, options) for w in windows) if exact else None
    return LoopStability(
        speeds,
        roots.real,
        np.abs(roots.imag),
        tuple(windows),
        (lo, hi),
        tuple(flaps),
        law_name(model, controller),
        exact_windows,
    )


MODE_CHANGE = 0.2
"""Neighbouring airspeeds of the scan whose rightmost roots differ in frequency by more than this
(relative) are a change of the mode that leads: the step between them is halved, since a stable window
may lie where one mode hands over to the other."""

MAX_HALVINGS = 8
"""How often a step is halved at most (1/256 of the scan's spacing)."""


def _scan(model: Model, speeds: np.ndarray, options: dict) -> tuple[np.ndarray, np.ndarray]:
    """The rightmost root at `speeds` (m/s) and between them where the leading mode changes (`MODE_CHANGE`),
    each such step halved up to `MAX_HALVINGS` times."""
    roots = np.array([_rightmost(model, u, options) for u in speeds])
    for _ in range(MAX_HALVINGS):
        frequency = np.abs(roots.imag)
        jump = np.abs(np.diff(frequency)) > MODE_CHANGE * np.maximum(
            np.maximum(frequency[:-1], frequency[1:]), 1e-9
        )
        if not jump.any():
            break
        middle = 0.5 * (speeds[:-1][jump] + speeds[1:][jump])
        speeds = np.concatenate([speeds, middle])
        roots = np.concatenate([roots, [_rightmost(model, u, options) for u in middle]])
        order = np.argsort(speeds)
        speeds, roots = speeds[order], roots[order]
    return speeds, roots


def valid_reduced_frequency(model: Model) -> float:
    """The highest k = ωb/U at which the model's aerodynamics holds: the lattice's resolved k (past it the
    table goes on with strips), `STRIP_VALID_K` for strip theory."""
    table = model.force_table() if model.parameters.aero.doublet_lattice else None
    return STRIP_VALID_K if table is None else float(table.description.get("resolved_k", STRIP_VALID_K))


def _exact_window(model: Model, window: LoopWindow, options: dict) -> LoopWindow:
    edges = [
        None if u is None else exact_edge(model, u, abs(_rightmost(model, u, options).imag), **options)
        for u in (window.start, window.end)
    ]
    frequency = window.frequency if edges[0] is None else edges[0][1]
    return dataclasses.replace(
        window,
        start=None if edges[0] is None else edges[0][0],
        end=None if edges[1] is None else edges[1][0],
        frequency=frequency,
    )


def _loop_parts(model: Model, airspeed: float, options: dict) -> tuple[np.ndarray, np.ndarray]:
    """``A₀, A₁`` of the loop's state matrix ``A₀ + C∞ A₁``: it is affine in the lag form's C∞, the
    one place C(k) enters apart from the lag states (docs/flaps.md, "Exact C(k)")."""
    lag = model.lag
    a = [
        flap_loop(model.with_lag(RationalLag(c, lag.gains, lag.poles, lag.name)), airspeed, **options).A
        for c in (0.0, 1.0)
    ]
    return a[0], a[1] - a[0]


EXACT_TOLERANCE = 1e-10
"""Largest residual ``|λ − iω| / ω`` of an `exact_edge`."""


def exact_edge(model: Model, airspeed: float, frequency: float, **options) -> tuple[float, float]:
    """The airspeed U (m/s) and frequency ω (rad/s) near a stability edge of `flap_loop` (`airspeed`,
    `frequency`: the lag states' edge) where the loop has the eigenvalue iω with Theodorsen's exact
    C(k), k = ωb/U. The lag form's C∞ is set at each (U, ω) so that C∞ + Σ Aᵢ/(ik + βᵢ) = C(k): on the
    imaginary axis, where an edge lies, the lag states then make the exact C(k). A static edge (ω = 0,
    where the forms are exact) is returned as it is. Solved by Powell's hybrid method on (U, ω), checked
    by its residual (`EXACT_TOLERANCE`)."""
    lag, b = model.lag, model.semichord
    if lag is None:
        raise ParameterError(
            "exact C(k): the loop has no Theodorsen lag states (the coefficient law, or the doublet lattice, whose "
            "flutter through flaps p-k gives: aeroflex.actuation.lattice.lattice_flutter)"
        )
    if not frequency > 1e-9 * airspeed / b:
        return airspeed, frequency

    def residual(x: np.ndarray) -> list[float]:
        u, w = x[0] * airspeed, x[1] * frequency
        k = w * b / u
        c = complex(theodorsen(k)) - complex(np.sum(lag.gains / (1j * k + lag.poles)))
        a0, a1 = _loop_parts(model, u, options)
        values = np.linalg.eigvals(a0 + c * a1)
        r = (values[np.argmin(np.abs(values - 1j * w))] - 1j * w) / frequency
        return [r.real, r.imag]

    found = scipy.optimize.root(residual, [1.0, 1.0], method="hybr", options={"xtol": 1e-13})
    if not np.hypot(*residual(found.x)) <= EXACT_TOLERANCE:
        raise NumericalError(
            f"exact C(k) near {airspeed:.6g} m/s, {frequency:.6g} rad/s: the edge did not converge "
            f"(residual {np.hypot(*residual(found.x)):.2e}); the lag states' edge stands"
        )
    return float(found.x[0] * airspeed), float(found.x[1] * frequency)


def loop_spectrum(
    model: Model,
    airspeed: float | None = None,
    *,
    controller: Controller | control.StateSpace | None = None,
    flaps=None,
    servos=None,
) -> Spectrum:
    """The sorted eigenvalues of `flap_loop` at airspeed U (m/s, default U_ref): the wing, the flaps'
    lags, the servos and the controller, as `aeroflex.analysis.spectrum.spectrum_of` gives the wing's."""
    p = model.parameters
    airspeed = p.airspeed(airspeed)
    loop = flap_loop(model, airspeed, controller=controller, flaps=flaps, servos=servos)
    values = sort_eigenvalues(np.linalg.eigvals(loop.A))
    return Spectrum(values, model.order, airspeed, True, kelvin_voigt_cutoff(p), p)


def law_name(model: Model, controller: Controller | control.StateSpace | None) -> str:
    """What closes a loop through the flaps, in words."""
    if isinstance(controller, control.StateSpace):
        return f"the controller {controller.name} ({controller.nstates} states)"
    c = controller or model.parameters.controller
    return f"the PD law k1 = {c.k1:g} N·s/m, k2 = {c.k2:g} N·m·s/rad by static allocation"
