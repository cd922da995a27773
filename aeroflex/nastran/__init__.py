"""NASTRAN input: bulk-data decks read as cards (`aeroflex.nastran.bulk`) (docs/nastran.md)."""
