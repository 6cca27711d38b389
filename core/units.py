"""The kernel's units: the joint's range and the time step, rounded to powers of two.

Every formula of Algorithms 1-3 is homogeneous in position and time, so it can be
evaluated in any consistent units. The kernel (:mod:`core.kernel`) evaluates it, per joint,
with position unit ``P`` and time unit ``T``, the range ``q_max - q_min`` and ``dt``
rounded down to powers of two: velocities in ``P / T``, accelerations in ``P / T^2``. Powers
of two scale floats exactly, so wherever the plain formulas neither overflow nor underflow
the results are the same bits; in these units the range and the step are in ``[0.5, 1)``
and the arithmetic cannot overflow for any state, given the limits are in the domain below.

Domain (checked when the limits meet a time step; outside it,
:class:`~core.exceptions.InvalidLimitsError` names the fields and the joint). With
``P = 2^p``, ``T = 2^t`` (``q_max - q_min = m 2^p`` and ``dt = m' 2^t``, ``m, m'`` in
``[0.5, 1)``):

* ``q_max - q_min`` is finite and ``|p|``, ``|t - p|``, ``|p - 2 t|`` are at most 1020, so
  that ``1 / P``, ``T / P`` and ``P / T^2`` are normal floats;
* both acceleration limits in units of ``P / T^2`` (``ddq_max T^2 / P`` and
  ``|ddq_min| T^2 / P``) lie in ``[2^-500, 2^500]``: ``|ddq| dt^2 / (q_max - q_min)``
  between about ``1e-150`` and ``1e150``;
* ``dq_max`` in units of ``P / T`` lies in ``[2^-1000, 2^500]``.

States are not restricted: the distance to a limit and the velocity are clamped to
``+-STATE_BOUND`` units, 2^10 times beyond any limit of the domain, so a state that far out
of the limits gets the bounds of one that is merely very far out (both leave the
acceleration limits as the only finite bounds). A kernel built on the one-side functions
of :mod:`core.kernel.sides` inherits these guarantees by evaluating them in these units.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from core.exceptions import InvalidLimitsError
from core.limits import JointLimits

#: Rows of the kernel's table (one column per joint): the limits and ``dt`` in kernel
#: units, and the factors from the caller's units to the kernel's and back.
Q_MIN, Q_MAX, DQ_MAX, DDQ_MAX, DDQ_MIN, DT, TO_POSITION, TO_VELOCITY, FROM_ACCELERATION = range(9)

#: States are clamped to this distance and velocity, in kernel units.
STATE_BOUND = 2.0**510

_MAX_EXPONENT = 1020
_ACC_RANGE = (2.0**-500, 2.0**500)
_VEL_RANGE = (2.0**-1000, 2.0**500)


def _check(ok: np.ndarray, message: str, values: dict[str, np.ndarray], field: str) -> None:
    """Raise naming the first joint where ``ok`` fails, the limits ``values`` involved and
    the ``field`` of them reported as at fault (``q_max`` for the range ``q_max - q_min``)."""
    bad = np.flatnonzero(~ok)
    if bad.size:
        j = int(bad[0])
        shown = ", ".join(f"{name}[{j}]={float(value[j])!r}" for name, value in values.items())
        raise InvalidLimitsError(
            f"{message} at joint {j} ({shown}): outside the kernel's domain",
            field=field,
            joint=j,
            value=values[field][j],
        )


@lru_cache(maxsize=64)
def kernel_table(limits: JointLimits, dt: float) -> np.ndarray:
    """The ``(9, n)`` float64 table of the kernel for ``limits`` and ``dt`` (see the rows).

    Raises :class:`~core.exceptions.InvalidLimitsError` where the domain is left.
    """
    with np.errstate(over="ignore"):
        span = limits.q_max - limits.q_min
    raw = {"q_min": limits.q_min, "q_max": limits.q_max}
    _check(np.isfinite(span), "q_max - q_min overflows", raw, "q_max")
    _, p = np.frexp(span)
    _, t = np.frexp(dt)
    _check(np.abs(p) <= _MAX_EXPONENT, "q_max - q_min is too small or too large", raw, "q_max")
    _check(
        (np.abs(t - p) <= _MAX_EXPONENT) & (np.abs(p - 2 * t) <= _MAX_EXPONENT),
        f"dt={dt!r} is too far from the range q_max - q_min",
        raw,
        "q_max",
    )
    to_position = np.ldexp(1.0, -p)
    to_velocity = np.ldexp(1.0, t - p)
    to_acceleration = np.ldexp(1.0, 2 * t - p)
    table = np.empty((9, limits.n_joints))
    with np.errstate(over="ignore", under="ignore"):  # out-of-range values fail the checks below
        table[Q_MIN] = limits.q_min * to_position
        table[Q_MAX] = limits.q_max * to_position
        table[DQ_MAX] = limits.dq_max * to_velocity
        table[DDQ_MAX] = limits.ddq_max * to_acceleration
        table[DDQ_MIN] = limits.ddq_min * to_acceleration
        table[DT] = np.ldexp(dt, -t)
        table[TO_POSITION] = to_position
        table[TO_VELOCITY] = to_velocity
        table[FROM_ACCELERATION] = np.ldexp(1.0, p - 2 * t)
    lo, hi = _ACC_RANGE
    for name, row in (("ddq_max", DDQ_MAX), ("ddq_min", DDQ_MIN)):
        scaled = np.abs(table[row])
        _check(
            (scaled >= lo) & (scaled <= hi),
            f"{name} * dt^2 / (q_max - q_min) with dt={dt!r}",
            {name: getattr(limits, name), **raw},
            name,
        )
    lo, hi = _VEL_RANGE
    scaled = table[DQ_MAX]
    _check(
        (scaled >= lo) & (scaled <= hi),
        f"dq_max * dt / (q_max - q_min) with dt={dt!r}",
        {"dq_max": limits.dq_max, **raw},
        "dq_max",
    )
    return table
