"""The jerk-limited model: the jerk bounds at the states ``(q, dq, ddq_prev)``, its
parameters, sampler, built-in sets, kernel, oracles and claims
(:mod:`verify.models.jerk_limited.model`)."""
