"""Eigenvalues against exact transcendental solutions (docs/checks.md)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import roots, structural

from aeroflex import Model, spectrum_of


def cantilever_tip_mass(p, count):
    """Bending frequencies (rad/s) of a uniform cantilever with a tip point mass, x_c = 0."""
    w, mu = p.wing, p.wing.m_s / (p.wing.rho * p.wing.l)

    def char(x):  # characteristic function divided by cosh(x), same roots
        return 1 / np.cosh(x) + np.cos(x) + mu * x * (np.cos(x) * np.tanh(x) - np.sin(x))

    beta = roots(char, 40.0, count) / w.l
    return beta**2 * np.sqrt(w.EI / w.rho)


def torsion_tip_inertia(p, count):
    """Twist frequencies (rad/s) of a uniform shaft with tip inertia: tan κl = I_w*/(J_s* κ)."""
    w = p.wing
    kappa = roots(lambda k: w.J_s_star * k * np.sin(k * w.l) - w.I_w_star * np.cos(k * w.l), 4.0, count)
    return kappa * np.sqrt(w.GJ / w.I_w_star)


@pytest.fixture(scope="module")
def decoupled(paper):
    return structural(paper, x_c=0.0, eta_w=0.0, eta_phi=0.0)


def test_undamped_frequencies_match_exact_solutions(decoupled):
    exact = np.sort(np.concatenate([cantilever_tip_mass(decoupled, 5), torsion_tip_inertia(decoupled, 5)]))
    spec = spectrum_of(Model.build(decoupled, 20))
    computed = spec.eigenvalues.imag[spec.eigenvalues.imag > 0][: exact.size]
    assert np.max(np.abs(spec.eigenvalues.real)) == 0.0
    # the lowest 8 of the 10 exact values are below the 6th bending and 6th torsion frequency
    np.testing.assert_allclose(computed[:8], exact[:8], rtol=1e-9)


def test_without_store_the_classic_cantilever_roots(paper):
    p = structural(paper, x_c=0.0, eta_w=0.0, eta_phi=0.0, m_s=0.0, J_s=0.0)
    # Textbook roots of 1 + cos x cosh x = 0 and kappa l = (2k - 1) pi / 2.
    beta_l = np.array([1.8751040687119611, 4.6940911329741745, 7.8547574382376126])
    bending = beta_l**2 / p.wing.l**2 * np.sqrt(p.wing.EI / p.wing.rho)
    torsion = (np.arange(1, 4) - 0.5) * np.pi / p.wing.l * np.sqrt(p.wing.GJ / p.wing.I_w_star)
    exact = np.sort(np.concatenate([bending, torsion]))
    ev = spectrum_of(Model.build(p, 20)).eigenvalues
    np.testing.assert_allclose(ev.imag[ev.imag > 0][:4], exact[:4], rtol=1e-9)


def test_kelvin_voigt_modes_solve_the_damped_characteristic_equation(decoupled):
    eta_w, eta_phi = 0.01, 0.02
    p = decoupled.replace(eta_w=eta_w, eta_phi=eta_phi)
    expected = []
    for omega, eta in [(cantilever_tip_mass(p, 3), eta_w), (torsion_tip_inertia(p, 3), eta_phi)]:
        # lambda^2 + eta omega^2 lambda + omega^2 = 0, complex roots while eta omega < 2
        omega = omega[eta * omega < 2]
        expected += list(-0.5 * eta * omega**2 + 1j * omega * np.sqrt(1 - (0.5 * eta * omega) ** 2))
    ev = spectrum_of(Model.build(p, 20)).eigenvalues
    for lam in expected:
        assert np.min(np.abs(ev - lam)) / abs(lam) < 1e-9


def test_high_modes_accumulate_at_minus_one_over_eta(decoupled):
    eta = 0.02
    p = decoupled.replace(eta_w=eta, eta_phi=eta)
    near = []
    for order in (8, 16, 32):
        ev = spectrum_of(Model.build(p, order)).eigenvalues
        distance = np.abs(ev + 1 / eta) * eta
        near.append(int(np.sum(distance < 0.05)))
        # the slow root of the highest discrete mode approaches -1/eta as the order grows
        closest = np.min(distance)
        assert closest < 1e-2
    assert near[0] < near[1] < near[2]
    # and never crosses it: every real eigenvalue of a proportional KV model is left of -1/eta or
    # is the fast root of a mode, both < -1/eta for eta omega > 2
    ev = spectrum_of(Model.build(p, 32)).eigenvalues
    real = ev[np.abs(ev.imag) == 0].real
    assert np.all(real <= -1 / eta * (1 - 1e-9))
