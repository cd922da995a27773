"""The loads of trailing-edge flaps (`aeroflex.spanwise.Flap`) on the wing's Galerkin tests
(docs/aerodynamics.md, "Flaps")."""

from __future__ import annotations

import numpy as np

from ..spanwise import Flap, along_span
from ..structure.assembly import composite_points

__all__ = ["flap_loads"]


def flap_loads(test, flap: Flap, *, chord, elastic_axis, stations=(), points: int = 12) -> np.ndarray:
    """The steady loads of one radian of `flap`, per unit dynamic pressure, tested with `test` (an
    `aeroflex.structure.assembly.Projection`): ``[∫ v c C_Lδ dy; ∫ u c² (C_Mδ + e C_Lδ) dy]`` over the
    flap's span, e = (½ + a)/2 the elastic axis behind the quarter chord in chords. `chord` and
    `elastic_axis` (Theodorsen's a) are numbers or tables; Gauss points break at `stations` (m)."""
    breaks = np.unique(np.concatenate([[flap.y1, flap.y2], [s for s in stations if flap.y1 < s < flap.y2]]))
    y, w = composite_points(points, breaks)
    c, a = along_span(chord, y), along_span(elastic_axis, y)
    eccentricity = 0.5 * (0.5 + a)
    lift = w * c * flap.lift_derivative
    moment = w * c**2 * (flap.moment_derivative + eccentricity * flap.lift_derivative)
    return np.concatenate([test.v_at(y).T @ lift, test.u_at(y).T @ moment])
