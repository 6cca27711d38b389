"""Each kinematic constraint of problem (12) on its own, two-sided.

Algorithm 1 (position limits over the whole step, eq. (13)), eq. (23) (velocity limits at
the end of the step) and Algorithm 2 (viability of the next state, eq. (24)); the formulas
are the one-side functions of :mod:`core.kernel.sides`. Algorithm 3 takes the tightest of
them and the acceleration limits (:func:`core.acc_bounds`); these are its per-constraint
terms, :attr:`core.AccBounds.lower` and :attr:`core.AccBounds.upper`. The bounds may be
infinite for states outside the position limits.
"""

from __future__ import annotations

import numpy.typing as npt

from core.limits import FloatArray, JointLimits
from core.nominal.acceleration_bounds import Constraint, acc_bounds_with_info


def _constraint(
    constraint: Constraint, q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    info = acc_bounds_with_info(q, dq, limits, dt)
    return info.lower[constraint], info.upper[constraint]


def acc_bounds_from_pos_limits(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    """Algorithm 1: the interval of accelerations keeping ``q_min <= q(t) <= q_max`` on ``[0, dt]``.

    Broadcasts over leading batch axes; the last axis is the joint axis.
    """
    return _constraint(Constraint.POSITION, q, dq, limits, dt)


def acc_bounds_from_vel_limits(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    """Eq. (23): ``(-dq_max - dq) / dt <= a <= (dq_max - dq) / dt``, per joint.

    ``q`` only sets the broadcast shape, so that every ``acc_bounds_from_*`` has one signature.
    """
    return _constraint(Constraint.VELOCITY, q, dq, limits, dt)


def acc_bounds_from_viability(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    """Algorithm 2: the interval of accelerations whose next state lies in ``Vc``, eq. (10).

    Only the viability inequalities (8)-(9) at ``t = dt`` are imposed; Algorithm 3 combines
    them with the position, velocity and acceleration limits.
    """
    return _constraint(Constraint.VIABILITY, q, dq, limits, dt)
