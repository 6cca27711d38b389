"""Differential inverse kinematics with the exact velocity bounds: one limit for pink
(:class:`PinkViabilityLimit`) and one for mink (:class:`MinkViabilityLimit`), each replacing the
library's configuration, velocity and acceleration limits.

Each returns the exact interval of the next velocity command (:func:`core.velocity_bounds`:
the one-step position box, the velocity box, the braking ramp to each position limit and the
change of the command per step) as ``G dq <= h`` on the displacement ``dq = v dt`` that pink
and mink solve for. Both classes import without their library and raise
:class:`controllers.peers.MissingPeerError` when constructed without it
(``docs/ik_limits.md``).
"""

from .mink_limit import MinkViabilityLimit
from .pink_limit import PinkViabilityLimit

__all__ = ["MinkViabilityLimit", "PinkViabilityLimit"]
