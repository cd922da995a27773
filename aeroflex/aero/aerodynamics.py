"""Unsteady strip aerodynamics (Theodorsen) on the uniform wing, and its rational approximations.

Per unit span, semichord b = c/2, Theodorsen's a (elastic axis aft of mid-chord, semichords),
plunge h = −ω (down), pitch α = φ (nose up), κ = a_W / 2π (docs/aerodynamics.md):

    L = πρb²(ḧ + Uα̇ − baα̈) + 2πρUbκ C(k) w,       w = ḣ + Uα + b(½ − a)α̇
    M = πρb²[baḧ − Ub(½ − a)α̇ − b²(⅛ + a²)α̈] + 2πρUb²(½ + a)κ C(k) w

In the Galerkin coefficients q = [a; b] of ω, φ the downwash field is w = fᵀw_ω + hᵀw_φ with
``w_q = S_v q̇ + U S_d q``; its circulatory loads are ``U · R w_q`` (R from the basis integrals), the
apparent mass is ``M_a q̈`` and the non-circulatory damping ``U D_nc q̇`` (`StripMatrices`).

In the time domain C(k) becomes a rational function of s̄ = s b / U, ``C∞ + Σ Aᵢ/(s̄ + βᵢ)``: R. T.
Jones' form of the Wagner function (two lags), or a least-squares fit to the exact C(k) with more
lags (`fit_lags`). Each lag is a coefficient vector μᵢ of the size of q, ``μ̇ᵢ = (U/b)(−βᵢ μᵢ + Aᵢ w_q)``,
and the circulatory downwash is ``C∞ w_q + Σ μᵢ``: every coefficient scales with U⁰, U¹ or U², so the
state matrix stays quadratic in the speed ratio.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.optimize
import scipy.special

from ..core.errors import ParameterError
from ..parameters import LAWS, MAX_LAGS
from ..structure.assembly import Projection

__all__ = [
    "LAWS",
    "theodorsen",
    "RationalLag",
    "JONES",
    "KUSSNER",
    "sears",
    "fit_lags",
    "lag_approximation",
    "StripMatrices",
    "strip_matrices",
    "MAX_LAGS",
]


def theodorsen(k) -> np.ndarray:
    """Theodorsen's function ``C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k))`` at reduced frequencies k ≥ 0.

    C(0) = 1 (the limit) and C(∞) = ½.
    """
    k = np.asarray(k, dtype=float)
    out = np.ones(k.shape, dtype=complex)
    positive = k > 0
    kp = k[positive]
    h1, h0 = scipy.special.hankel2(1, kp), scipy.special.hankel2(0, kp)
    out[positive] = h1 / (h1 + 1j * h0)
    return out


@dataclass(frozen=True, eq=False)
class RationalLag:
    """``C(s̄) ≈ C∞ + Σ Aᵢ / (s̄ + βᵢ)`` in the non-dimensional Laplace variable s̄ = s b / U.

    Attributes
    ----------
    c_inf : float
    gains, poles : ndarray
        Aᵢ and βᵢ > 0.
    name : str
    """

    c_inf: float
    gains: np.ndarray
    poles: np.ndarray
    name: str

    def __call__(self, k) -> np.ndarray:
        """The approximation at s̄ = i k."""
        sbar = 1j * np.asarray(k, dtype=float)[..., None]
        return self.c_inf + np.sum(self.gains / (sbar + self.poles), axis=-1)

    def indicial(self, tau) -> np.ndarray:
        """The indicial response in the time τ = U t / b, ``C∞ + Σ (Aᵢ/βᵢ)(1 − e^{−βᵢτ})``: Wagner's
        function for the lags of C(k), Küssner's for `KUSSNER`."""
        tau = np.asarray(tau, dtype=float)[..., None]
        return self.c_inf + np.sum(self.gains / self.poles * (1 - np.exp(-self.poles * tau)), axis=-1)

    @property
    def count(self) -> int:
        """Number of lag terms."""
        return self.poles.size


JONES = RationalLag(0.5, np.array([0.165 * 0.0455, 0.335 * 0.3]), np.array([0.0455, 0.3]), "R. T. Jones")
"""R. T. Jones' Wagner function φ(τ) ≈ 1 − 0.165 e^(−0.0455 τ) − 0.335 e^(−0.3 τ)."""

KUSSNER = RationalLag(0.0, np.array([0.5 * 0.13, 0.5]), np.array([0.13, 1.0]), "R. T. Jones (Küssner)")
"""R. T. Jones' Küssner function ψ(τ) ≈ 1 − 0.5 e^(−0.13 τ) − 0.5 e^(−τ): the circulatory lift of a
sharp-edged gust whose front reaches the leading edge at τ = 0, as a fraction of its steady value."""


def sears(k) -> np.ndarray:
    """Sears' function ``S(k) = [J₀(k) − i J₁(k)] C(k) + i J₁(k)`` at reduced frequencies k ≥ 0: the lift
    of a sinusoidal gust referred to the gust velocity at mid-chord (S(0) = 1). Referred to the leading
    edge, as Küssner's function is, it is ``S(k) e^{−ik}``."""
    k = np.asarray(k, dtype=float)
    j0, j1 = scipy.special.j0(k), scipy.special.j1(k)
    return (j0 - 1j * j1) * theodorsen(k) + 1j * j1


FIT_RANGE = (0.0, 2.0)
"""Reduced frequencies of the least-squares fit: flutter of wings lies well inside (Goland: k ≈ 0.47)."""


def _fit_gains(poles: np.ndarray, k: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The Aᵢ of the least-squares fit for fixed poles, with C∞ = 1 − Σ Aᵢ/βᵢ; and the residual."""
    design = 1.0 / (1j * k[:, None] + poles) - 1.0 / poles
    rhs = target - 1.0
    stacked = np.vstack([design.real, design.imag])
    gains, *_ = np.linalg.lstsq(stacked, np.concatenate([rhs.real, rhs.imag]), rcond=None)
    residual = design @ gains - rhs
    return gains, np.concatenate([residual.real, residual.imag])


@lru_cache(maxsize=16)
def fit_lags(count: int) -> RationalLag:
    """A least-squares fit of C(k) on `FIT_RANGE` (400 reduced frequencies) with `count` lags,
    exact at k = 0 (C∞ + Σ Aᵢ/βᵢ = 1).

    For given poles βᵢ the gains solve a linear least-squares problem; the poles themselves are
    optimised in log βᵢ (variable projection, from a logarithmic spread over [0.04, 1]).
    """
    if not 1 <= count <= MAX_LAGS:
        raise ParameterError(f"lags = {count}: must be an integer from 1 to {MAX_LAGS} (0 for Jones)")
    k = np.linspace(*FIT_RANGE, 400)
    target = theodorsen(k)
    start = np.log(np.geomspace(0.04, 1.0, count))
    found = scipy.optimize.least_squares(
        lambda log_poles: _fit_gains(np.exp(log_poles), k, target)[1],
        start,
        bounds=(np.log(1e-4), np.log(10.0)),
    )
    poles = np.sort(np.exp(found.x))
    gains, _ = _fit_gains(poles, k, target)
    return RationalLag(float(1.0 - np.sum(gains / poles)), gains, poles, f"least-squares fit, {count} lags")


def lag_approximation(lags: int) -> RationalLag:
    """Jones' form for ``lags = 0``, else `fit_lags`."""
    return JONES if lags == 0 else fit_lags(int(lags))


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
