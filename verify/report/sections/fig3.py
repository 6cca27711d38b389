"""Fig. 3: which term of Algorithm 3 sets the upper bound, over the state box."""

from __future__ import annotations

from verify.artifacts import registry
from verify.formatting import percent

from .. import phase_plane
from ..document import Figure, Section, Table
from ..inputs import missing
from .context import Context


def section(ctx: Context) -> Section:
    section = Section("Fig. 3: which upper bound is active")
    regions = ctx.inputs.regions
    if regions is None:
        return section.add(missing("Fig. 3", registry.REGIONS, ctx.inputs))
    name = "fig3.png"
    grid = regions.regions
    phase_plane.figure_3(grid, ctx.fig_dir / name)
    p = grid.joint
    return section.add(
        f"q_max = -q_min = {p.q_max:g} rad, dq_max = {p.dq_max:g} rad/s, "
        f"ddq_max = {p.ddq_max:g} rad/s^2, dt = {p.dt:g} s (the paper's parameters); "
        f"each state of a {len(grid.q)} x {len(grid.dq)} grid is coloured by the term of "
        "Algorithm 3 that sets its upper bound (`core.paper.upper_bound_region`).",
        Figure(ctx.ref(name), "Fig. 3: regions of the feasible state space by active upper bound."),
        Table(
            ["region", "share of the grid"],
            [[k, percent(v)] for k, v in grid.shares().items()],
            "Share of the (q, dq) box in each region.",
        ),
    )
