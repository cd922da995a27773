"""The doublet lattice's flap loads in the state space: Roger's fit of the forces of the flaps' panel
rotations (`aeroflex.aero.dlm.flap_forces`) with the wing's lag roots (docs/flaps.md, "The lattice's
flap in the plant").

Each fitted table ``Q(p̄) ≈ A₀ + p̄ A₁ + p̄² A₂ + Σ p̄/(p̄ + βᵢ) Aᵢ`` acts as the wing's does
(`aeroflex.aero.rational`): ``½ρ[U² A₀ δ + U b A₁ δ̇ + b² A₂ δ̈ + U² Σ Aᵢ xᵢ]`` with a lag state per flap
and root, ``ẋᵢ = δ̇ − (U/b) βᵢ xᵢ``. The hinge moment takes the wing's motion through the fit of its
hinge forces (its q̈ from the velocity rows, its lags the wing's own lag states) and the gust through
the gust fit's lag states.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial

import numpy as np

from ..aero.dlm import FlapForces, flap_forces, lattice_of, resolved_frequency
from ..aero.rational import RationalForces, roger_fit
from ..loads.plant import coefficient_rows, gust_lag_size
from ..model import Model

__all__ = ["lattice_table", "LatticeFits", "lattice_fits", "lattice_loads"]


@dataclass(frozen=True, eq=False)
class LatticeFits:
    """Roger's fits of the flaps' lattice forces (per unit dynamic pressure): ``wing`` (2N, F) and
    ``root`` (3, F) of the flaps' rotations, the hinge moments of the wing's motion ``hinge_motion``
    (F, 2N), of the rotations ``hinge`` (F, F) and of the gust ``hinge_gust`` (F,), the last with the
    gust fit's roots and without p̄ terms."""

    wing: RationalForces
    root: RationalForces
    hinge_motion: RationalForces
    hinge: RationalForces
    hinge_gust: RationalForces

    @property
    def count(self) -> int:
        """Lag states per flap."""
        return self.wing.count


@lru_cache(maxsize=8)
def lattice_table(model: Model, flaps: tuple) -> FlapForces:
    """The flaps' lattice forces (`aeroflex.aero.dlm.flap_forces`) on the reduced frequencies of the
    wing's table (`Model.force_table`) that the grid resolves, at least four: the wing's table goes on
    with strips above them. Kept per model and flaps, for the fits, the p-k loop and the allocation."""
    p = model.parameters
    grid, b = lattice_of(p), p.aero.reference_semichord
    ks = model.wing_forces.reduced_frequencies
    ks = ks[ks <= max(resolved_frequency(grid, b), ks[3])]
    basis, axis = model.assembly.basis, p.aero.elastic_axis
    return flap_forces(grid, basis, axis, flaps, ks, mach=p.aero.mach, semichord=b)


@lru_cache(maxsize=8)
def lattice_fits(model: Model, flaps: tuple) -> LatticeFits:
    """The fits of `lattice_table` with the wing's lag roots (the flaps' asymptote from the highest
    resolved reduced frequencies); kept per model and flaps, since they do not depend on the airspeed (a
    sweep builds its plants from them)."""
    turned = lattice_table(model, flaps)
    ks = turned.reduced_frequencies
    fit = partial(roger_fit, ks, poles=model.rational.poles)
    return LatticeFits(
        fit(turned.on_wing),
        fit(turned.on_root),
        fit(turned.hinge_motion),
        fit(turned.hinge),
        roger_fit(ks, turned.hinge_gust, poles=model.gust_rational.poles, polynomial=False),
    )


def _terms(fit: RationalForces, motions, lag_start, airspeed: float, model: Model, size: int, inputs: int):
    """Rows ``(on the state, on the inputs)`` of ``½ρ[U² A₀ δ + U b A₁ δ̇ + b² A₂ δ̈ + U² Σ Aᵢ xᵢ]`` summed
    over the flaps (the fit's columns)."""
    half, u, b = 0.5 * model.parameters.aero.air_density, airspeed, model.semichord
    rows = fit.constant.shape[0]
    state, feed = np.zeros((rows, size)), np.zeros((rows, inputs))
    for f, motion in enumerate(motions):
        state += half * u**2 * np.outer(fit.constant[:, f], motion["deflection"])
        state += half * u * b * np.outer(fit.rate[:, f], motion["rate"])
        state += half * b**2 * np.outer(fit.acceleration[:, f], motion["acceleration"])
        feed += half * b**2 * np.outer(fit.acceleration[:, f], motion["acceleration_input"])
        for i, matrix in enumerate(fit.lags):
            state[:, lag_start[f] + i] += half * u**2 * matrix[:, f]
    return state, feed


def lattice_loads(model: Model, airspeed: float, layout, motions, fits: LatticeFits, a) -> tuple[list, list]:
    """The flaps' loads as `aeroflex.actuation.plant` takes them: one ``(wing, root)`` pair of load rows
    for all flaps, and per flap ``(motion, hinge)``; writes the flaps' lag dynamics into ``a``."""
    rate = airspeed / model.semichord
    for f, motion in enumerate(motions):
        for i, pole in enumerate(fits.wing.poles):
            state = layout.lag_start[f] + i
            a[state] = motion["rate"]
            a[state, state] -= rate * pole
    size, inputs = a.shape[0], layout.inputs
    terms = partial(_terms, motions=motions, lag_start=layout.lag_start, airspeed=airspeed, model=model)
    forces = [(terms(fits.wing, size=size, inputs=inputs), terms(fits.root, size=size, inputs=inputs))]
    own = terms(fits.hinge, size=size, inputs=inputs)
    hinges = [(m, partial(_hinge, model, airspeed, fits, f, own)) for f, m in enumerate(motions)]
    return forces, hinges


def _hinge(
    model: Model, airspeed: float, fits: LatticeFits, f: int, own, a, b
) -> tuple[np.ndarray, np.ndarray]:
    """Flap f's hinge-moment row on the state and the inputs, from the finished dynamics ``(a, b)``."""
    half, u, bb = 0.5 * model.parameters.aero.air_density, airspeed, model.semichord
    n, m, size = model.size, model.state_size, 2 * model.basis_size
    to_q, to_qdot = coefficient_rows(model, a.shape[0])
    motion = fits.hinge_motion
    row = half * (u**2 * motion.constant[f] @ to_q + u * bb * motion.rate[f] @ to_qdot)
    row += half * bb**2 * motion.acceleration[f] @ model.modes @ a[n : 2 * n]
    feed = half * bb**2 * motion.acceleration[f] @ model.modes @ b[n : 2 * n]
    for i, matrix in enumerate(motion.lags):
        row[2 * n + i * size : 2 * n + (i + 1) * size] += half * u**2 * matrix[f]
    gust = fits.hinge_gust
    row[m : m + gust_lag_size(model)] += half * u**2 * gust.lags[:, f]
    feed[2] += half * u * (gust.constant[f] + gust.lags[:, f].sum())
    return row + own[0][f], feed + own[1][f]
