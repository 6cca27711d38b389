"""The table ``python -m verify certify`` prints: one line per (set, oracle) with the states
it compared, why a pair does not pass, the oracles that do not apply to a set and why, the
sets outside their condition, then totals."""

from __future__ import annotations

from verify.artifacts.certificate import (
    MIN_COMPARED,
    Certificate,
    PairVerdict,
    ParameterSetVerdict,
    SettleCheck,
)
from verify.oracles import HORIZON_TWINS


def _fmt(value: float | int | None) -> str:
    if value is None:
        return "-"
    return format(value, ".2e") if isinstance(value, float) else str(value)


def verdict(entry: PairVerdict) -> str:
    """A pair's verdict: ``pass``, ``too few`` (agrees on fewer than ``MIN_COMPARED``
    compared states), ``FAIL``, or ``measure`` (a set outside its condition)."""
    if not entry.condition_11:
        return "measure"
    if entry.passed:
        return "pass"
    return "too few" if entry.agrees else "FAIL"


def exact_line(certificate: Certificate, entry: ParameterSetVerdict) -> str:
    """``exact`` of a set and the compared states it rests on, with the ``--samples`` that
    would decide it when it is true on fewer than ``MIN_COMPARED``."""
    text = f"exact={str(entry.exact).lower()} on {entry.exact_support} compared states"
    if not entry.decided:
        more = [e.samples_needed for e in certificate.pairs(entry.name) if e.samples_needed]
        text += f" (too few to decide, at least {MIN_COMPARED} needed"
        text += f": raise --samples to {max(more)})" if more else ")"
    return text


def settle_line(name: str, check: SettleCheck) -> str:
    """A settle set's checks of its closed form (:mod:`verify.certificate.settle_check`)."""
    verdict = "pass" if check.passed else "too few" if not check.enough_evidence else "FAIL"
    proven = check.endpoints_proven + check.endpoint_failures
    ends = (
        f"ends proven exactly within {_fmt(check.endpoint_margin)} on "
        f"{check.endpoints_proven} ({check.endpoint_failures} not)"
        if proven
        else "ends judged by the oracles only (no exact proof for this model)"
    )
    text = (
        f"{name}: settling interval on {check.n_checked} states: {ends}, inside the exact "
        "interval to "
        f"{_fmt(check.inclusion_tolerance)} (largest excess {_fmt(check.max_inclusion_excess)}, "
        f"{check.inclusion_failures} beyond): {verdict}"
    )
    return text + (f"; first failure: {check.first_failure}" if check.first_failure else "")


def not_run(entry: ParameterSetVerdict) -> list[tuple[str, str]]:
    """The oracles of the campaign that do not apply to the set, with the reason."""
    return sorted((entry.not_applicable or {}).items())


def format_summary(certificate: Certificate) -> str:
    """The summary table of a certificate, as printed at the end of a campaign."""
    header = (
        f"{'parameter set':<26} {'cond':<4} {'oracle':<6} {'states':>6} {'compared':>8} "
        f"{'err lb':>9} {'err ub':>9} {'tol':>9} {'fail':>4} {'twin':>4} {'verdict':<7}"
    )
    lines = [header, "-" * len(header)]
    for e in certificate.details:
        lines.append(
            f"{e.parameter_set:<26} {'yes' if e.condition_11 else 'no':<4} "
            f"{e.oracle:<6} {e.n_states:>6} {e.n_compared:>8} "
            f"{_fmt(e.max_abs_err_lb):>9} {_fmt(e.max_abs_err_ub):>9} "
            f"{_fmt(e.tolerance):>9} {e.failures:>4} {e.covered_by_twin:>4} {verdict(e):<7}"
        )
    lines.append(
        "cond: the set's condition holds ((11), robust or jerk); a pair passes on at least "
        f"{MIN_COMPARED} compared states"
    )
    failing = [e for e in certificate.details if e.condition_11 and not e.passed]
    if failing:
        lines.append("not passed:")
        lines += [f"  {e.parameter_set}/{e.oracle}: {e.reason}" for e in failing]
    skipped = [(p.name, o, why) for p in certificate.parameter_sets for o, why in not_run(p)]
    if skipped:
        lines.append("not applicable (not run, not in the set's verdict):")
        lines += [f"  {name}/{oracle}: {why}" for name, oracle, why in skipped]
    lines.append("")
    for p in certificate.parameter_sets:
        if p.outside_11 is not None:
            m = p.outside_11
            lines.append(
                f"{p.name}: violates {p.condition}; {exact_line(certificate, p)} "
                f"(ub excess {_fmt(m.ub_excess)}, lb excess {_fmt(m.lb_excess)}, "
                f"viable by the closed form's kernel but infeasible for the horizon oracle: "
                f"{_fmt(m.no_horizon_can_save)})"
            )
    for p in certificate.parameter_sets:
        if p.settle_check is not None:
            lines.append(settle_line(p.name, p.settle_check))
    regions = " ".join(f"{k}={v}" for k, v in certificate.regions.items() if v)
    lines.append(f"states per stratum: {regions}")
    for name, o in certificate.oracles.items():
        twin = f" (+{o.covered_by_twin} covered by the twin)" if name in HORIZON_TWINS else ""
        scope = [e for e in certificate.details if e.oracle == name and e.condition_11]
        agrees = bool(scope) and all(e.agrees for e in scope)
        twin += f", {o.reexamined} re-examined" if o.reexamined else ""
        unfit = len(certificate.not_applicable_to(name))
        ran = any(e.oracle == name for e in certificate.details)
        outcome = "pass" if o.passed else "too few" if agrees else "FAIL"
        lines.append(
            f"{name}: {o.n_states} states ({o.n_compared} compared) on {o.n_sets} sets "
            "satisfying their condition"
            + (f" (not applicable to {unfit} other sets), " if unfit else ", ")
            + f"max err lb {_fmt(o.max_abs_err_lb)} ub {_fmt(o.max_abs_err_ub)}, "
            f"tolerance <= {_fmt(o.tolerance)}, failures {o.failures}{twin}: "
            + (outcome if ran else "not applicable")
        )
    covered = [e for e in certificate.details if e.covered_by_twin]
    if covered:
        lines.append("solver failures covered by the twin horizon oracle (column twin):")
        lines += [
            f"  {e.parameter_set}/{e.oracle} state {s.state_index}: {s.status.split(';')[0]}"
            for e in covered
            for s in e.covered_states
        ]
    reexamined = [e for e in certificate.details if e.reexamined]
    if reexamined:
        lines.append("out of tolerance, re-examined and proven within it (exact endpoint check):")
        lines += [
            f"  {e.parameter_set}/{e.oracle} state {r.state.state_index}: {r.proof}"
            for e in reexamined
            for r in e.reexamined_states
        ]
    bracketed = [e for e in certificate.details if e.bracketed]
    if bracketed:
        lines.append(
            "bracketed (each closed-form end between the restriction's and the relaxation's "
            "value, the sandwich open; not evidence):"
        )
        lines += [
            f"  {e.parameter_set}/{e.oracle}: {e.bracketed} state(s) "
            + ", ".join(str(s.state_index) for s in e.bracketed_states or [])
            for e in bracketed
        ]
    lines.append(f"certified: {str(certificate.certified).lower()}")
    return "\n".join(lines)
