"""Controllers that use the core bounds: the paper's joint-space QP (31)-(32) and task-space
inverse-dynamics QP (33)-(34) on the Baxter arm, with their simulators.

The public API, for building a controller of one's own:

* the robot: :func:`baxter_arm` (pinocchio model of one 7-DoF arm), :func:`arm_limits`,
  :func:`arm_joint_names`;
* the bounds a controller enforces: :func:`bounds_provider` by method name (``naive``,
  ``viability``, ``braking``, ..., each with an ``_xK`` time-step multiple,
  :func:`parse_method`), from the one registry of methods (:mod:`controllers.registry`), the
  providers in the folder of their bounds model (:mod:`controllers.nominal`,
  :mod:`controllers.robust`, :mod:`controllers.jerk`);
* the controllers: :class:`JointSpaceController` (31)-(32), :class:`TaskSpaceController`
  (33)-(34) with :class:`TaskSpaceGains`;
* the simulators: :func:`simulate` (acceleration held over each step) with
  :func:`trajectory_metrics` (violations in continuous time), :class:`TorqueSimulator` and
  :func:`rollout` (torque held, forward dynamics);
* Algorithm 4 on a model, cached on disk: :func:`cached_torque_acc_bounds`.
* differential inverse kinematics: the exact velocity bounds as one pink limit and one mink
  limit, :mod:`controllers.ik` (``from controllers.ik import PinkViabilityLimit``).

The Fig. 4 and Fig. 5 scenarios are in :mod:`controllers.scenarios`.
"""

from __future__ import annotations

import importlib
from typing import Any

#: Each public name and its module, imported on first use: a light module of the package
#: (such as :mod:`controllers.scenarios.metrics`, which the report reads) then loads neither
#: pinocchio nor the QP solvers.
_MODULE_OF = {
    "BoundsProvider": "controllers.bounds",
    "bounds_provider": "controllers.registry",
    "parse_method": "controllers.registry",
    "TorqueSimulator": "controllers.dynamics_simulation",
    "TorqueTrajectory": "controllers.dynamics_simulation",
    "rollout": "controllers.dynamics_simulation",
    "JointSpaceController": "controllers.joint_space",
    "arm_joint_names": "controllers.robot",
    "arm_limits": "controllers.robot",
    "baxter_arm": "controllers.robot",
    "Trajectory": "controllers.simulation",
    "simulate": "controllers.simulation",
    "trajectory_metrics": "controllers.simulation",
    "TaskSpaceController": "controllers.task_space",
    "TaskSpaceGains": "controllers.task_space",
    "cached_torque_acc_bounds": "controllers.torque_bounds_cache",
}

__all__ = sorted(_MODULE_OF)


def __getattr__(name: str) -> Any:
    """The public ``name``, imported from its module (PEP 562)."""
    if name not in _MODULE_OF:
        raise AttributeError(f"module 'controllers' has no attribute {name!r}")
    return getattr(importlib.import_module(_MODULE_OF[name]), name)
