"""The robust model: :func:`core.robust_acc_bounds` at measured states ``(q, dq)`` of a set
with nonzero error bounds (``accel_error``, ``position_error``, ``velocity_error``), its
robust kernel (:mod:`verify.sets.viability`), the robust oracles of this folder and the robust
condition :func:`core.satisfies_robust_discretization_condition`."""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from typing import ClassVar

from core import (
    BoundsError,
    ConditionWarning,
    RobustAccBoundsCalculator,
    satisfies_robust_discretization_condition,
)
from verify.models.base import StateShare
from verify.models.nominal.kernel import NominalKernel
from verify.models.nominal.model import NominalModel
from verify.models.robust.horizon import inner_scope
from verify.models.robust.kernel import RobustKernel
from verify.models.robust.keys import ERROR_KEYS, braking, error_bounds, is_robust
from verify.sets.definition import ConfigError, ParameterKey, ParameterSet, stopping_horizon

#: A robust set's states are the campaign's ``samples`` divided by this
#: (:mod:`verify.sampling.budget`).
ROBUST_STATE_DIVISOR = 2
#: Horizon of a robust set under its (11), in multiples of its ``N*`` (robust braking):
#: the inner (tube) program needs room to brake and settle into its cycling box. At ``N*``
#: it left a gap of 0.22 rad/s^2 below the outer value (which the closed form and the dense
#: oracle matched to 2e-10) at (-1.779, -1.998) of the Fig. 4 joint with E = 20 % of
#: ddq_max; at ``2 N*`` the bracket closed there to 1e-11 (docs/robust_oracles.md).
ROBUST_HORIZON_FACTOR = 2


class RobustModel(NominalModel):
    """The robust bounds on a set with nonzero error bounds."""

    name = "robust"
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = ERROR_KEYS
    oracles: ClassVar[Mapping[str, str]] = {
        "ipopt": "verify.models.robust.ipopt:RobustIpoptHorizonOracle",
        "socp": "verify.models.robust.socp:RobustSocpHorizonOracle",
        "dense": "verify.models.robust.dense:RobustDenseTimeOracle",
    }
    horizon_factor = ROBUST_HORIZON_FACTOR
    kernel: ClassVar[NominalKernel] = RobustKernel()
    share = StateShare(
        "robust",
        f"--samples / {ROBUST_STATE_DIVISOR}",
        lambda params, samples: samples // ROBUST_STATE_DIVISOR,
    )
    definition: ClassVar[tuple[str, str] | None] = (
        "robust_sets",
        "sets with a nonzero accel_error, position_error or velocity_error: closed "
        "form core.robust_acc_bounds, the robust variant of each oracle, viable = the estimation "
        "box lies in the robust kernel (Vc with braking ddq_max - E), and condition_11 is "
        "core.satisfies_robust_discretization_condition",
    )

    def applies(self, params: ParameterSet) -> bool:
        return is_robust(params)

    def stopping_steps(self, params: ParameterSet) -> int:
        """:func:`verify.sets.definition.stopping_horizon` with the braking ``ddq_max - E``."""
        return stopping_horizon(params.dq_max, braking(params), params.dt)

    def check(self, params: ParameterSet) -> None:
        """Refuse errors for which no measured state has a robust interval (core says why).

        A set outside its condition is a valid set (:attr:`condition_11` says so and the
        certificate judges it), so the :class:`core.ConditionWarning` is silenced."""
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConditionWarning)
                RobustAccBoundsCalculator(params.limits, params.dt, error_bounds(params))
        except BoundsError as error:
            raise ConfigError(f"parameter set {params.name!r}: {error}") from None

    def condition(self, params: ParameterSet) -> bool:
        """The robust condition :func:`core.satisfies_robust_discretization_condition`."""
        return bool(
            satisfies_robust_discretization_condition(
                params.limits, params.dt, error_bounds(params)
            )[0]
        )

    def endpoint_checks(self):
        """None: no exact checks of the robust problem are written."""
        return None

    def horizon_scope(self, params: ParameterSet) -> str | None:
        """:func:`verify.models.robust.horizon.inner_scope`."""
        return inner_scope(params)
