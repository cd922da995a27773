"""The loads of trailing-edge flaps (`aeroflex.spanwise.Flap`): Theodorsen's flap functions T₁ … T₁₄,
the section's unsteady lift, moment and hinge moment, and their integrals on the wing's Galerkin tests
(docs/aerodynamics.md, "Flaps")."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ParameterError
from ..spanwise import Flap, along_span
from ..structure.assembly import EXTRA_POINTS, Projection, composite_points
from .theodorsen import theodorsen

__all__ = [
    "flap_functions",
    "flap_section_coefficients",
    "FlapStrip",
    "flap_strip",
    "flap_loads",
]


def flap_functions(hinge, elastic_axis=0.0) -> dict[str, np.ndarray]:
    """Theodorsen's flap functions ``T1`` … ``T14`` of a hinge at c semichords aft of mid-chord
    (``hinge``, −1 ≤ c ≤ 1) and an elastic axis at a (T₉, T₁₃ and T₁₄ depend on it); they broadcast.
    The formulas are in docs/aerodynamics.md; T₁ … T₁₃ vanish as c → 1, where the flap has no chord."""
    c, a = np.broadcast_arrays(np.asarray(hinge, dtype=float), np.asarray(elastic_axis, dtype=float))
    root, angle = np.sqrt(np.clip(1.0 - c**2, 0.0, None)), np.arccos(np.clip(c, -1.0, 1.0))
    t = {
        "T1": -root * (2 + c**2) / 3 + c * angle,
        "T2": c * (1 - c**2) - root * (1 + c**2) * angle + c * angle**2,
        "T3": -(0.125 + c**2) * angle**2
        + 0.25 * c * root * angle * (7 + 2 * c**2)
        - 0.125 * (1 - c**2) * (5 * c**2 + 4),
        "T4": -angle + c * root,
        "T5": -(1 - c**2) - angle**2 + 2 * c * root * angle,
        "T7": -(0.125 + c**2) * angle + 0.125 * c * root * (7 + 2 * c**2),
        "T8": -root * (2 * c**2 + 1) / 3 + c * angle,
        "T10": root + angle,
        "T11": angle * (1 - 2 * c) + root * (2 - c),
        "T12": root * (2 + c) - angle * (2 * c + 1),
        "T14": 0.0625 + 0.5 * a * c,
    }
    t["T6"] = t["T2"]
    t["T9"] = 0.5 * (root**3 / 3 + a * t["T4"])
    t["T13"] = -0.5 * (t["T7"] + (c - a) * t["T1"])
    return {f"T{i}": t[f"T{i}"] for i in range(1, 15)}


def flap_section_coefficients(k, elastic_axis: float, hinge: float) -> np.ndarray:
    """Theodorsen's section with a flap in harmonic motion at reduced frequencies k = ωb/U, shape
    (K, 3, 3), thin-aerofoil theory (no lift-slope correction).

    Rows: lift c_l = L / (q c) (up), moment c_m = M / (q c²) about the elastic axis (nose up) and hinge
    moment c_h = H / (q c²) about the hinge (trailing edge down), q the dynamic pressure and c = 2b the
    chord. Columns: heave z = b (up), pitch α = 1 rad (nose up) and flap δ = 1 rad (trailing edge down),
    as in `aeroflex.aero.theodorsen.section_coefficients`, whose 2 × 2 block this contains. The
    elastic axis is at a and the hinge at c semichords aft of mid-chord.
    """
    k = np.atleast_1d(np.asarray(k, dtype=float))
    a, c, theodorsen_c, ik = elastic_axis, hinge, theodorsen(k), 1j * k
    t = flap_functions(c, a)
    t1, t3, t4, t5, t7, t8, t9, t10, t11, t12, t13 = (
        float(t[f"T{i}"]) for i in (1, 3, 4, 5, 7, 8, 9, 10, 11, 12, 13)
    )
    wash = [-ik, 1 + (0.5 - a) * ik, (t10 + 0.5 * t11 * ik) / np.pi]  # Q / U of each column
    lift = [np.pi * k**2, np.pi * (ik + a * k**2), -t4 * ik + t1 * k**2]
    moment = [
        0.5 * np.pi * a * k**2,
        0.5 * np.pi * ((0.125 + a**2) * k**2 - (0.5 - a) * ik),
        0.5 * (-(t4 + t10) + ik * (-t1 + t8 + (c - a) * t4 - 0.5 * t11) - k**2 * (t7 + (c - a) * t1)),
    ]
    hinge_moment = [
        0.5 * t1 * k**2,
        -0.5 * (-2 * t9 - t1 + t4 * (a - 0.5)) * ik + t13 * k**2,
        -((t5 - t4 * t10) - 0.5 * t4 * t11 * ik + t3 * k**2) / (2 * np.pi),
    ]
    rows = [
        [lift[j] + 2 * np.pi * theodorsen_c * wash[j] for j in range(3)],
        [moment[j] + np.pi * (0.5 + a) * theodorsen_c * wash[j] for j in range(3)],
        [hinge_moment[j] - 0.5 * t12 * theodorsen_c * wash[j] for j in range(3)],
    ]
    return np.moveaxis(np.array(rows), -1, 0)


@dataclass(frozen=True, eq=False)
class FlapStrip:
    """Theodorsen's loads of one flap on the wing's tests, and its hinge moment (docs/aerodynamics.md,
    "Flaps"). The flap's circulation ``Γ = C ⋆ Q_δ``, ``Q_δ = U t₁₀ δ + b t₁₁ δ̇`` (m/s), loads the tests
    and the hinge with the rest:

        F = U² g₂ δ + U g₁ δ̇ + g₀ δ̈ + U g_c Γ                       (on the tests, N and N·m per coefficient)
        H = U² h₂ δ + U h₁ δ̇ + h₀ δ̈ + U h_c (Γ + r·(C ⋆ w_q))
            + r_a·q̈ + U r_v·q̇                                         (N·m, trailing edge down)

    with w_q the wing's downwash field on the basis (`aeroflex.aero.strip.StripMatrices`), scaled by
    the lift slope over 2π as the wing's circulation is; the flap's own is thin-aerofoil theory's.

    Attributes
    ----------
    g0, g1, g2, gc : ndarray, shape (rows,)
    t10, t11 : float
        T₁₀/π and T₁₁/2π.
    h0, h1, h2, hc : float
    wash, acceleration, rate : ndarray, shape (2N,)
        r, r_a and r_v on the raw coefficients q = [a; b].
    uniform_wash : float
        r of a downwash uniform along the span (a gust's): the mean lift slope over 2π on the flap.
    semichord : float
        b, m.
    """

    g0: np.ndarray
    g1: np.ndarray
    g2: np.ndarray
    gc: np.ndarray
    t10: float
    t11: float
    h0: float
    h1: float
    h2: float
    hc: float
    wash: np.ndarray
    acceleration: np.ndarray
    rate: np.ndarray
    uniform_wash: float
    semichord: float


def _constant_over(name: str, value, flap: Flap, stations) -> float:
    """The value of a number or table over the flap's span, or one line where it varies there."""
    y = np.union1d(
        [flap.y1, 0.5 * (flap.y1 + flap.y2), flap.y2], [s for s in stations if flap.y1 < s < flap.y2]
    )
    values = along_span(value, y)
    if np.ptp(values) > 1e-12 * np.abs(values).max():
        raise ParameterError(
            f"flap {flap.name}: the {name} varies over its span ({flap.y1:g} to {flap.y2:g} m); its unsteady "
            "loads need it constant there: split it into flaps"
        )
    return float(values[0])


def flap_strip(
    test: Projection, basis, flap: Flap, *, air_density: float, chord, elastic_axis, lift_slope, stations=()
) -> FlapStrip:
    """The `FlapStrip` of `flap` tested with `test` (an `aeroflex.structure.assembly.Projection`), its
    hinge rows on `basis` (`aeroflex.structure.basis`); `chord` and `elastic_axis` (Theodorsen's a) must
    be constant over the flap, the `lift_slope` (1/rad) may vary. Gauss points break at `stations` (m)."""
    rho = air_density
    b = 0.5 * _constant_over("chord", chord, flap, stations)
    a = _constant_over("elastic_axis", elastic_axis, flap, stations)
    c = flap.hinge
    t = {key: float(value) for key, value in flap_functions(c, a).items()}
    breaks = np.unique(np.concatenate([[flap.y1, flap.y2], [s for s in stations if flap.y1 < s < flap.y2]]))
    y, w = composite_points(basis.size + EXTRA_POINTS, breaks)
    v, u = test.v_at(y).T @ w, test.u_at(y).T @ w  # ∫ v dy and ∫ u dy over the flap
    lift, moment = np.concatenate([v, np.zeros_like(u)]), np.concatenate([np.zeros_like(v), u])
    m1 = -t["T1"] + t["T8"] + (c - a) * t["T4"] - 0.5 * t["T11"]
    m2 = t["T7"] + (c - a) * t["T1"]
    kappa = along_span(lift_slope, y) / (2 * np.pi)
    bending, twist = basis.bending(y), basis.twist(y)
    zero = np.zeros(basis.size)
    span, apparent = flap.y2 - flap.y1, rho * b**2
    return FlapStrip(
        g0=apparent * (-t["T1"] * b * lift + m2 * b**2 * moment),
        g1=apparent * (-t["T4"] * lift + m1 * b * moment),
        g2=-apparent * (t["T4"] + t["T10"]) * moment,
        gc=2 * np.pi * rho * b * (lift + b * (0.5 + a) * moment),
        t10=t["T10"] / np.pi,
        t11=t["T11"] / (2 * np.pi),
        h0=apparent * span * t["T3"] * b**2 / np.pi,
        h1=apparent * span * t["T4"] * t["T11"] * b / (2 * np.pi),
        h2=-apparent * span * (t["T5"] - t["T4"] * t["T10"]) / np.pi,
        hc=-rho * b**2 * t["T12"] * span,
        wash=np.concatenate([bending.T @ (w * kappa), twist.T @ (w * kappa)]) / span,
        acceleration=apparent
        * np.concatenate([-t["T1"] * b * (bending.T @ w), -2 * t["T13"] * b**2 * (twist.T @ w)]),
        rate=apparent
        * np.concatenate([zero, -(-2 * t["T9"] - t["T1"] + t["T4"] * (a - 0.5)) * b * (twist.T @ w)]),
        uniform_wash=float(w @ kappa) / span,
        semichord=b,
    )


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
