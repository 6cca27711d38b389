"""Franka's Panda arm from example-robot-data, with Franka's published joint limits.

The model is ``panda.urdf`` of example-robot-data loaded with pinocchio, the two finger
joints locked at their neutral position (7 arm joints, ``panda_joint1`` ... ``panda_joint7``).
Its URDF position and velocity limits are Franka's published ones; the acceleration and jerk
limits, which a URDF cannot carry, come from :mod:`controllers.franka_limits`. The Panda's
interface runs at 1 kHz (:data:`controllers.franka_limits.CONTROL_PERIOD`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from core import JointLimits

from .franka_limits import PANDA
from .robot import installed_urdf

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))


def panda_arm() -> pin.Model:
    """The 7-DoF Panda arm as a ``pinocchio.Model`` (fixed base, fingers locked)."""
    full = pin.buildModelFromUrdf(str(installed_urdf("panda")))
    lock = [jid for jid in range(1, full.njoints) if full.names[jid] not in ARM_JOINTS]
    return pin.buildReducedModel(full, lock, pin.neutral(full))


def panda_limits(model: pin.Model | None = None) -> JointLimits:
    """Franka's published Panda limits, with the jerk limits (``dddq_max``).

    With ``model``, its joints must be the Panda's 7 arm joints and its URDF position and
    velocity limits must be the published ones (``ValueError`` otherwise), so that the model
    simulated and the limits enforced are the same arm.
    """
    if model is not None:
        names = tuple(model.names[1:])
        if names != ARM_JOINTS:
            raise ValueError(f"expected the Panda arm joints {ARM_JOINTS}, got {names}")
        for field, urdf in (
            ("q_min", model.lowerPositionLimit),
            ("q_max", model.upperPositionLimit),
            ("dq_max", model.velocityLimit),
        ):
            if not np.allclose(urdf, getattr(PANDA, field), rtol=0.0, atol=1e-9):
                raise ValueError(f"URDF {field} {np.asarray(urdf)} differs from Franka's")
    return JointLimits(
        PANDA.q_min, PANDA.q_max, PANDA.dq_max, PANDA.ddq_max, dddq_max=PANDA.dddq_max
    )
