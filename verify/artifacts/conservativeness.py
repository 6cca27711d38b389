"""``conservativeness.json``: how much of the exact interval each heuristic admits."""

from __future__ import annotations

from dataclasses import dataclass

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class MethodConservativeness:
    """One method on one set of states (see :mod:`verify.studies.conservativeness`)."""

    bounds_dt: float
    n_states: int
    admitted: float
    admitted_min: float
    excess_mean: float
    excess_max: float
    unsafe: float
    empty: float


@dataclass(frozen=True)
class ConservativenessStudy(Artifact):
    """``sources[source][parameter set][method]``; sources are the state distributions."""

    SPEC = registry.CONSERVATIVENESS

    quick: bool
    samples: int
    sources: dict[str, dict[str, dict[str, MethodConservativeness]]]
