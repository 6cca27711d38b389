"""Tests of controllers.settling: each metric on hand-made trajectories whose answers are
worked out by hand (no scenario involved)."""

import numpy as np
import pytest

from controllers.scenarios.metrics import SettlingMetrics
from controllers.settling import (
    CONTACT_DISTANCE,
    REST_TOLERANCE,
    acceleration_jumps,
    contact_steps,
    rest_gaps,
    rest_steps,
    settling_metrics,
    step_extrema,
)
from core import JointLimits

#: Joint 0 in [-1, 1], joint 1 in [-2, 2]; dq_max 1, ddq in [-2, 2] (half range 2).
LIMITS = JointLimits([-1.0, -2.0], [1.0, 2.0], [1.0, 1.0], [2.0, 2.0])
DT = 0.5
T = DT * np.arange(5)
# Joint 0: from 0.875 at 0.5 rad/s, -1 rad/s^2 for one step: q = 0.875 + 0.25 - 0.125 = 1
# at rest, then held there (three zero commands). Joint 1: +2, -2, +2, -2 from rest at 0:
# dq 0, 1, 0, 1, 0 and q 0, 0.25, 0.5, 0.75, 1, far from its limits +-2.
Q = np.array([[0.875, 0.0], [1.0, 0.25], [1.0, 0.5], [1.0, 0.75], [1.0, 1.0]])
DQ = np.array([[0.5, 0.0], [0.0, 1.0], [0.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
DDQ = np.array([[-1.0, 2.0], [0.0, -2.0], [0.0, 2.0], [0.0, -2.0]])


def test_the_worked_example_per_joint():
    metrics = settling_metrics(T, Q, DQ, DDQ, LIMITS, [0, 1])
    joint = metrics.per_joint
    assert joint.contact_time == [0.0, None]  # joint 0 reaches q_max within its first step
    assert joint.acceleration_rms_after_contact == [pytest.approx(0.5), None]  # sqrt(1/4)
    assert joint.acceleration_jumps == [0, 3]  # |-2 - 2| = 4 > 2, three times
    assert joint.rest_time == [0.5, None]  # joint 1 ends with dq 0 but its command is -2
    assert joint.rest_gap == [0.0, None]
    assert joint.rest_gap_relative == [0.0, None]


def test_the_summary_is_over_the_chosen_joints():
    both = settling_metrics(T, Q, DQ, DDQ, LIMITS, [0, 1])
    assert both.joints == [0, 1]
    assert both.acceleration_rms_after_contact == pytest.approx(0.5)  # only joint 0 touched
    assert both.acceleration_jumps == 3
    assert both.rest_time is None and both.rest_gap is None  # joint 1 never rests
    first = settling_metrics(T, Q, DQ, DDQ, LIMITS, [0])
    assert (first.rest_time, first.rest_gap, first.rest_gap_relative) == (0.5, 0.0, 0.0)
    assert first.acceleration_jumps == 0
    assert SettlingMetrics.from_dict(first.to_dict()) == first
    second = settling_metrics(T, Q, DQ, DDQ, LIMITS, [1])
    assert second.acceleration_rms_after_contact is None
    with pytest.raises(ValueError, match="at least one joint"):
        settling_metrics(T, Q, DQ, DDQ, LIMITS, [])


def test_contact_is_within_the_contact_distance_of_either_limit():
    distance = CONTACT_DISTANCE * (LIMITS.q_max - LIMITS.q_min)  # 2e-6 and 4e-6
    near = LIMITS.q_min + 0.5 * distance
    far = LIMITS.q_min + 2.0 * distance
    low = np.array([[0.0, 0.0], [far[0], near[1]], [near[0], 0.0]])
    high = np.array([[0.5, 0.5], [0.5, 0.5], [0.5, LIMITS.q_max[1] - 0.5 * distance[1]]])
    np.testing.assert_array_equal(contact_steps(low, high, LIMITS), [2, 1])
    np.testing.assert_array_equal(contact_steps(low[:2], high[:2], LIMITS), [-1, 1])


def test_contact_is_seen_between_samples():
    # From 0.995 at 0.2 rad/s braking at -2 rad/s^2 for 0.5 s: both samples (0.995, 0.845)
    # are inside, the apex 0.995 + 0.04 / 4 = 1.005 at t = 0.1 s is beyond q_max.
    t, q, dq = [0.0, 0.5], [[0.995, 0.0], [0.845, 0.0]], [[0.2, 0.0], [-0.8, 0.0]]
    metrics = settling_metrics(t, q, dq, [[-2.0, 0.0]], LIMITS, [0])
    assert metrics.per_joint.contact_time == [0.0, None]


def test_jumps_count_changes_beyond_half_the_range_with_the_previous_command():
    ddq = np.array([[2.0, 1.0], [-0.5, -1.0], [1.9, 1.0]])
    np.testing.assert_array_equal(acceleration_jumps(ddq, LIMITS), [2, 0])  # 2.5, 2.4; 2, 2
    np.testing.assert_array_equal(acceleration_jumps(ddq, LIMITS, [-1.0, 1.0]), [3, 0])


def test_rest_needs_both_tolerances_to_the_end():
    tolerance = REST_TOLERANCE * LIMITS.dq_max[0]
    dq = np.array([[1.0, 0.0], [0.5 * tolerance, 0.0], [0.0, 0.0], [-0.5 * tolerance, 0.0]])
    ddq = np.array([[-1.0, 0.0], [0.0, 0.0], [0.0, 3.0 * REST_TOLERANCE * 2.0]])
    np.testing.assert_array_equal(rest_steps(dq, ddq, LIMITS), [1, -1])
    dq[-1, 0] = 2.0 * tolerance  # the last sample moves: never at rest
    np.testing.assert_array_equal(rest_steps(dq, ddq, LIMITS)[0], -1)
    moving_then_still = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.0], [0.0, 0.0]])
    ddq[-1, 1] = 0.0
    np.testing.assert_array_equal(rest_steps(moving_then_still, ddq, LIMITS), [2, 0])


def test_rest_gaps_are_to_the_nearest_limit_negative_beyond():
    np.testing.assert_allclose(rest_gaps([0.75, -1.5], LIMITS), [0.25, 0.5])
    np.testing.assert_allclose(rest_gaps([1.1, -2.5], LIMITS), [-0.1, -0.5])


def test_step_extrema_cover_every_piece_of_a_step():
    # One step of two pieces of 0.25 s, one joint: first at +1 rad/s with -4 rad/s^2 (apex
    # 0.125 at 0.25 s), then from rest at -4 rad/s^2 (down to 0.125 - 0.125 = 0).
    q_sub, dq_sub, ddq_sub = [[0.0], [0.125]], [[1.0], [0.0]], [[-4.0], [-4.0]]
    low, high = step_extrema(q_sub, dq_sub, ddq_sub, 0.25, 1)
    np.testing.assert_allclose(low, [[0.0]])
    np.testing.assert_allclose(high, [[0.125]])
