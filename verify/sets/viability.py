"""The set of states a campaign checks a parameter set of the nominal family on, ``Vc`` or the
robust kernel, read from the set's model (its ``kernel``: :mod:`verify.models.nominal.kernel`,
:mod:`verify.models.robust.kernel`).

For a nominal set it is ``Vc`` (eqs. (8)-(10)) and the closed form is Algorithm 3. For a
robust set the states are *measured* ones, ``(q_hat, dq_hat)``, and the closed form is
:func:`core.robust_acc_bounds`. A measured state is *viable* when every true state of its
estimation box ``[q_hat -+ eq] x [dq_hat -+ edq]`` lies in the robust kernel ``K_E``: ``Vc``
with the braking ``b = ddq_max - E`` (the worst error ``+-E`` pushes toward the limit;
``docs/robust_bounds.md``). ``K_E`` is a down-set in the upper constraints (8) and an up-set
in the lower ones (9), so the box is in it iff its upper corner ``(q_hat + eq, dq_hat +
edq)`` satisfies the upper ones and its lower corner the lower ones: in measured
coordinates the boundary of the kernel is ``Vc`` of the braking limits shifted by the
errors (:func:`upper_edge`, :func:`lower_edge`), the velocity limit is ``dq_max - edq`` and
the position limits ``q_min + eq``, ``q_max - eq`` (:func:`measured_box`). With all errors
zero every function here is its nominal counterpart.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import core
from verify.sets.definition import ParameterSet


def measured_box(params: ParameterSet) -> tuple[float, float, float]:
    """``(q_lo, q_hi, dq_cap)``: the extreme measured positions and speed whose box fits in ``F``.

    The largest ``q_hi`` with ``(q_max - q_hi) - eq >= 0``, as the closed form evaluates the
    upper corner (:func:`side_margins`), and likewise ``q_lo`` and ``dq_cap`` (with
    ``dq_cap + edq <= dq_max``): ``q_max - eq`` rounded can put the corner an ulp beyond the
    limit.
    """
    errors = state_errors(params)
    eq, edq = errors.q, errors.dq
    q_hi, q_lo, cap = params.q_max - eq, params.q_min + eq, params.dq_max - edq
    while (params.q_max - q_hi) - eq < 0.0:
        q_hi = math.nextafter(q_hi, -math.inf)
    while (q_lo - params.q_min) - eq < 0.0:
        q_lo = math.nextafter(q_lo, math.inf)
    while cap + edq > params.dq_max:
        cap = math.nextafter(cap, -math.inf)
    return q_lo, q_hi, cap


def state_errors(params: ParameterSet) -> Any:
    """The set's error bounds as :class:`verify.models.robust.keys.StateErrors` (all 0 but
    for a robust set), of the set's model."""
    return params.model.kernel.state_errors(params)


def braking(params: ParameterSet) -> float:
    """The deceleration full braking guarantees (``ddq_max``, robust: ``ddq_max - E``), of
    the set's model."""
    return params.model.kernel.braking(params)


def upper_edge(q, params: ParameterSet) -> np.ndarray:
    """Largest viable measured velocity at measured ``q`` by (8), of the set's model."""
    return params.model.kernel.upper_edge(q, params)


def lower_edge(q, params: ParameterSet) -> np.ndarray:
    """Smallest viable measured velocity at measured ``q`` by (9), of the set's model."""
    return params.model.kernel.lower_edge(q, params)


def is_viable(q, dq, params: ParameterSet) -> np.ndarray:
    """Whether the 1-D states are in the model's kernel (``Vc``, or the box in ``K_E``)."""
    return params.model.kernel.is_viable(q, dq, params)


def viability_margin(q, dq, params: ParameterSet) -> np.ndarray:
    """Signed distance to the boundary of the kernel in velocity units, over ``dq_max``:
    positive inside, negative outside."""
    return params.model.kernel.viability_margin(q, dq, params)


def closed_form_info(q, dq, params: ParameterSet) -> core.AccBounds:
    """The model's closed form with its intermediate results at 1-D states (the joint axis
    of length 1), the :class:`core.ConditionWarning` silenced."""
    return params.model.kernel.closed_form_info(q, dq, params)


def upper_bound_region(q, dq, params: ParameterSet) -> np.ndarray:
    """The Fig. 3 region of the upper bound (:class:`core.paper.Region` values)."""
    return params.model.kernel.upper_bound_region(q, dq, params)
