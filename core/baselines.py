"""The heuristics that Algorithm 3 replaces, for comparison.

Both run in the compiled kernel (:mod:`core.kernel.baselines`), as controllers call them
every step. None of these repairs an empty interval: returning ``lb > ub`` is precisely the
failure the paper points out for eq. (2), and a controller must decide what to do with it.
Neither knows a jerk limit: limits with a finite ``dddq_max`` raise
:class:`~core.exceptions.InvalidLimitsError` (:func:`core.limits.refuse_jerk_limits`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy.typing as npt

from core.calculator import BoundsCalculator
from core.kernel.layout import BRAKING_DISTANCE, NAIVE
from core.limits import FloatArray, JointLimits, check_time_step, refuse_jerk_limits
from core.units import kernel_table

#: The heuristic of each method, as the refusal of jerk limits names it.
_NAMES = {
    NAIVE: "the heuristic (2) (core.naive_acc_bounds)",
    BRAKING_DISTANCE: "the braking-distance heuristic (core.braking_distance_acc_bounds)",
}


@lru_cache(maxsize=32)
def _calculator(method: int, limits: JointLimits, dt: float) -> BoundsCalculator:
    refuse_jerk_limits(limits, _NAMES[method])
    return BoundsCalculator(limits, dt, kernel_table(limits, dt), method)


def _heuristic(
    method: int, q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    return _calculator(method, limits, check_time_step(dt))(q, dq)


def naive_acc_bounds(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    """Eq. (2): keep the next position and velocity within limits, ignoring what follows.

    ``ub = min(ddq_max, (dq_max - dq) / dt, 2 (q_max - q - dt dq) / dt^2)`` and the mirror
    for ``lb``. Passing a multiple of the control step as ``dt`` gives the larger-``dt``
    heuristic of the paper's references [1], [2].
    """
    return _heuristic(NAIVE, q, dq, limits, dt)


def braking_distance_acc_bounds(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits, dt: float
) -> tuple[FloatArray, FloatArray]:
    """Eq. (2) plus a braking-distance velocity limit, as in IK libraries (Flacco et al. 2015).

    The next velocity must not exceed the speed from which the joint can still brake
    before the limit, ``dq(dt) <= sqrt(2 |ddq_min| (q_max - q))`` (eq. (8) at the current
    position, not the next one), and the mirror toward ``q_min``.
    """
    return _heuristic(BRAKING_DISTANCE, q, dq, limits, dt)
