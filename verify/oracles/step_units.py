"""Step units: the horizon programs in units of one control step, exactly.

Problem (4) has no scale of its own: with a time unit ``T``, a position unit ``P``, and so
the velocity unit ``P / T`` and the acceleration unit ``P / T^2``, recursion (1), the limits
and the continuous-time position constraint (5) read the same in the new units. The
horizon programs in SI units mix magnitudes a solver's absolute tolerances cannot span at
the supported extremes (``q_max - q_min = 1e-4`` rad, ``dq_max = 1e3``, ``ddq_max = 1e6``,
``dt = 1e-6``: one step moves ``ddq_max dt^2 = 1e-6`` rad while velocities are ``1e3``, and
Clarabel answered ``ok`` with ``[-1e6, 1e6]`` against the closed form's ``[-1e6, -7.1e5]``).
:class:`StepUnits` takes ``T`` = ``dt`` and ``P`` = ``ddq_max dt^2``, the distance of one
step at full acceleration, each rounded to a power of two: in these units ``dt`` and
``ddq_max`` are within a factor 2 of 1, the velocity limit is about ``N* - 2``, every error
is relative to ``ddq_max``, and the change of units is exact in floating point (a power of
two scales a float without rounding), so a state and its bounds map back bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from core import JointLimits
from verify.sets.definition import one_joint_limits


def _power_of_two(x: float) -> float:
    return 2.0 ** round(math.log2(x))


@dataclass(frozen=True)
class StepUnits:
    """Units of one control step (powers of two, see the module docstring)."""

    #: The time unit ``T`` [s], ``dt`` rounded to a power of two.
    time: float
    #: The position unit ``P`` [rad], ``ddq_max T^2`` rounded to a power of two.
    position: float

    @classmethod
    def of(cls, dt: float, ddq_max: float) -> StepUnits:
        time = _power_of_two(dt)
        return cls(time, _power_of_two(ddq_max * time * time))

    @property
    def velocity(self) -> float:
        return self.position / self.time

    @property
    def acceleration(self) -> float:
        return self.position / (self.time * self.time)

    def limits(self, limits: JointLimits) -> JointLimits:
        """One joint's ``limits`` in these units."""
        return one_joint_limits(
            float(limits.q_min[0]) / self.position,
            float(limits.q_max[0]) / self.position,
            float(limits.dq_max[0]) / self.velocity,
            float(limits.ddq_max[0]) / self.acceleration,
        )


#: SI units: the identity change of units.
SI = StepUnits(1.0, 1.0)

#: The magnitudes (SI) of the sets the SOCP's Clarabel settings were tuned and measured on
#: (the built-in sets: ``ddq_max dt^2`` from 1.2e-3 to 0.1 rad, velocities up to 5 rad/s,
#: accelerations up to 30 rad/s^2, ranges up to 6.1 rad), with a margin: inside them the
#: programs stay in SI units, where thousands of near-limit and boundary states were
#: measured; in step units a few boundary states of those sets end "almost solved" with
#: those settings, so step units are used only outside, where SI fails.
TUNED_STEP_TRAVEL = (2.0**-12, 1.0)
TUNED_MAX_RATE = 2.0**7  # dq_max and ddq_max
TUNED_MAX_RANGE = 2.0**4


def program_units(q_range: float, dq_max: float, ddq_max: float, dt: float) -> StepUnits:
    """:data:`SI` inside the tuned magnitudes (:data:`TUNED_STEP_TRAVEL`, ...), else
    :meth:`StepUnits.of`."""
    low, high = TUNED_STEP_TRAVEL
    tuned = (
        low <= ddq_max * dt * dt <= high
        and max(dq_max, ddq_max) <= TUNED_MAX_RATE
        and q_range <= TUNED_MAX_RANGE
    )
    return SI if tuned else StepUnits.of(dt, ddq_max)


def units_note(units: StepUnits) -> str:
    """The sentence a tolerance's justification starts with when the programs are in step
    units (none in SI units, where the residuals below are in rad and rad/s^2)."""
    if units == SI:
        return ""
    return (
        f"The programs are in step units (time {units.time:g} s, position {units.position:g} "
        "rad, exact powers of two): each residual below is in those units, converted to "
        "rad and rad/s^2 in the bound. "
    )
