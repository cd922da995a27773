"""Time responses of the reduced model by the exact matrix exponential."""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg

from .model import INPUTS, OUTPUTS, Model
from .parameters import Controller, ParameterError

__all__ = ["response", "static_state", "sup_norms", "tip_effort", "peak_effort"]


def response(
    model: Model,
    x0: np.ndarray,
    times: np.ndarray,
    *,
    airspeed: float | None = None,
    closed_loop: bool = True,
    controller: Controller | None = None,
) -> control.TimeResponseData:
    """Free response from `x0` at ``t = times[0]`` at airspeed U (m/s, default U_ref).

    The step map e^{AΔt} is computed once, so every sample is exact up to round-off.

    Parameters
    ----------
    model : Model
    x0 : ndarray, shape (2n,)
        Initial state in energy coordinates.
    times : ndarray, shape (T,)
        Uniformly spaced times, s.
    airspeed : float, optional
    closed_loop : bool
        Close the paper's PD law (with `controller` or the model's); open loop: no tip loads.
    controller : Controller, optional

    Returns
    -------
    control.TimeResponseData
        ``.states`` (2n, T); ``.outputs`` the tip measurements ``omega_tip, phi_tip, omega_t_tip,
        phi_t_tip`` (m, rad, m/s, rad/s); ``.inputs`` the tip loads ``L_tip, M_tip`` the law applies
        (N, N·m; zero in open loop).
    """
    times = np.asarray(times, dtype=float)
    steps = np.diff(times)
    if times.ndim != 1 or times.size < 1 or (steps.size and not np.allclose(steps, steps[0], rtol=1e-9)):
        raise ParameterError("times: need a 1-D, uniformly spaced array")
    ctrl = controller or model.parameters.controller
    a = model.state_matrix(airspeed, controller=ctrl, closed_loop=closed_loop)
    step = scipy.linalg.expm(a * steps[0]) if steps.size else np.eye(a.shape[0])
    states = np.empty((times.size, a.shape[0]))
    states[0] = x0
    for k in range(1, times.size):
        states[k] = step @ states[k - 1]
    effort = tip_effort(model, states, ctrl) if closed_loop else np.zeros((2, times.size))
    return control.TimeResponseData(
        times,
        model.output_matrix @ states.T,
        states.T,
        effort,
        output_labels=list(OUTPUTS),
        state_labels=model.state_names(),
        input_labels=list(INPUTS),
        title=f"Free response, {'closed' if closed_loop else 'open'} loop",
        sysname=f"wing_{model.parameters.name}",
    )


def static_state(model: Model, tip_force: float, tip_moment: float, *, airspeed: float = 0.0) -> np.ndarray:
    """State at rest under a static tip force (N) and moment (N·m), without controller.

    This is the deflection the model takes under those loads, so released at t = 0 it lies in the
    domain of the operator; with ``airspeed = 0`` it is the in-vacuo static deflection.
    """
    n = model.size
    a = model.state_matrix(airspeed, closed_loop=False)
    if model.lag_size and airspeed:
        raise ParameterError("static_state with lag states: only in still air (airspeed = 0)")
    stiffness = -a[n : 2 * n, :n]  # v̇ = −K̃ w + b u at rest
    w = np.linalg.solve(stiffness, model.state_input_matrix[n : 2 * n] @ np.array([tip_force, tip_moment]))
    state = np.zeros(model.state_size)
    state[:n] = w
    return state


def sup_norms(model: Model, states: np.ndarray, points: int = 201) -> dict[str, np.ndarray]:
    """``‖ω‖∞`` (m), ``‖ω_y‖∞`` (rad) and ``‖φ‖∞`` (rad) over the span for each state (rows)."""
    y = np.linspace(0.0, model.parameters.wing.l, points)
    bending, twist = model.fields(states, y)
    slope, _ = model.fields(states, y, 1)
    return {
        "omega": np.abs(bending).max(axis=-1),
        "omega_y": np.abs(slope).max(axis=-1),
        "phi": np.abs(twist).max(axis=-1),
    }


def tip_effort(model: Model, states: np.ndarray, controller: Controller | None = None) -> np.ndarray:
    """The paper's control law along states (rows): ``[L_tip, M_tip] = −K y``, shape (2, T), N and N·m."""
    return -(model.feedback_gain(controller) @ model.output_matrix @ np.asarray(states).T)


def peak_effort(
    model: Model,
    x0: np.ndarray,
    times: np.ndarray,
    controller: Controller | None = None,
    *,
    airspeed: float | None = None,
) -> np.ndarray:
    """Peak ``|L_tip|`` (N) and ``|M_tip|`` (N·m) of the closed-loop response from `x0` over `times`
    at airspeed U (m/s, default U_ref)."""
    return np.abs(response(model, x0, times, airspeed=airspeed, controller=controller).inputs).max(axis=1)
