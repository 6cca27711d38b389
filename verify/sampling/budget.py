"""The states a campaign checks on each parameter set: how many, and from which sampler.

``samples`` (``certify --samples N``) is the number of states of every set up to
:data:`MIN_SET_STATES`; beyond it, a set gets its model's share
(:attr:`verify.models.base.BoundsModel.share`), but never fewer than :data:`MIN_SET_STATES`
(and never more than ``N``): a nominal set ``N`` states, a robust set ``N / 2``
(:data:`verify.models.robust.model.ROBUST_STATE_DIVISOR`) and a jerk set
``N * JERK_STATE_STEPS / N*`` (``N*`` its stopping horizon,
:data:`verify.models.jerk_limited.model.JERK_STATE_STEPS`):

* a robust set's programs carry the error model (``docs/robust_oracles.md``) and cost about
  ten times a nominal state (``docs/results.md``);
* a 1 kHz jerk set's horizon programs have 145 to 540 steps, against 4 to 290 for the nominal
  sets, and cost about that much more per state (``docs/jerk_oracles.md``);
* the floor: the certificate passes a (set, oracle) pair only on at least
  :data:`verify.artifacts.certificate.MIN_COMPARED` (10) compared states, and a set's states
  include states outside the kernel, on its boundary and solver failures covered by the
  twin oracle, which are not compared; twice that minimum leaves room for them.

A set's states come from its model's sampler (:meth:`verify.models.base.BoundsModel.sample`).
"""

from __future__ import annotations

from collections.abc import Sequence

from verify.artifacts.certificate import MIN_COMPARED
from verify.models import MODELS
from verify.sampling.strata import StateSample
from verify.sets.definition import ParameterSet

#: Every set gets at least ``min(samples, MIN_SET_STATES)`` states: twice the certificate's
#: minimum of compared states per (set, oracle) (see the module docstring).
MIN_SET_STATES = 2 * MIN_COMPARED


def kind(params: ParameterSet) -> str:
    """The name of the share of ``samples`` the set gets (its model's share)."""
    return params.model.share.name


def _budget(params: ParameterSet, samples: int) -> int:
    """The set's share of ``samples`` before the floor (see the module docstring)."""
    return params.model.share.budget(params, samples)


def states_per_set(params: ParameterSet, samples: int) -> int:
    """The number of states a campaign of ``samples`` draws for ``params`` (nondecreasing in
    ``samples``, at most ``samples``)."""
    if samples <= 0:
        return 0
    return max(_budget(params, samples), min(samples, MIN_SET_STATES))


def samples_for(params: ParameterSet, n_states: int) -> int:
    """The smallest campaign ``samples`` that gives ``params`` at least ``n_states`` states."""
    low, high = max(n_states, 1), max(n_states, 1)
    while states_per_set(params, high) < n_states:
        low, high = high + 1, 2 * high
    while low < high:  # states_per_set is nondecreasing in samples
        middle = (low + high) // 2
        if states_per_set(params, middle) >= n_states:
            high = middle
        else:
            low = middle + 1
    return low


def describe_states(parameter_sets: Sequence[ParameterSet], samples: int) -> str:
    """What a campaign of ``samples`` checks, for the line ``certify`` prints first: the
    number of sets and states, and per kind of set how many states each gets and why."""
    counts = {p.name: states_per_set(p, samples) for p in parameter_sets}
    rules = {m.share.name: m.share.rule.format(samples=samples) for m in MODELS.values()}
    parts = []
    for name, rule in rules.items():
        mine = [p for p in parameter_sets if kind(p) == name]
        if not mine:
            continue
        low, high = min(counts[p.name] for p in mine), max(counts[p.name] for p in mine)
        if any(_budget(p, samples) < counts[p.name] for p in mine):
            rule += f", at least {min(samples, MIN_SET_STATES)}"
        each = str(low) if low == high else f"{low} to {high}"
        parts.append(f"{each} on each of {len(mine)} {name} set(s) ({rule})")
    return f"{len(parameter_sets)} parameter set(s), {sum(counts.values())} states: " + "; ".join(
        parts
    )


def campaign_states(params: ParameterSet, samples: int, seed: int) -> StateSample:
    """The states of ``params`` in a campaign of ``samples`` states per set."""
    return params.model.sample(params, states_per_set(params, samples), seed)
