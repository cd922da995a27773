"""Flutter through the flaps under the doublet lattice: the p-k method on the loop whose forces, the
flaps' too, are tabulated over k (docs/flaps.md, "The lattice's flap in p-k").

At an airspeed U and a reduced frequency k the wing's and the flaps' forces ``½ρU² Q(k)`` are split as
NASTRAN's PK method splits them: the real part a stiffness, the imaginary part over ω = kU/b a
damping. With the flaps' servos and the law (the paper's by static allocation, or any controller on the
tip measurements) the loop is then one real state matrix A(U, k), whose eigenvalues the p-k iteration
of `aeroflex.analysis.pk` follows, ``k = |Im p| b/U``. On the imaginary axis, where flutter lies, the split is
exact: the flutter point is the one of the tabulated forces.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property

import control
import numpy as np

from ..aero.rational import tabulated
from ..analysis.pk import PkResult, TabulatedAerodynamics, lattice_aerodynamics, pk_flutter
from ..core.errors import ParameterError
from ..model import Model
from ..parameters import Controller
from .allocation import allocation_from, steady_root
from .lattice_loads import lattice_table
from .plant import as_built, flaps_of
from .servo import kinematics, servo_blocks
from .stability import law_name

__all__ = ["LatticeLoop", "lattice_loop", "lattice_flutter", "free_flaps"]


@dataclass(frozen=True, eq=False)
class LatticeLoop(TabulatedAerodynamics):
    """`TabulatedAerodynamics` of the wing with its flaps, servos and law: `roots` are the eigenvalues of
    the loop's state matrix at (U, k).

    Extra attributes: ``flap_table`` (K_f, n, F) complex, the flaps' modal forces per unit dynamic
    pressure and radian at ``flap_frequencies`` (K_f,); ``tip`` (2, n), the tip deflection and twist of
    the modal coordinates; ``servos``, the servo blocks; ``model``, ``flaps`` and ``law``, what closes
    the loop (a `Controller` through `allocation`, or a controller on the commands); ``root``, the flaps'
    steady root loads per unit dynamic pressure (`steady_root`).
    """

    flap_frequencies: np.ndarray
    flap_table: np.ndarray
    tip: np.ndarray
    servos: tuple
    model: Model
    flaps: tuple
    law: Controller | control.StateSpace | None
    root: np.ndarray

    def describe(self) -> dict:
        """The lattice's description with the ``flaps``, the ``law`` and ``closed_loop``."""
        return super().describe() | {
            "flaps": [f.name for f in self.flaps],
            "law": law_name(self.model, self.law),
            "closed_loop": True,
        }

    @cached_property
    def _flap_forces(self):
        """The flaps' table read as the wing's is (`interpolation`)."""
        return tabulated(self.flap_frequencies, self.flap_table, self.interpolation, self.breaks)

    def _controller(self, airspeed: float) -> control.StateSpace:
        """The law from the tip measurements to the commands, ``commands = −C(s) y``; the last airspeed's
        kept, as the p-k iteration asks at one airspeed for many k."""
        law = self.law
        if isinstance(law, control.StateSpace):
            return law
        last = self.__dict__.get("_law_at")
        if last is None or last[0] != airspeed:
            gain = allocation_from(
                self.model, self.root, airspeed, self.air_density
            ) @ self.model.feedback_gain(law)
            last = (
                airspeed,
                control.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((gain.shape[0], 0)), gain),
            )
            self.__dict__["_law_at"] = last
        return last[1]

    def read(self, k: float) -> dict[str, np.ndarray]:
        """The wing's table (``wing``) and the flaps' (``flaps``, n × F) at the reduced frequency k."""
        return {"wing": self.force_at(k), "flaps": self._flap_forces(k)}

    def tables(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """The wing's and the flaps' tables, as `read` reads them."""
        return super().tables() | {"flaps": (self.flap_frequencies, self.flap_table)}

    def state_matrix_from(self, airspeed: float, k: float, tables: dict[str, np.ndarray]) -> np.ndarray:
        """The loop's real state matrix at airspeed U (m/s) and reduced frequency k with the tables given
        (`read`'s): modal z and ż, each servo's state, the controller's."""
        n, q = self.stiffness.shape[0], 0.5 * self.air_density * airspeed**2
        scale = self.semichord / (max(k, 1e-9) * airspeed)  # 1/ω: the imaginary part over ω is a damping
        wing, flaps = tables["wing"], tables["flaps"]
        law = self._controller(airspeed)
        sizes = [s.nstates for s in self.servos]
        m = 2 * n + sum(sizes) + law.nstates
        a = np.zeros((m, m))
        v = slice(n, 2 * n)
        a[:n, v] = np.eye(n)
        a[v, :n] = -self.stiffness + q * wing.real
        a[v, v] = -self.structural_damping + q * scale * wing.imag
        measured = np.zeros((4, m))
        measured[:2, :n], measured[2:, v] = self.tip, self.tip
        commands = np.zeros((len(self.servos), m))  # −(C_c x_c + D_c y) on the state
        c0 = 2 * n + sum(sizes)
        commands[:, c0:] = -law.C
        commands -= law.D @ measured
        a[c0:, :] += law.B @ measured
        a[c0:, c0:] += law.A
        start = 2 * n
        for j, (servo, size) in enumerate(zip(self.servos, sizes)):
            block = slice(start, start + size)
            deflection, rate, _, _ = kinematics(servo)
            a[block, block] += servo.A
            a[block] += np.outer(servo.B[:, 0], commands[j])
            a[v, block] += q * (
                np.outer(flaps[:, j].real, deflection) + scale * np.outer(flaps[:, j].imag, rate)
            )
            start += size
        return a


def lattice_loop(
    model: Model,
    *,
    controller: Controller | control.StateSpace | None = None,
    flaps=None,
    servos=None,
    modes: int | None = None,
    progress: bool = False,
) -> LatticeLoop:
    """The frequency-domain loop of a doublet-lattice `model` through its flaps (the rotations of their
    panels, `aeroflex.aero.dlm.flap_forces`) and servos under `controller` (default the parameter set's
    PD law by static allocation, from the vortex lattice's steady flap loads). The flaps' forces are
    tabulated up to the k the grid resolves and held beyond it."""
    p = model.parameters
    if not p.aero.doublet_lattice:
        raise ParameterError(
            f"aerodynamics = {p.aero.aerodynamics!r}: the lattice's loop needs aerodynamics = 'dlm' (with Theodorsen's "
            "strips the loop through flaps is a state space: aeroflex.actuation.stability.loop_stability)"
        )
    flaps = flaps_of(model, flaps)
    blocks = tuple(servo_blocks(flaps, servos))
    wing = lattice_aerodynamics(model, model.force_table(progress=progress), modes)
    turned = lattice_table(model, flaps)
    phi = model.modes[:, : wing.stiffness.shape[0]]
    return LatticeLoop(
        **{name: getattr(wing, name) for name in wing.__dataclass_fields__},
        flap_frequencies=turned.reduced_frequencies,
        flap_table=np.einsum("ai,kaf->kif", phi, turned.on_wing),
        tip=model._raw["tip"].T @ phi,
        servos=blocks,
        model=model,
        flaps=flaps,
        law=controller,
        root=steady_root(model, flaps),
    )


def lattice_flutter(
    model: Model,
    speed_range: tuple[float, float],
    *,
    controller: Controller | control.StateSpace | None = None,
    flaps=None,
    servos=None,
    modes: int = 4,
    progress: bool = False,
) -> PkResult:
    """`pk_flutter` of `lattice_loop`: the lowest flutter speed (m/s) of the law through the flaps under
    the doublet lattice, its `modes` lowest structural modes followed."""
    loop = lattice_loop(model, controller=controller, flaps=flaps, servos=servos, progress=progress)
    return pk_flutter(loop, speed_range, modes=modes, progress=progress)


def free_flaps(model: Model, aero: TabulatedAerodynamics, names: tuple[str, ...]) -> TabulatedAerodynamics:
    """`aero`, the doublet-lattice forces of `model` (its wing's table, or its `LatticeLoop`), with the
    flaps `names` free: massless, without hinge stiffness or servo, each floats where the aerodynamic
    moment on its hinge vanishes (docs/flaps.md, "A free flap").

    At each reduced frequency the hinge moments ``H_fq z + H_ff δ_f = 0`` give ``δ_f = −H_ff⁻¹ H_fq z``:
    the wing's forces become ``Q − Q_f H_ff⁻¹ H_fq`` and a held flap's column ``Q_h − Q_f H_ff⁻¹ H_fh``.
    Beyond the k that the lattice's flap tables resolve the floating correction is held, as the loop holds
    the flaps' forces. A loop left without a held flap is the wing's table alone (the law has nothing to
    move)."""
    given = model.parameters.aero.flaps
    flaps = aero.flaps if isinstance(aero, LatticeLoop) else as_built(model.parameters, given)
    free = [i for i, f in enumerate(flaps) if f.name in names]
    unknown = sorted(set(names) - {f.name for f in flaps})
    if unknown or not free:
        raise ParameterError(
            f"free flap = {(unknown or list(names))[0]!r}: not a flap of the parameter set "
            f"(its flaps: {', '.join(f.name for f in flaps) or 'none'})"
        )
    held = [i for i in range(len(flaps)) if i not in free]
    turned = lattice_table(model, flaps)
    n = aero.stiffness.shape[0]
    phi = model.modes[:, :n]
    on_modes = np.einsum("ai,kaf->kif", phi, turned.on_wing)
    hinge = turned.hinge[:, free]
    moment = np.concatenate([turned.hinge_motion[:, free] @ phi, hinge[:, :, held]], axis=2)
    floated = -np.linalg.solve(hinge[:, :, free], moment)  # (K_f, F_free, n + F_held): δ_f per column
    residual = np.abs(hinge[:, :, free] @ floated + moment).max()
    if not np.isfinite(residual) or residual > 1e-8 * max(np.abs(moment).max(), 1e-300):
        raise ParameterError(f"free flap = {names[0]!r}: its aerodynamic hinge moments are singular")
    extra = on_modes[:, :, free] @ floated
    ks, count = aero.reduced_frequencies, turned.reduced_frequencies.size
    if not np.array_equal(ks[:count], turned.reduced_frequencies):
        raise ParameterError("free flap: the flaps' table is not on the wing's reduced frequencies")
    held_on = extra[:, :, n:]
    extra = np.concatenate([extra[:, :, :n], np.repeat(extra[-1:, :, :n], ks.size - count, axis=0)])
    description = aero.description | {"free_flaps": [flaps[i].name for i in free]}
    wing = {name: getattr(aero, name) for name in TabulatedAerodynamics.__dataclass_fields__}
    wing |= {"forces": aero.forces + extra, "description": description}
    if not isinstance(aero, LatticeLoop) or not held:
        return TabulatedAerodynamics(**wing)
    return dataclasses.replace(
        aero,
        **wing,
        flap_table=aero.flap_table[:, :, held] + held_on,
        servos=tuple(aero.servos[i] for i in held),
        flaps=tuple(flaps[i] for i in held),
        root=aero.root[:, held],
    )
