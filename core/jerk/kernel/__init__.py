"""The compiled kernel of the jerk-limited bounds, built on the one-side functions of
:mod:`core.kernel.sides`: greedy braking toward one limit, the settling ramp, one joint and its
loops, and the entry points."""
