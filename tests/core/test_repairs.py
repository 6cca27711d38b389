"""``repaired`` means "outside the kernel by more than rounding", also in adversarial loops.

Four closed loops on a 7-joint arm at 1 kHz (FR3 limits) command the ends of the interval or
points inside it: always ``ub``, always ``lb``, random points (ends included), and bang-bang
between the ends. They start viable and stay inside the bounds, so every state they visit is
in the kernel up to rounding; riding the boundary, rounding splits one-point intervals and
leaves a joint an ulp outside. Such states must not be flagged (at most one joint-step in
5000; measured: none), while a state outside by more than rounding still is. The same for the
exact and the settling bounds of both models.
"""

import numpy as np
import pytest

from controllers.franka_limits import FR3
from core import AccBoundsCalculator, JerkAccBoundsCalculator, JointLimits

DT = 1e-3
STEPS = 4000
Q_MIN, Q_MAX = np.array(FR3.q_min), np.array(FR3.q_max)
NOMINAL = JointLimits(FR3.q_min, FR3.q_max, FR3.dq_max, FR3.ddq_max)
JERK = JointLimits(FR3.q_min, FR3.q_max, FR3.dq_max, FR3.ddq_max, dddq_max=FR3.dddq_max)


def command(policy, rng, lb, ub, side):
    if policy == "ub":
        return ub
    if policy == "lb":
        return lb
    if policy == "random":
        pick = rng.integers(0, 3, lb.size)
        return np.select(
            [pick == 0, pick == 1], [lb, ub], lb + rng.uniform(size=lb.size) * (ub - lb)
        )
    return np.where(side > 0, ub, lb)


def run(bounds, policy, seed=0):
    """``(flagged joint-steps, worst position beyond a limit)`` of one loop (continuous time)."""
    rng = np.random.default_rng(seed)
    q, dq, a = 0.5 * (Q_MIN + Q_MAX), np.zeros(7), np.zeros(7)
    side = np.ones(7)
    flagged, worst = 0, 0.0
    mask = np.zeros(7, bool)
    for _ in range(STEPS):
        lb, ub = bounds(q, dq, a, mask)
        flagged += int(mask.sum())
        side = np.where(rng.uniform(size=7) < 0.01, -side, side)
        a = command(policy, rng, lb, ub, side)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(a != 0.0, -dq / a, -1.0)
        apex = np.where((t > 0) & (t < DT), q + t * dq + 0.5 * t * t * a, q)
        q, dq = q + DT * dq + 0.5 * DT * DT * a, dq + DT * a
        high, low = np.maximum(apex, q), np.minimum(apex, q)
        worst = max(worst, float(np.max(high - Q_MAX)), float(np.max(Q_MIN - low)))
    return flagged, worst


def nominal(settle):
    calculator = AccBoundsCalculator(NOMINAL, DT, settle=settle)
    return lambda q, dq, a, mask: calculator(q, dq, repaired=mask)


def jerk(settle):
    calculator = JerkAccBoundsCalculator(JERK, DT, settle=settle)
    return lambda q, dq, a, mask: calculator(q, dq, a, repaired=mask)


BOUNDS = {
    "exact": lambda: nominal(False),
    "settle": lambda: nominal(True),
    "jerk": lambda: jerk(False),
    "jerk_settle": lambda: jerk(True),
}


@pytest.mark.parametrize("kind", sorted(BOUNDS))
@pytest.mark.parametrize("policy", ["ub", "lb", "random", "bang-bang"])
def test_riding_the_boundary_is_not_a_repair(kind, policy):
    flagged, worst = run(BOUNDS[kind](), policy)
    assert worst <= 1e-9
    assert flagged <= 7 * STEPS // 5000


@pytest.mark.parametrize("kind", sorted(BOUNDS))
def test_a_state_outside_by_more_than_rounding_is_flagged(kind):
    """Moving toward ``q_max`` 1e-6 rad inside the distance full braking needs: flagged."""
    bounds = BOUNDS[kind]()
    speed = 1.0
    brake = np.array(FR3.ddq_max)
    q = Q_MAX - speed**2 / (2.0 * brake) + 1e-6
    mask = np.zeros(7, bool)
    bounds(q, np.full(7, speed), np.full(7, -brake), mask)
    assert mask.all()
