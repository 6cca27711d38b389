"""What a bounds model provides to a certification campaign: :class:`BoundsModel`.

A *bounds model* is one kind of closed-form bounds under test (nominal, robust,
jerk-limited, settling, ...): its parameter set keys, the names of the values that make up
one of its states, its sampler, its closed form, its oracles, its stopping horizon and its
condition (11). The campaign, the store, the certificate and the report read a model only
through this class; each model lives in its own folder of :mod:`verify.models` and is listed
once in :data:`verify.models.MODELS`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING, ClassVar

import numpy as np

if TYPE_CHECKING:
    from verify.sampling.strata import StateSample
    from verify.sets.definition import ParameterKey, ParameterSet

#: ``beyond(params, state, e, mirrored=False)``: why the command ``e`` beyond the upper end
#: (the lower end, ``mirrored``, with ``e`` negated) is inadmissible at ``state``, ``None``
#: if it is not proven.
BeyondCheck = Callable[..., str | None]
#: ``admissible(params, state, e)``: how the command ``e`` is proven admissible, or ``None``.
AdmissibleCheck = Callable[["ParameterSet", tuple[float, ...], Fraction], str | None]


@dataclass(frozen=True)
class ClosedForm:
    """The bounds under test at the states of one set, with what the certificate needs.

    ``viable``: the state lies in the model's kernel; ``repaired``: the closed form found the
    interval empty and its policy returned one point (:attr:`core.AccBounds.repaired`);
    ``margin``: the signed distance of the state to the kernel's boundary, in units of
    ``dq_max`` (positive inside).
    """

    lb: np.ndarray
    ub: np.ndarray
    viable: np.ndarray
    repaired: np.ndarray
    margin: np.ndarray


@dataclass(frozen=True)
class StateShare:
    """How many of a campaign's ``--samples`` states a set of the model gets
    (:mod:`verify.sampling.budget`): ``budget(params, samples)`` before the floor, and the
    rule in words for the line ``certify`` prints; models of one share are counted together
    under ``name``."""

    name: str
    rule: str
    budget: Callable[[ParameterSet, int], int]


@dataclass(frozen=True)
class EndpointChecks:
    """The exact checks that re-examine a disputed closed-form end
    (:mod:`verify.campaign.reexamine`): the command beyond the end inadmissible, and one
    inside it admissible, at a state given as the model's state values."""

    beyond: BeyondCheck
    admissible: AdmissibleCheck

    def side_proof(
        self,
        params: ParameterSet,
        state: tuple[float, ...],
        interval: tuple[float, float],
        side: str,
        tol: float,
    ) -> str | None:
        """The proof that the closed form's ``side`` end ``e`` of ``interval`` is within
        ``tol`` of the true one: the command ``tol`` beyond ``e`` inadmissible, and one
        between ``e`` and ``tol`` inside it (within the interval) admissible; ``None`` if
        either fails."""
        t, lb, ub = Fraction(tol), Fraction(interval[0]), Fraction(interval[1])
        if side == "ub":
            outside, inside = ub + t, (max(ub - t, lb) + ub) / 2
            why = self.beyond(params, state, outside)
        else:
            outside, inside = lb - t, (lb + min(lb + t, ub)) / 2
            why = self.beyond(params, state, -outside, mirrored=True)
        how = why and self.admissible(params, state, inside)
        if not how:
            return None
        return (
            f"{side}: {float(outside)!r} inadmissible, {why}; {float(inside)!r} admissible, {how}"
        )


class BoundsModel(ABC):
    """One bounds model, as the campaign, the store, the certificate and the report see it.

    Class attributes:
        name: The model's name (the kind of set it certifies).
        state_names: The values that make up one state, in the order an oracle's
            ``solve(*state)`` takes them and a store row records them.
        parameter_keys: The optional ``[[parameter_sets]]`` keys the model reads beyond the
            six every set has, each declared with its default, validation, exclusions and
            report unit (the certificate's ``parameter_sets`` entries carry them); a key two
            models read is the same declaration in both.
        oracles: Oracle name -> ``"module:Class"`` of the model's variant of that method.
        not_applicable: Oracle name -> why the model has no variant of it (one line).
        horizon_factor: The horizon oracles' ``N`` over the stopping horizon ``N*`` on a set
            that satisfies the model's condition.
        share: The set's share of ``--samples``.
        fig3_regions: Whether a state's ``region`` is a Fig. 3 region (counted in the
            certificate's ``fig3_regions``).
        definition: ``(key, text)`` the certificate's ``definitions`` carry for the model's
            sets, ``None`` for none.
        settling: Whether the bounds under test are settling bounds, an inner part of the
            exact interval :meth:`exact_interval`, checked besides the oracles by
            :mod:`verify.certificate.settle_check`.
        sandwich: Whether the horizon oracles' inner and outer variants bracket more than
            the horizon (a restriction and a relaxation of a non-convex constraint): an
            inner value off the closed form that lies in the bracket is ``bracketed``, not
            a failure (:mod:`verify.certificate.rules`).
    """

    name: ClassVar[str]
    state_names: ClassVar[tuple[str, ...]]
    parameter_keys: ClassVar[tuple[ParameterKey, ...]] = ()
    oracles: ClassVar[Mapping[str, str]]
    not_applicable: ClassVar[Mapping[str, str]] = {}
    horizon_factor: ClassVar[int] = 1
    share: ClassVar[StateShare]
    fig3_regions: ClassVar[bool] = True
    definition: ClassVar[tuple[str, str] | None] = None
    settling: ClassVar[bool] = False
    sandwich: ClassVar[bool] = False

    @abstractmethod
    def applies(self, params: ParameterSet) -> bool:
        """Whether ``params`` is a set of this model (exactly one registered model applies)."""

    @abstractmethod
    def sample(self, params: ParameterSet, n: int, seed: int) -> StateSample:
        """``n`` states of ``params``, deterministic in ``seed``."""

    @abstractmethod
    def closed_form(self, params: ParameterSet, values: Mapping[str, np.ndarray]) -> ClosedForm:
        """The bounds under test, the kernel and the margin at 1-D arrays of states, one
        array per name of :attr:`state_names`."""

    @abstractmethod
    def stopping_steps(self, params: ParameterSet) -> int:
        """``N*``: the horizon from which the inner truncated problem is exact under the
        model's condition."""

    @abstractmethod
    def condition(self, params: ParameterSet) -> bool:
        """Whether the set satisfies the model's condition (11), under which the closed
        form is claimed exact."""

    def check(self, params: ParameterSet) -> None:
        """Refuse a set of the model that its keys' validation alone cannot
        (:class:`~verify.sets.definition.ConfigError`); nothing by default."""
        return None

    def endpoint_checks(self) -> EndpointChecks | None:
        """The exact endpoint checks of the model's problem, ``None`` where there are none
        (a disputed answer then stays disputed)."""
        return None

    def horizon_scope(self, params: ParameterSet) -> str | None:
        """Why the model's inner horizon program cannot answer any state of ``params``
        (``"outside scope: ..."``), ``None`` when it can."""
        return None

    def exact_interval(
        self, params: ParameterSet, values: Mapping[str, np.ndarray]
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """For a model whose bounds are an inner part of another model's exact interval
        (the settling bounds), that exact interval at the states (shape ``(n, 1)`` each),
        checked by :mod:`verify.certificate.settle_check`; ``None`` otherwise."""
        return None

    def state_of(self, values: Mapping[str, float]) -> tuple[float, ...]:
        """A state's values in :attr:`state_names` order."""
        return tuple(float(values[name]) for name in self.state_names)


#: The members every model provides (checked for every registered model by the tests).
PROTOCOL: Sequence[str] = (
    "name",
    "state_names",
    "parameter_keys",
    "oracles",
    "not_applicable",
    "horizon_factor",
    "share",
    "fig3_regions",
    "definition",
    "settling",
    "sandwich",
    "applies",
    "sample",
    "closed_form",
    "stopping_steps",
    "condition",
    "check",
    "endpoint_checks",
    "horizon_scope",
    "exact_interval",
    "state_of",
)
