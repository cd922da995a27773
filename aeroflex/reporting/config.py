"""What a report is computed for: light, so that the process that runs a report imports no analysis."""

from __future__ import annotations

from dataclasses import dataclass

from ..parameters import Parameters
from ..structure.basis import DEFAULT_ORDER

__all__ = ["ReportConfig"]


@dataclass(frozen=True)
class ReportConfig:
    """What a report is computed for.

    Attributes
    ----------
    parameters : Parameters
    order : int
        Basis functions per field.
    quick : bool
        Coarser grids and shorter sweeps (for tests); the pages say so.
    """

    parameters: Parameters
    order: int = DEFAULT_ORDER
    quick: bool = False
