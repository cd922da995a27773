"""Batched sweeps over gains and airspeed, in chunks, serially or on any executor.

The model is affine in the gains and polynomial in the speed ratio, so a chunk of grid points costs
one broadcast to build its state matrices and one batched eigenvalue call; nothing is re-assembled.
Chunks can run on any `concurrent.futures.Executor` (a process pool, or a Dask cluster through
``distributed.Client.get_executor()``); results come back in grid order and equal the serial run.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from typing import TypeVar

import numpy as np

from .model import Model
from .progress import progress_bar

__all__ = ["map_chunks", "map_points", "abscissa_map", "CHUNK_SIZE"]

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
    done = list(progress_bar(parts, desc, progress, total=len(slices)))
    return np.concatenate(done) if done else np.empty(0)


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
    return [f.result() for f in progress_bar(futures, desc, progress)]


class _AbscissaChunk:
    """Picklable ``(s, k1, k2, eps1, eps2) -> spectral abscissa`` for one model."""

    def __init__(self, model: Model, closed_loop: bool):
        self.model, self.closed_loop = model, closed_loop

    def __call__(self, s, k1, k2, eps1, eps2) -> np.ndarray:
        a = self.model.state_matrix(s, k1=k1, k2=k2, eps1=eps1, eps2=eps2, closed_loop=self.closed_loop)
        return np.linalg.eigvals(a).real.max(axis=-1)


def abscissa_map(
    model: Model,
    *,
    speed_ratio=1.0,
    k1=None,
    k2=None,
    eps1=None,
    eps2=None,
    closed_loop: bool = True,
    executor: Executor | None = None,
    chunk_size: int = CHUNK_SIZE,
    progress: bool = False,
) -> np.ndarray:
    """Spectral abscissa (1/s) over a grid of speed ratios and controller values.

    The arguments broadcast against each other like those of `Model.state_matrix`; the result has
    their broadcast shape. Only eigenvalues are computed (no eigenvectors), chunk by chunk.
    """
    c = model.parameters.controller
    values = [
        speed_ratio,
        c.k1 if k1 is None else k1,
        c.k2 if k2 is None else k2,
        c.eps1 if eps1 is None else eps1,
        c.eps2 if eps2 is None else eps2,
    ]
    grids = np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in values])
    shape = grids[0].shape
    flat = [np.ascontiguousarray(g).ravel() for g in grids]
    out = map_chunks(
        _AbscissaChunk(model, closed_loop),
        flat,
        executor=executor,
        chunk_size=chunk_size,
        progress=progress,
        desc="spectral abscissa",
    )
    return out.reshape(shape)
