"""The robust kernel ``K_E`` of a robust set in measured coordinates, and its closed form
:func:`core.robust_acc_bounds` (the construction: :mod:`verify.sets.viability`).

A measured state is viable when every true state of its estimation box
``[q_hat -+ eq] x [dq_hat -+ edq]`` lies in ``K_E``: ``Vc`` with the braking
``b = ddq_max - E``, checked on the box's upper corner for (8) and its lower corner for (9),
each evaluated as the closed form evaluates it (:func:`side_margins`: distance to the limit,
then the error).
"""

from __future__ import annotations

import numpy as np

import core
import core.paper
from verify.models.nominal.kernel import NominalKernel
from verify.models.robust.keys import StateErrors, braking, error_bounds
from verify.sets.definition import ParameterSet, one_joint_limits


def braking_limits(params: ParameterSet) -> core.JointLimits:
    """The one-joint limits with ``ddq_max - E``: their ``Vc`` is the robust kernel ``K_E``."""
    return one_joint_limits(params.q_min, params.q_max, params.dq_max, braking(params))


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


class RobustKernel(NominalKernel):
    """``K_E`` at measured states and the robust bounds."""

    def state_errors(self, params: ParameterSet) -> StateErrors:
        """The set's error bounds (:meth:`StateErrors.of`)."""
        return StateErrors.of(params)

    def braking(self, params: ParameterSet) -> float:
        """``ddq_max - E`` (:func:`verify.models.robust.keys.braking`)."""
        return braking(params)

    def upper_edge(self, q, params: ParameterSet) -> np.ndarray:
        """Largest viable measured velocity at measured ``q`` by (8): the upper corner's limit."""
        m_up, _, _, _ = side_margins(q, 0.0, params)
        return _braking_speed(m_up, params) - StateErrors.of(params).dq

    def lower_edge(self, q, params: ParameterSet) -> np.ndarray:
        """Smallest viable measured velocity at measured ``q`` by (9): the lower corner's limit."""
        _, _, m_lo, _ = side_margins(q, 0.0, params)
        return StateErrors.of(params).dq - _braking_speed(m_lo, params)

    def is_viable(self, q, dq, params: ParameterSet) -> np.ndarray:
        """Both corners of the box in ``K_E``."""
        m_up, v_up, m_lo, v_lo = side_margins(q, dq, params)
        cap = params.dq_max
        in_f = (m_up >= 0.0) & (m_lo >= 0.0) & (np.abs(v_up) <= cap) & (np.abs(v_lo) <= cap)
        with np.errstate(invalid="ignore"):
            brakes = (v_up <= _braking_speed(m_up, params)) & (v_lo <= _braking_speed(m_lo, params))
        return in_f & brakes

    def viability_margin(self, q, dq, params: ParameterSet) -> np.ndarray:
        """The smallest of each corner's braking speed minus its speed, ``dq_max - |dq +- edq|``
        and the corners' position margins over ``dt``, over ``dq_max``."""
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

    def bounds_with_info(self, q, dq, params: ParameterSet) -> core.AccBounds:
        """:func:`core.robust_acc_bounds_with_info` at states of shape ``(n, 1)``."""
        return core.robust_acc_bounds_with_info(
            q, dq, params.limits, params.dt, error_bounds(params)
        )

    def upper_bound_region(self, q, dq, params: ParameterSet) -> np.ndarray:
        """The region of the upper side's worst corner ``(q + eq, dq + edq)`` under the
        braking limits (the side function the robust bound evaluates), ``NOT_VIABLE`` where
        the box is not in ``K_E``."""
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        if not q.size:
            return np.empty(0, dtype=int)
        errors = StateErrors.of(params)
        eq, edq = errors.q, errors.dq
        region = core.paper.upper_bound_region(
            (q + eq)[:, None], (dq + edq)[:, None], braking_limits(params), params.dt
        )[:, 0]
        viable = self.is_viable(q, dq, params)
        return np.where(viable, region, core.paper.Region.NOT_VIABLE).astype(int)
