"""The shared mathematics of the truncated problem (4), verify.oracles.horizon_problem."""

import math

import numpy as np
import pytest

from verify.oracles.horizon_problem import (
    certificate,
    first_step_bounds,
    frame_limits,
    from_frame,
    horizon_length,
    in_feasible_set,
    position_margins,
    recursion_residuals,
    to_frame,
)
from verify.sets.definition import ParameterSet

pytestmark = pytest.mark.slow

FIG3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)


def _certified(c0, c1, c2, h):
    """Whether some mu >= 0 satisfies the certificate, by a scan of mu plus the best mu.

    For fixed coefficients ``4 y z - x^2`` is concave in ``mu`` with maximiser
    ``h c1 + 2 c0``; ``z`` grows with ``mu``, so the scan covers the larger values too.
    """
    best = max(h * c1 + 2.0 * c0, 0.0)
    mu = np.concatenate([[best], np.linspace(0.0, 10.0 * (abs(best) + abs(h * c1) + 1.0), 4001)])
    x, y, z = certificate(c0, c1, c2, mu, h)
    return bool(np.any((y >= 0) & (z >= 0) & (x * x <= 4.0 * y * z)))


def test_certificate_is_exactly_nonnegativity_on_the_step():
    """``docs/design.md``, "continuous-time position limits": c0 + c1 t + c2 t^2 >= 0 on [0, h]
    iff the certificate holds for some mu.
    """
    rng = np.random.default_rng(3)
    h = 0.1
    t = np.linspace(0.0, h, 20001)
    checked = 0
    for _ in range(1500):
        c0 = rng.uniform(-0.05, 1.0) * 10.0 ** rng.uniform(-3, 0)
        c1, c2 = rng.normal(0.0, 2.0), rng.normal(0.0, 20.0)
        lowest = np.min(c0 + c1 * t + c2 * t * t)
        if abs(lowest) < 1e-6:  # too close to call on a finite t grid
            continue
        assert _certified(c0, c1, c2, h) == (lowest >= 0), (c0, c1, c2, lowest)
        checked += 1
    assert checked > 1000


def test_certificate_of_a_tangent_step_is_on_the_cone_boundary():
    """A margin touching zero inside the step (an active limit) has x^2 = 4 y z, mu = 0."""
    h, dq, a = 0.1, 0.5, -10.0  # peak at t = 0.05, margin 0 there
    c0 = dq * dq / (2.0 * -a)
    x, y, z = certificate(c0, -dq, -0.5 * a, 0.0, h)
    assert x * x == pytest.approx(4.0 * y * z)
    assert not _certified(c0 * (1.0 - 1e-6), -dq, -0.5 * a, h)


def test_recursion_residuals_vanish_on_eq_1():
    rng = np.random.default_rng(0)
    dt, a = 0.1, rng.uniform(-10.0, 10.0, 6)
    q, dq = [0.1], [0.3]
    for a_k in a:  # eq. (1), step by step
        q.append(q[-1] + dt * dq[-1] + 0.5 * dt * dt * a_k)
        dq.append(dq[-1] + dt * a_k)
    for residual in recursion_residuals(np.array(q), np.array(dq), a, dt):
        np.testing.assert_allclose(residual, 0.0, atol=1e-15)


def test_position_margins_are_the_distances_to_the_limits_inside_a_step():
    q, dq, a, t = 0.2, -0.7, 3.0, 0.037
    position = q + t * dq + 0.5 * t * t * a  # eq. (5)
    margins = position_margins(q, dq, a, FIG3.limits)
    c0, c1, c2 = margins["upper"]
    assert c0 + c1 * t + c2 * t * t == pytest.approx(FIG3.q_max - position)
    c0, c1, c2 = margins["lower"]
    assert c0 + c1 * t + c2 * t * t == pytest.approx(position - FIG3.q_min)


def test_horizon_length_defaults_to_n_star():
    assert horizon_length(FIG3) == FIG3.stopping_steps == 4
    assert horizon_length(FIG3, 9) == 9
    with pytest.raises(ValueError, match="at least one step"):
        horizon_length(FIG3, 0)


def test_feasible_set_is_eq_3():
    assert in_feasible_set(0.5, -2.0, FIG3.limits)
    assert not in_feasible_set(0.5 + 1e-12, 0.0, FIG3.limits)
    assert not in_feasible_set(0.0, 2.0 + 1e-12, FIG3.limits)


def _first_step_sampled(q, dq, limits, h):
    """The step-0 interval of a_0 from (5) sampled at geometric times (an outer estimate)."""
    t = h * np.geomspace(1e-9, 1.0, 200001)
    up = np.min(2.0 * ((limits.q_max[0] - q) - dq * t) / (t * t))
    lo = np.max(-2.0 * ((q - limits.q_min[0]) + dq * t) / (t * t))
    return lo, up


@pytest.mark.parametrize(
    ("q", "dq", "binds"),
    [
        (0.47, 0.7, "peak"),  # peak inside the step: -v^2 / (2 m)
        (0.3, 1.5, "end"),  # 2 (m - v h) / h^2
        (0.45, 0.5, "end"),
        (0.5 - 1e-10, 1e-5, "peak"),  # a hair from the limit, approached slowly
        (0.5, -0.3, "end"),  # on the limit, leaving it
        (0.0, 0.0, "end"),
    ],
)
def test_first_step_bounds_is_the_exact_step_0_constraint(q, dq, binds):
    """The closed form matches (5) over [0, h], from above by at most the sampling error."""
    h = FIG3.dt
    for sign in (1.0, -1.0):  # the lower limit is the mirror of the upper one
        lo, hi = first_step_bounds(sign * q, sign * dq, FIG3.limits, h)
        lo_s, hi_s = _first_step_sampled(sign * q, sign * dq, FIG3.limits, h)
        lo_s, hi_s = np.clip([lo_s, hi_s], -FIG3.ddq_max, FIG3.ddq_max)  # |a_0| <= ddq_max
        if sign < 0:
            lo, hi, lo_s, hi_s = -hi, -lo, -hi_s, -lo_s
        assert hi <= hi_s and hi_s - hi <= 1e-6 * abs(hi) + 1e-9, (binds, hi, hi_s)
        assert lo >= lo_s and lo - lo_s <= 1e-6 * abs(lo) + 1e-9, (binds, lo, lo_s)
        if binds == "peak":
            m, v = FIG3.q_max - q, dq
            assert v * h >= 2.0 * m and hi == pytest.approx(-v * v / (2.0 * m), rel=1e-12)


def test_first_step_bounds_leaving_f_at_once_is_empty():
    """At the limit moving outward no a_0 keeps step 0 inside: the interval is empty."""
    lo, hi = first_step_bounds(FIG3.q_max, 1e-9, FIG3.limits, FIG3.dt)
    assert hi == -math.inf and lo == -FIG3.ddq_max
    lo, hi = first_step_bounds(FIG3.q_min, -1e-9, FIG3.limits, FIG3.dt)
    assert lo == math.inf and hi == FIG3.ddq_max
    assert first_step_bounds(FIG3.q_max, 0.0, FIG3.limits, FIG3.dt) == (-FIG3.ddq_max, 0.0)
    # Far from the limits the step-0 constraint is loose: the acceleration limits remain.
    assert first_step_bounds(0.0, 0.0, FIG3.limits, FIG3.dt) == (-FIG3.ddq_max, FIG3.ddq_max)


def test_near_limit_frame_is_exact_and_mirrors_the_lower_limit():
    params = ParameterSet("s0", -1.70167993878, 1.70167993878, 1.5, 12.0, 0.01)
    limits = frame_limits(params)
    assert limits.q_min[0] == -(params.q_max - params.q_min) and limits.q_max[0] == 0.0
    q = -1.701538058788125  # 1.4e-4 rad above q_min: mirrored, the margin to the last bit
    q0, dq0, mirrored = to_frame(q, -0.055, params)
    assert mirrored and dq0 == 0.055 and -q0 == q - params.q_min
    q0, dq0, mirrored = to_frame(1.7, 0.2, params)
    assert not mirrored and (q0, dq0) == (1.7 - params.q_max, 0.2)
    assert from_frame(-1.0, 2.0, True) == (-2.0, 1.0)
    assert from_frame(-1.0, 2.0, False) == (-1.0, 2.0)
