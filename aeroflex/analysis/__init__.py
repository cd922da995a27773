"""Analyses of one model: spectra, root loci, flutter and divergence, p-k, margins, sweeps and time responses."""
