"""Unsteady aerodynamics: Theodorsen's function, its lag approximations, and Goland flutter three ways."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import brentq

from aeroflex import Model, preset
from aeroflex.aero.theodorsen import JONES, fit_lags, theodorsen
from aeroflex.analysis.flutter import flutter_boundary
from aeroflex.analysis.pk import (
    ModalAerodynamics,
    default_speed_range,
    k_flutter,
    modal_aerodynamics,
    pk_flutter,
)
from aeroflex.cli import main

GOLAND_FLUTTER, GOLAND_FREQUENCY = 136.98, 70.03
"""Exact strip theory on the continuous Goland wing at 1.225 kg/m³ (m/s, rad/s)."""


@pytest.mark.parametrize(
    "k, value", [(0.1, 0.8319 - 0.1723j), (0.5, 0.5979 - 0.1507j), (1.0, 0.5394 - 0.1003j)]
)
def test_theodorsen_function_table(k, value):
    assert abs(theodorsen(k) - value) < 1e-4


def test_theodorsen_limits():
    assert theodorsen(0.0) == 1.0
    assert abs(theodorsen(1e-8) - 1.0) < 1e-6
    assert abs(theodorsen(1e6) - 0.5) < 1e-6


def test_jones_form_is_its_closed_form_transfer_function():
    k = np.linspace(0.0, 3.0, 61)
    sbar = 1j * k
    closed = 0.5 + 0.0075075 / (sbar + 0.0455) + 0.1005 / (sbar + 0.3)
    np.testing.assert_allclose(JONES(k), closed, rtol=1e-12)
    assert JONES(0.0) == pytest.approx(1.0, abs=1e-12)
    tau = np.linspace(0.0, 100.0, 11)
    np.testing.assert_allclose(
        JONES.indicial(tau), 1 - 0.165 * np.exp(-0.0455 * tau) - 0.335 * np.exp(-0.3 * tau)
    )


@pytest.mark.parametrize("lags", [3, 4, 6])
def test_fitted_lags_beat_jones(lags):
    k = np.linspace(0.0, 2.0, 401)
    exact = theodorsen(k)
    fit = fit_lags(lags)
    assert fit(0.0) == pytest.approx(1.0, abs=1e-12)
    assert np.abs(fit(k) - exact).max() < np.abs(JONES(k) - exact).max()


@pytest.fixture(scope="module")
def goland_model():
    return Model.build(preset("goland"), 8)


def test_goland_pk_flutter(goland_model):
    result = pk_flutter(goland_model, (0.0, 300.0))
    assert result.speed == pytest.approx(GOLAND_FLUTTER, rel=2e-3)
    assert result.frequency == pytest.approx(GOLAND_FREQUENCY, rel=5e-3)
    assert k_flutter(goland_model, (0.0, 300.0)).speed == pytest.approx(result.speed, rel=1e-6)


def test_pk_counts_its_solves_and_converges_to_what_it_claims(goland_model, monkeypatch):
    """`iterations` counts root updates (one state matrix each, a full eigenvalue solve or an inverse
    iteration, counted here where the matrix is built), `solves` adds the divergence solve; the speed at
    rtol 1e-6 is the tightly converged one to 1e-6, and the Goland run costs the problem's price (at most
    400 solves, at most half of them in full)."""
    tight = pk_flutter(goland_model, (0.0, 300.0), rtol=1e-11)
    calls, full = [], []
    real, eig = ModalAerodynamics.state_matrix, np.linalg.eig
    monkeypatch.setattr(
        ModalAerodynamics, "state_matrix", lambda self, u, k: calls.append(u) or real(self, u, k)
    )
    monkeypatch.setattr(np.linalg, "eig", lambda a: full.append(a.shape) or eig(a))
    result = pk_flutter(goland_model, (0.0, 300.0))
    assert result.iterations == len(calls) and result.solves == len(calls) + 1
    assert result.solves <= 400 and 0 < len(full) <= result.solves / 2
    assert result.speed == pytest.approx(tight.speed, rel=1e-6)
    assert result.frequency == pytest.approx(tight.frequency, rel=1e-6)


@pytest.mark.parametrize("method", ["pk", "k"])
def test_frequency_domain_methods_on_a_one_function_basis(method, capsys):
    assert (
        main(["flutter", "--preset", "goland", "--method", method, "--open-loop", "--order", "1", "--json"])
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert 100 < data["speed"] < 200


@dataclasses.dataclass(frozen=True, eq=False)
class JonesAerodynamics(ModalAerodynamics):
    """The frequency-domain model with Jones' two-lag C(ik) in place of Theodorsen's function: what the
    state space on Jones' lags solves, in the frequency domain."""

    def quadratic(self, airspeed, k):
        m, d, stiff = ModalAerodynamics.quadratic(self, airspeed, k)
        c, exact = complex(JONES(k)), complex(theodorsen(k))
        d = d + airspeed * (exact - c) * self.circulation_rate
        return m, d, stiff + airspeed**2 * (exact - c) * self.circulation_displacement


def test_goland_state_space_jones_shift_and_fitted_lags(goland_model):
    reference = pk_flutter(goland_model, (0.0, 300.0))
    jones = flutter_boundary(goland_model, (0.0, 300.0), closed_loop=False)
    # at the flutter point p = iω, so p-k with Jones' C(ik) meets the state space on Jones' lags (an
    # independent route: no lag state, Jones' C in the frequency domain)
    fields = {
        f.name: getattr(modal_aerodynamics(goland_model), f.name)
        for f in dataclasses.fields(ModalAerodynamics)
    }
    on_jones = pk_flutter(JonesAerodynamics(**fields), (0.0, 300.0), rtol=1e-10)
    assert jones.speed == pytest.approx(on_jones.speed, rel=1e-6)
    assert jones.frequency == pytest.approx(on_jones.frequency, rel=1e-6)
    # Jones' approximation shifts the flutter point: +0.28 % in speed, -0.96 % in frequency
    assert 0.002 < jones.speed / reference.speed - 1 < 0.004
    assert -0.011 < jones.frequency / reference.frequency - 1 < -0.008
    fitted = flutter_boundary(
        Model.build(preset("goland").replace(lags=6), 8), (0.0, 300.0), closed_loop=False
    )
    assert fitted.speed == pytest.approx(reference.speed, rel=1e-3)


def test_goland_divergence_is_the_closed_form(goland_model):
    w = goland_model.parameters.wing
    exact = np.pi / (2 * w.l) * np.sqrt(w.GJ / (0.5 * 1.225 * 1.8288**2 * 0.08 * 2 * np.pi))
    assert modal_aerodynamics(goland_model).divergence_speed() == pytest.approx(exact, rel=1e-9)
    windows = flutter_boundary(goland_model, (0.0, 300.0), closed_loop=False).windows
    assert [w.start for w in windows if w.kind == "divergence"] == [pytest.approx(exact, rel=1e-8)]


def test_flutter_speed_converges_in_the_order():
    speeds = [pk_flutter(Model.build(preset("goland"), n), (0.0, 300.0)).speed for n in (3, 4, 8)]
    assert abs(speeds[0] - speeds[2]) > abs(speeds[1] - speeds[2])
    assert abs(speeds[1] - speeds[2]) < 1e-4 * speeds[2]


def test_the_published_flutter_needs_the_centre_of_mass_behind_the_elastic_axis():
    """The shared design notes give x_c = +0.18288 m for a centre of mass 10 % chord behind the elastic axis. In the
    kinetic energy ½∫ρ(ω_t + x_c φ_t)², with the nose-up φ of the aerodynamic law, that sign puts it
    ahead; then the wing does not flutter below divergence at all, while x_c = −0.18288 m gives the
    published flutter point."""
    behind = preset("goland")
    ahead = behind.replace(x_c=-behind.wing.x_c)
    assert behind.wing.x_c < 0
    assert pk_flutter(Model.build(ahead, 8), (0.0, 250.0)).speed is None
    assert pk_flutter(Model.build(behind, 8), (0.0, 250.0)).speed == pytest.approx(GOLAND_FLUTTER, rel=2e-3)


def typical_section():
    """A two-degree-of-freedom section (h down, α nose up) under Theodorsen loads, written out here:
    b = 1 m, a = −0.2, x_α = 0.1, r_α² = 0.25, μ = m/(πρb²) = 20, ω_h = 0.5 ω_α, ω_α = 10 rad/s."""
    rho, b, a = 1.0, 1.0, -0.2
    m = 20 * np.pi * rho * b**2
    s_alpha, i_alpha = m * 0.1 * b, m * 0.25 * b**2
    structural_mass = np.array([[m, s_alpha], [s_alpha, i_alpha]])
    structural_stiffness = np.diag([m * 25.0, i_alpha * 100.0])
    apparent = np.pi * rho * b**2 * np.array([[1, -b * a], [-b * a, b**2 * (0.125 + a**2)]])
    noncirculatory = np.pi * rho * b**2 * np.array([[0, 1], [0, b * (0.5 - a)]])
    lift = 2 * np.pi * rho * b
    rate = -lift * np.array([[1, b * (0.5 - a)], [-b * (0.5 + a), -(b**2) * (0.25 - a**2)]])
    displacement = -lift * np.array([[0, 1], [0, -b * (0.5 + a)]])
    return b, structural_mass, structural_stiffness, apparent, noncirculatory, rate, displacement


def section_k_method(section) -> float:
    """Flutter speed by the k method, in the section's own coordinates: at each k the generalized
    eigenproblem K λ = [M_s + M_a − i(b/k)(D_nc − C R_v) + (b/k)² C R_d], λ = (1 + i g)/ω²."""
    b, ms, ks, ma, dnc, rv, rd = section

    def damping(k):
        c = theodorsen(k)[()]
        values = scipy.linalg.eigvals(ms + ma - 1j * (b / k) * (dnc - c * rv) + (b / k) ** 2 * c * rd, ks)
        g = values.imag / values.real
        return g[np.argmax(g)], values[np.argmax(g)]

    grid = np.geomspace(3.0, 0.05, 400)
    g = np.array([damping(k)[0] for k in grid])
    i = np.flatnonzero((g[:-1] < 0) & (g[1:] >= 0))[0]
    k = brentq(lambda x: damping(x)[0], grid[i + 1], grid[i], xtol=1e-14)
    omega = 1 / np.sqrt(damping(k)[1].real)
    return omega * b / k


def test_typical_section_pk_against_an_independent_k_method():
    section = typical_section()
    b, ms, ks, ma, dnc, rv, rd = section
    values, vectors = scipy.linalg.eigh(ks, ms)  # mass-normalized in-vacuo modes
    phi = vectors
    modal = ModalAerodynamics(
        mass=np.eye(2) + phi.T @ ma @ phi,
        structural_damping=np.zeros((2, 2)),
        stiffness=np.diag(values),
        damping=phi.T @ dnc @ phi,
        circulation_rate=phi.T @ rv @ phi,
        circulation_displacement=phi.T @ rd @ phi,
        semichord=b,
        labels=("plunge", "pitch"),
    )
    reference = section_k_method(section)
    result = pk_flutter(modal, (0.5 * reference, 1.5 * reference), modes=2)
    assert result.speed == pytest.approx(reference, rel=1e-6)


@pytest.mark.parametrize(
    "setting, message",
    [
        ("air_density=-1", "air_density = -1.0: must be >= 0"),
        ("chord=-1", "chord = -1.0: must be >= 0"),
        ("elastic_axis=1", "|a| < 1"),
        ("aerodynamics=potential", "must be one of quasi-steady, theodorsen"),
        ("lags=99", "must be an integer from 0"),
    ],
)
def test_bad_strip_inputs_at_the_command_line(capsys, setting, message):
    assert main(["flutter", "--preset", "goland", "--set", setting]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1


def test_pk_json(capsys):
    assert main(["flutter", "--preset", "goland", "--speed-range", "0:300", "--method", "pk", "--json"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "pk" and out["speed"] == pytest.approx(GOLAND_FLUTTER, rel=2e-3)
    assert main(["flutter", "--method", "pk"]) == 2  # the paper's law is closed: the methods are open loop


def test_every_subcommand_runs_on_a_theodorsen_parameter_file(capsys, tmp_path):
    from aeroflex.parameters import write_toml

    path = tmp_path / "goland.toml"
    write_toml(preset("goland"), path)
    common = ["--params", str(path), "--order", "4"]
    for args in (
        ["spectrum", "--json"],
        ["locus", "--vary", "k1", "--out", str(tmp_path / "k1.png"), "--quiet"],
        ["locus", "--vary", "airspeed", "--range", "0:300", "--out", str(tmp_path / "u.png"), "--quiet"],
        ["flutter", "--speed-range", "0:300", "--json"],
        ["flutter", "--k1-grid", "0:2000:2", "--k2-grid", "0:2000:2", "--speed-range", "0:300", "--quiet"],
        ["margins", "--speeds", "50:150:2", "--quiet"],
    ):
        assert main([*args, *common]) == 0, args
    capsys.readouterr()
    assert main(["certify", *common]) == 2
    assert "for its coefficient law" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, message",
    [
        (["--speed-range", "0:1e8", "--method", "pk"], "more than 2000"),
        (["--set", "air_density=1e12", "--speed-range", "0:3000", "--method", "pk"], "give a narrower range"),
        (["--method", "k", "--csv", "k.csv"], "use --method pk"),
        (["--method", "pk", "--k1-grid", "0:1:2", "--k2-grid", "0:1:2"], "does not apply to a (k1, k2) grid"),
    ],
)
def test_frequency_domain_methods_refuse_what_they_cannot_do(capsys, tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    assert main(["flutter", "--preset", "goland", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_the_default_speed_range_follows_the_wing_and_its_air_not_u_ref():
    """Twice the divergence speed, which scales as 1/sqrt(rho): at 1e12 kg/m3 the range shrinks by the
    same factor and still holds the first instability; U_ref, a scaling convention here, moves nothing;
    the coefficient law keeps 30 U_ref, where its loads are defined."""
    goland = preset("goland")
    ranges = [default_speed_range(Model.build(goland.replace(**c), 6)) for c in ({}, {"U_ref": 7.0})]
    assert ranges[0] == ranges[1]
    dense = goland.replace(air_density=1e12)
    found = flutter_boundary(Model.build(dense, 6))
    top = default_speed_range(Model.build(dense, 6))[1]
    assert top == pytest.approx(ranges[0][1] * np.sqrt(goland.aero.air_density / 1e12), rel=1e-9)
    assert found.speed == pytest.approx(top / 2, rel=1e-6)  # Goland diverges before it flutters in such air
    paper = preset("paper")
    assert default_speed_range(Model.build(paper, 6)) == (0.0, 30.0 * paper.aero.U_ref)


def test_k_method_finds_the_flutter_point_in_a_wide_range(goland_model):
    assert k_flutter(goland_model, (0.0, 1e8)).speed == pytest.approx(GOLAND_FLUTTER, rel=2e-3)


def test_pk_reads_a_root_that_turns_real_as_divergence_not_flutter():
    """With bending made rigid (EI = 1e12) the torsion root coalesces into real roots past the
    closed-form divergence speed: p-k must not report that jump as flutter (the k method finds none
    either), and its divergence is the closed form's."""
    model = Model.build(preset("goland").replace(EI=1e12), 3)
    result = pk_flutter(model, (0.0, 300.0))
    assert result.speed is None and k_flutter(model, (0.0, 300.0)).speed is None
    w, aero = model.parameters.wing, model.parameters.aero
    q_per_u2 = 0.5 * aero.air_density * aero.chord**2 * (0.5 + aero.elastic_axis) / 2 * aero.lift_slope
    assert result.divergence == pytest.approx(np.pi / (2 * w.l) * np.sqrt(w.GJ / q_per_u2), rel=1e-3)


def test_lag_errors_measure_each_fit_against_the_exact_function():
    from aeroflex.aero.theodorsen import lag_errors

    k = np.linspace(0.0, 2.0, 201)
    errors = lag_errors([JONES, fit_lags(2), fit_lags(6)], k)
    np.testing.assert_array_equal(errors.errors[0], np.abs(JONES(k) - theodorsen(k)))
    table = errors.to_pandas()
    assert list(table.lags) == [2, 2, 6]
    assert table.max_error[2] < min(table.max_error[0], table.max_error[1])  # six lags are closer than two
    assert errors.to_dict()["k_range"] == [0.0, 2.0]


def test_the_lag_eigenvalues_come_last_in_a_spectrum():
    """At rest under Theodorsen's lags the 2N lag eigenvalues are 0 (−Uβ/b): listed after the structure's
    ±iΩ (with the air's apparent mass), so that the first of a spectrum are the wing's modes."""
    from aeroflex import spectrum_of
    from aeroflex.analysis.pk import frequency_domain

    model = Model.build(preset("goland"), 4)
    spec = spectrum_of(model, 0.0, closed_loop=False)
    n = 2 * model.size
    assert spec.lags == n and spec.to_dict()["lags"] == n and spec.to_pandas()["lag"].sum() == n
    structure = spec.eigenvalues[:n]
    at_rest = frequency_domain(model).vacuum[
        0
    ]  # the structure with the air's apparent mass, by p-k's matrices
    np.testing.assert_allclose(np.sort(np.abs(structure.imag))[::2], at_rest, rtol=1e-9)
    assert np.abs(spec.eigenvalues[n:]).max() <= 1e-9 * model.frequencies.max()


def test_the_frequency_domain_methods_keep_the_modes_that_follow_the_wing():
    """p-k and k keep every mode of a small model, and of a larger one those up to 100 times the lowest
    frequency (at least 32): on Goland at N = 17 (34 modes, the top ones unresolved by the basis) the 32
    kept give the flutter point of all 34 to 1e-8."""
    from aeroflex.analysis.flutter import flutter_analysis
    from aeroflex.analysis.pk import frequency_domain_modes

    assert frequency_domain_modes(np.arange(1.0, 33.0)) == 32
    assert frequency_domain_modes(np.geomspace(1.0, 1e20, 232)) == 32  # at least 32
    assert frequency_domain_modes(np.geomspace(1.0, 1e3, 232)) == 155  # those up to 100 times the lowest
    model = Model.build(preset("goland"), 17)
    kept = flutter_analysis(model, (120.0, 150.0), method="pk")
    whole = flutter_analysis(model, (120.0, 150.0), method="pk", modes=model.size)
    assert (kept.modes, whole.modes) == (32, 34)
    assert kept.speed == pytest.approx(whole.speed, rel=1e-8)
    assert kept.to_dict()["modes"] == 32


@pytest.mark.slow
def test_a_wing_of_232_modes_runs_p_k_on_the_modes_that_matter():
    """The probe's 29-station wing on elements of order 4: 232 modes, of which p-k keeps 41 by default
    (it had carried all, for minutes), with the flutter point of 64 to 1e-8."""
    from aeroflex.analysis.flutter import flutter_analysis
    from aeroflex.spanwise import Section

    goland = preset("goland")
    l = goland.wing.l
    y = np.linspace(0.0, l, 30)
    wing = goland.replace(
        EI=Section(y, 9.77e6 * (1 - 0.5 * y / l)),
        GJ=Section(y, 0.987e6 * (1 - 0.5 * y / l)),
        rho=Section(y, 35.71 * (1 - 0.3 * y / l)),
        basis="elements",
    )
    model = Model.build(wing, 4)
    kept = flutter_analysis(model, (0.0, 400.0), method="pk")
    more = flutter_analysis(model, (0.0, 400.0), method="pk", modes=64)
    assert model.size == 232 and kept.modes == 41
    assert kept.speed == pytest.approx(more.speed, rel=1e-8)
