"""The paper's certificate: hand computations, feasibility, properties against the model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from aeroflex import Model, spectrum_of
from aeroflex.analysis.simulate import response
from aeroflex.certify.comparison import against_spectrum, trajectory_check
from aeroflex.certify.paper import CertificateError, certified_speed, constants, evaluate, optimise
from aeroflex.parameters import Parameters

PI = math.pi


@pytest.fixture(scope="module")
def unit():
    """A simple set: l = ρ = I_w = EI = GJ = 1, x_c = 1, m_s = 1, J_s = 1, η = 1 (so c_ω = c_φ = 1,
    I_w* = J_s* = 2, M = M_s = [[1, 1], [1, 2]])."""
    values = dict(
        l=1.0,
        rho=1.0,
        I_w=1.0,
        EI=1.0,
        GJ=1.0,
        x_c=1.0,
        eta_w=1.0,
        eta_phi=1.0,
        m_s=1.0,
        J_s=1.0,
        alpha_w=0.1,
        beta_w=0.2,
        gamma_w=0.3,
        alpha_phi=0.4,
        beta_phi=0.5,
        gamma_phi=0.6,
        U_ref=1.0,
        k1=1.0,
        k2=1.0,
        eps1=0.05,
        eps2=0.04,
    )
    return Parameters.from_values(values)


LAM_MIN, LAM_MAX = (3 - math.sqrt(5)) / 2, (3 + math.sqrt(5)) / 2  # eigenvalues of [[1, 1], [1, 2]]


def test_lemma_constants_by_hand(unit):
    c = constants(unit)
    assert c.lambda_min_M == pytest.approx(LAM_MIN) and c.lambda_max_Ms == pytest.approx(LAM_MAX)
    # K_m1 = min(π⁴/(4·1·2·(4 + π²)), λm/2, λm/2, λm/2, λm/2) and π⁴/(8(4 + π²)) = 0.878 > λm/2 = 0.191
    assert c.K_m1 == pytest.approx(min(PI**4 / (8 * (4 + PI**2)), LAM_MIN / 2), rel=1e-14)
    assert c.K_m1 == pytest.approx(LAM_MIN / 2, rel=1e-14)
    # K_m2 = min(π²/(4·1·(2 + 1) + π²(2 + 1)), λm/2, λm/4, λm/2, λm/4) = λm/4
    assert c.K_m2 == pytest.approx(min(PI**2 / (12 + 3 * PI**2), LAM_MIN / 4), rel=1e-14)
    # ε1* = min(π²/(4 + π²), 2π⁴/(32·3 + 8π²·3 + π⁴))
    assert c.eps1_star == pytest.approx(
        min(PI**2 / (4 + PI**2), 2 * PI**4 / (96 + 24 * PI**2 + PI**4)), rel=1e-14
    )
    # ε2* = min(π⁴/(4(4 + π²)), 2π²/(8·5 + 2π²·5 + π²))
    assert c.eps2_star == pytest.approx(
        min(PI**4 / (4 * (4 + PI**2)), 2 * PI**2 / (40 + 11 * PI**2)), rel=1e-14
    )


def test_assumption_one_and_theorem_three_by_hand(unit):
    cert = evaluate(unit, multipliers=np.ones(8))
    e1, e2 = 0.05, 0.04
    lam1 = e1 * (1 - 1 / 2 - 8 / PI**4 * (0.1 + 0.2 + 0.3))
    lam2 = 0.3 + (0.1 + e2 * 0.6) / 2 + e1 * 0.3 / 2 + (0.2 + 0.6) / 2
    lam3 = 1 - e2 * 2 / PI**2 * (4 / PI**2 + 1) - e1 * (8 * 3 / PI**4 + 1 / 2 + 2 * 3 / PI**2)
    lam4 = e2 * (1 - 1 / 2) - 4 / PI**2 * (
        (0.1 + e2 * 0.6) / 2 + (0.4 + e2 * 0.5) / 2 + e1 * 0.1 / 2 + e2 * 0.4
    )
    lam5 = 0.5 + (0.2 + 0.6) / 2 + (0.4 + e2 * 0.5) / 2 + e1 * 0.2 / 2
    lam6 = 1 - e1 * (2 / PI**2 + 1 / 2) - e2 * (2 * 5 / PI**2 + 1 / 2 + 5 / 2)
    expected = [lam1, lam2, lam3, lam4, lam5, lam6]
    got = [cert.lambdas[f"lambda{i}"] for i in range(1, 7)]
    np.testing.assert_allclose(got, expected, rtol=1e-13)
    mu3, mu6 = PI**4 * lam3 / 16 - lam2, PI**2 * lam6 / 4 - lam5
    assert cert.mu3 == pytest.approx(mu3, rel=1e-12) and cert.mu6 == pytest.approx(mu6, rel=1e-12)
    # here the twist aerodynamics beat ε2 (λ4 < 0) while the rest holds
    assert lam4 < 0 < min(lam1, lam3, lam6, mu3, mu6)
    assert cert.failed == ("lambda4 > 0",) and math.isnan(cert.rate)


def test_rate_by_hand_on_a_feasible_set(unit):
    p = unit.replace(
        alpha_w=0.001, beta_w=0.001, gamma_w=0.001, alpha_phi=0.001, beta_phi=0.001, gamma_phi=0.001
    )
    r = np.array([2.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    cert = evaluate(p, multipliers=r, split=(0.5, 0.5))
    assert cert.holds
    lam = cert.lambdas
    # μ_m = 2 min(λ1, λ4, μ3*/λ_M(M), μ6*/λ_M(M), π²Δλ3/(4 l³ λ_M(M_s)), Δλ6/(l λ_M(M_s)))
    mu3s, mu6s = PI**4 * 0.5 / 16 - lam["lambda2"], PI**2 * 0.5 / 4 - lam["lambda5"]
    mu_m = 2 * min(
        lam["lambda1"],
        lam["lambda4"],
        mu3s / LAM_MAX,
        mu6s / LAM_MAX,
        PI**2 * (lam["lambda3"] - 0.5) / (4 * LAM_MAX),
        (lam["lambda6"] - 0.5) / LAM_MAX,
    )
    alpha = max(0.05 / (LAM_MIN / 2), 0.04 / (LAM_MIN / 4))
    assert cert.alpha == pytest.approx(alpha, rel=1e-13)
    assert cert.rate == pytest.approx(mu_m / (1 + alpha), rel=1e-12)
    K_E = (1 + alpha) / (1 - alpha)
    assert pytest.approx(K_E, rel=1e-13) == cert.K_E
    assert cert.K_phi == pytest.approx(2 * math.sqrt(2 * K_E / PI), rel=1e-13)  # (2/c_φ) √(2l K_E/(π I_w))
    assert cert.K_omega_y == pytest.approx(math.sqrt(8 * K_E / PI), rel=1e-13)
    assert cert.K_omega == pytest.approx(math.sqrt(32 * K_E / PI**3), rel=1e-13)
    # the optimal split can only do better
    assert evaluate(p, multipliers=r).rate >= cert.rate


def test_negative_coefficients_use_absolute_values(unit):
    flipped = unit.replace(beta_phi=-0.5, gamma_w=-0.3)
    a, b = evaluate(unit), evaluate(flipped)
    assert a.lambdas == b.lambdas and b.absolute_values_used and not a.absolute_values_used


def test_speed_scaling_of_the_aerodynamic_terms(unit):
    """λ2 = γ_ω + ... is linear in the betas and gammas and in the alphas: at s = 2 the alphas count
    four times and the betas and gammas twice."""
    at_two = evaluate(unit, airspeed=2.0 * unit.aero.U_ref).lambdas["lambda2"]
    scaled = evaluate(
        unit.replace(alpha_w=0.4, alpha_phi=1.6, beta_w=0.4, gamma_w=0.6, beta_phi=1.0, gamma_phi=1.2)
    )
    assert at_two == pytest.approx(scaled.lambdas["lambda2"], rel=1e-14)


@pytest.mark.parametrize("name", ["m_s", "J_s", "eta_w", "eta_phi"])
def test_refusal_outside_the_hypotheses(paper, name):
    with pytest.raises(
        CertificateError, match=rf"parameter {name} = 0.0: the paper's certificate needs {name} > 0"
    ):
        evaluate(paper.replace(**{name: 0.0}))


def test_which_inequality_fails(paper):
    assert "eps1 bound" in evaluate(paper, eps1=1.0).failed
    assert "eps2 bound" in evaluate(paper, eps2=0.0).failed
    assert "lambda1 > 0" in evaluate(paper, airspeed=1e3 * paper.aero.U_ref).failed


def test_paper_case_is_feasible_at_the_papers_eps(paper):
    cert = optimise(paper)
    assert cert.holds and cert.eps1 == paper.controller.eps1 and cert.eps2 == paper.controller.eps2
    # re-check from the reported multipliers
    again = evaluate(paper, multipliers=[cert.multipliers[f"r{i}"] for i in range(1, 9)])
    assert again.holds and again.rate == pytest.approx(cert.rate, rel=1e-12)
    decay = -2 * spectrum_of(Model.build(paper)).spectral_abscissa
    assert 0 < cert.rate < decay


def _rate_at(parameters, cert, log_r, eps=None, airspeed=None):
    """The paper's rate (`evaluate`, plain arithmetic) at multipliers 10**log_r; 0 where it fails."""
    e1, e2 = (cert.eps1, cert.eps2) if eps is None else eps
    found = evaluate(parameters, eps1=e1, eps2=e2, multipliers=10.0**log_r, airspeed=airspeed)
    return found.rate if found.holds else 0.0


@pytest.mark.parametrize("ratio", [0.5, 1.0, 1.6])
def test_the_geometric_programs_rate_is_not_beaten_near_it_or_anywhere_sampled(paper, ratio):
    """The optimum is checked with the paper's arithmetic, not the solver's: no step of 0.1 % or 10 % in
    any multiplier certifies a rate higher by 1e-8 (the solver's tolerance), and none of 2000 multipliers
    drawn log-uniformly over six decades around it a higher one at all."""
    airspeed = ratio * paper.aero.U_ref
    cert = optimise(paper, airspeed=airspeed)
    assert cert.holds
    best = np.log10([cert.multipliers[f"r{i}"] for i in range(1, 9)])
    for step in (4.3e-4, 0.041):  # 0.1 % and 10 %
        for i in range(8):
            for sign in (-1.0, 1.0):
                moved = best.copy()
                moved[i] += sign * step
                assert _rate_at(paper, cert, moved, airspeed=airspeed) <= cert.rate * (1 + 1e-8)
    draws = best + np.random.default_rng(1).uniform(-3.0, 3.0, (2000, 8))
    assert max(_rate_at(paper, cert, z, airspeed=airspeed) for z in draws) <= cert.rate


def test_the_rate_is_concave_in_the_logarithms_of_the_multipliers(paper):
    """What makes the search a convex program (docs/certificate.md): along segments in log r between
    certifying multipliers, μ_m at the midpoint is at least the mean of its ends."""
    cert = optimise(paper)
    best = np.log10([cert.multipliers[f"r{i}"] for i in range(1, 9)])
    rng = np.random.default_rng(2)
    checked = 0
    for _ in range(3000):
        a, b = best + rng.uniform(-0.01, 0.01, (2, 8))
        ends = [evaluate(paper, multipliers=10.0**z) for z in (a, b)]
        if not all(e.holds for e in ends):
            continue
        middle = evaluate(paper, multipliers=10.0 ** ((a + b) / 2))
        assert middle.holds and middle.mu_m >= (ends[0].mu_m + ends[1].mu_m) / 2 * (1 - 1e-12)
        checked += 1
    assert checked > 150


def test_free_eps_is_not_beaten_by_a_step_in_eps_or_the_multipliers(paper):
    """With ε free the program's ε and multipliers are a local, hence (convex) global, optimum: a step of
    1 % in either ε (within its bound) or in any multiplier certifies no rate higher by 1e-8."""
    free = optimise(paper, free_eps=True)
    const = constants(paper)
    best = np.log10([free.multipliers[f"r{i}"] for i in range(1, 9)])
    for i in range(8):
        for sign in (-1.0, 1.0):
            moved = best.copy()
            moved[i] += sign * 4.3e-3
            assert _rate_at(paper, free, moved) <= free.rate * (1 + 1e-8)
    for factor in (0.99, 1.01):
        for eps in ((free.eps1 * factor, free.eps2), (free.eps1, free.eps2 * factor)):
            if eps[0] < const.eps1_max and eps[1] < const.eps2_max:
                assert _rate_at(paper, free, best, eps=eps) <= free.rate * (1 + 1e-8)


def test_free_eps_certifies_at_least_the_papers_rate(paper):
    cert = optimise(paper)
    free = optimise(paper, free_eps=True)
    assert free.holds and free.rate >= cert.rate


def test_rate_does_not_depend_on_the_gains(paper):
    table = against_spectrum(Model.build(paper, 6), [1000.0, 5000.0], [500.0, 2500.0], [240.0])
    assert table["rate"].nunique() == 1 and table["spectral_abscissa"].nunique() == 4
    assert (table["rate"] < table["spectral_energy_rate"]).all()


def random_parameters(draw):
    scale = draw(st.floats(0.5, 4.0))
    return draw(
        st.builds(
            lambda ei, gj, xc, ms, js, eta, aero: Parameters.from_values(
                dict(
                    l=16.2,
                    rho=200.0,
                    I_w=400.0,
                    EI=2e8 * ei * scale,
                    GJ=5e7 * gj * scale,
                    x_c=xc,
                    eta_w=eta,
                    eta_phi=eta,
                    m_s=ms,
                    J_s=js,
                    alpha_w=250.0 * aero,
                    beta_w=83.0 * aero,
                    gamma_w=83.0 * aero,
                    alpha_phi=125.0 * aero,
                    beta_phi=-62.5 * aero,
                    gamma_phi=-62.5 * aero,
                    U_ref=240.0,
                    k1=5000.0,
                    k2=2500.0,
                    eps1=1e-4,
                    eps2=4e-4,
                )
            ),
            st.floats(0.5, 2.0),
            st.floats(0.5, 2.0),
            st.floats(-2.0, 2.0),
            st.floats(100.0, 2000.0),
            st.floats(50.0, 1000.0),
            st.floats(0.005, 0.05),
            st.floats(0.0, 4.0),
        )
    )


def never_beats_the_model(data):
    """Theorem 3 and Corollary 3 on a random wing: the certified rate never beats the model, and its
    trajectories obey the bounds."""
    p = random_parameters(data.draw)
    cert = optimise(p)
    assume(cert.holds)
    model = Model.build(p, 8)
    abscissa = float(np.linalg.eigvals(model.state_matrix(eps1=cert.eps1, eps2=cert.eps2)).real.max())
    assert cert.rate <= -2 * abscissa
    # trajectories of the Galerkin model (exact exponential) obey Theorem 3 and Corollary 3
    x0 = np.random.default_rng(0).standard_normal(2 * model.size) / (
        1 + np.arange(2 * model.size) % model.size
    )
    check = trajectory_check(model, cert, x0, np.linspace(0.0, 5.0, 51))
    ratios = check[["energy_ratio", "omega_ratio", "omega_y_ratio", "phi_ratio"]].to_numpy()
    assert np.all(ratios <= 1 + 1e-9)
    # and the energy really decays: the bound is not met trivially by a growing denominator
    assert check["energy"].iloc[-1] < check["energy"].iloc[0]


def _examples(count: int):
    return settings(
        max_examples=count, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
    )


test_certificate_never_beats_the_model = _examples(4)(given(data=st.data())(never_beats_the_model))
test_certificate_never_beats_the_model_on_more_wings = pytest.mark.slow(
    _examples(12)(given(data=st.data())(never_beats_the_model))
)


def test_trajectory_check_by_hand(paper):
    """The ratio columns against a direct computation at one time."""
    cert = optimise(paper)
    model = Model.build(paper, 6)
    x0 = np.zeros(2 * model.size)
    x0[0] = 1.0
    check = trajectory_check(model, cert, x0, np.array([0.0, 0.5]))
    states = response(model, x0, np.array([0.0, 0.5])).states.T
    energy = 0.5 * np.sum(states**2, axis=1)
    assert check["energy_ratio"].iloc[1] == pytest.approx(
        energy[1] / (cert.K_E * energy[0] * np.exp(-cert.rate * 0.5))
    )
    phi = np.abs(model.fields(states[1], np.linspace(0, paper.wing.l, 201))[1]).max()
    assert check["phi_ratio"].iloc[1] == pytest.approx(
        phi / (cert.K_phi * np.sqrt(energy[0]) * np.exp(-cert.rate * 0.25))
    )


@pytest.mark.slow
def test_certified_speed_limits(paper):
    """Without aerodynamics Assumption 1 reduces to the conditions of Lemma 3, feasible at any speed
    (the paper's remark after Assumption 1): the certified speed is unbounded. With them, the
    speed found is feasible and a slightly higher one is not found feasible."""
    quiet = paper.replace(alpha_w=0.0, beta_w=0.0, gamma_w=0.0, alpha_phi=0.0, beta_phi=0.0, gamma_phi=0.0)
    assert certified_speed(quiet, max_ratio=64) == math.inf
    speed = certified_speed(paper, rtol=1e-3)
    s = speed / paper.aero.U_ref
    assert optimise(paper, airspeed=s * paper.aero.U_ref).holds
    assert not optimise(paper, airspeed=s * 1.01 * paper.aero.U_ref).holds


def test_certified_rates_are_the_optimised_rate_beside_the_spectrum(paper):
    from aeroflex.certify.comparison import certified_rates

    model = Model.build(paper, 4)
    u = [0.0, 240.0]
    rates = certified_rates(model, u)
    assert rates.certified_rate[1] == optimise(paper, airspeed=240.0).rate
    np.testing.assert_allclose(
        rates.decay_rate, -2 * np.linalg.eigvals(model.state_matrix(u)).real.max(axis=-1)
    )
    assert list(rates.to_pandas().columns) == ["airspeed", "certified_rate", "decay_rate", "conservatism"]
