"""The paper's tip laws flown through flaps: the static allocation of the tip force and moment to flap
commands, the closed loop through the servos, and its flutter speed (docs/flaps.md)."""

from __future__ import annotations

import control
import numpy as np

from ..aero.flaps import flap_loads
from ..core.errors import ParameterError
from ..loads.plant import GUST_INPUT, closed_loop_blocks, tip_law
from ..model import INPUTS, Model
from ..parameters import Controller
from ..spanwise import along_span
from .lattice_loads import lattice_table
from .plant import command_name, flap_plant, flaps_of

__all__ = ["allocation", "allocation_from", "steady_root", "flap_loop", "command_law", "command_plant"]


def allocation(model: Model, airspeed: float, flaps=None) -> np.ndarray:
    """The static allocation, shape (F, 2): flap commands (rad) per unit tip force L_tip (N) and tip
    moment M_tip (N·m) at airspeed U (m/s). Each flap's steady lift and moment about the elastic axis
    (its root shear and torque at dynamic pressure q, thin-aerofoil derivatives) make the 2 × F
    effectiveness G; the allocation is the least-squares inverse of G with the moment row divided by
    the mean chord, so that one flap meets force and moment in the same measure."""
    flaps = flaps_of(model, flaps)
    return allocation_from(model, steady_root(model, flaps), airspeed)


def allocation_from(
    model: Model, root: np.ndarray, airspeed: float, density: float | None = None
) -> np.ndarray:
    """`allocation` from the flaps' steady root loads per unit dynamic pressure (`steady_root`), in air of
    `density` (kg/m³; default the parameter set's)."""
    p = model.parameters
    rho = p.aero.air_density if density is None else density
    effectiveness = 0.5 * rho * airspeed**2 * root[[0, 2]]
    if not np.abs(effectiveness).max() > 0:
        raise ParameterError(f"airspeed = {airspeed:g} m/s: the flaps make no load to allocate")
    chord = float(np.mean(along_span(p.aero.chord, p.stations)))
    scale = np.diag([1.0, 1.0 / chord])
    return np.linalg.pinv(scale @ effectiveness) @ scale


def steady_root(model: Model, flaps) -> np.ndarray:
    """Root shear, bending moment and torque (3 × F) of the flaps' steady loads per unit dynamic pressure
    and radian: thin-aerofoil strips, or under the doublet lattice the vortex lattice's turned panels."""
    p = model.parameters
    if p.aero.doublet_lattice:
        return lattice_table(model, tuple(flaps)).on_root[0].real  # its first reduced frequency is k = 0
    options = dict(chord=p.aero.chord, elastic_axis=p.aero.elastic_axis, stations=model.assembly.breakpoints)
    return np.array([flap_loads(model.assembly.root, flap, **options) for flap in flaps]).T


def flap_loop(
    model: Model,
    airspeed: float | None = None,
    *,
    controller: Controller | control.StateSpace | None = None,
    flaps=None,
    servos=None,
) -> control.StateSpace:
    """The wing under a law ``u = −C(s) y`` on the tip measurements flown through the flaps.

    A tip law (the paper's PD law of a `Controller`, default the parameter set's, or a controller with
    outputs ``L_tip, M_tip``) reaches the servos through `allocation`; a controller whose outputs are
    the flaps' ``<name>_command`` (`aeroflex.actuation.synthesis`) drives them directly. Inputs
    ``w_gust`` and each ``<name>_command`` (added to the law's, rad); the outputs are `flap_plant`'s,
    for a tip law its demand ``L_tip_demand, M_tip_demand``, and the command each servo receives,
    ``<name>_command``."""
    airspeed = model.parameters.airspeed(airspeed)
    flaps = flaps_of(model, flaps)
    plant = flap_plant(model, airspeed, flaps=flaps, servos=servos)
    law, mix, demands = _law(model, airspeed, flaps, controller)
    count = len(flaps)
    a, b, c, d = plant.A, plant.B, plant.C, plant.D
    measured = c[:4]  # the tip measurements, without feedthrough
    a_loop = closed_loop_blocks(a, b[:, 3:] @ mix, measured, law)
    effort = np.hstack([-law.D @ measured, -law.C])  # u = −(C_c x_c + D_c y)
    inputs = np.hstack([b[:, 2:3], b[:, 3:]])
    b_loop = np.vstack([inputs, np.zeros((law.nstates, 1 + count))])
    c_plant = np.hstack([c, np.zeros((c.shape[0], law.nstates))]) + d[:, 3:] @ mix @ effort
    d_loop = np.vstack([np.hstack([d[:, 2:3], d[:, 3:]]), np.zeros((len(demands), 1 + count))])
    sent = np.hstack([np.zeros((count, 1)), np.eye(count)])  # the command: the law's and the added one
    return control.ss(
        a_loop,
        b_loop,
        np.vstack([c_plant, effort[: len(demands)], mix @ effort]),
        np.vstack([d_loop, sent]),
        inputs=[GUST_INPUT, *(command_name(f) for f in flaps)],
        outputs=[*plant.output_labels, *demands, *(command_name(f) for f in flaps)],
        states=[*plant.state_labels, *(f"controller[{i}]" for i in range(law.nstates))],
        name=model.system_name("flap_loop"),
    )


def _law(
    model: Model, airspeed: float, flaps, controller
) -> tuple[control.StateSpace, np.ndarray, list[str]]:
    """The law on the tip measurements, the matrix from its outputs to the commands, and the names of
    its demand outputs (none when it commands the flaps itself)."""
    commands = [command_name(f) for f in flaps]
    if isinstance(controller, control.StateSpace) and list(controller.output_labels) == commands:
        if controller.ninputs != 4:
            raise ParameterError(
                f"controller: takes {controller.ninputs} inputs; a law on the tip measurements takes 4"
            )
        return controller, np.eye(len(flaps)), []
    law = tip_law(model, controller)
    return law, allocation(model, airspeed, flaps), [f"{name}_demand" for name in INPUTS]


def command_law(
    model: Model, airspeed: float, flaps, controller: Controller | control.StateSpace | None = None
) -> control.StateSpace:
    """The law of `flap_loop` from the tip measurements to the flap commands, ``commands = −C(s) y``
    (a tip law through `allocation`)."""
    law, mix, _ = _law(model, airspeed, flaps_of(model, flaps), controller)
    return control.ss(law.A, law.B, mix @ law.C, mix @ law.D)


def command_plant(model: Model, airspeed: float, flaps, servos=None) -> control.StateSpace:
    """`flap_plant` from the flap commands (rad) to the tip measurements: where `flap_loop` closes."""
    plant = flap_plant(model, airspeed, flaps=flaps, servos=servos)
    return control.ss(plant.A, plant.B[:, 3:], plant.C[:4], plant.D[:4, 3:])
