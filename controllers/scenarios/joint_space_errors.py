"""Fig. 4 with acceleration errors: the robust bounds against random errors within each step.

The joint-space scenario of :mod:`controllers.scenarios.joint_space`, with a random error
added to every commanded acceleration: ``|e(t)| <= E = 5 %`` of ``ddq_max``, piecewise
constant over 4 equal pieces of each step (uniform, seeded;
:class:`~controllers.simulation.AccelerationErrors`), simulated exactly piece by piece and
measured in continuous time. The nominal Algorithm 3 brings the first joint exactly onto its
limit, so the errors push it beyond; the robust bounds (``robust_viability``, protecting
against the same ``E``) must not. Each method also reports ``first_joint_gap``, the first
joint's closest approach to its upper limit (negative: beyond it).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from core import JointLimits

from ..registry import parse_method
from ..settling import trajectory_settling
from ..simulation import AccelerationErrors, Trajectory, position_extrema, trajectory_metrics
from .metrics import AccelerationErrorMetrics, AccelerationErrorRun, MethodError, method_lines
from .outputs import format_number


class Fig4Setup(Protocol):
    """What this run needs of a :class:`~controllers.scenarios.joint_space.JointSpaceScenario`
    (named structurally, so that the scenario module can call this one without a cycle)."""

    @property
    def limits(self) -> JointLimits: ...

    @property
    def dt(self) -> float: ...

    def simulate(self, method: str, errors: AccelerationErrors | None = None) -> Trajectory:
        """The Fig. 4 loop of ``method`` under ``errors`` (the informed methods know them)."""


#: ``E`` as a fraction of ``ddq_max``, pieces per step, seed, and the methods compared.
ERROR_FRACTION = 0.05
ERROR_PIECES = 4
ERROR_SEED = 0
ERROR_METHODS = ("viability", "viability_x2", "robust_viability", "robust_viability_x2")


def fig4_errors(limits: JointLimits) -> AccelerationErrors:
    """The error model of this run (module docstring)."""
    return AccelerationErrors(ERROR_FRACTION * limits.ddq_max, ERROR_PIECES, ERROR_SEED)


def run_with_errors(scenario: Fig4Setup, arrays: dict) -> AccelerationErrorRun:
    """:data:`ERROR_METHODS` under :func:`fig4_errors`: metrics per method (or its error),
    trajectories into ``arrays`` as ``f"{method}@errors/{field}"``."""
    errors = fig4_errors(scenario.limits)
    methods: dict[str, AccelerationErrorMetrics | MethodError] = {}
    for method in ERROR_METHODS:
        try:
            trajectory = scenario.simulate(method, errors)
        except Exception as error:  # recorded in the summary, not hidden: ok becomes false
            methods[method] = MethodError.from_exception(error)
            continue
        first = (trajectory.q_sub[:-1, 0], trajectory.dq_sub[:-1, 0], trajectory.ddq_sub[:, 0])
        _, high = position_extrema(*first, trajectory.h)
        methods[method] = AccelerationErrorMetrics(
            **trajectory_metrics(trajectory, scenario.limits),
            bounds_dt=parse_method(method)[1] * scenario.dt,
            settling=trajectory_settling(trajectory, scenario.limits, [0]),
            first_joint_gap=float(scenario.limits.q_max[0] - high.max()),
        )
        arrays.update({f"{method}@errors/{k}": v for k, v in trajectory.arrays().items()})
    return AccelerationErrorRun(
        bound=np.broadcast_to(errors.bound, (scenario.limits.n_joints,)).tolist(),
        pieces=errors.pieces,
        seed=errors.seed,
        methods=methods,
    )


def format_errors(section: dict) -> list[str]:
    """Rows of the run (its JSON form): violations, the first joint's gap and impact velocity
    per method."""
    run = AccelerationErrorRun(**section)
    lines = [
        f"with acceleration errors |e| <= {format_number(run.bound[0], '.3g')} rad/s^2 "
        f"(first joint), {run.pieces} random pieces per step, seed {run.seed}",
        f"{'method':<20}{'max pos viol':>14}{'max vel viol':>14}{'gap to q_max':>14}"
        f"{'impact vel':>12}",
    ]
    return lines + method_lines(
        run.methods,
        20,
        lambda m: (
            f"{m.max_position_violation:>14.3g}{m.max_velocity_violation:>14.3g}"
            f"{m.first_joint_gap:>14.3g}{format_number(m.impact_velocity, '.3g'):>12}"
        ),
    )
