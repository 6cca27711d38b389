"""Numerical oracles for problem (4) and (12); see :mod:`verify.oracles.base`."""
