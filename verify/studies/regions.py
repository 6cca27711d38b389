"""The phase-plane data of the report: Fig. 1's curves, Fig. 3's region grid and the robust
kernel beside ``Vc``, computed by ``core`` (``python -m verify study regions``).

* Fig. 1: the viability boundary (8)-(9), the implicit position-acceleration boundary
  ``sqrt(2 ddq_max (q - q_min))`` and the largest velocity at which eq. (2) (steps 1x-20x
  ``dt``) and the braking-distance heuristic still admit an acceleration, and the velocity
  limit of Decre et al. [6] as the paper describes it (:func:`decre_velocity_limit`);
* Fig. 3: which term of Algorithm 3 sets the upper bound (:func:`core.paper.upper_bound_region`)
  on a grid of the state box;
* the robust kernel ``K_E``: ``Vc`` with the braking ``ddq_max - E``
  (:func:`verify.models.robust.kernel.braking_limits`) for a few errors ``E``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from core import Constraint, JointLimits, velocity_bounds_with_info
from core.paper import Region, max_viable_velocity, min_viable_velocity, upper_bound_region
from verify.artifacts.regions import (
    Branches,
    HeuristicCurve,
    JointParameters,
    KernelPanel,
    RegionGrid,
    RegionKind,
    RegionsStudy,
    RobustKernelCurve,
    RobustKernels,
    StateSpace,
)
from verify.claims import paper as paper_claims
from verify.models.robust.kernel import braking_limits
from verify.sets.definition import ParameterSet

#: The label of each region, as drawn and tabulated.
REGION_LABELS = {
    Region.UNREACHABLE: "0 unreachable",
    Region.NOT_VIABLE: "1 not viable",
    Region.POSITION: "2 position (13)",
    Region.VELOCITY: "3 velocity (23)",
    Region.ACCELERATION: "4 acceleration limit",
    Region.VIABILITY: "5 viability (24)",
}
#: Points of the Fig. 3 grid per axis, of the Fig. 1 curves, of the robust kernel panels.
GRID_RESOLUTION = 401
CURVE_POINTS = 801
KERNEL_POINTS = (1601, 801)
#: Fig. 1's eq. (2) curves: the step as multiples of ``dt``.
NAIVE_STEP_FACTORS = (1, 2, 5, 20)
#: ``E`` of the robust kernel figure, as fractions of ``ddq_max``; and the zoomed range [rad].
KERNEL_FRACTIONS = (0.05, 0.20)
KERNEL_ZOOM = 0.4

VelocityLimit = Callable[[np.ndarray, JointLimits, float], np.ndarray]


def region_map(
    limits: JointLimits, dt: float, resolution: int = GRID_RESOLUTION
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid of Fig. 3 regions: ``(q, dq, region)`` with ``region[i, j]`` at ``(q[j], dq[i])``."""
    q = np.linspace(limits.q_min[0], limits.q_max[0], resolution)
    dq = np.linspace(-limits.dq_max[0], limits.dq_max[0], resolution)
    grid_q, grid_dq = np.meshgrid(q, dq)
    region = upper_bound_region(grid_q[..., None], grid_dq[..., None], limits, dt)[..., 0]
    return q, dq, region


def naive_velocity_limit(q: np.ndarray, limits: JointLimits, dt: float) -> np.ndarray:
    """Largest velocity at which eq. (2) with step ``dt`` still admits an acceleration.

    Eq. (2)'s upper position bound meets ``-ddq_max`` when
    ``q + dt dq - dt^2 ddq_max / 2 = q_max``, so it implies
    ``dq <= (q_max - q) / dt + ddq_max dt / 2`` (and the velocity limit).
    """
    return np.minimum((limits.q_max - q) / dt + limits.ddq_max * dt / 2.0, limits.dq_max)


def braking_velocity_limit(q: np.ndarray, limits: JointLimits, dt: float) -> np.ndarray:
    """Largest velocity at which the braking-distance heuristic still admits an acceleration.

    Its bound ``(sqrt(2 ddq_max (q_max - q)) - dq) / dt`` meets ``-ddq_max`` at
    ``dq = sqrt(2 ddq_max (q_max - q)) + ddq_max dt``; eq. (2)'s limit also applies.
    """
    braking = max_viable_velocity(q, limits) + limits.ddq_max * dt
    return np.minimum(braking, naive_velocity_limit(q, limits, dt))


def decre_velocity_limit(q: np.ndarray, limits: JointLimits, dt: float) -> np.ndarray:
    """The velocity limit of Decre et al. [6], reconstructed from the paper's description.

    The paper (Section I) says [6] computes the future positions under maximum deceleration
    with the velocity held constant over each step, and keeps every one inside the position
    limit: a bound on the pseudo-acceleration ``(dq_{i+1} - dq_i) / dt``. That is the braking
    ramp of the velocity-commanded model (docs/velocity_bounds.md): the largest velocity
    whose ramp ``dq, dq - ddq_max dt, ...`` stays below ``q_max`` is the ``VIABILITY`` row of
    :func:`core.velocity_bounds_with_info` (it does not depend on the previous command),
    capped by the velocity limit.
    """
    info = velocity_bounds_with_info(q, np.zeros_like(q), limits, dt)
    return np.minimum(info.upper[Constraint.VIABILITY], limits.dq_max)


def _branches(upper: np.ndarray, lower: np.ndarray) -> Branches:
    return Branches(upper=upper.tolist(), lower=lower.tolist())


def velocity_branches(
    curve: VelocityLimit, q: np.ndarray, limits: JointLimits, dt: float
) -> Branches:
    """An upper velocity limit and its lower branch: the joint mirrored about its centre."""
    centre = 0.5 * (limits.q_min + limits.q_max)
    return _branches(curve(q, limits, dt), -curve(2.0 * centre - q, limits, dt))


def viability_branches(q: np.ndarray, limits: JointLimits) -> Branches:
    """The boundary (8)-(9) of ``Vc`` over ``q``."""
    return _branches(max_viable_velocity(q, limits), min_viable_velocity(q, limits))


def _joint(params: ParameterSet) -> JointParameters:
    return JointParameters(params.q_min, params.q_max, params.dq_max, params.ddq_max, params.dt)


def state_space(params: ParameterSet = paper_claims.FIG1) -> StateSpace:
    """Fig. 1's curves for the joint of ``params``."""
    limits, dt = params.limits, params.dt
    q = np.linspace(params.q_min, params.q_max, CURVE_POINTS)
    implicit = np.sqrt(2.0 * params.ddq_max * (q - params.q_min))
    heuristics = [
        HeuristicCurve("braking", dt, velocity_branches(braking_velocity_limit, q, limits, dt)),
        HeuristicCurve("decre", dt, velocity_branches(decre_velocity_limit, q, limits, dt)),
    ]
    for factor in NAIVE_STEP_FACTORS:
        method = "naive" if factor == 1 else f"naive_x{factor}"
        step = factor * dt
        heuristics.append(
            HeuristicCurve(method, step, velocity_branches(naive_velocity_limit, q, limits, step))
        )
    return StateSpace(
        joint=_joint(params),
        q=q.tolist(),
        viability=viability_branches(q, limits),
        implicit=_branches(implicit, -implicit[::-1]),
        heuristics=heuristics,
    )


def region_grid(params: ParameterSet = paper_claims.FIG3) -> RegionGrid:
    """Fig. 3's grid for the joint of ``params``."""
    q, dq, region = region_map(params.limits, params.dt)
    return RegionGrid(
        joint=_joint(params),
        kinds=[RegionKind(int(r), r.name, REGION_LABELS[r]) for r in Region],
        q=q.tolist(),
        dq=dq.tolist(),
        region=region.tolist(),
    )


def robust_kernels(params: ParameterSet = paper_claims.FIG4) -> RobustKernels:
    """``Vc`` and ``K_E`` for each ``E`` of :data:`KERNEL_FRACTIONS` over the joint's range
    and over its last :data:`KERNEL_ZOOM` rad."""
    ranges = (
        np.linspace(params.q_min, params.q_max, KERNEL_POINTS[0]),
        np.linspace(params.q_max - KERNEL_ZOOM, params.q_max, KERNEL_POINTS[1]),
    )
    braking = [
        braking_limits(params.replace(name=f"{params.name}_robust", accel_error=f * params.ddq_max))
        for f in KERNEL_FRACTIONS
    ]
    panels = [
        KernelPanel(
            q=q.tolist(),
            viability=viability_branches(q, params.limits),
            robust=[
                RobustKernelCurve(fraction, viability_branches(q, limits))
                for fraction, limits in zip(KERNEL_FRACTIONS, braking, strict=True)
            ],
        )
        for q in ranges
    ]
    return RobustKernels(joint=_joint(params), zoom=KERNEL_ZOOM, panels=panels)


def run_regions_study() -> RegionsStudy:
    """The data of every phase-plane figure, for the paper's parameters."""
    return RegionsStudy(
        state_space=state_space(), regions=region_grid(), robust_kernels=robust_kernels()
    )
