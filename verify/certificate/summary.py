"""The table ``python -m verify certify`` prints: one line per (set, oracle), then totals."""

from __future__ import annotations

from verify.artifacts.certificate import Certificate
from verify.oracles import HORIZON_TWINS


def _fmt(value: float | int | None) -> str:
    if value is None:
        return "-"
    return format(value, ".2e") if isinstance(value, float) else str(value)


def format_summary(certificate: Certificate) -> str:
    """The summary table of a certificate, as printed at the end of a campaign."""
    header = (
        f"{'parameter set':<26} {'(11)':<4} {'oracle':<6} {'states':>6} {'cmp':>5} "
        f"{'err lb':>9} {'err ub':>9} {'tol':>9} {'fail':>4} {'twin':>4} {'verdict':<7}"
    )
    lines = [header, "-" * len(header)]
    for e in certificate.details:
        verdict = ("pass" if e.passed else "FAIL") if e.condition_11 else "measure"
        lines.append(
            f"{e.parameter_set:<26} {'yes' if e.condition_11 else 'no':<4} "
            f"{e.oracle:<6} {e.n_states:>6} {e.n_compared:>5} "
            f"{_fmt(e.max_abs_err_lb):>9} {_fmt(e.max_abs_err_ub):>9} "
            f"{_fmt(e.tolerance):>9} {e.failures:>4} {e.covered_by_twin:>4} {verdict:<7}"
        )
    lines.append("")
    for p in certificate.parameter_sets:
        if p.outside_11 is not None:
            m = p.outside_11
            lines.append(
                f"{p.name}: violates (11); exact={str(p.exact).lower()} "
                f"(ub excess {_fmt(m.ub_excess)}, lb excess {_fmt(m.lb_excess)}, "
                f"viable by Vc but infeasible for the horizon oracle: "
                f"{_fmt(m.no_horizon_can_save)})"
            )
    regions = " ".join(f"{k}={v}" for k, v in certificate.regions.items() if v)
    lines.append(f"states per stratum: {regions}")
    for name, o in certificate.oracles.items():
        twin = f" (+{o.covered_by_twin} covered by the twin)" if name in HORIZON_TWINS else ""
        lines.append(
            f"{name}: {o.n_states} states on {o.n_sets} sets satisfying (11), "
            f"max err lb {_fmt(o.max_abs_err_lb)} ub {_fmt(o.max_abs_err_ub)}, "
            f"tolerance <= {_fmt(o.tolerance)}, failures {o.failures}{twin}: "
            f"{'pass' if o.passed else 'FAIL'}"
        )
    covered = [e for e in certificate.details if e.covered_by_twin]
    if covered:
        lines.append("solver failures covered by the twin horizon oracle (column twin):")
        lines += [
            f"  {e.parameter_set}/{e.oracle} state {s.state_index}: {s.status.split(';')[0]}"
            for e in covered
            for s in e.covered_states
        ]
    lines.append(f"certified: {str(certificate.certified).lower()}")
    return "\n".join(lines)
