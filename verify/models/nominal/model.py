"""The nominal model: Algorithm 3 (:func:`core.acc_bounds`) at the states ``(q, dq)`` of a
set without error bounds or jerk limit, its kernel ``Vc`` (eq. (10)), the stratified sampler
of :mod:`verify.sampling.strata`, the oracles of problems (4) and (12), ``N*`` of
:func:`verify.sets.definition.stopping_horizon` and condition (11)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np

from core import satisfies_discretization_condition
from verify.models.base import BoundsModel, ClosedForm, EndpointChecks, StateShare
from verify.models.jerk_limited import endpoint
from verify.models.nominal.kernel import NominalKernel
from verify.oracles.base import METHODS
from verify.sampling.strata import STATE_NAMES, StateSample, sample_states
from verify.sets import viability
from verify.sets.definition import ParameterSet, stopping_horizon

#: A nominal set gets every one of the campaign's ``--samples`` states.
NOMINAL_SHARE = StateShare("nominal", "--samples {samples}", lambda params, samples: samples)


def _beyond(params: ParameterSet, state, e, mirrored: bool = False) -> str | None:
    """:func:`verify.models.jerk_limited.endpoint.beyond_upper_end` without a jerk limit, at rest
    command ``ddq_prev = 0``."""
    q, dq = state
    return endpoint.beyond_upper_end(params, q, dq, 0.0, e, mirrored=mirrored)


def _admissible(params: ParameterSet, state, e) -> str | None:
    """:func:`verify.models.jerk_limited.endpoint.admissible` without a jerk limit
    (``ddq_prev = 0``)."""
    q, dq = state
    return endpoint.admissible(params, q, dq, 0.0, e)


class NominalModel(BoundsModel):
    """Algorithm 3 on a set without error bounds, jerk limit or settling."""

    name = "nominal"
    state_names = STATE_NAMES
    oracles: ClassVar[Mapping[str, str]] = METHODS
    #: The kernel and closed form at the states (:mod:`verify.sets.viability`).
    kernel: ClassVar[NominalKernel] = NominalKernel()
    share = NOMINAL_SHARE

    def applies(self, params: ParameterSet) -> bool:
        return not params.options

    def sample(self, params: ParameterSet, n: int, seed: int) -> StateSample:
        return sample_states(params, n, seed)

    def closed_form(self, params: ParameterSet, values: Mapping[str, np.ndarray]) -> ClosedForm:
        """Algorithm 3 (or the model's variant of :func:`verify.sets.viability.closed_form_info`),
        the kernel of :func:`verify.sets.viability.is_viable` and its margin."""
        q, dq = values["q"], values["dq"]
        info = viability.closed_form_info(q, dq, params)
        return ClosedForm(
            info.lb[:, 0],
            info.ub[:, 0],
            viability.is_viable(q, dq, params),
            info.repaired[:, 0],
            viability.viability_margin(q, dq, params),
        )

    def stopping_steps(self, params: ParameterSet) -> int:
        """:func:`verify.sets.definition.stopping_horizon`, braking with ``ddq_max``."""
        return stopping_horizon(params.dq_max, params.ddq_max, params.dt)

    def condition(self, params: ParameterSet) -> bool:
        """Condition (11): :func:`core.satisfies_discretization_condition`."""
        return bool(satisfies_discretization_condition(params.limits, params.dt)[0])

    def endpoint_checks(self) -> EndpointChecks | None:
        """The exact checks of problem (4): the jerk-limited ones without a jerk limit."""
        return EndpointChecks(_beyond, _admissible)
