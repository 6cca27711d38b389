"""The settling problem truncated at ``N`` steps: what the settle horizon oracles add.

A settle set (:attr:`verify.sets.definition.ParameterSet.settle`) asks for the commands ``a_0``
after which the joint can come to rest inside its limits *at a sample, without reversing*
(``docs/settling_oracles.md``): the truncated (4) of :mod:`verify.oracles.horizon_problem`
(recursion (1), the exact step-0 interval, velocity limits at the samples, one certificate
cone per later step and side for the positions in continuous time) with the terminal
condition ``dq_N = 0`` and velocities that do not change sign after step 0. A stop either
heads to the frame's limit (``dq_k >= 0`` for ``k = 1 .. N``, *toward*) or away from it
(``dq_k <= 0``, *away*); each is a convex program, its set of ``a_0`` an interval, and the
settling interval is their union. Since ``dq_1 = dq_0 + dt a_0``, every ``a_0`` of *toward*
lies at or above ``-dq_0 / dt`` and every one of *away* at or below it, so

* the largest ``a_0`` is *toward*'s maximum, or *away*'s when *toward* is infeasible;
* the smallest is *away*'s minimum, or *toward*'s when *away* is infeasible;

and the state is infeasible when both are. The *outer* values are the nominal outer
program's (no terminal condition, no sign): a relaxation of (4), hence of the settling
problem. Nothing here calls the closed form.

**Horizon.** From ``dq_1 = w`` with ``0 <= w <= dq_max`` the shortest stop at a sample takes
``ceil(w / (ddq_max dt))`` steps, within the nominal ``N* - 1 = ceil(dq_max / (ddq_max dt))
+ 1``; a joint at rest inside its limits stays there with ``a = 0``. So at ``N >= N*`` the
truncated settling problem *is* the settling problem (not a bracket of it): the inner value
is exact whatever (11).
"""

from __future__ import annotations

from verify.oracles.base import INFEASIBLE, OK

#: The two directions of a stop, as bounds ``(low, high)`` on the velocities ``dq_1 .. dq_N``
#: in the near-limit frame (the frame's limit is at 0, ``q <= 0``).
DIRECTIONS = {"toward": (0.0, float("inf")), "away": (-float("inf"), 0.0)}
#: For each sense of ``a_0``, the directions in the order tried (module docstring).
ORDER = {"max": ("toward", "away"), "min": ("away", "toward")}


class SettleHorizonMixin:
    """The settling problem on a horizon oracle (put first among the bases): the back end
    builds the programs ``"toward"`` and ``"away"`` (its inner program with the velocity
    bounds of :data:`DIRECTIONS`) next to its ``"outer"`` and ``"inner"`` ones."""

    def solve_variants(self, status: str) -> tuple[dict[tuple[str, str], float], str]:
        """Outer max and min, then the settling max and min (module docstring)."""
        values: dict[tuple[str, str], float] = {}
        solve_one = self._solve_one  # type: ignore[attr-defined]
        for sense in ORDER:
            if status != OK:
                break
            values["outer", sense], status = solve_one("outer", sense)
        for sense, directions in ORDER.items():
            if status != OK:
                break
            for direction in directions:
                values["inner", sense], status = solve_one(direction, sense)
                if status != INFEASIBLE:
                    break
        return values, status
