"""Unsteady aerodynamics on the Goland wing: C(k) and its lag approximations, flutter by the p-k and
k methods and in the state space, the flutter mode, flutter suppression by the paper's PD law, and the
static effectiveness of its flaps with their reversal speeds."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from aeroflex import Model, preset
from aeroflex.aero.theodorsen import JONES, fit_lags, lag_errors
from aeroflex.analysis.flutter import boundary_map, flutter_boundary
from aeroflex.analysis.locus import airspeed_locus
from aeroflex.analysis.modes import mode_shape
from aeroflex.analysis.pk import k_flutter, pk_flutter
from aeroflex.analysis.reversal import reversal
from aeroflex.analysis.simulate import peak_effort, static_state
from aeroflex.plotting.flutter import vgf_lines
from aeroflex.reporting.page import Page
from aeroflex.spanwise import Flap

TITLE = "Unsteady aerodynamics: the Goland wing"

PUBLISHED = {"speed": 136.98, "frequency": 70.03}
"""Exact strip theory on the continuous Goland wing at 1.225 kg/m³ (m/s, rad/s)."""

SPEED_RANGE = (0.0, 300.0)
TIP_FORCE, TIP_MOMENT = 1.0e3, 5.0e2
"""Initial condition of the effort study: the wing released from its static deflection under these
tip loads (N, N·m)."""
FLAPS = (Flap("aileron", 0.75 * 6.096, 6.096, 0.25), Flap("full_span", 0.0, 6.096, 0.25))
"""The flaps of the reversal study: 25 % chord on the outer quarter of the span, and over all of it."""
EFFORT_BOUND = (TIP_FORCE, TIP_MOMENT)
"""Gains are allowed while their peak |L_tip| and |M_tip| stay below the released loads."""


def run(page: Page) -> None:
    cfg = page.config
    goland = preset("goland")
    page.config = dataclasses.replace(cfg, parameters=goland)
    model = Model.build(goland, cfg.order)
    page.text(
        "The Goland wing (cantilever, no store, no structural damping) under Theodorsen's strip theory at "
        "ρ = 1.225 kg/m³, elastic axis at a = −0.34, centre of mass 10 % chord behind it. The published "
        f"answer of exact strip theory on the continuous wing is flutter at {PUBLISHED['speed']} m/s and "
        f"{PUBLISHED['frequency']} rad/s. This page uses the Goland preset whatever the report's parameters."
    )
    _approximations(page)
    pk = _flutter_methods(page, model, cfg.quick)
    _mode_shape(page, model, pk)
    _suppression(page, model, cfg.quick)
    _reversal(page, model)


def _approximations(page: Page) -> None:
    errors = lag_errors([JONES] + [fit_lags(n) for n in (2, 4, 6, 8)])
    page.figure(
        errors.plot().figure,
        "theodorsen",
        "Error of each lag approximation against the exact Theodorsen function",
    )
    table = errors.to_pandas().rename(columns={"max_error": "max |error| on 0 ≤ k ≤ 2"})
    page.table(table, "theodorsen", "Largest error of each approximation of C(k)", floatfmt=".3g")


def _flutter_methods(page: Page, model: Model, quick: bool):
    pk = pk_flutter(model, SPEED_RANGE)
    k = k_flutter(model, SPEED_RANGE)
    jones = flutter_boundary(model, SPEED_RANGE, closed_loop=False)
    fitted = flutter_boundary(
        Model.build(model.parameters.replace(lags=6), model.order), SPEED_RANGE, closed_loop=False
    )
    rows = [
        ("p-k, exact C(k)", pk.speed, pk.frequency),
        ("k method, exact C(k)", k.speed, k.frequency),
        ("state space, Jones' 2 lags", jones.speed, jones.frequency),
        ("state space, 6 fitted lags", fitted.speed, fitted.frequency),
    ]
    table = pd.DataFrame(
        [
            {
                "method": name,
                "flutter speed (m/s)": speed,
                "frequency (rad/s)": frequency,
                "speed against published": speed / PUBLISHED["speed"] - 1,
                "frequency against published": frequency / PUBLISHED["frequency"] - 1,
            }
            for name, speed, frequency in rows
        ]
    )
    page.table(
        table,
        "flutter",
        f"Flutter speed of the Goland wing by each method (divergence: {pk.divergence:.6g} m/s)",
    )
    sweep = pk_flutter(model, (5.0, SPEED_RANGE[1]), points=30 if quick else 60)
    plot = sweep.plot()
    locus = airspeed_locus(model, (5.0, SPEED_RANGE[1]), closed_loop=False, points=21 if quick else 41)
    start = locus.values[0]
    candidates = np.flatnonzero(start.imag > 0)
    # the branch that starts nearest each of the four lowest in-vacuo frequencies (not the lags)
    branches = [candidates[np.argmin(np.abs(start[candidates].imag - f))] for f in model.frequencies[:4]]
    vgf_lines(
        plot.axes[0],
        locus.airspeed,
        locus.values[:, branches],
        ["state space (Jones' lags)", *[None] * 3],
        color="k",
        ls=":",
        lw=1.2,
    )
    plot.axes[0, 0].legend(fontsize=8)
    page.figure(
        plot.figure,
        "vgf",
        "V-g-f of the four lowest modes: p-k (solid, ★ the flutter point) and the state space with Jones' lags (dotted)",
    )
    return pk


def _mode_shape(page: Page, model: Model, pk) -> None:
    """The state-space mode at the p-k flutter speed: the branch nearest the p-k root."""
    mode = mode_shape(model, pk.speed, near=1j * pk.frequency, closed_loop=False)
    plot = mode.plot()
    plot.axes[0, 0].set_title(
        f"State-space mode at the p-k flutter speed, {pk.speed:.5g} m/s ({mode.frequency:.4g} rad/s)"
    )
    page.figure(
        plot.figure, "mode", "The flutter mode: bending and twist amplitude along the span, and their phase"
    )
    frames = 10 if page.config.quick else 40
    animation = mode.animate(frames, title="Flutter mode, one cycle (nose-up twist lifts the leading edge)")
    page.animation(animation, "mode", "The flutter mode in motion", fps=frames // 2)


def _suppression(page: Page, model: Model, quick: bool) -> None:
    n = 3 if quick else 6
    k1 = np.linspace(0.0, 3000.0, n)
    k2 = np.linspace(0.0, 3000.0, n)
    grid = boundary_map(model, k1, k2, SPEED_RANGE)
    table = grid.to_pandas()
    open_loop = flutter_boundary(model, SPEED_RANGE, closed_loop=False).speed
    ref = 0.8 * open_loop
    x0 = static_state(model, TIP_FORCE, TIP_MOMENT, airspeed=0.0)
    times = np.linspace(0.0, 2.0, 401)
    efforts = []
    for g1, g2 in zip(table["k1"], table["k2"]):
        ctrl = dataclasses.replace(model.parameters.controller, k1=g1, k2=g2)
        efforts.append(peak_effort(model, x0, times, ctrl, airspeed=ref) if (g1 or g2) else np.zeros(2))
    table = table.assign(
        peak_L_tip=[e[0] for e in efforts],
        peak_M_tip=[e[1] for e in efforts],
        speed_or_top=table["speed"].fillna(SPEED_RANGE[1]),
    )
    table = table.assign(
        within_bound=(table["peak_L_tip"] <= EFFORT_BOUND[0]) & (table["peak_M_tip"] <= EFFORT_BOUND[1])
    )
    best = table[table["within_bound"]].sort_values("speed_or_top", ascending=False).iloc[0]
    page.text(
        "## Flutter suppression by the paper's PD law\n\n"
        "The tip laws L_tip = −k1 ω_t(l), M_tip = −k2 φ_t(l) (ε = 0) on the state-space model with Jones' lags. "
        f"The effort is the peak tip load from the released static deflection under {TIP_FORCE:g} N and "
        f"{TIP_MOMENT:g} N·m at U = {ref:.4g} m/s (0.8 of the open-loop flutter speed) over 2 s; allowed are the "
        f"gains whose peaks stay below those loads. Best allowed: k1 = {best['k1']:g} N·s/m, k2 = {best['k2']:g} "
        f"N·m·s/rad, first crossing at {best['speed_or_top']:.5g} m/s ({best['kind']}), against "
        f"{open_loop:.5g} m/s without control."
    )
    page.table(
        table.drop(columns=["speed_or_top"]),
        "suppression",
        "Closed-loop flutter speed and tip effort over (k1, k2)",
    )
    plot = grid.plot(mark=(best["k1"], best["k2"]), title="Goland: closed-loop flutter speed over the gains")
    ax = plot.axes[0, 0]
    allowed = table["within_bound"].to_numpy().reshape(n, n)
    if allowed.any() and not allowed.all():
        ax.contour(k2, k1, allowed.astype(float), levels=[0.5], colors="w", linewidths=1.2)
    fig = plot.figure
    page.figure(
        fig,
        "suppression",
        "Closed-loop first crossing over (k1, k2); white line: the effort bound; ★ the best gains under it",
    )


def _reversal(page: Page, model: Model) -> None:
    results = [reversal(model, flap, SPEED_RANGE) for flap in FLAPS]
    figure = results[0].plot().figure
    results[1].plot(figure.axes[0])
    page.figure(
        figure,
        "reversal",
        "Static effectiveness of a 25 % chord flap (lift over the rigid wing's): an outboard aileron and a "
        "full-span flap, with their reversal speeds and divergence",
    )
    rows = [
        {
            "flap": r.flap.name,
            "span (m)": f"{r.flap.y1:g} to {r.flap.y2:g}",
            "C_Ldelta (1/rad)": r.flap.lift_derivative,
            "C_Mdelta, quarter chord (1/rad)": r.flap.moment_derivative,
            "reversal speed (m/s)": r.speed,
            "divergence speed (m/s)": r.divergence_speed,
        }
        for r in results
    ]
    page.table(
        pd.DataFrame(rows),
        "reversal",
        "Control reversal by steady strip theory (docs/aerodynamics.md, 'Flaps'; the full-span flap is tested "
        "against the closed form of the torsion equation)",
        floatfmt=".6g",
    )
