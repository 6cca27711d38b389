"""The interface every oracle implements: built once per parameter set, solved per state.

An oracle computes, independently of :mod:`core`, numerical ground truth for the interval
of admissible initial accelerations at a state ``(q, dq)``:

* horizon oracles (Ipopt, SOCP) solve problem (4) truncated at ``N`` steps, twice: the
  *inner* variant with the terminal constraint ``dq_N = 0`` (a feasible set inside the true
  one, exact once ``N >= N*`` under (11)) and the *outer* variant without it (a superset);
  so ``lb_outer <= true lb <= lb`` and ``ub <= true ub <= ub_outer``;
* the dense-time oracle solves problem (12) by sampling; it has no outer values (``nan``).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

from verify.sets.definition import ParameterSet
from verify.status import INFEASIBLE, OK

__all__ = ["INFEASIBLE", "METHODS", "OK", "Oracle", "OracleResult", "Tolerance"]

#: The oracle names (methods) a campaign may ask for, each with its nominal variant
#: (``"module:Class"``, the oracles of :class:`verify.models.nominal.model.NominalModel`).
METHODS = {
    "ipopt": "verify.oracles.ipopt:IpoptHorizonOracle",
    "socp": "verify.oracles.socp:SocpHorizonOracle",
    "dense": "verify.oracles.dense_time:DenseTimeOracle",
}


@dataclass(frozen=True)
class OracleResult:
    """Bounds at one state. ``lb``/``ub`` are the inner (or only) values."""

    lb: float
    ub: float
    lb_outer: float = math.nan
    ub_outer: float = math.nan
    status: str = OK
    solve_time: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status == OK


@dataclass(frozen=True)
class Tolerance:
    """Largest admissible |closed form - oracle|, with the reason for that number."""

    value: float
    justification: str


class Oracle(ABC):
    """Numerical ground truth for one parameter set, at states of its model.

    ``state_names`` are the values of one state, in the order :meth:`solve` takes them: the
    :attr:`verify.models.base.BoundsModel.state_names` of the model the oracle belongs to.
    """

    name: ClassVar[str]
    state_names: ClassVar[tuple[str, ...]] = ("q", "dq")

    def __init__(self, params: ParameterSet) -> None:
        self.params = params

    @abstractmethod
    def tolerance(self) -> Tolerance:
        """Tolerance on the bounds for this parameter set and the oracle's settings."""

    @abstractmethod
    def solve(self, *state: float) -> OracleResult:
        """Bounds at the state (its values in :attr:`state_names` order); solver failures
        are reported in ``status``, never raised."""

    def state_values(self, state: tuple[float, ...]) -> tuple[float, ...]:
        """``state`` as floats, refused (``TypeError``) unless it has one value per name of
        :attr:`state_names`."""
        if len(state) != len(self.state_names):
            raise TypeError(
                f"{type(self).__name__}.solve takes the state {self.state_names}, got "
                f"{len(state)} value(s)"
            )
        return tuple(float(x) for x in state)
