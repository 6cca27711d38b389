"""``robustness_cost.json`` and ``robust_survival.json``: what robustness costs, and buys.

The studies are :mod:`verify.studies.robustness_cost` and :mod:`verify.studies.survival`;
the bounds they measure are derived in ``docs/robust_bounds.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class ShareGivenUp:
    """How much of Algorithm 3's interval a method gives up at one ``E``, over the states.

    ``median``, ``p90`` and ``mean`` of ``1 - |B| / |A|`` (``A`` Algorithm 3's interval,
    ``B`` the method's, 1 where ``B`` is empty); ``p90_in_robust_kernel``: the 90th
    percentile over the states of ``K_E`` only; ``empty``: share of states where ``B`` is
    empty.
    """

    median: float
    p90: float
    mean: float
    p90_in_robust_kernel: float
    empty: float


@dataclass(frozen=True)
class CostAtError:
    """One ``E``: the robust bounds and the tighten-by-``E`` heuristic side by side;
    ``tightened_unsafe``: share of states where the heuristic admits an acceleration outside
    the robust interval (or any acceleration where the robust interval is empty), by more
    than ``tol``."""

    fraction: float
    acc_error: float
    outside_robust_kernel: float
    robust: ShareGivenUp
    tightened: ShareGivenUp
    tightened_unsafe: float


@dataclass(frozen=True)
class RobustnessCost(Artifact):
    """The share of the nominal interval given up, per ``E`` (a fraction of ``ddq_max``),
    on the stratified states of one joint that lie in ``Vc``."""

    SPEC = registry.ROBUSTNESS_COST

    quick: bool
    parameter_set: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float
    n_states: int
    tol: float
    errors: list[CostAtError]


@dataclass(frozen=True)
class SurvivalTrial:
    """One closed-loop run: the error amplitude, the seed, what it measured and whether both
    violations stayed within the study's ``tolerance``."""

    fraction: float
    seed: int
    max_position_violation: float
    max_velocity_violation: float
    survived: bool


@dataclass(frozen=True)
class MethodSurvival:
    """The largest error one method survives in the Fig. 4 loop.

    ``survived``: the largest ``E`` (fraction of ``ddq_max``) such that every tested
    ``E`` up to it survived on every seed; ``failed``: the smallest tested ``E`` above it
    that did not (``None``: none failed, up to the grid's last point). ``None`` for
    ``survived`` when even ``E = 0`` fails.
    """

    survived: float | None
    failed: float | None
    trials: list[SurvivalTrial]


@dataclass(frozen=True)
class SurvivalStudy(Artifact):
    """Per method, the largest acceleration error it survives in the Fig. 4 loop."""

    SPEC = registry.ROBUST_SURVIVAL

    quick: bool
    duration: float
    pieces: int
    seeds: list[int]
    tolerance: float
    grid: list[float]
    bisection_steps: int
    methods: dict[str, MethodSurvival]
    seconds: float
