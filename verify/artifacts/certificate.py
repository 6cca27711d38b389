"""``certificate.json``: the verdict of a campaign (written by ``python -m verify certify``).

The top-level keys ``certified``, ``oracles``, ``parameter_sets`` and ``regions`` are the
command's contract; the meaning of each count is in :data:`verify.certificate.rules.DEFINITIONS`,
which the certificate also carries under ``definitions``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any

from verify.artifacts import registry
from verify.artifacts.base import FLATTEN, OMIT_NONE, Artifact
from verify.sets.definition import MODEL_REGISTRY

#: The fewest compared states on which a (set, oracle) pair passes and a set's ``exact`` is
#: decided (the rule of :mod:`verify.certificate.rules`; agreement on a handful of states is
#: no evidence of exactness).
MIN_COMPARED = 10


@dataclass(frozen=True)
class StateRecord:
    """One row of the campaign, as quoted in the certificate (a worst case or a failure)."""

    state_index: int
    q: float
    #: The state's velocity (for a velocity set's state ``(q, dq_prev)``, the last command).
    dq: float
    stratum: str
    closed_form: list[float | None]
    oracle: list[float | None]
    status: str


@dataclass(frozen=True)
class ReexaminedRecord:
    """A re-examined row: the state as quoted, and what was proven about the closed form."""

    state: StateRecord
    proof: str


@dataclass(frozen=True)
class PairVerdict:
    """The verdict of one oracle on one parameter set (an entry of ``details``).

    The fields from ``max_gap_ub`` on exist for horizon oracles only (inner and outer values).
    """

    parameter_set: str
    oracle: str
    condition_11: bool
    n_states: int
    n_expected: int
    n_compared: int
    max_abs_err_lb: float | None
    max_abs_err_ub: float | None
    tolerance: float | None
    tolerance_justification: str
    failures: int
    solver_failures: int
    covered_by_twin: int
    false_infeasible: int
    false_feasible: int
    borderline_infeasible: int
    borderline_feasible: int
    agreed_infeasible: int
    agreed_empty: int
    out_of_tolerance: int
    status_counts: dict[str, int]
    #: Every check but the number of compared states holds (``definitions``: agrees).
    agrees: bool
    #: At least ``verify.certificate.rules.MIN_COMPARED`` compared states.
    enough_evidence: bool
    passed: bool
    #: The ``--samples`` estimated to give enough compared states (``None``: enough now).
    samples_needed: int | None
    #: Why the pair does not pass (``None`` when it passes).
    reason: str | None
    worst_lb: StateRecord | None
    worst_ub: StateRecord | None
    first_failure: StateRecord | None
    #: The solver failures the twin horizon oracle's agreeing answers cover.
    covered_states: list[StateRecord]
    timing: dict[str, float | None]
    #: Out-of-tolerance rows settled by an exact proof (:mod:`verify.campaign.reexamine`).
    reexamined: int = 0
    reexamined_states: list[ReexaminedRecord] = field(default_factory=list)
    max_gap_ub: float | None = field(default=None, metadata=OMIT_NONE)
    max_gap_lb: float | None = field(default=None, metadata=OMIT_NONE)
    ub_excess: float | None = field(default=None, metadata=OMIT_NONE)
    lb_excess: float | None = field(default=None, metadata=OMIT_NONE)
    no_horizon_can_save: int | None = field(default=None, metadata=OMIT_NONE)
    closed_form_empty_too: int | None = field(default=None, metadata=OMIT_NONE)
    outer_infeasible_too: int | None = field(default=None, metadata=OMIT_NONE)
    #: Rows inside the bracket of a sandwich model's oracles (:mod:`verify.certificate.rules`).
    bracketed: int | None = field(default=None, metadata=OMIT_NONE)
    bracketed_states: list[StateRecord] | None = field(default=None, metadata=OMIT_NONE)


@dataclass(frozen=True)
class Outside11:
    """What the campaign measured on a set that violates (11), from its inner horizon oracles."""

    horizon_oracles: list[str]
    ub_excess: float | None = None
    lb_excess: float | None = None
    no_horizon_can_save: int | None = None
    no_horizon_can_save_by_oracle: dict[str, int] = field(default_factory=dict)
    closed_form_empty_too_by_oracle: dict[str, int] = field(default_factory=dict)
    outer_infeasible_too_by_oracle: dict[str, int] = field(default_factory=dict)
    out_of_tolerance_by_oracle: dict[str, int] = field(default_factory=dict)
    reason: str | None = field(default=None, metadata=OMIT_NONE)


@dataclass(frozen=True)
class SettleCheck:
    """The checks of a settle set's closed form besides the oracles' rows
    (:mod:`verify.certificate.settle_check`): at every viable state where the settling
    interval is not empty, its ends proven exactly within ``endpoint_margin`` of the
    settling problem's (the command that far beyond each end inadmissible, one at most that
    far inside it admissible) and the interval inside Algorithm 3's (the jerk bounds') to
    ``inclusion_tolerance``."""

    n_checked: int
    endpoint_margin: float
    endpoints_proven: int
    endpoint_failures: int
    inclusion_tolerance: float
    #: ``max(lb_exact - lb, ub - ub_exact)``: negative when the interval is strictly inside.
    max_inclusion_excess: float | None
    inclusion_failures: int
    #: At least ``MIN_COMPARED`` states checked.
    enough_evidence: bool
    passed: bool
    first_failure: str | None = field(default=None, metadata=OMIT_NONE)


def _declared_keys() -> dict[str, Any]:
    """The models' keys (:func:`verify.models.parameter_keys`), the registry imported by name
    on first use (it builds on the campaign's modules, which this module must not import)."""
    return importlib.import_module(MODEL_REGISTRY).parameter_keys()


def model_columns() -> dict[str, str]:
    """``key -> unit`` of the models' keys shown as columns of the report's parameter-set
    table (:attr:`verify.sets.definition.ParameterKey.unit`)."""
    return {key: spec.unit for key, spec in _declared_keys().items() if spec.unit}


@dataclass(frozen=True)
class ParameterSetVerdict:
    """One parameter set: its limits, its models' keys (:attr:`model_keys`), condition (11)
    (the condition of its model) and the measured verdict ``exact``."""

    name: str
    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float
    #: The keys of the bounds models, as the set carries them
    #: (:meth:`verify.sets.definition.ParameterSet.certificate_keys`): keys of the entry.
    model_keys: dict[str, Any] = field(metadata=FLATTEN)
    condition_11: bool
    exact: bool
    #: The compared states ``exact`` rests on (the fewest over the oracles it reads).
    exact_support: int
    stopping_steps: int
    oracle_options: dict[str, dict]
    passed: dict[str, bool]
    n_states: int
    regions: dict[str, int]
    outside_11: Outside11 | None = field(default=None, metadata=OMIT_NONE)
    #: The checks of a settle set's closed form (the settling bounds under test).
    settle_check: SettleCheck | None = field(default=None, metadata=OMIT_NONE)
    #: The campaign's oracles that do not apply to the set, each with the reason
    #: (:func:`verify.oracles.not_applicable`): not run, not in ``passed`` nor ``exact``.
    not_applicable: dict[str, str] | None = field(default=None, metadata=OMIT_NONE)

    @property
    def decided(self) -> bool:
        """Whether ``exact`` is evidence: false (a counterexample, however few states were
        compared), or true on at least :data:`MIN_COMPARED` compared states."""
        return not self.exact or self.exact_support >= MIN_COMPARED

    @property
    def condition(self) -> str:
        """The name of the set's condition ``condition_11`` stands for: the ``condition`` of
        the first key the set carries with a value other than its default that declares one
        (:class:`verify.sets.definition.ParameterKey`), (11) for none."""
        declared = _declared_keys()
        for key, value in self.model_keys.items():
            spec = declared.get(key)
            if spec is not None and spec.condition and value not in (None, spec.default):
                return spec.condition
        return "(11)"


@dataclass(frozen=True)
class OracleSummary:
    """One oracle over every parameter set that satisfies (11)."""

    scope: str
    n_sets: int
    n_states: int
    n_compared: int
    max_abs_err_lb: float | None
    max_abs_err_ub: float | None
    tolerance: float | None
    failures: int
    covered_by_twin: int
    out_of_tolerance: int
    agreed_infeasible: int
    passed: bool
    tolerance_justifications: list[str]
    timing: dict[str, float | None]
    #: Out-of-tolerance rows settled by an exact proof (:mod:`verify.campaign.reexamine`).
    reexamined: int = 0


@dataclass(frozen=True)
class Scope:
    """Which sets the verdict ``certified`` covers, and which are only measured."""

    certified_sets: list[str]
    measured_only_sets: list[str]


@dataclass(frozen=True)
class Certificate(Artifact):
    """The certificate of a campaign (see :mod:`verify.certificate`)."""

    SPEC = registry.CERTIFICATE
    #: 2: parameter sets carry their error bounds (robust sets). 3: solver failures covered by
    #: the twin horizon oracle (``covered_by_twin``, ``covered_states``). 4: the evidence of a
    #: verdict (``agrees``, ``enough_evidence``, ``samples_needed``, ``reason``,
    #: ``exact_support``).
    SCHEMA_VERSION = 4

    certified: bool
    scope: Scope
    oracles: dict[str, OracleSummary]
    parameter_sets: list[ParameterSetVerdict]
    regions: dict[str, int]
    fig3_regions: dict[str, int]
    details: list[PairVerdict]
    config: dict
    definitions: dict[str, str]
    timing: dict = field(default_factory=dict)
    #: Project version and commit, solver versions, digest of the store.
    provenance: dict = field(default_factory=dict)

    def without_timing(self) -> dict:
        """The JSON form minus every timing field: what two equivalent runs share."""
        data = self.to_json()
        data.pop("timing", None)
        for entry in (*data["details"], *data["oracles"].values()):
            entry.pop("timing", None)
        return data

    def parameter_set(self, name: str) -> ParameterSetVerdict:
        """The entry of the set ``name`` (``KeyError`` if the campaign has none)."""
        for entry in self.parameter_sets:
            if entry.name == name:
                return entry
        raise KeyError(name)

    def not_applicable_to(self, oracle: str) -> list[str]:
        """The sets the campaign's ``oracle`` does not apply to (not run on them)."""
        return [p.name for p in self.parameter_sets if oracle in (p.not_applicable or {})]

    def pairs(self, parameter_set: str) -> list[PairVerdict]:
        """The per-oracle verdicts of one set, in campaign order."""
        return [d for d in self.details if d.parameter_set == parameter_set]
