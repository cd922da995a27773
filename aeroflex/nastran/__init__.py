"""NASTRAN input: bulk-data decks read as cards (`aeroflex.nastran.bulk`), their grids and coordinate
systems (`aeroflex.nastran.geometry`) (docs/nastran.md)."""
