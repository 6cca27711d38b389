"""The built-in velocity sets: the Panda's 7 joints and a UR5's 6 at 500 Hz and 1 kHz, and
one set with asymmetric limits on the command change.

* Panda: Franka's published position, velocity and acceleration limits
  (:data:`controllers.franka_limits.PANDA`); the acceleration limits bound the change of the
  velocity command per step over ``dt``.
* UR5: positions and velocities from example-robot-data's ``ur5_robot.urdf`` (read by
  pinocchio, as ``certify --robot ur5`` reads them); a URDF has no acceleration limits, so
  every joint gets :data:`UR5_DDQ_MAX`, the acceleration limit of Universal Robots' MoveIt
  configuration.
"""

from __future__ import annotations

import numpy as np

from verify.models.velocity.keys import VELOCITY
from verify.sets.definition import ParameterSet

#: The control rates of the built-in robot sets [Hz]: ros2_control's and servo loops' 500 Hz
#: and the 1 kHz of Franka's interfaces.
RATES = (500, 1000)
#: UR5 acceleration limit [rad/s^2], every joint: ``max_acceleration`` of every joint in
#: Universal Robots' ``ur_moveit_config/config/joint_limits.yaml`` (Universal_Robots_ROS2_Driver),
#: which the file calls conservative (the robot limits torques, not accelerations).
UR5_DDQ_MAX = 5.0


def _rate(hz: int) -> str:
    return f"{hz // 1000}khz" if hz % 1000 == 0 else f"{hz}hz"


def robot_velocity_sets(
    robot: str,
    joints: tuple[str, ...],
    limits: tuple,
) -> list[ParameterSet]:
    """One velocity set per joint and rate of :data:`RATES`, ``<robot>_<joint>_velocity_<rate>``
    (``limits``: ``q_min, q_max, dq_max, ddq_max`` per joint)."""
    q_min, q_max, dq_max, ddq_max = limits
    return [
        ParameterSet(
            f"{robot}_{joint}_velocity_{_rate(hz)}",
            q_min=float(q_min[j]),
            q_max=float(q_max[j]),
            dq_max=float(dq_max[j]),
            ddq_max=float(ddq_max[j]),
            dt=1.0 / hz,
            command=VELOCITY,
        )
        for hz in RATES
        for j, joint in enumerate(joints)
    ]


def panda_velocity_sets() -> list[ParameterSet]:
    """The Panda's joints ``panda_joint1`` .. ``panda_joint7``, Franka's limits."""
    from controllers.franka_limits import PANDA

    joints = tuple(f"joint{j + 1}" for j in range(PANDA.n_joints))
    return robot_velocity_sets(
        PANDA.name, joints, (PANDA.q_min, PANDA.q_max, PANDA.dq_max, PANDA.ddq_max)
    )


def ur5_velocity_sets() -> list[ParameterSet]:
    """The UR5's 6 joints: the URDF's positions and velocities
    (:func:`controllers.robot.arm_limits`), :data:`UR5_DDQ_MAX`."""
    import pinocchio as pin

    from controllers.robot import arm_limits, example_robot_urdf

    model = pin.buildModelFromUrdf(str(example_robot_urdf("ur5")))
    assert model.nq == model.nv == model.njoints - 1, "every UR5 joint is one revolute"
    limits = arm_limits(model, np.full(model.nv, UR5_DDQ_MAX))
    return robot_velocity_sets(
        "ur5", tuple(model.names[1:]), (limits.q_min, limits.q_max, limits.dq_max, limits.ddq_max)
    )


def asymmetric_velocity_set() -> ParameterSet:
    """``velocity_asymmetric``: ``q`` in [-0.5, 0.5] rad, ``dq_max`` 2 rad/s, the command may
    rise by 10 and fall by 4 rad/s^2 (times ``dt``), at 100 Hz: braking a positive command
    takes 2.5 times as many steps as a negative one."""
    return ParameterSet(
        "velocity_asymmetric",
        q_min=-0.5,
        q_max=0.5,
        dq_max=2.0,
        ddq_max=10.0,
        dt=0.01,
        command=VELOCITY,
        ddq_min=-4.0,
    )


def velocity_parameter_sets() -> list[ParameterSet]:
    """The 14 Panda sets, the 12 UR5 sets and ``velocity_asymmetric``."""
    return [*panda_velocity_sets(), *ur5_velocity_sets(), asymmetric_velocity_set()]
