"""The paper's tip laws flown through flaps: the static allocation of the tip force and moment to flap
commands, the closed loop through the servos, and its flutter speed (docs/flaps.md)."""

from __future__ import annotations

import math

import control
import numpy as np
import scipy.optimize

from ..aero.flaps import flap_loads
from ..core.errors import ParameterError
from ..loads.plant import GUST_INPUT, closed_loop_blocks, tip_law
from ..model import INPUTS, Model
from ..parameters import Controller
from ..spanwise import along_span
from .plant import command_name, flap_plant, flaps_of

__all__ = ["allocation", "flap_loop", "loop_abscissa", "loop_flutter_speed"]


def allocation(model: Model, airspeed: float, flaps=None) -> np.ndarray:
    """The static allocation, shape (F, 2): flap commands (rad) per unit tip force L_tip (N) and tip
    moment M_tip (N·m) at airspeed U (m/s). Each flap's steady lift and moment about the elastic axis
    (its root shear and torque at dynamic pressure q, thin-aerofoil derivatives) make the 2 × F
    effectiveness G; the allocation is the least-squares inverse of G with the moment row divided by
    the mean chord, so that one flap meets force and moment in the same measure."""
    p = model.parameters
    flaps = flaps_of(model, flaps)
    q = 0.5 * p.aero.air_density * airspeed**2
    options = dict(chord=p.aero.chord, elastic_axis=p.aero.elastic_axis, stations=model.assembly.breakpoints)
    root = np.array(
        [flap_loads(model.assembly.root, flap, **options) for flap in flaps]
    ).T  # shear, moment, torque
    effectiveness = q * root[[0, 2]]
    if not q > 0 or not np.abs(effectiveness).max() > 0:
        raise ParameterError(f"airspeed = {airspeed:g} m/s: the flaps make no load to allocate")
    chord = float(np.mean(along_span(p.aero.chord, p.stations)))
    scale = np.diag([1.0, 1.0 / chord])
    return np.linalg.pinv(scale @ effectiveness) @ scale


def flap_loop(
    model: Model,
    airspeed: float | None = None,
    *,
    controller: Controller | control.StateSpace | None = None,
    flaps=None,
    servos=None,
) -> control.StateSpace:
    """The wing under a tip law ``u = −C(s) y`` (the paper's PD law of a `Controller`, default the
    parameter set's, or any controller on the tip measurements) flown through the flaps: the commands
    are `allocation` times u, through each flap's servo. Inputs ``w_gust`` and each ``<name>_command``
    (added to the law's, rad); the outputs are `flap_plant`'s, the law's demand ``L_tip_demand``,
    ``M_tip_demand`` and the command each servo receives, ``<name>_command``."""
    airspeed = model.parameters.airspeed(airspeed)
    flaps = flaps_of(model, flaps)
    plant = flap_plant(model, airspeed, flaps=flaps, servos=servos)
    law = tip_law(model, controller)
    count = len(flaps)
    a, b, c, d = plant.A, plant.B, plant.C, plant.D
    mix = allocation(model, airspeed, flaps)  # the tip demand u -> the commands
    commands = b[:, 3:] @ mix
    measured = c[:4]  # the tip measurements, without feedthrough
    a_loop = closed_loop_blocks(a, commands, measured, law)
    effort = np.hstack([-law.D @ measured, -law.C])  # u = −(C_c x_c + D_c y)
    inputs = np.hstack([b[:, 2:3], b[:, 3:]])
    b_loop = np.vstack([inputs, np.zeros((law.nstates, 1 + count))])
    through = d[:, 3:] @ mix
    c_plant = np.hstack([c, np.zeros((c.shape[0], law.nstates))]) + through @ effort
    d_loop = np.vstack([np.hstack([d[:, 2:3], d[:, 3:]]), np.zeros((2, 1 + count))])
    sent = np.hstack([np.zeros((count, 1)), np.eye(count)])  # the command: the law's and the added one
    return control.ss(
        a_loop,
        b_loop,
        np.vstack([c_plant, effort, mix @ effort]),
        np.vstack([d_loop, sent]),
        inputs=[GUST_INPUT, *(command_name(f) for f in flaps)],
        outputs=[
            *plant.output_labels,
            *(f"{name}_demand" for name in INPUTS),
            *(command_name(f) for f in flaps),
        ],
        states=[*plant.state_labels, *(f"controller[{i}]" for i in range(law.nstates))],
        name=model.system_name("flap_loop"),
    )


def loop_abscissa(model: Model, airspeed: float, **options) -> float:
    """The spectral abscissa of `flap_loop` at airspeed U (1/s)."""
    return float(np.linalg.eigvals(flap_loop(model, airspeed, **options).A).real.max())


def loop_flutter_speed(
    model: Model, speed_range: tuple[float, float], *, points: int = 41, **options
) -> float | None:
    """The lowest airspeed in `speed_range` (m/s, from a positive one: the allocation grows as 1/q) where
    `flap_loop` loses stability, by a scan of the spectral abscissa on `points` airspeeds and Brent's
    method to 1e-6 m/s; None if it stays stable, NaN if it is unstable at the lowest."""
    lo, hi = speed_range
    speeds = np.linspace(max(lo, 1e-3 * hi), hi, points)
    values = [loop_abscissa(model, u, **options) for u in speeds]
    for i in range(1, len(speeds)):
        if values[i - 1] < 0 <= values[i]:
            return scipy.optimize.brentq(
                lambda u: loop_abscissa(model, u, **options), speeds[i - 1], speeds[i], xtol=1e-6
            )
    return None if values[0] < 0 else math.nan
