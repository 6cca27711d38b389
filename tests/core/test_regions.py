"""The regions of Fig. 3 (core.nominal.regions): the constraint that sets the upper bound."""

import core_reference as ref
import numpy as np
import pytest

from core import JointLimits
from core.paper import Region, lower_bound_region, upper_bound_region

FIG3, DT = ref.FIG3, 0.1
LIMITS = JointLimits(-0.5, 0.5, 2.0, 10.0)


def reference_regions(q, dq, joint=FIG3, dt=DT):
    """Fig. 3 computed independently, with a tie flag where two bounds are within 1e-7 (or
    the state is within 1e-9 of one of the curves (8), (9) and their mirrors).

    0: faster than accelerating from rest at the opposite limit allows (Fig. 1's implicit
    position-acceleration boundary); 1: outside Vc; otherwise the constraint of (12) with the
    smallest single-constraint upper bound, each found by float bisection of its own test.
    """
    q, dq = np.broadcast_arrays(np.asarray(q, float), np.asarray(dq, float))
    big = 1e4
    lo, hi = np.full(q.shape, -big), np.full(q.shape, big)

    def position_ok(a):
        return ref.step_position_extrema(q, dq, a, dt)[1] <= joint.q_max

    def viability_ok(a):
        q_next, w = ref.integrate(q, dq, a, dt)
        return w <= np.sqrt(2 * joint.brake_up * np.maximum(joint.q_max - q_next, 0.0))

    position = ref.vector_supremum(position_ok, lo, hi)
    viability = ref.vector_supremum(viability_ok, lo, hi)
    velocity = (joint.dq_max - dq) / dt
    acceleration = np.full(q.shape, joint.ddq_max)
    bounds = np.stack([position, velocity, acceleration, viability])  # regions 2, 3, 4, 5
    region = 2 + np.argmin(bounds, axis=0)
    ordered = np.sort(bounds, axis=0)
    tie = ordered[1] - ordered[0] < 1e-7
    fastest_up = np.sqrt(2 * joint.brake_down * np.maximum(q - joint.q_min, 0.0))
    fastest_down = np.sqrt(2 * joint.brake_up * np.maximum(joint.q_max - q, 0.0))
    reachable = (dq <= fastest_up) & (dq >= -fastest_down)
    region = np.where(reachable, region, 0)
    pairs = zip(q.flat, dq.flat, strict=True)
    viable = np.array([ref.exactly_viable(joint, a, b) for a, b in pairs])
    region = np.where(viable.reshape(q.shape), region, 1)
    # States within rounding of a boundary between regions 0, 1 and the rest are ties too.
    curves = [fastest_up, -fastest_down, -fastest_up, fastest_down]
    near_curve = np.minimum.reduce([abs(dq - c) for c in curves]) < 1e-9
    return region, (tie & (region >= 2)) | near_curve


def grid(n_q=81, n_dq=81):
    return np.meshgrid(np.linspace(-0.5, 0.5, n_q), np.linspace(-2.0, 2.0, n_dq))


def test_every_region_of_fig_3_appears():
    q, dq = grid()
    regions = upper_bound_region(q, dq, LIMITS, DT)
    assert regions.shape == q.shape
    assert set(np.unique(regions).tolist()) == {0, 1, 2, 3, 4, 5}


def test_regions_match_an_independent_classification():
    q, dq = grid()
    got = upper_bound_region(q, dq, LIMITS, DT)
    expected, tie = reference_regions(q, dq)
    assert tie.mean() < 0.05
    np.testing.assert_array_equal(got[~tie], expected[~tie])
    # With asymmetric limits too.
    joint = ref.Joint(-0.5, 0.5, 2.0, 10.0, -4.0)
    limits = JointLimits(-0.5, 0.5, 2.0, 10.0, -4.0)
    got = upper_bound_region(q, dq, limits, DT)
    expected, tie = reference_regions(q, dq, joint)
    np.testing.assert_array_equal(got[~tie], expected[~tie])


SPOTS = [
    # (q, dq, region), each worked out in test_acceleration_bounds / by the definitions:
    (0.0, 0.0, Region.ACCELERATION),  # +-10 is tighter than 100, 20, 27
    (0.0, 1.95, Region.VELOCITY),  # (2 - 1.95) / 0.1 = 0.5
    (0.49, 0.3, Region.POSITION),  # apex bound -4.5
    (0.3, 1.8, Region.VIABILITY),  # 5 sqrt(9.8) - 23 = -7.35
    (-0.45, 1.5, Region.UNREACHABLE),  # from rest at q_min: sqrt(2 * 10 * 0.05) = 1 < 1.5
    (0.45, 1.5, Region.NOT_VIABLE),  # sqrt(2 * 10 * 0.05) = 1 < 1.5
    (0.0, 3.5, Region.NOT_VIABLE),  # beyond dq_max
]


@pytest.mark.parametrize(("q", "dq", "region"), SPOTS)
def test_spot_states(q, dq, region):
    assert upper_bound_region(np.array([q]), np.array([dq]), LIMITS, DT)[0] == region
    # The lower-bound region is that of the mirrored state (the joint is symmetric).
    assert lower_bound_region(np.array([-q]), np.array([-dq]), LIMITS, DT)[0] == region


def test_lower_bound_region_with_asymmetric_limits():
    # lower_bound_region(q, dq) is upper_bound_region of the mirrored joint, built by hand.
    limits = JointLimits(-1.0, 0.5, 3.0, 20.0, -5.0)
    mirror = JointLimits(-0.5, 1.0, 3.0, 5.0, -20.0)
    q, dq = np.meshgrid(np.linspace(-1.0, 0.5, 31), np.linspace(-3.0, 3.0, 31))
    got = lower_bound_region(q, dq, limits, DT)
    np.testing.assert_array_equal(got, upper_bound_region(-q, -dq, mirror, DT))
    assert len(np.unique(got)) >= 4
