"""Benchmarks of ``python -m verify bench``: each figure beside a baseline timed in the same run."""
