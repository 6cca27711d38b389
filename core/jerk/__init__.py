"""The jerk-limited model: the exact interval of commands under a jerk limit
(docs/jerk_bounds.md): the kernel table, the bounds and their calculator, the analogue of
condition (11), and the compiled kernel (:mod:`core.jerk.kernel`)."""
