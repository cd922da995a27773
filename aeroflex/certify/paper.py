"""The paper's Lyapunov certificate (Sections 3–4) and its optimisation.

Lemma 1 gives K_m1, K_m2 (the second inner product is equivalent to the energy norm for
ε_i < K_mi), Lemma 3 gives ε1*, ε2* (dissipativity of A1), Assumption 1 gives λ1…λ6, μ3, μ6, and
Theorem 3 the rate Λ = μ_m / (1 + α) with E(t) ≤ K_E E(0) e^{−Λt}, K_E = (1 + α)/(1 − α)
(Corollary 2). Corollary 3 bounds the displacements: ‖ψ(·,t)‖∞ ≤ K_ψ √E(0) e^{−Λt/2}.

The paper states α, β, γ ≥ 0, yet its own case has β_φ = γ_φ = −α_φ/2. Each Young or Poincaré bound
of the proof stays valid with ``|coefficient|`` in place of the coefficient, so aeroflex uses absolute
values throughout and says so (``absolute_values_used``). At airspeed U the coefficients follow
`Aerodynamics.scaled` (docs/model.md). Λ does not involve k1, k2. The formulas are written out with
their derivations in docs/certificate.md.
"""

from __future__ import annotations

import math
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ..core.progress import progress_counter
from ..parameters import COEFFICIENT_NAMES, ParameterError, Parameters

__all__ = [
    "CertificateError",
    "Constants",
    "Certificate",
    "constants",
    "evaluate",
    "optimise",
    "certified_speed",
    "INEQUALITIES",
]


PI = math.pi


INEQUALITIES = (
    "eps1 bound",
    "eps2 bound",
    "lambda1 > 0",
    "lambda3 > 0",
    "lambda4 > 0",
    "lambda6 > 0",
    "mu3 > 0",
    "mu6 > 0",
)
"""Names of the conditions of Assumption 1 as reported in ``failed``: ``eps1 bound`` is
0 < ε1 < min(ε1*, K_m1), and so on."""


class CertificateError(ParameterError):
    """The parameter set is outside the paper's hypotheses (m_s, J_s, η must be > 0)."""


def _div(num: float, den: float) -> float:
    """num/den with a zero denominator read as +inf (a bound that does not bind); overflow is +inf too."""
    with np.errstate(over="ignore"):
        return math.inf if den == 0 else num / den


@dataclass(frozen=True)
class Constants:
    """Parameter-only constants of Lemmas 1 and 3."""

    K_m1: float
    K_m2: float
    eps1_star: float
    eps2_star: float
    lambda_min_M: float
    lambda_max_M: float
    lambda_min_Ms: float
    lambda_max_Ms: float

    @property
    def eps1_max(self) -> float:
        """Upper bound of ε1 in Assumption 1, 1/s."""
        return min(self.eps1_star, self.K_m1)

    @property
    def eps2_max(self) -> float:
        """Upper bound of ε2 in Assumption 1, 1/s."""
        return min(self.eps2_star, self.K_m2)


"""The coefficients of the paper's aerodynamic law that its certificate bounds."""


def _require_hypotheses(parameters: Parameters) -> None:
    if parameters.aero.aerodynamics != "quasi-steady":
        raise CertificateError(
            f"parameter aerodynamics = {parameters.aero.aerodynamics!r}: the paper's certificate is for its "
            "coefficient law; set aerodynamics = 'quasi-steady' for the quasi-steady strip-theory equivalent"
        )
    if not parameters.uniform:
        raise CertificateError(
            "the wing varies along the span (a table in [sections] or masses along it): the paper's certificate "
            "is proved for constant coefficients; the computed certificate with a given K works on any wing"
        )
    w = parameters.wing
    for name, value in (("m_s", w.m_s), ("J_s", w.J_s), ("eta_w", w.eta_w), ("eta_phi", w.eta_phi)):
        if value <= 0:
            raise CertificateError(
                f"parameter {name} = {value}: the paper's certificate needs {name} > 0 "
                "(Lemma 1 and Assumption 1 divide by the store and Kelvin-Voigt terms)"
            )


@lru_cache(maxsize=64)
def constants(parameters: Parameters) -> Constants:
    """K_m1, K_m2 (Lemma 1), ε1*, ε2* (Lemma 3) and the extreme eigenvalues of M and M_s."""
    _require_hypotheses(parameters)
    w, k = parameters.wing, _Problem.of(parameters, 0.0)
    l, rho, Iw, Iws, ms, Jss, eta_w, eta_p, x = (
        k.l,
        k.rho,
        k.I_w,
        k.I_w_star,
        k.m_s,
        k.J_s_star,
        k.eta_w,
        k.eta_phi,
        k.x,
    )
    cw, cp = math.sqrt(k.c_w_sq), math.sqrt(k.c_phi_sq)
    lm, lM = np.linalg.eigvalsh([[rho, rho * w.x_c], [rho * w.x_c, Iws]])
    lms, lMs = np.linalg.eigvalsh([[ms, ms * w.x_c], [ms * w.x_c, Jss]])
    K_m1 = min(
        PI**4 * rho * cw**2 / (4 * l**3 * (1 + x) * (4 * l * rho**1.5 * cw + PI**2 * ms)),
        cw * lm / (2 * math.sqrt(rho)),
        _div(cw * lm, 2 * math.sqrt(rho) * x),
        lms / (2 * ms),
        _div(lms, 2 * ms * x),
    )
    K_m2 = min(
        PI**2 * Iw * cp**2 / (4 * l**2 * (Iws + rho * x) * math.sqrt(Iw) * cp + PI**2 * l * (Jss + ms * x)),
        _div(math.sqrt(Iw) * cp * lm, 2 * rho * x),
        math.sqrt(Iw) * cp * lm / (2 * Iws),
        _div(lms, 2 * ms * x),
        lms / (2 * Jss),
    )
    eps1_star = min(
        _div(PI**2 * Iw * eta_p * cp**2, l * x * (4 * l * rho + PI**2 * ms)),
        2
        * PI**4
        * rho
        * eta_w
        * cw**2
        / (32 * l**4 * (2 + x) * rho + 8 * PI**2 * l**3 * (2 + x) * ms + PI**4 * rho * eta_w**2 * cw**2),
    )
    eps2_star = min(
        _div(PI**4 * rho * eta_w * cw**2, 4 * l**3 * x * (4 * l * rho + PI**2 * ms)),
        2
        * PI**2
        * Iw
        * eta_p
        * cp**2
        / (
            8 * l**2 * (2 * Iws + x * rho)
            + 2 * PI**2 * l * (2 * Jss + x * ms)
            + PI**2 * Iw * eta_p**2 * cp**2
        ),
    )
    return Constants(K_m1, K_m2, eps1_star, eps2_star, float(lm), float(lM), float(lms), float(lMs))


@dataclass(frozen=True, eq=False)
class Certificate:
    """Assumption 1 and Theorem 3 evaluated at given ε, multipliers and speed ratio.

    Attributes
    ----------
    holds : bool
        Every inequality of Assumption 1 holds.
    failed : tuple of str
        Names (`INEQUALITIES`) of the inequalities that fail.
    rate : float
        Λ, 1/s (NaN when Assumption 1 fails): E(t) ≤ K_E E(0) e^{−Λt}.
    K_E, K_omega, K_omega_y, K_phi : float
        Corollary 2 and 3 constants (K_ψ in m/J^½, 1/J^½, rad/J^½).
    multipliers : dict
        r1…r8 and the splits λ3*, λ6*: enough to re-check the certificate.
    airspeed : float
        U, m/s.
    """

    constants: Constants
    eps1: float
    eps2: float
    airspeed: float
    lambdas: dict[str, float]
    mu3: float
    mu6: float
    mu_m: float
    alpha: float
    rate: float
    K_E: float
    K_omega: float
    K_omega_y: float
    K_phi: float
    multipliers: dict[str, float]
    failed: tuple[str, ...]
    absolute_values_used: bool = field(default=False)

    @property
    def holds(self) -> bool:
        """Assumption 1 holds at these values."""
        return not self.failed


def _aero(parameters: Parameters, speed_ratio: float) -> tuple[dict[str, float], bool]:
    """Absolute values of the coefficients at a speed ratio, and whether any was negative."""
    scaled = parameters.aero.scaled(speed_ratio)
    raw = {name: getattr(scaled, name) for name in COEFFICIENT_NAMES}
    return {k: abs(v) for k, v in raw.items()}, any(v < 0 for v in raw.values())


@dataclass(frozen=True)
class _Problem:
    """Scalars of Assumption 1 for one parameter set and speed ratio (absolute aero values)."""

    l: float
    rho: float
    I_w: float
    I_w_star: float
    m_s: float
    J_s_star: float
    x: float
    eta_w: float
    eta_phi: float
    c_w_sq: float
    c_phi_sq: float
    alpha_w: float
    beta_w: float
    gamma_w: float
    alpha_phi: float
    beta_phi: float
    gamma_phi: float

    @classmethod
    def of(cls, p: Parameters, speed_ratio: float) -> _Problem:
        w = p.wing
        aero, _ = _aero(p, speed_ratio)
        return cls(
            w.l,
            w.rho,
            w.I_w,
            w.I_w_star,
            w.m_s,
            w.J_s_star,
            abs(w.x_c),
            w.eta_w,
            w.eta_phi,
            w.EI / w.rho,
            w.GJ / w.I_w,
            aero["alpha_w"],
            aero["beta_w"],
            aero["gamma_w"],
            aero["alpha_phi"],
            aero["beta_phi"],
            aero["gamma_phi"],
        )

    def lambdas(self, eps1: float, eps2: float, r) -> tuple[float, ...]:
        """λ1…λ6 of Assumption 1 at ε and multipliers r1…r8."""
        l, rho, I_w, I_w_star, m_s, J_s_star, x = (
            self.l,
            self.rho,
            self.I_w,
            self.I_w_star,
            self.m_s,
            self.J_s_star,
            self.x,
        )
        eta_w, eta_phi, c_w_sq, c_phi_sq = self.eta_w, self.eta_phi, self.c_w_sq, self.c_phi_sq
        alpha_w, beta_w, gamma_w, alpha_phi, beta_phi, gamma_phi = (
            self.alpha_w,
            self.beta_w,
            self.gamma_w,
            self.alpha_phi,
            self.beta_phi,
            self.gamma_phi,
        )
        r1, r2, r3, r4, r5, r6, r7, r8 = r
        lam1 = eps1 * (
            1
            - eta_w / (2 * r1)
            - 8 * l**4 / (PI**4 * rho * c_w_sq) * (alpha_w / r4 + beta_w / r5 + gamma_w / r3)
        )
        lam2 = (
            gamma_w
            + (alpha_w + eps2 * gamma_phi) / (2 * r6)
            + eps1 * gamma_w * r3 / 2
            + (beta_w + gamma_phi) / (2 * r7)
        )
        lam3 = rho * (
            eta_w * c_w_sq
            - eps2 * 2 * l**3 * x / PI**2 * (4 * l / PI**2 + m_s / rho)
            - eps1
            * (
                8 * l**4 * (2 + x) / PI**4
                + eta_w * c_w_sq * r1 / 2
                + 2 * l**3 * (2 + x) * m_s / (PI**2 * rho)
            )
        )
        lam4 = eps2 * (1 - eta_phi / (2 * r2)) - 4 * l**2 / (PI**2 * I_w * c_phi_sq) * (
            (alpha_w + eps2 * gamma_phi) * r6 / 2
            + (alpha_phi + eps2 * beta_phi) / (2 * r8)
            + eps1 * alpha_w * r4 / 2
            + eps2 * alpha_phi
        )
        lam5 = (
            beta_phi
            + (beta_w + gamma_phi) * r7 / 2
            + (alpha_phi + eps2 * beta_phi) * r8 / 2
            + eps1 * beta_w * r5 / 2
        )
        lam6 = I_w * (
            eta_phi * c_phi_sq
            - eps1 * l * x / I_w * (2 * l * rho / PI**2 + m_s / 2)
            - eps2
            * (
                2 * l**2 * (2 * I_w_star + x * rho) / (PI**2 * I_w)
                + eta_phi * c_phi_sq * r2 / 2
                + l * (2 * J_s_star + x * m_s) / (2 * I_w)
            )
        )
        return lam1, lam2, lam3, lam4, lam5, lam6


def _mu_m(problem: _Problem, const: Constants, lam1, lam2, lam3, lam4, lam5, lam6, split):
    """μ_m of Theorem 3 and the split (λ3*, λ6*) used; by default the one that maximises μ_m."""
    l, a = problem.l, const.lambda_max_M
    b3, b6 = PI**2 / (4 * l**3 * const.lambda_max_Ms), 1 / (l * const.lambda_max_Ms)
    p3, p6 = PI**4 / (16 * l**4), PI**2 / (4 * l**2)
    if split is None:
        # each split balances the two terms of the min it enters: (p λ* − offset)/a = b (λ − λ*)
        split = ((b3 * lam3 + lam2 / a) / (p3 / a + b3), (b6 * lam6 + lam5 / a) / (p6 / a + b6))
    l3s, l6s = split
    mu_m = 2 * min(
        lam1, lam4, (p3 * l3s - lam2) / a, (p6 * l6s - lam5) / a, b3 * (lam3 - l3s), b6 * (lam6 - l6s)
    )
    return mu_m, split


def evaluate(
    parameters: Parameters,
    *,
    eps1: float | None = None,
    eps2: float | None = None,
    multipliers: np.ndarray | None = None,
    airspeed: float | None = None,
    split: tuple[float, float] | None = None,
) -> Certificate:
    """Evaluate Assumption 1 and the constants of Theorem 3 and Corollaries 2–3.

    Parameters
    ----------
    parameters : Parameters
    eps1, eps2 : float, optional
        ε of the control law, 1/s (default the parameter set's).
    multipliers : array_like, shape (8,), optional
        Young multipliers r1…r8 > 0 (default all 1).
    airspeed : float, optional
        U, m/s (default U_ref).
    split : (float, float), optional
        λ3*, λ6*; by default the split that maximises μ_m.
    """
    const = constants(parameters)
    speed_ratio = parameters.speed_ratio(airspeed)
    eps1 = parameters.controller.eps1 if eps1 is None else float(eps1)
    eps2 = parameters.controller.eps2 if eps2 is None else float(eps2)
    r = np.ones(8) if multipliers is None else np.asarray(multipliers, dtype=float)
    if r.shape != (8,) or not np.all(r > 0):
        raise ParameterError(f"multipliers = {r.tolist()}: need eight values r1..r8 > 0")
    problem = _Problem.of(parameters, speed_ratio)
    lam = problem.lambdas(eps1, eps2, r)
    l = problem.l
    mu3 = PI**4 * lam[2] / (16 * l**4) - lam[1]
    mu6 = PI**2 * lam[5] / (4 * l**2) - lam[4]
    checks = {
        "eps1 bound": 0 < eps1 < const.eps1_max,
        "eps2 bound": 0 < eps2 < const.eps2_max,
        "lambda1 > 0": lam[0] > 0,
        "lambda3 > 0": lam[2] > 0,
        "lambda4 > 0": lam[3] > 0,
        "lambda6 > 0": lam[5] > 0,
        "mu3 > 0": mu3 > 0,
        "mu6 > 0": mu6 > 0,
    }
    failed = tuple(name for name in INEQUALITIES if not checks[name])
    alpha = max(eps1 / const.K_m1, eps2 / const.K_m2)
    mu_m, (l3s, l6s) = _mu_m(problem, const, *lam, split)
    if not failed and not (0 < l3s < lam[2] and 0 < l6s < lam[5]):
        failed = ("split",)
    rate = mu_m / (1 + alpha) if not failed else math.nan
    K_E = (1 + alpha) / (1 - alpha) if alpha < 1 else math.inf
    # the paper's (2/c_phi) sqrt(2l K_E / (pi I_w)); Agmon + one Poincare on f'; Agmon + two on f
    K_phi = math.sqrt(8 * l * K_E / (PI * problem.I_w * problem.c_phi_sq))
    K_omega_y = math.sqrt(8 * l * K_E / (PI * problem.rho * problem.c_w_sq))
    K_omega = math.sqrt(32 * l**3 * K_E / (PI**3 * problem.rho * problem.c_w_sq))
    names = [f"r{i}" for i in range(1, 9)]
    mult = dict(zip(names, map(float, r))) | {"lambda3_star": float(l3s), "lambda6_star": float(l6s)}
    lambdas = {f"lambda{i}": float(v) for i, v in enumerate(lam, start=1)}
    return Certificate(
        const,
        eps1,
        eps2,
        speed_ratio * parameters.aero.U_ref,
        lambdas,
        float(mu3),
        float(mu6),
        float(mu_m),
        float(alpha),
        float(rate),
        K_E,
        K_omega,
        K_omega_y,
        K_phi,
        mult,
        failed,
        _aero(parameters, speed_ratio)[1],
    )


def optimise(
    parameters: Parameters,
    *,
    airspeed: float | None = None,
    free_eps: bool = False,
    eps1: float | None = None,
    eps2: float | None = None,
) -> Certificate:
    """The best certified rate Λ over r1…r8 and the splits λ3*, λ6* (and over ε within its bounds when
    `free_eps`), at airspeed U in m/s (default U_ref).

    With r, ε, the splits and Λ as positive unknowns every inequality of Assumption 1 and every term of
    μ_m is a posynomial bounded by a monomial, so the search is a geometric program: convex in the
    logarithms, its optimum global and its infeasibility a proof (cvxpy, Clarabel; docs/certificate.md).
    The certificate returned is `evaluate` at the solver's r and ε, so that nothing of the solver is
    trusted unchecked; the multipliers are in it to be re-checked. Free ε stays below 0.99995 of its
    bound, so that K_E = (1 + α)/(1 − α) stays finite. Where Assumption 1 cannot hold, the certificate is
    `evaluate` at the point of least relative violation, and its ``failed`` says which inequalities fail.
    """
    e1 = parameters.controller.eps1 if eps1 is None else float(eps1)
    e2 = parameters.controller.eps2 if eps2 is None else float(eps2)
    return _optimise(parameters, parameters.speed_ratio(airspeed), free_eps, e1, e2)


FREE_EPS_MARGIN = 0.99995
"""Free ε stays below this fraction of its bound (K_E finite)."""

SOLVER_TOLERANCES = dict(tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12)
"""Clarabel's tolerances for the geometric program: its default 1e-8 leaves the rate up to 1e-6 below the
optimum near the certified speed; these leave it within 1e-8 (a test steps the multipliers)."""

RATE_FLOOR = 1e-300
"""The least μ_m/2 the least-violation problem allows (1/s): it keeps that problem's optimum attained."""


def _optimise(
    parameters: Parameters, speed_ratio: float, free_eps: bool, eps1: float, eps2: float
) -> Certificate:
    """`optimise` at a speed ratio s = U / U_ref, ε fixed at (eps1, eps2) unless `free_eps`."""
    airspeed = speed_ratio * parameters.aero.U_ref
    const = constants(parameters)
    if not free_eps and not (0 < eps1 < const.eps1_max and 0 < eps2 < const.eps2_max):
        return evaluate(parameters, eps1=eps1, eps2=eps2, airspeed=airspeed)  # no multipliers can help
    compiled = program(_Problem.of(parameters, speed_ratio), const, None if free_eps else (eps1, eps2))
    point = compiled.best() or compiled.least_violation()
    if point is None:
        return evaluate(parameters, eps1=eps1, eps2=eps2, airspeed=airspeed)
    r, a1, a2 = point
    return evaluate(parameters, eps1=a1, eps2=a2, multipliers=r, airspeed=airspeed)


def _coefficients(k: _Problem, const: Constants) -> list[tuple[list[float], float]]:
    """Per inequality of Assumption 1 (docs/certificate.md), the coefficients of its posynomial's terms
    and of its monomial bound, in the order of `_Program._monomials`: λ1 ≥ τ, λ4 ≥ τ, (p3 λ3* − λ2)/λ_M ≥ τ,
    (p6 λ6* − λ5)/λ_M ≥ τ, b3(λ3 − λ3*) ≥ τ and b6(λ6 − λ6*) ≥ τ."""
    l, rho, I_w, x = k.l, k.rho, k.I_w, k.x
    aw, bw, gw, ap, bp, gp = k.alpha_w, k.beta_w, k.gamma_w, k.alpha_phi, k.beta_phi, k.gamma_phi
    a, ms_max = const.lambda_max_M, const.lambda_max_Ms
    c1 = 8 * l**4 / (PI**4 * rho * k.c_w_sq)
    c4 = 4 * l**2 / (PI**2 * I_w * k.c_phi_sq)
    top3, top6 = rho * k.eta_w * k.c_w_sq, I_w * k.eta_phi * k.c_phi_sq
    return [
        ([1.0, k.eta_w / 2, c1 * aw, c1 * bw, c1 * gw], 1.0),
        ([1.0, k.eta_phi / 2, c4 * aw / 2, c4 * gp / 2, c4 * ap / 2, c4 * bp / 2, c4 * aw / 2, c4 * ap], 1.0),
        ([a, gw, aw / 2, gp / 2, gw / 2, (bw + gp) / 2], PI**4 / (16 * l**4)),
        ([a, bp, (bw + gp) / 2, ap / 2, bp / 2, bw / 2], PI**2 / (4 * l**2)),
        (
            [
                4 * l**3 * ms_max / PI**2,
                1.0,
                rho * 2 * l**3 * x / PI**2 * (4 * l / PI**2 + k.m_s / rho),
                rho * (8 * l**4 * (2 + x) / PI**4 + 2 * l**3 * (2 + x) * k.m_s / (PI**2 * rho)),
                top3 / 2,
            ],
            top3,
        ),
        (
            [
                l * ms_max,
                1.0,
                l * x * (2 * l * rho / PI**2 + k.m_s / 2),
                2 * l**2 * (2 * k.I_w_star + x * rho) / PI**2 + l * (2 * k.J_s_star + x * k.m_s) / 2,
                top6 / 2,
            ],
            top6,
        ),
    ]


PROGRAMS_KEPT = 16
"""Compiled programs `program` keeps, the least recently used dropped first."""

_PROGRAMS: OrderedDict = OrderedDict()


def program(problem: _Problem, const: Constants, eps: tuple[float, float] | None) -> _Program:
    """The geometric program of one `_Problem` (ε fixed, or free when `eps` is None): compiled once for
    the wing, its ε and the coefficients that are zero, and kept (`PROGRAMS_KEPT`), its coefficients set
    to this problem's."""
    coefficients = _coefficients(problem, const)
    pattern = tuple(tuple(c != 0 for c in [*terms, bound]) for terms, bound in coefficients)
    key = (pattern, eps, const.eps1_max, const.eps2_max, const.K_m1, const.K_m2)
    if key not in _PROGRAMS:
        _PROGRAMS[key] = _Program(pattern, const, eps)
        while len(_PROGRAMS) > PROGRAMS_KEPT:
            _PROGRAMS.popitem(last=False)
    _PROGRAMS.move_to_end(key)
    compiled = _PROGRAMS[key]
    values = [c for terms, bound in coefficients for c in [*terms, bound] if c != 0]
    for parameter, value in zip(compiled.parameters, values, strict=True):
        parameter.value = value
    return compiled


class _Program:
    """Assumption 1 and μ_m as a geometric program (docs/certificate.md): unknowns r1…r8, the splits λ3*,
    λ6*, τ = μ_m/2 and, with ε free, ε1, ε2 and σ ≥ 1 + α. Its coefficients are cvxpy parameters, so that
    cvxpy compiles it once and solves it again at each airspeed of a sweep (`program`); a coefficient
    that is zero is a term that is not there (a geometric program takes positive ones only), so which
    are zero (`pattern`) is part of what is compiled."""

    def __init__(
        self, pattern: tuple[tuple[bool, ...], ...], const: Constants, eps: tuple[float, float] | None
    ):
        import cvxpy as cp

        self.cp, self.eps = cp, eps
        self.r = cp.Variable(8, pos=True)
        self.rate, self.l3, self.l6 = (cp.Variable(pos=True) for _ in range(3))
        if eps is None:
            self.e1, self.e2, self.sigma = (cp.Variable(pos=True) for _ in range(3))
            bounds = [
                self.e1 <= FREE_EPS_MARGIN * const.eps1_max,
                self.e2 <= FREE_EPS_MARGIN * const.eps2_max,
                1 + self.e1 / const.K_m1 <= self.sigma,
                1 + self.e2 / const.K_m2 <= self.sigma,
            ]
        else:
            self.e1, self.e2 = eps
            self.sigma = 1 + max(eps[0] / const.K_m1, eps[1] / const.K_m2)
            bounds = []
        self.parameters: list = []
        sides = []
        for (terms, bound), kept in zip(self._monomials(), pattern):
            *inside, rhs = (self._term(m, present) for m, present in zip([*terms, bound], kept))
            inside = [t for t in inside if t is not None]
            sides.append((sum(inside[1:], inside[0]), 0.0 if rhs is None else rhs))
        worst = cp.Variable(pos=True)
        self._best = cp.Problem(
            cp.Maximize(self.rate / self.sigma), [lhs <= rhs for lhs, rhs in sides] + bounds
        )
        self._least = cp.Problem(
            cp.Minimize(worst),
            [lhs <= worst * rhs for lhs, rhs in sides] + [self.rate >= RATE_FLOOR] + bounds,
        )

    def _term(self, monomial, present: bool):
        """``c · monomial`` with c a new parameter, or None for a zero coefficient."""
        if not present:
            return None
        c = self.cp.Parameter(pos=True)
        self.parameters.append(c)
        return c * monomial

    def _monomials(self) -> list[tuple[list, object]]:
        """Per inequality the monomials of its terms and of its bound (the order of `_coefficients`)."""
        r1, r2, r3, r4, r5, r6, r7, r8 = (self.r[i] for i in range(8))
        e1, e2, t, l3, l6 = self.e1, self.e2, self.rate, self.l3, self.l6
        return [
            ([t, e1 / r1, e1 / r4, e1 / r5, e1 / r3], e1),
            ([t, e2 / r2, r6, e2 * r6, 1 / r8, e2 / r8, e1 * r4, e2], e2),
            ([t, 1.0, 1 / r6, e2 / r6, e1 * r3, 1 / r7], l3),
            ([t, 1.0, r7, r8, e2 * r8, e1 * r5], l6),
            ([t, l3, e2, e1, e1 * r1], 1.0),
            ([t, l6, e1, e2, e2 * r2], 1.0),
        ]

    def _solve(self, problem) -> tuple[np.ndarray, float, float] | None:
        """``(r, ε1, ε2)`` at the optimum of `problem`, or None where the solver finds none."""
        cp = self.cp
        try:
            with warnings.catch_warnings():  # an inaccurate optimum is still a point: `evaluate` checks it
                warnings.filterwarnings("ignore", "Solution may be inaccurate", UserWarning)
                problem.solve(gp=True, solver="CLARABEL", **SOLVER_TOLERANCES)
        except cp.SolverError:
            return None
        if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self.r.value is None:
            return None
        r = np.where(np.isfinite(self.r.value) & (self.r.value > 0), self.r.value, 1.0)
        if self.eps is not None:
            return r, *self.eps
        return r, float(self.e1.value), float(self.e2.value)

    def best(self) -> tuple[np.ndarray, float, float] | None:
        """The point of the best rate 2τ/σ, or None where Assumption 1 cannot hold."""
        return self._solve(self._best)

    def least_violation(self) -> tuple[np.ndarray, float, float] | None:
        """The point where the largest ratio of an inequality's two sides is least (≥ 1 where they
        cannot all hold), τ kept above `RATE_FLOOR`."""
        return self._solve(self._least)


def certified_speed(
    parameters: Parameters,
    *,
    free_eps: bool = False,
    eps1: float | None = None,
    eps2: float | None = None,
    rtol: float = 1e-4,
    max_ratio: float = 1e4,
    progress: bool = False,
) -> float:
    """Largest airspeed (m/s) at which the optimiser finds Assumption 1 feasible.

    With ε fixed (`eps1`, `eps2`, default the parameter set's) or free within its bounds.
    Each airspeed's feasibility is `optimise`'s geometric program, so the bisection brackets the speed
    where Assumption 1 stops being feasible to `rtol`. Returns 0 if not feasible even at U = 0.
    With `progress`, a bar counts the feasibility searches (on a terminal).
    """
    bar = progress_counter("certified speed: feasibility searches", None, progress)
    e1 = parameters.controller.eps1 if eps1 is None else float(eps1)
    e2 = parameters.controller.eps2 if eps2 is None else float(eps2)

    def feasible(s: float) -> bool:
        bar.update()
        return _optimise(parameters, s, free_eps, e1, e2).holds

    with bar:
        if not feasible(0.0):
            return 0.0
        lo, hi = 0.0, 1.0
        while feasible(hi):
            lo, hi = hi, 2 * hi
            if hi > max_ratio:
                return math.inf
        while hi - lo > rtol * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
        return lo * parameters.aero.U_ref
