"""The FR3 at 1 kHz: the jerk-limited scenario on a Franka Research 3 with its velocity envelope.

The runs, controller and metrics of :mod:`controllers.scenarios.joint_space_jerk` (PD (32)
with kp = 1000, kd = 2 sqrt(kp) through QP (31), the acceleration held over each 1 ms step),
on the FR3's limits with libfranka's position-dependent velocity limits
(:func:`controllers.franka_limits.fr3_limits`, docs/velocity_envelope.md): the ``limits``
run (every joint from rest 0.2 rad inside a limit toward 0.5 rad past it) and the random
runs, each :data:`DURATION` long. The methods (:data:`METHODS`):

* ``jerk_viability``: the exact jerk-limited bounds with the envelope;
* ``jerk_viability_constant_velocity``: the same bounds on the limits without the envelope
  (constant ``dq_max``);
* ``franka_limit_rate``: libfranka's ``limitRate`` for joint velocities with the
  position-dependent limits, re-implemented
  (:func:`controllers.jerk.rate_limiter.limit_rate_velocity`), toward the clipped reference;
* ``ruckig``: Ruckig toward the reference clipped into the position limits;
* ``klimits``: klimits with its soft limits on, on the held plant and its own.

Per method the jerk scenario's metrics, the velocities against the envelope
(:func:`controllers.jerk.metrics.envelope_metrics`) and the libfranka errors the robot would
raise (:data:`FRANKA_ERRORS`): a :class:`~controllers.scenarios.metrics.FR3ScenarioMetrics`.
The peers know the FR3's constant limits only (klimits and Ruckig take no position-dependent
velocity limit); ``franka_limit_rate`` knows the envelope.
"""

from __future__ import annotations

import numpy as np

from core import JointLimits

from ..franka_limits import fr3_limits
from ..jerk.admitted import SampledStates
from ..jerk.metrics import envelope_metrics
from . import joint_space_jerk as jerk
from .joint_space_jerk import JerkScenario
from .metrics import (
    EnvelopeMetrics,
    FR3ScenarioMetrics,
    JerkScenarioMetrics,
    method_lines,
    methods_from_dict,
)
from .outputs import ScenarioOutput, format_number

#: The methods, in report order (:func:`controllers.registry.jerk_method`).
METHODS = (
    "jerk_viability",
    "jerk_viability_constant_velocity",
    "franka_limit_rate",
    "ruckig",
    "klimits",
)
#: The length of each run [s] (``limits`` and the random ones).
DURATION = 3.0
JOINT_NAMES = tuple(f"fr3_joint{j}" for j in range(1, 8))
ROBOT = (
    "fr3, Franka's published limits with libfranka's position-dependent velocity limits "
    "(controllers.franka_limits.fr3_limits)"
)
#: The violation kinds, each with the ``franka::Errors`` flag (libfranka's errors.h) that a
#: command violating it raises on an external joint motion generator: the commanded position
#: past a joint limit, the commanded velocity outside the (position-dependent) velocity limits,
#: the commanded velocity changing faster than the acceleration limit ("velocity
#: discontinuity") and the commanded acceleration changing faster than the jerk limit
#: ("acceleration discontinuity").
FRANKA_ERRORS = {
    "max_position_violation": "joint_motion_generator_position_limits_violation",
    "max_envelope_violation": "joint_motion_generator_velocity_limits_violation",
    "max_acceleration_violation": "joint_motion_generator_velocity_discontinuity",
    "max_jerk_violation": "joint_motion_generator_acceleration_discontinuity",
}
#: A violation beyond this, in the limit's units, counts as one the robot reports.
VIOLATION_TOLERANCE = 1e-9
#: Positions per joint at which the envelope is stored for the report's figure.
ENVELOPE_SAMPLES = 801


def fr3_scenario(quick: bool = False) -> JerkScenario:
    """The scenario of the module docstring (``quick``: the Panda scenario's quick runs)."""
    limits = fr3_limits()
    n = round((jerk.QUICK_DURATION if quick else DURATION) / jerk.DT)
    seeds = jerk.QUICK_SEEDS if quick else jerk.SEEDS
    runs = (
        jerk.limits_run(limits, n),
        *(jerk.random_run(limits, n, jerk.DT, s) for s in seeds),
    )
    return JerkScenario(
        limits, jerk.DT, jerk.KP, jerk.KD, runs, METHODS, robot=ROBOT, joint_names=JOINT_NAMES
    )


def franka_errors(metrics: JerkScenarioMetrics, envelope: EnvelopeMetrics) -> list[str]:
    """The errors of :data:`FRANKA_ERRORS` whose violation exceeds
    :data:`VIOLATION_TOLERANCE` in ``metrics`` or ``envelope``."""
    worst = {
        "max_position_violation": metrics.max_position_violation,
        "max_envelope_violation": envelope.max_envelope_violation,
        "max_acceleration_violation": metrics.max_acceleration_violation,
        "max_jerk_violation": metrics.max_jerk_violation,
    }
    return [error for kind, error in FRANKA_ERRORS.items() if worst[kind] > VIOLATION_TOLERANCE]


def evaluate(
    scenario: JerkScenario, method: str, states: SampledStates, arrays: dict
) -> FR3ScenarioMetrics:
    """:meth:`JerkScenario.evaluate` with the envelope's metrics and the errors raised."""
    runs = scenario.simulate_all(method, arrays)
    metrics = scenario.measure(method, runs, states)
    envelope = scenario.limits.velocity_envelope
    assert envelope is not None, "the FR3 scenario's limits carry the envelope"
    measured = envelope_metrics(list(runs.values()), envelope)
    return FR3ScenarioMetrics.from_scenario(
        metrics, envelope=measured, franka_errors=franka_errors(metrics, measured)
    )


def envelope_curves(limits: JointLimits) -> dict[str, np.ndarray]:
    """The envelope on :data:`ENVELOPE_SAMPLES` positions per joint across ``[q_lower,
    q_upper]``: ``envelope/q``, ``envelope/upper``, ``envelope/lower``, each ``(samples, n)``."""
    envelope = limits.velocity_envelope
    assert envelope is not None
    q = np.linspace(envelope.q_lower, envelope.q_upper, ENVELOPE_SAMPLES)
    return {
        "envelope/q": q,
        "envelope/upper": envelope.upper(q),
        "envelope/lower": envelope.lower(q),
    }


def run(quick: bool = False) -> ScenarioOutput:
    """Run every method of the FR3 scenario; a method that raises is recorded with its error
    (and ``ok`` becomes false). The trajectories of the ``limits`` run and the envelope's
    curves (:func:`envelope_curves`) go into the arrays."""
    scenario = fr3_scenario(quick)
    summary, arrays = jerk.evaluate_methods(scenario, quick, evaluate)
    arrays.update(envelope_curves(scenario.limits))
    envelope = scenario.limits.velocity_envelope
    assert envelope is not None
    summary = {
        "ok": summary.pop("ok"),
        "scenario": "joint-space acceleration control of an FR3 at 1 kHz with its velocity "
        "envelope",
        **summary,
        "velocity_envelope": envelope.as_dict(),
        "franka_errors": dict(FRANKA_ERRORS),
        "violation_tolerance": VIOLATION_TOLERANCE,
    }
    return ScenarioOutput(summary, arrays)


def format_summary(summary: dict) -> str:
    """A compact table: one row per method, the errors each would raise, klimits' own plant."""
    header = (
        f"{'method':<34}{'pos viol':>10}{'env viol':>10}{'env steps':>10}{'acc viol':>10}"
        f"{'jerk viol':>11}{'jerk steps':>11}{'unsafe cmds':>12}{'impact':>10}{'track':>8}"
        f"{'ms':>7}{'bounds ms':>10}"
    )
    kind = "quick" if summary["quick"] else "full"
    methods = methods_from_dict(summary["methods"], FR3ScenarioMetrics)
    lines = [f"FR3 with its velocity envelope, joint space ({kind})", header]
    lines += method_lines(
        methods,
        34,
        lambda m: (
            f"{m.max_position_violation:>10.3g}{m.envelope.max_envelope_violation:>10.3g}"
            f"{m.envelope.steps_outside_envelope:>10d}{m.max_acceleration_violation:>10.3g}"
            f"{m.max_jerk_violation:>11.4g}{m.steps_over_jerk_limit:>11d}"
            f"{m.unsafe_commands:>12d}{format_number(m.max_impact_velocity, '.3g'):>10}"
            f"{m.tracking_error_rms:>8.3f}{m.step_time_median_ms:>7.3f}"
            f"{format_number(m.bounds_time_median_ms, '.3f'):>10}"
        ),
    )
    lines.append("envelope violation per joint [rad/s]:")
    lines += method_lines(
        methods,
        34,
        lambda m: " ".join(f"{v:.3g}" for v in m.envelope.per_joint_envelope_violation),
    )
    lines.append(f"libfranka errors the robot would raise (violation > {VIOLATION_TOLERANCE:g}):")
    lines += method_lines(methods, 34, lambda m: ", ".join(m.franka_errors) or "none")
    lines += jerk.peer_lines(methods)
    return "\n".join(lines)
