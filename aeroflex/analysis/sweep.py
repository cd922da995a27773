"""Batched sweeps over gains and airspeed, in chunks, serially or on any executor.

The model is affine in the gains and polynomial in the speed ratio, so a chunk of grid points costs
one broadcast to build its state matrices and one batched eigenvalue call; nothing is re-assembled.
Chunks can run on any `concurrent.futures.Executor` (a process pool, or a Dask cluster through
``distributed.Client.get_executor()``); results come back in grid order and equal the serial run.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import pandas as pd

from ..core.errors import ParameterError, one_line
from ..core.limits import check_memory
from ..core.progress import progress_bar
from ..core.results import Result
from ..model import Model
from ..parameters import Controller
from ..plotting.maps import abscissa_map_plot
from .spectrum import spectral_abscissa

__all__ = ["executor_from", "map_chunks", "map_points", "abscissa_map", "AbscissaMap", "CHUNK_SIZE"]

ExecutorSpec = Executor | str | None
"""Where to run: this process (None), an `Executor`, ``"processes"`` (a local process pool, one worker
per core) or ``"dask://host:port"`` (a Dask cluster)."""


@contextlib.contextmanager
def executor_from(spec: ExecutorSpec, name: str = "executor") -> Iterator[Executor | None]:
    """The executor a spec names (`ExecutorSpec`), opened for the block and closed after it; a given
    `Executor` is passed through and left open. On an interrupt or error, queued work is cancelled, so
    the block ends after the chunks already running. Errors name the spec as `name`."""
    if spec is None or isinstance(spec, Executor):
        yield spec
    elif spec == "processes":
        pool = ProcessPoolExecutor(max_workers=os.cpu_count())
        try:
            yield pool
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown()
    elif isinstance(spec, str) and spec.startswith("dask://") and len(spec) > len("dask://"):
        with _dask_executor(spec, name) as executor:
            yield executor
    else:
        raise ParameterError(f"{name} = {spec!r}: must be processes or dask://host:port")


@contextlib.contextmanager
def _dask_executor(spec: str, name: str) -> Iterator[Executor]:
    try:
        from distributed import Client
    except ImportError:
        raise ParameterError(
            f"{name} = {spec!r}: needs dask.distributed (pip install 'aeroflex[distributed]')"
        ) from None
    try:
        client = Client("tcp://" + spec[len("dask://") :], timeout=10)
    except (OSError, ValueError, TypeError) as exc:
        raise ParameterError(
            f"executor = {spec!r}: cannot reach the Dask scheduler ({one_line(exc)})"
        ) from None
    try:
        yield client.get_executor()
    finally:
        client.close()


CHUNK_SIZE = 256
"""Grid points per chunk: large enough to amortise the Python overhead, small enough that a
chunk's state matrices (256 × 32 × 32 doubles = 2 MB at the default order) stay in cache-friendly
memory, so the memory of a sweep does not grow with its grid."""

T = TypeVar("T")


def _chunks(count: int, size: int) -> Iterator[slice]:
    for start in range(0, count, size):
        yield slice(start, min(start + size, count))


def map_chunks(
    func: Callable[..., np.ndarray],
    arrays: Sequence[np.ndarray],
    *,
    executor: Executor | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: bool = False,
    desc: str = "sweep",
) -> np.ndarray:
    """Apply ``func(*chunk_arrays)`` to consecutive chunks of 1-D arrays and concatenate in order.

    Parameters
    ----------
    func : callable
        Picklable (module-level) function of the chunked arrays returning one value per point.
    arrays : sequence of ndarray, equal length
    executor : concurrent.futures.Executor, optional
        Where to run the chunks; default in this process.
    chunk_size : int
    progress : bool
        Progress bar over the chunks (on a terminal).
    """
    count = len(arrays[0])
    slices = list(_chunks(count, chunk_size))
    if executor is None:
        parts = (func(*(a[s] for a in arrays)) for s in slices)
    else:
        futures = [executor.submit(func, *(a[s] for a in arrays)) for s in slices]
        parts = (f.result() for f in futures)
    with _cancelled_on_exit(futures if executor is not None else []):
        done = list(progress_bar(parts, desc, progress, total=len(slices)))
    return np.concatenate(done) if done else np.empty(0)


@contextlib.contextmanager
def _cancelled_on_exit(futures: list) -> Iterator[None]:
    """Cancel the futures not yet started when the block is left by an interrupt or an error."""
    try:
        yield
    except BaseException:
        for future in futures:
            future.cancel()
        raise


def map_points(
    func: Callable[[T], object],
    items: Sequence[T],
    *,
    executor: Executor | None = None,
    progress: bool = False,
    desc: str = "sweep",
) -> list:
    """``[func(item) for item in items]``, on an executor if given, in order, with a progress bar."""
    if executor is None:
        return [func(item) for item in progress_bar(items, desc, progress)]
    futures = [executor.submit(func, item) for item in items]
    with _cancelled_on_exit(futures):
        return [f.result() for f in progress_bar(futures, desc, progress)]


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

    def to_frame(self) -> pd.DataFrame:
        """Long table: one row per grid point, columns ``airspeed, k1, k2, eps1, eps2, abscissa``."""
        return pd.DataFrame({name: getattr(self, name).ravel() for name in (*GRID_NAMES, "abscissa")})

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
    executor: Executor | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: bool = False,
) -> AbscissaMap:
    """Spectral abscissa (1/s) over a grid of airspeeds (m/s) and controller values.

    The arguments broadcast against each other like those of `Model.state_matrix` (default: the
    reference airspeed and the model's or `controller`'s values); the map has their broadcast
    shape. Only eigenvalues are computed (no eigenvectors), chunk by chunk, on `executor` if given.
    """
    ctrl = controller or model.parameters.controller
    u = model.parameters.aero.U_ref if airspeed is None else airspeed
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
