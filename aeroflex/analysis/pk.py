"""Flutter in the frequency domain with the exact Theodorsen function: the p-k and k methods.

Both work on the modal second-order form of the Theodorsen model (docs/aerodynamics.md):

    [p² (I + M̃_a) + p (D̃ + U D̃_nc − U C(k) R̃ S̃_v) + (Ω² − U² C(k) R̃ S̃_d)] z = 0,   k = ω b / U.

**p-k** (as NASTRAN's SOL 145 users know it): at each airspeed and for each mode, guess k, solve the
quadratic eigenproblem with the aerodynamic matrix at that k, take the root followed, set
k = Im(p) b / U, repeat to convergence. Modes are followed across airspeeds from the in-vacuo ones,
each iteration started from the root extrapolated from the previous airspeeds, and converged to a
tolerance matched to the requested accuracy. Flutter is where a mode's damping g = 2 Re p / Im p
crosses zero; it is refined by Brent's method on Re p(U) to `rtol` relative, each p-k iteration
started from the root of the nearest airspeed already solved. Divergence (a real root through zero, k = 0, C = 1) is the closed-form airspeed
where Ω² − U² R̃S̃_d becomes singular.

**k method**: harmonic motion p = iω with artificial structural damping g, one linear eigenproblem
per k: ``λ = (1 + i g)/ω²`` are the eigenvalues of Ω⁻²[(I + M̃_a) − i(b/k)(D̃_nc − C R̃S̃_v) +
(b/k)² C R̃S̃_d]``, U = ω b / k. Its damping g is physical only where it crosses zero (there it is the
flutter point); elsewhere it is the damping one would have to add, not the wing's. Structural
(Kelvin–Voigt) damping is left out of the k method.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pandas as pd
from control import ControlPlot
from scipy.optimize import brentq

from ..aero.dlm import DLM_REDUCED_FREQUENCIES, WingForces, doublet_lattice
from ..aero.rational import interpolate
from ..aero.theodorsen import theodorsen
from ..core.errors import NumericalError, ParameterError
from ..core.limits import check_integer
from ..core.parallel import ExecutorSpec
from ..core.progress import progress_bar
from ..core.results import Result
from ..model import Model
from ..parameters import check_range, check_speed_range
from ..plotting.flutter import pk_plot

__all__ = [
    "FrequencyDomainModel",
    "ModalAerodynamics",
    "modal_aerodynamics",
    "TabulatedAerodynamics",
    "tabulated_aerodynamics",
    "dlm_aerodynamics",
    "lattice_aerodynamics",
    "pk_sweep",
    "pk_flutter",
    "k_sweep",
    "k_flutter",
    "PkResult",
    "KFlutter",
]


@dataclass(frozen=True, eq=False)
class FrequencyDomainModel:
    """What the p-k and k methods solve on: the modal structure of one wing and its aerodynamic forces in
    the frequency domain. `ModalAerodynamics` (Theodorsen's strip theory) and `TabulatedAerodynamics`
    (forces tabulated over k, as the doublet lattice gives them) say what the forces are."""

    mass: np.ndarray
    structural_damping: np.ndarray
    stiffness: np.ndarray
    semichord: float
    labels: tuple[str, ...]

    def quadratic(self, airspeed: float, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, D, K)`` of the quadratic eigenproblem at airspeed U (m/s) and reduced frequency k."""
        raise NotImplementedError

    def k_matrix(self, k: float) -> np.ndarray:
        """The k method's matrix A(k) at k > 0: ``Ω²(1 + i g) z = ω² A(k) z``."""
        raise NotImplementedError

    def describe(self) -> dict:
        """What the aerodynamic forces are, for a result's JSON (``aerodynamics`` and its settings)."""
        raise NotImplementedError

    def divergence_speed(self) -> float:
        """Lowest airspeed (m/s) where the static stiffness with the aerodynamic forces is singular."""
        raise NotImplementedError

    def roots(self, airspeed: float, k: float) -> np.ndarray:
        """The 2n roots p (1/s) of the quadratic eigenproblem."""
        m, d, stiff = self.quadratic(airspeed, k)
        n = m.shape[0]
        inverse = np.linalg.inv(m)
        companion = np.block([[np.zeros((n, n)), np.eye(n)], [-inverse @ stiff, -inverse @ d]])
        return np.linalg.eigvals(companion)

    @cached_property
    def divergence(self) -> float:
        """`divergence_speed`: one eigenvalue solve, kept."""
        return self.divergence_speed()

    def _static_root(self, forces: np.ndarray) -> float | None:
        """The largest positive real eigenvalue of ``Ω⁻² forces`` (real part): where Ω² − c·forces is first
        singular as the scale c grows, at c = 1/λ; None if no such eigenvalue."""
        values = np.linalg.eigvals(np.linalg.solve(self.stiffness, forces.real))
        positive = values.real[(values.real > 0) & (np.abs(values.imag) <= 1e-9 * np.abs(values))]
        return float(positive.max()) if positive.size else None


@dataclass(frozen=True, eq=False)
class ModalAerodynamics(FrequencyDomainModel):
    """The modal matrices of the frequency-domain Theodorsen model of one `Model`."""

    damping: np.ndarray
    circulation_rate: np.ndarray
    circulation_displacement: np.ndarray

    def quadratic(self, airspeed: float, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, D, K)`` of the quadratic eigenproblem at airspeed U (m/s) and reduced frequency k."""
        c = complex(theodorsen(k))
        u = airspeed
        d = self.structural_damping + u * self.damping - u * c * self.circulation_rate
        stiff = self.stiffness - u**2 * c * self.circulation_displacement
        return self.mass, d, stiff

    def describe(self) -> dict:
        """``{"aerodynamics": "theodorsen"}``."""
        return {"aerodynamics": "theodorsen"}

    def k_matrix(self, k: float) -> np.ndarray:
        """``A = (I + M̃_a) − i(b/k)(D̃_nc − C R̃S̃_v) + (b/k)² C R̃S̃_d``."""
        c, b = complex(theodorsen(k)), self.semichord
        return (
            self.mass
            - 1j * (b / k) * (self.damping - c * self.circulation_rate)
            + (b / k) ** 2 * c * (self.circulation_displacement)
        )

    def divergence_speed(self) -> float:
        """Lowest airspeed (m/s) where Ω² − U² R̃S̃_d is singular (inf if none)."""
        root = self._static_root(self.circulation_displacement)
        return math.inf if root is None else 1.0 / math.sqrt(root)


@dataclass(frozen=True, eq=False)
class TabulatedAerodynamics(FrequencyDomainModel):
    """Modal matrices with the aerodynamic forces tabulated over reduced frequency, as NASTRAN's SOL 145
    takes them: ``[p² I + p D̃ + (Ω² − ½ρU² Q(k))] z = 0``, Q(k) interpolated linearly in k between
    the tabulated values (the forces of the last k beyond it).

    Extra attributes: ``reduced_frequencies`` (K,), ``forces`` (K, n, n) complex per unit dynamic
    pressure, ``air_density`` (kg/m³), ``description`` (what the forces are, for `describe`).
    """

    reduced_frequencies: np.ndarray
    forces: np.ndarray
    air_density: float
    description: dict

    def describe(self) -> dict:
        """`description`, with the ``reduced_frequencies`` list."""
        return self.description | {"reduced_frequencies": self.reduced_frequencies.tolist()}

    def force_at(self, k: float) -> np.ndarray:
        """Q at the reduced frequency k, interpolated linearly between the tabulated ones."""
        return interpolate(self.reduced_frequencies, self.forces, k)

    def quadratic(self, airspeed: float, k: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, D, K)`` of the quadratic eigenproblem at airspeed U (m/s) and reduced frequency k."""
        q = 0.5 * self.air_density * airspeed**2
        return self.mass, self.structural_damping, self.stiffness - q * self.force_at(k)

    def k_matrix(self, k: float) -> np.ndarray:
        """``A = I + ½ρ (b/k)² Q(k)``: the aerodynamic forces at U = ωb/k."""
        return self.mass + 0.5 * self.air_density * (self.semichord / k) ** 2 * self.force_at(k)

    def divergence_speed(self) -> float:
        """Lowest airspeed (m/s) where Ω² − ½ρU² Re Q(0) is singular (inf if none)."""
        root = self._static_root(self.forces[0])
        return math.inf if root is None else math.sqrt(2.0 / (self.air_density * root))


def tabulated_aerodynamics(
    model: Model,
    reduced_frequencies,
    forces: np.ndarray,
    *,
    modes: int | None = None,
    description: dict | None = None,
) -> TabulatedAerodynamics:
    """The modal p-k matrices of the model's structure with generalized aerodynamic forces `forces`
    (K, 2N, 2N) on its Galerkin coefficients per unit dynamic pressure, tabulated at ascending reduced
    frequencies k = ωb/U (b the model's semichord)."""
    ks = np.asarray(reduced_frequencies, dtype=float)
    if ks.ndim != 1 or ks.size < 2 or np.any(np.diff(ks) <= 0) or ks[0] < 0:
        raise ParameterError(f"reduced_frequencies = {ks.tolist()}: need two or more, ascending from >= 0")
    keep = slice(0, model.size if modes is None else modes)
    phi = model.modes[:, keep]
    omega = model.frequencies[keep]
    aero = model.parameters.aero
    return TabulatedAerodynamics(
        mass=np.eye(omega.size),
        structural_damping=model.structural_damping[keep, keep],
        stiffness=np.diag(omega**2),
        semichord=aero.reference_semichord,
        labels=model.mode_labels[keep],
        reduced_frequencies=ks,
        forces=np.einsum("ai,kab,bj->kij", phi, np.asarray(forces), phi),
        air_density=aero.air_density,
        description=description or {"aerodynamics": "tabulated"},
    )


def dlm_aerodynamics(
    model: Model,
    *,
    mach: float | None = None,
    chordwise: int | None = None,
    spanwise: int | None = None,
    reduced_frequencies=DLM_REDUCED_FREQUENCIES,
    modes: int | None = None,
    cache: bool = True,
    executor: ExecutorSpec = None,
    progress: bool = False,
) -> TabulatedAerodynamics:
    """The modal p-k matrices of the model's structure under doublet-lattice aerodynamics (panelaero,
    `aeroflex.aero.dlm.doublet_lattice`): the Mach number and `chordwise` × `spanwise` panels per half of
    its parameter set unless given, the forces tabulated at `reduced_frequencies`; the panel matrices
    are cached on disk and built on `executor` (docs/aerodynamics.md)."""
    forces = doublet_lattice(
        model.parameters,
        model.assembly,
        reduced_frequencies,
        mach=mach,
        chordwise=chordwise,
        spanwise=spanwise,
        cache=cache,
        executor=executor,
        progress=progress,
    )
    return lattice_aerodynamics(model, forces, modes)


def lattice_aerodynamics(model: Model, forces: WingForces, modes: int | None = None) -> TabulatedAerodynamics:
    """`tabulated_aerodynamics` of doublet-lattice `forces`, described by their settings."""
    return tabulated_aerodynamics(
        model, forces.reduced_frequencies, forces.motion, modes=modes, description=forces.description
    )


def modal_aerodynamics(model: Model, modes: int | None = None) -> ModalAerodynamics:
    """The frequency-domain matrices of a Theodorsen `model` on its `modes` lowest in-vacuo modes."""
    aero = model.parameters.aero
    if not aero.unsteady:
        raise ParameterError(
            f"aerodynamics = {aero.aerodynamics!r}: the p-k and k methods need Theodorsen strip theory "
            "(--set aerodynamics=theodorsen)"
        )
    strip = model.strip
    keep = slice(0, model.size if modes is None else modes)
    phi = model.modes[:, keep]
    omega = model.frequencies[keep]
    n = omega.size
    return ModalAerodynamics(
        mass=np.eye(n) + phi.T @ strip.mass @ phi,
        structural_damping=model.structural_damping[keep, keep],
        stiffness=np.diag(omega**2),
        damping=phi.T @ strip.damping @ phi,
        circulation_rate=phi.T @ strip.circulation @ strip.rate @ phi,
        circulation_displacement=phi.T @ strip.circulation @ strip.displacement @ phi,
        semichord=strip.semichord,
        labels=model.mode_labels[keep],
    )


MAX_PK_ITERATIONS = 100
"""Most p-k iterations for one root; a root that does not converge in them is an error."""


def _pk_root(aero: FrequencyDomainModel, airspeed: float, guess: complex, tol: float) -> tuple[complex, int]:
    """The p-k iteration from a guessed root: the converged root (successive roots within `tol`
    relative) and the eigenvalue solves used, one per root update. The reduced frequency follows
    the fixed point ``k = |Im p(k)| b / U``, accelerated by the secant step on its residual (the plain
    iteration crawls where the fixed point's rate is near one, for modes near divergence)."""
    p = guess
    scale = aero.semichord / airspeed if airspeed > 0 else 0.0
    k = abs(p.imag) * scale
    previous: tuple[float, float] | None = None
    for solves in range(1, MAX_PK_ITERATIONS + 1):
        roots = aero.roots(airspeed, k)
        roots = roots[roots.imag >= 0] if p.imag >= 0 else roots
        new = complex(roots[np.argmin(np.abs(roots - p))])
        if abs(new - p) <= tol * max(abs(new), 1.0):
            return new, solves
        residual = abs(new.imag) * scale - k
        step = residual
        if previous is not None and residual != previous[1]:
            step = -residual * (k - previous[0]) / (residual - previous[1])
        previous = (k, residual)
        k, p = max(k + step, 0.0), new
    raise NumericalError(
        f"p-k iteration at {airspeed:.6g} m/s: the root near {guess:.4g} 1/s did not converge in "
        f"{MAX_PK_ITERATIONS} iterations"
    )


def _extrapolate(speeds: np.ndarray, roots: np.ndarray, airspeed: float) -> np.ndarray:
    """Start roots at `airspeed`: the polynomial through the last (up to three) airspeeds' roots."""
    count = min(len(speeds), 3)
    if count == 1:
        return roots[-1]
    x = np.asarray(speeds[-count:])
    weights = np.ones((count, 1))
    for i in range(count):
        for j in range(count):
            if i != j:
                weights[i] *= (airspeed - x[j]) / (x[i] - x[j])
    return (weights * np.asarray(roots[-count:])).sum(axis=0)


@dataclass(frozen=True, eq=False)
class PkResult(Result):
    """Modes followed by the p-k method against airspeed, and the flutter point.

    Attributes
    ----------
    airspeed : ndarray, shape (m,)
    roots : ndarray of complex, shape (m, modes)
        The root p of each mode, 1/s.
    labels : tuple of str
    speed, frequency : float or None
        Lowest flutter airspeed (m/s) and frequency (rad/s) in range.
    mode : str or None
    divergence : float
        Divergence speed, m/s (inf if none).
    solves : int
        Eigenvalue problems solved in all: the p-k iterations and the divergence solve.
    iterations : int
        p-k iterations (root updates) in all, each one quadratic eigenvalue solve.
    method : str
    speed_range : (float, float)
        The range searched, m/s (the sweep starts just above a zero lower end, where p-k has no
        aerodynamics).
    """

    airspeed: np.ndarray
    roots: np.ndarray
    labels: tuple[str, ...]
    speed: float | None
    frequency: float | None
    mode: str | None
    divergence: float
    solves: int
    iterations: int
    method: str
    speed_range: tuple[float, float]
    aerodynamics: dict = dataclasses.field(default_factory=lambda: {"aerodynamics": "theodorsen"})

    @property
    def damping(self) -> np.ndarray:
        """g = 2 Re p / Im p of each mode at each airspeed."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return 2 * self.roots.real / self.roots.imag

    def to_dict(self) -> dict:
        """``speed, frequency, kind`` (flutter, or None without a point), ``mode, divergence_speed,
        solves, iterations, speed_range, closed_loop`` (False: the wing without its controller) and
        ``method``."""
        return {
            "speed": self.speed,
            "frequency": self.frequency,
            "kind": None if self.speed is None else "flutter",
            "mode": self.mode,
            "divergence_speed": self.divergence,
            "solves": self.solves,
            "iterations": self.iterations,
            "speed_range": list(self.speed_range),
            "closed_loop": False,
            "method": self.method,
        } | self.aerodynamics

    def plot(self, ax=None, *, title: str | None = None) -> ControlPlot:
        """The V-g-f diagram with the flutter point (`aeroflex.plotting.flutter.pk_plot`)."""
        return pk_plot(self, ax, title=title)

    def to_frame(self) -> pd.DataFrame:
        """Long table: ``airspeed``, ``mode``, ``real``, ``imag``, ``frequency`` (rad/s), ``damping_g``."""
        m, k = self.roots.shape
        return pd.DataFrame(
            {
                "airspeed": np.repeat(self.airspeed, k),
                "mode": np.tile(np.array(self.labels, dtype=object), m),
                "real": self.roots.real.ravel(),
                "imag": self.roots.imag.ravel(),
                "frequency": np.abs(self.roots.imag).ravel(),
                "damping_g": self.damping.ravel(),
            }
        )


def _modal(model: Model | FrequencyDomainModel, progress: bool = False) -> FrequencyDomainModel:
    """The frequency-domain matrices of a model: Theodorsen's strip theory, or the doublet lattice its
    parameters name (``aerodynamics = "dlm"``, with their Mach number and panels)."""
    if isinstance(model, FrequencyDomainModel):
        return model
    if model.parameters.aero.tabulated:
        return lattice_aerodynamics(model, model.force_table(progress=progress))
    return modal_aerodynamics(model)


def pk_sweep(
    model: Model | FrequencyDomainModel,
    airspeeds,
    *,
    modes: int = 4,
    tol: float = 1e-7,
    progress: bool = False,
) -> tuple[np.ndarray, FrequencyDomainModel, int]:
    """p-k roots of the `modes` lowest modes at ascending airspeeds (m/s), each mode followed from the
    previous airspeeds by extrapolation, for a Theodorsen `Model` or given modal matrices. Returns the
    roots, the modal matrices and the p-k iterations (root updates, one eigenvalue solve each); roots
    are converged to `tol` relative. `progress` shows a bar over the airspeeds (on a terminal)."""
    aero = _modal(model)
    modes = _check_modes(aero, modes)
    speeds = np.asarray(airspeeds, dtype=float)
    out = np.empty((speeds.size, modes), dtype=complex)
    iterations = 0
    for i, u in enumerate(progress_bar(speeds, "p-k airspeeds", progress)):
        if i == 0:
            guesses = 1j * np.sqrt(np.diag(aero.stiffness))[:modes].astype(complex)
        else:
            guesses = _extrapolate(speeds[:i], out[:i], u)
        for j in range(modes):
            try:
                out[i, j], used = _pk_root(aero, max(u, 1e-9), guesses[j], tol)
            except NumericalError:
                if i == 0:
                    raise
                # an extrapolation that overshoots a fast-moving root: start again from the last airspeed's
                out[i, j], used = _pk_root(aero, max(u, 1e-9), out[i - 1, j], tol)
            iterations += used
    return out, aero, iterations


def _check_speeds(model: Model | FrequencyDomainModel, speed_range) -> tuple[float, float]:
    """An airspeed range (m/s) as the state-space methods take it (`check_speed_range`)."""
    if isinstance(model, Model):
        return check_speed_range(model.parameters, speed_range)
    return check_range("speed_range", *speed_range, unit="m/s")


def _check_modes(aero: FrequencyDomainModel, modes: int) -> int:
    """`modes` to follow, an integer >= 1, capped at the model's modes."""
    return min(check_integer("modes", modes), aero.stiffness.shape[0])


MAX_PK_POINTS = 2000
"""Most airspeeds of one p-k sweep (each costs a p-k iteration per mode)."""


def speed_scale(aero: FrequencyDomainModel) -> float:
    """A natural airspeed of the wing, m/s: its divergence speed, or where the lowest mode has k = 0.05."""
    divergence = aero.divergence
    return (
        divergence if math.isfinite(divergence) else aero.semichord * math.sqrt(aero.stiffness[0, 0]) / 0.05
    )


def _pk_grid(aero: FrequencyDomainModel, speed_range: tuple[float, float], points: int) -> np.ndarray:
    """Airspeeds of the p-k sweep: at least `points`, and steps of at most 5 % of `speed_scale`, so
    that each mode can be followed from one airspeed to the next."""
    lo, hi = speed_range
    step = 0.05 * speed_scale(aero)
    count = max(points, math.ceil((hi - lo) / step) + 1)
    if count > MAX_PK_POINTS:
        raise ParameterError(
            f"speed_range = {lo:g}:{hi:g} m/s: the p-k sweep would need {count} airspeeds (steps of 5 % of "
            f"{speed_scale(aero):.4g} m/s), more than {MAX_PK_POINTS}; give a narrower range"
        )
    return np.linspace(max(lo, 1e-6 * hi), hi, count)


def _crossing(
    aero: FrequencyDomainModel, lo: float, p_lo: complex, hi: float, p_hi: complex, rtol: float
) -> tuple[float, complex, int]:
    """Brent's method on Re p(U) of one followed mode between a stable and an unstable airspeed, each
    p-k iteration started from the root of the nearest airspeed solved; returns the airspeed, the root
    there and the iterations used."""
    known = {lo: p_lo, hi: p_hi}
    used = 0

    def real_part(u: float) -> float:
        nonlocal used
        if u in known:  # the bracket's ends as the sweep found them: their signs differ
            return known[u].real
        start = known[min(known, key=lambda v: abs(v - u))]
        p, count = _pk_root(aero, u, start, 0.1 * rtol)
        known[u] = p
        used += count
        return p.real

    speed = brentq(real_part, lo, hi, xtol=rtol * hi, rtol=max(rtol, 4 * np.finfo(float).eps))
    p = known.get(speed)
    if p is None:
        real_part(speed)
        p = known[speed]
    return speed, p, used


def pk_flutter(
    model: Model | FrequencyDomainModel,
    speed_range: tuple[float, float],
    *,
    modes: int = 4,
    points: int = 31,
    rtol: float = 1e-6,
    progress: bool = False,
) -> PkResult:
    """Lowest flutter speed of the p-k method in a speed range (m/s), refined to `rtol` by Brent's
    method with the root followed from the nearest airspeed solved; the sweep's roots are converged
    to 0.1 `rtol`. `modes` (the lowest modes followed) is capped at the model's modes. A mode whose
    root turns unstable real (k = 0) diverges: that is `PkResult.divergence`, not a flutter point."""
    speed_range = _check_speeds(model, speed_range)
    aero = _modal(model, progress)
    modes = _check_modes(aero, modes)
    grid = _pk_grid(aero, speed_range, points)
    roots, aero, iterations = pk_sweep(aero, grid, modes=modes, tol=0.1 * rtol, progress=progress)
    real = roots.real
    best: tuple[float, complex, str] | None = None
    # a root that arrives real (k = 0) is divergence, which the closed form reports: not a flutter crossing
    oscillatory = np.abs(roots.imag) > 1e-6 * np.abs(roots)
    for j in range(modes):
        crossing = np.flatnonzero((real[:-1, j] <= 0) & (real[1:, j] > 0) & oscillatory[1:, j])
        if not crossing.size:
            continue
        i = crossing[0]
        speed, p, used = _crossing(aero, grid[i], roots[i, j], grid[i + 1], roots[i + 1, j], rtol)
        iterations += used
        if best is None or speed < best[0]:
            best = (speed, p, aero.labels[j])
    speed, p, mode = best if best else (None, None, None)
    return PkResult(
        grid,
        roots,
        aero.labels[:modes],
        speed,
        None if p is None else abs(p.imag),
        mode,
        aero.divergence,
        iterations + 1,
        iterations,
        "pk",
        speed_range,
        aero.describe(),
    )


def k_sweep(model: Model | FrequencyDomainModel, reduced_frequencies, *, modes: int = 4) -> pd.DataFrame:
    """The k method at reduced frequencies k > 0: per mode, airspeed (m/s), frequency (rad/s) and
    artificial damping g. Mode j is the j-th eigenvalue by ω at each k (no tracking across k)."""
    aero = _modal(model)
    modes = _check_modes(aero, modes)
    b = aero.semichord
    inverse_stiffness = np.diag(1.0 / np.diag(aero.stiffness))
    rows = []
    for k in np.asarray(reduced_frequencies, dtype=float):
        values = np.linalg.eigvals(inverse_stiffness @ aero.k_matrix(k))
        values = values[values.real > 0]
        omega = 1.0 / np.sqrt(values.real)
        order = np.argsort(omega)[:modes]
        for j, index in enumerate(order):
            rows.append(
                {
                    "k": k,
                    "mode": j,
                    "airspeed": omega[index] * b / k,
                    "frequency": omega[index],
                    "damping_g": values[index].imag / values[index].real,
                }
            )
    return pd.DataFrame(rows)


@dataclass(frozen=True)
class KFlutter:
    """The lowest flutter point of the k method (`k_flutter`), or none in range.

    Attributes
    ----------
    speed, frequency : float or None
        m/s and rad/s.
    reduced_frequency : float or None
        k = ω b / U.
    speed_range : (float, float)
        Where it was searched, m/s.
    method : str
        ``"k"``.
    """

    speed: float | None
    frequency: float | None
    reduced_frequency: float | None
    speed_range: tuple[float, float]
    method: str = "k"
    aerodynamics: dict = dataclasses.field(default_factory=lambda: {"aerodynamics": "theodorsen"})

    def to_dict(self) -> dict:
        """``speed, frequency, kind`` (flutter, or None without a point), ``reduced_frequency``,
        ``speed_range``, ``closed_loop`` (False: the wing without its controller) and ``method``."""
        return {
            "speed": self.speed,
            "frequency": self.frequency,
            "kind": None if self.speed is None else "flutter",
            "reduced_frequency": self.reduced_frequency,
            "speed_range": list(self.speed_range),
            "closed_loop": False,
            "method": self.method,
        } | self.aerodynamics

    def to_pandas(self) -> pd.DataFrame:
        """One row of `to_dict`'s point."""
        point = ("speed", "frequency", "kind", "reduced_frequency")
        return pd.DataFrame([{k: v for k, v in self.to_dict().items() if k in point}])


def k_flutter(
    model: Model | FrequencyDomainModel,
    speed_range: tuple[float, float],
    *,
    modes: int = 4,
    points: int = 200,
) -> KFlutter:
    """Lowest flutter point of the k method in a speed range: where a mode's g crosses zero as k
    falls (U grows), interpolated linearly in k between the two bracketing k, then refined by Brent's
    method on g(k) of that mode's eigenvalue."""
    lo, hi = _check_speeds(model, speed_range)
    aero = _modal(model)
    modes = _check_modes(aero, modes)
    omega = np.sqrt(np.diag(aero.stiffness))
    b = aero.semichord
    slowest = max(lo, 0.05 * min(hi, speed_scale(aero)))
    k_grid = np.geomspace(2 * omega[modes - 1] * b / slowest, 0.2 * omega[0] * b / hi, points)
    table = k_sweep(aero, k_grid, modes=modes)
    best = None
    for j in range(modes):
        rows = table[table["mode"] == j].reset_index(drop=True)
        g = rows["damping_g"].to_numpy()
        for i in np.flatnonzero((g[:-1] < 0) & (g[1:] >= 0)):

            def damping(k: float, j=j) -> float:
                return float(k_sweep(aero, [k], modes=modes).loc[j, "damping_g"])

            k = brentq(damping, rows.loc[i + 1, "k"], rows.loc[i, "k"], xtol=1e-12, rtol=1e-12)
            point = k_sweep(aero, [k], modes=modes).loc[j]
            if lo <= point["airspeed"] <= hi and (best is None or point["airspeed"] < best["speed"]):
                best = {
                    "speed": float(point["airspeed"]),
                    "frequency": float(point["frequency"]),
                    "k": float(k),
                }
    if best is None:
        return KFlutter(None, None, None, (lo, hi), aerodynamics=aero.describe())
    return KFlutter(best["speed"], best["frequency"], best["k"], (lo, hi), aerodynamics=aero.describe())
