"""The paper's certificate beside the model: the true decay rate, the closed-loop flutter speed, the
gains the certificate does not see, the trajectories it bounds, and the computed certificate
(docs/certificate.md)."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import partial

import numpy as np
import pandas as pd
from control import ControlPlot

from ..analysis.flutter import Boundary, flutter_boundary
from ..analysis.simulate import response, sup_norms
from ..analysis.spectrum import spectral_abscissa
from ..core.parallel import ExecutorSpec, map_points
from ..core.results import Result
from ..model import Model
from ..parameters import ParameterError, Parameters
from ..plotting.spectra import rates_plot
from .lyapunov import ComputedCertificate, computed_certificate
from .paper import (
    Certificate,
    certified_speed,
    optimise,
)

__all__ = [
    "against_spectrum",
    "CertifiedRates",
    "certified_rates",
    "trajectory_check",
    "Comparison",
    "compare",
    "Certification",
    "certify",
]


def _rows_at_speed(model: Model, k1: np.ndarray, k2: np.ndarray, airspeed: float) -> list[dict]:
    """Rows of `against_spectrum` at one airspeed, m/s."""
    p = model.parameters
    rate = optimise(p, airspeed=airspeed).rate
    g1, g2 = np.meshgrid(k1, k2, indexing="ij")
    abscissa = spectral_abscissa(model.state_matrix(airspeed, k1=g1, k2=g2))
    return [
        dict(
            k1=float(a1),
            k2=float(a2),
            airspeed=airspeed,
            speed_ratio=p.speed_ratio(airspeed),
            rate=rate,
            spectral_abscissa=float(sa),
            spectral_energy_rate=-2 * float(sa),
            conservatism=-2 * float(sa) / rate,
        )
        for a1, a2, sa in zip(g1.ravel(), g2.ravel(), abscissa.ravel())
    ]


def against_spectrum(model: Model, k1, k2, airspeeds, *, executor: ExecutorSpec = None) -> pd.DataFrame:
    """Certified rate Λ beside the true energy decay rate −2·s(A_N) over gains and airspeeds (m/s).

    Λ is optimised once per airspeed (it does not involve k1, k2); the spectrum is computed for
    every (k1, k2, U). The airspeeds run on `executor` if given. Returns a DataFrame with columns
    ``k1``, ``k2``, ``airspeed`` (m/s), ``speed_ratio``, ``rate`` (Λ, 1/s, NaN where not certified),
    ``spectral_abscissa``, ``spectral_energy_rate`` (−2 s, 1/s) and ``conservatism`` (their ratio).
    """
    speeds = [float(u) for u in np.atleast_1d(airspeeds)]
    work = partial(_rows_at_speed, model, np.atleast_1d(k1), np.atleast_1d(k2))
    return pd.DataFrame([row for rows in map_points(work, speeds, executor=executor) for row in rows])


@dataclass(frozen=True, eq=False)
class CertifiedRates(Result):
    """The certified rate Λ beside the true energy decay rate −2·s(A_N) against airspeed
    (`certified_rates`).

    Attributes
    ----------
    airspeed : ndarray
        m/s.
    certified_rate : ndarray
        Λ at the parameter set's ε, 1/s (NaN where Assumption 1 fails).
    decay_rate : ndarray
        −2·s(A_N) of the closed loop, 1/s.
    """

    airspeed: np.ndarray
    certified_rate: np.ndarray
    decay_rate: np.ndarray

    def to_pandas(self) -> pd.DataFrame:
        """Columns ``airspeed, certified_rate, decay_rate, conservatism`` (their ratio)."""
        data = {
            "airspeed": self.airspeed,
            "certified_rate": self.certified_rate,
            "decay_rate": self.decay_rate,
        }
        return pd.DataFrame(data).assign(conservatism=self.decay_rate / self.certified_rate)

    def to_dict(self) -> dict:
        """The columns of `to_pandas` as lists."""
        return {name: column.tolist() for name, column in self.to_pandas().items()}

    def plot(self, ax=None, *, title: str | None = None) -> ControlPlot:
        """Both rates against airspeed (`aeroflex.plotting.spectra.rates_plot`)."""
        return rates_plot(self, ax, title=title)


def certified_rates(model: Model, airspeeds) -> CertifiedRates:
    """Λ at the parameter set's ε (`optimise`) and −2·s(A_N) of the closed loop at each airspeed (m/s)."""
    u = np.atleast_1d(np.asarray(airspeeds, dtype=float))
    rates = np.array([optimise(model.parameters, airspeed=speed).rate for speed in u])
    return CertifiedRates(u, rates, -2 * spectral_abscissa(model.state_matrix(u)))


def trajectory_check(
    model: Model, certificate: Certificate, x0: np.ndarray, times: np.ndarray
) -> pd.DataFrame:
    """Theorem 3 and Corollary 3 along a closed-loop trajectory of the model (exact exponential).

    The closed loop uses the certificate's ε. Each ``*_ratio`` column is the measured quantity over
    its certified bound, so the certificate holds along the trajectory where every ratio is ≤ 1:
    ``energy_ratio = E(t) / (K_E E(0) e^{−Λt})`` and, for ψ in ω, ω_y, φ,
    ``psi_ratio = ‖ψ(·,t)‖∞ / (K_ψ √E(0) e^{−Λt/2})``.
    """
    controller = dataclasses.replace(
        model.parameters.controller, eps1=certificate.eps1, eps2=certificate.eps2
    )
    states = response(model, x0, times, airspeed=certificate.airspeed, controller=controller).states.T
    energy = model.energy(states)
    decay = np.exp(-certificate.rate * np.asarray(times))
    out = {"t": times, "energy": energy, "energy_ratio": energy / (certificate.K_E * energy[0] * decay)}
    norms = sup_norms(model, states)
    for name, constant in (
        ("omega", certificate.K_omega),
        ("omega_y", certificate.K_omega_y),
        ("phi", certificate.K_phi),
    ):
        out[f"{name}_ratio"] = norms[name] / (constant * np.sqrt(energy[0]) * np.sqrt(decay))
    return pd.DataFrame(out)


@dataclass(frozen=True, eq=False)
class Comparison(Result):
    """The paper's certificate at one airspeed beside what the model does: the result of `compare`.

    Attributes
    ----------
    certificate : Certificate
        The best certificate over the free multipliers (ε fixed, or free within its bounds).
    spectral_abscissa : float
        s(A_N) of the closed loop with the certificate's ε, 1/s.
    certified_speed : float
        Largest airspeed at which Assumption 1 was found feasible, m/s (``inf``: beyond the search).
    flutter : Boundary
        Closed-loop flutter search with the certificate's ε.
    parameters : Parameters
    """

    certificate: Certificate
    spectral_abscissa: float
    certified_speed: float
    flutter: Boundary
    parameters: Parameters

    @property
    def spectral_energy_rate(self) -> float:
        """True energy decay rate of the model, −2 s(A_N), 1/s."""
        return -2.0 * self.spectral_abscissa

    @property
    def conservatism(self) -> float:
        """−2 s(A_N) / Λ: how many times slower the certificate is than the model (NaN: no certificate)."""
        return self.spectral_energy_rate / self.certificate.rate if self.certificate.holds else math.nan

    def to_dict(self) -> dict:
        """Plain data, keys as in the README (``aeroflex certify --json``); not-finite values stay floats."""
        cert, const = self.certificate, self.certificate.constants
        return {
            "assumption_holds": cert.holds,
            "failed": list(cert.failed),
            "K_m1": const.K_m1,
            "K_m2": const.K_m2,
            "eps1_star": const.eps1_star,
            "eps2_star": const.eps2_star,
            "eps1": cert.eps1,
            "eps2": cert.eps2,
            "lambdas": cert.lambdas,
            "mu3": cert.mu3,
            "mu6": cert.mu6,
            "mu_m": cert.mu_m,
            "alpha": cert.alpha,
            "rate": cert.rate,
            "K_E": cert.K_E,
            "K_omega": cert.K_omega,
            "K_omega_y": cert.K_omega_y,
            "K_phi": cert.K_phi,
            "multipliers": cert.multipliers,
            "spectral_abscissa": self.spectral_abscissa,
            "spectral_energy_rate": self.spectral_energy_rate,
            "conservatism": self.conservatism,
            "certified_speed": self.certified_speed,
            "flutter_speed": self.flutter.speed,
            "flutter_status": self.flutter.status,
            "flutter_speed_range": list(self.flutter.speed_range),
            "airspeed": cert.airspeed,
            "absolute_values_used": cert.absolute_values_used,
            "assumed": sorted(self.parameters.assumed),
        }

    def to_pandas(self) -> pd.DataFrame:
        """The headline numbers as a table with columns ``quantity``, ``value``, ``unit``."""
        rows = [
            ("certified rate Λ", self.certificate.rate, "1/s"),
            ("K_E", self.certificate.K_E, ""),
            ("true energy decay rate −2 s(A_N)", self.spectral_energy_rate, "1/s"),
            ("conservatism −2 s(A_N) / Λ", self.conservatism, ""),
            ("certified speed", self.certified_speed, "m/s"),
            (
                "closed-loop flutter speed",
                math.nan if self.flutter.speed is None else self.flutter.speed,
                "m/s",
            ),
        ]
        return pd.DataFrame(rows, columns=["quantity", "value", "unit"])


def compare(
    model: Model,
    *,
    airspeed: float | None = None,
    eps1: float | None = None,
    eps2: float | None = None,
    free_eps: bool = False,
    speed_range: tuple[float, float] | None = None,
    speed_rtol: float = 1e-4,
    progress: bool = False,
) -> Comparison:
    """The best certificate at an airspeed (m/s) beside the model's decay rate, the certified speed
    beside the closed-loop flutter speed (searched in `speed_range`, default `aeroflex.analysis.pk.default_speed_range`).

    ε is the parameter set's, or `eps1`, `eps2` given together, or free within its bounds. The
    certified speed is bisected to `speed_rtol` relative.
    """
    if (eps1 is None) != (eps2 is None):
        raise ParameterError(f"eps1 = {eps1!r}, eps2 = {eps2!r}: give both or neither")
    p = model.parameters
    cert = optimise(p, airspeed=airspeed, free_eps=free_eps, eps1=eps1, eps2=eps2)
    controller = dataclasses.replace(p.controller, eps1=cert.eps1, eps2=cert.eps2)
    abscissa = float(spectral_abscissa(model.state_matrix(airspeed, controller=controller)))
    speed = certified_speed(p, free_eps=free_eps, eps1=eps1, eps2=eps2, rtol=speed_rtol, progress=progress)
    flutter = flutter_boundary(model, speed_range, controller=controller)
    return Comparison(cert, abscissa, speed, flutter, p)


@dataclass(frozen=True, eq=False)
class Certification(Result):
    """The paper's certificate beside the model (`Comparison`) and, if asked, the best quadratic
    certificate of the model (`ComputedCertificate`): the result of `certify`.

    Attributes
    ----------
    comparison : Comparison or None
        None on a wing that varies along the span, where the paper's certificate does not apply.
    computed : ComputedCertificate or None
    """

    comparison: Comparison | None
    computed: ComputedCertificate | None = None

    def to_dict(self) -> dict:
        """`Comparison.to_dict`, with `ComputedCertificate.to_dict` where computed."""
        paper = self.comparison.to_dict() if self.comparison else {}
        return paper | (self.computed.to_dict() if self.computed else {})

    def to_pandas(self) -> pd.DataFrame:
        """The headline numbers (`Comparison.to_pandas`, or the computed certificate's)."""
        return self.comparison.to_pandas() if self.comparison else self.computed.to_pandas()


def certify(
    model: Model, *, airspeed: float | None = None, computed: bool = False, K: float | None = None, **options
) -> Certification:
    """`compare` at an airspeed (m/s), and with `computed` the best quadratic certificate of the model
    with constant `K` (default the paper's K_E) in the same speed range. `options` are the other
    keywords of `compare` (``eps1, eps2, free_eps, speed_range, progress``, ...).

    On a wing that varies along the span the paper's certificate does not apply: with `computed` and a
    given `K` the computed certificate stands alone (in ``speed_range``, default the parameter set's)."""
    if K is not None and not computed:
        raise ParameterError(f"K = {K:g}: applies to the computed certificate only (computed=True)")
    if computed and K is not None and not model.parameters.uniform:
        found = computed_certificate(model, K, airspeed=airspeed, speed_range=options.get("speed_range"))
        return Certification(None, found)
    comparison = compare(model, airspeed=airspeed, **options)
    if not computed:
        return Certification(comparison)
    K = comparison.certificate.K_E if K is None else K
    if not math.isfinite(K):
        raise ParameterError(
            "K = inf: the paper's K_E is infinite here; give the constant K of the computed certificate"
        )
    found = computed_certificate(model, K, airspeed=airspeed, speed_range=comparison.flutter.speed_range)
    return Certification(comparison, found)
