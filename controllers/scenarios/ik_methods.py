"""The differential-IK scenario's methods: each one's library, QP solver and limits.

pink's methods run on pinocchio's Panda (:func:`controllers.panda.panda_arm`), mink's on the
MuJoCo Panda compiled from the same URDF (:func:`controllers.ik.robot_models.panda_mujoco`),
both with daqp through qpsolvers
(:mod:`controllers.scenarios.ik_steps`). A method's limits are built per run from
:class:`IKLimits`; the libraries are imported only there, after :func:`require_peers`
checked them (:mod:`controllers.peers`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cache
from typing import Any

import numpy as np

from core import JointLimits

from .. import peers
from ..panda import panda_arm
from .ik_steps import MinkStep, PinkStep

#: The QP solver of each library (the same for all its methods) and the peers it needs.
LIBRARIES = {
    "pink": ("daqp", ("pink", "qpsolvers", "daqp")),
    "mink": ("daqp", ("mink", "mujoco", "qpsolvers", "daqp")),
}


@dataclass(frozen=True)
class IKLimits:
    """What a method's limits are built from: the library's model, the Panda's limits
    (positions and velocities from the model, Franka's accelerations) and the joint names."""

    model: Any
    limits: JointLimits
    names: tuple[str, ...]

    def by_name(self, values: np.ndarray) -> dict[str, float]:
        """``values`` per joint as mink's dicts by joint name."""
        return {name: float(value) for name, value in zip(self.names, values, strict=True)}


def _pink_defaults(ik: IKLimits) -> list:
    from pink.limits import ConfigurationLimit, VelocityLimit

    return [ConfigurationLimit(ik.model), VelocityLimit(ik.model)]


def _pink_acceleration(ik: IKLimits) -> list:
    from pink.limits import AccelerationLimit

    return [*_pink_defaults(ik), AccelerationLimit(ik.model, ik.limits.ddq_max)]


def _boxes(ik: IKLimits) -> list:
    from .ik_boxes import DrakeBoxesLimit

    return [DrakeBoxesLimit(ik.model, ik.limits.ddq_max)]


def _pink_exact(ik: IKLimits) -> list:
    from controllers.ik import PinkViabilityLimit

    return [PinkViabilityLimit(ik.model, ik.limits.ddq_max)]


def _mink_defaults(ik: IKLimits) -> list:
    import mink

    return [
        mink.ConfigurationLimit(ik.model),
        mink.VelocityLimit(ik.model, ik.by_name(ik.limits.dq_max)),
    ]


def _mink_exact(ik: IKLimits) -> list:
    from controllers.ik import MinkViabilityLimit

    return [
        MinkViabilityLimit(ik.model, ik.by_name(ik.limits.dq_max), ik.by_name(ik.limits.ddq_max))
    ]


@dataclass(frozen=True)
class Method:
    """An IK method: its library (:data:`LIBRARIES`) and its limits' factory."""

    library: str
    limits: Callable[[IKLimits], list]

    @property
    def solver(self) -> str:
        return LIBRARIES[self.library][0]


#: Every method (:mod:`controllers.scenarios.ik`), in report order.
METHODS = {
    "pink_defaults": Method("pink", _pink_defaults),
    "pink_acceleration": Method("pink", _pink_acceleration),
    "mink_defaults": Method("mink", _mink_defaults),
    "boxes": Method("pink", _boxes),
    "pink_exact": Method("pink", _pink_exact),
    "mink_exact": Method("mink", _mink_exact),
}
STEP_CLASSES = {"pink": PinkStep, "mink": MinkStep}


def require_peers(methods: Iterable[str] = METHODS) -> None:
    """Import the peers of ``methods``; :class:`controllers.peers.MissingPeerError` (one
    line) names, per missing library, the methods that need it."""
    missing: dict[str, list[str]] = {}
    for name in methods:
        for module in LIBRARIES[METHODS[name].library][1]:
            try:
                peers.import_peer(module)
            except peers.MissingPeerError:
                missing.setdefault(module, []).append(name)
    if missing:
        needs = "; ".join(f"{', '.join(names)} need {module}" for module, names in missing.items())
        raise peers.MissingPeerError(
            f"the IK methods {needs}, not installed: install the peers with `{peers.INSTALL}`"
        )


@cache
def library_model(library: str) -> Any:
    """The Panda for ``library``: pinocchio's for pink, MuJoCo's for mink."""
    if library == "mink":
        from ..ik.robot_models import panda_mujoco

        return panda_mujoco()
    return panda_arm()
