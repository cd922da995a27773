"""The best certificate a quadratic Lyapunov function gives on the Galerkin model (docs/certificate.md).

In the model's energy coordinates ``E = |x|²/2``. If a symmetric P satisfies ``I ≼ P ≼ K I`` and
``AᵀP + PA + ΛP ≼ 0``, then V = xᵀPx decays like e^{−Λt} and ``E(t) ≤ K E(0) e^{−Λt}`` for every
solution of the model: the paper's form of certificate, with the constants computed instead of
bounded. For each rate Λ below −2·s(A) the least K is a semidefinite program (cvxpy with the Clarabel
solver, the ``sdp`` extra); the best Λ at a given K follows by bisection. Without the solver,
`lyapunov_certificate` gives a valid, cheaper certificate from one Lyapunov equation.

Every certificate returned is re-verified independently of the solver, by symmetric eigenvalue
problems on the returned P: its ``rate`` and ``K`` are the values that P provably attains
(``K = λmax(P)/λmin(P)``, ``Λ = λmin(P^{-½}(−AᵀP − PA)P^{-½})``), never the solver's claim.

The SDP on 4N × 4N matrices grows fast with the order (Clarabel: 0.14 s at N = 4, 2.7 s at N = 8,
85 s at N = 16), while the front converges in N long before (K agrees between N = 4 and 8 to 4e-6 on
``paper``). `converged_front_order` finds the smallest order whose front agrees with the next one,
and the certificate is computed there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.linalg
from control import ControlPlot

from ..analysis.pk import default_speed_range
from ..analysis.spectrum import spectral_abscissa
from ..core.errors import ParameterError
from ..core.results import Result
from ..model import Model
from ..parameters import Parameters
from ..plotting.spectra import front_plot

__all__ = [
    "QuadraticCertificate",
    "numerical_abscissa",
    "verify",
    "lyapunov_certificate",
    "least_K",
    "best_rate",
    "front",
    "converged_front_order",
    "sdp_available",
    "computed_certified_speed",
    "ComputedCertificate",
    "computed_certificate",
]


@dataclass(frozen=True, eq=False)
class QuadraticCertificate(Result):
    """``E(t) ≤ K E(0) e^{−Λt}`` proved by ``V = xᵀPx`` for the state matrix it was made for.

    Attributes
    ----------
    rate : float
        Λ, 1/s, as verified on P.
    K : float
        ``λmax(P)/λmin(P)`` (P is scaled so that λmin(P) = 1).
    P : ndarray, shape (n, n)
    method : str
        ``'sdp'`` or ``'lyapunov'``.
    residuals : dict
        The three matrix inequalities checked on P: ``lower`` = λmin(P) − 1, ``upper`` = K − λmax(P),
        ``decay`` = λmax(AᵀP + PA + ΛP) / ‖P‖ (≤ 0 up to round-off).
    """

    rate: float
    K: float
    P: np.ndarray
    method: str
    residuals: dict

    def to_dict(self) -> dict:
        """``rate``, ``K``, ``method`` and ``residuals`` (the matrix P is left out)."""
        return {"rate": self.rate, "K": self.K, "method": self.method, "residuals": dict(self.residuals)}

    def to_pandas(self) -> pd.DataFrame:
        """One row: ``rate, K, method`` and each residual."""
        return pd.DataFrame([{"rate": self.rate, "K": self.K, "method": self.method} | dict(self.residuals)])


def numerical_abscissa(a: np.ndarray) -> float:
    """``ω(A) = λmax((A + Aᵀ)/2)``, 1/s: the largest instantaneous growth rate of ``|x|``.

    In energy coordinates ``dE/dt ≤ 2 ω(A) E``; where ω(A) ≥ 0 no certificate with K = 1 has a
    positive rate.
    """
    return float(np.linalg.eigvalsh(0.5 * (a + a.T))[-1])


def verify(a: np.ndarray, p: np.ndarray, method: str) -> QuadraticCertificate:
    """The certificate that a symmetric positive definite P provably gives for A.

    P is scaled so that λmin(P) = 1; then K = λmax(P)/λmin(P), and Λ is the largest rate with
    ``AᵀP + PA + ΛP ≼ 0``: the smallest eigenvalue of the definite pencil (−(AᵀP + PA), P). Only
    symmetric eigenvalue problems are solved; no optimiser is trusted.
    """
    p = 0.5 * (p + p.T)
    low = np.linalg.eigvalsh(p)[0]
    if not low > 0:
        raise ParameterError("the Lyapunov matrix P is not positive definite: no certificate")
    p = p / low
    eig = np.linalg.eigvalsh(p)
    lie = a.T @ p + p @ a
    lie = 0.5 * (lie + lie.T)
    rate = float(scipy.linalg.eigh(-lie, p, eigvals_only=True)[0])
    decay = np.linalg.eigvalsh(lie + rate * p)[-1] / eig[-1]
    K = float(eig[-1] / eig[0])
    residuals = {"lower": float(eig[0] - 1.0), "upper": float(K * eig[0] - eig[-1]), "decay": float(decay)}
    return QuadraticCertificate(rate, K, p, method, residuals)


def _check_rate(a: np.ndarray, rate: float) -> None:
    """A certificate rate must lie in ``[0, −2 s(A))``."""
    limit = -2.0 * float(spectral_abscissa(a))
    if not 0 <= rate < limit:
        raise ParameterError(f"rate = {rate:g} 1/s: must be from 0 to below -2 s(A) = {limit:g} 1/s")


def _weights(a: np.ndarray) -> list[np.ndarray]:
    """The Q tried by `lyapunov_certificate`: the identity, and the dissipation of A made definite
    (−(A + Aᵀ)/2 shifted so its smallest eigenvalue is 1e-3 of its largest), which weights the
    Kelvin–Voigt-damped velocities as the energy balance does."""
    n = a.shape[0]
    dissipation = -0.5 * (a + a.T)
    eig = np.linalg.eigvalsh(dissipation)
    shift = 1e-3 * np.abs(eig).max() - eig[0]
    return [np.eye(n), dissipation + shift * np.eye(n)]


def lyapunov_certificate(a: np.ndarray, rate: float, q: np.ndarray | None = None) -> QuadraticCertificate:
    """A certificate without an SDP: P solves ``(A + Λ/2)ᵀP + P(A + Λ/2) = −Q``.

    Then ``AᵀP + PA + ΛP = −Q ≼ 0``, so the rate is at least Λ and K = cond(P). Without `q`, the
    Q of `_weights` are tried and the smallest K is kept. Needs ``0 <= Λ < −2 s(A)``.
    """
    _check_rate(a, rate)
    shifted = a + 0.5 * rate * np.eye(a.shape[0])
    found = []
    for weight in _weights(a) if q is None else [q]:
        try:
            found.append(verify(a, scipy.linalg.solve_continuous_lyapunov(shifted.T, -weight), "lyapunov"))
        except ParameterError:  # round-off left P indefinite for this Q
            continue
    if not found:
        raise ParameterError(f"rate = {rate:g} 1/s: no Lyapunov-equation certificate in double precision")
    return min(found, key=lambda cert: cert.K)


def sdp_available() -> bool:
    """Whether cvxpy and the Clarabel solver are installed (``pip install "aeroflex[sdp]"``)."""
    try:
        import cvxpy

        return "CLARABEL" in cvxpy.installed_solvers()
    except ImportError:
        return False


class _LeastK:
    """The SDP ``min K : I ≼ P ≼ K I, AᵀP + PA + ΛP ≼ 0`` for one A, compiled once for every Λ."""

    def __init__(self, a: np.ndarray):
        if not sdp_available():
            raise ParameterError(
                'the computed certificate needs cvxpy and Clarabel: pip install "aeroflex[sdp]"'
            )
        import cvxpy as cp

        n = a.shape[0]
        scale = np.linalg.norm(a, 2)  # the decay inequality in units of ‖A‖, for the solver's tolerances
        self.a = a
        self.cp = cp
        self.p = cp.Variable((n, n), symmetric=True)
        self.k = cp.Variable()
        self.rate = cp.Parameter(nonneg=True)
        eye = np.eye(n)
        lie = (a.T / scale) @ self.p + self.p @ (a / scale) + (self.rate / scale) * self.p
        constraints = [self.p >> eye, self.p << self.k * eye, lie << 0]
        self.problem = cp.Problem(cp.Minimize(self.k), constraints)

    def __call__(self, rate: float) -> QuadraticCertificate | None:
        """The verified certificate at `rate`, or None if the solver finds none."""
        self.rate.value = float(rate)
        try:
            self.problem.solve(solver=self.cp.CLARABEL)
        except self.cp.SolverError:
            return None
        if self.problem.status not in ("optimal", "optimal_inaccurate") or self.p.value is None:
            return None
        try:
            return verify(self.a, self.p.value, "sdp")
        except ParameterError:
            return None


def least_K(a: np.ndarray, rate: float) -> QuadraticCertificate:
    """The least K of a quadratic certificate at rate Λ = `rate` (1/s), by SDP and verified."""
    _check_rate(a, rate)
    cert = _LeastK(a)(rate)
    if cert is None:
        raise ParameterError(f"rate = {rate:g} 1/s: the SDP found no certificate")
    return cert


def front(a: np.ndarray, fractions=(0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99)) -> pd.DataFrame:
    """The (Λ, K) front: the least K at rates Λ = fraction · (−2 s(A)).

    Returns
    -------
    DataFrame
        Columns ``target_rate`` (1/s), ``rate`` and ``K`` (verified on the returned P), and
        ``lyapunov_K`` (the cheaper bound of `lyapunov_certificate` at the same target).
    """
    limit = -2.0 * float(spectral_abscissa(a))
    solve = _LeastK(a)
    rows = []
    for fraction in fractions:
        target = fraction * limit
        cert = solve(target)
        cheap = lyapunov_certificate(a, target)
        rows.append(
            {
                "target_rate": target,
                "rate": math.nan if cert is None else cert.rate,
                "K": math.nan if cert is None else cert.K,
                "lyapunov_K": cheap.K,
            }
        )
    return pd.DataFrame(rows)


def best_rate(a: np.ndarray, K: float, *, rtol: float = 1e-4) -> QuadraticCertificate | None:
    """The best quadratic certificate whose constant is at most `K`: bisection on Λ over the SDP.

    Returns None when no positive rate is certified at this K (for K = 1 that is when the
    numerical abscissa is ≥ 0).
    """
    if not (math.isfinite(K) and K >= 1):
        raise ParameterError(f"K = {K:g}: must be a finite number >= 1")
    limit = -2.0 * float(spectral_abscissa(a))
    if limit <= 0:
        return None
    if K == 1:  # I ≼ P ≼ I leaves P = I: the rate is −2 ω(A)
        cert = verify(a, np.eye(a.shape[0]), "sdp")
        return cert if cert.rate > 0 else None
    solve = _LeastK(a)
    lo, hi, best = 0.0, limit, None
    while hi - lo > rtol * limit:
        mid = 0.5 * (lo + hi)
        cert = solve(mid)
        if cert is not None and cert.K <= K and cert.rate > 0:
            lo, best = mid, cert
        else:
            hi = mid
    return best


MAX_SDP_STATES = 32
"""Most states of a model whose certificate is computed: one SDP on 32 states takes about 3 s, the
certificate and its certified speed take some tens of them, and the cost grows like the sixth power
of the states (docs/performance.md)."""


def _check_sdp_size(model: Model, why: str) -> None:
    """One line, before any SDP, where a model is too large for one."""
    if model.state_size > MAX_SDP_STATES:
        raise ParameterError(
            f"the computed certificate: {why}, and at N = {model.order} the model has {model.state_size} states, more "
            f"than the {MAX_SDP_STATES} an SDP solves in reasonable time (its cost grows like the sixth power of "
            "the states); fewer lag states (lags = 1) make it smaller"
        )


def converged_front_order(
    parameters: Parameters,
    *,
    airspeed: float | None = None,
    fraction: float = 0.9,
    tol: float = 1e-4,
    max_order: int = 8,
) -> tuple[int, list[dict]]:
    """Smallest order N whose least K at ``Λ = fraction · (−2 s(A_N))`` agrees with order N + 1 to `tol`.

    Returns the order and one row per order tried (``order``, ``rate``, ``K``, ``relative_change``).
    """
    rows: list[dict] = []
    first = {order: Model.build(parameters, order) for order in (2, 3)}  # the front needs both
    _check_sdp_size(first[3], "the front is measured from N = 2 and 3")
    for order in range(2, max_order + 1):
        model = first.pop(order, None) or Model.build(parameters, order)
        _check_sdp_size(model, f"the front has not converged by N = {order - 1}")
        a = model.state_matrix(airspeed)
        cert = least_K(a, fraction * -2.0 * float(spectral_abscissa(a)))
        change = abs(cert.K - rows[-1]["K"]) / cert.K if rows else math.nan
        rows.append({"order": order, "rate": cert.rate, "K": cert.K, "relative_change": change})
        if rows and change <= tol:
            return order - 1, rows
    return max_order, rows


def _certifiable(parameters: Parameters, order: int, airspeed: float, K: float) -> bool:
    """Whether some positive rate is certified with constant K at this airspeed (least K at Λ → 0+)."""
    a = Model.build(parameters, order).state_matrix(airspeed)
    limit = -2.0 * float(spectral_abscissa(a))
    if limit <= 0:
        return False
    cert = _LeastK(a)(1e-6 * limit)
    return cert is not None and cert.K <= K


def computed_certified_speed(
    parameters: Parameters,
    K: float,
    *,
    order: int,
    speed_range: tuple[float, float],
    points: int = 9,
    rtol: float = 1e-3,
) -> float:
    """Largest airspeed (m/s) of `speed_range` up to which a quadratic certificate with constant K
    exists at every scan point: the first scan point that fails, refined by bisection (``inf`` if none
    fails, 0 if the lower end fails)."""
    lo, hi = speed_range
    grid = np.linspace(lo, hi, points)
    if not _certifiable(parameters, order, grid[0], K):
        return 0.0
    for previous, current in zip(grid[:-1], grid[1:]):
        if not _certifiable(parameters, order, current, K):
            good, bad = previous, current
            while bad - good > rtol * bad:
                mid = 0.5 * (good + bad)
                good, bad = (mid, bad) if _certifiable(parameters, order, mid, K) else (good, mid)
            return float(good)
    return math.inf


@dataclass(frozen=True, eq=False)
class ComputedCertificate(Result):
    """The best quadratic certificate of the model beside the spectrum: the result of `computed_certificate`.

    Attributes
    ----------
    K : float
        The constant asked for (the paper's K_E by default).
    certificate : QuadraticCertificate or None
        The best certificate with constant at most K, at `order` (None: no positive rate).
    order : int
        The order where the front converged (`converged_front_order`).
    convergence : DataFrame
        The least K at 0.9 (−2 s(A_N)) for the orders tried.
    front : DataFrame
        The (Λ, K) front at `order` (see `front`).
    numerical_abscissa : float
        ω(A) of the model at the order asked for, 1/s.
    spectral_energy_rate : float
        −2 s(A) of the model at the order asked for, 1/s.
    certified_speed : float
        `computed_certified_speed` at K in `speed_range`, m/s.
    speed_range : tuple of float
        Where the certified speed was looked for, m/s.
    """

    K: float
    certificate: QuadraticCertificate | None
    order: int
    convergence: pd.DataFrame
    front: pd.DataFrame
    numerical_abscissa: float
    spectral_energy_rate: float
    certified_speed: float
    speed_range: tuple[float, float]

    @property
    def rate(self) -> float:
        """Best certified rate Λ at K, 1/s (0 where none is positive)."""
        return 0.0 if self.certificate is None else self.certificate.rate

    def to_pandas(self) -> pd.DataFrame:
        """The (Λ, K) front: ``target_rate, rate, K, lyapunov_K``."""
        return self.front

    def plot(self, ax=None, *, label: str | None = None, point=None) -> ControlPlot:
        """The front with the Lyapunov bound and the spectral limit (`aeroflex.plotting.spectra.front_plot`)."""
        return front_plot(self, ax, label=label, point=point)

    def to_dict(self) -> dict:
        """The ``certify --computed --json`` keys: ``computed_rate``, ``computed_K``,
        ``computed_front`` (list of {"rate", "K"}), ``numerical_abscissa``, ``computed_order``,
        ``computed_residuals``, ``computed_convergence`` and ``computed_certified_speed``."""
        return {
            "computed_rate": self.rate,
            "computed_K": self.K,
            "computed_front": [{"rate": r, "K": k} for r, k in zip(self.front["rate"], self.front["K"])],
            "numerical_abscissa": self.numerical_abscissa,
            "computed_order": self.order,
            "computed_residuals": None if self.certificate is None else self.certificate.residuals,
            "computed_convergence": self.convergence.to_dict(orient="records"),
            "computed_certified_speed": self.certified_speed,
        }


def computed_certificate(
    model: Model, K: float, *, airspeed: float | None = None, speed_range: tuple[float, float] | None = None
) -> ComputedCertificate:
    """The best quadratic certificate with constant K at an airspeed (m/s), computed at the order where
    the front has converged, with the front there, the model's numerical and spectral abscissae, and
    the computed certified speed at K in `speed_range` (m/s, default
    `aeroflex.analysis.pk.default_speed_range`)."""
    if not (math.isfinite(K) and K >= 1):
        raise ParameterError(f"K = {K:g}: must be a finite number >= 1")
    p = model.parameters
    a = model.state_matrix(airspeed)
    speeds = tuple(map(float, default_speed_range(model) if speed_range is None else speed_range))
    energy_rate = -2.0 * float(spectral_abscissa(a))
    if energy_rate <= 0:  # not asymptotically stable here: no quadratic certificate has a positive rate
        empty = pd.DataFrame(columns=["target_rate", "rate", "K", "lyapunov_K"])
        order = model.order
        return ComputedCertificate(
            float(K),
            None,
            order,
            pd.DataFrame(columns=["order", "rate", "K", "relative_change"]),
            empty,
            numerical_abscissa(a),
            energy_rate,
            computed_certified_speed(p, K, order=order, speed_range=speeds),
            speeds,
        )
    order, rows = converged_front_order(p, airspeed=airspeed)
    converged = Model.build(p, order).state_matrix(airspeed)
    return ComputedCertificate(
        float(K),
        best_rate(converged, K),
        order,
        pd.DataFrame(rows),
        front(converged),
        numerical_abscissa(a),
        energy_rate,
        computed_certified_speed(p, K, order=order, speed_range=speeds),
        speeds,
    )
