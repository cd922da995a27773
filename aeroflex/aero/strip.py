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

from ..structure.assembly import Projection
from .theodorsen import sears, theodorsen

__all__ = ["StripMatrices", "strip_matrices"]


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


def strip_matrices(
    test: Projection, *, air_density: float, chord: float, elastic_axis: float, lift_slope: float
) -> StripMatrices:
    """The matrices of Theodorsen's strip theory on a uniform wing, tested with `test` (see
    `StripMatrices`)."""
    rho, b, a = air_density, 0.5 * chord, elastic_axis
    kappa = lift_slope / (2 * np.pi)
    vf, vh, uf, uh = test.vf, test.vh, test.uf, test.uh
    n = vf.shape[1]
    zero, eye = np.zeros((n, n)), np.eye(n)
    apparent = np.pi * rho * b**2
    mass = apparent * np.block([[vf, b * a * vh], [b * a * uf, b**2 * (0.125 + a**2) * uh]])
    # L_nc has +πρb²Uα̇ = πρb²U φ̇ on the bending row; M_nc has −πρb²Ub(½ − a)α̇ (both to the left side)
    damping = apparent * np.block([[np.zeros_like(vf), -vh], [np.zeros_like(uf), b * (0.5 - a) * uh]])
    lift = 2 * np.pi * rho * b * kappa
    circulation = lift * np.block([[vf, vh], [b * (0.5 + a) * uf, b * (0.5 + a) * uh]])
    gust = lift * np.concatenate([test.v_span, b * (0.5 + a) * test.u_span])
    rate = np.block([[-eye, zero], [zero, b * (0.5 - a) * eye]])
    displacement = np.block([[zero, zero], [zero, eye]])
    return StripMatrices(mass, damping, circulation, rate, displacement, gust, b)
