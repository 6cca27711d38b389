"""Fig. 3: which term of Algorithm 3 sets the upper bound, over a grid of the state box."""

from __future__ import annotations

import numpy as np

from core import JointLimits
from core.paper import Region, upper_bound_region

#: The label of each region, as drawn and tabulated.
REGION_LABELS = {
    Region.UNREACHABLE: "0 unreachable",
    Region.NOT_VIABLE: "1 not viable",
    Region.POSITION: "2 position (13)",
    Region.VELOCITY: "3 velocity (23)",
    Region.ACCELERATION: "4 acceleration limit",
    Region.VIABILITY: "5 viability (24)",
}


def region_map(
    limits: JointLimits, dt: float, resolution: int = 401
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid of Fig. 3 regions: ``(q, dq, region)`` with ``region[i, j]`` at ``(q[j], dq[i])``."""
    q = np.linspace(limits.q_min[0], limits.q_max[0], resolution)
    dq = np.linspace(-limits.dq_max[0], limits.dq_max[0], resolution)
    grid_q, grid_dq = np.meshgrid(q, dq)
    region = upper_bound_region(grid_q[..., None], grid_dq[..., None], limits, dt)[..., 0]
    return q, dq, region


def region_shares(region: np.ndarray) -> dict[str, float]:
    """Share of the grid in each region, by label."""
    counts = np.bincount(region.ravel(), minlength=len(Region))
    return {REGION_LABELS[r]: float(counts[r] / region.size) for r in Region}
