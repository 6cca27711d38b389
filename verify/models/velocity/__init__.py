"""The velocity model: the next velocity command of a velocity-commanded joint (``q_{k+1} = q_k + dt v_k``, ``core.velocity_bounds``) at the states ``(q, dq_prev)``."""
