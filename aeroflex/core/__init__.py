"""The bottom layer: errors, limits, progress bars, the result protocol, atomic file output and quadrature.

Nothing here knows about wings; every other layer may use it."""
