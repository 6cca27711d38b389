"""The largest acceleration error each bounds method survives in the Fig. 4 loop.

The joint-space scenario of Fig. 4 (:func:`controllers.scenarios.joint_space.fig4_scenario`)
runs with random acceleration errors of amplitude ``E`` on every joint, piecewise constant
over :data:`PIECES` pieces of each step (:class:`controllers.simulation.AccelerationErrors`,
seeded). A method *survives* ``E`` when no run of the seeds violates a position or velocity
limit (continuous time) by more than :data:`TOLERANCE`: the rounding of the simulated
state, summed over the pieces of a step, leaves violations of a few ulps (about 4e-15 rad
for Algorithm 3 without errors), which exact arithmetic would not. The methods that take an
error model (``robust_viability``, ``tightened_viability``) are given the true ``E``; the
others do not know it (the scenario's own loop,
:meth:`~controllers.scenarios.joint_space.JointSpaceScenario.simulate`). ``E`` is scanned
upward over :data:`GRID` (fractions of ``ddq_max``) until the first failure, then bisected
between the last survivor and it; survival need not be monotone in ``E`` (a heuristic can
fail at small ``E`` and pass at a large one), so the result is the largest ``E`` up to
which *every* tested error survived.
"""

from __future__ import annotations

import time

from controllers.scenarios.joint_space import METHODS as FIG4_METHODS
from controllers.scenarios.joint_space import JointSpaceScenario, fig4_scenario
from controllers.simulation import AccelerationErrors, trajectory_metrics
from verify.artifacts.robustness import MethodSurvival, SurvivalStudy, SurvivalTrial
from verify.claims import paper as paper_claims

#: The methods compared: the Fig. 4 scenario's (the paper's baselines, Algorithm 3 with the
#: larger-dt trick; not the braking heuristic), the
#: tighten-by-E heuristic and the robust bounds.
METHODS = (
    *(m for m in FIG4_METHODS if m != "braking"),
    "tightened_viability",
    "robust_viability",
    "robust_viability_x2",
)
GRID = (0.0, 0.01, 0.02, 0.05, 0.10, 0.20, 0.30, 0.50, 0.90)
QUICK_GRID = (0.0, 0.05, 0.30)
SEEDS = (0, 1, 2)
QUICK_SEEDS = (0, 1)
BISECTION_STEPS = 5
QUICK_BISECTION_STEPS = 2
PIECES = 4
TOLERANCE = paper_claims.ROBUST_VIOLATION_TOLERANCE


def trial(scenario: JointSpaceScenario, method: str, fraction: float, seed: int) -> SurvivalTrial:
    """One run of ``method`` under errors ``|e| <= fraction ddq_max``."""
    errors = AccelerationErrors(fraction * scenario.limits.ddq_max, PIECES, seed)
    run = scenario.simulate(method, errors)
    metrics = trajectory_metrics(run, scenario.limits)
    position, velocity = metrics["max_position_violation"], metrics["max_velocity_violation"]
    return SurvivalTrial(fraction, seed, position, velocity, max(position, velocity) <= TOLERANCE)


def largest_survived(
    scenario: JointSpaceScenario, method: str, grid, seeds, bisection_steps: int
) -> MethodSurvival:
    """The scan and bisection of the module docstring for one method."""
    trials: list[SurvivalTrial] = []

    def survives(fraction: float) -> bool:
        for seed in seeds:  # the first failing seed decides
            trials.append(trial(scenario, method, fraction, seed))
            if not trials[-1].survived:
                return False
        return True

    survived: float | None = None
    for fraction in grid:
        if not survives(fraction):
            if survived is None:
                return MethodSurvival(None, fraction, trials)
            low, high = survived, fraction
            for _ in range(bisection_steps):
                middle = 0.5 * (low + high)
                low, high = (middle, high) if survives(middle) else (low, middle)
            return MethodSurvival(low, high, trials)
        survived = fraction
    return MethodSurvival(survived, None, trials)


def run_survival_study(
    quick: bool = False,
    methods=None,
    grid=None,
    seeds=None,
    bisection_steps: int | None = None,
) -> SurvivalStudy:
    """Every method of ``methods`` through :func:`largest_survived` (quick: fewer points,
    seeds and bisection steps, and the shorter Fig. 4 horizon)."""
    start = time.perf_counter()
    methods = tuple(methods if methods is not None else METHODS)
    grid = tuple(grid if grid is not None else (QUICK_GRID if quick else GRID))
    seeds = tuple(seeds if seeds is not None else (QUICK_SEEDS if quick else SEEDS))
    if bisection_steps is None:
        bisection_steps = QUICK_BISECTION_STEPS if quick else BISECTION_STEPS
    scenario = fig4_scenario(quick)
    results = {m: largest_survived(scenario, m, grid, seeds, bisection_steps) for m in methods}
    return SurvivalStudy(
        quick=quick,
        duration=scenario.duration,
        pieces=PIECES,
        seeds=list(seeds),
        tolerance=TOLERANCE,
        grid=list(grid),
        bisection_steps=bisection_steps,
        methods=results,
        seconds=time.perf_counter() - start,
    )


def format_survival(study: SurvivalStudy) -> str:
    """The printed table: per method, the largest ``E`` survived and the first that fails."""

    def pct(value: float | None, none: str) -> str:
        return none if value is None else f"{100 * value:.3g}%"

    lines = [
        f"largest E survived in the Fig. 4 loop ({study.duration:g} s, seeds {study.seeds}, "
        f"{study.pieces} pieces per step, violation tolerance {study.tolerance:g}, "
        f"{study.seconds:.0f} s)",
        f"{'method':<22}{'survives E/ddq_max':>20}{'fails at':>10}{'runs':>6}",
    ]
    last = study.grid[-1] if study.grid else None
    for name, m in study.methods.items():
        survived = pct(m.survived, "none (fails at 0)")
        if m.failed is None and m.survived is not None and m.survived == last:
            survived = f">= {survived}"
        lines.append(f"{name:<22}{survived:>20}{pct(m.failed, '-'):>10}{len(m.trials):>6}")
    return "\n".join(lines)
