"""The states a campaign checks on each parameter set: how many, and from which sampler.

A set without a jerk limit gets the campaign's ``samples`` states from
:func:`verify.sampler.sample_states`; a jerk set gets ``samples * JERK_STATE_STEPS / N*`` of
them (at least 1, at most ``samples``; ``N*`` its stopping horizon) from
:func:`verify.jerk_sampler.sample_jerk_states`: a 1 kHz set's horizon programs have 145 to
540 steps, against 4 to 290 for the nominal sets, and cost about that much more per state
(``docs/jerk_oracles.md``). A robust set gets half the campaign's ``samples`` (at least 1):
its programs carry the error model (``docs/robust_oracles.md``) and cost about ten times a
nominal state (Ipopt 0.82 s and Clarabel 0.59 s per robust state against 0.064 s and
0.031 s per nominal one, summed solve times of one main job on a busy 2-core machine); the
main job's 15 minutes hold with the jerk sets only so.
"""

from __future__ import annotations

from verify.jerk_sampler import sample_jerk_states
from verify.parameter_set import ParameterSet
from verify.sampler import StateSample, sample_states

#: A jerk set's states per campaign sample and horizon step (see the module docstring).
JERK_STATE_STEPS = 10
#: A robust set's states are the campaign's ``samples`` divided by this.
ROBUST_STATE_DIVISOR = 2


def states_per_set(params: ParameterSet, samples: int) -> int:
    """The number of states a campaign of ``samples`` states per set draws for ``params``."""
    if samples <= 0:
        return samples
    if params.robust:
        return max(1, samples // ROBUST_STATE_DIVISOR)
    if not params.jerk:
        return samples
    return min(samples, max(1, samples * JERK_STATE_STEPS // params.stopping_steps))


def campaign_states(params: ParameterSet, samples: int, seed: int) -> StateSample:
    """The states of ``params`` in a campaign of ``samples`` states per set."""
    n = states_per_set(params, samples)
    if params.jerk:
        return sample_jerk_states(params, n, seed)
    return sample_states(params, n, seed)
