"""Robust flutter and gain scheduling: QMC statistics against exact means, the exact eigenvalue
derivative against finite differences and a closed form, the worst case at a box corner, schedules
that reduce to the fixed law, and the command line."""

from __future__ import annotations

import json
import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from aeroflex import Model, preset
from aeroflex.analysis.pk import pk_flutter
from aeroflex.cli import main
from aeroflex.core.errors import ParameterError
from aeroflex.design.robust import robust_flutter, sensitivities, worst_case
from aeroflex.design.scheduling import Schedule, first_crossing, fixed_schedule, lqr_schedule, pd_schedule
from aeroflex.design.uncertainty import DEFAULT_UNCERTAINTY, Uncertain, qmc_samples, uncertainty_from


def test_qmc_mean_of_a_linear_function_is_exact_to_the_qmc_error():
    uncertain = (Uncertain("a", "uniform", 2.0, 0.5), Uncertain("b", "normal", -1.0, 0.3))
    weights = np.array([3.0, -2.0])
    exact = weights @ [2.0, -1.0]
    values = qmc_samples(uncertain, 1024, 16, seed=4) @ weights  # (R, M)
    means = values.mean(axis=1)
    half = 4 * means.std(ddof=1) / math.sqrt(means.size)
    assert abs(means.mean() - exact) <= half
    assert half < 1e-2  # randomized QMC: far below the Monte Carlo error σ/√n ≈ 0.05
    assert values.std() == pytest.approx(math.hypot(3 * 0.5 / math.sqrt(3), 2 * 0.3), rel=0.02)


def test_uncertainty_tables():
    params = preset("goland")
    found = uncertainty_from(
        {
            "EI": {"distribution": "normal", "std": "5%"},
            "x_c": {"distribution": "uniform", "low": -0.2, "high": -0.16},
        },
        params,
    )
    assert found[0].scale == pytest.approx(0.05 * params.wing.EI) and found[0].nominal == params.wing.EI
    assert found[1].nominal == pytest.approx(-0.18) and found[1].box == pytest.approx((-0.2, -0.16))
    for bad, needle in [
        ({"EI": {"distribution": "lognormal", "std": 1.0}}, "distribution"),
        ({"EI": {"distribution": "normal", "std": "x%"}}, "N%"),
        ({"EI": {"distribution": "normal", "std": 0.0}}, "> 0"),
        ({"aerodynamics": {"distribution": "normal", "std": 1.0}}, "numeric"),
        ({"EI": 3.0}, "table"),
        ({}, "no parameter"),
    ]:
        with pytest.raises(ParameterError, match=needle):
            uncertainty_from(bad, params)


@pytest.fixture(scope="module")
def goland():
    return Model.build(preset("goland").replace(k1=3000.0, k2=3000.0), 6)


def test_sensitivities_match_finite_differences(goland):
    found = sensitivities(
        goland, ["EI", "GJ", "x_c", "air_density", "chord"], closed_loop=False, speed_range=(0.0, 300.0)
    )
    # the state space's flutter speed (Jones' lags): within Jones' shift of exact strip theory's p-k
    assert found.speed == pytest.approx(pk_flutter(goland, (0.0, 300.0)).speed, rel=0.005)
    table = found.to_pandas()
    assert list(table.name) == ["EI", "GJ", "x_c", "air_density", "chord"]
    assert found.to_dict()["GJ"]["exact"] == table.exact[1] and found.to_dict()["speed"] == found.speed
    for s in found:
        assert s.exact == pytest.approx(s.finite_difference, rel=1e-6), s.name


def test_divergence_sensitivity_is_the_closed_form(goland):
    """Under rate feedback the first crossing is divergence, U_D ∝ √GJ and independent of EI."""
    found = sensitivities(goland, ["GJ", "EI"], closed_loop=True, speed_range=(0.0, 300.0), check=False)
    gj, ei = found
    assert found.speed == pytest.approx(252.278, rel=1e-4)
    assert gj.relative == pytest.approx(0.5, rel=1e-8)
    assert abs(ei.relative) < 1e-10


def test_worst_case_lies_at_the_corner_the_gradients_name(goland):
    uncertain = uncertainty_from(DEFAULT_UNCERTAINTY, goland.parameters)
    worst = worst_case(goland, uncertain, closed_loop=False, speed_range=(0.0, 300.0))
    assert worst.speed < worst.nominal_speed
    found = sensitivities(
        goland, [u.name for u in uncertain], closed_loop=False, speed_range=(0.0, 300.0), check=False
    )
    for u, s in zip(uncertain, found):
        assert worst.parameters[u.name] == pytest.approx(u.box[0] if s.exact > 0 else u.box[1])
    corner = Model.build(goland.parameters.replace(**worst.parameters), goland.order)
    assert sensitivities(
        corner, ["EI"], closed_loop=False, speed_range=(0.0, 300.0), check=False
    ).speed == pytest.approx(worst.speed)


def test_robust_flutter_on_an_executor_is_the_serial_run(goland):
    uncertain = uncertainty_from(DEFAULT_UNCERTAINTY, goland.parameters)
    kwargs = dict(samples=8, replicates=2, speed_range=(0.0, 300.0))
    small = Model.build(goland.parameters, 4)
    serial = robust_flutter(small, uncertain, **kwargs)
    with ThreadPoolExecutor(2) as pool:
        parallel = robust_flutter(small, uncertain, executor=pool, chunk_size=2, **kwargs)
    np.testing.assert_array_equal(serial.open_loop_speed, parallel.open_loop_speed)
    np.testing.assert_array_equal(serial.closed_loop_speed, parallel.closed_loop_speed)
    summary = serial.summary().set_index("loop")
    assert summary.loc["open", "ci_low"] <= summary.loc["open", "mean"] <= summary.loc["open", "ci_high"]
    assert (serial.solves > 0).all()


def test_schedules_reduce_to_the_fixed_law(goland):
    fixed = fixed_schedule(goland)
    constant = Schedule(np.array([50.0, 250.0]), np.repeat(goland.feedback_gain()[None], 2, axis=0), "same")
    for u in (20.0, 120.0, 260.0):
        np.testing.assert_allclose(constant.state_matrix(goland, u), goland.state_matrix(u))
        assert fixed.abscissa(goland, u) == pytest.approx(constant.abscissa(goland, u))
    # the scheduled crossing of the fixed law is the flutter finder's: divergence at 252.28 m/s
    assert first_crossing(goland, fixed, (10.0, 300.0)) == pytest.approx(252.278, rel=1e-6)


def test_scheduled_laws_decay_at_least_as_fast_on_their_grid(goland):
    grid = np.array([50.0, 150.0, 230.0])
    pd_law, lqr_law, fixed = (
        pd_schedule(goland, grid, points=9),
        lqr_schedule(goland, grid),
        fixed_schedule(goland),
    )
    for u in grid:
        assert pd_law.abscissa(goland, u) <= fixed.abscissa(goland, u) + 1e-12
    crossing = first_crossing(goland, lqr_law, (10.0, 300.0))
    assert crossing is None or crossing > 260.0  # its twist feedback moves divergence (252.3 m/s) out


def test_cli_robust(capsys, tmp_path):
    params = tmp_path / "uncertain.toml"
    params.write_text(
        'preset = "goland"\n[controller]\nk1 = 3000.0\nk2 = 3000.0\n'
        '[uncertainty]\nGJ = { distribution = "uniform", half_width = "5%" }\n'
    )
    argv = [
        "robust",
        "--params",
        str(params),
        "--order",
        "4",
        "--samples",
        "8",
        "--replicates",
        "2",
        "--json",
        "--quiet",
    ]
    assert main([*argv, "--speed-range", "0:300"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["samples"] == 8 and [u["name"] for u in data["uncertainty"]] == ["GJ"]
    assert data["sensitivities"]["closed"]["GJ"]["relative"] == pytest.approx(0.5, rel=1e-6)
    assert set(data["worst_case"]) == {"open", "closed"}
    for bad, needle in [(["--samples", "3"], "--samples"), (["--executor", "threads"], "--executor")]:
        assert main([*argv, *bad]) == 2
        err = capsys.readouterr().err
        assert needle in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_cli_robust_on_a_dask_cluster(capsys):
    import distributed

    argv = [
        "robust",
        "--preset",
        "goland",
        "--order",
        "4",
        "--samples",
        "8",
        "--replicates",
        "2",
        "--json",
        "--quiet",
    ]
    argv += ["--speed-range", "0:300", "--open-loop"]
    assert main(argv) == 0
    serial = json.loads(capsys.readouterr().out)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address.removeprefix("tcp://")
        assert main([*argv, "--executor", f"dask://{address}"]) == 0
    assert json.loads(capsys.readouterr().out)["summary"] == serial["summary"]
    assert main([*argv, "--executor", "dask://127.0.0.1:1"]) == 2
    assert "cannot reach" in capsys.readouterr().err


def test_worst_case_holds_parameters_without_influence_at_nominal():
    """Divergence of the uniform wing depends on GJ alone (U_D ∝ √GJ): the worst case is at 0.9 GJ,
    and EI and x_c, whose gradients are round-off, stay at nominal and are named, not placed at
    whatever corner round-off points to."""
    ahead = preset("goland").replace(x_c=0.18288, I_w=8.64 - 35.71 * 0.18288**2)
    model = Model.build(ahead, 8)
    uncertain = uncertainty_from(
        {
            n: {"distribution": "uniform", "half_width": 0.1 * abs(v)}
            for n, v in (("EI", 9.77e6), ("GJ", 0.987e6), ("x_c", 0.18288))
        },
        ahead,
    )
    worst = worst_case(model, uncertain, closed_loop=False, speed_range=(0.0, 300.0))
    assert worst.no_influence == ("EI", "x_c")
    assert worst.parameters["EI"] == 9.77e6 and worst.parameters["x_c"] == 0.18288
    assert worst.parameters["GJ"] == pytest.approx(0.9 * 0.987e6, rel=1e-9)
    assert worst.speed == pytest.approx(worst.nominal_speed * math.sqrt(0.9), rel=1e-6)


def test_worst_case_and_k_method_results_follow_the_protocol(goland):
    """`to_dict` is strict-JSON-ready, `to_pandas` a table: the results the CLI prints."""
    from aeroflex.analysis.pk import k_flutter
    from aeroflex.core.io import strict_json

    uncertain = uncertainty_from({"GJ": {"distribution": "uniform", "half_width": "5%"}}, goland.parameters)
    worst = worst_case(goland, uncertain, closed_loop=False, speed_range=(0.0, 300.0))
    assert json.loads(strict_json(worst.to_dict()))["parameters"]["GJ"] == pytest.approx(
        worst.parameters["GJ"]
    )
    assert list(worst.to_pandas().columns) == ["parameter", "worst_value", "influence"]
    point = k_flutter(goland, (0.0, 300.0))
    data = json.loads(strict_json(point.to_dict()))
    assert data["kind"] == "flutter" and data["reduced_frequency"] == pytest.approx(point.reduced_frequency)
    assert point.to_pandas().loc[0, "speed"] == point.speed
