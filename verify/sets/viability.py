"""The set of states a campaign checks a parameter set on: ``Vc`` or the robust kernel.

For a nominal set it is ``Vc`` (eqs. (8)-(10)) and the closed form is Algorithm 3. For a
robust set (:attr:`verify.sets.definition.ParameterSet.robust`) the states are *measured* ones,
``(q_hat, dq_hat)``, and the closed form is :func:`core.robust_acc_bounds`. A measured
state is *viable* when every true state of its estimation box
``[q_hat -+ eq] x [dq_hat -+ edq]`` lies in the robust kernel ``K_E``: ``Vc`` with the
braking ``b = ddq_max - E`` (the worst error ``+-E`` pushes toward the limit;
``docs/robust_bounds.md``). ``K_E`` is a down-set in the upper constraints (8) and an up-set
in the lower ones (9), so the box is in it iff its upper corner ``(q_hat + eq, dq_hat +
edq)`` satisfies the upper ones and its lower corner the lower ones: in measured
coordinates the boundary of the kernel is ``Vc`` of the braking limits shifted by the
errors (:func:`upper_edge`, :func:`lower_edge`), the velocity limit is ``dq_max - edq`` and
the position limits ``q_min + eq``, ``q_max - eq`` (:func:`measured_box`). The corners are
evaluated as the closed form evaluates them (:func:`side_margins`: distance to the limit,
then the error), so that a state on the boundary is inside or outside for both alike. With
all errors zero every function here is its nominal counterpart.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

import core
import core.paper
from verify.sets.definition import ParameterSet, one_joint_limits
from verify.models.robust.keys import StateErrors, braking, error_bounds, is_robust


def braking_limits(params: ParameterSet) -> core.JointLimits:
    """The one-joint limits with ``ddq_max - E``: their ``Vc`` is the robust kernel ``K_E``."""
    return one_joint_limits(params.q_min, params.q_max, params.dq_max, braking(params))


def measured_box(params: ParameterSet) -> tuple[float, float, float]:
    """``(q_lo, q_hi, dq_cap)``: the extreme measured positions and speed whose box fits in ``F``.

    The largest ``q_hi`` with ``(q_max - q_hi) - eq >= 0``, as the closed form evaluates the
    upper corner (:func:`side_margins`), and likewise ``q_lo`` and ``dq_cap`` (with
    ``dq_cap + edq <= dq_max``): ``q_max - eq`` rounded can put the corner an ulp beyond the
    limit.
    """
    errors = StateErrors.of(params)
    eq, edq = errors.q, errors.dq
    q_hi, q_lo, cap = params.q_max - eq, params.q_min + eq, params.dq_max - edq
    while (params.q_max - q_hi) - eq < 0.0:
        q_hi = math.nextafter(q_hi, -math.inf)
    while (q_lo - params.q_min) - eq < 0.0:
        q_lo = math.nextafter(q_lo, math.inf)
    while cap + edq > params.dq_max:
        cap = math.nextafter(cap, -math.inf)
    return q_lo, q_hi, cap


def side_margins(q, dq, params: ParameterSet):
    """``(m_up, v_up, m_lo, v_lo)``: each side's worst corner as distance and speed to its limit.

    ``m_up = (q_max - q) - eq`` and ``v_up = dq + edq`` (the upper corner), ``m_lo =
    (q - q_min) - eq`` and ``v_lo = -(dq - edq)`` (the lower corner, mirrored), in the order of
    operations of the closed form: the difference to the nearer limit is exact.
    """
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    errors = StateErrors.of(params)
    eq, edq = errors.q, errors.dq
    return (params.q_max - q) - eq, dq + edq, (q - params.q_min) - eq, edq - dq


def _braking_speed(margin: np.ndarray, params: ParameterSet) -> np.ndarray:
    """``sqrt(2 b m)`` of (8)-(9) with ``b = ddq_max - E`` (``nan`` for ``m < 0``)."""
    with np.errstate(invalid="ignore"):
        return np.sqrt(2.0 * braking(params) * margin)


def upper_edge(q, params: ParameterSet) -> np.ndarray:
    """Largest viable measured velocity at measured ``q`` by (8): the upper corner's limit."""
    if not is_robust(params):
        return core.paper.max_viable_velocity(np.asarray(q, dtype=float), params.limits)
    m_up, _, _, _ = side_margins(q, 0.0, params)
    return _braking_speed(m_up, params) - StateErrors.of(params).dq


def lower_edge(q, params: ParameterSet) -> np.ndarray:
    """Smallest viable measured velocity at measured ``q`` by (9): the lower corner's limit."""
    if not is_robust(params):
        return core.paper.min_viable_velocity(np.asarray(q, dtype=float), params.limits)
    _, _, m_lo, _ = side_margins(q, 0.0, params)
    return StateErrors.of(params).dq - _braking_speed(m_lo, params)


def is_viable(q, dq, params: ParameterSet) -> np.ndarray:
    """``core.is_viable`` (``Vc``), or for a robust set both corners of the box in ``K_E``."""
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    if not is_robust(params):
        return core.is_viable(q[:, None], dq[:, None], params.limits)[:, 0]
    m_up, v_up, m_lo, v_lo = side_margins(q, dq, params)
    cap = params.dq_max
    in_f = (m_up >= 0.0) & (m_lo >= 0.0) & (np.abs(v_up) <= cap) & (np.abs(v_lo) <= cap)
    with np.errstate(invalid="ignore"):
        braking = (v_up <= _braking_speed(m_up, params)) & (v_lo <= _braking_speed(m_lo, params))
    return in_f & braking


def viability_margin(q, dq, params: ParameterSet) -> np.ndarray:
    """Signed distance to the boundary of the kernel in velocity units, over ``dq_max``.

    The smallest of ``upper_edge(q) - dq``, ``dq - lower_edge(q)`` (eqs. (8)-(9)),
    ``dq_max - |dq +- edq|`` and the position margins over ``dt``; positive inside,
    negative outside. For a nominal set, the same terms of ``Vc`` from :mod:`core.paper`.
    """
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    if not is_robust(params):
        terms = np.stack(
            [
                upper_edge(q, params) - dq,
                dq - lower_edge(q, params),
                params.dq_max - np.abs(dq),
                (params.q_max - q) / params.dt,
                (q - params.q_min) / params.dt,
            ]
        )
        return terms.min(axis=0) / params.dq_max
    m_up, v_up, m_lo, v_lo = side_margins(q, dq, params)
    terms = np.stack(
        [
            _braking_speed(np.maximum(m_up, 0.0), params) - v_up,
            _braking_speed(np.maximum(m_lo, 0.0), params) - v_lo,
            params.dq_max - np.abs(v_up),
            params.dq_max - np.abs(v_lo),
            m_up / params.dt,
            m_lo / params.dt,
        ]
    )
    return terms.min(axis=0) / params.dq_max


def closed_form_info(q, dq, params: ParameterSet) -> core.AccBounds:
    """Algorithm 3 with its intermediate results, or the robust bounds for a robust set, or
    the settling bounds (``settle=True``, the ``VIABILITY`` row the settling bound) for a
    settle set.

    ``q``, ``dq`` are 1-D; the result has the joint axis of length 1. The sets outside their
    condition are measured there on purpose (:attr:`ParameterSet.condition_11` says which, and
    the certificate judges them by it), so the :class:`core.ConditionWarning` is silenced.
    """
    q, dq = np.asarray(q, dtype=float)[:, None], np.asarray(dq, dtype=float)[:, None]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", core.ConditionWarning)
        if is_robust(params):
            return core.robust_acc_bounds_with_info(q, dq, params.limits, params.dt, error_bounds(params))
        return core.acc_bounds_with_info(q, dq, params.limits, params.dt, settle=params.settle)


def upper_bound_region(q, dq, params: ParameterSet) -> np.ndarray:
    """The Fig. 3 region of the upper bound (:class:`core.paper.Region` values).

    For a robust set, the region of the upper side's worst corner ``(q + eq, dq + edq)``
    under the braking limits (the side function the robust bound evaluates), and
    ``NOT_VIABLE`` where the box is not in ``K_E``.
    """
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    if not q.size:
        return np.empty(0, dtype=int)
    if not is_robust(params):
        region = core.paper.upper_bound_region(q[:, None], dq[:, None], params.limits, params.dt)
        return np.asarray(region[:, 0], dtype=int)
    errors = StateErrors.of(params)
    eq, edq = errors.q, errors.dq
    region = core.paper.upper_bound_region(
        (q + eq)[:, None], (dq + edq)[:, None], braking_limits(params), params.dt
    )[:, 0]
    return np.where(is_viable(q, dq, params), region, core.paper.Region.NOT_VIABLE).astype(int)
