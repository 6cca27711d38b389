"""The jerk-limited model: :func:`core.jerk_acc_bounds` at the states ``(q, dq, ddq_prev)``
of a set with a jerk limit ``jerk_max`` (``J``: ``|a_k - a_{k-1}| <= J dt``), the sampler
of :mod:`verify.models.jerk_limited.sampler`, the kernel of
:mod:`verify.models.jerk_limited.viability_set`,
the jerk oracles of this folder (``docs/jerk_oracles.md``), the stopping horizon of
:mod:`verify.models.jerk_limited.horizon` and the jerk condition
:func:`core.satisfies_jerk_discretization_condition`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from core import satisfies_jerk_discretization_condition
from verify.models.base import BoundsModel, ClosedForm, EndpointChecks, StateShare
from verify.models.envelope.keys import has_envelope
from verify.models.jerk_limited import endpoint, viability_set
from verify.models.jerk_limited.horizon import JERK_STATE_NAMES
from verify.models.jerk_limited.keys import JERK_KEY, has_jerk, jerk_limits, jerk_step
from verify.models.jerk_limited.sampler import sample_jerk_states
from verify.models.settle.keys import settles
from verify.sampling.strata import StateSample
from verify.sets.definition import ParameterKey, ParameterSet, full_braking_steps

#: A jerk set's states per campaign sample and horizon step (:mod:`verify.sampling.budget`).
JERK_STATE_STEPS = 10
#: A jerk set gets ``samples x JERK_STATE_STEPS / N*`` states (at most ``samples``).
JERK_SHARE = StateShare(
    "jerk",
    f"--samples x {JERK_STATE_STEPS} / N*",
    lambda params, samples: min(samples, samples * JERK_STATE_STEPS // params.stopping_steps),
)


def _beyond(params: ParameterSet, state, e, mirrored: bool = False) -> str | None:
    q, dq, a = state
    return endpoint.beyond_upper_end(params, q, dq, a, e, mirrored=mirrored)


def _admissible(params: ParameterSet, state, e) -> str | None:
    q, dq, a = state
    return endpoint.admissible(params, q, dq, a, e)


class JerkModel(BoundsModel):
    """The jerk-limited bounds on a set with ``jerk_max``."""

    name = "jerk"
    state_names: ClassVar[tuple[str, ...]] = JERK_STATE_NAMES
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = (JERK_KEY,)
    oracles: ClassVar[Mapping[str, str]] = {
        "ipopt": "verify.models.jerk_limited.ipopt:JerkIpoptHorizonOracle",
        "socp": "verify.models.jerk_limited.socp:JerkSocpHorizonOracle",
        "dense": "verify.models.jerk_limited.greedy:GreedyBrakingOracle",
    }
    share = JERK_SHARE
    #: A jerk set's region is its binding constraint (:mod:`verify.models.jerk_limited.sampler`).
    fig3_regions = False
    definition: ClassVar[tuple[str, str] | None] = (
        "jerk_sets",
        "sets with a jerk_max: states (q, dq, ddq_prev), closed form "
        "core.jerk_acc_bounds, viable = core.is_jerk_viable, margin from greedy braking "
        "(verify.models.jerk_limited.viability_set), the jerk variant of each oracle, and "
        "condition_11 is core.satisfies_jerk_discretization_condition",
    )

    def applies(self, params: ParameterSet) -> bool:
        return has_jerk(params) and not settles(params) and not has_envelope(params)

    def sample(self, params: ParameterSet, n: int, seed: int) -> StateSample:
        return sample_jerk_states(params, n, seed)

    def closed_form(self, params: ParameterSet, values: Mapping[str, np.ndarray]) -> ClosedForm:
        """:func:`verify.models.jerk_limited.viability_set.closed_form` and its greedy-kernel
        margin."""
        q, dq, a = values["q"], values["dq"], values["ddq_prev"]
        cf = viability_set.closed_form(q, dq, a, params)
        margin = viability_set.viability_margin(q, dq, a, params)
        return ClosedForm(cf.lb, cf.ub, cf.viable, cf.repaired, margin)

    def stopping_steps(self, params: ParameterSet) -> int:
        """``ceil(dq_max / (ddq_max dt)) + 5 ceil(ddq_max / (J dt)) + 4``: greedy braking,
        then coming to rest with zero acceleration (:mod:`verify.models.jerk_limited.horizon`)."""
        brake = full_braking_steps(params.dq_max, params.ddq_max, params.dt)
        return brake + 5 * math.ceil(params.ddq_max / jerk_step(params) - 1e-12) + 4

    def condition(self, params: ParameterSet) -> bool:
        """:func:`core.satisfies_jerk_discretization_condition`."""
        return bool(satisfies_jerk_discretization_condition(jerk_limits(params), params.dt)[0])

    def endpoint_checks(self) -> EndpointChecks | None:
        """The exact checks of :mod:`verify.models.jerk_limited.endpoint`."""
        return EndpointChecks(_beyond, _admissible)
