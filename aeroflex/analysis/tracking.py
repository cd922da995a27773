"""Eigenvalue branches of a one-parameter family of matrices, followed by eigenvector continuity.

Sorting eigenvalues by real part or frequency swaps branches wherever two of them pass each other.
Here the eigenvalues at neighbouring parameter values are matched by the overlap of their
eigenvectors (an assignment problem), and the parameter step is halved wherever the match is not
clear, so each branch is a continuous curve through near-crossings.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..core.errors import NumericalError
from ..core.limits import check_memory
from ..core.progress import progress_counter

__all__ = ["Branches", "track"]


@dataclass(frozen=True, eq=False)
class Branches:
    """Tracked eigenvalue branches.

    Attributes
    ----------
    parameter : ndarray, shape (m,)
        Parameter values, ascending.
    values : ndarray of complex, shape (m, k)
        ``values[i, b]`` is branch b at ``parameter[i]``.
    vectors : ndarray of complex, shape (m, k, k)
        Unit right eigenvectors, ``vectors[i, :, b]``.
    solves : int
        Eigenvalue problems solved to build the branches.
    """

    parameter: np.ndarray
    values: np.ndarray
    vectors: np.ndarray
    solves: int


BATCH_SIZE = 256
"""Matrices larger than this are solved one at a time, so that a progress bar moves with each solve."""


def _eig(matrices: np.ndarray, bar=None) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and unit eigenvectors of a stack; `bar` (a progress counter) counts the solves."""
    if not np.isfinite(matrices).all():
        raise NumericalError("the state matrices overflow: the parameter set is numerically degenerate here")
    step = 1 if matrices.shape[-1] > BATCH_SIZE else len(matrices)
    parts = []
    for start in range(0, len(matrices), max(step, 1)):
        parts.append(np.linalg.eig(matrices[start : start + step]))
        if bar is not None:
            bar.update(len(parts[-1][0]))
    values = np.concatenate([p[0] for p in parts])
    vectors = np.concatenate([p[1] for p in parts])
    return values, vectors / np.linalg.norm(vectors, axis=-2, keepdims=True)


def _check_memory(points: int, size: int) -> None:
    """The eigenvectors of `points` matrices of `size` (complex), twice over while they are merged."""
    check_memory(2 * 16.0 * points * size**2, f"following {size} eigenvalues at {points} points")


def _match(prev_values, prev_vectors, values, vectors) -> np.ndarray:
    """Permutation of the new eigenpairs that follows the old ones: the assignment of least cost
    ``1 − overlap + 1e-3 · distance``. Where every old pair's cheapest new one is a different one, that
    is the assignment (no other reaches the sum of the rows' minima); else the Hungarian method's."""
    overlap = np.abs(prev_vectors.conj().T @ vectors)
    scale = np.maximum(np.abs(prev_values), 1.0)[:, None]
    cost = 1.0 - overlap + 1e-3 * np.abs(prev_values[:, None] - values[None, :]) / scale
    cheapest = cost.argmin(axis=1)
    if np.unique(cheapest).size == cheapest.size:
        return cheapest
    rows, cols = linear_sum_assignment(cost)
    return cols[np.argsort(rows)]


def track(
    matrices: Callable[[np.ndarray], np.ndarray],
    parameter: np.ndarray,
    *,
    min_overlap: float = 0.9,
    max_jump: float = 0.05,
    min_step: float = 0.0,
    max_points: int = 4000,
    right_of: float = -np.inf,
    also_refine: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    watch: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    progress: bool = False,
    strict: bool = False,
) -> Branches:
    """Follow every eigenvalue of ``matrices(p)`` along the parameter values `parameter`.

    Parameters
    ----------
    matrices : callable
        Maps an array of parameter values, shape (m,), to a stack of square matrices (m, k, k).
    parameter : array_like
        Initial, ascending parameter grid; points are inserted where needed.
    min_overlap : float
        A step is refined while some branch's eigenvector overlap ``|v_iᴴ v_{i+1}|`` is below this,
        unless another eigenvalue lies within ``max_jump`` of it (near a coalescence).
    max_jump : float
        A step is refined while some branch moves more than ``max_jump · max(|λ|, |λ_min|)``, with
        λ_min the smallest nonzero watched eigenvalue at the first parameter value.
    min_step : float
        Steps are not refined below this width.
    max_points : int
        Upper bound on the number of parameter values.
    right_of : float
        Only branches with real part above this at either end of a step decide refinement
        (left of it, e.g. at a Kelvin–Voigt accumulation point, branches need not be resolved).
    also_refine : callable, optional
        ``also_refine(grid, values)`` returns indices i of further steps ``[grid[i], grid[i+1]]`` to
        halve, given the tracked values so far (used to resolve humps of the real part).
    watch : callable, optional
        ``watch(values, vectors)`` at the first parameter value gives a boolean mask of the branches
        that decide refinement (default all); with `right_of` both must hold.
    progress : bool
        A progress bar of the eigenvalue solves, up to `max_points` (on a terminal).
    strict : bool
        Raise `NumericalError` when `max_points` is reached with steps still unclear (an answer
        read off the branches would not be resolved); otherwise return what was tracked.

    Returns
    -------
    Branches
    """
    grid = np.asarray(parameter, dtype=float)
    with progress_counter("eigenvalue solves", max_points, progress) as bar:
        branches, resolved = _track(
            matrices, grid, bar, min_overlap, max_jump, min_step, max_points, right_of, also_refine, watch
        )
    if strict and not resolved:
        raise NumericalError(
            f"the eigenvalue branches could not be followed within {max_points} parameter values: they "
            "jump at every step, so the parameter set is numerically degenerate there"
        )
    return branches


def _track(matrices, grid, bar, min_overlap, max_jump, min_step, max_points, right_of, also_refine, watch):
    """`track` with a progress counter `bar` (``bar.update(n)`` after n solves); returns the branches
    and whether every step was resolved."""
    stack = matrices(grid)
    _check_memory(grid.size, stack.shape[-1])
    values, vectors = _eig(stack, bar)
    solves = grid.size
    watched_branches = np.ones(values.shape[-1], bool) if watch is None else watch(values[0], vectors[0])
    # Jumps are measured against |λ|, but never against less than the smallest nonzero |λ| at the start.
    start = np.abs(values[0][watched_branches])
    floor = start[start > 0].min() if (start > 0).any() else 1.0
    matched = np.zeros(grid.size - 1, bool)  # steps whose two ends were matched in an earlier pass
    while True:
        _align(values, vectors, matched)
        unclear = _unclear(values, vectors, watched_branches, floor, right_of, min_overlap, max_jump)
        refine = list(np.flatnonzero(unclear & (np.diff(grid) > min_step)))
        if also_refine is not None:
            extra = [i for i in also_refine(grid, values) if grid[i + 1] - grid[i] > min_step]
            refine = sorted(set(refine) | set(extra))
        if not refine:
            return Branches(grid, values, vectors, solves), True
        if grid.size + len(refine) > max_points:
            return Branches(grid, values, vectors, solves), False
        new = 0.5 * (grid[refine] + grid[np.array(refine) + 1])
        _check_memory(grid.size + new.size, values.shape[-1])
        new_values, new_vectors = _eig(matrices(new), bar)
        solves += new.size
        order = np.argsort(np.concatenate([grid, new]), kind="stable")
        grid = np.concatenate([grid, new])[order]
        values = np.concatenate([values, new_values])[order]
        vectors = np.concatenate([vectors, new_vectors])[order]
        old = order < grid.size - new.size  # the points that were there before
        matched = old[:-1] & old[1:]


def _align(values: np.ndarray, vectors: np.ndarray, matched: np.ndarray) -> None:
    """Order each point's eigenpairs (in place) to follow the point before it: a step not `matched` yet
    by `_match`, a matched one by the reordering its left end received (so the two stay matched)."""
    carry = None
    for i in range(matched.size):
        if matched[i]:
            if carry is None:
                continue
            perm = carry
        else:
            perm = _match(values[i], vectors[i], values[i + 1], vectors[i + 1])
        values[i + 1], vectors[i + 1] = values[i + 1][perm], vectors[i + 1][:, perm]
        carry = perm
    matched[:] = True


def _unclear(values, vectors, watched_branches, floor, right_of, min_overlap, max_jump) -> np.ndarray:
    """Per step of the aligned branches, whether a watched branch right of `right_of` jumps by more than
    `max_jump` or, isolated from the other eigenvalues, turns its eigenvector below `min_overlap`."""
    left, right = values[:-1], values[1:]
    watched = watched_branches & (np.maximum(left.real, right.real) > right_of)
    scale = np.maximum(np.abs(left), floor)
    overlap = np.abs(np.sum(vectors[:-1].conj() * vectors[1:], axis=1))
    jump = np.abs(right - left) / scale
    # Eigenvectors of two nearly equal eigenvalues (near a coalescence, where they become parallel)
    # cannot tell the branches apart, and need not: either pairing is continuous.
    gap = np.abs(left[:, :, None] - left[:, None, :])
    gap[:, np.arange(gap.shape[1]), np.arange(gap.shape[1])] = np.inf
    isolated = gap.min(axis=2) / scale > max_jump
    lost = watched & isolated & (overlap < min_overlap)
    return lost.any(axis=1) | (watched & (jump > max_jump)).any(axis=1)
