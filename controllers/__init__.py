"""Controllers that use the core bounds: the paper's joint-space QP (31)-(32) and task-space
inverse-dynamics QP (33)-(34) on the Baxter arm, with their simulators.

The public API, for building a controller of one's own:

* the robot: :func:`baxter_arm` (pinocchio model of one 7-DoF arm), :func:`arm_limits`,
  :func:`arm_joint_names`;
* the bounds a controller enforces: :func:`bounds_provider` by method name (``naive``,
  ``viability``, ``braking``, each with an ``_xK`` time-step multiple, :func:`parse_method`);
* the controllers: :class:`JointSpaceController` (31)-(32), :class:`TaskSpaceController`
  (33)-(34) with :class:`TaskSpaceGains`;
* the simulators: :func:`simulate` (acceleration held over each step) with
  :func:`trajectory_metrics` (violations in continuous time), :class:`TorqueSimulator` and
  :func:`rollout` (torque held, forward dynamics);
* Algorithm 4 on a model, cached on disk: :func:`cached_torque_acc_bounds`.

The Fig. 4 and Fig. 5 scenarios are in :mod:`controllers.scenarios`.
"""

from controllers.bounds import BoundsProvider, bounds_provider, parse_method
from controllers.dynamics_simulation import TorqueSimulator, TorqueTrajectory, rollout
from controllers.joint_space import JointSpaceController
from controllers.robot import arm_joint_names, arm_limits, baxter_arm
from controllers.simulation import Trajectory, simulate, trajectory_metrics
from controllers.task_space import TaskSpaceController, TaskSpaceGains
from controllers.torque_bounds_cache import cached_torque_acc_bounds

__all__ = [
    "BoundsProvider",
    "JointSpaceController",
    "TaskSpaceController",
    "TaskSpaceGains",
    "TorqueSimulator",
    "TorqueTrajectory",
    "Trajectory",
    "arm_joint_names",
    "arm_limits",
    "baxter_arm",
    "bounds_provider",
    "cached_torque_acc_bounds",
    "parse_method",
    "rollout",
    "simulate",
    "trajectory_metrics",
]
