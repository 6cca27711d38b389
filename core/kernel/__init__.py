"""The compiled scalar kernel: Algorithms 1-3 and the baselines, one joint at a time.

Per call a 7-joint state is about a hundred floating-point operations and fourteen square
roots. numpy would pay its per-operation overhead on each of them; here every formula is a
small scalar function compiled by numba, and one loop over the joints (and, for batches,
the states) calls them.

The mirror
----------
Each constraint of problem (12) bounds the acceleration from above because of the upper
limit and from below because of the lower one. The lower bound is the upper bound of the
mirrored joint ``q -> -q`` (eqs. (8)-(9), (13), (23) and Algorithms 1-2 are symmetric this
way), so each formula is written once, for one side, in terms of

* ``d``: distance to the limit (``q_max - q``, or ``q - q_min`` when mirrored),
* ``v``: velocity toward the limit (``dq``, or ``-dq`` when mirrored),
* ``brake``: the largest deceleration available away from the limit
  (``-ddq_min`` toward ``q_max``, ``ddq_max`` toward ``q_min``),
* ``acc``: the acceleration limit toward the limit (``ddq_max``, or ``-ddq_min``),

and returns the largest admissible acceleration toward the limit: ``ub`` is the upper
side's bound, ``lb`` minus the lower side's. :mod:`core.kernel.sides` holds these one-side
functions (stable names, for kernels built on them); :mod:`core.kernel.joints` mirrors a
joint state onto both sides and combines them; :mod:`core.kernel.batch` loops over states.

Compilation
-----------
Importing this package imports numba, so :mod:`core` imports it only on first use. Every
function is compiled on its first call for one fixed set of argument types (contiguous
float64 arrays, float64 scalars, int64 indices; the callers normalise their inputs) and
cached on disk (``cache=True``), so a second process loads the machine code instead of
compiling it. ``NUMBA_CACHE_DIR`` moves the cache.
"""
