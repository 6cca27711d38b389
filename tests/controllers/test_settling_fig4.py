"""The settling bounds in the Fig. 4 loop (Section V-A): no limit broken, the first joint at
rest at q_max in finitely many steps; Algorithm 3 itself still chatters there (Fig. 4c).

Rest is checked on the arrays directly, not through :mod:`controllers.settling`."""

import numpy as np
import pytest

from controllers.scenarios.joint_space import fig4_scenario
from controllers.simulation import acceleration_violation, position_violation, velocity_violation

TOLERANCE = 1e-9
REST = 1e-9
REST_GAP = 1e-6


@pytest.fixture(scope="module")
def fig4():
    return fig4_scenario()


@pytest.fixture(scope="module")
def runs(fig4):
    return {method: fig4.simulate(method) for method in ("viability", "viability_settle")}


def _still_from(trajectory, limits, j: int) -> int | None:
    """The first step from which joint ``j``'s velocity and command stay within the rest
    tolerances to the end (``None``: never)."""
    dq, ddq = trajectory.dq[:, j], trajectory.ddq[:, j]
    for k in range(len(ddq)):
        if np.all(np.abs(dq[k:]) <= REST * limits.dq_max[j]) and np.all(
            np.abs(ddq[k:]) <= REST * limits.ddq_max[j]
        ):
            return k
    return None


def test_the_settling_bounds_break_no_limit(fig4, runs):
    tr, limits = runs["viability_settle"], fig4.limits
    start = (tr.q[:-1], tr.dq[:-1], tr.ddq)
    assert position_violation(*start, tr.dt, limits).max() <= TOLERANCE  # continuous time
    assert velocity_violation(tr.dq[:-1], tr.ddq, tr.dt, limits).max() <= TOLERANCE
    assert acceleration_violation(tr.ddq, limits).max() <= TOLERANCE


def test_the_settling_bounds_bring_the_first_joint_to_rest_at_q_max(fig4, runs):
    tr, limits = runs["viability_settle"], fig4.limits
    rest = _still_from(tr, limits, 0)
    assert rest is not None and rest < fig4.n_steps // 2  # finitely many steps, well inside
    span = limits.q_max[0] - limits.q_min[0]
    assert abs(tr.q[-1, 0] - limits.q_max[0]) <= REST_GAP * span
    assert np.all(np.abs(tr.q[rest:, 0] - limits.q_max[0]) <= REST_GAP * span)


def test_algorithm_3_still_chatters_at_q_max(fig4, runs):
    tr, limits = runs["viability"], fig4.limits
    half_range = 0.5 * (limits.ddq_max - limits.ddq_min)
    jumps = np.count_nonzero(np.abs(np.diff(tr.ddq, axis=0)) > half_range)
    assert fig4.n_steps == 400 and jumps > 100
    assert _still_from(tr, limits, 0) is None
    assert position_violation(tr.q[:-1], tr.dq[:-1], tr.ddq, tr.dt, limits).max() <= np.spacing(
        limits.q_max[0]
    )
