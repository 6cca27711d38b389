"""``regions.json``: the (q, dq)-plane curves and the region grid that Figs. 1, 3 and the
robust kernel figure draw, computed once by ``python -m verify study regions``."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class Branches:
    """A velocity limit over the positions ``q`` of its figure: the upper branch (toward
    ``q_max``) and the lower one (toward ``q_min``)."""

    upper: list[float]
    lower: list[float]


@dataclass(frozen=True)
class JointParameters:
    """The one-joint limits (``ddq_min = -ddq_max``) and time step a figure is drawn for."""

    q_min: float
    q_max: float
    dq_max: float
    ddq_max: float
    dt: float


@dataclass(frozen=True)
class HeuristicCurve:
    """The largest velocity at which a heuristic bounds method with step ``step`` still
    admits an acceleration (``method`` is ``braking`` or ``naive``/``naive_x<k>``), or the
    velocity limit of Decre et al. [6] (``decre``, reconstructed from the paper's description;
    a bound for velocity control, drawn in the same state space)."""

    method: str
    step: float
    velocity: Branches


@dataclass(frozen=True)
class StateSpace:
    """Fig. 1: the viability boundary (8)-(9), the implicit position-acceleration boundary
    and the heuristics' velocity limits, over ``q`` (from ``q_min`` to ``q_max``)."""

    joint: JointParameters
    q: list[float]
    viability: Branches
    implicit: Branches
    heuristics: list[HeuristicCurve]


@dataclass(frozen=True)
class RegionKind:
    """One region of Fig. 3: its code in the grid, its name and its label."""

    code: int
    name: str
    label: str


@dataclass(frozen=True)
class RegionGrid:
    """Fig. 3: ``region[i][j]`` is the code of the term of Algorithm 3 that sets the upper
    bound at ``(q[j], dq[i])``."""

    joint: JointParameters
    kinds: list[RegionKind]
    q: list[float]
    dq: list[float]
    region: list[list[int]]

    def shares(self) -> dict[str, float]:
        """Share of the grid in each region, by label (every region, in code order)."""
        counts = Counter(code for row in self.region for code in row)
        size = sum(len(row) for row in self.region)
        return {k.label: counts[k.code] / size for k in self.kinds}


@dataclass(frozen=True)
class RobustKernelCurve:
    """The boundary of the robust kernel ``K_E`` for ``E = fraction ddq_max``."""

    fraction: float
    velocity: Branches


@dataclass(frozen=True)
class KernelPanel:
    """``Vc`` (eq. (10)) and ``K_E`` for each error over the positions ``q``."""

    q: list[float]
    viability: Branches
    robust: list[RobustKernelCurve]


@dataclass(frozen=True)
class RobustKernels:
    """The robust kernel figure: the whole position range, then the last ``zoom`` rad before
    ``q_max``."""

    joint: JointParameters
    zoom: float
    panels: list[KernelPanel]


@dataclass(frozen=True)
class RegionsStudy(Artifact):
    """Every phase-plane figure's data."""

    SPEC = registry.REGIONS

    state_space: StateSpace
    regions: RegionGrid
    robust_kernels: RobustKernels
