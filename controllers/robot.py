"""The Baxter arm of the paper's simulations (Section V), from example-robot-data.

``example-robot-data`` 6.x installs the robot files only; the URDF is located through the
package's installed file list (:func:`installed_urdf`, any robot: :func:`example_robot_urdf`)
and loaded with pinocchio. The 7-DoF arm is obtained by locking every other joint (head,
other arm, grippers) at its neutral position.
"""

from __future__ import annotations

import importlib.metadata
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from core import JointLimits

ARM_JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
SIDES = ("left", "right")
#: Robot names whose URDF is not ``<name>.urdf``: the Universal Robots arms.
ROBOT_FILES = {"ur3": "ur3_robot", "ur5": "ur5_robot", "ur10": "ur10_robot"}


@cache
def installed_urdf(name: str) -> Path:
    """Path of ``<name>.urdf`` in ``<name>_description`` as installed by ``example-robot-data``."""
    files = importlib.metadata.files("example-robot-data") or []
    for file in files:
        if file.name == f"{name}.urdf" and f"{name}_description" in file.parts:
            return Path(file.locate()).resolve()
    raise FileNotFoundError(f"{name}.urdf not found in the example-robot-data distribution")


@cache
def example_robot_urdfs() -> dict[str, list[Path]]:
    """Every URDF ``example-robot-data`` installs, by file name without ``.urdf``."""
    found: dict[str, list[Path]] = {}
    for file in importlib.metadata.files("example-robot-data") or []:
        if file.suffix == ".urdf":
            found.setdefault(file.stem, []).append(Path(file.locate()).resolve())
    return found


def example_robot_urdf(name: str) -> Path:
    """Path of the URDF of robot ``name`` in ``example-robot-data``: ``<name>.urdf``, or the
    file of :data:`ROBOT_FILES` (``ur5``: ``ur5_robot.urdf``); ``FileNotFoundError`` naming the
    robots when none or several files match."""
    urdfs = example_robot_urdfs()
    paths = urdfs.get(ROBOT_FILES.get(name, name), [])
    if len(paths) != 1:
        known = sorted({*ROBOT_FILES, *(stem for stem, p in urdfs.items() if len(p) == 1)})
        what = "no" if not paths else f"{len(paths)}"
        raise FileNotFoundError(
            f"{what} URDF for robot {name!r} in example-robot-data; robots: {', '.join(known)}"
        )
    return paths[0]


def baxter_urdf() -> Path:
    """Path of ``baxter.urdf`` as installed by the ``example-robot-data`` distribution."""
    return installed_urdf("baxter")


def arm_joint_names(side: str = "right") -> list[str]:
    """URDF names of the 7 arm joints, shoulder to wrist (``right_s0`` ... ``right_w2``)."""
    if side not in SIDES:
        raise ValueError(f"side must be one of {SIDES}, got {side!r}")
    return [f"{side}_{joint}" for joint in ARM_JOINTS]


def baxter_arm(side: str = "right") -> pin.Model:
    """The 7-DoF Baxter arm as a ``pinocchio.Model`` (fixed base, other joints locked)."""
    keep = set(arm_joint_names(side))
    full = pin.buildModelFromUrdf(str(baxter_urdf()))
    lock = [jid for jid in range(1, full.njoints) if full.names[jid] not in keep]
    return pin.buildReducedModel(full, lock, pin.neutral(full))


def arm_limits(model: pin.Model, ddq_max, ddq_min=None) -> JointLimits:
    """Position and velocity limits read from the model, with the given acceleration limits."""
    return JointLimits(
        np.array(model.lowerPositionLimit),
        np.array(model.upperPositionLimit),
        np.array(model.velocityLimit),
        ddq_max,
        ddq_min,
    )
