"""Batched sweeps of the spectral abscissa over gains and airspeed.

The model is affine in the gains and polynomial in the speed ratio, so a chunk of grid points costs
one broadcast to build its state matrices and one batched eigenvalue call; nothing is re-assembled.
Chunks run where `aeroflex.core.parallel` says; results come back in grid order and equal the serial run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..core.limits import check_memory
from ..core.parallel import CHUNK_SIZE, ExecutorSpec, map_chunks
from ..core.results import Result
from ..model import Model
from ..parameters import Controller
from ..plotting.maps import abscissa_map_plot
from .spectrum import spectral_abscissa

__all__ = ["abscissa_map", "AbscissaMap"]


class _AbscissaChunk:
    """Picklable ``(airspeed, k1, k2, eps1, eps2) -> spectral abscissa`` for one model."""

    def __init__(self, model: Model, closed_loop: bool):
        self.model, self.closed_loop = model, closed_loop

    def __call__(self, airspeed, k1, k2, eps1, eps2) -> np.ndarray:
        matrices = self.model.state_matrix(
            airspeed, k1=k1, k2=k2, eps1=eps1, eps2=eps2, closed_loop=self.closed_loop
        )
        return spectral_abscissa(matrices)


@dataclass(frozen=True, eq=False)
class AbscissaMap(Result):
    """Spectral abscissa over a grid of airspeeds and controller values, from `abscissa_map`.

    Attributes
    ----------
    airspeed, k1, k2, eps1, eps2 : ndarray
        The grid, broadcast to one shape (m/s, N·s/m, N·m·s/rad, 1/s, 1/s).
    abscissa : ndarray
        Largest real part of the eigenvalues at each grid point, 1/s; same shape.
    closed_loop : bool
    """

    airspeed: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    eps1: np.ndarray
    eps2: np.ndarray
    abscissa: np.ndarray
    closed_loop: bool

    @property
    def varying(self) -> tuple[str, ...]:
        """Names of the grid variables that take more than one value."""
        return tuple(name for name in GRID_NAMES if np.ptp(getattr(self, name)) > 0)

    def to_pandas(self) -> pd.DataFrame:
        """Long table: one row per grid point, columns ``airspeed, k1, k2, eps1, eps2, abscissa``."""
        return pd.DataFrame({name: getattr(self, name).ravel() for name in (*GRID_NAMES, "abscissa")})

    def to_dict(self) -> dict:
        """``shape``, ``closed_loop``, and each grid variable and ``abscissa`` as flat lists (C order)."""
        data = {name: getattr(self, name).ravel().tolist() for name in (*GRID_NAMES, "abscissa")}
        return {"shape": list(self.abscissa.shape), "closed_loop": self.closed_loop} | data

    def plot(self, ax=None):
        """Draw the map (a curve over one varying variable, a colour map over two); see
        `aeroflex.plotting.maps.abscissa_map_plot`."""
        return abscissa_map_plot(self, ax=ax)


GRID_NAMES = ("airspeed", "k1", "k2", "eps1", "eps2")


def abscissa_map(
    model: Model,
    *,
    airspeed=None,
    k1=None,
    k2=None,
    eps1=None,
    eps2=None,
    controller: Controller | None = None,
    closed_loop: bool = True,
    executor: ExecutorSpec = None,
    chunk_size: int = CHUNK_SIZE,
    progress: bool = False,
) -> AbscissaMap:
    """Spectral abscissa (1/s) over a grid of airspeeds (m/s) and controller values.

    The arguments broadcast against each other like those of `Model.state_matrix` (default: the
    reference airspeed and the model's or `controller`'s values); the map has their broadcast
    shape. Only eigenvalues are computed (no eigenvectors), chunk by chunk, on `executor` if given.
    """
    ctrl = controller or model.parameters.controller
    u = model.parameters.airspeed(airspeed)
    values = [
        u,
        ctrl.k1 if k1 is None else k1,
        ctrl.k2 if k2 is None else k2,
        ctrl.eps1 if eps1 is None else eps1,
        ctrl.eps2 if eps2 is None else eps2,
    ]
    grids = np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in values])
    model.speed_ratio(grids[0])  # admissible airspeeds, checked before the work
    flat = [np.ascontiguousarray(g).ravel() for g in grids]
    check_memory(chunk_size * model.state_size**2 * 8 * 3, "a chunk of the abscissa map")
    out = map_chunks(
        _AbscissaChunk(model, closed_loop),
        flat,
        executor=executor,
        chunk_size=chunk_size,
        progress=progress,
        desc="spectral abscissa",
    )
    return AbscissaMap(*(np.array(g) for g in grids), out.reshape(grids[0].shape), closed_loop)
