"""The built-in jerk sets: Franka's Panda and FR3 joints at 1 kHz, the Fig. 4 joint with a
jerk limit, and one set outside the jerk condition (measured, not certified).

Each is a :class:`~verify.sets.definition.ParameterSet` with ``jerk_max``; the published limits
are :mod:`controllers.franka_limits`.
"""

from __future__ import annotations

from verify.claims import paper as paper_claims
from verify.sets.definition import ParameterSet

#: Jerk limit given to the Fig. 4 joint [rad/s^3]: the acceleration may change by 5 rad/s^2
#: per 0.01 s step, so a full swing between its limits of +-12 rad/s^2 takes 5 steps.
FIG4_JERK_MAX = 500.0


def arm_joint_parameter_set(arm, j: int, jerk: bool = True) -> ParameterSet:
    """Joint ``j`` (from 0) of a Franka arm (:class:`controllers.franka_limits.ArmLimits`) with
    its published limits at the interfaces' 1 kHz, and its jerk limit if ``jerk``
    (``<arm>_joint<j + 1>_jerk``; without it ``<arm>_joint<j + 1>``)."""
    from controllers.franka_limits import CONTROL_PERIOD

    return ParameterSet(
        f"{arm.name}_joint{j + 1}" + ("_jerk" if jerk else ""),
        q_min=arm.q_min[j],
        q_max=arm.q_max[j],
        dq_max=arm.dq_max[j],
        ddq_max=arm.ddq_max[j],
        dt=CONTROL_PERIOD,
        jerk_max=arm.dddq_max[j] if jerk else None,
    )


def franka_parameter_sets() -> list[ParameterSet]:
    """One set per joint of the Panda and the FR3, with the published position, velocity,
    acceleration and jerk limits, at the interfaces' 1 kHz."""
    from controllers.franka_limits import FR3, PANDA

    return [arm_joint_parameter_set(arm, j) for arm in (PANDA, FR3) for j in range(arm.n_joints)]


def fig4_jerk_parameter_set() -> ParameterSet:
    """The Fig. 4 joint (:data:`verify.claims.paper.FIG4`) with :data:`FIG4_JERK_MAX`."""
    return paper_claims.FIG4.replace(name="fig4_jerk", jerk_max=FIG4_JERK_MAX)


def jerk_violating_parameter_set() -> ParameterSet:
    """A set outside the jerk condition: ``q`` in [0, 0.01] rad, dq_max 0.3 rad/s, ddq_max
    10 rad/s^2, jerk 200 rad/s^3, dt 0.01 s. Recovering from a full stop costs a
    displacement of the order of ``ddq_max^3 / J^2 = 0.025`` rad, more than the range: the
    two sides of the interval are not independent there, and the campaign measures the
    closed form's distance to the horizon programs instead of assuming it."""
    return ParameterSet(
        "violates_jerk",
        q_min=0.0,
        q_max=0.01,
        dq_max=0.3,
        ddq_max=10.0,
        dt=0.01,
        jerk_max=200.0,
    )


def jerk_parameter_sets() -> list[ParameterSet]:
    """The 14 Franka sets, ``fig4_jerk`` and ``violates_jerk``."""
    return [*franka_parameter_sets(), fig4_jerk_parameter_set(), jerk_violating_parameter_set()]
