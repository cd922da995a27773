"""Strip aerodynamics (Theodorsen) on the uniform wing: the matrices of its loads in the Galerkin coefficients.

Per unit span, semichord b = c/2, Theodorsen's a (elastic axis aft of mid-chord, semichords),
plunge h = −ω (down), pitch α = φ (nose up), κ = a_W / 2π (docs/aerodynamics.md):

    L = πρb²(ḧ + Uα̇ − baα̈) + 2πρUbκ C(k) w,       w = ḣ + Uα + b(½ − a)α̇
    M = πρb²[baḧ − Ub(½ − a)α̇ − b²(⅛ + a²)α̈] + 2πρUb²(½ + a)κ C(k) w

In the Galerkin coefficients q = [a; b] of ω, φ the downwash field is w = fᵀw_ω + hᵀw_φ with
``w_q = S_v q̇ + U S_d q``; its circulatory loads are ``U · R w_q`` (R from the basis integrals), the
apparent mass is ``M_a q̈`` and the non-circulatory damping ``U D_nc q̇`` (`StripMatrices`).

With C(k) in rational form (`aeroflex.aero.theodorsen`), each lag is a coefficient vector μᵢ of the
size of q, ``μ̇ᵢ = (U/b)(−βᵢ μᵢ + Aᵢ w_q)``, and the circulatory downwash is ``C∞ w_q + Σ μᵢ``: every coefficient scales with U⁰, U¹ or U², so the
state matrix stays quadratic in the speed ratio.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..spanwise import Section, along_span
from ..structure.assembly import Projection
from .theodorsen import sears, theodorsen

__all__ = ["StripMatrices", "strip_matrices", "harmonic_strip_loads"]


@dataclass(frozen=True, eq=False)
class StripMatrices:
    """Theodorsen's strip loads in the Galerkin coefficients q (size 2N), moved to the left side.

    ``M_a q̈ + U D_nc q̇ − U R (C ⋆ w_q) = generalized aerodynamic force`` with ``w_q = S_v q̇ + U S_d q``.

    Attributes
    ----------
    mass : ndarray
        Apparent mass M_a, kg-like per coefficient (symmetric, positive semidefinite).
    damping : ndarray
        Non-circulatory damping per unit airspeed, D_nc.
    circulation : ndarray
        R: the generalized forces of a unit downwash field per unit airspeed.
    rate, displacement : ndarray
        S_v and S_d.
    gust : ndarray
        The generalized forces of a unit downwash uniform along the span, per unit airspeed: the
        circulatory load of a gust (docs/loads.md).
    semichord : float
        b, m.

    The rows are the tests of the `Projection` the matrices were made with: the Galerkin equations,
    or the root loads.
    """

    mass: np.ndarray
    damping: np.ndarray
    circulation: np.ndarray
    rate: np.ndarray
    displacement: np.ndarray
    gust: np.ndarray
    semichord: float

    def harmonic(self, reduced_frequencies, air_density: float) -> tuple[np.ndarray, np.ndarray]:
        """The loads of harmonic motion and of a harmonic gust per unit dynamic pressure at reduced
        frequencies k = ωb/U, with the exact C(k) and Sears' function referred to the leading edge:
        ``Q = (2/ρ)[(k/b)² M_a − i(k/b) D_nc + C(k) R (i(k/b) S_v + S_d)]`` (force ``½ρU² Q q``) and
        ``Q_g = (2/ρ) S(k) e^{−ik} g`` (force ``½ρU² Q_g w_g / U``); shapes (K, rows, 2N) and (K, rows)."""
        ks = np.atleast_1d(np.asarray(reduced_frequencies, dtype=float))
        w = (ks / self.semichord)[:, None, None]
        c = theodorsen(ks)[:, None, None]
        motion = (
            w**2 * self.mass
            - 1j * w * self.damping
            + c * self.circulation @ (1j * w * self.rate + self.displacement)
        )
        gust = (sears(ks) * np.exp(-1j * ks))[:, None] * self.gust[None, :]
        return 2 / air_density * motion, 2 / air_density * gust


def _uniform(name: str, value) -> float:
    """A number, or the one value of a `Section` that does not vary."""
    if isinstance(value, Section):
        if not value.is_constant:
            raise ValueError(f"{name} varies along the span: Theodorsen's lag states need it uniform")
        return value.values[0]
    return value


def strip_matrices(test: Projection, *, air_density: float, chord, elastic_axis, lift_slope) -> StripMatrices:
    """The matrices of Theodorsen's strip theory on a wing of uniform `chord` and `elastic_axis`, tested
    with `test` (see `StripMatrices`); the `lift_slope` may vary along the span (a number or a
    `Section`)."""
    rho, b, a = air_density, 0.5 * _uniform("chord", chord), _uniform("elastic_axis", elastic_axis)
    kappa = along_span(lift_slope, test.points) / (2 * np.pi)
    vf, vh, uf, uh = test.vf, test.vh, test.uf, test.uh
    n = vf.shape[1]
    zero, eye = np.zeros((n, n)), np.eye(n)
    apparent = np.pi * rho * b**2
    mass = apparent * np.block([[vf, b * a * vh], [b * a * uf, b**2 * (0.125 + a**2) * uh]])
    # L_nc has +πρb²Uα̇ = πρb²U φ̇ on the bending row; M_nc has −πρb²Ub(½ − a)α̇ (both to the left side)
    damping = apparent * np.block([[np.zeros_like(vf), -vh], [np.zeros_like(uf), b * (0.5 - a) * uh]])
    lift = 2 * np.pi * rho * b
    circulation = lift * np.block(
        [
            [test.gram("v", "f", kappa), test.gram("v", "h", kappa)],
            [b * (0.5 + a) * test.gram("u", "f", kappa), b * (0.5 + a) * test.gram("u", "h", kappa)],
        ]
    )
    gust = lift * np.concatenate([test.span("v", kappa), b * (0.5 + a) * test.span("u", kappa)])
    rate = np.block([[-eye, zero], [zero, b * (0.5 - a) * eye]])
    displacement = np.block([[zero, zero], [zero, eye]])
    return StripMatrices(mass, damping, circulation, rate, displacement, gust, b)


def harmonic_strip_loads(
    test: Projection, reduced_frequencies, *, chord, elastic_axis, lift_slope, semichord: float
) -> tuple[np.ndarray, np.ndarray]:
    """Theodorsen's loads of harmonic motion and of a harmonic gust per unit dynamic pressure, section by
    section along the span, at reduced frequencies k = ωb/U of the reference `semichord` b (m); the
    `chord`, `elastic_axis` (Theodorsen's a) and `lift_slope` are numbers or `Section` tables.

    Each section sees its own k b(y)/b in C and in Sears' function; the loads (docs/aerodynamics.md) are
    integrated with the tests by the assembly's quadrature. The gust's front passes the root's leading
    edge at t = 0 and the mid-chord of each section (the elastic axis straight at x = 0) later. Returns
    the motion forces (K, rows, 2N), the force ``½ρU² Q q`` on the Galerkin coefficients, and the gust's
    (K, rows), the force ``½ρU² Q_g w_g / U``: the form of `StripMatrices.harmonic`.
    """
    ks = np.atleast_1d(np.asarray(reduced_frequencies, dtype=float))
    y = test.points
    b, a = 0.5 * along_span(chord, y), along_span(elastic_axis, y)
    kappa = along_span(lift_slope, y) / (2 * np.pi)
    root_edge = -0.5 * along_span(chord, 0.0) * (1 + along_span(elastic_axis, 0.0))
    motion, gust = [], []
    for k in ks:
        nu = k / semichord  # ω/U, 1/m
        c = theodorsen(nu * b)
        wash = 1 + 1j * nu * b * (0.5 - a)  # the pitch's three-quarter-chord downwash over U
        circulatory = 4 * np.pi * b * kappa * c
        lift = (
            2 * np.pi * b**2 * nu**2 - 1j * nu * circulatory,
            2 * np.pi * b**2 * (1j * nu + a * b * nu**2) + circulatory * wash,
        )
        moment = (
            2 * np.pi * a * b**3 * nu**2 - 1j * nu * b * (0.5 + a) * circulatory,
            2 * np.pi * b**3 * (b * (0.125 + a**2) * nu**2 - 1j * nu * (0.5 - a))
            + b * (0.5 + a) * circulatory * wash,
        )
        motion.append(
            np.block(
                [
                    [test.gram("v", "f", lift[0]), test.gram("v", "h", lift[1])],
                    [test.gram("u", "f", moment[0]), test.gram("u", "h", moment[1])],
                ]
            )
        )
        delay = np.exp(-1j * nu * (-a * b - root_edge))  # from the root's leading edge to each mid-chord
        sears_lift = 4 * np.pi * b * kappa * sears(nu * b) * delay
        gust.append(np.concatenate([test.span("v", sears_lift), test.span("u", b * (0.5 + a) * sears_lift)]))
    return np.array(motion), np.array(gust)
