"""Helpers the ``core`` tests share (registered as ``core_support`` by ``conftest.py``).

Unlike the references (``reference.py``, ``jerk_reference.py``), which must not import
``core`` so that they stay independent of it, this module builds ``core`` objects from them.
"""

from __future__ import annotations

from typing import Any

from core import JointLimits


def limits_of(*joints: Any) -> JointLimits:
    """The :class:`core.JointLimits` of reference joints, one per joint: ``Joint`` of
    ``reference.py`` (no jerk limit) or ``JerkJoint`` of ``jerk_reference.py`` (with its
    ``dddq_max``)."""
    jerk = [getattr(joint, "dddq_max", None) for joint in joints]
    return JointLimits(
        [joint.q_min for joint in joints],
        [joint.q_max for joint in joints],
        [joint.dq_max for joint in joints],
        [joint.ddq_max for joint in joints],
        [joint.ddq_min for joint in joints],
        None if all(value is None for value in jerk) else jerk,
    )
