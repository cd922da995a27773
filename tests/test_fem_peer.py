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


def test_finite_elements_converge_to_the_spectral_eigenvalues(paper):
    reference = slow(Model.build(paper, 16).state_matrix(1.3 * paper.aero.U_ref))
    errors = []
    for elements in (8, 16, 32):
        fem = slow(closed_loop_matrix(paper, elements, speed_ratio=1.3))
        assert fem.size == reference.size
        errors.append(relative_mismatch(reference, fem))
    # cubic Hermite / quadratic Lagrange: eigenvalue errors fall like h⁴
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 3.5), (errors, rates)
    assert errors[-1] < 1e-7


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
