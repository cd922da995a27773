"""The errors aeroflex raises for input it cannot accept: each prints as one line at the command line."""

from __future__ import annotations

__all__ = ["ParameterError", "NumericalError", "one_line"]


class ParameterError(ValueError):
    """A parameter value, name, file or output path that aeroflex cannot accept."""


class NumericalError(ParameterError):
    """A parameter set that is admissible value by value but numerically degenerate as a whole."""


def one_line(exc: BaseException) -> str:
    """An exception's message folded onto one line (a library's multi-line text, as a one-line error
    carries it), or its type's name."""
    return " ".join(str(exc).split()) or type(exc).__name__
