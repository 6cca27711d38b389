"""The jerk-limited model with a velocity envelope (libfranka's position-dependent velocity
limits): its keys, sampler, built-in FR3 sets, sandwich oracles and greedy reference."""
