"""The closed form and the kernel of a jerk set on the states of a campaign.

The closed form is :func:`core.jerk_acc_bounds_with_info` (the jerk-limited interval of
``a_0`` at ``(q, dq, ddq_prev)``); a state is *viable* when its interval is non-empty
(:func:`core.is_jerk_viable`, i.e. the closed form's empty-interval policy did not fire).
The viability *margin*, which tells a state on the boundary from one inside, is measured
independently of ``core``: the distance of ``dq`` to the greedy kernel's boundary velocities
:func:`verify.models.jerk_limited.sampler.boundary_velocity` (upper side, and the mirror for
the lower side) and to the velocity limit, and the position margins over ``dt``, in units of
``dq_max``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

import core
from verify.models.jerk_limited.keys import jerk_limits
from verify.models.jerk_limited.sampler import boundary_velocity
from verify.sets.definition import ParameterSet


@dataclass(frozen=True)
class JerkClosedForm:
    """The jerk-limited closed form at 1-D arrays of states (one joint)."""

    lb: np.ndarray
    ub: np.ndarray
    repaired: np.ndarray

    @property
    def viable(self) -> np.ndarray:
        return ~self.repaired


def closed_form(
    q, dq, ddq_prev, params: ParameterSet, limits: core.JointLimits | None = None
) -> JerkClosedForm:
    """:func:`core.jerk_acc_bounds_with_info` at the states (1-D arrays) on ``limits``
    (default :func:`verify.models.jerk_limited.keys.jerk_limits` of the set); the
    :class:`core.ConditionWarning` of a set outside the jerk condition, measured there on
    purpose (:attr:`ParameterSet.condition_11`), is silenced. A settle set's are the jerk
    settling bounds (``settle=True``)."""
    if not np.size(q):
        empty = np.empty(0)
        return JerkClosedForm(empty, empty, np.empty(0, dtype=bool))
    q, dq, a = (np.asarray(x, dtype=float)[:, None] for x in (q, dq, ddq_prev))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", core.ConditionWarning)
        settle = {"settle": True} if params.settle else {}
        limits = jerk_limits(params) if limits is None else limits
        info = core.jerk_acc_bounds_with_info(q, dq, a, limits, params.dt, **settle)
    return JerkClosedForm(info.lb[:, 0], info.ub[:, 0], np.asarray(info.repaired[:, 0], bool))


def viability_margin(q, dq, ddq_prev, params: ParameterSet) -> np.ndarray:
    """Signed distance of each state to the boundary of the greedy jerk kernel / ``dq_max``.

    Positive inside, negative outside: the smallest of ``dq*(q, a) - dq`` (upper side),
    ``dq - dq_*(q, a)`` (lower side, the mirror), ``dq_max - |dq|`` and the position margins
    over ``dt``.
    """
    q, dq, a = (np.asarray(x, dtype=float) for x in (q, dq, ddq_prev))
    if not q.size:
        return np.empty(0)
    upper = boundary_velocity(params, q, a) - dq
    lower = boundary_velocity(params, params.q_min + params.q_max - q, -a) + dq
    terms = np.stack(
        [
            upper,
            lower,
            params.dq_max - np.abs(dq),
            (params.q_max - q) / params.dt,
            (q - params.q_min) / params.dt,
        ]
    )
    return terms.min(axis=0) / params.dq_max
