"""Where the closed form disagrees with (4) on the sets that violate condition (11).

Outside (11) the kernel ``Vc`` of (10) can be larger than the true viability kernel ``V``
(``docs/design.md``, "scope of exactness"), so Algorithm 3 can admit accelerations from
which no feasible future exists. From the campaign's rows of the inner horizon oracles:

* ``unsavable``: states in ``Vc`` that the inner horizon oracle finds infeasible: the closed
  form offers an interval, yet no acceleration sequence of that horizon keeps the joint
  within its limits; ``outer_infeasible`` marks those where even the outer problem (a
  relaxation of (4)) is infeasible, a proof that they are outside ``V``;
* ``excess``: solved states sorted by how much more the closed form admits,
  ``max(cf_ub - ub_inner, lb_inner - cf_lb)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from verify.artifacts.certificate import Certificate
from verify.artifacts.outside_11 import Counterexample, Outside11Set, Outside11Study
from verify.oracles import HORIZON_ORACLES, INFEASIBLE, OK
from verify.sets.definition import one_joint_limits
from verify.store import CampaignStore, ResultRow
from verify.studies.regions import viability_branches

#: Points of each set's ``Vc`` boundary.
BOUNDARY_POINTS = 400


def _value(x: float) -> float | None:
    return x if math.isfinite(x) else None


def counterexamples(rows: Sequence[ResultRow]) -> tuple[list[Counterexample], list[Counterexample]]:
    """``(unsavable, excess)`` of the module docstring, worst first."""
    unsavable: list[Counterexample] = []
    excess: list[Counterexample] = []
    for r in rows:
        if r.oracle not in HORIZON_ORACLES or not r.viable:
            continue
        if r.status == INFEASIBLE:
            outer = not (math.isfinite(r.lb_outer) or math.isfinite(r.ub_outer))
            amount = None
        elif r.status == OK and math.isfinite(r.ub):
            outer, amount = False, max(r.cf_ub - r.ub, r.lb - r.cf_lb)
        else:
            continue
        found = Counterexample(
            oracle=r.oracle,
            q=r.state["q"],
            dq=r.state["dq"],
            stratum=r.stratum,
            cf_lb=r.cf_lb,
            cf_ub=r.cf_ub,
            status=r.status,
            lb=_value(r.lb),
            ub=_value(r.ub),
            excess=amount,
            outer_infeasible=outer,
        )
        (unsavable if amount is None else excess).append(found)
    unsavable.sort(key=lambda c: -(c.cf_ub - c.cf_lb))
    excess.sort(key=lambda c: -(c.excess or 0.0))
    return unsavable, excess


def run_outside_11_study(certificate: Certificate, store: Path) -> Outside11Study:
    """Every set of ``certificate`` violating (11), from the rows in ``store``."""
    sets = []
    with CampaignStore(store) as campaign:
        for p in certificate.parameter_sets:
            if p.condition_11:
                continue
            rows = campaign.rows(p.name)
            states = {r.state_index: (r.state["q"], r.state["dq"]) for r in rows}
            unsavable, excess = counterexamples(rows)
            boundary_q = np.linspace(p.q_min, p.q_max, BOUNDARY_POINTS)
            limits = one_joint_limits(p.q_min, p.q_max, p.dq_max, p.ddq_max)
            sets.append(
                Outside11Set(
                    name=p.name,
                    q_min=p.q_min,
                    q_max=p.q_max,
                    dq_max=p.dq_max,
                    ddq_max=p.ddq_max,
                    dt=p.dt,
                    q=[states[i][0] for i in sorted(states)],
                    dq=[states[i][1] for i in sorted(states)],
                    unsavable=unsavable,
                    excess=excess,
                    boundary_q=boundary_q.tolist(),
                    boundary=viability_branches(boundary_q, limits),
                )
            )
    return Outside11Study(sets)
