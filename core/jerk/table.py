"""The kernel table of the jerk-limited bounds: Algorithm 3's table plus the jerk step.

Rows ``0-8`` are those of :func:`core.units.kernel_table` (the limits and ``dt`` in kernel
units, position unit ``P``, time unit ``T``); ``JERK_STEP`` is ``s = dddq_max dt`` in
acceleration units ``P / T^2`` (jerk in ``P / T^3`` times ``dt``; ``inf`` where unlimited)
and ``TO_ACCELERATION`` the factor from the caller's accelerations to kernel units.

Domain, beyond that of :mod:`core.units`, for joints with a finite jerk limit whose ramp is
longer than one step (``s < ddq_max - ddq_min``), so that the ramp arithmetic of
:mod:`core.jerk.kernel.sides` stays in range:

* ``(ddq_max - ddq_min) / s <= 2^20`` (at most about a million steps of ramp);
* ``dq_max / (s dt) <= 2^60``;
* ``ddq_max / |ddq_min|`` in ``[2^-20, 2^20]``.

Outside it :class:`~core.exceptions.InvalidLimitsError` names the field and the joint.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from core.exceptions import InvalidLimitsError
from core.limits import JointLimits
from core.units import DDQ_MAX, DDQ_MIN, DQ_MAX, DT, FROM_ACCELERATION, kernel_table

#: Rows appended to :func:`core.units.kernel_table`.
JERK_STEP, TO_ACCELERATION = 9, 10

_MAX_RAMP = 2.0**20
_MAX_RAMP_VELOCITY = 2.0**60
_MAX_ACC_RATIO = 2.0**20


@lru_cache(maxsize=64)
def jerk_kernel_table(limits: JointLimits, dt: float) -> np.ndarray:
    """The ``(11, n)`` table of the jerk kernel for ``limits`` and ``dt``.

    Raises :class:`~core.exceptions.InvalidLimitsError` outside the domain of the module.
    """
    base = kernel_table(limits, dt)
    to_acceleration = 1.0 / base[FROM_ACCELERATION]
    with np.errstate(over="ignore"):
        step = limits.dddq_max * dt * to_acceleration
    table = np.vstack([base, step, to_acceleration])
    span = base[DDQ_MAX] - base[DDQ_MIN]
    ramp = step < span
    with np.errstate(over="ignore"):  # only joints with a ramp (finite products) are checked
        checks = (
            (span <= _MAX_RAMP * step, "(ddq_max - ddq_min) / (dddq_max dt) exceeds 2^20"),
            (
                base[DQ_MAX] <= _MAX_RAMP_VELOCITY * step * base[DT],
                "dq_max / (dddq_max dt^2) exceeds 2^60",
            ),
            (
                (base[DDQ_MAX] <= -_MAX_ACC_RATIO * base[DDQ_MIN])
                & (-base[DDQ_MIN] <= _MAX_ACC_RATIO * base[DDQ_MAX]),
                "ddq_max / |ddq_min| is outside [2^-20, 2^20]",
            ),
        )
    for ok, message in checks:
        bad = np.flatnonzero(ramp & ~ok)
        if bad.size:
            j = int(bad[0])
            raise InvalidLimitsError(
                f"dddq_max[{j}]={limits.dddq_max[j]!r} with dt={dt!r}: {message} "
                f"(ddq_max={limits.ddq_max[j]!r}, ddq_min={limits.ddq_min[j]!r}, "
                f"dq_max={limits.dq_max[j]!r}); outside the jerk kernel's domain",
                field="dddq_max",
                joint=j,
                value=float(limits.dddq_max[j]),
            )
    return np.ascontiguousarray(table)
