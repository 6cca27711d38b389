"""``horizon_study.json``: the truncated problem (4) against its horizon ``N``."""

from __future__ import annotations

from dataclasses import dataclass

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class HorizonSolve:
    """The SOCP oracle at one horizon ``N``: inner and outer bounds (``None``: no value)."""

    n: int
    status: str
    ub_inner: float | None
    ub_outer: float | None
    lb_inner: float | None
    lb_outer: float | None


@dataclass(frozen=True)
class HorizonState:
    """A state representative of one Fig. 3 region, Algorithm 3 there, and every solve."""

    region: str
    bound: str
    q: float
    dq: float
    core_lb: float
    core_ub: float
    by_n: list[HorizonSolve]


@dataclass(frozen=True)
class HorizonSet:
    """One parameter set of the study."""

    name: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float
    n_star: int
    horizons: list[int]
    tolerance: float | None
    states: list[HorizonState]


@dataclass(frozen=True)
class HorizonStudy(Artifact):
    """Inner and outer values of the truncated (4) for ``N = 1 .. 2 N*``."""

    SPEC = registry.HORIZON_STUDY

    oracle: str
    quick: bool
    sets: list[HorizonSet]
    seconds: float
