"""NASTRAN input: bulk-data decks read as cards (`aeroflex.nastran.bulk`), their grids and coordinate
systems (`aeroflex.nastran.geometry`), their finite-element structure and its normal modes
(`aeroflex.nastran.structure`), their lifting surfaces (`aeroflex.nastran.aerodynamics`) and beam
splines (`aeroflex.nastran.splines`), the deck as a modal model (`aeroflex.nastran.route`), its SOL 145 (`aeroflex.nastran.sol145`), NASTRAN's own matrices (`aeroflex.nastran.op4`), and an
aeroflex wing written as a deck (`aeroflex.nastran.write`) (docs/nastran.md)."""
