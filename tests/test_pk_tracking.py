"""The p-k method follows every mode apart, on any generalized mass, and leads with the first instability.

Independent answers: the complete set of p-k solutions at an airspeed, found by scanning k without
following any mode (`pk_solutions`); the invariance of the flutter speed under a change of the modal
coordinates (M → Tᵀ M T, and likewise every matrix); the closed-form divergence speed of section 6 of
docs/checks.md.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aeroflex import Model, preset
from aeroflex.analysis.pk import (
    DISTINCT,
    INVERSE_RESIDUAL,
    ModalAerodynamics,
    k_flutter,
    modal_aerodynamics,
    nearest_eigenpair,
    pk_flutter,
    pk_solutions,
    pk_sweep,
)
from aeroflex.analysis.tracking import track

MATRICES = (
    "mass",
    "structural_damping",
    "stiffness",
    "damping",
    "circulation_rate",
    "circulation_displacement",
)


def transformed(aero: ModalAerodynamics, t: np.ndarray) -> ModalAerodynamics:
    """The same wing in the coordinates q = T r: every modal matrix X becomes Tᵀ X T."""
    return dataclasses.replace(aero, **{name: t.T @ getattr(aero, name) @ t for name in MATRICES})


def rows_apart(roots: np.ndarray) -> float:
    """The smallest distance between two modes' roots at one airspeed, relative to their size."""
    gap = np.abs(roots[:, :, None] - roots[:, None, :]) / np.maximum(np.abs(roots), 1.0)[:, :, None]
    gap[:, np.arange(roots.shape[1]), np.arange(roots.shape[1])] = np.inf
    return float(gap.min())


@pytest.fixture(scope="module")
def goland():
    return modal_aerodynamics(Model.build(preset("goland"), 8))


@pytest.fixture(scope="module")
def averaged_taper():
    """The tapered wing's uniform equivalent: its bending 2 and torsion 2 lie 3 % apart at rest, where
    nearest-root p-k took one root for both from U = 0 (the committed V-g-f of an earlier turn)."""
    return Model.build(preset("tapered").span_averaged(), 8)


def test_close_modes_keep_their_own_roots(averaged_taper):
    result = pk_flutter(averaged_taper, (0.0, 400.0))
    assert len(set(result.labels)) == 4
    assert rows_apart(result.roots) > 1e3 * DISTINCT
    # the four roots at rest are the generalized eigenvalues of K and the wing's mass with the air's
    aero = modal_aerodynamics(averaged_taper)
    at_rest = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(aero.mass, aero.stiffness)).real))[:4]
    np.testing.assert_allclose(np.abs(result.roots[0].imag), at_rest, rtol=1e-3)


@pytest.mark.parametrize(
    "airspeed",
    [130.0, pytest.param(60.0, marks=pytest.mark.slow), pytest.param(200.0, marks=pytest.mark.slow)],
)
def test_followed_roots_are_the_complete_set_of_solutions(averaged_taper, airspeed):
    """At each airspeed the four followed roots are p-k solutions the k scan finds, and the scan finds no
    lightly damped solution below the highest of them that p-k does not follow."""
    aero = modal_aerodynamics(averaged_taper, modes=8)
    speeds = np.linspace(1.0, airspeed, 25)
    roots = pk_sweep(aero, speeds, modes=4, tol=1e-10)[0][-1]
    found, _ = pk_solutions(aero, airspeed, max_frequency=1.05 * np.abs(roots.imag).max())
    for p in roots:
        assert np.abs(found - p).min() <= 1e-7 * abs(p)
    light = found[np.abs(found.real) < 0.5 * np.abs(found)]
    for p in light:
        assert np.abs(roots - p).min() <= 1e-7 * abs(p)


def test_complete_scan_tracks_the_quadratic_eigenvalues_independently(goland):
    """`pk_solutions` rests on `track` over k: on Goland at 100 m/s its solutions are fixed points
    k = Im p(k) b / U of the quadratic eigenproblem to round-off."""
    found, shapes = pk_solutions(goland, 100.0, max_frequency=400.0)
    assert found.size >= 4
    for p, z in zip(found, shapes.T):
        k = p.imag * goland.semichord / 100.0
        m, d, stiff = goland.quadratic(100.0, k)
        residual = np.linalg.norm((p**2 * m + p * d + stiff) @ z) / np.linalg.norm(stiff)
        assert residual < 1e-9
    branches = track(lambda ks: np.stack([goland.state_matrix(100.0, k) for k in ks]), np.linspace(0, 1, 5))
    assert branches.values.shape == (branches.parameter.size, 2 * goland.stiffness.shape[0])


@pytest.fixture(scope="module")
def goland_flutter(goland):
    return pk_flutter(goland, (0.0, 300.0), rtol=1e-11)


@pytest.mark.parametrize("coordinates", ["scaled", "rotated", "scaled and rotated"])
def test_flutter_speed_does_not_depend_on_the_modal_coordinates(goland, goland_flutter, coordinates):
    """NASTRAN's MHH after MAX or POINT normalization is far from I: rescaled modes (D from 0.1 to 10) and
    rotated ones (a non-diagonal mass) are the same wing, with the same flutter and divergence."""
    n = goland.stiffness.shape[0]
    rng = np.random.default_rng(7)
    t = np.eye(n)
    if "rotated" in coordinates:
        t = np.linalg.qr(rng.standard_normal((n, n)))[0]
    if "scaled" in coordinates:
        t = t @ np.diag(np.geomspace(0.1, 10.0, n)[rng.permutation(n)])
    other = transformed(goland, t)
    result = pk_flutter(other, (0.0, 300.0), rtol=1e-11)
    assert result.speed == pytest.approx(goland_flutter.speed, rel=1e-8)
    assert result.frequency == pytest.approx(goland_flutter.frequency, rel=1e-8)
    assert result.divergence == pytest.approx(goland_flutter.divergence, rel=1e-10)
    assert k_flutter(other, (0.0, 300.0)).speed == pytest.approx(
        k_flutter(goland, (0.0, 300.0)).speed, rel=1e-8
    )


def test_divergence_first_leads(goland):
    """With the centre of mass ahead of the elastic axis the Goland wing diverges (closed form 252.278 m/s,
    docs/checks.md) before it flutters: `first` says so, and so does the command line's first line."""

    forward = dataclasses.replace(
        preset("goland"), wing=dataclasses.replace(preset("goland").wing, x_c=0.18288)
    )
    result = pk_flutter(Model.build(forward, 8), (0.0, 400.0))
    assert result.first["kind"] == "divergence"
    assert result.first["speed"] == pytest.approx(252.278, rel=1e-5)
    assert result.speed is None or result.speed > result.first["speed"]
    flutter_first = pk_flutter(goland, (0.0, 300.0))
    assert flutter_first.to_dict()["first"] == {
        "kind": "flutter",
        "speed": flutter_first.speed,
        "frequency": flutter_first.frequency,
        "mode": flutter_first.mode,
    }
    assert pk_flutter(goland, (0.0, 100.0)).first is None


def test_cli_headline_is_the_first_instability(capsys):
    from aeroflex.cli import main

    main(
        ["flutter", "--preset", "goland", "--set", "x_c=0.18288", "--speed-range", "0:400", "--method", "pk"]
    )
    first = capsys.readouterr().out.splitlines()[0]
    assert "p-k method: divergence (static, C = 1) at 252.27" in first


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    stiffness=st.floats(0.3, 3.0),
    torsion=st.floats(0.3, 3.0),
    offset=st.floats(-0.3, 0.3),
    density=st.floats(0.3, 2.0),
)
def test_random_wings_never_merge_modes(stiffness, torsion, offset, density):
    """Over random wings (bending and torsion stiffness, centre-of-mass offset, air density) no two followed
    modes share a root at any airspeed: their in-vacuo frequencies differ."""
    p = preset("goland")
    wing = dataclasses.replace(p.wing, EI=p.wing.EI * stiffness, GJ=p.wing.GJ * torsion, x_c=offset * 1.8288)
    p = dataclasses.replace(p, wing=wing, aero=dataclasses.replace(p.aero, air_density=1.225 * density))
    aero = modal_aerodynamics(Model.build(p, 4), modes=6)
    roots = pk_sweep(aero, np.linspace(1.0, 400.0, 21), modes=4)[0]
    assert rows_apart(roots) > DISTINCT


def test_the_check_passes_on_the_followed_roots_and_fails_on_a_lost_mode():
    """`check_roots` compares the followed roots at each airspeed with the complete set of solutions; a
    sweep that had lost a mode (here: torsion 1's root replaced by bending 1's) fails it."""
    from aeroflex.analysis.pk import check_roots

    aero = modal_aerodynamics(Model.build(preset("tapered").span_averaged(), 4))
    speeds = np.linspace(20.0, 300.0, 15)
    roots = pk_sweep(aero, speeds, modes=4, tol=1e-10)[0][::3]
    assert check_roots(aero, speeds[::3], roots) == {
        "airspeeds": 5,
        "unmatched": 0,
        "missing": 0,
        "passed": True,
    }
    lost = roots.copy()
    lost[:, 1] = lost[:, 0]
    verdict = check_roots(aero, speeds[::3], lost)
    assert not verdict["passed"] and verdict["missing"] >= lost.shape[0] - 1


@pytest.mark.slow
def test_p_k_with_its_check_at_every_airspeed(capsys):
    from aeroflex.cli import main

    aero = modal_aerodynamics(Model.build(preset("tapered").span_averaged(), 4))
    result = pk_flutter(aero, (0.0, 300.0), check=True)
    assert result.check == {"airspeeds": result.airspeed.size, "unmatched": 0, "missing": 0, "passed": True}
    assert (
        main(
            [
                "flutter",
                "--preset",
                "goland",
                "--speed-range",
                "0:300",
                "--method",
                "pk",
                "--check",
                "--order",
                "4",
            ]
        )
        == 0
    )
    assert "check against every p-k solution at" in capsys.readouterr().out


def _matrix_with_roots(roots, seed: int = 3) -> np.ndarray:
    """A real, non-normal matrix with the complex pairs `roots` (and their conjugates) as eigenvalues."""
    blocks = [np.array([[r.real, r.imag], [-r.imag, r.real]]) for r in roots]
    rng = np.random.default_rng(seed)
    basis = rng.normal(size=(2 * len(roots),) * 2)
    return basis @ scipy.linalg.block_diag(*blocks) @ np.linalg.inv(basis)


def test_inverse_iteration_follows_a_root_to_a_full_solves_accuracy():
    """A root of a perturbed matrix, followed from the unperturbed one's eigenpair, is the full solve's
    root to 1e-12, at the backward error a full solve has."""
    roots = [-0.1 + 3.0j, -0.5 + 10.0j, 0.2 + 31.0j, -2.0 + 100.0j]
    a = _matrix_with_roots(roots)
    values, vectors = np.linalg.eig(a)
    j = int(np.argmin(np.abs(values - roots[1])))
    moved = a + 1e-5 * np.linalg.norm(a) * np.random.default_rng(5).normal(size=a.shape) / a.shape[0]
    value, vector = nearest_eigenpair(moved, values[j], vectors[:, j], gap=abs(roots[1] - roots[0]))
    exact = np.linalg.eigvals(moved)
    assert abs(value - exact[np.argmin(np.abs(exact - value))]) <= 1e-12 * abs(value)
    assert np.linalg.norm(moved @ vector - value * vector) <= INVERSE_RESIDUAL * np.linalg.norm(moved)


def test_inverse_iteration_declines_a_root_that_is_not_clearly_the_same():
    """Two roots closer than the step moves them: the followed one is not told from its neighbour, and
    the caller must solve in full."""
    a = _matrix_with_roots([-0.1 + 10.0j, -0.1 + 10.02j, -1.0 + 50.0j])
    values, vectors = np.linalg.eig(a)
    j = int(np.argmin(np.abs(values - (-0.1 + 10.0j))))
    shifted = a + 0.05 * np.eye(a.shape[0])  # every root moves by 0.05, more than a third of the 0.02 gap
    assert nearest_eigenpair(shifted, values[j], vectors[:, j], gap=0.02) is None
    assert nearest_eigenpair(shifted, values[j], vectors[:, j], gap=1.0) is not None
