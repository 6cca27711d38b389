"""Published joint limits of Franka's Panda and FR3 arms (7 joints, shoulder to wrist).

The values are Franka's control-parameters documentation (libfranka's "Robot and interface
specifications"): position limits [rad], velocity limits [rad/s], acceleration limits
[rad/s^2] and jerk limits [rad/s^3], each symmetric except the positions. Both interfaces run
at 1 kHz (:data:`CONTROL_PERIOD`) and abort a motion whose commanded signals exceed them; the
jerk check is the finite difference of the commanded acceleration over one period.

Plain constants, free of ``core``, so that parameter sets and controllers share one source.
"""

from __future__ import annotations

from dataclasses import dataclass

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
