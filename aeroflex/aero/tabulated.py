"""Generalized aerodynamic forces given as a table over reduced frequency: `TabulatedForces`.

As NASTRAN's QHH: ``Q`` (m × n × n), the generalized forces per unit dynamic pressure on n
coordinates at m reduced frequencies ``k`` (ascending, k = ω b / U with the file's semichord b), and
optionally the gust column ``Qg`` (m × n). The arrays come from an ``.npz`` file (the modal parameter
file's ``[aerodynamics] tabulated``); units are the file's own.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import ParameterError
from ..structure.modal import load_arrays

__all__ = ["TabulatedForces", "MAX_TABLE_FREQUENCIES"]

MAX_TABLE_FREQUENCIES = 1000
"""Most reduced frequencies of one table."""


@dataclass(frozen=True, eq=False)
class TabulatedForces:
    """Q(k) at tabulated reduced frequencies.

    Attributes
    ----------
    reduced_frequencies : ndarray, shape (m,)
        Ascending, from k >= 0.
    forces : ndarray of complex, shape (m, n, n)
        Per unit dynamic pressure.
    gust : ndarray of complex, shape (m, n) or None
    """

    reduced_frequencies: np.ndarray
    forces: np.ndarray
    gust: np.ndarray | None = None

    @classmethod
    def from_arrays(cls, arrays: dict, size: int, where: str = "aerodynamic table") -> TabulatedForces:
        """Check and take ``k``, ``Q`` and ``Qg`` for a structure of `size` coordinates; each fault is one
        line naming `where` and the array."""
        unknown = set(arrays) - {"k", "Q", "Qg"}
        if unknown:
            raise ParameterError(f"{where}: unknown array(s) {', '.join(sorted(unknown))}; known: k, Q, Qg")
        for name in ("k", "Q"):
            if name not in arrays:
                raise ParameterError(
                    f"{where}: array {name!r} is missing (k (m,) and Q (m x n x n) are required)"
                )
        ks, q = np.asarray(arrays["k"]), np.asarray(arrays["Q"])
        if ks.dtype.kind not in "iuf" or ks.ndim != 1 or not 2 <= ks.size <= MAX_TABLE_FREQUENCIES:
            raise ParameterError(
                f"{where}: array 'k' must be 2 to {MAX_TABLE_FREQUENCIES} reduced frequencies, not {ks.dtype} {ks.shape}"
            )
        ks = ks.astype(float)
        if not np.isfinite(ks).all() or ks[0] < 0 or np.any(np.diff(ks) <= 0):
            raise ParameterError(f"{where}: array 'k' must be finite, >= 0 and strictly increasing")
        if q.dtype.kind not in "iufc" or q.shape != (ks.size, size, size):
            raise ParameterError(
                f"{where}: array 'Q' must be {(ks.size, size, size)} (k, coordinates, coordinates), not {q.shape}"
            )
        if not np.isfinite(q).all():
            raise ParameterError(f"{where}: array 'Q' holds NaN or infinite values")
        gust = arrays.get("Qg")
        if gust is not None:
            gust = np.asarray(gust)
            if gust.dtype.kind not in "iufc" or gust.shape != (ks.size, size):
                raise ParameterError(f"{where}: array 'Qg' must be {(ks.size, size)}, not {gust.shape}")
            if not np.isfinite(gust).all():
                raise ParameterError(f"{where}: array 'Qg' holds NaN or infinite values")
            gust = gust.astype(complex)
        return cls(ks, q.astype(complex), gust)

    @classmethod
    def from_file(cls, path: str | Path, size: int) -> TabulatedForces:
        """Read an ``.npz`` file of ``k``, ``Q`` and optionally ``Qg``."""
        path = Path(path)
        return cls.from_arrays(
            load_arrays(path, "aerodynamic table"), size, f"aerodynamic table {str(path)!r}"
        )

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The arrays of the file format, for ``np.savez``."""
        out = {"k": self.reduced_frequencies, "Q": self.forces}
        return out if self.gust is None else out | {"Qg": self.gust}
