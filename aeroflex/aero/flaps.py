"""Trailing-edge flaps: their span range and chord, thin-aerofoil theory's steady lift and moment per
radian of deflection, and their loads on the wing's Galerkin tests (docs/aerodynamics.md, "Flaps").

A flap spans [y₁, y₂] with a chord fraction c_f; its hinge lies at Theodorsen's c = 1 − 2c_f semichords
aft of mid-chord, at θ_h = arccos(−c) from the leading edge in Glauert's angle. A deflection δ is
positive trailing edge down, which adds lift.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from ..spanwise import along_span
from ..structure.basis import gauss_points

__all__ = ["Flap", "parse_flap", "check_flaps", "flap_loads"]


@dataclass(frozen=True)
class Flap:
    """A trailing-edge flap.

    Parameters
    ----------
    name : str
        Its name (letters, digits, ``_`` and ``-``).
    y1, y2 : float
        The span it covers, m from the root (0 <= y1 < y2 <= l).
    chord_fraction : float
        Its chord over the local chord, in (0, 1).
    """

    name: str
    y1: float
    y2: float
    chord_fraction: float

    def __post_init__(self):
        if not re.fullmatch(r"[A-Za-z][\w-]{0,31}", str(self.name)):
            raise ParameterError(
                f"flap name {self.name!r}: a letter, then up to 31 letters, digits, '_' or '-'"
            )
        for key in ("y1", "y2", "chord_fraction"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ParameterError(f"flap {self.name}: {key} = {value!r} must be a finite number")
        if not 0 < self.chord_fraction < 1:
            raise ParameterError(
                f"flap {self.name}: chord_fraction = {self.chord_fraction!r}; must lie in (0, 1)"
            )
        if not 0 <= self.y1 < self.y2:
            raise ParameterError(f"flap {self.name}: span {self.y1:g} to {self.y2:g} m; need 0 <= y1 < y2")

    @property
    def hinge(self) -> float:
        """Theodorsen's c: the hinge in semichords aft of mid-chord, 1 − 2 c_f."""
        return 1.0 - 2.0 * self.chord_fraction

    @property
    def hinge_angle(self) -> float:
        """θ_h = arccos(−c), rad: the hinge in Glauert's angle from the leading edge."""
        return math.acos(-self.hinge)

    @property
    def lift_derivative(self) -> float:
        """C_Lδ = 2(π − θ_h + sin θ_h) per rad (thin-aerofoil theory; 2 T₁₀ in Theodorsen's notation)."""
        theta = self.hinge_angle
        return 2.0 * (math.pi - theta + math.sin(theta))

    @property
    def moment_derivative(self) -> float:
        """C_Mδ about the quarter chord (the aerodynamic centre), nose up per rad:
        −½ sin θ_h (1 − cos θ_h)."""
        theta = self.hinge_angle
        return -0.5 * math.sin(theta) * (1.0 - math.cos(theta))

    def json_data(self) -> dict:
        """``name``, ``y1``, ``y2``, ``chord_fraction``, and the steady ``lift_derivative`` and
        ``moment_derivative`` (per rad)."""
        return {
            "name": self.name,
            "y1": self.y1,
            "y2": self.y2,
            "chord_fraction": self.chord_fraction,
            "lift_derivative": self.lift_derivative,
            "moment_derivative": self.moment_derivative,
        }


def parse_flap(text: str) -> Flap:
    """A flap from ``NAME:Y1:Y2:CHORD_FRACTION`` (m, m, fraction), or one line saying what is wrong."""
    parts = str(text).split(":")
    if len(parts) != 4:
        raise ParameterError(f"--flap {text}: expected NAME:Y1:Y2:CHORD_FRACTION, e.g. aileron:4.5:6.1:0.25")
    try:
        y1, y2, fraction = (float(p) for p in parts[1:])
    except ValueError:
        raise ParameterError(f"--flap {text}: Y1, Y2 and CHORD_FRACTION must be numbers") from None
    return Flap(parts[0], y1, y2, fraction)


def check_flaps(flaps, span: float) -> tuple[Flap, ...]:
    """`flaps` as a tuple, or one line: each within the span l (m), names distinct, spans not
    overlapping."""
    flaps = tuple(flaps)
    for flap in flaps:
        if flap.y2 > span * (1 + 1e-12):
            raise ParameterError(
                f"flap {flap.name}: span {flap.y1:g} to {flap.y2:g} m leaves the wing (l = {span:g} m)"
            )
    names = [f.name for f in flaps]
    if len(set(names)) != len(names):
        raise ParameterError(
            f"flaps: the name {next(n for n in names if names.count(n) > 1)!r} is given twice"
        )
    ordered = sorted(flaps, key=lambda f: f.y1)
    for left, right in zip(ordered, ordered[1:]):
        if right.y1 < left.y2:
            raise ParameterError(
                f"flaps {left.name} ({left.y1:g} to {left.y2:g} m) and {right.name} ({right.y1:g} to {right.y2:g} m) "
                "overlap"
            )
    return flaps


def flap_loads(test, flap: Flap, *, chord, elastic_axis, stations=(), points: int = 12) -> np.ndarray:
    """The steady loads of one radian of `flap`, per unit dynamic pressure, tested with `test` (an
    `aeroflex.structure.assembly.Projection`): ``[∫ v c C_Lδ dy; ∫ u c² (C_Mδ + e C_Lδ) dy]`` over the
    flap's span, e = (½ + a)/2 the elastic axis behind the quarter chord in chords. `chord` and
    `elastic_axis` (Theodorsen's a) are numbers or tables; Gauss points break at `stations` (m)."""
    breaks = np.unique(np.concatenate([[flap.y1, flap.y2], [s for s in stations if flap.y1 < s < flap.y2]]))
    unit, weights = gauss_points(points, 1.0)
    widths = np.diff(breaks)
    y = (breaks[:-1, None] + widths[:, None] * unit[None, :]).ravel()
    w = (widths[:, None] * weights[None, :]).ravel()
    c, a = along_span(chord, y), along_span(elastic_axis, y)
    eccentricity = 0.5 * (0.5 + a)
    lift = w * c * flap.lift_derivative
    moment = w * c**2 * (flap.moment_derivative + eccentricity * flap.lift_derivative)
    return np.concatenate([test.v_at(y).T @ lift, test.u_at(y).T @ moment])
