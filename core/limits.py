"""Joint limits: the feasible set F of eq. (3) and the acceleration box of problem (4).

A :class:`JointLimits` holds, per joint, ``q_min <= q <= q_max``, ``|dq| <= dq_max`` and
``ddq_min <= ddq <= ddq_max``. The paper uses symmetric acceleration limits
(``ddq_min = -ddq_max``); asymmetric ones are supported throughout the core and reduce
exactly to the paper when they are symmetric. An optional jerk limit ``dddq_max`` bounds the
change of the commanded acceleration per step (the jerk-limited bounds of :mod:`core.jerk.bounds`);
it is infinite (unlimited) by default. Only the jerk-limited bounds honour it: Algorithm 3, the
robust bounds, the heuristics and eq. (10) (:func:`core.is_viable`) refuse a finite one
(:func:`refuse_jerk_limits`) rather than ignore it; :meth:`JointLimits.without_jerk_limits`
drops it on purpose. An optional velocity envelope (``velocity_envelope=``, a
:class:`core.envelope.VelocityEnvelope`: velocity limits that depend on the position) is
honoured by the jerk-limited bounds alone and refused by every other model the same way
(:func:`refuse_velocity_envelope`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from core.exceptions import (
    InvalidLimitsError,
    InvalidStateError,
    InvalidTimeStepError,
)
from core.vectors import FloatArray, ValueEquality, joint_vector, real_array

if TYPE_CHECKING:
    from core.envelope import VelocityEnvelope

#: ``dddq_max=None``: no jerk limit at any joint.
_UNLIMITED = np.array([np.inf])
_UNLIMITED.setflags(write=False)
_NAN_JERK = "is NaN (use inf or None for unlimited)"


def _not_nan(array: FloatArray) -> npt.NDArray[np.bool_]:
    """A jerk limit may be infinite (unlimited), never NaN."""
    return ~np.isnan(array)


@dataclass(frozen=True, eq=False, init=False)
class JointLimits(ValueEquality):
    """Position, velocity and acceleration limits of ``n`` joints.

    Attributes:
        q_min: Lower position limits [rad], shape ``(n,)``.
        q_max: Upper position limits [rad], ``q_min < q_max``.
        dq_max: Velocity limits [rad/s], ``dq_max > 0``; the velocity box is symmetric, eq. (3).
        ddq_max: Upper acceleration limits [rad/s^2], ``ddq_max > 0``.
        ddq_min: Lower acceleration limits [rad/s^2], ``ddq_min < 0``; ``-ddq_max`` by default.
        dddq_max: Jerk limits [rad/s^3], ``dddq_max > 0``; ``inf`` where unlimited (the default,
            ``None``), see :mod:`core.jerk.bounds`.
        velocity_envelope: A position-dependent velocity limit
            (:class:`core.envelope.VelocityEnvelope`, ``None``: none), keyword only; it
            narrows the velocity box, and only the jerk-limited bounds honour it.

    The constructor takes scalars or sequences (anything ``numpy.asarray`` takes); scalars
    broadcast to the number of joints implied by the longest argument. The attributes are
    read-only float64 arrays of shape ``(n,)``. Invalid values raise
    :class:`~core.exceptions.InvalidLimitsError` (a ``ValueError``) naming the field and the
    joint index.
    """

    q_min: FloatArray
    q_max: FloatArray
    dq_max: FloatArray
    ddq_max: FloatArray
    ddq_min: FloatArray
    dddq_max: FloatArray
    velocity_envelope: VelocityEnvelope | None

    def __init__(
        self,
        q_min: npt.ArrayLike,
        q_max: npt.ArrayLike,
        dq_max: npt.ArrayLike,
        ddq_max: npt.ArrayLike,
        ddq_min: npt.ArrayLike | None = None,
        dddq_max: npt.ArrayLike | None = None,
        *,
        velocity_envelope: VelocityEnvelope | None = None,
    ) -> None:
        raw = {"q_min": q_min, "q_max": q_max, "dq_max": dq_max, "ddq_max": ddq_max}
        fields = {name: joint_vector(name, value) for name, value in raw.items()}
        if ddq_min is None:
            fields["ddq_min"] = -fields["ddq_max"]
        else:
            fields["ddq_min"] = joint_vector("ddq_min", ddq_min)
        fields["dddq_max"] = (
            _UNLIMITED
            if dddq_max is None
            else joint_vector("dddq_max", dddq_max, admits=_not_nan, refusal=_NAN_JERK)
        )
        sizes = {array.size for array in fields.values()} - {1}
        if len(sizes) > 1:
            shapes = {name: array.shape for name, array in fields.items()}
            sized = [(name, array.size) for name, array in fields.items() if array.size != 1]
            culprit = next(name for name, size in sized if size != sized[0][1])
            raise InvalidLimitsError(
                f"joint limits do not broadcast to one joint count: {shapes}", field=culprit
            )
        n = sizes.pop() if sizes else 1
        for name, array in fields.items():
            array = np.broadcast_to(array, (n,)).copy()
            array.setflags(write=False)
            object.__setattr__(self, name, array)
        self._check("q_max", self.q_max > self.q_min, "must exceed q_min")
        self._check("dq_max", self.dq_max > 0.0, "must be positive")
        self._check("ddq_max", self.ddq_max > 0.0, "must be positive")
        self._check("ddq_min", self.ddq_min < 0.0, "must be negative")
        self._check("dddq_max", self.dddq_max > 0.0, "must be positive (inf: unlimited)")
        if velocity_envelope is not None and velocity_envelope.n_joints not in (1, n):
            raise InvalidLimitsError(
                f"velocity_envelope has {velocity_envelope.n_joints} joints, the limits {n}",
                field="velocity_envelope",
            )
        object.__setattr__(self, "velocity_envelope", velocity_envelope)

    def _check(self, name: str, ok: npt.NDArray[np.bool_], requirement: str) -> None:
        bad = np.flatnonzero(~ok)
        if bad.size:
            j = bad[0]
            raise InvalidLimitsError(
                f"{name}[{j}] {requirement} (q_min={self.q_min[j]}, q_max={self.q_max[j]}, "
                f"dq_max={self.dq_max[j]}, ddq_max={self.ddq_max[j]}, ddq_min={self.ddq_min[j]})",
                field=name,
                joint=j,
                value=getattr(self, name)[j],
            )

    @property
    def n_joints(self) -> int:
        """Number of joints."""
        return self.q_min.size

    @property
    def has_jerk_limits(self) -> npt.NDArray[np.bool_]:
        """Per joint, whether ``dddq_max`` is finite."""
        return np.isfinite(self.dddq_max)

    @property
    def is_symmetric(self) -> npt.NDArray[np.bool_]:
        """Per joint, whether ``ddq_min == -ddq_max`` (the paper's setting)."""
        return self.ddq_min == -self.ddq_max

    def _with(self, **changes: object) -> JointLimits:
        """A copy with ``changes`` to the constructor's arguments, the others unchanged."""
        arguments: dict[str, Any] = {
            "q_min": self.q_min,
            "q_max": self.q_max,
            "dq_max": self.dq_max,
            "ddq_max": self.ddq_max,
            "ddq_min": self.ddq_min,
            "dddq_max": self.dddq_max,
            "velocity_envelope": self.velocity_envelope,
        }
        return JointLimits(**(arguments | changes))

    def with_acc_limits(
        self, ddq_max: npt.ArrayLike, ddq_min: npt.ArrayLike | None = None
    ) -> JointLimits:
        """Return a copy with other acceleration limits (the other limits unchanged)."""
        return self._with(ddq_max=ddq_max, ddq_min=ddq_min)

    def with_jerk_limits(self, dddq_max: npt.ArrayLike | None) -> JointLimits:
        """Return a copy with other jerk limits (``None``: unlimited)."""
        return self._with(dddq_max=dddq_max)

    def with_velocity_envelope(self, envelope: VelocityEnvelope | None) -> JointLimits:
        """Return a copy with another velocity envelope (``None``: constant limits only)."""
        return self._with(velocity_envelope=envelope)

    def without_jerk_limits(self) -> JointLimits:
        """Return a copy without jerk limits (``with_jerk_limits(None)``): the limits that the
        bounds ignoring the jerk limit (Algorithm 3, the robust bounds) take on purpose."""
        return self.with_jerk_limits(None)

    def mirrored(self) -> JointLimits:
        """Limits of the mirrored joint ``q -> -q``: position and acceleration boxes flip."""
        envelope = self.velocity_envelope
        return JointLimits(
            -self.q_max,
            -self.q_min,
            self.dq_max,
            -self.ddq_min,
            -self.ddq_max,
            self.dddq_max,
            velocity_envelope=None if envelope is None else envelope.mirrored(),
        )

    def as_dict(self) -> dict[str, list[float]]:
        """Plain-Python view, for JSON and TOML output."""
        return {
            "q_min": self.q_min.tolist(),
            "q_max": self.q_max.tolist(),
            "dq_max": self.dq_max.tolist(),
            "ddq_max": self.ddq_max.tolist(),
            "ddq_min": self.ddq_min.tolist(),
            **({"dddq_max": self.dddq_max.tolist()} if self.has_jerk_limits.any() else {}),
            **(
                {}
                if self.velocity_envelope is None
                else {"velocity_envelope": self.velocity_envelope.as_dict()}
            ),
        }


#: What honours a jerk limit: the jerk-limited bounds (:mod:`core.jerk.bounds`).
JERK_LIMITED_BOUNDS = "core.jerk_acc_bounds or core.JerkAccBoundsCalculator"


def refuse_jerk_limits(limits: JointLimits, model: str, instead: str = JERK_LIMITED_BOUNDS) -> None:
    """Raise :class:`~core.exceptions.InvalidLimitsError` (``field="dddq_max"``) if some joint
    of ``limits`` has a finite jerk limit: ``model`` (e.g. ``"Algorithm 3 (core.acc_bounds,
    core.AccBoundsCalculator)"``) cannot honour it, and bounds that silently ignored it would
    break it. The message names the joints, what to use instead (``instead``: the
    jerk-limited bounds) and how to drop the jerk limit on purpose; ``joint`` and ``value``
    are those of the first joint. A velocity envelope is refused first
    (:func:`refuse_velocity_envelope`): no model that refuses jerk limits honours it."""
    refuse_velocity_envelope(limits, model)
    jerk_limited = np.flatnonzero(limits.has_jerk_limits)
    if jerk_limited.size:
        j = int(jerk_limited[0])
        raise InvalidLimitsError(
            f"{model} cannot honour a jerk limit, and dddq_max is finite at joints "
            f"{jerk_limited.tolist()} (dddq_max[{j}]={float(limits.dddq_max[j])!r}): use "
            f"{instead} to honour it, or pass limits.without_jerk_limits() "
            "(limits.with_jerk_limits(None)) to ignore it on purpose",
            field="dddq_max",
            joint=j,
            value=float(limits.dddq_max[j]),
        )


def refuse_velocity_envelope(
    limits: JointLimits, model: str, instead: str = "core.jerk_acc_bounds"
) -> None:
    """Raise :class:`~core.exceptions.InvalidLimitsError` (``field="velocity_envelope"``) if
    ``limits`` carries a velocity envelope: ``model`` cannot honour it (every model but the
    jerk-limited bounds, ``instead``); ``limits.with_velocity_envelope(None)`` drops it on
    purpose. :func:`refuse_jerk_limits` calls it first."""
    if limits.velocity_envelope is not None:
        raise InvalidLimitsError(
            f"{model} cannot honour a velocity envelope: use {instead} to honour it, or pass "
            "limits.with_velocity_envelope(None) to ignore it on purpose",
            field="velocity_envelope",
        )


def check_time_step(dt: object) -> float:
    """Return ``dt`` as a float, or raise :class:`~core.exceptions.InvalidTimeStepError` if it
    is not a finite positive real scalar (booleans, complex values and strings included)."""
    if type(dt) is float and dt > 0.0 and dt != np.inf:  # the common case, cheaply
        return dt
    if isinstance(dt, bool | np.bool_ | str | bytes | complex | np.complexfloating):
        raise InvalidTimeStepError(f"dt must be a positive real scalar, got {dt!r}", field="dt")
    try:
        value = float(dt)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidTimeStepError(
            f"dt must be a positive real scalar, got {dt!r}", field="dt"
        ) from None
    if not (np.isfinite(value) and value > 0.0):
        raise InvalidTimeStepError(
            f"dt must be finite and positive, got {value}", field="dt", value=value
        )
    return value


def check_settle(settle: object) -> bool:
    """Return ``settle`` as a bool, or raise ``TypeError`` for anything but a boolean.

    A string such as ``"false"`` would otherwise be true and silently select the settling
    bounds.
    """
    if isinstance(settle, bool | np.bool_):
        return bool(settle)
    raise TypeError(f"settle must be True or False, got {settle!r}")


def check_state(
    q: npt.ArrayLike, dq: npt.ArrayLike, limits: JointLimits
) -> tuple[FloatArray, FloatArray]:
    """Return ``(q, dq)`` as float arrays broadcast against each other and the joint axis.

    The last axis is the joint axis (length ``limits.n_joints``, or 1 to broadcast); leading
    axes are batch axes. Raises :class:`~core.exceptions.InvalidStateError` naming the field
    and joint for non-finite values or shapes that do not broadcast.
    """
    q_array = real_array("q", q, InvalidStateError)
    dq_array = real_array("dq", dq, InvalidStateError)
    shape = broadcast_state_shape(limits.n_joints, q=q_array, dq=dq_array)
    check_finite(q=q_array, dq=dq_array)
    return np.broadcast_to(q_array, shape), np.broadcast_to(dq_array, shape)


def broadcast_state_shape(n_joints: int, **arrays: np.ndarray) -> tuple[int, ...]:
    """The common shape of the state ``arrays`` (``q=..., dq=...``, by the names the errors
    give them) and the joint axis, or :class:`InvalidStateError`.

    The last axis of each array is the joint axis: of length ``n_joints``, or absent (a
    scalar applies to every joint). A last axis of 1 for several joints is refused rather
    than broadcast (a ``(n, 1)`` column would give an ``(n, n)`` result).
    """
    shape: tuple[int, ...] = (n_joints,)
    for field, array in arrays.items():
        if n_joints > 1 and array.ndim and array.shape[-1] == 1:
            raise InvalidStateError(
                f"{field} has shape {array.shape}: its last axis must be the joint axis, of "
                f"length {n_joints} (a scalar applies to every joint)",
                field=field,
            )
        try:
            shape = np.broadcast_shapes(shape, array.shape)
        except ValueError:
            shapes = " and ".join(f"{name} {array.shape}" for name, array in arrays.items())
            raise InvalidStateError(
                f"{shapes} do not broadcast with {n_joints} joints", field=field
            ) from None
    return shape


def check_finite(**arrays: np.ndarray) -> None:
    """Raise :class:`InvalidStateError` naming the field (the keyword of its array in
    ``arrays``), joint and index of a non-finite value.

    Called by :func:`check_state`, and with the kernel's flat arrays reshaped when the
    kernel reports a non-finite state.
    """
    for name, array in arrays.items():
        finite = np.isfinite(array)
        if not finite.all():
            index = np.argwhere(~finite)[0]
            joint = int(index[-1]) if index.size else 0
            raise InvalidStateError(
                f"{name} is not finite at joint {joint} (index {tuple(index.tolist())})",
                field=name,
                joint=joint,
                value=array[tuple(index)],
            )
