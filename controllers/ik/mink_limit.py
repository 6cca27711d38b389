"""The exact velocity bounds as one mink limit: :class:`MinkViabilityLimit`, in place of mink's
``ConfigurationLimit`` and ``VelocityLimit`` and the acceleration limit mink does not have.

mink solves for the displacement ``dq = v dt`` of the next step and integrates it
(``mj_integratePos``: ``q + dq`` on hinge and slide joints); the limit bounds ``v`` to the
exact interval of :func:`core.velocity_bounds` at the configuration and the last command,
``dt lb <= dq <= dt ub`` (``docs/ik_limits.md``). Hinge and slide joints are bounded: the
position range of a limited joint (``jnt_limited``, MuJoCo's ``range``), the velocity and
acceleration limits of the dictionaries, by joint name as mink's ``VelocityLimit`` takes them.
A hinge or slide joint with only some of them keeps those boxes (the change of the command
included); free and ball joints pass through, and naming one in the dictionaries is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..peers import import_peer, peer_class
from .tangent_bounds import LastCommand, TangentBounds

if TYPE_CHECKING:
    from mink.limits import Constraint, Limit
else:
    Limit = peer_class("mink.limits", "Limit")


class MinkViabilityLimit(LastCommand, Limit):
    """The exact velocity bounds of a MuJoCo model's hinge and slide joints, as a
    ``mink.Limit``.

    Pass it as the only limit: ``solve_ik(configuration, tasks, dt, solver,
    limits=[limit])``, then ``limit.set_last_integration(velocity, dt)`` after
    ``configuration.integrate_inplace(velocity, dt)`` each step (mink keeps no last command;
    the method is pink's ``AccelerationLimit``'s).

    Args:
        model: The robot's ``mujoco.MjModel``.
        velocities: The velocity limit of each joint it names.
        accelerations: The acceleration limit of each joint it names; the command may change
            by at most ``acceleration * dt`` per step.

    Raises:
        mink.exceptions.LimitDefinitionError: a named joint is not a hinge or slide joint, or
            its limit is not one number.
        KeyError: a name is not a joint of the model (MuJoCo's lookup).
        controllers.peers.MissingPeerError: mink is not installed.
    """

    def __init__(
        self,
        model: Any,
        velocities: Mapping[str, npt.ArrayLike],
        accelerations: Mapping[str, npt.ArrayLike],
    ) -> None:
        mujoco = import_peer("mujoco")
        from mink.exceptions import LimitDefinitionError

        bounded = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        per_joint = []
        for limits in (velocities, accelerations):
            values = np.full(model.njnt, np.inf)
            for name, value in limits.items():
                joint = model.joint(name).id
                if int(model.jnt_type[joint]) not in bounded:
                    raise LimitDefinitionError(
                        f"joint {name} is not a hinge or slide joint: it passes through"
                    )
                value = np.atleast_1d(np.asarray(value, dtype=float))
                if value.shape != (1,):
                    raise LimitDefinitionError(
                        f"joint {name} must have a limit of shape (1,), got {value.shape}"
                    )
                values[joint] = value[0]
            per_joint.append(values)
        joints = np.flatnonzero(np.isin(model.jnt_type, bounded))
        ranges = model.jnt_range[joints]
        ranged = model.jnt_limited[joints].astype(bool) & (ranges[:, 1] > ranges[:, 0])
        self.model = model
        #: The bounds of the selected joints.
        self.bounds = TangentBounds(
            model.nv,
            model.jnt_dofadr[joints],
            model.jnt_qposadr[joints],
            np.where(ranged, ranges[:, 0], -np.inf),
            np.where(ranged, ranges[:, 1], np.inf),
            per_joint[0][joints],
            per_joint[1][joints],
            names=[model.joint(int(j)).name for j in joints],
        )
        #: The tangent indices of the bounded joints.
        self.indices = self.bounds.dof
        self._constraint = import_peer("mink.limits").Constraint

    def compute_qp_inequalities(self, configuration: Any, dt: float) -> Constraint:
        """mink's ``Constraint(G, h)``, ``G dq <= h`` on the displacement ``dq = v dt``:
        ``dt lb <= dq <= dt ub`` with ``(lb, ub)`` the exact interval at ``configuration.q``
        after the last command; an inactive constraint when no joint is limited."""
        if self.bounds.empty:
            return self._constraint()
        G, h = self.bounds.inequalities(configuration.q, dt)
        return self._constraint(G=G, h=h)
