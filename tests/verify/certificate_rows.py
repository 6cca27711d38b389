"""Hand-made result rows for the certificate's tests: one (set, state, oracle) each."""

from __future__ import annotations

import math

from verify.store import ResultRow


def row(
    i,
    *,
    viable=True,
    status="ok",
    margin=0.5,
    cf=(-1.0, 1.0),
    oracle=(-1.0, 1.0),
    outer=(-2.0, 2.0),
    name="good",
    oracle_name="socp",
) -> ResultRow:
    ok = status == "ok"
    lb, ub = oracle if ok else (math.nan, math.nan)
    return ResultRow(
        parameter_set=name,
        state_index=i,
        oracle=oracle_name,
        task_id=f"{name}#0000",
        state={"q": 0.0, "dq": 0.1 * i},
        stratum="vc_boundary",
        region=4,
        viable=viable,
        repaired=False,
        margin=margin,
        cf_lb=cf[0],
        cf_ub=cf[1],
        lb=lb,
        ub=ub,
        lb_outer=outer[0] if ok else math.nan,
        ub_outer=outer[1] if ok else math.nan,
        err_lb=abs(cf[0] - lb) if ok else math.nan,
        err_ub=abs(cf[1] - ub) if ok else math.nan,
        status=status,
        solve_time=0.5,
    )
