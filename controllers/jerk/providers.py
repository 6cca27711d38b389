"""The providers of the jerk-limited families: bounds or commands at ``(q, dq, ddq_prev)``.

Every method maps a state ``(q, dq, ddq_prev)`` and the PD acceleration (32) to the
acceleration held over the next step. Most give an interval ``[lb, ub]`` and the controller
solves QP (31) in it (:class:`IntervalMethod`); two produce the command themselves
(:class:`DirectMethod`). ``dt`` is the controller's time step; ``_x<k>`` computes the bounds
with ``k dt`` (the paper's larger-``dt`` trick) while the jerk window keeps ``dt``. The
registry (:mod:`controllers.registry`) names them, by family:

* ``viability``: Algorithm 3 ignoring the jerk limit (:class:`Algorithm3`): it is given the
  limits without it (``limits.without_jerk_limits()``), since Algorithm 3 refuses a finite one.
* ``viability_jerk_clip`` (``viability_x<k>_jerk_clip`` with ``k dt``): Algorithm 3
  intersected with the jerk window; where they are disjoint the jerk limit wins
  (:func:`controllers.jerk.window.clip_to_window`).
* ``rate_limiter``: the PD acceleration through the libfranka-style rate limiter
  (:class:`RateLimiter`, :mod:`controllers.jerk.rate_limiter`); no position limit, so its PD
  tracks the reference clipped into the position limits.
* ``franka_limit_rate``: libfranka's ``franka::limitRate`` for joint velocities, re-implemented
  from its documented algorithm (:class:`FrankaLimitRate`,
  :func:`controllers.jerk.rate_limiter.limit_rate_velocity`): the PD acceleration becomes the
  velocity command ``dq + desired dt``, limited in jerk and acceleration relative to the last
  commanded velocity and acceleration, with the velocity limits of the limits' envelope at the
  last commanded position (``[-dq_max, dq_max]`` without one); it tracks the reference
  clipped into the position limits.
* ``klimits``: klimits 1.1.3's ``PosVelJerkLimitation`` range (Kiemel and Kroger, ICRA 2021;
  :class:`KLimits`), configured as in the package's own trajectory-generation example
  (``acceleration_after_max_vel_limit_factor=0.0001``, ``normalize_acc_range=False``) with
  its ``soft_velocity_limits`` and ``soft_position_limits`` on, as its users run it (the
  range derived from the velocity and position limits is moved into the jerk window, so the
  jerk limit always holds), on one thread (its default thread pool is slow on a shared
  machine). ``klimits_hard_limits``: the same with both off (the package's defaults). Its
  model interpolates the acceleration linearly within a step; here, as a controller would
  use it, its range bounds the acceleration command that the robot holds over the step (its
  own plant: :mod:`controllers.jerk.linear_plant`).
* ``ruckig``: Ruckig 0.19.4 (community) as an online trajectory generator (:class:`Ruckig`)
  toward the reference clipped into the position limits (a target beyond them is accepted
  silently, and it has no position term), with the velocity, acceleration and jerk limits and its
  ``min_position``/``max_position`` set, fed the measured position and velocity and, as its
  current acceleration, its own acceleration at the end of its previous step (its
  trajectory's acceleration is continuous; the held command is not). The command is the mean
  acceleration of Ruckig's next step, ``(v_next - dq) / dt``, so that the velocities at the
  samples are Ruckig's.
* ``jerk_viability`` (``jerk_viability_x<k>``): the exact jerk-limited bounds
  (:class:`JerkViability`, :class:`core.JerkAccBoundsCalculator`), with ``k dt`` (for ``k >
  1`` clipped to the jerk window of ``dt``; no guarantee is claimed for it), which honours
  a velocity envelope of the limits. ``jerk_viability_constant_velocity``: the same on the limits
  without their envelope (``limits.with_velocity_envelope(None)``), the constant velocity
  limits ``dq_max`` only.
* ``jerk_viability_settle``: the jerk-limited settling bounds
  (``core.JerkAccBoundsCalculator(limits, dt, settle=True)``): those states that can still
  come to rest (``dq = 0``, ``|ddq| <= dddq_max dt``) inside the limits, so that a saturated
  joint settles at its limit.

klimits and Ruckig are optional peers (the ``peers`` extra, :mod:`controllers.peers`).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

import core
from core import JointLimits

from ..bounds import time_step_multiple
from ..nominal.providers import Viability
from ..peers import import_peer
from .rate_limiter import (
    limit_rate,
    limit_rate_velocity,
    passed_unchanged,
    passed_unchanged_velocity,
)
from .window import clip_to_window, jerk_limit, jerk_window

#: An interval of accelerations per joint and where a rule replaced an empty one.
Interval = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass
class JerkMethod(ABC):
    """A method for limits with a jerk limit and the controller's time step ``dt``.

    Attributes:
        name: The name it was built from (:func:`controllers.registry.jerk_method`).
        limits: Joint limits, with ``dddq_max``.
        dt: Controller time step [s].
        multiple: ``k`` of ``_x<k>``: the bounds are computed with ``k dt``.
        position_term: Whether the method keeps the position limits itself; one without
            (the rate limiter, Ruckig's community version) is given the reference clipped
            into them (:class:`~controllers.jerk.controller.JerkJointSpaceController`).
        interpolates_acceleration: Whether the method's own model interpolates the
            acceleration linearly within a step (klimits;
            :mod:`controllers.jerk.linear_plant`) instead of holding it.
    """

    name: str
    limits: JointLimits
    dt: float
    multiple: int = 1
    position_term: ClassVar[bool] = True
    interpolates_acceleration: ClassVar[bool] = False

    def __post_init__(self) -> None:
        self.dt = float(self.dt)
        if not (math.isfinite(self.dt) and self.dt > 0.0):
            raise ValueError(f"dt must be finite and positive, got {self.dt}")
        jerk_limit(self.limits)

    @property
    def bounds_dt(self) -> float:
        """The time step the method's bounds are computed with."""
        return self.multiple * self.dt

    @abstractmethod
    def interval(self, q, dq, ddq_prev) -> Interval | None:
        """The accelerations the method admits at states of shape ``(..., n)``, or ``None``
        for a method that has no interval (it computes a trajectory)."""


class IntervalMethod(JerkMethod):
    """A method whose command is QP (31) within :meth:`interval` (never ``None``)."""

    @abstractmethod
    def interval(self, q, dq, ddq_prev) -> Interval: ...

    def within_jerk_window(self, lb, ub, repaired, ddq_prev) -> Interval:
        """``[lb, ub]`` intersected with the jerk window of ``dt`` around ``ddq_prev``; where
        they are disjoint the jerk limit wins and the joint counts as repaired."""
        window = jerk_window(ddq_prev, self.limits, self.dt)
        lb, ub, disjoint = clip_to_window(lb, ub, *window)
        return lb, ub, repaired | disjoint


class DirectMethod(JerkMethod):
    """A method that computes the command itself from the state and the reference."""

    @abstractmethod
    def command(self, q, dq, ddq_prev, q_ref, desired) -> np.ndarray:
        """The acceleration of the next step; ``desired`` is the PD acceleration (32)."""


class Algorithm3(IntervalMethod):
    """Algorithm 3 with ``k dt`` on the limits without their jerk limit (dropped on purpose:
    Algorithm 3 refuses it); with ``jerk_clip``, intersected with the jerk window."""

    def __init__(self, name, limits, dt, multiple=1, jerk_clip=False) -> None:
        super().__init__(name, limits, dt, multiple)
        self.jerk_clip = jerk_clip
        with time_step_multiple(multiple):
            self._viability = Viability(limits.without_jerk_limits(), self.bounds_dt)

    def interval(self, q, dq, ddq_prev) -> Interval:
        bounds = self._viability.resolved(q, dq)
        if not self.jerk_clip:
            return bounds.lb, bounds.ub, bounds.repaired
        return self.within_jerk_window(bounds.lb, bounds.ub, bounds.repaired, ddq_prev)


class JerkViability(IntervalMethod):
    """The exact jerk-limited bounds with ``k dt``, clipped to the jerk window of ``dt``; with
    ``settle``, the jerk-limited settling bounds; with ``envelope=False``, on the limits
    without their velocity envelope."""

    def __init__(self, name, limits, dt, multiple=1, settle=False, envelope=True) -> None:
        if not envelope:
            limits = limits.with_velocity_envelope(None)
        super().__init__(name, limits, dt, multiple)
        self._bounds = core.JerkAccBoundsCalculator(limits, self.bounds_dt, settle=settle).with_info

    def interval(self, q, dq, ddq_prev) -> Interval:
        info = self._bounds(q, dq, ddq_prev)
        if self.multiple == 1:
            return info.lb, info.ub, info.repaired
        return self.within_jerk_window(info.lb, info.ub, info.repaired, ddq_prev)


def klimits_limitation(limits: JointLimits, dt: float, soft_limits: bool = True):
    """klimits' ``PosVelJerkLimitation`` for ``limits`` at ``dt``, configured as the module
    docstring says (``soft_limits``: its soft position and velocity limits)."""
    jerk = jerk_limit(limits)
    return import_peer("klimits").PosVelJerkLimitation(
        time_step=dt,
        pos_limits=np.stack([limits.q_min, limits.q_max], axis=1).tolist(),
        vel_limits=np.stack([-limits.dq_max, limits.dq_max], axis=1).tolist(),
        acc_limits=np.stack([limits.ddq_min, limits.ddq_max], axis=1).tolist(),
        jerk_limits=np.stack([-jerk, jerk], axis=1).tolist(),
        acceleration_after_max_vel_limit_factor=0.0001,
        normalize_acc_range=False,
        num_threads=1,
        soft_velocity_limits=soft_limits,
        soft_position_limits=soft_limits,
    )


class KLimits(IntervalMethod):
    """klimits' ``PosVelJerkLimitation`` range (module docstring); ``soft_limits`` sets its
    ``soft_velocity_limits`` and ``soft_position_limits``."""

    interpolates_acceleration = True

    def __init__(self, name, limits, dt, multiple=1, soft_limits=True) -> None:
        super().__init__(name, limits, dt, multiple)
        self._limitation = klimits_limitation(limits, self.dt, soft_limits)
        self._calls = 0

    def interval(self, q, dq, ddq_prev) -> Interval:
        q, dq, ddq_prev = np.broadcast_arrays(*(np.asarray(x, float) for x in (q, dq, ddq_prev)))
        n = self.limits.n_joints
        ranges = np.empty((*q.shape[:-1], n, 2))
        for index in np.ndindex(q.shape[:-1]):
            ranges[index], _ = self._limitation.calculate_valid_acceleration_range(
                q[index], dq[index], ddq_prev[index], time_step_counter=self._calls
            )
            self._calls += 1
        resolved = core.resolve_empty_intervals(
            ranges[..., 0], ranges[..., 1], self.limits.ddq_min, self.limits.ddq_max
        )
        return resolved[0], resolved[1], resolved[2]


class RateLimiter(DirectMethod):
    """The libfranka-style rate limiter on the PD acceleration."""

    position_term = False

    def interval(self, q, dq, ddq_prev) -> Interval:
        lb, ub = passed_unchanged(dq, ddq_prev, self.limits, self.dt)
        return lb, ub, lb > ub

    def command(self, q, dq, ddq_prev, q_ref, desired) -> np.ndarray:
        return limit_rate(desired, dq, ddq_prev, self.limits, self.dt)


class FrankaLimitRate(DirectMethod):
    """libfranka's ``limitRate`` for joint velocities, re-implemented (module docstring)."""

    position_term = False

    def velocity_limits(self, q) -> tuple[np.ndarray, np.ndarray]:
        """The velocity limits at the last commanded position ``q``, ``(lower, upper)``."""
        envelope = self.limits.velocity_envelope
        if envelope is None:
            return -self.limits.dq_max, self.limits.dq_max
        return envelope.lower(q), envelope.upper(q)

    def interval(self, q, dq, ddq_prev) -> Interval:
        lb, ub = passed_unchanged_velocity(
            dq, ddq_prev, *self.velocity_limits(q), self.limits, self.dt
        )
        return lb, ub, lb > ub

    def command(self, q, dq, ddq_prev, q_ref, desired) -> np.ndarray:
        dq = np.asarray(dq, dtype=float)
        velocity = limit_rate_velocity(
            dq + desired * self.dt, dq, ddq_prev, *self.velocity_limits(q), self.limits, self.dt
        )
        return (velocity - dq) / self.dt


class Ruckig(DirectMethod):
    """Ruckig's online trajectory generation toward the clipped reference (module docstring)."""

    position_term = False

    def __init__(self, name, limits, dt, multiple=1) -> None:
        super().__init__(name, limits, dt, multiple)
        ruckig = import_peer("ruckig")
        n = limits.n_joints
        self._ruckig = ruckig
        self._otg = ruckig.Ruckig(n, self.dt)
        self._input = ruckig.InputParameter(n)
        self._output = ruckig.OutputParameter(n)
        inp = self._input
        inp.max_velocity = limits.dq_max.tolist()
        inp.max_acceleration = limits.ddq_max.tolist()
        inp.min_acceleration = limits.ddq_min.tolist()
        inp.max_jerk = jerk_limit(limits).tolist()
        inp.min_position = limits.q_min.tolist()
        inp.max_position = limits.q_max.tolist()
        inp.target_velocity = [0.0] * n
        inp.target_acceleration = [0.0] * n
        self._acceleration: np.ndarray | None = None

    def interval(self, q, dq, ddq_prev) -> None:
        return None

    def command(self, q, dq, ddq_prev, q_ref, desired) -> np.ndarray:
        inp = self._input
        inp.current_position = np.asarray(q, dtype=float).tolist()
        inp.current_velocity = np.asarray(dq, dtype=float).tolist()
        own = ddq_prev if self._acceleration is None else self._acceleration
        inp.current_acceleration = np.asarray(own, dtype=float).tolist()
        inp.target_position = np.asarray(q_ref, dtype=float).tolist()
        result = self._otg.update(inp, self._output)
        if result not in (self._ruckig.Result.Working, self._ruckig.Result.Finished):
            raise RuntimeError(f"Ruckig failed: {result}")
        self._acceleration = np.array(self._output.new_acceleration)
        return (np.array(self._output.new_velocity) - dq) / self.dt
