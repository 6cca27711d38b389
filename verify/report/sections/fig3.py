"""Fig. 3: which term of Algorithm 3 sets the upper bound, over the state box."""

from __future__ import annotations

from verify import paper
from verify.artifacts import registry
from verify.formatting import percent

from .. import phase_plane
from ..document import Figure, Section, Table
from ..inputs import missing
from .context import Context


def section(ctx: Context) -> Section:
    name = "fig3.png"
    phase_plane.figure_3(ctx.fig_dir / name)
    p = paper.FIG3
    section = Section("Fig. 3: which upper bound is active").add(
        f"q_max = -q_min = {p.q_max:g} rad, dq_max = {p.dq_max:g} rad/s, "
        f"ddq_max = {p.ddq_max:g} rad/s^2, dt = {p.dt:g} s (the paper's parameters); "
        "each state of a 401 x 401 grid is coloured by the term of Algorithm 3 that sets its "
        "upper bound (`core.paper.upper_bound_region`).",
        Figure(ctx.ref(name), "Fig. 3: regions of the feasible state space by active upper bound."),
    )
    claims = ctx.inputs.claims
    if claims is None:
        return section.add(missing("the share of each region", registry.CLAIMS, ctx.inputs))
    return section.add(
        Table(
            ["region", "share of the grid"],
            [[k, percent(v)] for k, v in claims.fig3_shares.items()],
            "Share of the (q, dq) box in each region.",
        )
    )
