"""The gust input and the load outputs of the wing (docs/loads.md).

A vertical gust w_g (m/s, up), uniform along the span, adds to the downwash. Under Theodorsen's strip
theory its circulatory lift grows by Küssner's function: two scalar lag states
``ν̇ᵢ = (U/b)(−δᵢ νᵢ + Gᵢ w_g)`` feed the strip load ``U · g Σ νᵢ`` (g: `StripMatrices.gust`); under the
paper's coefficient law the gust is an angle of attack w_g / U that acts at once.

The loads are named outputs: the root bending moment, shear and torque, the tip deflection and
twist. The root loads come by one of two routes:

* ``force-summation`` (default): the weak form tested with the rigid motions the clamped basis
  leaves out (v = 1, v = y, u = 1), i.e. the aerodynamic and tip loads minus the inertial ones,
  summed over the span;
* ``mode-displacement``: the internal loads of the deflected shape, ``EI(ω_yy + η_ω ω_tyy)(0)``,
  ``−EI(ω_yyy + η_ω ω_tyyy)(0)`` and ``GJ(φ_y + η_φ φ_ty)(0)``.

The two agree as the order N grows (tests/test_loads.py measures it).
"""

from __future__ import annotations

import control
import numpy as np

from ..aero.theodorsen import KUSSNER, sears, theodorsen
from ..model import INPUTS, OUTPUTS, Model, tested_matrices
from ..parameters import Controller, ParameterError

__all__ = [
    "LOADS",
    "OUTPUT_COLUMNS",
    "MIN_GUST_SPEED_RATIO",
    "gust_airspeed",
    "ROUTES",
    "GUST_INPUT",
    "gust_plant",
    "gust_loop",
    "gust_lag_size",
    "exact_gust_response",
    "tip_law",
    "closed_loop_blocks",
]

GUST_INPUT = "w_gust"
LOADS = ("root_bending_moment", "root_shear", "root_torque", "tip_deflection", "tip_twist")
"""Load outputs: N·m, N, N·m, m, rad."""
ROUTES = ("force-summation", "mode-displacement")
OUTPUT_COLUMNS = (*LOADS, *INPUTS)
"""The outputs of a gust response: the loads, then the tip effort of the law."""


def gust_lag_size(model: Model) -> int:
    """Küssner lag states of the gust: two for Theodorsen's loads, none for the coefficient law."""
    return KUSSNER.count if model.parameters.aero.unsteady else 0


def _check_route(route: str) -> str:
    if route not in ROUTES:
        raise ParameterError(f"route = {route!r}: must be one of {', '.join(ROUTES)}")
    return route


MIN_GUST_SPEED_RATIO = 1e-6
"""Slowest airspeed of a gust analysis, in U_ref: below it the gust's time scales (2H/U, L/U) leave
floating point against the wing's."""


def gust_airspeed(model: Model, airspeed: float | None) -> float:
    """The airspeed (m/s; None: U_ref) of a gust analysis, checked: from `MIN_GUST_SPEED_RATIO`
    U_ref to the model's largest airspeed."""
    u_ref = model.parameters.aero.U_ref
    airspeed = model.parameters.airspeed(airspeed)
    if not airspeed >= MIN_GUST_SPEED_RATIO * u_ref:
        raise ParameterError(
            f"airspeed = {airspeed:g} m/s: a gust needs an airspeed of at least {MIN_GUST_SPEED_RATIO:g} U_ref "
            f"= {MIN_GUST_SPEED_RATIO * u_ref:g} m/s"
        )
    return airspeed


def _dynamics(model: Model, airspeed: float) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` of the open loop with the gust: state ``[x; ν]``, inputs ``L_tip, M_tip, w_gust``."""
    n, m, g = model.size, model.state_size, gust_lag_size(model)
    a = np.zeros((m + g, m + g))
    b = np.zeros((m + g, 3))
    a[:m, :m] = model.state_matrix(airspeed, closed_loop=False)
    b[:m, :2] = model.state_input_matrix
    v = slice(n, 2 * n)
    if g:
        strip = model.strip
        rate = airspeed / strip.semichord
        a[v, m:] = airspeed * (model.inertia_inverse @ model.modes.T @ strip.gust)[:, None]
        a[m:, m:] = -rate * np.diag(KUSSNER.poles)
        b[m:, 2] = rate * KUSSNER.gains
    else:
        b[v, 2] = model.speed_ratio(airspeed) * (model.modes.T @ model._raw["gust"])
    return a, b


def _force_summation(
    model: Model, airspeed: float, a: np.ndarray, b: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``(C, D)`` of root shear, bending moment and torque: the weak form tested with the rigid
    motions, in the order of `LOADS` (bending moment, shear, torque)."""
    n, m, params = model.size, model.state_size, model.parameters
    root = tested_matrices(params, model.assembly, model.assembly.root)
    total = m + gust_lag_size(model)
    to_q = np.zeros((2 * model.order, total))  # q from the state
    to_q[:, :n] = model.modes / model.frequencies[None, :]
    to_qdot = np.zeros((2 * model.order, total))
    to_qdot[:, n : 2 * n] = model.modes
    c = np.zeros((3, total))
    d = np.zeros((3, 3))
    d[:, :2] = root["tip"]
    inertia = root["mass"]
    if model.strip is None:
        s = model.speed_ratio(airspeed)
        c += s**2 * root["aero_stiffness"] @ to_q + s * root["aero_damping"] @ to_qdot
        d[:, 2] = s * root["gust"]
    else:
        strip, lag = model.strip_on(model.assembly.root), model.lag
        inertia = inertia + strip.mass
        downwash = strip.rate @ to_qdot + airspeed * strip.displacement @ to_q
        c += -airspeed * strip.damping @ to_qdot + airspeed * lag.c_inf * strip.circulation @ downwash
        size = 2 * model.order
        for i in range(lag.count):
            c[:, 2 * n + i * size : 2 * n + (i + 1) * size] += airspeed * strip.circulation
        c[:, m:] += airspeed * strip.gust[:, None]
    # inertial loads: −M q̈ with q̈ = Φ v̇ from the velocity rows of the dynamics
    acceleration = model.modes @ a[n : 2 * n]
    c -= inertia @ acceleration
    d -= inertia @ model.modes @ b[n : 2 * n]
    order = [1, 0, 2]  # tests v = 1 (shear), v = y (moment), u = 1 (torque) -> LOADS order
    return c[order], d[order]


def _mode_displacement(model: Model) -> np.ndarray:
    """Rows C of root bending moment, shear and torque from the deflected shape at the root."""
    n, w, basis = model.size, model.parameters.wing, model.assembly.basis
    root = np.zeros(1)
    curvature, shear, slope = basis.bending(root, 2)[0], basis.bending(root, 3)[0], basis.twist(root, 1)[0]
    zero = np.zeros(model.order)
    raw = np.array([w.EI * np.r_[curvature, zero], -w.EI * np.r_[shear, zero], w.GJ * np.r_[zero, slope]])
    rate = raw * np.array([w.eta_w, w.eta_w, w.eta_phi])[:, None]
    c = np.zeros((3, model.state_size + gust_lag_size(model)))
    c[:, :n] = raw @ model.modes / model.frequencies[None, :]
    c[:, n : 2 * n] = rate @ model.modes
    return c


def gust_plant(
    model: Model, airspeed: float | None = None, *, route: str = "force-summation"
) -> control.StateSpace:
    """The open-loop wing at airspeed U (m/s, default U_ref) with the gust input and the loads.

    Inputs ``L_tip, M_tip`` (N, N·m) and ``w_gust`` (m/s, up); outputs the tip measurements
    (`aeroflex.model.OUTPUTS`) then `LOADS`. The state is the model's, then the Küssner lag states
    ``gust1, gust2`` (Theodorsen's loads only).

    Parameters
    ----------
    model : Model
    airspeed : float, optional
        Must be positive: a gust is met by flying into it.
    route : {"force-summation", "mode-displacement"}
        How the root loads are computed (module docstring).
    """
    _check_route(route)
    airspeed = gust_airspeed(model, airspeed)
    a, b = _dynamics(model, airspeed)
    n, m = model.size, model.state_size
    measured = np.zeros((4, a.shape[0]))
    measured[:, :m] = model.output_matrix
    tip = np.zeros((2, a.shape[0]))
    tip[:, :n] = model.displacement_map
    if route == "force-summation":
        root_c, root_d = _force_summation(model, airspeed, a, b)
    else:
        root_c, root_d = _mode_displacement(model), np.zeros((3, 3))
    c = np.vstack([measured, root_c, tip])
    d = np.vstack([np.zeros((4, 3)), root_d, np.zeros((2, 3))])
    states = model.state_names() + [f"gust{i + 1}" for i in range(gust_lag_size(model))]
    return control.ss(
        a,
        b,
        c,
        d,
        inputs=[*INPUTS, GUST_INPUT],
        outputs=[*OUTPUTS, *LOADS],
        states=states,
        name=model.system_name("gust"),
    )


def tip_law(
    model: Model, controller: Controller | control.StateSpace | None = None, closed_loop: bool = True
) -> control.StateSpace:
    """The tip law ``u = −C(s) y`` as a state space: a given controller, or the static PD gain of a
    `Controller` (default the parameter set's; zero in open loop)."""
    if isinstance(controller, control.StateSpace):
        return controller
    gain = model.feedback_gain(controller) if closed_loop else np.zeros((2, 4))
    return control.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), gain)


def closed_loop_blocks(a: np.ndarray, b: np.ndarray, c: np.ndarray, law: control.StateSpace) -> np.ndarray:
    """``[[A − B D_c C, −B C_c], [B_c C, A_c]]``: the plant ``ẋ = A x + B u``, ``y = C x`` under the law
    ``u = −C(s) y``; plant states, then the law's."""
    ac, bc, cc, dc = law.A, law.B, law.C, law.D
    return np.block([[a - b @ dc @ c, -b @ cc], [bc @ c, ac]])


def gust_loop(
    model: Model,
    airspeed: float | None = None,
    *,
    controller: Controller | control.StateSpace | None = None,
    closed_loop: bool = True,
    route: str = "force-summation",
) -> control.StateSpace:
    """The wing under a tip law (or open loop) from the gust to the loads and the effort.

    The law is the paper's PD law (a `Controller`, default the parameter set's) or any controller
    ``u = −C(s) y`` from the tip measurements (a `control.StateSpace`, e.g. an
    `aeroflex.design.synthesis.Design`'s). Input ``w_gust`` (m/s); outputs `LOADS` then ``L_tip, M_tip``, the
    tip loads the law applies (zero in open loop). Equal to ``control.feedback`` of `gust_plant` with
    the controller, formed directly; the state is the plant's, then the controller's.
    """
    plant = gust_plant(model, airspeed, route=route)
    law = tip_law(model, controller, closed_loop)
    ac, cc, dc = law.A, law.C, law.D
    names = [f"controller[{i}]" for i in range(law.nstates)]
    a, b, c, d = plant.A, plant.B, plant.C, plant.D
    measured = c[:4]  # y = C_m x (no feedthrough); u = −(C_c x_c + D_c y)
    effort = np.hstack([-dc @ measured, -cc])
    a_cl = closed_loop_blocks(a, b[:, :2], measured, law)
    b_cl = np.vstack([b[:, 2:], np.zeros((ac.shape[0], 1))])
    c_loads = np.hstack([c[4:], np.zeros((c.shape[0] - 4, ac.shape[0]))]) + d[4:, :2] @ effort
    loop = "closed" if closed_loop else "open"
    return control.ss(
        a_cl,
        b_cl,
        np.vstack([c_loads, effort]),
        np.vstack([d[4:, 2:], np.zeros((2, 1))]),
        inputs=[GUST_INPUT],
        outputs=[*LOADS, *INPUTS],
        states=list(plant.state_labels) + names,
        name=model.system_name(f"gust_{loop}_loop"),
    )


def exact_gust_response(
    model: Model,
    airspeed: float,
    omega,
    *,
    controller: Controller | control.StateSpace | None = None,
    closed_loop: bool = True,
) -> np.ndarray:
    """Frequency response from the gust to `LOADS` and the effort with the exact unsteady
    aerodynamics: Theodorsen's C(k) on the motion and Sears' function on the gust (referred to the
    leading edge, ``S(k) e^{−ik}``), k = ωb/U; root loads by force summation.

    Per frequency, in the in-vacuo modal coordinates z (q = Φ z, all the model's modes),
    ``[−ω²(I + Φᵀ M_a Φ) + iω Φᵀ(D_kv + U D_nc − U C R S_v)Φ + Ω² − U² C ΦᵀR S_d Φ + Φᵀ B Γ(ω)] z
    = U S e^{−ik} Φᵀ g w_g``, with Γ the law ``u = −C(iω)[y; iω y]`` at the tip. For the coefficient
    law (no wake memory) this is the state-space response itself.

    Parameters
    ----------
    model : Model
    airspeed : float
        m/s, > 0.
    omega : array_like, shape (F,)
        rad/s, ≥ 0.

    Returns
    -------
    ndarray of complex, shape (F, 7)
        Per m/s of gust: `LOADS`, then ``L_tip, M_tip``.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if model.strip is None:
        loop = gust_loop(model, airspeed, controller=controller, closed_loop=closed_loop)
        return loop.frequency_response(omega, squeeze=False).complex[:, 0, :].T

    airspeed = gust_airspeed(model, airspeed)
    strip, root = model.strip, model.strip_on(model.assembly.root)
    phi, tip = model.modes, model._raw["tip"]
    k = omega * strip.semichord / airspeed
    c, gust = theodorsen(k), sears(k) * np.exp(-1j * k)
    s = 1j * omega[:, None, None]
    downwash = s * strip.rate + airspeed * strip.displacement  # w_q = (iω S_v + U S_d) q
    forces = (
        -s * (model._raw["kelvin_voigt"] + airspeed * strip.damping)
        + airspeed * c[:, None, None] * strip.circulation @ downwash
    )
    dynamic = s**2 * (model._raw["mass"] + strip.mass) + model._raw["stiffness"] - forces  # Z(ω) on q
    response = tip_law(model, controller, closed_loop).frequency_response(omega, squeeze=False)
    law = np.moveaxis(response.complex, -1, 0)  # C(iω), (F, 2, 4)
    measure = np.concatenate([np.broadcast_to(tip.T, (omega.size, 2, tip.shape[0])), s * tip.T], axis=1)
    feedback = law @ measure  # u = −Γ q
    dynamic = dynamic + tip @ feedback
    rhs = airspeed * gust[:, None] * strip.gust[None, :]
    modal = np.linalg.solve(phi.T @ dynamic @ phi, (phi.T @ rhs[..., None]))  # (F, n, 1)
    q = (phi @ modal)[..., 0]
    u = -(feedback @ q[..., None])[..., 0]
    root_tests = tested_matrices(model.parameters, model.assembly, model.assembly.root)
    inertia = root_tests["mass"] + root.mass
    root_downwash = (downwash @ q[..., None])[..., 0]
    loads = (
        -(s[..., 0] ** 2) * (q @ inertia.T)
        - airspeed * (s[..., 0] * q) @ root.damping.T
        + airspeed * c[:, None] * (root_downwash @ root.circulation.T)
        + airspeed * gust[:, None] * root.gust[None, :]
        + u @ root_tests["tip"].T
    )
    tips = q @ tip
    return np.hstack([loads[:, [1, 0, 2]], tips, u])
