"""Jerk-limited joint-space control: the acceleration held over each step, its change per
step bounded by ``|a_k - a_{k-1}| <= dddq_max dt`` (the finite difference a 1 kHz robot
interface checks), and the methods compared on it.

* :mod:`controllers.jerk.window`: the jerk window ``[a_prev - dddq_max dt, a_prev + dddq_max
  dt]`` within the acceleration limits;
* :mod:`controllers.jerk.rate_limiter`: a rate limiter in the style of libfranka's
  ``limitRate`` (jerk, then acceleration, then velocity clamped), and libfranka's
  ``limitRate`` for joint velocities with position-dependent limits, re-implemented;
* :mod:`controllers.jerk.providers`: the methods at the state ``(q, dq, ddq_prev)``, the
  providers of the jerk-limited families of :mod:`controllers.registry`;
* :mod:`controllers.jerk.controller`: the PD (32) tracked through QP (31) within a method's
  bounds, remembering the previous acceleration;
* :mod:`controllers.jerk.metrics`: violations (position in continuous time, velocity,
  acceleration, jerk, a velocity envelope), impact velocity, tracking error, step time, per
  joint;
* :mod:`controllers.jerk.admitted`: how much of the exact jerk-limited interval a method admits;
* :mod:`controllers.jerk.linear_plant`: klimits' own plant, the acceleration linear within a
  step, to measure klimits on the model its range is computed for.
"""
