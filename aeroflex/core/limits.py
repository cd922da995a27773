"""Sizes aeroflex accepts: memory estimated before it is allocated, and grids of bounded size.

A request that cannot fit is refused before any work starts, with one line that names it and says
what fits; long valid work shows a progress bar (`aeroflex.core.progress`).
"""

from __future__ import annotations

import os

import numpy as np

from .errors import ParameterError

__all__ = [
    "REQUIRED_DAMPING",
    "MAX_ALTITUDES",
    "MAX_DAMPING_AIRSPEEDS",
    "MAX_SWEEP_POINTS",
    "MAX_BOUNDARY_POINTS",
    "MAX_QMC_SAMPLES",
    "MAX_REPLICATES",
    "available_memory",
    "check_memory",
    "check_points",
    "check_integer",
]

REQUIRED_DAMPING = 0.03
"""The damping g every mode keeps up to V_D in flutter clearance (MIL-A-8870, and common practice under
AMC 25.629): in NASTRAN's sign, g ≤ −0.03, the 3 % line of the V-g diagrams."""

MAX_DAMPING_AIRSPEEDS = 200
"""Most airspeeds of an optimizer's damping output (`aeroflex.openmdao.FlutterComponent`): each is a
p-k solve per mode at every evaluation."""

MAX_ALTITUDES = 200
"""Most altitudes of one flutter-clearance envelope (each is a p-k sweep per case)."""

MAX_SWEEP_POINTS = 10_000
"""Most airspeeds or gains of one margins table or locus grid (each point costs a few solves)."""

MAX_BOUNDARY_POINTS = 10_000
"""Most (k1, k2) points of one flutter-boundary grid (each point is a whole flutter search)."""

MAX_QMC_SAMPLES = 20_000
"""Most quasi-Monte Carlo samples of one robust-flutter run (each sample is a whole flutter search)."""

MAX_REPLICATES = 64
"""Most scrambled replicates of one robust-flutter run."""


def available_memory() -> int:
    """Memory available to this process now, bytes (Linux ``MemAvailable``; else physical memory)."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")


def check_memory(needed: float, what: str) -> None:
    """Refuse work whose arrays would need more than half the available memory (bytes)."""
    budget = available_memory() / 2
    if needed > budget:
        raise ParameterError(
            f"{what} needs about {needed / 2**30:.3g} GiB, more than the {budget / 2**30:.3g} GiB this machine "
            "can spare (half its available memory); use a lower order or a smaller grid"
        )


def check_integer(name: str, value, lower: int = 1, upper: int | None = None, why: str = "") -> int:
    """`value` as an int, or a `ParameterError` naming `name` unless it is an integer (not a bool) from
    `lower` to `upper` (default unbounded); `why` ends the message, e.g. ``" (2 x order)"``."""
    allowed = f"an integer from {lower} to {upper}" if upper is not None else f"an integer >= {lower}"
    whole = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
    if not whole or value < lower or (upper is not None and value > upper):
        raise ParameterError(f"{name} = {value!r}: must be {allowed}{why}")
    return int(value)


def check_points(name: str, count: int, limit: int) -> int:
    """`count` grid points, or a `ParameterError` naming `name` when more than `limit`."""
    if count > limit:
        raise ParameterError(f"{name}: {count} points, more than the {limit} one run accepts")
    return count
