"""Controller synthesis against closed forms and principles: the single-mode Riccati solution, the
separation principle, spillover that a reduction hides, and python-control's own feedback."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from aeroflex import Model, preset
from aeroflex.cli import main
from aeroflex.core.errors import ParameterError
from aeroflex.design.checks import spillover
from aeroflex.design.synthesis import Weights, _regulator, _scales, _tip_problem, closed_loop_matrix, design
from aeroflex.model import INPUTS, OUTPUTS


def single_mode_riccati(a: np.ndarray, b: np.ndarray, q: float, r: np.ndarray) -> np.ndarray:
    """LQR gain of ``ẇ = Ω v, v̇ = a w + c v + b u`` with Q = q I, R = diag(r), in closed form: with
    β = Σ bᵢ²/rᵢ the Riccati equation gives p₂ = (a + √(a² + βq))/β, p₃ = (c + √(c² + β(2Ωp₂ + q)))/β."""
    omega, a21, c = a[0, 1], a[1, 0], a[1, 1]
    assert a[0, 0] == 0
    beta = np.sum(b[1] ** 2 / r)
    p2 = (a21 + np.sqrt(a21**2 + beta * q)) / beta
    p3 = (c + np.sqrt(c**2 + beta * (2 * omega * p2 + q))) / beta
    return (b[1] / r)[:, None] * np.array([[p2, p3]])


@pytest.mark.parametrize("airspeed", [0.0, 240.0])
def test_lqr_on_one_mode_is_the_closed_form_riccati_solution(airspeed):
    d = design(Model.build(preset("paper"), 8), "lqr", modes=1, airspeed=airspeed)
    model, weights = d.reduced, Weights()
    a = model.state_matrix(airspeed, closed_loop=False)
    energy, _ = _scales(model, weights)
    r = np.array([weights.force**-2, weights.moment**-2])
    expected = single_mode_riccati(a, model.state_input_matrix, 1 / (2 * energy), r)
    np.testing.assert_allclose(
        _regulator(_tip_problem(model, airspeed, weights, gust=False)), expected, rtol=1e-8
    )
    # on one mode the four measurements determine the state: the static law is the state feedback
    np.testing.assert_allclose(d.controller.D @ model.output_matrix, expected, rtol=1e-8)


def test_lqg_separation_principle():
    d = design(Model.build(preset("paper"), 8), "lqg", modes=3)
    model = d.reduced
    a = model.state_matrix(d.airspeed, closed_loop=False)
    b, c = model.state_input_matrix, model.output_matrix
    k = d.controller.C  # u = −K x̂
    ell = d.controller.B
    expected = np.concatenate([np.linalg.eigvals(a - b @ k), np.linalg.eigvals(a - ell @ c)])
    closed = np.linalg.eigvals(closed_loop_matrix(model, d.controller, d.airspeed))
    assert np.allclose(np.sort_complex(closed), np.sort_complex(expected), rtol=1e-7, atol=1e-8)


def test_spillover_a_design_stable_on_its_modes_destabilises_the_full_wing():
    """LQG on one mode of the paper's wing: stable on that mode, unstable on the full model (the
    observer spills over into torsion); the paper's collocated PD law is stable on both."""
    params = preset("paper")
    lqg = design(Model.build(params, 8), "lqg", modes=1)
    assert lqg.reduced_abscissa() < 0
    verdicts = spillover(lqg)
    assert all(s.abscissa > 0 and s.verdict == "unstable" for s in verdicts)
    assert any("torsion 1" in s.unstable_modes for s in verdicts)
    pd = design(Model.build(params, 8), "pd", modes=1)
    assert pd.reduced_abscissa() < 0
    assert all(s.abscissa < 0 and s.verdict == "stable" for s in spillover(pd))
    assert all(
        s.abscissa < 0 for s in spillover(design(Model.build(params, 8), "lqg", modes=2))
    )  # safe at r = 2


@pytest.mark.parametrize("method", ["pd", "lqr", "lqg", "hinf"])
def test_controllers_close_with_python_control_feedback(method):
    d = design(Model.build(preset("paper"), 6), method, modes=2)
    assert d.controller.input_labels == list(OUTPUTS) and d.controller.output_labels == list(INPUTS)
    plant = d.reduced.plant(d.airspeed)
    loop = control.feedback(plant, d.controller)
    ours = np.linalg.eigvals(closed_loop_matrix(d.reduced, d.controller, d.airspeed))
    assert np.allclose(np.sort_complex(loop.poles()), np.sort_complex(ours), rtol=1e-6, atol=1e-6)


def test_hinf_design_is_stable_where_it_was_designed():
    d = design(Model.build(preset("paper"), 8), "hinf", modes=4)
    assert d.reduced_abscissa() < 0 and d.order == 8


def test_design_errors():
    with pytest.raises(ParameterError, match="method"):
        design(Model.build(preset("paper")), "mpc")
    with pytest.raises(ParameterError, match="modes"):
        design(Model.build(preset("paper"), 8), "lqr", modes=17)
    with pytest.raises(ParameterError, match="force"):
        Weights(force=0.0)


def test_cli_design_json_and_files(capsys, tmp_path):
    out = tmp_path / "c.npz"
    assert main(["design", "--method", "lqg", "--modes", "1", "--json", "--out", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["order"] == 2 and len(data["spillover"]) == 2
    assert {s["verdict"] for s in data["spillover"]} == {"unstable"}
    assert np.load(out)["A"].shape == (2, 2)
    toml = tmp_path / "c.toml"
    assert main(["design", "--method", "pd", "--out", str(toml)]) == 0
    import tomllib

    assert tomllib.loads(toml.read_text())["controller"]["D"][0][2] == pytest.approx(5000.0)
    kept = tmp_path / "kept.toml"
    kept.write_text("keep")
    for argv, needle in [
        (["--method", "lqr", "--modes", "40"], "modes"),
        (["--method", "lqr", "--out", str(tmp_path / "c.txt")], ".toml or .npz"),
        (["--method", "lqr", "--effort-force", "0"], "--effort-force"),
    ]:
        assert main(["design", *argv]) == 2
        err = capsys.readouterr().err
        assert needle in err and len(err.strip().splitlines()) == 1
    assert kept.read_text() == "keep"


def _hinf_loop_by_interconnection(d, weights: Weights) -> control.StateSpace:
    """The H∞ problem's closed loop built from the gust plant and the physical controller with
    python-control's interconnect: exogenous ``[w_gust, noise]``, performance ``[root bending moment /
    (L₀ l), 0.3 x / √(2E₀), L_tip / L₀, M_tip / M₀]``, sensors ``y + noise · y₀ · sensor_noise``."""
    from aeroflex.design.synthesis import HINF_ENERGY_WEIGHT
    from aeroflex.loads.plant import gust_plant

    model = d.reduced
    plant = gust_plant(model, d.airspeed)
    energy, y0 = _scales(model, weights)
    n, structural = plant.nstates, 2 * model.size
    noise = weights.sensor_noise * y0
    c = np.vstack([plant.C[:4], plant.C[4:5] / (weights.force * model.parameters.wing.l)])
    c = np.vstack([c, HINF_ENERGY_WEIGHT * np.eye(structural, n) / np.sqrt(2 * energy), np.zeros((2, n))])
    dd = np.zeros((c.shape[0], 7))
    dd[:5, :3] = np.vstack([plant.D[:4], plant.D[4:5] / (weights.force * model.parameters.wing.l)])
    dd[:4, 3:] = np.diag(noise)
    dd[-2:, :2] = np.diag([1 / weights.force, 1 / weights.moment])
    z = [f"z{i}" for i in range(c.shape[0] - 4)]
    g = control.ss(
        plant.A,
        np.hstack([plant.B, np.zeros((n, 4))]),
        c,
        dd,
        inputs=["L", "M", "w", "n0", "n1", "n2", "n3"],
        outputs=["y0", "y1", "y2", "y3", *z],
    )
    k = d.controller
    k = control.ss(k.A, k.B, -k.C, -k.D, inputs=["y0", "y1", "y2", "y3"], outputs=["L", "M"])
    return control.interconnect([g, k], inplist=["w", "n0", "n1", "n2", "n3"], outlist=z)


@pytest.mark.parametrize("modes", [2, 3])
def test_hinf_gamma_is_the_verified_closed_loop_norm(modes):
    d = design(Model.build(preset("paper")), "hinf", modes=modes)
    loop = _hinf_loop_by_interconnection(d, Weights())
    assert np.linalg.eigvals(loop.A).real.max() < 0
    norm = control.norm(loop, p="inf")
    assert norm == pytest.approx(d.gamma, rel=1e-6)
    assert d.gamma_optimal < d.gamma <= 1.1 * d.gamma_optimal * (1 + 1e-9)


@pytest.mark.parametrize(
    ("method", "modes"), [pytest.param("hinf", 3, marks=pytest.mark.slow), ("lqg", 2), ("lqr", 2)]
)  # H-infinity: also the design checks of its well-posedness in every hinf design
def test_a_design_does_not_change_with_the_ninth_digit_of_the_plant(method, modes):
    from aeroflex.analysis.flutter import family_boundary
    from aeroflex.design.checks import disk_margin
    from aeroflex.design.synthesis import closed_loop_family
    from aeroflex.model import Model

    figures = []
    for ei in (2.0e8, 2.0e8 * (1 + 1e-9), 2.0e8 * (1 - 1e-9)):
        params = preset("paper").replace(EI=ei)
        d = design(Model.build(params), method, modes=modes)
        full = Model.build(params, 8)
        abscissa = np.linalg.eigvals(closed_loop_matrix(full, d.controller, 240.0)).real.max()
        bnd = family_boundary(closed_loop_family(full, d.controller), (0.0, 3000.0), modes=8)
        speed = np.inf if bnd.speed is None else bnd.speed
        figures.append([abscissa, disk_margin(full, d.controller, 240.0), speed])
    figures = np.array(figures)
    assert np.isfinite(figures[:, :2]).all() and figures[0, 0] < 0
    np.testing.assert_allclose(figures[1:], figures[[0, 0]], rtol=1e-4)


def test_a_riccati_solution_is_checked_by_its_residual(monkeypatch):
    import aeroflex.design.synthesis as synthesis

    real = control.lqr

    def off(*args):
        gain, x, poles = real(*args)
        return gain, x * (1 + 1e-6), poles

    monkeypatch.setattr(synthesis.control, "lqr", off)
    with pytest.raises(ParameterError, match="residual"):
        design(Model.build(preset("paper")), "lqg", modes=2)


def test_an_ill_posed_design_is_refused(monkeypatch):
    import aeroflex.design.synthesis as synthesis

    monkeypatch.setattr(synthesis, "WELL_POSED", -1.0)
    with pytest.raises(ParameterError, match="ill-posed"):
        design(Model.build(preset("paper")), "hinf", modes=2)


def test_hinf_json_reports_gamma(capsys):
    assert main(["design", "--method", "hinf", "--modes", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["gamma_optimal"] < data["gamma"] and {s["verdict"] for s in data["spillover"]} == {"stable"}
    assert main(["design", "--method", "lqr", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["gamma"] is None
