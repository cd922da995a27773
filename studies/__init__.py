"""The studies of the aeroflex report, installed as `aeroflex.studies`: one module per page.

Each module has a ``TITLE`` and a ``run(page)`` that fills an `aeroflex.reporting.page.Page`. `STUDIES` lists
them in page order. Run them all with ``aeroflex report``, some with ``aeroflex report --only NAME``,
or one with ``python -m aeroflex.studies NAME [report options]``.
"""

from . import (
    certificate,
    clearance,
    doublet_lattice,
    flaps,
    flutter,
    gain_design,
    gusts,
    loci,
    margins,
    nastran,
    optimization,
    simulation,
    spanwise,
    spectrum,
    synthesis,
    unsteady,
)

__all__ = ["STUDIES"]

STUDIES = {
    "simulation": simulation,
    "spectrum": spectrum,
    "loci": loci,
    "flutter": flutter,
    "margins": margins,
    "certificate": certificate,
    "gain_design": gain_design,
    "unsteady": unsteady,
    "doublet_lattice": doublet_lattice,
    "spanwise": spanwise,
    "gusts": gusts,
    "synthesis": synthesis,
    "flaps": flaps,
    "clearance": clearance,
    "optimization": optimization,
    "nastran": nastran,
}
"""Study modules of the default report by name, in page order."""
