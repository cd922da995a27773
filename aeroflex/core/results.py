"""The result protocol every aeroflex analysis follows (docs/python.md).

``to_pandas()`` gives the result as a `pandas.DataFrame` with named columns (python-control's name for
it), ``to_dict()`` strict-JSON-ready data (the command line's ``--json``), and ``plot(ax=None, ...)``
a `control.ControlPlot` where the result has a picture. A notebook shows the table.
"""

from __future__ import annotations

import pandas as pd

__all__ = ["Result"]


class Result:
    """Base of the results: a subclass defines ``to_pandas()`` (its table, the one name for it, as
    python-control has it) and ``to_dict()``; the notebook view comes from the table."""

    def to_pandas(self) -> pd.DataFrame:
        """The result as a DataFrame with named columns (each result defines its own)."""
        raise NotImplementedError(f"{type(self).__name__} defines no table")

    def _repr_html_(self) -> str:
        return self.to_pandas()._repr_html_()
