"""The flutter summary as NASTRAN's SOL 145 prints it, for every method (docs/aerodynamics.md, "The flutter
summary"): per mode, at each velocity, the reduced frequency KFREQ = ω b / V, the damping g, the frequency
and the complex eigenvalue; and where g crosses zero, the crossing interpolated between the velocities
with its slope dg/dV.

p-k follows each mode by shape and distance (`aeroflex.analysis.pk`), the state space by eigenvector
(`aeroflex.analysis.locus`), so a mode keeps its name through crossings that look alike. The k method's
modes are its eigenvalues ordered by frequency at each k (NASTRAN's K method does the same), and its
g is the artificial damping, physical only where it is zero.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..core.results import Result
from ..plotting.flutter import summary_plot
from .flutter import Boundary
from .locus import airspeed_locus
from .pk import KFlutter, PkResult, k_table, speed_unit

__all__ = ["FlutterSummary", "flutter_summary", "k_sweep_summary", "ZERO_DAMPING"]

ZERO_DAMPING = 1e-9
"""``|g|`` below which a point is on neither side of zero (an undamped structure at rest)."""


@dataclass(frozen=True, eq=False)
class FlutterSummary(Result):
    """The flutter summary of one analysis, mode by mode.

    Attributes
    ----------
    method : str
        ``"pk"``, ``"k"`` or ``"state-space"``.
    labels : tuple of str
        One per mode.
    velocity : ndarray, shape (m, modes)
        Airspeed of each point of each mode (the k method's differ by mode), m/s or the file's units.
    roots : ndarray of complex, shape (m, modes)
        The complex eigenvalue p = ω (g/2 + i), 1/s (the k method's from its ω and g).
    semichord : float
        b of KFREQ, m.
    speed_unit : str
    """

    method: str
    labels: tuple[str, ...]
    velocity: np.ndarray
    roots: np.ndarray
    semichord: float
    speed_unit: str = "m/s"

    @property
    def damping(self) -> np.ndarray:
        """g = 2 Re p / ``|Im p|``."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 2 * self.roots.real / np.abs(self.roots.imag)

    @property
    def kfreq(self) -> np.ndarray:
        """KFREQ = ``|Im p|`` b / V."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.roots.imag) * self.semichord / self.velocity

    def crossings(self) -> list[dict]:
        """Every zero of g between two velocities of a mode, linearly interpolated: ``mode``,
        ``velocity``, ``frequency_hz``, ``kfreq``, ``slope`` (dg/dV per unit speed) and ``direction``
        (``"unstable"`` as g rises through zero, ``"stable"`` as it falls)."""
        g, found = self.damping, []  # a point left out (NaN) is on neither side
        for j, label in enumerate(self.labels):
            ok = np.isfinite(g[:, j]) & np.isfinite(self.velocity[:, j])
            u, gj, w = self.velocity[ok, j], g[ok, j], np.abs(self.roots[ok, j].imag)
            signs = np.sign(np.where(np.abs(gj) > ZERO_DAMPING, gj, 0.0))  # round-off at rest is no crossing
            for i in np.flatnonzero(signs[:-1] * signs[1:] < 0):
                t = gj[i] / (gj[i] - gj[i + 1])
                speed = u[i] + t * (u[i + 1] - u[i])
                omega = w[i] + t * (w[i + 1] - w[i])
                found.append(
                    {
                        "mode": label,
                        "velocity": float(speed),
                        "frequency_hz": float(omega / (2 * math.pi)),
                        "kfreq": float(omega * self.semichord / speed),
                        "slope": float((gj[i + 1] - gj[i]) / (u[i + 1] - u[i])),
                        "direction": "unstable" if gj[i + 1] > gj[i] else "stable",
                    }
                )
        return sorted(found, key=lambda c: c["velocity"])

    def to_pandas(self) -> pd.DataFrame:
        """Long table: ``mode``, ``velocity``, ``kfreq``, ``damping_g``, ``frequency_hz``, ``real`` and
        ``imag`` (the complex eigenvalue, 1/s)."""
        m, n = self.roots.shape
        return pd.DataFrame(
            {
                "mode": np.tile(np.array(self.labels, dtype=object), m),
                "velocity": self.velocity.ravel(),
                "kfreq": self.kfreq.ravel(),
                "damping_g": self.damping.ravel(),
                "frequency_hz": (np.abs(self.roots.imag) / (2 * math.pi)).ravel(),
                "real": self.roots.real.ravel(),
                "imag": self.roots.imag.ravel(),
            }
        )

    def to_dict(self) -> dict:
        """``method``, ``speed_unit``, ``semichord``, the ``crossings`` and the ``modes``, each
        ``{mode, points}`` with the points' `to_pandas` columns."""
        table = self.to_pandas()
        modes = [
            {"mode": label, "points": table[table["mode"] == label].drop(columns="mode").to_dict("records")}
            for label in self.labels
        ]
        return {
            "method": self.method,
            "speed_unit": self.speed_unit,
            "semichord": self.semichord,
            "crossings": self.crossings(),
            "modes": modes,
        }

    def text(self) -> str:
        """The summary as NASTRAN's flutter summary prints it: a block per mode, then the crossings."""
        lines = []
        g, kfreq = self.damping, self.kfreq
        for j, label in enumerate(self.labels):
            lines += [
                f"FLUTTER SUMMARY, {self.method.upper()} METHOD, POINT = {j + 1}: {label}",
                f"  {'KFREQ':>11} {'VELOCITY':>13} {'DAMPING':>12} {'FREQUENCY':>12} {'COMPLEX EIGENVALUE':>30}",
            ]
            for i in np.flatnonzero(np.isfinite(self.velocity[:, j])):
                p = self.roots[i, j]
                lines.append(
                    f"  {kfreq[i, j]:11.4e} {self.velocity[i, j]:13.6e} {g[i, j]:12.4e} "
                    f"{abs(p.imag) / (2 * math.pi):12.4e} {p.real:14.6e} {p.imag:15.6e}"
                )
        lines.append(f"g = 0 CROSSINGS (velocity in {self.speed_unit}, frequency Hz, slope dg/dV)")
        for c in self.crossings():
            lines.append(
                f"  {c['mode']}: {c['direction']} at {c['velocity']:.6g}, {c['frequency_hz']:.5g} Hz, "
                f"KFREQ {c['kfreq']:.4g}, slope {c['slope']:.4g}"
            )
        return "\n".join(lines)

    def plot(self, ax=None, *, title: str | None = None):
        """The V-g-f diagram of every mode, with the crossings and the 3 % line
        (`aeroflex.plotting.flutter.summary_plot`)."""
        return summary_plot(self, ax, title=title)


def flutter_summary(model, result, *, modes: int = 4) -> FlutterSummary:
    """The flutter summary of a flutter `result` of `model`: a `PkResult` from its own sweep (its modes);
    the k method's (`KFlutter`) and the state space's (`Boundary`) from their table and airspeed locus over
    the result's speed range, the `modes` lowest."""
    if isinstance(result, PkResult):
        velocity = np.repeat(result.airspeed[:, None], len(result.labels), axis=1)
        unit = speed_unit(result.aerodynamics)
        return FlutterSummary("pk", result.labels, velocity, result.roots, _semichord(model), unit)
    if isinstance(result, KFlutter):
        return _k_summary(model, result.speed_range, modes)
    if isinstance(result, Boundary):
        return _state_space_summary(model, result, modes)
    raise TypeError(f"flutter_summary: no summary of a {type(result).__name__}")


def _semichord(model) -> float:
    """b of KFREQ, m: the frequency-domain matrices' or a modal model's, else the parameter set's root
    semichord (0 for the coefficient law, which has no chord)."""
    if hasattr(model, "semichord"):
        return float(model.semichord)
    return float(model.parameters.aero.reference_semichord)


def k_sweep_summary(aero, table: pd.DataFrame) -> FlutterSummary:
    """The flutter summary of a k-method table (`aeroflex.analysis.pk.k_sweep` on `aero`): each mode's
    points in the order of their velocities, its root p = ω (g/2 + i)."""
    wide = table.pivot(index="k", columns="mode")  # one row per k, one column per mode and quantity
    velocity, omega, g = (wide[name].to_numpy() for name in ("airspeed", "frequency", "damping_g"))
    order = np.argsort(velocity[:, 0])  # k falls as the velocity grows
    labels = aero.vacuum[2][: velocity.shape[1]]
    roots = omega * (g / 2 + 1j)
    return FlutterSummary("k", labels, velocity[order], roots[order], aero.semichord, aero.speed_unit)


def _k_summary(model, speed_range, modes: int) -> FlutterSummary:
    (lo, hi), aero, table = k_table(model, speed_range, modes=modes)
    summary = k_sweep_summary(aero, table)
    outside = (summary.velocity < lo) | (summary.velocity > hi)  # the k grid reaches past the range: left out
    return dataclasses.replace(
        summary,
        velocity=np.where(outside, np.nan, summary.velocity),
        roots=np.where(outside, np.nan, summary.roots),
    )


def _state_space_summary(model, result: Boundary, modes: int) -> FlutterSummary:
    locus = airspeed_locus(model, result.speed_range, closed_loop=result.closed_loop)
    lag = locus.lag if locus.lag.size else np.zeros(locus.values.shape[1], dtype=bool)
    keep = [b for b in range(locus.values.shape[1]) if not lag[b] and np.median(locus.values[:, b].imag) > 0]
    keep = sorted(keep, key=lambda b: abs(locus.values[0, b]))[:modes]
    labels = tuple(locus.labels[b] for b in keep)
    velocity = np.repeat(locus.airspeed[:, None], len(keep), axis=1)
    unit = getattr(model, "speed_unit", "m/s")
    return FlutterSummary("state-space", labels, velocity, locus.values[:, keep], _semichord(model), unit)
