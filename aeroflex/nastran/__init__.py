"""NASTRAN input: bulk-data decks read as cards (`aeroflex.nastran.bulk`), their grids and coordinate
systems (`aeroflex.nastran.geometry`), their finite-element structure and its normal modes
(`aeroflex.nastran.structure`) (docs/nastran.md)."""
