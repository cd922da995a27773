"""Margins against independent frequency-response computations."""

from __future__ import annotations

import warnings

import control
import numpy as np
import pytest

from aeroflex import DEFAULT_ORDER, Model, preset
from aeroflex.analysis.locus import loop
from aeroflex.analysis.margins import MARGIN_COLUMNS, loop_margins, margins_table


def dense_reference(a, b, c):
    """python-control's own margins on a dense frequency response from its own state-space evaluation."""
    omega = np.geomspace(1e-2, 1e4, 20_000)
    response = control.ss(a, b, c, 0).frequency_response(omega)
    return control.stability_margins(control.frd(response.complex.ravel(), omega))


@pytest.mark.parametrize(
    ("order", "vary", "k_scale"),
    [
        (DEFAULT_ORDER, "k1", 1.0),
        *(
            pytest.param(order, vary, k_scale, marks=pytest.mark.slow)
            for order in (DEFAULT_ORDER, 2 * DEFAULT_ORDER)
            for vary in ("k1", "k2")
            for k_scale in (1.0, 20.0)
            if (order, vary, k_scale) != (DEFAULT_ORDER, "k1", 1.0)
        ),
    ],
)
def test_margins_agree_with_a_dense_frequency_grid(paper, order, vary, k_scale):
    model = Model.build(paper, order)
    a, b, c, design = loop(model, vary)
    ours = loop_margins(a, b, k_scale * design * c)
    ref = dense_reference(a, b, k_scale * design * c)
    for mine, theirs in zip([ours[0], ours[1], ours[3], ours[4]], [ref[0], ref[1], ref[3], ref[4]]):
        if np.isinf(theirs) or np.isnan(theirs):
            assert np.isinf(mine) == np.isinf(theirs) and np.isnan(mine) == np.isnan(theirs)
        else:
            assert mine == pytest.approx(theirs, rel=1e-5)


def test_margins_agree_with_the_polynomial_route_at_low_order(paper):
    """At N = 3 python-control's polynomial route still works; at 8 it raises LinAlgError."""
    model = Model.build(paper, 3)
    a, b, c, design = loop(model, "k1")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        poly = control.stability_margins(control.ss(a, b, design * c, 0))
    ours = loop_margins(a, b, design * c)
    assert ours[1] == pytest.approx(poly[1], rel=1e-9) and ours[4] == pytest.approx(poly[4], rel=1e-9)
    assert np.isinf(ours[0]) and np.isinf(poly[0])


def test_gain_margin_of_a_loop_with_a_phase_crossover():
    """L(s) = 8 / (s + 1)³: phase −180° at ω = √3 where |L| = 1, so the gain margin is exactly 1."""
    sys = control.ss(control.tf([8.0], [1.0, 3.0, 3.0, 1.0]))
    gm, pm, sm, wpc, wgc, wms = loop_margins(sys.A, sys.B, sys.C, np.geomspace(1e-2, 1e2, 2000))
    assert wpc == pytest.approx(np.sqrt(3.0), rel=1e-10) and gm == pytest.approx(1.0, rel=1e-10)
    assert wgc == pytest.approx(np.sqrt(3.0), rel=1e-8) and pm == pytest.approx(0.0, abs=1e-6)


def test_margins_table_columns_and_values(paper):
    model = Model.build(paper, 6)
    table = margins_table(model, [0.0, model.parameters.aero.U_ref])
    assert list(table.columns) == MARGIN_COLUMNS
    assert table["airspeed"].tolist() == [0.0, 240.0]
    assert table["stable"].all()
    # the twist loop never reaches |L| = 1: no crossover, infinite margins stay inf, frequencies NaN
    assert np.isinf(table["M_phase_margin_deg"]).all() and table["M_wcg"].isna().all()
    spec = np.linalg.eigvals(model.state_matrix())
    assert table.loc[1, "spectral_abscissa"] == pytest.approx(spec.real.max(), rel=1e-12)


def test_disk_margin_is_below_each_single_loop_disk_margin(paper):
    """Perturbing both loops at once cannot leave more margin than perturbing one alone.
    The single-loop balanced disk margin is 1 / max |S − 1/2| with S = 1/(1 + L)."""
    model = Model.build(paper, 6)
    dm = margins_table(model, [model.parameters.aero.U_ref])["disk_margin"].iloc[0]
    omega = np.geomspace(1e-2, 1e4, 20000)
    for vary in ("k1", "k2"):
        a, b, c, design = loop(model, vary)
        response = control.ss(a, b, design * c, 0).frequency_response(omega).complex.ravel()
        single = 1.0 / np.max(np.abs(1.0 / (1.0 + response) - 0.5))
        assert dm <= single * (1 + 1e-6)


def test_disk_margin_is_undefined_for_an_unstable_loop(goland):
    # the Goland wing without controller diverges beyond 276 m/s
    table = margins_table(Model.build(goland, 6), [100.0, 300.0])
    assert table["stable"].tolist() == [True, False]
    assert np.isfinite(table.loc[0, "disk_margin"]) and np.isnan(table.loc[1, "disk_margin"])


@pytest.mark.parametrize(("method", "modes"), [("hinf", 3), pytest.param("lqg", 2, marks=pytest.mark.slow)])
def test_disk_margin_is_refined_to_a_dense_search(method, modes):
    """The refined disk margin against the minimum over 4001 points spread across the bracket of the
    worst grid frequency: equal to 1e-6 relative, and never above the coarse grid's minimum."""
    import control

    from aeroflex.analysis.margins import disk_margin, frequency_grid
    from aeroflex.design.synthesis import design

    d = design(Model.build(preset("paper")), method, modes=modes)
    loop = control.series(Model.build(preset("paper"), 8).plant(240.0), d.controller)
    grid = frequency_grid(loop.A, 500)
    margin, where = disk_margin(loop, grid)
    coarse = control.disk_margins(loop, grid, returnall=True)[0]
    i = int(np.argmin(np.abs(grid - where)))
    dense = np.linspace(grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)], 4001)
    reference = control.disk_margins(loop, dense, returnall=True)[0].min()
    assert margin <= coarse.min()
    assert margin == pytest.approx(reference, rel=1e-6)


def test_the_frequency_response_in_blocks_is_the_one_in_a_stack(monkeypatch):
    import aeroflex.analysis.margins as margins

    rng = np.random.default_rng(3)
    a = rng.standard_normal((12, 12)) - 6 * np.eye(12)
    b, c = rng.standard_normal((12, 2)), rng.standard_normal((3, 12))
    omega = np.geomspace(0.1, 100.0, 50).reshape(5, 10)
    whole = margins.state_space_response(a, b, c, omega)
    monkeypatch.setattr(margins, "RESPONSE_BLOCK_BYTES", 16 * 12 * 12 * 7)  # blocks of 7 frequencies
    np.testing.assert_array_equal(margins.state_space_response(a, b, c, omega), whole)
    assert whole.shape == (5, 10, 3, 2)
    direct = c @ np.linalg.solve(1j * omega[2, 3] * np.eye(12) - a, b)
    np.testing.assert_allclose(whole[2, 3], direct, rtol=1e-12)


def test_the_modal_response_meets_direct_solves_or_gives_way_to_them():
    """`response_function` in the eigenvector basis of A, against direct solves on a grid it did not
    check; a nearly defective A (a Jordan block perturbed at 1e-14), whose eigenvectors cannot carry
    the response, falls back to the solves themselves."""
    import aeroflex.analysis.margins as margins

    rng = np.random.default_rng(5)
    a = rng.standard_normal((20, 20)) - 8 * np.eye(20)
    b, c = rng.standard_normal((20, 2)), rng.standard_normal((3, 20))
    omega = np.geomspace(0.05, 500.0, 301)
    found = margins.response_function(a, b, c, (0.01, 1000.0))(omega)
    np.testing.assert_allclose(found, margins.state_space_response(a, b, c, omega), rtol=1e-9, atol=0)
    jordan = -np.eye(12) + np.diag(np.ones(11), 1)
    jordan[-1, 0] = 1e-14
    b, c = np.ones((12, 1)), np.ones((1, 12))
    transfer = margins.response_function(jordan, b, c, (0.01, 100.0))
    assert transfer.func is margins.state_space_response
    np.testing.assert_array_equal(transfer(omega), margins.state_space_response(jordan, b, c, omega))
