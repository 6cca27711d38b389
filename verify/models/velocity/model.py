"""The velocity model: :func:`core.velocity_bounds` (the next velocity command of a
velocity-commanded joint) at the states ``(q, dq_prev)`` of a set with ``command =
"velocity"``, the sampler of :mod:`verify.models.velocity.sampler`, the braking-ramp margin
of :mod:`verify.models.velocity.viability_set`, the two programs of the truncated problem
with rest at ``N`` (``docs/velocity_oracles.md``) and no condition: the interval is exact
for every set."""

from __future__ import annotations

from collections.abc import Mapping
from typing import ClassVar

import numpy as np

import core
from verify.models.base import BoundsModel, ClosedForm, StateShare
from verify.models.velocity import viability_set
from verify.models.velocity.horizon import VELOCITY_STATE_NAMES, horizon_steps
from verify.models.velocity.keys import (
    COMMAND_KEY,
    DDQ_MIN_KEY,
    is_velocity_set,
    velocity_limits,
)
from verify.models.velocity.sampler import sample_velocity_states
from verify.sampling.strata import StateSample
from verify.sets.definition import ParameterKey, ParameterSet

#: A velocity set gets ``samples / VELOCITY_STATE_DIVISOR`` states (at least the floor of
#: :mod:`verify.sampling.budget`): its 27 built-in sets keep the main job short.
VELOCITY_STATE_DIVISOR = 10
VELOCITY_SHARE = StateShare(
    "velocity",
    f"--samples / {VELOCITY_STATE_DIVISOR}",
    lambda params, samples: samples // VELOCITY_STATE_DIVISOR,
)


class VelocityModel(BoundsModel):
    """The velocity-commanded joint's bounds on a set with ``command = "velocity"``."""

    name = "velocity"
    state_names: ClassVar[tuple[str, ...]] = VELOCITY_STATE_NAMES
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = (COMMAND_KEY, DDQ_MIN_KEY)
    oracles: ClassVar[Mapping[str, str]] = {
        "ipopt": "verify.models.velocity.ipopt:VelocityIpoptOracle",
        "socp": "verify.models.velocity.lp:VelocityLpOracle",
    }
    not_applicable: ClassVar[Mapping[str, str]] = {
        "dense": "the velocity problem is sampled exactly (the position is linear within a "
        "step): the horizon programs are the whole problem",
    }
    share = VELOCITY_SHARE
    #: A velocity set's region is the row of its upper bound
    #: (:mod:`verify.models.velocity.sampler`).
    fig3_regions = False
    definition: ClassVar[tuple[str, str] | None] = (
        "velocity_sets",
        "sets with command = velocity: states (q, dq_prev), closed form "
        "core.velocity_bounds (the next velocity command, q+ = q + dt v), viable = "
        "core.is_velocity_viable, margin from the braking ramps "
        "(verify.models.velocity.viability_set), oracles the truncated problem with rest at N "
        "as a linear program (socp: Clarabel) and by Ipopt (positions as variables), and "
        "condition_11 always true (the interval is exact without a condition)",
    )

    def applies(self, params: ParameterSet) -> bool:
        return is_velocity_set(params)

    def sample(self, params: ParameterSet, n: int, seed: int) -> StateSample:
        return sample_velocity_states(params, n, seed)

    def closed_form(self, params: ParameterSet, values: Mapping[str, np.ndarray]) -> ClosedForm:
        """:func:`core.velocity_bounds_with_info` and :func:`core.is_velocity_viable` at the
        states, the margin of :func:`verify.models.velocity.viability_set.viability_margin`."""
        q, v = (np.asarray(values[n], dtype=float) for n in self.state_names)
        limits = velocity_limits(params)
        info = core.velocity_bounds_with_info(q[:, None], v[:, None], limits, params.dt)
        viable = core.is_velocity_viable(q[:, None], v[:, None], limits, params.dt)[:, 0]
        return ClosedForm(
            np.asarray(info.lb)[:, 0],
            np.asarray(info.ub)[:, 0],
            np.asarray(viable, dtype=bool),
            np.asarray(info.repaired)[:, 0],
            viability_set.viability_margin(q, v, params),
        )

    def stopping_steps(self, params: ParameterSet) -> int:
        """:func:`verify.models.velocity.horizon.horizon_steps`: the longest braking ramp, the
        rest row and a spare step."""
        return horizon_steps(params)

    def condition(self, params: ParameterSet) -> bool:
        """Always true: the interval is exact without a condition
        (``docs/velocity_oracles.md``)."""
        return True
