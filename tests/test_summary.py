"""NASTRAN's flutter summary for every method: the crossing interpolated between the sweep's velocities
against the refined flutter point and against an exact line, KFREQ by its definition, the three methods
on one wing."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import run, strict

from aeroflex import Model, preset
from aeroflex.analysis.flutter import flutter_analysis
from aeroflex.analysis.pk import k_flutter, pk_flutter
from aeroflex.analysis.summary import FlutterSummary, flutter_summary


@pytest.fixture(scope="module")
def goland():
    return Model.build(preset("goland"), 6)


def test_a_straight_damping_line_crosses_where_it_is_zero():
    velocity = np.linspace(0.0, 200.0, 9)[:, None]
    g = 0.01 * (velocity - 130.0)  # zero at 130, between two points
    roots = 40.0 * (g / 2 + 1j)
    found = FlutterSummary("pk", ("torsion 1",), velocity, roots, 0.5).crossings()
    assert len(found) == 1
    (c,) = found
    assert c["velocity"] == pytest.approx(130.0, rel=1e-14) and c["slope"] == pytest.approx(0.01, rel=1e-12)
    assert c["direction"] == "unstable" and c["kfreq"] == pytest.approx(40.0 * 0.5 / 130.0, rel=1e-14)


def test_the_p_k_summary_crosses_at_the_refined_flutter_point(goland):
    result = pk_flutter(goland, (0.0, 300.0))
    summary = flutter_summary(goland, result)
    (c,) = [c for c in summary.crossings() if c["direction"] == "unstable"]
    assert c["mode"] == result.mode and c["velocity"] == pytest.approx(result.speed, rel=1e-3)
    # linear between velocities 5 % apart, where the torsion frequency falls fast: 0.2 %
    assert 2 * np.pi * c["frequency_hz"] == pytest.approx(result.frequency, rel=5e-3)
    table = summary.to_pandas()
    b = preset("goland").aero.reference_semichord
    np.testing.assert_allclose(table["kfreq"] * table["velocity"] / b, np.abs(table["imag"]), rtol=1e-12)
    np.testing.assert_allclose(table["damping_g"], 2 * table["real"] / np.abs(table["imag"]), rtol=1e-12)


def test_the_three_methods_cross_together(goland):
    speeds = {}
    for result in (
        pk_flutter(goland, (0.0, 300.0)),
        k_flutter(goland, (0.0, 300.0)),
        flutter_analysis(goland, (0.0, 300.0), closed_loop=False),
    ):
        summary = flutter_summary(goland, result)
        first = min(
            (c for c in summary.crossings() if c["direction"] == "unstable"), key=lambda c: c["velocity"]
        )
        assert first["mode"] == "torsion 1", summary.method
        speeds[summary.method] = first["velocity"]
    assert speeds["k"] == pytest.approx(speeds["pk"], rel=1e-3)  # both exact C(k)
    assert speeds["state-space"] == pytest.approx(speeds["pk"], rel=5e-3)  # R. T. Jones' lags: +0.28 %


def test_the_command_prints_and_writes_the_summary(capsys):
    base = ["flutter", "--preset", "goland", "--order", "6", "--summary", "--quiet", "--speed-range", "0:300"]
    status, out, err = run(capsys, *base, "--method", "pk")
    assert status == 0, err
    assert "FLUTTER SUMMARY, PK METHOD, POINT = 1: bending 1" in out and "torsion 1: unstable at 136.9" in out
    status, out, err = run(capsys, *base, "--json")
    data = strict(out)["summary"]
    assert data["method"] == "state-space" and data["crossings"][0]["mode"] == "torsion 1"
    assert {"velocity", "kfreq", "damping_g", "frequency_hz", "real", "imag"} == set(
        data["modes"][0]["points"][0]
    )
    status, out, err = run(capsys, *base, "--k1-grid", "0:1:2", "--k2-grid", "0:1:2")
    assert status == 2 and "--summary does not apply to a (k1, k2) grid" in err
