"""The paper's certificate Λ beside the true decay rate −2·s(A_N), and the certified speed beside
the closed-loop flutter speed."""

from __future__ import annotations

import numpy as np
import pandas as pd

from aeroflex import Model
from aeroflex.analysis.simulate import static_state
from aeroflex.certify.comparison import against_spectrum, certified_rates, compare, trajectory_check
from aeroflex.certify.lyapunov import computed_certificate, front
from aeroflex.certify.paper import CertificateError
from aeroflex.reporting.page import Page
from aeroflex.studies.simulation import TIP_FORCE, TIP_MOMENT

TITLE = "The paper's Lyapunov certificate against the spectrum"

SPEED_RTOL = {False: 1e-4, True: 1e-2}
"""The bisection of the certified speed, full and quick configuration."""


def run(page: Page) -> None:
    cfg = page.config
    p = cfg.parameters
    model = Model.build(p, cfg.order)
    rtol = SPEED_RTOL[cfg.quick]
    try:
        paper = compare(model, speed_rtol=rtol)
    except CertificateError as exc:
        page.text(f"The certificate does not apply to this parameter set: {exc}.")
        return
    free = compare(model, free_eps=True, speed_rtol=rtol)
    rows = []
    for label, comparison in (("paper's ε", paper), ("ε free within its bounds", free)):
        cert, sa = comparison.certificate, comparison.spectral_abscissa
        rows.append(
            {
                "choice": label,
                "eps1 (1/s)": cert.eps1,
                "eps2 (1/s)": cert.eps2,
                "holds": cert.holds,
                "Λ (1/s)": cert.rate,
                "K_E": cert.K_E,
                "−2 s(A_N) (1/s)": -2 * sa,
                "conservatism": -2 * sa / cert.rate,
            }
        )
    page.text(
        "Λ is the best certified energy decay rate over the free multipliers r1…r8 and the splits λ3*, λ6* "
        "(a geometric program, so the optimum is global; the multipliers are in the CSV so the result can be re-checked); "
        "−2·s(A_N) is the true decay rate of the energy of the model; their ratio is the conservatism."
        + (
            " Some aerodynamic coefficients are negative: the bounds use their absolute values."
            if paper.certificate.absolute_values_used
            else ""
        )
    )
    page.table(pd.DataFrame(rows), "eps", "The paper's ε against the free optimum")
    page.table(
        pd.DataFrame([paper.certificate.multipliers]),
        "multipliers",
        "Multipliers of the paper's-ε certificate",
    )
    u_ref = p.aero.U_ref
    airspeeds = u_ref * np.array([1.0] if cfg.quick else [0.5, 1.0, 1.5])
    k1 = p.controller.k1 * np.array([0.2, 1.0, 5.0])
    k2 = p.controller.k2 * np.array([0.2, 1.0, 5.0])
    table = against_spectrum(model, k1, k2, airspeeds)
    page.table(table, "gains", "Λ does not depend on the gains, the spectrum does")
    u = u_ref * np.linspace(0.0, 1.6, 3 if cfg.quick else 9)
    fig = certified_rates(model, u).plot().figure
    page.figure(fig, "rates", "Certified rate Λ and true energy decay rate against airspeed")
    times = np.linspace(0.0, 10.0, 201)
    check = trajectory_check(
        model, paper.certificate, static_state(model, TIP_FORCE, TIP_MOMENT, airspeed=0.0), times
    )
    worst = check[["energy_ratio", "omega_ratio", "omega_y_ratio", "phi_ratio"]].max()
    page.table(
        pd.DataFrame([worst.to_dict()]),
        "trajectory",
        "Largest ratio of each quantity to its certified bound along the closed-loop response of the "
        "simulation study over 10 s (≤ 1: the bound holds)",
    )
    lo, hi = paper.flutter.speed_range
    page.table(
        pd.DataFrame(
            [
                {
                    "certified speed, paper's ε (m/s)": paper.certified_speed,
                    "certified speed, ε free (m/s)": free.certified_speed,
                    "closed-loop flutter speed (m/s)": paper.flutter.speed,
                    "flutter search": f"{paper.flutter.status}, {lo:g} to {hi:g} m/s",
                }
            ]
        ),
        "speeds",
        "Certified speed (Assumption 1 feasible) against the closed-loop flutter speed",
    )
    if cfg.quick:
        page.text(
            "The best quadratic certificate (a semidefinite program per rate) is not computed in the quick configuration."
        )
    else:
        _computed(page, model, paper)


def _computed(page: Page, model: Model, paper) -> None:
    """The best quadratic certificate: the (Λ, K) front at N and 2N, the gap, and the certified speeds."""
    p = model.parameters
    cert = paper.certificate
    result = computed_certificate(model, cert.K_E, speed_range=paper.flutter.speed_range)
    n = result.order
    fine = front(Model.build(p, 2 * n).state_matrix())
    page.text(
        "## The best quadratic certificate\n\n"
        "The paper's bound has the form E(t) ≤ K E(0) e^(−Λt) of a quadratic Lyapunov function. On the model, "
        "the least K at each rate Λ < −2·s(A) is a semidefinite program (I ≼ P ≼ K I, AᵀP + PA + ΛP ≼ 0; "
        "cvxpy with Clarabel), and every P it returns is re-checked by symmetric eigenvalue problems, so the "
        f"(Λ, K) below are what P provably gives. The front converges in the order: it is computed at N = {n}, "
        f"where it agrees with N = {n + 1}, and compared with 2N = {2 * n}. The Lyapunov-equation bound "
        "(P from (A + Λ/2)ᵀP + P(A + Λ/2) = −I, K = cond P) needs no solver."
    )
    table = result.front.assign(K_2N=fine["K"])
    page.table(
        table, "front", f"The (Λ, K) front at N = {n} and 2N = {2 * n}, with the Lyapunov-equation bound"
    )
    plot = result.plot(point=(cert.rate, cert.K_E))
    ax = plot.axes[0, 0]
    ax.plot(fine["rate"], fine["K"], "x--", label=f"best quadratic certificate, N = {2 * n}")
    ax.legend(fontsize=8)
    fig = plot.figure
    page.figure(fig, "front", "The (Λ, K) front against the paper's point and the spectral limit")
    page.table(
        pd.DataFrame(
            [
                {
                    "K": cert.K_E,
                    "paper's Λ (1/s)": cert.rate,
                    "best quadratic Λ (1/s)": result.rate,
                    "−2 s(A) (1/s)": result.spectral_energy_rate,
                    "numerical abscissa ω(A) (1/s)": result.numerical_abscissa,
                    "paper's certified speed (m/s)": paper.certified_speed,
                    "computed certified speed at K (m/s)": result.certified_speed,
                    "closed-loop flutter speed (m/s)": paper.flutter.speed,
                }
            ]
        ),
        "gap",
        "The gap at the paper's K_E: the paper's rate, the best quadratic rate and the spectrum; ω(A) > 0 "
        "means E itself can grow for a moment, so no positive rate exists at K = 1",
    )
