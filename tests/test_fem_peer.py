"""A second discretization: the scikit-fem peer of the benchmarks converges to aeroflex's eigenvalues."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from aeroflex import Model
from aeroflex.analysis.spectrum import relative_mismatch
from benchmarks.fem_peer import closed_loop_matrix, refine


def slow(a, cutoff=-25.0):
    values = np.linalg.eigvals(a)
    return refine(a, values[values.real > cutoff])


def assert_h4_convergence(params, order: int, last: float) -> None:
    """The peer on 8, 16 and 32 elements against aeroflex at `order`, at 1.3 U_ref: cubic Hermite and
    quadratic Lagrange elements, so the eigenvalue errors fall like h⁴, to `last` on 32."""
    reference = slow(Model.build(params, order).state_matrix(1.3 * params.aero.U_ref))
    errors = []
    for elements in (8, 16, 32):
        fem = slow(closed_loop_matrix(params, elements, speed_ratio=1.3))
        assert fem.size == reference.size
        errors.append(relative_mismatch(reference, fem))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 3.5), (errors, rates)
    assert errors[-1] < last


def test_finite_elements_converge_to_the_spectral_eigenvalues(paper):
    assert_h4_convergence(paper, 16, 1e-7)


@pytest.mark.slow
def test_benchmarks_run_and_meet_their_targets():
    result = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--json"], capture_output=True, text=True, check=True
    )
    out = json.loads(result.stdout)
    from benchmarks.__main__ import DETAIL_KEYS, TARGETS

    assert set(TARGETS) | set(DETAIL_KEYS) | {"targets_met", "machine"} <= set(out)
    assert all(out["targets_met"].values()), out["targets_met"]


def test_benchmark_help_names_every_key(capsys, monkeypatch):
    from benchmarks.__main__ import DETAIL_KEYS, TARGETS, main

    monkeypatch.setattr(sys, "argv", ["benchmarks", "--help"])
    with pytest.raises(SystemExit):
        main()
    text = capsys.readouterr().out
    assert all(key in " ".join(text.split()) for key in (*TARGETS, *DETAIL_KEYS))


def test_the_bench_extra_installs_what_the_benchmarks_import():
    import ast
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    bench = tomllib.loads((root / "pyproject.toml").read_text())["project"]["optional-dependencies"]["bench"]
    extra = {req.split(">")[0].split("=")[0].replace("-", "_") for req in bench}
    imported = set()
    for path in (root / "benchmarks").glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                imported.add(node.module.split(".")[0])
    core = {"aeroflex", "benchmarks", "numpy", "scipy", "control", "pandas", "matplotlib", "tqdm", "slycot"}
    third_party = {m for m in imported - core if m not in sys.stdlib_module_names}
    assert third_party <= extra | {"skfem"} and ("scikit_fem" in extra) == ("skfem" in imported), third_party


def test_finite_elements_converge_to_the_eigenvalues_of_a_wing_that_varies_along_the_span(paper):
    """The paper's wing tapered (EI, GJ, ρ, I_w, x_c, η and the coefficient law along the span, some
    linear, some jumping at 40 % span) with an engine at 6 m: the scikit-fem peer, with nodes at the
    stations, converges to aeroflex's element basis at the h⁴ rate."""
    from aeroflex.spanwise import PointMass, Section

    l = paper.wing.l
    y = [0.0, 0.4 * l, l]

    def table(value, ratio, interpolation="linear"):
        return Section(y, [value, value * (1 + ratio) / 2, value * ratio], interpolation)

    w, a = paper.wing, paper.aero
    varying = paper.replace(
        EI=table(w.EI, 0.5),
        GJ=table(w.GJ, 0.6, "constant"),
        rho=table(w.rho, 0.5),
        I_w=table(w.I_w, 0.4, "constant"),
        x_c=table(w.x_c, 0.5),
        eta_w=table(w.eta_w, 2.0),
        alpha_w=table(a.alpha_w, 0.5),
        alpha_phi=table(a.alpha_phi, 0.3),
        beta_phi=table(a.beta_phi, 0.3),
        masses=[PointMass(6.0, 800.0, 300.0, 0.5)],
        basis="elements",
    )
    assert_h4_convergence(varying, 12, 1e-6)


def test_the_tapered_presets_structure_meets_the_finite_elements():
    """The `tapered` preset (its quasi-steady law of the same strips, the engine at 35 % span): the peer
    at 32 elements agrees with aeroflex's elements to 1e-6 in its four slowest modes at 100 m/s."""
    from aeroflex import preset

    tapered = preset("tapered").replace(aerodynamics="quasi-steady")

    def lowest(a, count=8):  # no Kelvin-Voigt damping here: the four slowest modes
        values = np.linalg.eigvals(a)
        return refine(a, values[np.argsort(np.abs(values))[:count]])

    reference = lowest(Model.build(tapered, 12).state_matrix(100.0))
    assert relative_mismatch(reference, lowest(closed_loop_matrix(tapered, 32, speed_ratio=1.0))) < 1e-6
