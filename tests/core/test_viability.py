"""The viability kernel (core.nominal.viability): eqs. (8)-(10), condition (11) and its remedy."""

import math
from fractions import Fraction

import core_reference as ref
import numpy as np
import pytest
from core_support import limits_of

from core import JointLimits, is_viable, satisfies_discretization_condition
from core.paper import (
    braking_drop,
    limits_satisfying_discretization_condition,
    max_viable_velocity,
    min_viable_velocity,
)

FIG3 = ref.FIG3
LIMITS3 = JointLimits(-0.5, 0.5, 2.0, 10.0)


# --------------------------------------------------------------------------------------------
# Eqs. (8)-(9)
# --------------------------------------------------------------------------------------------


def test_viable_velocities_hand_cases():
    # Eq. (8) sqrt(2 * 10 * (0.5 - q)) and eq. (9) -sqrt(2 * 10 * (q + 0.5)).
    q = np.array([-0.5, -0.3, 0.0, 0.45, 0.5])
    np.testing.assert_allclose(
        max_viable_velocity(q, LIMITS3),
        [math.sqrt(20.0), 4.0, math.sqrt(10.0), 1.0, 0.0],
        rtol=1e-14,
    )
    np.testing.assert_allclose(
        min_viable_velocity(q, LIMITS3),
        [0.0, -2.0, -math.sqrt(10.0), -math.sqrt(19.0), -math.sqrt(20.0)],
        rtol=1e-14,
    )


def test_viable_velocities_beyond_the_limits_are_zero():
    assert max_viable_velocity(np.array([0.6]), LIMITS3)[0] == 0.0
    assert min_viable_velocity(np.array([-0.6]), LIMITS3)[0] == 0.0


def test_viable_velocities_use_the_braking_acceleration():
    # Toward q_max the joint brakes with |ddq_min| = 5, toward q_min with ddq_max = 20.
    limits = JointLimits(-1.0, 0.5, 3.0, 20.0, -5.0)
    assert max_viable_velocity(np.array([0.0]), limits)[0] == pytest.approx(math.sqrt(5.0))
    assert min_viable_velocity(np.array([0.0]), limits)[0] == pytest.approx(-math.sqrt(40.0))


def test_viable_velocities_match_the_reference_on_random_states():
    joints = [FIG3, ref.FIG4, ref.Joint(-0.3, 0.7, 1.5, 4.0, -30.0)]
    limits = limits_of(*joints)
    q = np.random.default_rng(51).uniform(-2.0, 2.0, (100, 3))
    for j, joint in enumerate(joints):
        np.testing.assert_allclose(
            max_viable_velocity(q, limits)[:, j], ref.max_viable_velocity(q[:, j], joint)
        )
        np.testing.assert_allclose(
            min_viable_velocity(q, limits)[:, j], ref.min_viable_velocity(q[:, j], joint)
        )


# --------------------------------------------------------------------------------------------
# Eq. (10)
# --------------------------------------------------------------------------------------------

VIABILITY_CASES = [
    # q, dq, viable: (q, dq) in F and dq between (9) and (8)
    (0.0, 0.0, True),
    (0.0, 2.0, True),  # |dq| = dq_max
    (0.0, 2.0 + 1e-12, False),
    (0.3, 1.8, True),  # below sqrt(4) = 2
    (0.3, 2.0, True),  # on (8), and on the velocity limit
    (0.45, 1.5, False),  # above sqrt(1)
    (-0.3, -2.0, True),
    (-0.45, -1.5, False),
    (0.5, 0.0, True),
    (0.5, 1e-12, False),
    (0.5 + 1e-12, 0.0, False),
    (-0.5 - 1e-12, 0.0, False),
]


@pytest.mark.parametrize(("q", "dq", "viable"), VIABILITY_CASES)
def test_is_viable_hand_cases(q, dq, viable):
    assert ref.exactly_viable(FIG3, q, dq) is viable  # the reference agrees with the table
    assert bool(is_viable(np.array([q]), np.array([dq]), LIMITS3)[0]) is viable


def test_is_viable_on_the_exact_boundary():
    # dq = 1 = sqrt(2 * 8 * (0.5 - 0.4375)) exactly: on the boundary, viable; one ulp more is not.
    limits = JointLimits(-0.5, 0.5, 2.0, 8.0)
    assert is_viable([0.4375], [1.0], limits)[0]
    assert not is_viable([0.4375], [np.nextafter(1.0, 2.0)], limits)[0]
    assert is_viable([-0.4375], [-1.0], limits)[0]


def test_is_viable_matches_the_exact_reference():
    joints = [FIG3, ref.FIG4, ref.Joint(-1.0, 0.5, 3.0, 20.0, -5.0)]
    limits = limits_of(*joints)
    rng = np.random.default_rng(52)
    q = rng.uniform(-2.2, 2.2, (400, 3))
    dq = rng.uniform(-3.5, 3.5, (400, 3))
    got = is_viable(q, dq, limits)
    expected = np.array(
        [[ref.exactly_viable(joints[j], q[i, j], dq[i, j]) for j in range(3)] for i in range(400)]
    )
    assert expected.any() and not expected.all()
    np.testing.assert_array_equal(got, expected)


def test_is_viable_tolerance_relaxes_each_inequality():
    tol = 1e-6
    q = np.array([0.5 + tol / 2, 0.0, 0.3, -0.5 - tol / 2])
    dq = np.array([0.0, 2.0 + tol / 2, 2.0 + tol / 2, 0.0])
    assert not is_viable(q, dq, LIMITS3).any()
    assert is_viable(q, dq, LIMITS3, tol=tol).all()
    assert not is_viable(q + np.array([tol, 0, 0, -tol]), dq, LIMITS3, tol=tol)[[0, 3]].any()


def test_is_viable_broadcasts():
    limits = limits_of(FIG3, ref.FIG4)
    q = np.zeros((5, 3, 2))
    assert is_viable(q, np.array([0.0, 1.0]), limits).shape == (5, 3, 2)


# --------------------------------------------------------------------------------------------
# Condition (11)
# --------------------------------------------------------------------------------------------


def test_discretization_condition_hand_cases():
    # dt = 1/8, ddq_max = 8: dt ddq_max = 1 and dt^2 ddq_max = 1/8, all binary-exact.
    eps = 2.0**-20
    limits = JointLimits(
        q_min=[0.0, 0.0, 0.0, 0.0, 0.0],
        q_max=[1.0, 0.125, 0.125 - eps, 1.0, 1.0],
        dq_max=[1.0, 5.0, 5.0, 1.0 - eps, 1.0 + eps],
        ddq_max=8.0,
    )
    expected = [True, True, False, False, True]
    np.testing.assert_array_equal(satisfies_discretization_condition(limits, 0.125), expected)


def test_discretization_condition_paper_numbers():
    # "even assuming dt = 0.1 s, to violate (11) we would need either dq_max more than 10
    # times smaller than ddq_max, or q_max - q_min at least 100 times smaller".
    limits = JointLimits([-0.5, -0.5, -0.5], [0.5, 0.5, -0.45], [2.0, 0.9, 2.0], 10.0)
    np.testing.assert_array_equal(satisfies_discretization_condition(limits, 0.1), [1, 0, 0])
    assert ref.paper_condition_11(FIG3, 0.1) and not ref.paper_condition_11(FIG3, 0.3)


def test_discretization_condition_matches_the_paper_on_random_symmetric_limits():
    rng = np.random.default_rng(53)
    n = 2000
    q_min = rng.uniform(-5, 5, n)
    span = 10 ** rng.uniform(-3, 1, n)
    dq_max = 10 ** rng.uniform(-2, 2, n)
    ddq_max = 10 ** rng.uniform(-1, 4, n)
    limits = JointLimits(q_min, q_min + span, dq_max, ddq_max)
    for dt in (0.1, 0.01, 1e-3):
        got = satisfies_discretization_condition(limits, dt)
        joints = [ref.Joint(q_min[i], limits.q_max[i], dq_max[i], ddq_max[i]) for i in range(n)]
        expected = np.array([ref.paper_condition_11(j, dt) for j in joints])
        # Away from equality (where rounding decides), the two agree.
        margin = np.minimum(
            abs(limits.q_max - q_min - dt * dt * ddq_max) / (dt * dt * ddq_max),
            abs(dq_max - dt * ddq_max) / (dt * ddq_max),
        )
        clear = margin > 1e-12
        assert clear.sum() > 0.99 * n and expected.any() and not expected.all()
        np.testing.assert_array_equal(got[clear], expected[clear])


@pytest.mark.parametrize(
    ("brake", "accelerate"), [(1.0, 1.0), (3.0, 1.0), (2.5, 1.0), (1.0, 2.5), (7.0, 0.3)]
)
def test_braking_drop_equals_the_simulated_worst_case(brake, accelerate):
    for dt in (0.1, 0.01):
        expected = ref.simulated_braking_drop(brake, accelerate, dt)
        assert braking_drop(brake, accelerate, dt) == pytest.approx(expected, rel=1e-14)
    # Symmetric limits: the paper's q_max - q_discr = dt^2 ddq_max.
    assert braking_drop(10.0, 10.0, 0.1) == pytest.approx(0.1, rel=1e-14)


def test_discretization_condition_for_asymmetric_limits_matches_the_simulation():
    rng = np.random.default_rng(54)
    n = 500
    q_min = rng.uniform(-5, 5, n)
    span = 10 ** rng.uniform(-3, 0, n)
    dq_max = 10 ** rng.uniform(-2, 1, n)
    ddq_max = 10 ** rng.uniform(0, 3, n)
    ddq_min = -ddq_max * 10 ** rng.uniform(-1, 1, n)
    limits = JointLimits(q_min, q_min + span, dq_max, ddq_max, ddq_min)
    dt = 0.01
    got = satisfies_discretization_condition(limits, dt)
    joints = [
        ref.Joint(q_min[i], limits.q_max[i], dq_max[i], ddq_max[i], ddq_min[i]) for i in range(n)
    ]
    expected = np.array([ref.general_condition_11(j, dt) for j in joints])
    drops = np.array(
        [
            max(
                ref.simulated_braking_drop(j.brake_up, j.brake_down, dt),
                ref.simulated_braking_drop(j.brake_down, j.brake_up, dt),
            )
            for j in joints
        ]
    )
    margin = np.minimum(
        abs(limits.q_max - q_min - drops) / drops,
        abs(dq_max - dt * np.maximum(ddq_max, -ddq_min)) / dq_max,
    )
    clear = margin > 1e-12
    assert clear.sum() > 0.99 * n and expected.any() and not expected.all()
    np.testing.assert_array_equal(got[clear], expected[clear])


def test_remedy_scales_only_the_violating_joints_to_equality():
    dt = 0.1
    # Joint 0 satisfies (11); joint 1 violates the velocity inequality (dq_max < dt ddq_max);
    # joint 2 the position one (span < dt^2 ddq_max); joint 3 both, the position one binding.
    limits = JointLimits(
        q_min=[-0.5, -0.5, 0.0, 0.0],
        q_max=[0.5, 0.5, 0.05, 0.02],
        dq_max=[2.0, 0.3, 2.0, 0.5],
        ddq_max=[10.0, 10.0, 10.0, 10.0],
    )
    assert satisfies_discretization_condition(limits, dt).tolist() == [True, False, False, False]
    fixed = limits_satisfying_discretization_condition(limits, dt)
    # By hand: ddq_max' = min(ddq_max, dq_max / dt, (q_max - q_min) / dt^2).
    expected = [10.0, 0.3 / dt, 0.05 / dt**2, min(0.5 / dt, 0.02 / dt**2)]
    np.testing.assert_allclose(fixed.ddq_max, expected, rtol=1e-14)
    np.testing.assert_allclose(fixed.ddq_min, -np.array(expected), rtol=1e-14)
    assert fixed.ddq_max[0] == 10.0 and fixed.ddq_min[0] == -10.0  # unchanged
    for name in ("q_min", "q_max", "dq_max"):
        np.testing.assert_array_equal(getattr(fixed, name), getattr(limits, name))
    # Equality at the binding inequality of (11).
    assert dt * fixed.ddq_max[1] == pytest.approx(0.3, rel=1e-15)
    assert dt**2 * fixed.ddq_max[2] == pytest.approx(0.05, rel=1e-15)
    assert dt**2 * fixed.ddq_max[3] == pytest.approx(0.02, rel=1e-15)


def test_remedy_for_asymmetric_limits_keeps_the_ratio_and_binds():
    dt = 0.05
    # Joint 0 violates the velocity inequality (0.5 < 0.05 * 40), joint 1 the position one:
    # braking at 30 then stopping at 10 per step overshoots by 0.15 > 0.1.
    limits = JointLimits([-1.0, -0.05], [1.0, 0.05], [0.5, 5.0], [20.0, 30.0], [-40.0, -10.0])
    assert not satisfies_discretization_condition(limits, dt).any()
    fixed = limits_satisfying_discretization_condition(limits, dt)
    np.testing.assert_allclose(fixed.ddq_min / fixed.ddq_max, [-2.0, -1.0 / 3.0], rtol=1e-14)
    assert np.all(fixed.ddq_max < limits.ddq_max)
    for j in range(2):
        joint = ref.Joint(
            fixed.q_min[j], fixed.q_max[j], fixed.dq_max[j], fixed.ddq_max[j], fixed.ddq_min[j]
        )
        velocity_gap = joint.dq_max - dt * joint.acc_scale
        span_gap = (
            joint.q_max
            - joint.q_min
            - max(
                ref.simulated_braking_drop(joint.brake_up, joint.brake_down, dt),
                ref.simulated_braking_drop(joint.brake_down, joint.brake_up, dt),
            )
        )
        # Satisfied (to rounding), with equality in one of the two inequalities.
        assert min(velocity_gap / joint.dq_max, span_gap) > -1e-14
        assert min(abs(velocity_gap) / joint.dq_max, abs(span_gap)) < 1e-14


@pytest.mark.parametrize(
    ("q_max", "dq_max"),
    [
        (1.0, 1.1),  # velocity inequality binds: ddq_max' = 1.1 / 0.1
        (0.9, 1e6),  # position inequality binds: ddq_max' = 0.9 / 0.1^2
    ],
)
def test_remedy_output_satisfies_condition_11(q_max, dq_max):
    # Found while writing these tests (see the report): the remedy rounds the binding
    # quotient to nearest, so the result can violate (11) by one ulp. With q_min = 0 and
    # dt = 0.1 the output is ddq_max' = 11.000000000000002 (then dt ddq_max' =
    # 1.1000000000000003 > 1.1) and 90.0 (then dt^2 ddq_max' > 0.9 for the float dt: checked
    # below in exact rational arithmetic), and satisfies_discretization_condition rejects it.
    dt = 0.1
    limits = JointLimits(0.0, q_max, dq_max, 1e6)
    fixed = limits_satisfying_discretization_condition(limits, dt)
    ddq = Fraction(float(fixed.ddq_max[0]))
    exact_ok = Fraction(q_max) >= Fraction(dt) ** 2 * ddq and Fraction(dq_max) >= Fraction(dt) * ddq
    assert exact_ok, float(ddq)
    assert satisfies_discretization_condition(fixed, dt).all()
