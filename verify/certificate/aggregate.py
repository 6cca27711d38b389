"""The certificate of a campaign, aggregated from its store alone (rows and tolerances).

Each (parameter set, oracle) pair is judged by :func:`verify.certificate.rules.evaluate_pair`;
this module combines the verdicts: per set (``exact``, the compared states it rests on, the
measurements outside (11) and, for a settle set, the checks of its closed form of
:mod:`verify.certificate.settle_check`), per oracle over the sets satisfying (11), and
``certified`` (which a settle set's failed check also denies). Only the pairs whose oracle
applies to the set (:func:`verify.oracles.not_applicable`) are judged and read; each set
lists the others under ``not_applicable`` with the reason.
"""

from __future__ import annotations

from collections.abc import Sequence

from core.paper import Region
from verify.artifacts.certificate import (
    Certificate,
    OracleSummary,
    PairVerdict,
    ParameterSetVerdict,
    Scope,
    SettleCheck,
)
from verify.certificate.rules import (
    DEFINITIONS,
    agreeing_states,
    evaluate_pair,
    finite_max,
    outside_11,
)
from verify.certificate.settle_check import settle_check
from verify.oracles import HORIZON_OPTION, HORIZON_ORACLES, HORIZON_TWINS, split_applicable
from verify.sets.definition import FIELDS, ParameterSet
from verify.store import ResultRow


def _set_verdict(
    params: ParameterSet,
    pairs: list[PairVerdict],
    config: dict,
    strata: dict[str, int],
    skipped: dict[str, str],
    settled: SettleCheck | None = None,
) -> ParameterSetVerdict:
    # The oracles ``exact`` reads: all that apply under (11), the inner horizon ones outside.
    read = pairs if params.condition_11 else [e for e in pairs if e.oracle in HORIZON_ORACLES]
    if params.condition_11:
        exact, measured = all(e.agrees for e in pairs), None
    else:
        exact, measured = outside_11(pairs)
    if settled is not None:  # a settle set: its closed form's own checks too
        exact = exact and settled.endpoint_failures == settled.inclusion_failures == 0
    return ParameterSetVerdict(
        **{key: getattr(params, key) for key in FIELDS},
        model_keys=params.certificate_keys(),
        condition_11=params.condition_11,
        exact=exact,
        exact_support=min((e.n_compared for e in read), default=0),
        outside_11=measured,
        stopping_steps=params.stopping_steps,
        oracle_options=config["oracle_options"][params.name],
        passed={e.oracle: e.passed for e in pairs},
        n_states=sum(strata.values()),
        regions={k: v for k, v in strata.items() if v},
        settle_check=settled,
        not_applicable=skipped or None,
    )


def _n_states(params: ParameterSet, strata: dict[str, dict[str, int]]) -> int:
    """The number of states the sampler drew for ``params``."""
    return sum(strata[params.name].values())


def _oracle_summary(pairs: list[PairVerdict]) -> OracleSummary:
    return OracleSummary(
        scope="parameter sets satisfying their condition ((11), the robust or the jerk one)",
        n_sets=len(pairs),
        n_states=sum(e.n_states for e in pairs),
        n_compared=sum(e.n_compared for e in pairs),
        max_abs_err_lb=finite_max(e.max_abs_err_lb for e in pairs),
        max_abs_err_ub=finite_max(e.max_abs_err_ub for e in pairs),
        tolerance=finite_max(e.tolerance for e in pairs),
        failures=sum(e.failures for e in pairs),
        covered_by_twin=sum(e.covered_by_twin for e in pairs),
        out_of_tolerance=sum(e.out_of_tolerance for e in pairs),
        reexamined=sum(e.reexamined for e in pairs),
        agreed_infeasible=sum(e.agreed_infeasible for e in pairs),
        passed=bool(pairs) and all(e.passed for e in pairs),
        tolerance_justifications=sorted({e.tolerance_justification for e in pairs}),
        timing={"solve_time_total_s": sum(e.timing["solve_time_total_s"] or 0.0 for e in pairs)},
    )


def _horizon(options: dict, oracle: str) -> int | None:
    return options.get(oracle, {}).get(HORIZON_OPTION)


def _twin_agrees(
    oracle: str, oracles: list[str], options: dict, agrees: dict[str, frozenset[int]]
) -> frozenset[int]:
    """The states the oracle's twin answered in agreement, if the twin ran the same horizon."""
    twin = HORIZON_TWINS.get(oracle)
    if twin not in oracles or _horizon(options, oracle) != _horizon(options, twin):
        return frozenset()
    return agrees[twin]


def build_certificate(
    config: dict,
    parameter_sets: Sequence[ParameterSet],
    rows: Sequence[ResultRow],
    tolerances: dict[tuple[str, str], tuple[float, str]],
    strata: dict[str, dict[str, int]],
    timing: dict | None = None,
    provenance: dict | None = None,
) -> Certificate:
    """The certificate from the store's rows and tolerances.

    Args:
        config: The campaign configuration (:meth:`verify.campaign.CampaignConfig.as_dict`).
        parameter_sets: The sets, in campaign order.
        rows: Every result row.
        tolerances: ``(set, oracle) -> (value, justification)``.
        strata: ``set -> stratum -> number of states`` (the sampler's counts).
        timing: Wall time etc.; kept under ``timing``, outside what two runs must share.
        provenance: What produced the certificate
            (:func:`verify.certificate.integrity.provenance`).
    """
    slack = float(config["boundary_slack"])
    by_pair: dict[tuple[str, str], list[ResultRow]] = {}
    for row in rows:
        by_pair.setdefault((row.parameter_set, row.oracle), []).append(row)
    details: list[PairVerdict] = []
    entries = []
    for params in parameter_sets:
        n_expected = _n_states(params, strata)
        options = config["oracle_options"][params.name]
        oracles, skipped = split_applicable(config["oracles"], params)
        agrees = {
            oracle: agreeing_states(
                params,
                by_pair.get((params.name, oracle), []),
                tolerances.get((params.name, oracle)),
                slack,
            )
            for oracle in oracles
        }
        pairs = [
            evaluate_pair(
                params,
                oracle,
                by_pair.get((params.name, oracle), []),
                n_expected,
                tolerances.get((params.name, oracle)),
                slack,
                _twin_agrees(oracle, oracles, options, agrees),
                samples=int(config["samples"]),
            )
            for oracle in oracles
        ]
        details.extend(pairs)
        settled = None
        if params.model.settling:
            settled = settle_check(
                params, [r for o in oracles for r in by_pair.get((params.name, o), [])]
            )
        entries.append(_set_verdict(params, pairs, config, strata[params.name], skipped, settled))

    # Each oracle over the sets it applies to (its pairs) that satisfy their condition.
    summary = {
        oracle: _oracle_summary([e for e in details if e.oracle == oracle and e.condition_11])
        for oracle in config["oracles"]
    }
    regions: dict[str, int] = {}
    for counts in strata.values():
        for name, count in counts.items():
            regions[name] = regions.get(name, 0) + count
    fig3: dict[str, int] = {}
    # A state's region is a Fig. 3 one only where the model says so (the jerk model's is its
    # binding constraint, verify.models.jerk_limited.sampler).
    seen = {
        (p.name, i)
        for p in parameter_sets
        if not p.model.fig3_regions
        for i in range(_n_states(p, strata))
    }
    for row in rows:
        key = (row.parameter_set, row.state_index)
        if key not in seen:
            seen.add(key)
            name = Region(row.region).name.lower()
            fig3[name] = fig3.get(name, 0) + 1

    certified_sets = [p.name for p in parameter_sets if p.condition_11]
    settle_checks = [e.settle_check for e in entries if e.settle_check and e.condition_11]
    return Certificate(
        certified=bool(certified_sets)
        and all(e.passed for e in details if e.condition_11)
        and all(c.passed for c in settle_checks),
        scope=Scope(
            certified_sets=certified_sets,
            measured_only_sets=[p.name for p in parameter_sets if not p.condition_11],
        ),
        oracles=summary,
        parameter_sets=entries,
        regions=regions,
        fig3_regions=dict(sorted(fig3.items())),
        details=details,
        config=config,
        definitions=DEFINITIONS,
        timing=timing or {},
        provenance=provenance or {},
    )
