"""The computed quadratic certificate: closed forms, independent checks on P, bounds, convergence in N."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aeroflex import Model
from aeroflex.analysis.simulate import response, static_state
from aeroflex.analysis.spectrum import spectral_abscissa
from aeroflex.certify.lyapunov import (
    best_rate,
    computed_certificate,
    converged_front_order,
    front,
    least_K,
    lyapunov_certificate,
    numerical_abscissa,
)
from aeroflex.certify.paper import optimise
from aeroflex.cli import main


def normal_matrix() -> np.ndarray:
    """Block diagonal of damped rotations: normal, with s(A) = -0.5."""
    blocks = [np.array([[-a, w], [-w, -a]]) for a, w in ((0.5, 3.0), (2.0, 10.0), (7.0, 1.0))]
    out = np.zeros((6, 6))
    for i, block in enumerate(blocks):
        out[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = block
    return out


def check_by_hand(a, cert):
    """The three inequalities on the returned P, with numpy alone."""
    p = cert.P
    eig = np.linalg.eigvalsh(p)
    lie = a.T @ p + p @ a + cert.rate * p
    assert eig[0] >= 1 - 1e-12 and eig[-1] <= cert.K * (1 + 1e-12)
    assert np.linalg.eigvalsh(0.5 * (lie + lie.T))[-1] <= 1e-10 * eig[-1]


def test_normal_matrix_needs_no_constant():
    a = normal_matrix()
    assert -2 * spectral_abscissa(a) == pytest.approx(1.0)
    table = front(a)
    np.testing.assert_allclose(table["K"], 1.0, atol=1e-6)
    cert = best_rate(a, 1.0 + 1e-9)
    assert cert.rate == pytest.approx(1.0, rel=1e-3)
    check_by_hand(a, cert)


@pytest.mark.parametrize("rate", [0.5, 1.0, 1.5, 1.9])
def test_jordan_block_by_hand(rate):
    """A = [[-a, b], [0, -a]]. With c = 2a − Λ, AᵀP + PA + ΛP ≼ 0 reads cP ⪰ b(NᵀP + PN); its
    determinant gives c² p11 p22 ≥ c² p12² + b² p11² ≥ b² p11², so K ≥ p22 ≥ b²/c² (p11 ≥ 1); the
    diagonal P = diag(1, max(1, b²/c²)) attains it: K* = max(1, b²/c²)."""
    a, b = 1.0, 0.7
    matrix = np.array([[-a, b], [0.0, -a]])
    cert = least_K(matrix, rate)
    assert pytest.approx(max(1.0, b**2 / (2 * a - rate) ** 2), rel=1e-5) == cert.K
    check_by_hand(matrix, cert)


def test_rate_at_unit_constant_is_minus_twice_the_numerical_abscissa():
    matrix = np.array([[-2.0, 1.0], [0.0, -2.0]])
    assert numerical_abscissa(matrix) == pytest.approx(-1.5)
    assert best_rate(matrix, 1.0).rate == pytest.approx(3.0, rel=1e-3)
    assert best_rate(np.array([[-1.0, 3.0], [0.0, -1.0]]), 1.0) is None  # ω(A) = 0.5 > 0


@pytest.fixture(scope="module")
def paper_case(paper):
    model = Model.build(paper)
    return model, computed_certificate(model, optimise(paper).K_E, speed_range=(0.0, 1200.0))


def test_paper_certificate_is_valid_and_between_the_bounds(paper, paper_case):
    model, result = paper_case
    small = Model.build(paper, result.order)
    check_by_hand(small.state_matrix(), result.certificate)
    paper_rate = optimise(paper).rate
    assert paper_rate <= result.rate < result.spectral_energy_rate
    assert result.numerical_abscissa > 0  # energy can grow for a moment: no rate at K = 1
    assert result.front["lyapunov_K"].ge(result.front["K"] * (1 - 1e-9)).all()
    # along a trajectory of the model the certificate's bound holds
    times = np.linspace(0.0, 3.0, 301)
    states = response(small, static_state(small, 1e4, 5e3, airspeed=0.0), times).states.T
    energy = small.energy(states)
    assert np.all(energy <= result.K * energy[0] * np.exp(-result.rate * times) * (1 + 1e-9))


def test_front_converges_in_the_order(paper, paper_case):
    _, result = paper_case
    rate = 0.9 * result.spectral_energy_rate
    at_n, at_2n = (
        least_K(Model.build(paper, n).state_matrix(), rate).K for n in (result.order, 2 * result.order)
    )
    assert abs(at_n - at_2n) <= 1e-3 * at_2n
    order, rows = converged_front_order(paper)
    assert order == result.order and rows[order - 1]["relative_change"] <= 1e-4


def test_cheap_certificate_is_valid(paper):
    a = Model.build(paper, 4).state_matrix()
    cert = lyapunov_certificate(a, 1.0)
    assert cert.rate >= 1.0 * (1 - 1e-9)
    check_by_hand(a, cert)
    with pytest.raises(ValueError, match="rate = 5"):
        lyapunov_certificate(a, 5.0)


def test_constant_without_computed_is_refused(capsys):
    assert main(["certify", "--K", "2"]) == 2
    assert "--K = 2: applies to the computed certificate only" in capsys.readouterr().err


@pytest.mark.slow
def test_certify_computed_json(capsys):
    assert main(["certify", "--computed", "--order", "4", "--quiet", "--json", "--speed-range", "0:600"]) == 0
    data = json.loads(capsys.readouterr().out, parse_constant=lambda t: pytest.fail(t))
    keys = {"computed_rate", "computed_front", "numerical_abscissa", "computed_order", "computed_K"}
    assert keys <= set(data)
    assert data["rate"] <= data["computed_rate"] < data["spectral_energy_rate"]
    assert all({"rate", "K"} == set(point) for point in data["computed_front"])


def test_no_certificate_where_the_model_is_unstable(paper):
    model = Model.build(paper, 4)
    result = computed_certificate(model, 2.0, airspeed=1e5, speed_range=(0.0, 300.0))
    assert result.spectral_energy_rate < 0 and result.certificate is None and result.rate == 0.0
    assert result.to_dict()["computed_front"] == []
