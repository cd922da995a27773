"""A second discretization: the scikit-fem peer of the benchmarks converges to aeroflex's eigenvalues."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from aeroflex import Model
from aeroflex.spectrum import relative_mismatch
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
    assert {
        "sweep_overhead_ratio",
        "naive_route_ratio",
        "flutter_solves",
        "scan_solves",
        "dof_ratio_vs_fem",
    } <= set(out)
    assert all(out["targets_met"].values()), out["targets_met"]
