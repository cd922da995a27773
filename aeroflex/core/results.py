"""The result protocol every aeroflex analysis follows (docs/python.md).

``to_pandas()`` gives the result as a `pandas.DataFrame` with named columns (python-control's name for
it), ``to_dict()`` strict-JSON-ready data (the command line's ``--json``), and ``plot(ax=None, ...)``
a `control.ControlPlot` where the result has a picture. A notebook shows the table.
"""

from __future__ import annotations

import pandas as pd

__all__ = ["Result"]


class Result:
    """Base of the results: a subclass defines ``to_frame()`` (its table, which ``to_pandas()`` then
    gives) or ``to_pandas()`` itself; the notebook view comes from it."""

    def to_pandas(self) -> pd.DataFrame:
        """The result as a DataFrame (`to_frame`)."""
        return self.to_frame()

    def _repr_html_(self) -> str:
        return self.to_pandas()._repr_html_()
