"""The robust bounds, one side: each constraint of (12) at its worst corner.

For the side of one limit, in the frame of :mod:`core.kernel` (``d`` the distance to the
limit, ``v`` the velocity toward it), the worst measured state is ``(d - eq, v + edq)``, the
worst error ``+E`` adds to the command, and braking away from the limit is reduced by ``E``
(see :mod:`core.robust.bounds`). Each robust one-side bound is therefore the nominal one of
:mod:`core.kernel.sides` at the shifted state and braking, minus ``E``; the acceleration
limit of the command is unchanged. The joint loop (:mod:`core.kernel.joints`) evaluates it
in the kernel's units, with the errors in rows ``ACC_ERROR``, ``Q_ERROR``, ``DQ_ERROR`` of
the table (:mod:`core.kernel.layout`), so the robust bounds inherit the kernel's domain
guarantees.
"""

from __future__ import annotations

from core.kernel.jit import kernel
from core.kernel.sides import side_bounds


@kernel
def robust_side_bounds(d, v, brake, dt, dq_max, acc_error, q_error, dq_error):
    """One side's robust ``(position, velocity, viability)`` bounds on the command.

    Algorithm 1, eq. (23) and Algorithm 2 at the worst corner ``(d - eq, v + edq)``, with the
    braking ``brake - E``, each minus ``E``.
    """
    position, velocity, viability = side_bounds(
        d - q_error, v + dq_error, brake - acc_error, dt, dq_max
    )
    return position - acc_error, velocity - acc_error, viability - acc_error
