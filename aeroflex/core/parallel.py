"""Where work runs: this process, a local process pool or a Dask cluster, with results in order.

`executor_from` turns a spec into an executor for a block; `map_chunks` and `map_points` map a picklable
function over chunks of arrays or over items, on any `concurrent.futures.Executor` (a process pool, or a
Dask cluster through ``distributed.Client.get_executor()``), and return what the serial run returns.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor
from typing import TypeVar

import numpy as np

from .errors import ParameterError, one_line
from .progress import progress_bar

__all__ = ["ExecutorSpec", "executor_from", "map_chunks", "map_points", "CHUNK_SIZE"]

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
    executor: ExecutorSpec = None,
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
    executor : Executor or str, optional
        Where to run the chunks (`ExecutorSpec`); default in this process.
    chunk_size : int
    progress : bool
        Progress bar over the chunks (on a terminal).
    """
    slices = list(_chunks(len(arrays[0]), chunk_size))
    with executor_from(executor) as pool:
        if pool is None:
            done = [func(*(a[s] for a in arrays)) for s in progress_bar(slices, desc, progress)]
        else:
            futures = [pool.submit(func, *(a[s] for a in arrays)) for s in slices]
            with _cancelled_on_exit(futures):
                done = [f.result() for f in progress_bar(futures, desc, progress)]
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
    executor: ExecutorSpec = None,
    progress: bool = False,
    desc: str = "sweep",
) -> list:
    """``[func(item) for item in items]``, on an executor if given (`ExecutorSpec`), in order, with a
    progress bar."""
    with executor_from(executor) as pool:
        if pool is None:
            return [func(item) for item in progress_bar(items, desc, progress)]
        futures = [pool.submit(func, item) for item in items]
        with _cancelled_on_exit(futures):
            return [f.result() for f in progress_bar(futures, desc, progress)]
