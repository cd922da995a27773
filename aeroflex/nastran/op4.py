"""NASTRAN's OUTPUT4 files in their ASCII (formatted) form: the generalized matrices of a user's own
NASTRAN run (KHH, MHH, QHH), read as arrays (docs/nastran.md, "NASTRAN's own matrices").

Each matrix is a header line ``NCOL NROW NF NTYPE NAME FORMAT`` (four integers of eight columns, the
name, a Fortran format such as ``1P,3E23.16``), then each column with values as a line ``ICOL IROW NW``
(the column, its first row, the number of words) and its NW words, a complex value two words (real,
imaginary); a column ``NCOL + 1`` ends the matrix. NTYPE 1 and 2 are real, 3 and 4 complex. Sparse
(BIGMAT, NROW < 0) and binary files are not read yet.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..core.errors import ParameterError
from .bulk import FORTRAN_REAL, fortran_float

__all__ = ["read_op4", "MAX_OP4_ENTRIES"]

MAX_OP4_ENTRIES = 50_000_000
"""Most entries of the matrices of one file."""

_NUMBER = re.compile(FORTRAN_REAL)


def read_op4(path: str | Path) -> dict[str, np.ndarray]:
    """The matrices of an ASCII OUTPUT4 file by name (upper case): real or complex arrays (NROW × NCOL).
    A file that is not one, a sparse or binary one, and a matrix cut short are one line naming the file and
    the matrix."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ParameterError(f"OUTPUT4 file {str(path)!r}: cannot be read ({exc.strerror or exc})") from None
    if b"\0" in raw[:4096]:
        raise ParameterError(
            f"OUTPUT4 file {str(path)!r}: a binary OUTPUT4 file, not read yet (write it with ASCII)"
        )
    lines = raw.decode("ascii", errors="replace").splitlines()
    out: dict[str, np.ndarray] = {}
    at, total = 0, 0
    while at < len(lines):
        if not lines[at].strip():
            at += 1
            continue
        name, matrix, at = _matrix(lines, at, path)
        total += matrix.size
        if total > MAX_OP4_ENTRIES:
            raise ParameterError(f"OUTPUT4 file {str(path)!r}: more than {MAX_OP4_ENTRIES} entries")
        out[name] = matrix
    if not out:
        raise ParameterError(f"OUTPUT4 file {str(path)!r}: holds no matrix")
    return out


def _matrix(lines: list[str], at: int, path: Path) -> tuple[str, np.ndarray, int]:
    """One matrix from its header at line `at`: its name, its values and the line after it."""
    head = lines[at]
    try:
        ncol, nrow, _form, ntype = (int(head[8 * i : 8 * i + 8]) for i in range(4))
    except ValueError:
        raise ParameterError(
            f"OUTPUT4 file {str(path)!r} line {at + 1}: not a matrix header (NCOL NROW NF NTYPE NAME)"
        ) from None
    name = head[32:40].strip().upper() or f"MATRIX{at + 1}"
    where = f"OUTPUT4 file {str(path)!r}, matrix {name}"
    if nrow < 0:
        raise ParameterError(f"{where}: a sparse (BIGMAT) matrix, not read yet")
    if ntype not in (1, 2, 3, 4) or ncol < 1 or nrow < 1:
        raise ParameterError(
            f"{where}: NCOL = {ncol}, NROW = {nrow}, NTYPE = {ntype}: not a matrix aeroflex reads"
        )
    if nrow * ncol > MAX_OP4_ENTRIES:
        raise ParameterError(f"{where}: {nrow} x {ncol} is more than {MAX_OP4_ENTRIES} entries")
    complex_ = ntype in (3, 4)
    matrix = np.zeros((nrow, ncol), dtype=complex if complex_ else float)
    at += 1
    while True:
        if at >= len(lines):
            raise ParameterError(f"{where}: the file ends before the matrix does")
        try:
            column, row, words = (int(lines[at][8 * i : 8 * i + 8]) for i in range(3))
        except ValueError:
            raise ParameterError(f"{where} line {at + 1}: expected a column record ICOL IROW NW") from None
        at += 1
        values: list[float] = []
        while len(values) < words:
            if at >= len(lines):
                raise ParameterError(f"{where}: the file ends inside column {column}")
            values += [fortran_float(v) for v in _NUMBER.findall(lines[at])]
            at += 1
        if column > ncol:
            return name, matrix, at
        if len(values) != words or not column >= 1 or row < 1:
            raise ParameterError(f"{where}: column {column} holds {len(values)} words where it says {words}")
        data = np.array(values)
        if complex_:
            if words % 2:
                raise ParameterError(
                    f"{where}: column {column} of a complex matrix holds an odd number of words"
                )
            data = data[0::2] + 1j * data[1::2]
        if row - 1 + data.size > nrow:
            raise ParameterError(f"{where}: column {column} runs past row {nrow}")
        matrix[row - 1 : row - 1 + data.size, column - 1] = data
