"""The exact velocity bounds as one pink limit: :class:`PinkViabilityLimit`, in place of pink's
``ConfigurationLimit``, ``VelocityLimit`` and ``AccelerationLimit``.

pink solves for the displacement ``dq = v dt`` of the next step and integrates ``q + dq``; the
limit bounds ``v`` to the exact interval of :func:`core.velocity_bounds` at the configuration
and the last command, ``dt lb <= dq <= dt ub`` (``docs/ik_limits.md``). Joints are selected as
pink's three limits select them: a position range where pink's ``ConfigurationLimit`` sees one
(``model.hasConfigurationLimit()``, finite below ``1e20`` and wider than ``1e-10``, on a joint
whose configuration is its tangent coordinates), a velocity limit from ``model.velocityLimit``
and an acceleration limit from ``acceleration_limit`` where each lies in ``(1e-10, 1e20)``,
every coordinate of the joint alike. A continuous joint or a floating base keeps the velocity
box and the change of the command pink's other two limits give it; a joint with none of the
three passes through.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from ..peers import peer_class
from .tangent_bounds import FloatArray, LastCommand, TangentBounds

if TYPE_CHECKING:
    from pink.limits import Limit
else:
    Limit = peer_class("pink.limits", "Limit")

#: pink's thresholds: a limit at or above ``BIG`` or at or below ``SMALL`` is no limit.
BIG, SMALL = 1e20, 1e-10


class PinkViabilityLimit(LastCommand, Limit):
    """The exact velocity bounds of a pinocchio model's joints, as a ``pink.limits.Limit``.

    The constructor and :meth:`set_last_integration` are those of pink's
    ``AccelerationLimit``; positions and velocities come from the model. Pass it as the only
    limit: ``solve_ik(configuration, tasks, dt, solver, limits=[limit])``, then
    ``limit.set_last_integration(velocity, dt)`` after integrating each step.

    Args:
        model: The robot's ``pinocchio.Model``.
        acceleration_limit: The acceleration limit per tangent coordinate (``model.nv``); the
            command may change by at most ``acceleration_limit * dt`` per step.

    Raises:
        pink.exceptions.PinkError: ``acceleration_limit`` is not of dimension ``model.nv``.
        controllers.peers.MissingPeerError: pink is not installed.
    """

    def __init__(self, model: Any, acceleration_limit: npt.ArrayLike) -> None:
        from pink.exceptions import PinkError

        acceleration = np.asarray(acceleration_limit, dtype=float).flatten()
        if model.nv > 0 and acceleration.shape[0] != model.nv:
            raise PinkError(f"{acceleration.shape=} but {model.nv=}")
        lower, upper = model.lowerPositionLimit, model.upperPositionLimit
        has_range = np.asarray(model.hasConfigurationLimit(), dtype=bool)
        ranged_q = has_range & (upper < BIG) & (upper > lower + SMALL)
        limited_v = (model.velocityLimit < BIG) & (model.velocityLimit > SMALL)
        limited_a = (acceleration < BIG) & (acceleration > SMALL)
        columns: dict[str, list[Any]] = {key: [] for key in ("dof", "q", "lo", "hi", "v", "a")}
        names: list[str] = []
        for joint, name in zip(model.joints, model.names, strict=True):
            if joint.idx_v < 0:  # the universe
                continue
            q_slice = slice(joint.idx_q, joint.idx_q + joint.nq)
            v_slice = slice(joint.idx_v, joint.idx_v + joint.nv)
            ranged = joint.nq == joint.nv and bool(np.all(ranged_q[q_slice]))
            columns["dof"].extend(range(v_slice.start, v_slice.stop))
            columns["q"].extend(range(q_slice.start, q_slice.start + joint.nv))
            columns["lo"].extend(lower[q_slice] if ranged else [-np.inf] * joint.nv)
            columns["hi"].extend(upper[q_slice] if ranged else [np.inf] * joint.nv)
            velocity = model.velocityLimit[v_slice]
            columns["v"].extend(velocity if limited_v[v_slice].all() else [np.inf] * joint.nv)
            accel = acceleration[v_slice]
            columns["a"].extend(accel if limited_a[v_slice].all() else [np.inf] * joint.nv)
            names.extend([name] * joint.nv)
        self.model = model
        #: The bounds of the selected coordinates.
        self.bounds = TangentBounds(
            model.nv,
            columns["dof"],
            columns["q"],
            columns["lo"],
            columns["hi"],
            columns["v"],
            columns["a"],
            names=names,
        )
        #: The tangent indices of the bounded coordinates.
        self.indices = self.bounds.dof

    def compute_qp_inequalities(
        self, configuration: Any, dt: float
    ) -> tuple[FloatArray, FloatArray] | None:
        """``(G, h)``, ``G dq <= h`` on the displacement ``dq = v dt``: ``dt lb <= dq <= dt ub``
        with ``(lb, ub)`` the exact interval at ``configuration.q`` after the last command;
        ``None`` when no joint is limited."""
        if self.bounds.empty:
            return None
        return self.bounds.inequalities(configuration.q, dt)
