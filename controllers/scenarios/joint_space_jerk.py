"""Joint-space control of a jerk-limited Panda at 1 kHz, and Fig. 4 with a jerk limit.

The controller of Section V-A (PD (32) through QP (31)) on the 7 joints of Franka's Panda
(example-robot-data's model, Franka's published limits including the jerk limits
``dddq_max``, dt = 1 ms, the interface's period), with each method of :data:`METHODS`
(:mod:`controllers.jerk.providers`). The acceleration is held over each step and the robot's
interface checks ``|a_k - a_{k-1}| <= dddq_max dt``. Runs, each from a jerk-viable state:

* ``limits``: as in Fig. 4, every joint starts at rest with zero acceleration
  :data:`START_MARGIN` inside one limit (the upper one for ``panda_joint1``, 3, 5, 7, the
  lower one for the others) and its reference is
  :data:`REFERENCE_OFFSET` beyond it, for :data:`DURATION`;
* ``random_<seed>``: each joint starts :data:`START_DISTANCE` inside a random one of its limits
  with a random velocity and previous acceleration (redrawn until the state is jerk viable:
  a viable start that is not at rest), and every :data:`TARGET_PERIOD` gets a new reference,
  beyond that limit by up to :data:`REFERENCE_OFFSET` with probability :data:`PAST_SHARE`,
  uniform in its range otherwise; :data:`RANDOM_DURATION`, one run per seed of :data:`SEEDS`.

Gains are the paper's (kp = 1000, kd = 2 sqrt(kp)). Every method is given the same
references; a method without a position term (the rate limiter, Ruckig) tracks them clipped
into the position limits (:attr:`JerkScenarioMetrics.reference` says which). Per method the
metrics of :mod:`controllers.jerk.metrics` over all runs and per run, the share of the exact
interval it admits (:mod:`controllers.jerk.admitted`, over :data:`ADMITTED_STATES` states),
the median time of its interval alone beside that of the whole step (bounds and QP (31)),
and for a method whose own model interpolates the acceleration linearly (klimits) the same
runs on that plant (:mod:`controllers.jerk.linear_plant`), together a
:class:`~controllers.scenarios.metrics.JerkScenarioMetrics`.

``fig4_jerk``: the Fig. 4 scenario (:mod:`controllers.scenarios.joint_space`) with a jerk
limit :data:`FIG4_JERK_MAX` on every joint, Algorithm 3 against the exact jerk-limited
bounds, counting the acceleration jumps of Fig. 4c (changes of more than half the range in one
step): per method a :class:`~controllers.scenarios.metrics.Fig4JerkMetrics`.

Every method's arrival and rest at the limits (:mod:`controllers.settling`) are measured on
the ``limits`` run, every joint (``settling``), and on the first joint of ``fig4_jerk``.

``quick``: shorter runs (:data:`QUICK_DURATION`), one random seed, fewer sampled states; the
code path is the same.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

import core
from core import JointLimits

from ..franka_limits import CONTROL_PERIOD
from ..jerk.admitted import SampledStates, admitted_share, sample_states
from ..jerk.controller import JerkJointSpaceController
from ..jerk.linear_plant import linear_plant_metrics, simulate_linear
from ..jerk.metrics import JerkRun, jerk_metrics
from ..jerk.providers import JerkMethod
from ..jerk.window import jerk_limit, with_jerk_limit
from ..panda import ARM_JOINTS, panda_arm, panda_limits
from ..registry import jerk_method
from ..settling import acceleration_jumps, trajectory_settling
from ..simulation import simulate
from . import joint_space
from .metrics import (
    Fig4JerkMetrics,
    JerkScenarioMetrics,
    MethodError,
    method_lines,
    methods_from_dict,
    methods_to_dict,
    none_failed,
)
from .outputs import ScenarioOutput, format_number, settling_lines

#: Every method of the comparison (:func:`controllers.registry.jerk_method`), in report order.
METHODS = (
    "viability",
    "viability_jerk_clip",
    "viability_x2_jerk_clip",
    "viability_x5_jerk_clip",
    "rate_limiter",
    "klimits",
    "klimits_hard_limits",
    "ruckig",
    "jerk_viability",
    "jerk_viability_x2",
    "jerk_viability_settle",
)
DT = CONTROL_PERIOD
KP = 1000.0
KD = 2.0 * math.sqrt(KP)
START_MARGIN = 0.2
REFERENCE_OFFSET = 0.5
#: Random runs: distance of the start inside its limit [rad], the share of the velocity and
#: acceleration limits the start's velocity and previous acceleration are drawn in, the
#: period of the references [s] and the share of references beyond the near limit.
START_DISTANCE = (0.05, 0.4)
START_SPEED = 0.8
START_ACCELERATION = 0.5
TARGET_PERIOD = 0.25
PAST_SHARE = 0.5
#: Draws of a random start before giving up (a joint's start is viable in most draws).
MAX_DRAWS = 100
DURATION = 1.0
RANDOM_DURATION = 1.0
QUICK_DURATION = 0.3
SEEDS = (0, 1)
QUICK_SEEDS = (0,)
ADMITTED_STATES = 2000
QUICK_ADMITTED_STATES = 200
ADMITTED_SEED = 0
#: The jerk limit of the Fig. 4 rerun [rad/s^3]: the acceleration moves at most 5 rad/s^2 per
#: 10 ms step, so a jump across half its range (12 rad/s^2) is impossible.
FIG4_JERK_MAX = 500.0
FIG4_METHODS = ("viability", "jerk_viability")
#: The run whose arrival and rest at the limits are measured (every joint is driven there).
SETTLING_RUN = "limits"
#: The trajectories stored for the report: these runs, every method.
STORED_RUNS = ("limits",)
STORED_FIELDS = ("t", "q", "dq", "ddq", "lb", "ub")


@dataclass(frozen=True)
class RunSetup:
    """Where one run starts and what it tracks: ``q0``, ``dq0``, ``ddq0`` ``(n,)`` and the
    reference of each step ``(N, n)``."""

    name: str
    q0: np.ndarray
    dq0: np.ndarray
    ddq0: np.ndarray
    references: np.ndarray


def limits_run(limits: JointLimits, n_steps: int) -> RunSetup:
    """The ``limits`` run (module docstring)."""
    upper = np.arange(limits.n_joints) % 2 == 0
    q0 = np.where(upper, limits.q_max - START_MARGIN, limits.q_min + START_MARGIN)
    q_ref = np.where(upper, limits.q_max + REFERENCE_OFFSET, limits.q_min - REFERENCE_OFFSET)
    zero = np.zeros(limits.n_joints)
    return RunSetup("limits", q0, zero, zero, np.tile(q_ref, (n_steps, 1)))


def random_run(limits: JointLimits, n_steps: int, dt: float, seed: int) -> RunSetup:
    """The ``random_<seed>`` run (module docstring)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    n = limits.n_joints
    side = rng.choice([-1.0, 1.0], n)
    near = np.where(side > 0, limits.q_max, limits.q_min)
    q0, dq0, ddq0 = np.empty(n), np.empty(n), np.empty(n)
    todo = np.ones(n, dtype=bool)
    for _ in range(MAX_DRAWS):  # draw until every joint's start is jerk viable
        if not todo.any():
            break
        k = int(todo.sum())
        q0[todo] = near[todo] - side[todo] * rng.uniform(*START_DISTANCE, k)
        dq0[todo] = rng.uniform(-1.0, 1.0, k) * START_SPEED * limits.dq_max[todo]
        ddq0[todo] = rng.uniform(limits.ddq_min[todo], limits.ddq_max[todo]) * START_ACCELERATION
        todo = ~np.asarray(core.is_jerk_viable(q0, dq0, ddq0, limits, dt))
    if todo.any():
        raise ValueError(
            f"no jerk-viable start in {MAX_DRAWS} draws for joints {np.flatnonzero(todo)}"
        )
    per_target = max(round(TARGET_PERIOD / dt), 1)
    shape = (-(-n_steps // per_target), n)
    past = near + side * rng.uniform(0.0, REFERENCE_OFFSET, shape)
    inside = rng.uniform(limits.q_min, limits.q_max, shape)
    targets = np.where(rng.uniform(size=shape) < PAST_SHARE, past, inside)
    references = np.repeat(targets, per_target, axis=0)[:n_steps]
    return RunSetup(f"random_{seed}", q0, dq0, ddq0, references)


#: The robot of :func:`panda_scenario`, as the artifact describes it.
PANDA_ROBOT = "panda (example-robot-data), Franka's published limits"


@dataclass(frozen=True)
class JerkScenario:
    """A jerk-limited scenario: limits (with ``dddq_max``), time step, gains, runs, methods,
    and the robot's description and joint names (the Panda's by default)."""

    limits: JointLimits
    dt: float
    kp: float
    kd: float
    runs: tuple[RunSetup, ...]
    methods: tuple[str, ...] = METHODS
    robot: str = PANDA_ROBOT
    joint_names: tuple[str, ...] = ARM_JOINTS

    def controller(self, method: str, setup: RunSetup) -> JerkJointSpaceController:
        """The controller of one run with ``method``'s bounds."""
        return JerkJointSpaceController(
            jerk_method(method, self.limits, self.dt),
            setup.references,
            self.kp,
            self.kd,
            setup.ddq0,
        )

    def simulate(self, method: str, setup: RunSetup) -> JerkRun:
        """One run of the controller with ``method``'s bounds, the acceleration held over
        each step."""
        controller = self.controller(method, setup)
        n_steps = setup.references.shape[0]
        trajectory = simulate(controller, setup.q0, setup.dq0, self.dt, n_steps)
        return JerkRun(
            trajectory, setup.ddq0, setup.references, np.array(controller.bounds_seconds)
        )

    def evaluate(self, method: str, states: SampledStates, arrays: dict) -> JerkScenarioMetrics:
        """Every run of ``method`` (:meth:`simulate_all`) measured (:meth:`measure`)."""
        return self.measure(method, self.simulate_all(method, arrays), states)

    def simulate_all(self, method: str, arrays: dict) -> dict[str, JerkRun]:
        """Every run of ``method`` by name; the trajectories of :data:`STORED_RUNS` go into
        ``arrays`` as ``f"{run}/{method}/{field}"``."""
        runs = {setup.name: self.simulate(method, setup) for setup in self.runs}
        for name in STORED_RUNS:
            fields = runs[name].trajectory.arrays()
            arrays.update({f"{name}/{method}/{f}": fields[f] for f in STORED_FIELDS})
        return runs

    def measure(
        self, method: str, runs: dict[str, JerkRun], states: SampledStates
    ) -> JerkScenarioMetrics:
        """``method``'s runs measured: the time step of its bounds, its metrics over all runs
        and per run, its interval against the exact one over ``states``, its settling, the
        reference it tracks, the time of its interval alone, and its runs on klimits' plant
        for a method whose model interpolates the acceleration."""
        probe = jerk_method(method, self.limits, self.dt)
        admitted = admitted_share(probe, states)
        settled = runs[SETTLING_RUN]
        joints = range(self.limits.n_joints)
        bounds_time = np.concatenate([run.bounds_time for run in runs.values()])
        linear = None
        if probe.interpolates_acceleration:
            linear_runs = [
                simulate_linear(
                    self.controller(method, s), s.q0, s.dq0, s.ddq0, s.references, self.dt
                )
                for s in self.runs
            ]
            linear = linear_plant_metrics(linear_runs, self.limits)
        return JerkScenarioMetrics.extend(
            jerk_metrics(list(runs.values()), self.limits),
            bounds_dt=probe.bounds_dt,
            admitted_share=None if admitted is None else admitted.admitted_share,
            unsafe_share=None if admitted is None else admitted.unsafe_share,
            admitted=admitted,
            runs={name: jerk_metrics([run], self.limits) for name, run in runs.items()},
            settling=trajectory_settling(settled.trajectory, self.limits, joints, settled.ddq0),
            reference=reference_given(probe),
            bounds_time_median_ms=(
                1e3 * float(np.median(bounds_time)) if bounds_time.size else None
            ),
            linear_plant=linear,
        )

    def parameters(self) -> dict:
        """JSON-ready description of the configuration."""
        return {
            "robot": self.robot,
            "joint_names": list(self.joint_names),
            "dt": self.dt,
            "kp": self.kp,
            "kd": self.kd,
            "limits": _limits_json(self.limits),
            "runs": {
                s.name: {"n_steps": int(s.references.shape[0]), "q0": s.q0.tolist()}
                for s in self.runs
            },
            "methods": list(self.methods),
        }


#: What a method tracks (:attr:`JerkScenarioMetrics.reference`), by whether it has a
#: position term.
REFERENCE_AS_GIVEN = "as given"
REFERENCE_CLIPPED = "clipped into the position limits (no position term)"


def reference_given(method: JerkMethod) -> str:
    """What ``method`` is given to track (:attr:`~JerkMethod.position_term`)."""
    return REFERENCE_AS_GIVEN if method.position_term else REFERENCE_CLIPPED


def _limits_json(limits: JointLimits) -> dict[str, list[float]]:
    return {**limits.as_dict(), "dddq_max": jerk_limit(limits).tolist()}


def panda_scenario(quick: bool = False) -> JerkScenario:
    """The Panda scenario of the module docstring."""
    limits = panda_limits(panda_arm())
    n_limits = round((QUICK_DURATION if quick else DURATION) / DT)
    n_random = round((QUICK_DURATION if quick else RANDOM_DURATION) / DT)
    seeds = QUICK_SEEDS if quick else SEEDS
    runs = (limits_run(limits, n_limits), *(random_run(limits, n_random, DT, s) for s in seeds))
    return JerkScenario(limits, DT, KP, KD, runs)


def fig4_jerk(quick: bool, arrays: dict) -> dict:
    """Fig. 4 with :data:`FIG4_JERK_MAX`: per method its metrics and acceleration jumps; the
    trajectories go into ``arrays`` as ``f"fig4_jerk/{method}/{field}"``."""
    base = joint_space.fig4_scenario(quick)
    limits = with_jerk_limit(base.limits, FIG4_JERK_MAX)
    scenario = JerkScenario(
        limits,
        base.dt,
        base.kp,
        base.kd,
        (
            RunSetup(
                "fig4_jerk",
                base.q0,
                np.asarray(base.dq0, dtype=float),
                np.zeros(limits.n_joints),
                np.tile(base.q_ref, (base.n_steps, 1)),
            ),
        ),
        FIG4_METHODS,
    )
    methods: dict[str, Fig4JerkMetrics] = {}
    for method in FIG4_METHODS:
        run = scenario.simulate(method, scenario.runs[0])
        fields = run.trajectory.arrays()
        arrays.update({f"fig4_jerk/{method}/{f}": fields[f] for f in STORED_FIELDS})
        jumps = acceleration_jumps(run.trajectory.ddq, limits, run.ddq0)
        methods[method] = Fig4JerkMetrics.extend(
            jerk_metrics([run], limits),
            acceleration_jumps=int(jumps.sum()),
            settling=trajectory_settling(run.trajectory, limits, [0], run.ddq0),
        )
    return {
        "dddq_max": FIG4_JERK_MAX,
        "dt": base.dt,
        "limits": _limits_json(limits),
        "methods": methods_to_dict(methods),
    }


def run(quick: bool = False) -> ScenarioOutput:
    """Run every method of the Panda scenario and the Fig. 4 rerun.

    A method that raises is recorded with its error (and ``ok`` becomes false); the others
    still run.
    """
    scenario = panda_scenario(quick)
    summary, arrays = evaluate_methods(scenario, quick, JerkScenario.evaluate)
    fig4 = fig4_jerk(quick, arrays)
    summary = {
        "ok": summary.pop("ok"),
        "scenario": "joint-space acceleration control of a jerk-limited Panda at 1 kHz",
        **summary,
        "fig4_jerk": fig4,
    }
    return ScenarioOutput(summary, arrays)


def evaluate_methods(
    scenario: JerkScenario,
    quick: bool,
    evaluate: Callable[[JerkScenario, str, SampledStates, dict], JerkScenarioMetrics],
) -> tuple[dict, dict[str, np.ndarray]]:
    """Every method of ``scenario`` through ``evaluate`` (:meth:`JerkScenario.evaluate` or
    an extension of it) over the sampled states of ``quick``: the summary's ``ok``,
    ``quick``, ``methods`` and ``parameters``, and the stored trajectories.

    A method that raises is recorded with its error (and ``ok`` becomes false); the others
    still run.
    """
    count = QUICK_ADMITTED_STATES if quick else ADMITTED_STATES
    states = sample_states(scenario.limits, scenario.dt, count, ADMITTED_SEED)
    methods: dict[str, JerkScenarioMetrics | MethodError] = {}
    arrays: dict[str, np.ndarray] = {}
    for method in scenario.methods:
        try:
            methods[method] = evaluate(scenario, method, states, arrays)
        except Exception as error:  # recorded in the summary, not hidden: ok becomes false
            methods[method] = MethodError.from_exception(error)
    summary = {
        "ok": none_failed(methods),
        "quick": quick,
        "methods": methods_to_dict(methods),
        "parameters": {**scenario.parameters(), "admitted_states": count},
    }
    return summary, arrays


def format_summary(summary: dict) -> str:
    """A compact table: one row per method, then the Fig. 4 rerun."""
    header = (
        f"{'method':<24}{'pos viol':>10}{'vel viol':>10}{'acc viol':>10}{'jerk viol':>11}"
        f"{'jerk steps':>11}{'unsafe cmds':>12}{'impact':>10}{'track':>8}{'admitted':>9}"
        f"{'unsafe':>8}{'ms':>7}{'bounds ms':>10}"
    )
    lines = [f"Jerk-limited Panda, joint space ({'quick' if summary['quick'] else 'full'})", header]
    lines += method_lines(
        methods_from_dict(summary["methods"], JerkScenarioMetrics),
        24,
        lambda m: (
            f"{m.max_position_violation:>10.3g}{m.max_velocity_violation:>10.3g}"
            f"{m.max_acceleration_violation:>10.3g}{m.max_jerk_violation:>11.4g}"
            f"{m.steps_over_jerk_limit:>11d}{m.unsafe_commands:>12d}"
            f"{format_number(m.max_impact_velocity, '.3g'):>10}"
            f"{m.tracking_error_rms:>8.3f}{format_number(m.admitted_share, '.3f'):>9}"
            f"{format_number(m.unsafe_share, '.3f'):>8}{m.step_time_median_ms:>7.3f}"
            f"{format_number(m.bounds_time_median_ms, '.3f'):>10}"
        ),
    )
    lines += peer_lines(methods_from_dict(summary["methods"], JerkScenarioMetrics))
    lines += settling_lines(
        methods_from_dict(summary["methods"], JerkScenarioMetrics), 24, "limits run"
    )
    fig4 = summary["fig4_jerk"]
    lines.append(f"Fig. 4 with dddq_max = {fig4['dddq_max']:g} rad/s^3 (dt {fig4['dt']:g} s)")
    lines += method_lines(
        methods_from_dict(fig4["methods"], Fig4JerkMetrics),
        24,
        lambda f: (
            f"pos viol {f.max_position_violation:.3g}, jerk viol "
            f"{f.max_jerk_violation:.4g}, acceleration jumps {f.acceleration_jumps}"
        ),
    )
    lines += settling_lines(methods_from_dict(fig4["methods"], Fig4JerkMetrics), 24, "first joint")
    return "\n".join(lines)


def peer_lines(methods: Mapping[str, JerkScenarioMetrics | MethodError]) -> list[str]:
    """The methods given the clipped reference, and the klimits methods on their own plant."""
    completed = {n: m for n, m in methods.items() if isinstance(m, JerkScenarioMetrics)}
    clipped = [n for n, m in completed.items() if m.reference != REFERENCE_AS_GIVEN]
    lines = [f"reference clipped into the position limits: {', '.join(clipped) or 'none'}"]
    linear = {n: m.linear_plant for n, m in completed.items() if m.linear_plant is not None}
    if linear:
        lines.append("klimits' own plant, the acceleration linear within a step:")
        lines += method_lines(
            linear,
            24,
            lambda p: (
                f"pos viol {p.max_position_violation:.3g}, vel viol "
                f"{p.max_velocity_violation:.3g}, acc viol {p.max_acceleration_violation:.3g}, "
                f"jerk viol {p.max_jerk_violation:.4g}, jerk steps {p.steps_over_jerk_limit}, "
                f"track {p.tracking_error_rms:.3f}"
            ),
        )
    return lines
