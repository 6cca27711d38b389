"""Envelope horizon oracle: the jerk Ipopt program with the velocity envelope at every sample.

:class:`~verify.models.jerk_limited.ipopt.JerkIpoptHorizonOracle` (SI units, settings,
attempts, tolerance) plus, at the samples ``k = 1 .. N``, the rows of
:mod:`verify.models.envelope.program` written smoothly without auxiliary variables:
``|v_k| <= V - margin``, and per side ``E(r_k) - s v_k >= 0`` with

* inner variant (the restriction): ``E(r) = sqrt(2 decel max(r, 0)) - c``, concave, so the row
  is convex; its gradient grows as ``r -> 0``, which only a sample at the side's ``q_upper``
  reaches (a state the restriction cannot save anyway);
* outer variant (the relaxation): ``E(r) = sqrt(2 decel max(r, r_t)) - c - slope max(r_t - r,
  0)``, the concave envelope ``H`` of the module, once continuously differentiable (the
  tangent meets the branch with its slope at ``r_t``).

The rooms depend on the state's frame, which is not an NLP parameter: the solvers are built
per frame geometry (:func:`verify.models.envelope.program.sides`), once where the mirrored
frame has the same rooms (an envelope symmetric about the range, as the FR3's).
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from verify.models.envelope import program
from verify.models.envelope.keys import envelope
from verify.models.jerk_limited.ipopt import JerkIpoptHorizonOracle


class EnvelopeIpoptHorizonOracle(JerkIpoptHorizonOracle):
    """The jerk-limited truncated problem with the envelope, by Ipopt (module docstring)."""

    name = "envelope_ipopt"

    def build(self) -> None:
        self.envelope = envelope(self.params)
        span = self.params.q_max - self.params.q_min
        built: dict[tuple, dict] = {}
        self._frames: dict[bool, dict] = {}
        for mirrored in (False, True):
            sides = program.sides(self.params, self.envelope, mirrored)
            key = tuple((s.r0, s.r_lo) for s in sides.values())
            if key not in built:
                self._geometry = {
                    name: (s, program.hull(self.envelope, s.r_lo, span))
                    for name, s in sides.items()
                }
                super().build()
                built[key] = self._solvers
            self._frames[mirrored] = built[key]

    def extra_rows(self, a, q, dq, variant: str) -> list[tuple[Any, float, float]]:
        rows = super().extra_rows(a, q, dq, variant)
        env = self.envelope
        decel, c = float(env.decel[0]), program.branch_offset(env)
        speed = program.envelope_speed(env)
        rows.append((dq, -speed, speed))
        for side, h in self._geometry.values():
            room = side.r0 - side.sign * q
            if variant == "inner":
                bound = ca.sqrt(2.0 * decel * ca.fmax(room, 0.0)) - c
            else:
                bound = (
                    ca.sqrt(2.0 * decel * ca.fmax(room, h.r_t))
                    - c
                    - h.slope * ca.fmax(h.r_t - room, 0.0)
                )
            rows.append((bound - side.sign * dq, 0.0, ca.inf))
        return rows

    def start(self, q: float, dq: float):
        """The jerk start, and the solvers of the state's frame."""
        begin = super().start(q, dq)
        if begin is not None:
            self._solvers = self._frames[begin[2]]
        return begin
