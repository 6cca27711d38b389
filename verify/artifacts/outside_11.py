"""``outside_11.json``: the states where Algorithm 3 and (4) disagree, on sets violating (11)."""

from __future__ import annotations

from dataclasses import dataclass

from verify.artifacts import registry
from verify.artifacts.base import Artifact
from verify.artifacts.regions import Branches


@dataclass(frozen=True)
class Counterexample:
    """A state where the closed form admits what the inner horizon oracle does not."""

    oracle: str
    q: float
    dq: float
    stratum: str
    cf_lb: float
    cf_ub: float
    status: str
    lb: float | None
    ub: float | None
    #: ``max(cf_ub - ub, lb - cf_lb)`` for a solved state, ``None`` for an infeasible one.
    excess: float | None
    #: Infeasible even for the outer problem (a relaxation of (4)): outside ``V``.
    outer_infeasible: bool


@dataclass(frozen=True)
class Outside11Set:
    """One set violating (11): its sampled states and the counterexamples, worst first."""

    name: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float
    q: list[float]
    dq: list[float]
    unsavable: list[Counterexample]
    excess: list[Counterexample]
    #: The boundary (8)-(9) of ``Vc`` at the positions ``boundary_q``, for the figure.
    boundary_q: list[float]
    boundary: Branches


@dataclass(frozen=True)
class Outside11Study(Artifact):
    """Every set of the campaign that violates (11), read from the campaign's store."""

    SPEC = registry.OUTSIDE_11
    SCHEMA_VERSION = 2

    sets: list[Outside11Set]
