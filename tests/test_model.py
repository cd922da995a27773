"""The reduced model: state space routes, convergence in the order, conditioning, modal reduction."""

from __future__ import annotations

import control
import numpy as np
import pytest

from aeroflex import DEFAULT_ORDER, Model, converged_order, convergence_table, sort_eigenvalues, spectrum_of
from aeroflex.analysis.spectrum import kelvin_voigt_cutoff, relative_mismatch
from aeroflex.structure.assembly import assemble


def converged(params, order, **kw):
    ev = spectrum_of(Model.build(params, order), **kw).eigenvalues
    return ev[ev.real > kelvin_voigt_cutoff(params)]


def test_stiffness_of_the_basis_is_diagonal():
    a = assemble(10, 3.0)
    expected = np.diag(3.0 / (2 * np.arange(10) + 1))  # ∫ P_j P_k dy = l / (2k + 1) δ_jk
    bending, twist = a.stiffness()
    np.testing.assert_allclose(bending, expected, atol=1e-14)
    np.testing.assert_allclose(twist, expected, atol=1e-14)


def test_modes_are_mass_orthonormal_and_stiffness_diagonal(paper):
    m = Model.build(paper, 12)
    raw = m._raw
    np.testing.assert_allclose(m.modes.T @ raw["mass"] @ m.modes, np.eye(m.size), atol=1e-9)
    np.testing.assert_allclose(
        m.modes.T @ raw["stiffness"] @ m.modes / np.outer(m.frequencies, m.frequencies),
        np.eye(m.size),
        atol=1e-9,
    )


@pytest.mark.parametrize("order", [DEFAULT_ORDER, 2 * DEFAULT_ORDER])
@pytest.mark.parametrize("speed_ratio", [0.0, 1.0, 2.5])
def test_feedback_route_gives_the_direct_spectrum(paper, order, speed_ratio):
    m = Model.build(paper, order)
    via_feedback = control.feedback(m.plant(speed_ratio * paper.aero.U_ref), m.feedback_gain()).poles()
    direct = m.closed_loop_system(speed_ratio * paper.aero.U_ref).poles()
    np.testing.assert_allclose(
        sort_eigenvalues(via_feedback),
        sort_eigenvalues(direct),
        rtol=1e-9,
        atol=1e-9 * np.max(np.abs(direct)),
    )


def test_state_space_names_and_tip_outputs(paper):
    m = Model.build(paper, 8)
    plant = m.plant()
    assert plant.input_labels == ["L_tip", "M_tip"]
    assert plant.output_labels == ["omega_tip", "phi_tip", "omega_t_tip", "phi_t_tip"]
    x = np.random.default_rng(3).standard_normal(2 * m.size)
    w, p = m.fields(x, [paper.wing.l])
    wt, pt = m.fields(x, [paper.wing.l], rate=True)
    np.testing.assert_allclose(plant.C @ x, [w[0], p[0], wt[0], pt[0]], rtol=1e-12)


def test_default_order_is_the_measured_one(paper):
    assert converged_order(paper, 1e-9) == DEFAULT_ORDER
    table = convergence_table(paper, DEFAULT_ORDER)
    assert table["relative_error"].max() <= 1e-9


def test_convergence_in_the_order_is_exponential(paper):
    reference = converged(paper, 24)
    errors = np.array([relative_mismatch(reference, converged(paper, n)) for n in range(3, 8)])
    # each extra basis function gains at least a factor 10 while above round-off
    assert np.all(errors[1:] < errors[:-1] / 10), errors
    slope = np.polyfit(np.arange(3, 8), np.log10(errors), 1)[0]
    assert slope < -1.2


def test_converged_eigenvalues_stay_put_as_the_order_grows(paper):
    """The conditioning trap: with M⁻¹ formed in the raw basis these drift by 6e-4 at N = 32."""
    values = {n: converged(paper, n) for n in (16, 32, 64)}
    assert len(values[16]) == len(values[32]) == len(values[64])
    assert relative_mismatch(values[16], values[32]) < 1e-7
    assert relative_mismatch(values[16], values[64]) < 1e-7


def test_modal_reduction_converges_to_the_full_model(paper):
    full = converged(paper, 12)
    errors = [
        relative_mismatch(full, spectrum_of(Model.build(paper, 12, modes=r)).eigenvalues)
        for r in (2, 4, 8, 16, 20)
    ]
    assert all(later < earlier for earlier, later in zip(errors, errors[1:])), errors
    assert errors[-1] < 1e-6
    assert relative_mismatch(full, spectrum_of(Model.build(paper, 12, modes=24)).eigenvalues) < 1e-12


def test_state_matrix_broadcasts_over_gains_and_speed(paper):
    m = Model.build(paper, 6)
    u = np.array([120.0, 240.0, 360.0])[:, None]
    k1 = np.array([0.0, 1000.0, 5000.0, 9000.0])[None, :]
    stack = m.state_matrix(u, k1=k1)
    assert stack.shape == (3, 4, 4 * 6, 4 * 6)
    np.testing.assert_array_equal(stack[2, 1], m.state_matrix(360.0, k1=1000.0))


def test_bad_order_and_modes_are_refused(paper):
    with pytest.raises(ValueError, match="order = 0"):
        Model.build(paper, 0)
    with pytest.raises(ValueError, match="modes = 17"):
        Model.build(paper, 8, modes=17)


def test_convergence_results_measure_what_they_say(paper):
    """In the order: the error falls as N grows; in the modes: keeping all 2N modes is the full model."""
    from aeroflex.analysis.spectrum import modal_convergence, order_convergence

    in_order = order_convergence(paper, [3, 6], reference=12)
    assert in_order.errors[1] < 0.1 * in_order.errors[0]
    full = Model.build(paper, 4)
    reduced = modal_convergence(full, [2, 8])
    assert reduced.errors[1] < 1e-9 < reduced.errors[0]
    assert list(reduced.to_pandas().columns) == ["size", "max_relative_error"]


def test_static_state_defaults_to_the_reference_airspeed(paper):
    """Like every airspeed, the static state's defaults to U_ref; in still air it is the in-vacuo
    deflection, and a model with lag states has only that one."""
    from aeroflex import ParameterError, preset
    from aeroflex.analysis.simulate import static_state

    model = Model.build(paper, 4)
    at_ref = static_state(model, 1e4, 5e3)
    np.testing.assert_array_equal(at_ref, static_state(model, 1e4, 5e3, airspeed=paper.aero.U_ref))
    assert not np.allclose(
        at_ref, static_state(model, 1e4, 5e3, airspeed=0.0)
    )  # the aerodynamic stiffness acts
    goland = Model.build(preset("goland"), 4)
    with pytest.raises(ParameterError, match="only in still air; give airspeed=0.0"):
        static_state(goland, 1e3, 5e2)
    assert np.isfinite(static_state(goland, 1e3, 5e2, airspeed=0.0)).all()
