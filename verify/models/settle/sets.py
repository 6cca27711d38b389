"""The built-in settle sets: the settling bounds of the Fig. 4 joint and of one Panda joint.

Each is a set of the main campaign with ``settle = True`` (:mod:`verify.sets.definition`),
named ``..._settle``: its bounds under test are ``core.acc_bounds(..., settle=True)`` (the
jerk settle sets of :func:`jerk_settle_parameter_sets`: ``core.jerk_acc_bounds(...,
settle=True)``), checked against the settling programs of ``docs/settling_oracles.md``. The
dense oracle does not apply to the jerk settle sets
(:attr:`verify.models.settle.model.JerkSettleModel.not_applicable`): ``ipopt`` and ``socp``
judge them.
"""

from __future__ import annotations

from verify.claims import paper as paper_claims
from verify.sets.definition import ParameterSet

#: The Panda joint of the settle sets (1-based): joint 7, the one of the shortest stop at
#: 1 kHz (``dq_max / (ddq_max dt)`` = 130.5 steps), so the cheapest horizon programs.
PANDA_SETTLE_JOINT = 7


def settle_name(params: ParameterSet) -> str:
    """``NAME_settle``: the name says that the settling bounds are under test."""
    return f"{params.name}_settle"


def settled(params: ParameterSet) -> ParameterSet:
    """``params`` as a settle set, named by :func:`settle_name`."""
    return params.replace(name=settle_name(params), settle=True)


def panda_parameter_set(joint: int = PANDA_SETTLE_JOINT) -> ParameterSet:
    """The nominal set of one Panda joint (published limits, 1 kHz, no jerk limit)."""
    from controllers.franka_limits import PANDA
    from verify.models.jerk_limited.sets import arm_joint_parameter_set

    return arm_joint_parameter_set(PANDA, joint - 1, jerk=False)


def settle_parameter_sets() -> list[ParameterSet]:
    """``fig4_settle`` and ``panda_joint7_settle`` (nominal, in the built-in campaign)."""
    return [settled(paper_claims.FIG4), settled(panda_parameter_set())]


def jerk_settle_parameter_sets() -> list[ParameterSet]:
    """``fig4_jerk_settle`` and ``panda_joint7_jerk_settle``: the jerk sets of the same joints
    as settle sets."""
    from verify.models.jerk_limited.sets import fig4_jerk_parameter_set, franka_parameter_sets

    panda = franka_parameter_sets()[PANDA_SETTLE_JOINT - 1]
    return [settled(fig4_jerk_parameter_set()), settled(panda)]
