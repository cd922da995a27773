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


def _flap_terms(hinge: float, elastic_axis: float) -> dict[str, float]:
    """The flap's coefficients in Theodorsen's loads per unit span (docs/flaps.md), in units of ρb² times
    the powers of U and b that make the dimensions: the non-circulatory lift on δ̇, δ̈ (``lift_rate``,
    ``lift_acceleration``), moment on δ, δ̇, δ̈ (``moment``, ``moment_rate``, ``moment_acceleration``), the
    hinge moment on δ, δ̇, δ̈ and on ḧ, α̇, α̈ (``hinge``, ``hinge_rate``, ``hinge_acceleration``,
    ``hinge_heave``, ``hinge_pitch_rate``, ``hinge_pitch_acceleration``) and on the circulation
    (``hinge_circulation``), and the flap's three-quarter-chord downwash ``U wash δ + b wash_rate δ̇``."""
    c, a = hinge, elastic_axis
    t = {key: float(value) for key, value in flap_functions(c, a).items()}
    return {
        "lift_rate": -t["T4"],
        "lift_acceleration": -t["T1"],
        "moment": -(t["T4"] + t["T10"]),
        "moment_rate": -t["T1"] + t["T8"] + (c - a) * t["T4"] - 0.5 * t["T11"],
        "moment_acceleration": t["T7"] + (c - a) * t["T1"],
        "hinge": -(t["T5"] - t["T4"] * t["T10"]) / np.pi,
        "hinge_rate": t["T4"] * t["T11"] / (2 * np.pi),
        "hinge_acceleration": t["T3"] / np.pi,
        "hinge_heave": t["T1"],
        "hinge_pitch_rate": 2 * t["T9"] + t["T1"] - t["T4"] * (a - 0.5),
        "hinge_pitch_acceleration": -2 * t["T13"],
        "hinge_circulation": -t["T12"],
        "wash": t["T10"] / np.pi,
        "wash_rate": t["T11"] / (2 * np.pi),
    }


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
    a, theodorsen_c, ik = elastic_axis, theodorsen(k), 1j * k
    f = _flap_terms(hinge, a)
    wash = [-ik, 1 + (0.5 - a) * ik, f["wash"] + f["wash_rate"] * ik]  # Q / U of each column
    lift = [np.pi * k**2, np.pi * (ik + a * k**2), f["lift_rate"] * ik - f["lift_acceleration"] * k**2]
    moment = [
        0.5 * np.pi * a * k**2,
        0.5 * np.pi * ((0.125 + a**2) * k**2 - (0.5 - a) * ik),
        0.5 * (f["moment"] + f["moment_rate"] * ik - f["moment_acceleration"] * k**2),
    ]
    hinge_moment = [
        0.5 * f["hinge_heave"] * k**2,  # heave z = b up: h = −b, ḧ = ω² b
        0.5 * (f["hinge_pitch_rate"] * ik - f["hinge_pitch_acceleration"] * k**2),
        0.5 * (f["hinge"] + f["hinge_rate"] * ik - f["hinge_acceleration"] * k**2),
    ]
    rows = [
        [lift[j] + 2 * np.pi * theodorsen_c * wash[j] for j in range(3)],
        [moment[j] + np.pi * (0.5 + a) * theodorsen_c * wash[j] for j in range(3)],
        [hinge_moment[j] + 0.5 * f["hinge_circulation"] * theodorsen_c * wash[j] for j in range(3)],
    ]
    return np.moveaxis(np.array(rows), -1, 0)


@dataclass(frozen=True, eq=False)
class FlapStrip:
    """Theodorsen's loads of one flap on the wing's tests, and its hinge moment (docs/aerodynamics.md,
    "Flaps"). The flap's circulation ``Γ = C ⋆ Q_δ``, ``Q_δ = U t₁₀ δ + b t₁₁ δ̇`` (m/s), loads the tests
    and the hinge with the rest::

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
    y = np.union1d(_breaks(flap, stations), [0.5 * (flap.y1 + flap.y2)])
    values = along_span(value, y)
    if np.ptp(values) > 1e-12 * np.abs(values).max():
        raise ParameterError(
            f"flap {flap.name}: the {name} varies over its span ({flap.y1:g} to {flap.y2:g} m); its unsteady "
            "loads need it constant there: split it into flaps"
        )
    return float(values[0])


def _breaks(flap: Flap, stations) -> np.ndarray:
    """The flap's ends and the `stations` (m) between them."""
    inside = [station for station in stations if flap.y1 < station < flap.y2]
    return np.unique(np.concatenate([[flap.y1, flap.y2], inside]))


def flap_strip(
    test: Projection, basis, flap: Flap, *, air_density: float, chord, elastic_axis, lift_slope, stations=()
) -> FlapStrip:
    """The `FlapStrip` of `flap` tested with `test` (an `aeroflex.structure.assembly.Projection`), its
    hinge rows on `basis` (`aeroflex.structure.basis`); `chord` and `elastic_axis` (Theodorsen's a) must
    be constant over the flap, the `lift_slope` (1/rad) may vary. Gauss points break at `stations` (m)."""
    rho = air_density
    b = 0.5 * _constant_over("chord", chord, flap, stations)
    a = _constant_over("elastic_axis", elastic_axis, flap, stations)
    f = _flap_terms(flap.hinge, a)
    y, w = composite_points(basis.size + EXTRA_POINTS, _breaks(flap, stations))
    v, u = test.v_at(y).T @ w, test.u_at(y).T @ w  # ∫ v dy and ∫ u dy over the flap
    lift, moment = np.concatenate([v, np.zeros_like(u)]), np.concatenate([np.zeros_like(v), u])
    kappa = along_span(lift_slope, y) / (2 * np.pi)
    bending, twist = basis.bending(y), basis.twist(y)
    span, apparent = flap.y2 - flap.y1, rho * b**2
    heave = -(bending.T @ w)  # ∫ ḧ dy per q̈ of the bending, h = −ω
    pitch = twist.T @ w
    return FlapStrip(
        g0=apparent * (f["lift_acceleration"] * b * lift + f["moment_acceleration"] * b**2 * moment),
        g1=apparent * (f["lift_rate"] * lift + f["moment_rate"] * b * moment),
        g2=apparent * f["moment"] * moment,
        gc=2 * np.pi * rho * b * (lift + b * (0.5 + a) * moment),
        t10=f["wash"],
        t11=f["wash_rate"],
        h0=apparent * span * f["hinge_acceleration"] * b**2,
        h1=apparent * span * f["hinge_rate"] * b,
        h2=apparent * span * f["hinge"],
        hc=apparent * span * f["hinge_circulation"],
        wash=np.concatenate([bending.T @ (w * kappa), twist.T @ (w * kappa)]) / span,
        acceleration=apparent
        * np.concatenate([f["hinge_heave"] * b * heave, f["hinge_pitch_acceleration"] * b**2 * pitch]),
        rate=apparent * np.concatenate([np.zeros(basis.size), f["hinge_pitch_rate"] * b * pitch]),
        uniform_wash=float(w @ kappa) / span,
        semichord=b,
    )


def flap_loads(test, flap: Flap, *, chord, elastic_axis, stations=(), points: int = 12) -> np.ndarray:
    """The steady loads of one radian of `flap`, per unit dynamic pressure, tested with `test` (an
    `aeroflex.structure.assembly.Projection`): ``[∫ v c C_Lδ dy; ∫ u c² (C_Mδ + e C_Lδ) dy]`` over the
    flap's span, e = (½ + a)/2 the elastic axis behind the quarter chord in chords. `chord` and
    `elastic_axis` (Theodorsen's a) are numbers or tables; Gauss points break at `stations` (m)."""
    y, w = composite_points(points, _breaks(flap, stations))
    c, a = along_span(chord, y), along_span(elastic_axis, y)
    eccentricity = 0.5 * (0.5 + a)
    lift = w * c * flap.lift_derivative
    moment = w * c**2 * (flap.moment_derivative + eccentricity * flap.lift_derivative)
    return np.concatenate([test.v_at(y).T @ lift, test.u_at(y).T @ moment])
