"""Certification of the closed-form bounds, the studies and claims of the paper, benchmarks
and the report, as stages that each write one artifact (``docs/design.md``).

Entry point: ``python -m verify COMMAND`` or ``viability-bounds COMMAND``
(:mod:`verify.commands`).
"""
