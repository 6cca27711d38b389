"""Certification of the closed-form bounds against numerical oracles, reports and benchmarks.

Entry point: ``python -m verify COMMAND`` (see :mod:`verify.cli`).
"""
