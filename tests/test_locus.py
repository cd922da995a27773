"""Root loci and branch tracking against independent eigenvalue computations."""

from __future__ import annotations

import warnings

import control
import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest
from control.pzmap import PoleZeroData

from aeroflex import DEFAULT_ORDER, Model, preset
from aeroflex.analysis.locus import airspeed_locus, gain_locus, loop
from aeroflex.analysis.tracking import track
from aeroflex.model import AffineFamily


def same_set(a, b, rtol):
    """Every value of a has a partner in b within rtol (relative to max(|value|, 1))."""
    return max(np.min(np.abs(b - x)) / max(abs(x), 1.0) for x in a) < rtol


@pytest.mark.parametrize("order", [DEFAULT_ORDER, 2 * DEFAULT_ORDER])
@pytest.mark.parametrize("vary", ["k1", "k2", "ray"])
def test_locus_points_are_closed_loop_poles_of_the_plant(paper, order, vary):
    model = Model.build(paper, order)
    data = gain_locus(model, vary)
    assert isinstance(data, PoleZeroData) and data.loci.shape == (data.gains.size, 4 * order)
    c = paper.controller
    plant = model.plant()
    for i in np.linspace(0, data.gains.size - 1, 7).astype(int):
        g = data.gains[i]
        gains = {"k1": (g, c.k2), "k2": (c.k1, g), "ray": (g * c.k1, g * c.k2)}[vary]
        law = np.array([[gains[0] * c.eps1, 0, gains[0], 0], [0, gains[1] * c.eps2, 0, gains[1]]])
        poles = control.feedback(plant, law).poles()
        assert same_set(data.loci[i], poles, 1e-8)


def test_design_point_and_open_loop_limit(paper):
    model = Model.build(paper)
    data = gain_locus(model, "k1")
    np.testing.assert_allclose(np.sort_complex(data.loci[0]), np.sort_complex(data.poles))
    # κ = 0 on the k1 locus is the loop with only the twist law closed
    only_twist = model.state_matrix(k1=0.0)
    assert same_set(data.poles, np.linalg.eigvals(only_twist), 1e-10)
    assert same_set(data.design_poles, model.closed_loop_system().poles(), 1e-10)


@pytest.mark.parametrize("vary, expected_degree", [("k1", 1), ("k2", 1), ("ray", 2)])
def test_large_gain_sends_branches_to_zeros_or_infinity(paper, vary, expected_degree):
    model = Model.build(paper)
    data = gain_locus(model, vary, gain_range=(0.0, 1e12 if vary != "ray" else 1e8))
    # relative degree one per loop: collocated rate feedback, C B != 0
    assert data.relative_degree == expected_degree
    final = data.loci[-1]
    to_zero = np.array([np.min(np.abs(data.zeros - x)) / max(abs(x), 1.0) for x in final])
    escaping = np.argsort(to_zero)[-expected_degree:]
    assert np.all(np.delete(to_zero, escaping) < 1e-3)
    # high-gain asymptotes of relative degree one: λ ≈ −κ · eig(C B)
    b, c = data.sys.B, data.sys.C
    expected = np.sort(-np.linalg.eigvals(c @ b).real)
    np.testing.assert_allclose(np.sort(final[escaping].real) / data.gains[-1], expected, rtol=1e-2)


def test_python_control_polynomial_route_agrees_at_low_order(paper):
    """At N = 2 (8 states) python-control's polynomial root locus is still accurate."""
    model = Model.build(paper, 2)
    data = gain_locus(model, "k1")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reference = control.root_locus_map(data.sys, data.gains[::10])
    for ours, theirs in zip(data.loci[::10], reference.loci):
        assert same_set(ours, theirs, 1e-7)


def test_locus_data_plots_with_python_control(paper):
    data = gain_locus(Model.build(paper, 4), "k2")
    plot = data.plot()
    assert plot.figure is not None


def test_tracking_keeps_branches_through_a_crossing():
    """Two oscillators whose frequencies cross at s = 1 (ω1 = 1 + s, ω2 = 2), damped differently:
    sorting by frequency would swap them there, eigenvector continuity must not."""
    d = np.diag([0.01, 0.05])
    z, i = np.zeros((2, 2)), np.eye(2)
    coupling = 1e-7 * np.array([[0.0, 1.0], [1.0, 0.0]])
    fam = AffineFamily(
        a0=np.block([[z, i], [-(np.diag([1.0, 4.0]) + coupling), -d]]),
        a1=np.block([[z, z], [-np.diag([2.0, 0.0]), z]]),
        a2=np.block([[z, z], [-np.diag([1.0, 0.0]), z]]),
        U_ref=1.0,
        labels=("slow", "fast"),
    )
    branches = track(fam.at, np.linspace(0.0, 2.0, 9))
    start = branches.values[0]
    first = int(np.argmin(np.abs(start - (-0.005 + 1j * np.sqrt(1 - 0.005**2)))))
    branch = branches.values[:, first]
    # the lightly damped branch keeps its damping through the crossing and reaches ω = 3
    np.testing.assert_allclose(branch.real, -0.005 * np.ones_like(branch.real), atol=1e-6)
    assert branch.imag[-1] == pytest.approx(3.0, rel=1e-4)
    # and every branch is continuous: no eigenvalue moves faster than dω/ds = 1 allows
    steps = np.abs(np.diff(branches.values, axis=0))
    assert np.all(steps <= 1.01 * np.diff(branches.parameter)[:, None] + 1e-9)


def test_airspeed_locus_labels_and_vgf(paper, goland_qs):
    goland = goland_qs
    locus = airspeed_locus(Model.build(paper), (0.0, 4000.0), closed_loop=False)
    frame = locus.to_pandas()
    assert {"bending 1", "torsion 1"} <= set(frame["mode"])
    assert list(frame.columns) == [
        "airspeed",
        "branch",
        "mode",
        "real",
        "imag",
        "frequency",
        "frequency_hz",
        "damping_ratio",
    ]
    # the bending branch loses its damping with airspeed and crosses into flutter near 3095 m/s
    bending = frame[frame["mode"] == "bending 1"]
    assert bending["damping_ratio"].iloc[0] > 0 > bending["damping_ratio"].iloc[-1]
    g = airspeed_locus(Model.build(goland), (0.0, 100.0), closed_loop=False)
    start = g.values[0][g.relevant]
    np.testing.assert_allclose(np.sort(start.imag)[:2], Model.build(goland).frequencies[:2], rtol=1e-12)


def test_default_gain_range_without_a_controller(goland):
    """No design gain: the range ends where the loop term ‖κBC‖ is ten times the lowest frequency."""
    model = Model.build(goland, 4)
    data = gain_locus(model, "k1")
    a, b, c, design = loop(model, "k1")
    assert design == 0.0
    assert data.gains[-1] == pytest.approx(10 * model.frequencies[0] / np.linalg.norm(b @ c, 2), rel=1e-12)


def test_the_airspeed_locus_of_a_wing_with_lag_states_shows_its_modes_not_its_lags():
    """On Goland under Theodorsen (Jones' lags) the lag states' branches are told apart and left out of
    the table and the figure; the structural branches keep their own labels (each oscillating mode once),
    and the real root that the divergence takes crosses zero at the closed form 252.278 m/s."""
    model = Model.build(preset("goland"), 6)
    locus = airspeed_locus(model, (0.0, 300.0), closed_loop=False, points=31)
    assert locus.lag.sum() >= model.lag_size // 2 and {
        locus.labels[b] for b in np.flatnonzero(locus.lag)
    } == {"lag"}
    frame = locus.to_pandas()
    assert "lag" not in set(frame["mode"])
    oscillating = [label for b, label in enumerate(locus.labels) if locus.relevant[b] and "real" not in label]
    assert len(oscillating) == len(set(oscillating)) == model.size
    real = [
        b
        for b in np.flatnonzero(locus.relevant)
        if locus.values[:, b].real.max() > 0 and "real" in locus.labels[b]
    ]
    assert len(real) == 1
    branch = locus.values[:, real[0]].real
    i = int(np.flatnonzero((branch[:-1] <= 0) & (branch[1:] > 0))[0])
    assert locus.airspeed[i] <= 252.278 <= locus.airspeed[i + 1]
    vg = locus.plot().axes.flat[1]
    drawn = {line.get_label() for line in vg.get_lines()}
    assert drawn >= {"bending 1", "torsion 1", "bending 1 (real)"} and "lag" not in drawn
