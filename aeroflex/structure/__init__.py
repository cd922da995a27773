"""The structure: the integrated-Legendre basis and the assembled mass, damping and stiffness."""
