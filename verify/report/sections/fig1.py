"""Fig. 1: the state space, the viability boundary and the heuristics' velocity limits."""

from __future__ import annotations

from verify.artifacts import registry

from .. import phase_plane
from ..document import Figure, Section
from ..inputs import missing
from .context import Context


def section(ctx: Context) -> Section:
    section = Section("Fig. 1: the state space")
    regions = ctx.inputs.regions
    if regions is None:
        return section.add(missing("Fig. 1", registry.REGIONS, ctx.inputs))
    name = "fig1.png"
    phase_plane.figure_1(regions.state_space, ctx.fig_dir / name)
    p = regions.state_space.joint
    return section.add(
        f"q_max = -q_min = {p.q_max:g} rad, dq_max = {p.dq_max:g} rad/s, "
        f"ddq_max = {p.ddq_max:g} rad/s^2, computed by `core`, with step {p.dt:g} s (the "
        "paper's Fig. 1 has no time step). "
        "The curve of Decre et al. [6] is reconstructed from the paper's description (the "
        "future positions under maximum deceleration with the velocity held over each step, "
        "a pseudo-acceleration bound): it is the braking-ramp bound of the velocity-commanded "
        "model (docs/velocity_bounds.md), exact for a robot commanded in velocity and below "
        "(8) in acceleration control. The paper's [6] has a discontinuity near the position "
        "limits that its description does not explain; this reconstruction is continuous. "
        "Rubrecht et al. [5] is not drawn: the paper says only that it removes [6]'s "
        "discontinuity at the price of conservatism, not how, so there is nothing precise "
        "enough to reconstruct. The heuristics compared in this project are drawn beside.",
        Figure(
            ctx.ref(name),
            "Fig. 1: position/velocity limits (3), viability boundary (8)-(9), the implicit "
            "position-acceleration boundary, [6] as reconstructed, and the largest velocity at "
            "which eq. (2) (1x-20x dt) and the braking-distance heuristic still admit an "
            "acceleration.",
        ),
    )
