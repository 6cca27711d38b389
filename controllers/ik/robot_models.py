"""Franka's Panda for differential inverse kinematics: the pinocchio model pink uses and the
MuJoCo model mink uses, both from example-robot-data's ``panda.urdf``.

The pinocchio model is :func:`controllers.panda.panda_arm` (the 7 arm joints, the fingers
locked). The MuJoCo model is compiled from the same URDF text (:func:`panda_mujoco`) with its
mesh geometry dropped, since MuJoCo cannot load the package's meshes offline (kinematics need
none: the inertias stay), the finger joints made fixed at their neutral position (0, as the
pinocchio model locks them) and the fixed links kept as bodies (``fusestatic="false"``), so
that the tool frame :data:`TOOL_FRAME` is a body of the MuJoCo model as it is a frame of the
pinocchio one. Both have the same joints, in the same order, with the same ranges.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any

from ..panda import ARM_JOINTS
from ..peers import import_peer
from ..robot import installed_urdf

#: The tool frame: a frame of the pinocchio model, a body of the MuJoCo model.
TOOL_FRAME = "panda_hand_tcp"


def urdf_without_meshes(text: str, joints: tuple[str, ...]) -> str:
    """The URDF ``text`` for MuJoCo: every ``<visual>`` or ``<collision>`` element with a
    ``<mesh>`` removed, every movable joint outside ``joints`` made fixed at its zero position,
    and a ``<mujoco><compiler fusestatic="false"/></mujoco>`` element that keeps the fixed
    links as bodies."""
    robot = ET.fromstring(text)
    for link in robot.iter("link"):
        for element in [*link.findall("visual"), *link.findall("collision")]:
            if element.find("geometry/mesh") is not None:
                link.remove(element)
    for joint in robot.iter("joint"):
        if joint.get("type") != "fixed" and joint.get("name") not in joints:
            joint.set("type", "fixed")
    ET.SubElement(ET.SubElement(robot, "mujoco"), "compiler", fusestatic="false")
    return ET.tostring(robot, encoding="unicode")


def panda_mujoco() -> Any:
    """The Panda arm as a ``mujoco.MjModel``: the 7 joints of
    :func:`controllers.panda.panda_arm`, compiled from example-robot-data's URDF without its
    meshes (:class:`controllers.peers.MissingPeerError` without MuJoCo)."""
    mujoco = import_peer("mujoco")
    text = urdf_without_meshes(installed_urdf("panda").read_text(), ARM_JOINTS)
    return mujoco.MjModel.from_xml_string(text)
