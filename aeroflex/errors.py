"""The errors aeroflex raises for input it cannot accept: each prints as one line at the command line."""

from __future__ import annotations

__all__ = ["ParameterError", "NumericalError"]


class ParameterError(ValueError):
    """A parameter value, name, file or output path that aeroflex cannot accept."""


class NumericalError(ParameterError):
    """A parameter set that is admissible value by value but numerically degenerate as a whole."""
