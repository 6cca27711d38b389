"""Published joint limits of Franka's Panda and FR3 arms (7 joints, shoulder to wrist).

The values are Franka's control-parameters documentation (libfranka's "Robot and interface
specifications"): position limits [rad], velocity limits [rad/s], acceleration limits
[rad/s^2] and jerk limits [rad/s^3], each symmetric except the positions. Both interfaces run
at 1 kHz (:data:`CONTROL_PERIOD`) and abort a motion whose commanded signals exceed them; the
jerk check is the finite difference of the commanded acceleration over one period.

Plain constants, free of ``core`` (but :func:`fr3_limits`, which builds them), so that
parameter sets and controllers share one source.

The FR3's velocity limits depend on the position (libfranka's
``JointVelocityLimitsConfig``, the FR3 description): :data:`FR3_ENVELOPE` holds the
envelope's numbers and :func:`fr3_limits` the limits that carry it
(docs/velocity_envelope.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from core import JointLimits

#: The period of the Panda and FR3 real-time interfaces [s].
CONTROL_PERIOD = 1e-3


@dataclass(frozen=True)
class ArmLimits:
    """Per-joint published limits of one arm (tuples of 7 floats, shoulder to wrist)."""

    name: str
    q_min: tuple[float, ...]
    q_max: tuple[float, ...]
    dq_max: tuple[float, ...]
    ddq_max: tuple[float, ...]
    dddq_max: tuple[float, ...]

    def __post_init__(self) -> None:
        sizes = {len(v) for v in (self.q_min, self.q_max, self.dq_max, self.ddq_max, self.dddq_max)}
        if sizes != {7}:
            raise ValueError(f"{self.name}: every limit needs 7 joints, got sizes {sorted(sizes)}")

    @property
    def n_joints(self) -> int:
        return len(self.q_min)


PANDA = ArmLimits(
    name="panda",
    q_min=(-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973),
    q_max=(2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973),
    dq_max=(2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61),
    ddq_max=(15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    dddq_max=(7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0),
)

FR3 = ArmLimits(
    name="fr3",
    q_min=(-2.7437, -1.7837, -2.9007, -3.0421, -2.8065, 0.5445, -3.0159),
    q_max=(2.7437, 1.7837, 2.9007, -0.1518, 2.8065, 4.5169, 3.0159),
    dq_max=(2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26),
    ddq_max=(10.0,) * 7,
    dddq_max=(5000.0,) * 7,
)


@dataclass(frozen=True)
class EnvelopeNumbers:
    """libfranka's position-dependent velocity limits of one arm (per joint, shoulder to
    wrist): ``upper(q) = min(V, max(0, -offset + sqrt(2 decel (q_upper - q)))) - margin``,
    ``lower(q)`` its mirror about ``q_lower`` (:class:`core.VelocityEnvelope`)."""

    q_upper: tuple[float, ...]
    q_lower: tuple[float, ...]
    v_max: tuple[float, ...]
    offset: tuple[float, ...]
    decel: tuple[float, ...]
    margin: float = 1e-3


FR3_ENVELOPE = EnvelopeNumbers(
    q_upper=(2.7501, 1.7918, 2.9065, -0.1458, 2.8101, 4.5205, 3.0196),
    q_lower=(-2.7501, -1.7918, -2.9065, -3.0481, -2.8101, 0.54092, -3.0196),
    v_max=(2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26),
    offset=(0.30, 0.20, 0.20, 0.30, 0.35, 0.35, 0.35),
    decel=(6.0, 2.585, 3.50, 4.00, 17.0, 5.5, 17.0),
)


def fr3_limits() -> JointLimits:
    """The FR3's limits with its velocity envelope: positions ``[q_lower, q_upper]`` of the
    envelope, ``dq_max = V``, ``ddq_max = 10`` and ``dddq_max = 5000`` (the FR3 numbers of the
    jerk benchmarks). Only the jerk-limited bounds honour the envelope."""
    from core import JointLimits, VelocityEnvelope

    e = FR3_ENVELOPE
    envelope = VelocityEnvelope(e.v_max, e.offset, e.decel, e.q_upper, e.q_lower, e.margin)
    return JointLimits(
        e.q_lower, e.q_upper, e.v_max, 10.0, dddq_max=5000.0, velocity_envelope=envelope
    )
