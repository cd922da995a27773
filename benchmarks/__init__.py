"""aeroflex benchmarks: ``python -m benchmarks [--json]`` (needs the ``bench`` extra)."""
