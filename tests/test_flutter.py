"""Flutter and divergence boundaries against closed-form answers."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.polynomial import Polynomial as P

from aeroflex import Model, ParameterError
from aeroflex.analysis.flutter import boundary_map, family_boundary, flutter_boundary
from aeroflex.model import AffineFamily


def test_goland_divergence_speed_matches_the_formula(goland_qs):
    goland = goland_qs
    w = goland.wing
    # U_D = (pi / 2l) sqrt(GJ / (1/2 rho_a c^2 e a_W)), docs/checks.md: 252.28 m/s at 1.225 kg/m3
    exact = np.pi / (2 * w.l) * np.sqrt(w.GJ / (0.5 * 1.225 * 1.8288**2 * 0.08 * 2 * np.pi))
    assert exact == pytest.approx(252.28, abs=0.01)
    # with the centre of mass behind the elastic axis the quasi-steady wing flutters first (105 m/s);
    # with it ahead divergence is the first crossing; the divergence speed does not depend on it
    ahead = goland.replace(x_c=-goland.wing.x_c)
    for params in (ahead, goland):
        bnd = flutter_boundary(Model.build(params, 12), (0.0, 400.0), closed_loop=False)
        divergence = [w for w in bnd.windows if w.kind == "divergence"]
        assert len(divergence) == 1 and divergence[0].start == pytest.approx(exact, rel=1e-8)
    assert bnd.kind == "flutter" and bnd.speed < exact
    bnd = flutter_boundary(Model.build(ahead, 12), (0.0, 400.0), closed_loop=False)
    assert bnd.status == "crossing" and bnd.kind == "divergence" and bnd.frequency == 0.0
    assert bnd.speed == pytest.approx(exact, rel=1e-8)
    assert bnd.speed_ratio == pytest.approx(exact / goland.aero.U_ref, rel=1e-8)


# A two-degree-of-freedom section (plunge h, pitch θ) with quasi-steady aerodynamics:
# M x'' + (C0 + U C1) x' + (K0 + U² K2) x = 0.
M = np.array([[1.0, 0.25], [0.25, 0.5]])
C0, C1 = np.diag([0.02, 0.01]), np.array([[0.2, 0.0], [-0.05, 0.02]])
K0, K2 = np.diag([1.0, 4.0]), np.array([[0.0, 0.3], [0.0, -0.08]])


def section_family() -> AffineFamily:
    minv = np.linalg.inv(M)
    z, i = np.zeros((2, 2)), np.eye(2)
    return AffineFamily(
        a0=np.block([[z, i], [-minv @ K0, -minv @ C0]]),
        a1=np.block([[z, z], [z, -minv @ C1]]),
        a2=np.block([[z, z], [-minv @ K2, z]]),
        U_ref=1.0,
        labels=("plunge", "pitch"),
        closed_loop=False,
    )


def section_flutter_speed() -> float:
    """Closed form: the smallest positive root of the Hurwitz determinant Δ3 = a3 a2 a1 − a1² a4 − a3² a0
    of det(M λ² + C(U) λ + K(U)) = a4 λ⁴ + a3 λ³ + a2 λ² + a1 λ + a0, coefficients polynomial in U."""
    c = [[P([C0[r, k], C1[r, k]]) for k in range(2)] for r in range(2)]
    k = [[P([K0[r, q], 0.0, K2[r, q]]) for q in range(2)] for r in range(2)]
    m = M
    a4 = P([m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]])
    a3 = m[0, 0] * c[1][1] + c[0][0] * m[1, 1] - m[0, 1] * c[1][0] - c[0][1] * m[1, 0]
    a2 = (
        m[0, 0] * k[1][1]
        + c[0][0] * c[1][1]
        + k[0][0] * m[1, 1]
        - m[0, 1] * k[1][0]
        - c[0][1] * c[1][0]
        - k[0][1] * m[1, 0]
    )
    a1 = c[0][0] * k[1][1] + k[0][0] * c[1][1] - c[0][1] * k[1][0] - k[0][1] * c[1][0]
    a0 = k[0][0] * k[1][1] - k[0][1] * k[1][0]
    delta3 = a3 * a2 * a1 - a1 * a1 * a4 - a3 * a3 * a0
    roots = delta3.roots()
    real = np.sort(roots[(np.abs(roots.imag) < 1e-12) & (roots.real > 0)].real)
    divergence = np.sqrt(K0[1, 1] / -K2[1, 1])
    assert real[0] < divergence  # flutter comes first, so the crossing is complex
    return float(real[0])


def test_two_dof_section_flutter_speed_in_closed_form():
    exact = section_flutter_speed()
    bnd = family_boundary(section_family(), (0.0, 20.0))
    assert bnd.kind == "flutter" and bnd.status == "crossing"
    assert bnd.speed == pytest.approx(exact, rel=1e-8)
    # the crossing pair sits on the imaginary axis at the reported frequency
    lam = np.linalg.eigvals(section_family().at(bnd.speed))
    assert np.min(np.abs(lam - 1j * bnd.frequency)) < 1e-6 * bnd.frequency


def hump_family(centre=10.0, half_width=0.1) -> AffineFamily:
    """One oscillator with damping c(U) = (U − centre)² − half_width², negative in a narrow window."""
    omega = 3.0
    a0 = np.array([[0.0, omega], [-omega, -(centre**2 - half_width**2)]])
    a1 = np.array([[0.0, 0.0], [0.0, 2 * centre]])
    a2 = np.array([[0.0, 0.0], [0.0, -1.0]])
    return AffineFamily(a0, a1, a2, U_ref=1.0, labels=("hump",), closed_loop=False)


def test_hump_mode_between_scan_points_is_found_with_its_window():
    # the window (9.9, 10.1) lies strictly between the initial scan points 6.25 and 12.5
    bnd = family_boundary(hump_family(), (0.0, 100.0))
    assert bnd.kind == "flutter" and bnd.mode == "hump"
    assert bnd.speed == pytest.approx(9.9, rel=1e-8)
    (window,) = bnd.windows
    assert window.start == pytest.approx(9.9, rel=1e-8) and window.end == pytest.approx(10.1, rel=1e-8)


def test_statuses_are_answers_not_errors():
    fam = hump_family()
    none = family_boundary(fam, (20.0, 40.0))
    assert none.status == "no crossing in range" and none.speed is None and none.windows == ()
    inside = family_boundary(fam, (10.0, 30.0))
    assert inside.status == "unstable at lower end" and inside.speed is None
    (window,) = inside.windows
    assert window.start is None and window.end == pytest.approx(10.1, rel=1e-8)
    beyond = family_boundary(fam, (0.0, 10.0))
    assert beyond.windows[0].end is None


def test_bad_speed_range_is_refused():
    with pytest.raises(ParameterError, match="speed_range = 5:1 m/s: need 0 <= A < B"):
        family_boundary(hump_family(), (5.0, 1.0))


def test_boundary_map_over_gains(paper):
    grid = boundary_map(Model.build(paper, 6), [0.0, 5000.0], [0.0, 2500.0], (0.0, 7200.0))
    table = grid.to_pandas()
    assert grid.speed.shape == (2, 2) and grid.speed[0, 0] == table.loc[0, "speed"]
    assert list(table.columns) == ["k1", "k2", "speed", "kind", "frequency", "mode", "status"]
    assert len(table) == 4 and table.loc[0, "kind"] == "flutter"
    open_loop = flutter_boundary(Model.build(paper, 6), (0.0, 7200.0), closed_loop=False)
    assert table.loc[0, "speed"] == pytest.approx(open_loop.speed, rel=1e-8)


def test_a_mode_shape_without_coupling_is_pure_bending(paper):
    """With the centre of mass on the elastic axis (x_c = 0) bending and twist decouple: the first
    in-vacuo mode is a cantilever bending mode, zero at the root and growing to the tip, without twist."""
    from aeroflex.analysis.modes import mode_shape

    model = Model.build(paper.replace(x_c=0.0), 6)
    first = model.frequencies[0]
    mode = mode_shape(model, 0.0, near=1j * first, closed_loop=False)
    # stiffness-proportional Kelvin-Voigt damping: λ² + ηω²λ + ω² = 0, so |λ| = ω exactly
    assert abs(abs(mode.eigenvalue) - first) < 1e-9 * first
    assert np.abs(mode.twist).max() < 1e-9 and np.abs(mode.bending).max() == pytest.approx(1.0)
    amplitude = mode.to_pandas().bending_amplitude.to_numpy()
    assert amplitude[0] < 1e-12 and np.all(np.diff(amplitude) > 0)
    assert mode.eigenvalue in np.linalg.eigvals(model.state_matrix(0.0, closed_loop=False))


def test_the_boundary_json_names_the_aerodynamics_flat_and_only_when_known():
    """`flutter_boundary` merges the model's aerodynamics into the JSON as plain keys; a boundary of a
    bare family (no model to describe) adds none, not an empty object."""
    from aeroflex import Model, preset
    from aeroflex.analysis.flutter import family_boundary, flutter_boundary

    model = Model.build(preset("paper"), 3)
    assert flutter_boundary(model, (0.0, 4000.0)).to_dict()["aerodynamics"] == "quasi-steady"
    assert "aerodynamics" not in family_boundary(model.airspeed_family(), (0.0, 4000.0)).to_dict()
