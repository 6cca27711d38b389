"""Adversarial search over a box: corner-biased random points, then Nelder-Mead per joint.

The held-torque drift (:mod:`controllers.robust.torque_drift`) is largest at extreme velocities and
commands, which uniform sampling of a 21-dimensional box (positions, velocities and commands
of a 7-DoF arm) rarely reaches. The search maximises a per-joint objective ``f(x)`` (one
value per joint) over a box ``lower <= x <= upper`` in two phases:

1. ``points`` random points in the box, each coordinate at its lower end with probability
   :data:`CORNER`, at its upper end with probability :data:`CORNER`, uniform otherwise
   (``PCG64(seed)``, so a point depends only on the seed and its index);
2. for each joint ``i``, Nelder-Mead (``scipy.optimize.minimize``, within the box) on
   ``-f_i`` from the ``starts`` best points of phase 1 for that joint, at most
   ``evaluations`` evaluations each.

Every evaluation counts, for every joint: the result is, per joint, the largest value seen
and the point that gave it. A search is a lower estimate of the maximum, not a bound.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

#: Probability of each end of a coordinate in phase 1.
CORNER = 0.3


@dataclass(frozen=True)
class SearchBudget:
    """How hard to search.

    Attributes:
        points: Random points of phase 1.
        starts: Nelder-Mead starts per joint (the best points of phase 1 for it).
        evaluations: Objective evaluations per Nelder-Mead run.
    """

    points: int
    starts: int
    evaluations: int

    def __post_init__(self) -> None:
        if self.points < 1 or self.starts < 0 or self.evaluations < 1:
            raise ValueError(f"a search needs points >= 1, starts >= 0, evaluations >= 1: {self}")
        if self.starts > self.points:
            raise ValueError(f"{self.starts} starts from only {self.points} points")


@dataclass(frozen=True)
class SearchResult:
    """Per joint, the largest objective value found and where.

    Attributes:
        values: ``(n,)``, the largest ``f_i`` seen.
        arguments: ``(n, dim)``, the point of each value.
        evaluations: Objective evaluations made (phases 1 and 2).
    """

    values: np.ndarray
    arguments: np.ndarray
    evaluations: int


def corner_biased_points(lower, upper, count: int, seed: int) -> np.ndarray:
    """Phase 1: ``(count, dim)`` points of the box (module docstring)."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    generator = np.random.Generator(np.random.PCG64(seed))
    side, uniform = generator.random((count, lower.size)), generator.random((count, lower.size))
    unit = np.where(side < CORNER, 0.0, np.where(side < 2.0 * CORNER, 1.0, uniform))
    return np.clip(lower + (upper - lower) * unit, lower, upper)


#: Initial Nelder-Mead simplex: each edge this fraction of the box, toward its interior.
SIMPLEX_STEP = 0.1


class _Tracker:
    """The objective, recording the best value per joint over every evaluation."""

    def __init__(self, objective: Callable[[np.ndarray], np.ndarray], lower, upper) -> None:
        self.objective, self.lower, self.upper = objective, lower, upper
        self.values: np.ndarray | None = None
        self.arguments: np.ndarray | None = None
        self.evaluations = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.clip(x, self.lower, self.upper)
        value = np.asarray(self.objective(x), dtype=float)
        if self.values is None or self.arguments is None:
            self.values = np.full(value.size, -np.inf)
            self.arguments = np.empty((value.size, x.size))
        self.evaluations += 1
        better = value > self.values
        self.values[better], self.arguments[better] = value[better], x
        return value


def _simplex(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """``x`` and one vertex per coordinate, moved toward the box's middle."""
    step = SIMPLEX_STEP * (upper - lower) * np.where(x > 0.5 * (lower + upper), -1.0, 1.0)
    return np.vstack([x, x + np.diag(step)])


def search(
    objective: Callable[[np.ndarray], np.ndarray],
    lower,
    upper,
    budget: SearchBudget,
    seed: int,
) -> SearchResult:
    """Maximise each joint's ``objective(x)[i]`` over the box (module docstring)."""
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or not np.all(lower < upper):
        raise ValueError(f"the search box is empty: {lower} to {upper}")
    tracker = _Tracker(objective, lower, upper)
    points = corner_biased_points(lower, upper, budget.points, seed)
    values = np.array([tracker(x) for x in points])
    for joint in range(values.shape[1]):
        for start in np.argsort(-values[:, joint], kind="stable")[: budget.starts]:
            minimize(
                lambda x, j=joint: -tracker(x)[j],
                points[start],
                method="Nelder-Mead",
                bounds=list(zip(lower, upper, strict=True)),
                options={
                    "maxfev": budget.evaluations,
                    "initial_simplex": _simplex(points[start], lower, upper),
                    "xatol": 1e-9,
                    "fatol": 1e-12,
                },
            )
    assert tracker.values is not None and tracker.arguments is not None  # points >= 1
    return SearchResult(tracker.values.copy(), tracker.arguments.copy(), tracker.evaluations)
