"""What the Python side and the compiled side of the kernel agree on, without numba.

* The methods of the joint loop (:func:`core.kernel.joints.joint_bounds`): Algorithm 3, the
  robust bounds (:mod:`core.robust.bounds`) and the two heuristics of :mod:`core.baselines`; and
  the jerk-limited bounds' own (:mod:`core.jerk.bounds`), exact, settling and with a velocity
  envelope.
* The rows the robust bounds add to the table of :func:`core.units.kernel_table`.
* The codes the entry points return: the flat index of the first non-finite state (``>= 0``),
  or one of the negative codes below.

Importing this module imports neither numba nor the compiled code.
"""

from __future__ import annotations

#: Methods of the joint loop.
ALGORITHM_3, NAIVE, BRAKING_DISTANCE, ROBUST = range(4)

#: The exact method of the jerk-limited loop (:mod:`core.jerk.kernel.batch`).
JERK_LIMITED = 4

#: Algorithm 3 with the settling bound in place of Algorithm 2 (docs/settling_bounds.md).
SETTLE = 5

#: The jerk-limited loop with the settling bound (docs/settling_bounds_jerk.md).
JERK_SETTLE = 6

#: The one method of the velocity bounds' loop (:mod:`core.velocity.kernel`).
VELOCITY = 7

#: The jerk-limited loop with a velocity envelope (docs/velocity_envelope.md).
JERK_ENVELOPE = 8

#: Rows of the robust table after the nine of the kernel's: ``E``, ``eq``, ``edq`` in its units.
ACC_ERROR, Q_ERROR, DQ_ERROR = 9, 10, 11

#: Every state was finite and every bound written.
DONE = -1
#: An output array shares memory with another output or with an input; nothing was written.
OVERLAP = -2
#: A single-state entry got arrays that are not one state of the table's joints.
NOT_ONE_STATE = -3
