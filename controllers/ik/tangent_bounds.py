"""The exact velocity bounds of a robot's limited tangent coordinates, as ``G dq <= h``: what
the pink and mink limits share.

A robot's tangent coordinates (its velocity vector, ``nv``) are selected once, each with its
configuration coordinate and the limits it has: a position range, a velocity limit, an
acceleration limit (``inf`` where absent). A coordinate with all three takes the exact
interval of :class:`core.VelocityBoundsCalculator` (the one-step position box, the velocity
box, the braking ramp and the change of the command); a coordinate with only some of them
takes the boxes it has, the exact interval when the acceleration is unlimited (the one-step
position box and the velocity box) and the library's own rows otherwise (the velocity box and
the change of the command for a joint without a position range, as pink's ``VelocityLimit``
and ``AccelerationLimit`` bound a continuous joint). A coordinate with none is not in ``G``.
``G`` is fixed; each call computes ``h`` from the configuration and the last command with
array operations, no loop over joints.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from core import JointLimits, VelocityBoundsCalculator

FloatArray = npt.NDArray[np.float64]


class TangentBounds:
    """The velocity bounds of the selected tangent coordinates of a robot, as rows on ``dq``.

    Args:
        nv: The dimension of the robot's tangent space.
        dof: The tangent index of each selected coordinate.
        q_index: Its configuration index (read only where it has a position range).
        q_min, q_max: Its position range (``-inf``, ``inf`` where it has none).
        dq_max: Its velocity limit (``inf`` where it has none).
        ddq_max: Its acceleration limit, symmetric (``inf`` where it has none).
        names: A name per coordinate (its joint's).

    The coordinates with no limit at all are dropped: they pass through, unconstrained.

    Raises:
        ValueError: a coordinate with a position range and an acceleration limit but no
            velocity limit (the exact interval needs all three), or a limit that
            :class:`core.JointLimits` refuses.
    """

    def __init__(
        self,
        nv: int,
        dof: npt.ArrayLike,
        q_index: npt.ArrayLike,
        q_min: npt.ArrayLike,
        q_max: npt.ArrayLike,
        dq_max: npt.ArrayLike,
        ddq_max: npt.ArrayLike,
        names: list[str],
    ) -> None:
        q_min, q_max = _floats(q_min), _floats(q_max)
        dq_max, ddq_max = _floats(dq_max), _floats(ddq_max)
        ranged = np.isfinite(q_min) & np.isfinite(q_max)
        limited = ranged | np.isfinite(dq_max) | np.isfinite(ddq_max)
        braking = ranged & np.isfinite(ddq_max)
        unbounded = braking & ~np.isfinite(dq_max)
        if unbounded.any():
            raise ValueError(
                f"joints {[names[i] for i in np.flatnonzero(unbounded)]} have a position range "
                "and an acceleration limit but no velocity limit: give them one"
            )
        #: The tangent index and configuration index of each selected coordinate.
        self.dof = np.asarray(dof, dtype=np.intp).reshape(-1)[limited]
        self.q_index = np.asarray(q_index, dtype=np.intp).reshape(-1)[limited]
        #: The name of each selected coordinate.
        self.names = [name for name, keep in zip(names, limited, strict=True) if keep]
        braking, boxed = braking[limited], ~braking[limited]
        #: Positions in ``dof`` of the coordinates of the exact interval, and of the others.
        self.exact, self.boxed = np.flatnonzero(braking), np.flatnonzero(boxed)
        q_min, q_max, dq_max, ddq_max = (a[limited] for a in (q_min, q_max, dq_max, ddq_max))
        #: The limits of the exact coordinates (``None`` when there are none).
        self.exact_limits = (
            JointLimits(q_min[braking], q_max[braking], dq_max[braking], ddq_max[braking])
            if self.exact.size
            else None
        )
        self._q_min, self._q_max = q_min[boxed], q_max[boxed]
        self._dq_max, self._ddq_max = dq_max[boxed], ddq_max[boxed]
        self._calculator: VelocityBoundsCalculator | None = None
        #: The last velocity command of the selected coordinates (rest until set).
        self.v_prev = np.zeros(self.dof.size)
        selection = np.eye(nv)[self.dof]
        #: The fixed matrix: ``selection dq <= dt ub`` over ``-selection dq <= -dt lb``.
        self.G = np.vstack([selection, -selection])

    @property
    def empty(self) -> bool:
        """Whether no coordinate is selected (the limit then returns no rows)."""
        return self.dof.size == 0

    def set_last_command(self, v_prev: npt.ArrayLike) -> None:
        """Record the last velocity command ``v_prev`` (the whole tangent vector, ``nv``)."""
        self.v_prev = _floats(v_prev)[self.dof]

    def bounds(self, q: npt.ArrayLike, dt: float) -> tuple[FloatArray, FloatArray]:
        """The interval ``(lb, ub)`` of the next velocity command of each selected coordinate
        at the configuration ``q`` (the whole configuration vector) after the last command."""
        q_selected = _floats(q)[self.q_index]
        lb, ub = np.empty(self.dof.size), np.empty(self.dof.size)
        if self.exact.size:
            lb[self.exact], ub[self.exact] = self._calculator_for(dt)(
                q_selected[self.exact], self.v_prev[self.exact]
            )
        if self.boxed.size:
            q_box, v_box = q_selected[self.boxed], self.v_prev[self.boxed]
            step = self._ddq_max * dt
            upper = (self._q_max - q_box) / dt, self._dq_max, v_box + step
            lower = (self._q_min - q_box) / dt, -self._dq_max, v_box - step
            ub[self.boxed] = np.minimum.reduce(upper)
            lb[self.boxed] = np.maximum.reduce(lower)
        return lb, ub

    def inequalities(self, q: npt.ArrayLike, dt: float) -> tuple[FloatArray, FloatArray]:
        """``(G, h)``: ``G dq <= h`` on the displacement ``dq = v dt`` bounds ``v`` to
        :meth:`bounds` at ``q``."""
        lb, ub = self.bounds(q, dt)
        return self.G, np.concatenate([dt * ub, -dt * lb])

    def _calculator_for(self, dt: float) -> VelocityBoundsCalculator:
        """The calculator of the exact coordinates at ``dt``, built once per time step."""
        if self._calculator is None or self._calculator.dt != dt:
            assert self.exact_limits is not None
            self._calculator = VelocityBoundsCalculator(self.exact_limits, dt)
        return self._calculator


class LastCommand:
    """What both limits share: the last command, recorded with pink's ``AccelerationLimit``
    signature."""

    #: The bounds the limit returns.
    bounds: TangentBounds

    def set_last_integration(self, v_prev: npt.ArrayLike, dt: float) -> None:
        """Record the velocity command ``v_prev`` (``model.nv``) of the step just integrated.

        ``dt`` is the duration it was applied for, as in pink's ``AccelerationLimit``; the
        interval depends on the command alone (its change is bounded per step of the ``dt``
        :meth:`compute_qp_inequalities` receives). Until the first call the last command is
        rest.
        """
        del dt  # the signature of pink's AccelerationLimit
        self.bounds.set_last_command(v_prev)


def _floats(values: npt.ArrayLike) -> FloatArray:
    return np.asarray(values, dtype=np.float64).reshape(-1)
