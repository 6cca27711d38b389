"""The velocity-commanded model (docs/velocity_bounds.md): the exact interval of velocity
commands for a joint integrated as ``q_{k+1} = q_k + dt v_k`` (differential inverse
kinematics), with position, velocity and command-change limits: the bounds and their
calculator, the viability predicate, and the compiled kernel (:mod:`core.velocity.kernel`)."""
