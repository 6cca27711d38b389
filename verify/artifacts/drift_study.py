"""``drift_study.json``: the held-torque drift bound of Fig. 5 against an adversarial search.

The study is :mod:`verify.studies.drift`; the bound is :mod:`controllers.torque_drift`'s.
"""

from __future__ import annotations

from dataclasses import dataclass

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class JointDrift:
    """The worst point the searches found for one joint.

    ``speed_band``: the band of initial speeds (fraction of the velocity limits) whose
    search found it; ``ratio``: ``drift / E(q, dq)`` there, the drift at the RK4 sub-step instants;
    ``dense_ratio``: the same with the drift of an adaptive solver (DOP853) read at
    :data:`verify.studies.drift.DENSE_INSTANTS` instants of the step; ``drift``, ``bound``:
    that drift and ``E`` [rad/s^2]; ``remainder``: the second-order remainder there against
    the bound's ``R`` for that speed (``remainder_bound``); ``q``, ``dq``, ``ddq``: the point.
    """

    speed_band: float
    ratio: float
    dense_ratio: float
    drift: float
    bound: float
    remainder: float
    remainder_bound: float
    q: list[float]
    dq: list[float]
    ddq: list[float]


@dataclass(frozen=True)
class DriftStudy(Artifact):
    """Per joint by name, the worst ``drift / E`` an independent search found (below 1: the
    bound held), with the bound's margin and both searches' budgets."""

    SPEC = registry.DRIFT_STUDY

    quick: bool
    margin: float
    estimate_search: dict[str, int]
    study_search: dict[str, int]
    seed: int
    joints: dict[str, JointDrift]
    seconds: float

    @property
    def worst_ratio(self) -> float:
        """The largest ratio over the joints (both integrations)."""
        return max(max(j.ratio, j.dense_ratio) for j in self.joints.values())
