"""The kernel table of the jerk-limited bounds: Algorithm 3's table plus the jerk step.

Rows ``0-8`` are those of :func:`core.units.kernel_table` (the limits and ``dt`` in kernel
units, position unit ``P``, time unit ``T``); ``JERK_STEP`` is ``s = dddq_max dt`` in
acceleration units ``P / T^2`` (jerk in ``P / T^3`` times ``dt``; ``inf`` where unlimited)
and ``TO_ACCELERATION`` the factor from the caller's accelerations to kernel units.

Limits with a velocity envelope (:class:`core.envelope.VelocityEnvelope`) get the table of
:func:`constant_velocity_limits` (``dq_max`` narrowed to ``V - margin``, the envelope's
``min(V, .)`` layer) with five more rows in kernel units: ``ENV_C = offset + margin``
and ``ENV_MARGIN`` (velocities), ``ENV_DECEL`` (an acceleration), ``ENV_Q_UPPER`` and
``ENV_Q_LOWER`` (positions), read by :mod:`core.jerk.kernel.envelope`.

Domain, beyond that of :mod:`core.units`, for joints with a finite jerk limit whose ramp is
longer than one step (``s < ddq_max - ddq_min``), so that the ramp arithmetic of
:mod:`core.jerk.kernel.sides` stays in range:

* ``(ddq_max - ddq_min) / s <= 2^20`` (at most about a million steps of ramp);
* ``dq_max / (s dt) <= 2^60``;
* ``ddq_max / |ddq_min|`` in ``[2^-20, 2^20]``.

and for an envelope ``decel`` in kernel units within ``[2^-500, 2^500]`` (as the
acceleration limits), ``offset + margin`` below ``2^500`` velocity units and ``q_upper``,
``q_lower`` within ``2^500`` position units.

Outside it :class:`~core.exceptions.InvalidLimitsError` names the field and the joint.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from core.exceptions import InvalidLimitsError
from core.limits import JointLimits
from core.units import (
    DDQ_MAX,
    DDQ_MIN,
    DQ_MAX,
    DT,
    FROM_ACCELERATION,
    TO_POSITION,
    TO_VELOCITY,
    kernel_table,
)

#: Rows appended to :func:`core.units.kernel_table`.
JERK_STEP, TO_ACCELERATION = 9, 10
#: Rows of a velocity envelope, after those.
ENV_C, ENV_MARGIN, ENV_DECEL, ENV_Q_UPPER, ENV_Q_LOWER = range(11, 16)

_MAX_RAMP = 2.0**20
_MAX_RAMP_VELOCITY = 2.0**60
_MAX_ACC_RATIO = 2.0**20
_ENVELOPE_RANGE = (2.0**-500, 2.0**500)


def constant_velocity_limits(limits: JointLimits) -> JointLimits:
    """``limits`` without their envelope, ``dq_max`` narrowed to ``V - margin``."""
    envelope = limits.velocity_envelope
    assert envelope is not None
    dq_max = np.minimum(limits.dq_max, envelope.v_max - envelope.margin)
    return JointLimits(
        limits.q_min, limits.q_max, dq_max, limits.ddq_max, limits.ddq_min, limits.dddq_max
    )


def _envelope_rows(limits: JointLimits, base: np.ndarray) -> np.ndarray:
    """The five envelope rows of the table (module docstring), their domain checked."""
    envelope = limits.velocity_envelope
    assert envelope is not None
    n = limits.n_joints
    to_acceleration = 1.0 / base[FROM_ACCELERATION]
    with np.errstate(over="ignore", under="ignore"):
        rows = np.stack(
            [
                np.broadcast_to(row, (n,)) * factor
                for row, factor in (
                    (envelope.offset + envelope.margin, base[TO_VELOCITY]),
                    (envelope.margin, base[TO_VELOCITY]),
                    (envelope.decel, to_acceleration),
                    (envelope.q_upper, base[TO_POSITION]),
                    (envelope.q_lower, base[TO_POSITION]),
                )
            ]
        )
    lo, hi = _ENVELOPE_RANGE
    checks = (
        ("decel", (rows[2] >= lo) & (rows[2] <= hi)),
        ("offset", rows[0] <= hi),
        ("q_upper", np.abs(rows[3]) <= hi),
        ("q_lower", np.abs(rows[4]) <= hi),
    )
    for name, ok in checks:
        bad = np.flatnonzero(~ok)
        if bad.size:
            j = int(bad[0])
            value = float(np.broadcast_to(getattr(envelope, name), (n,))[j])
            raise InvalidLimitsError(
                f"velocity envelope {name}[{j}]={value!r}: outside the jerk kernel's domain "
                "in the units of the joint's range and dt",
                field=name,
                joint=j,
                value=value,
            )
    return rows


@lru_cache(maxsize=64)
def jerk_kernel_table(limits: JointLimits, dt: float) -> np.ndarray:
    """The ``(11, n)`` table of the jerk kernel for ``limits`` and ``dt``; ``(16, n)`` with a
    velocity envelope.

    Raises :class:`~core.exceptions.InvalidLimitsError` outside the domain of the module.
    """
    envelope = limits.velocity_envelope is not None
    base = kernel_table(constant_velocity_limits(limits) if envelope else limits, dt)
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
    if envelope:
        table = np.vstack([table, _envelope_rows(limits, base)])
    return np.ascontiguousarray(table)
