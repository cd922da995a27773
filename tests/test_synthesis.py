"""Controller synthesis against closed forms and principles: the single-mode Riccati solution, the
separation principle, spillover that a reduction hides, and python-control's own feedback."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from aeroflex import preset
from aeroflex.cli import main
from aeroflex.errors import ParameterError
from aeroflex.model import INPUTS, OUTPUTS
from aeroflex.synthesis import (
    Weights,
    _regulator,
    _scales,
    closed_loop_matrix,
    design,
    spillover,
)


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
    d = design(preset("paper"), "lqr", modes=1, order=8, airspeed=airspeed)
    model, weights = d.reduced, Weights()
    a = model.state_matrix(airspeed, closed_loop=False)
    energy, _ = _scales(model, weights)
    r = np.array([weights.force**-2, weights.moment**-2])
    expected = single_mode_riccati(a, model.state_input_matrix, 1 / (2 * energy), r)
    np.testing.assert_allclose(_regulator(model, airspeed, weights), expected, rtol=1e-8)
    # on one mode the four measurements determine the state: the static law is the state feedback
    np.testing.assert_allclose(d.controller.D @ model.output_matrix, expected, rtol=1e-8)


def test_lqg_separation_principle():
    d = design(preset("paper"), "lqg", modes=3, order=8)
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
    lqg = design(params, "lqg", modes=1, order=8)
    assert lqg.reduced_abscissa() < 0
    verdicts = spillover(lqg)
    assert all(s.abscissa > 0 and s.verdict == "unstable" for s in verdicts)
    assert any("torsion 1" in s.unstable_modes for s in verdicts)
    pd = design(params, "pd", modes=1, order=8)
    assert pd.reduced_abscissa() < 0
    assert all(s.abscissa < 0 and s.verdict == "stable" for s in spillover(pd))
    assert all(s.abscissa < 0 for s in spillover(design(params, "lqg", modes=2, order=8)))  # safe at r = 2


@pytest.mark.parametrize("method", ["pd", "lqr", "lqg", "hinf"])
def test_controllers_close_with_python_control_feedback(method):
    d = design(preset("paper"), method, modes=2, order=6)
    assert d.controller.input_labels == list(OUTPUTS) and d.controller.output_labels == list(INPUTS)
    plant = d.reduced.plant(d.airspeed)
    loop = control.feedback(plant, d.controller)
    ours = np.linalg.eigvals(closed_loop_matrix(d.reduced, d.controller, d.airspeed))
    assert np.allclose(np.sort_complex(loop.poles()), np.sort_complex(ours), rtol=1e-6, atol=1e-6)


def test_hinf_design_is_stable_where_it_was_designed():
    d = design(preset("paper"), "hinf", modes=4, order=8)
    assert d.reduced_abscissa() < 0 and d.order == 8


def test_design_errors():
    with pytest.raises(ParameterError, match="method"):
        design(preset("paper"), "mpc")
    with pytest.raises(ParameterError, match="modes"):
        design(preset("paper"), "lqr", modes=17, order=8)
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
