"""The configuration of the Fig. 5 scenario: the arm, its limits, the poses and the methods.

The choices are described in :mod:`controllers.scenarios.task_space`. The configuration
holds the precomputed inputs (Algorithm 4's acceleration box, the held-torque drift
estimate); whether they were read from the on-disk cache is reported beside it
(:class:`CacheUse`). Simulating it is :mod:`controllers.scenarios.task_space_simulation`,
measuring a run :mod:`controllers.scenarios.task_space_measurement`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from core import JointLimits
from core.torque import TorqueAccBounds

from ..robot import arm_limits, baxter_arm
from ..robust.torque_drift import DriftEstimate
from ..task_space import TaskSpaceGains
from .algorithm4 import N_SAMPLES, QUICK_N_SAMPLES, SEED, algorithm4, torque_limits
from .task_space_robust import ROBUST_METHODS, drift_estimate

METHODS = (
    "naive_x2",
    "naive_x20",
    "viability_x2",
    "viability",
    "viability_settle",
    "braking",
    *ROBUST_METHODS,
)
DT = 0.01
GAINS = TaskSpaceGains(kp=10.0, kd=2.0 * math.sqrt(10.0), w=1e-3)
FRAME = "right_gripper"
ELBOW = "right_e1"
Q0 = (0.07, -0.05, -1.13, 0.8, -1.16, 0.54, -1.2)
Q_DESIRED = (0.16, -0.48, 0.58, -0.13, 0.89, 0.58, 0.67)
DURATION = 4.0
QUICK_DURATION = 1.5
N_SUBSTEPS = 10


@dataclass(frozen=True)
class TaskSpaceScenario:
    """A configuration of the Fig. 5 scenario.

    Attributes:
        model: The 7-DoF arm.
        limits: Position and velocity limits (URDF) with Algorithm 4's acceleration bounds.
        tau_max: Torque limits of the QP.
        algorithm4: The Algorithm 4 result behind ``limits``.
        q0: Initial configuration (at rest).
        q_desired: Configuration whose end-effector pose is ``H_d``; also ``q_r``.
        dt: Control step [s].
        duration: Simulated time [s].
        methods: Bounds methods to compare.
        drift: The held-torque drift estimate of the robust methods (over Algorithm 4's
            box and ``dt``).
    """

    model: pin.Model
    limits: JointLimits
    tau_max: np.ndarray
    algorithm4: TorqueAccBounds
    q0: np.ndarray
    q_desired: np.ndarray
    dt: float = DT
    duration: float = DURATION
    methods: tuple[str, ...] = METHODS
    drift: DriftEstimate | None = None

    @property
    def held_torque_drift(self) -> DriftEstimate:
        """``drift``, which the robust methods need."""
        if self.drift is None:
            raise ValueError("the robust methods need the scenario's drift estimate")
        return self.drift

    @property
    def n_steps(self) -> int:
        """Number of control steps in ``duration``."""
        return round(self.duration / self.dt)

    @property
    def elbow(self) -> int:
        """Index of the elbow joint in ``q``."""
        return self.model.joints[self.model.getJointId(ELBOW)].idx_q

    def target(self) -> pin.SE3:
        """``H_d``: the end-effector pose at ``q_desired``."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, self.q_desired)
        return pin.SE3(data.oMf[self.model.getFrameId(FRAME)])


@dataclass(frozen=True)
class CacheUse:
    """Whether each precomputed input of a configuration was read from the on-disk cache."""

    algorithm4: bool
    drift: bool


def fig5_setup(quick: bool = False, cache_dir=None) -> tuple[TaskSpaceScenario, CacheUse]:
    """The Fig. 5 configuration (:mod:`controllers.scenarios.task_space`) and where its
    precomputed inputs came from; ``quick``: fewer samples, shorter run."""
    model = baxter_arm("right")
    tau_max = torque_limits(model)
    result, cached = algorithm4(model, tau_max, QUICK_N_SAMPLES if quick else N_SAMPLES, cache_dir)
    if result.empty.any():
        raise ValueError(f"Algorithm 4 interval empty at joints {result.empty_joints}")
    drift, drift_cached = drift_estimate(model, result.lb, result.ub, DT, quick, SEED, cache_dir)
    scenario = TaskSpaceScenario(
        model=model,
        drift=drift,
        limits=arm_limits(model, result.ub, result.lb),
        tau_max=tau_max,
        algorithm4=result,
        q0=np.array(Q0),
        q_desired=np.array(Q_DESIRED),
        duration=QUICK_DURATION if quick else DURATION,
    )
    return scenario, CacheUse(algorithm4=cached, drift=drift_cached)


def fig5_scenario(quick: bool = False, cache_dir=None) -> TaskSpaceScenario:
    """The Fig. 5 configuration of :func:`fig5_setup`."""
    return fig5_setup(quick, cache_dir)[0]
