"""Energy of the paper along trajectories: conservation and the dissipation identity."""

from __future__ import annotations

import numpy as np
from helpers import structural
from scipy.linalg import expm, solve_continuous_lyapunov

from aeroflex import Model
from aeroflex.structure.basis import gauss_points


def field_energy(model, state):
    """E of the paper evaluated from the fields by quadrature, independent of the state norm."""
    w = model.parameters.wing
    y, wq = gauss_points(3 * model.order, w.l)
    wyy, _ = model.fields(state, y, 2)
    _, phy = model.fields(state, y, 1)
    wt, pt = model.fields(state, y, rate=True)
    wt_l, pt_l = (f[..., 0] for f in model.fields(state, [w.l], rate=True))
    kinetic = w.rho * wt**2 + 2 * w.rho * w.x_c * wt * pt + w.I_w_star * pt**2
    store = w.m_s * wt_l**2 + 2 * w.m_s * w.x_c * wt_l * pt_l + w.J_s_star * pt_l**2
    return 0.5 * ((w.EI * wyy**2 + w.GJ * phy**2 + kinetic) @ wq) + 0.5 * store


def initial_state(model, seed=0):
    return np.random.default_rng(seed).standard_normal(2 * model.size) * np.exp(
        -np.arange(2 * model.size) % model.size / 4
    )


def test_state_norm_is_the_paper_energy(paper):
    model = Model.build(paper, 10)
    x = initial_state(model)
    np.testing.assert_allclose(model.energy(x), field_energy(model, x), rtol=1e-10)


def test_energy_is_constant_without_damping_forcing_or_control(paper):
    model = Model.build(structural(paper, eta_w=0.0, eta_phi=0.0), 10)
    a = model.state_matrix()
    x0 = initial_state(model)
    energies = [field_energy(model, expm(a * t) @ x0) for t in np.linspace(0, 2.0, 9)]
    np.testing.assert_allclose(energies, energies[0], rtol=1e-10)


def test_dissipation_identity_under_control_with_zero_eps(paper):
    """E(T) − E(0) = −∫₀ᵀ k1 ω_t(l)² + k2 φ_t(l)² + ∫(η_ω EI ω_tyy² + η_φ GJ φ_ty²) dy dt.

    The dissipation rate is a quadratic form xᵀQx built from the fields by quadrature; its time
    integral G = ∫ e^{Aᵀt} Q e^{At} dt solves AᵀG + GA = e^{AᵀT} Q e^{AT} − Q exactly, so the stiff
    Kelvin–Voigt transients need no time grid.
    """
    p = structural(paper, k1=5000.0, k2=2500.0)
    model = Model.build(p, 10)
    w, n2 = p.wing, 2 * model.size
    a = model.state_matrix()
    basis_states = np.eye(n2)
    y, wy = gauss_points(3 * model.order, w.l)
    wtyy, _ = model.fields(basis_states, y, 2, rate=True)
    _, pty = model.fields(basis_states, y, 1, rate=True)
    tip_w, tip_p = (f[:, 0] for f in model.fields(basis_states, [w.l], rate=True))
    q = (
        p.controller.k1 * np.outer(tip_w, tip_w)
        + p.controller.k2 * np.outer(tip_p, tip_p)
        + w.eta_w * w.EI * (wtyy * wy) @ wtyy.T
        + w.eta_phi * w.GJ * (pty * wy) @ pty.T
    )
    horizon = 0.3
    flow = expm(a * horizon)
    gramian = solve_continuous_lyapunov(a.T, flow.T @ q @ flow - q)
    x0 = initial_state(model, seed=1)
    lost = x0 @ gramian @ x0
    drop = field_energy(model, x0) - field_energy(model, flow @ x0)
    assert lost > 0.1 * field_energy(model, x0)
    np.testing.assert_allclose(drop, lost, rtol=1e-8)
