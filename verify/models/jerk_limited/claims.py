"""What the jerk-limited scenario and campaign support: claims about the paper's future work
(Section VI, "we did not account for jerk limits"), judged on ``joint_space_jerk.json`` and,
for the sets outside the jerk condition, on ``certificate.json``.

Each is a :class:`verify.claims.paper.Claim` (``paper`` states what the claim rests on: the paper
gives no number for jerk); ``python -m verify claims`` judges them after the paper's own.
"""

from __future__ import annotations

from controllers.scenarios.metrics import all_ran, completed_run
from verify.artifacts import registry
from verify.artifacts.scenarios import JointSpaceJerkResults
from verify.claims.paper import Claim, Evidence, Judgement, outside_condition
from verify.formatting import num

#: The largest violation, in the limit's units, counted as none (the closed-loop target).
VIOLATION_TOLERANCE = 1e-9
EXACT = "jerk_viability"
IGNORING = "viability"
CLIPPED = ("viability_jerk_clip", "viability_x2_jerk_clip", "viability_x5_jerk_clip")
FOUR = (
    "max_position_violation",
    "max_velocity_violation",
    "max_acceleration_violation",
    "max_jerk_violation",
)


def _quick(jerk: JointSpaceJerkResults) -> str:
    return " (quick run)" if jerk.quick else ""


def _exact_never_violates(e: Evidence) -> Judgement:
    jerk = e.joint_space_jerk
    if jerk is None:
        return None
    exact = jerk.completed(EXACT)
    if exact is None:
        return f"{EXACT} did not run", None
    values = {key: exact.value(key) for key in FOUR}
    runs = ", ".join(exact.runs)
    text = (
        "worst over the runs "
        + runs
        + ": "
        + ", ".join(f"{key.split('_')[1]} {num(v)}" for key, v in values.items())
        + _quick(jerk)
    )
    return text, max(values.values()) <= VIOLATION_TOLERANCE


def _ignoring_breaks_jerk(e: Evidence) -> Judgement:
    jerk = e.joint_space_jerk
    if jerk is None:
        return None
    if not all_ran(jerk.methods, [IGNORING]):
        return f"{IGNORING} did not run", None
    steps = jerk.metric(IGNORING, "steps_over_jerk_limit")
    text = (
        f"{IGNORING}: {steps} joint-steps over the jerk limit, worst by "
        f"{num(jerk.metric(IGNORING, 'max_jerk_violation'))} rad/s^3; position violation "
        f"{num(jerk.metric(IGNORING, 'max_position_violation'))} rad" + _quick(jerk)
    )
    return text, steps > 0


def _clipping_breaks_position(e: Evidence) -> Judgement:
    jerk = e.joint_space_jerk
    if jerk is None:
        return None
    ran = [name for name in CLIPPED if all_ran(jerk.methods, [name])]
    text = "; ".join(
        f"{name}: position {num(jerk.metric(name, 'max_position_violation'))} rad, jerk "
        f"{num(jerk.metric(name, 'max_jerk_violation'))} rad/s^3, "
        f"{num(jerk.metric(name, 'unsafe_commands'))} unsafe commands"
        for name in ran
    ) + _quick(jerk)
    if CLIPPED[0] not in ran:
        return text, None
    keeps_jerk = jerk.metric(CLIPPED[0], "max_jerk_violation") <= VIOLATION_TOLERANCE
    overshoots = jerk.metric(CLIPPED[0], "max_position_violation") > VIOLATION_TOLERANCE
    return text, keeps_jerk and overshoots


def _fig4_jumps_vanish(e: Evidence) -> Judgement:
    jerk = e.joint_space_jerk
    fig4 = None if jerk is None else jerk.fig4_jerk
    if fig4 is None:
        return None
    ran = {name: completed_run(fig4.methods, name) for name in fig4.methods}
    jumps = {name: None if m is None else m.acceleration_jumps for name, m in ran.items()}
    exact_run = ran.get(EXACT)
    text = (
        f"dddq_max {num(fig4.dddq_max)} rad/s^3: acceleration jumps "
        + ", ".join(f"{name} {num(count)}" for name, count in jumps.items())
        + f"; {EXACT} position violation "
        f"{num(None if exact_run is None else exact_run.max_position_violation)} rad"
    )
    exact, ignoring = jumps.get(EXACT), jumps.get(IGNORING)
    if exact is None or ignoring is None:
        return text, None
    return text, exact == 0 and ignoring > 0


def _outside_jerk_condition(e: Evidence) -> Judgement:
    if e.certificate is None:
        return None
    return outside_condition(e.certificate, "the jerk condition")


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "Sec. VI (jerk)",
        "With a jerk limit, the exact jerk-limited bounds keep every limit (position in "
        "continuous time, velocity, acceleration, jerk) from a viable start",
        f"<= {VIOLATION_TOLERANCE:g} on all four",
        registry.JOINT_SPACE_JERK.file,
        _exact_never_violates,
    ),
    Claim(
        "Sec. VI (jerk)",
        "Algorithm 3 lets the acceleration jump anywhere in its limits: on a jerk-limited "
        "robot it commands jerks beyond the limit",
        "qualitative",
        registry.JOINT_SPACE_JERK.file,
        _ignoring_breaks_jerk,
    ),
    Claim(
        "Sec. VI (jerk)",
        "Clipping Algorithm 3 to the jerk window keeps the jerk but no longer the position "
        "limits (larger dt shown beside it)",
        "qualitative",
        registry.JOINT_SPACE_JERK.file,
        _clipping_breaks_position,
    ),
    Claim(
        "Fig. 4c with a jerk limit",
        "The acceleration jumps of Fig. 4c vanish with the jerk-limited bounds",
        "qualitative",
        registry.JOINT_SPACE_JERK.file,
        _fig4_jumps_vanish,
    ),
    Claim(
        "Sec. VI (jerk)",
        "Outside the jerk condition (core.satisfies_jerk_discretization_condition) the "
        "jerk-limited closed form is not exact",
        "qualitative",
        registry.CERTIFICATE.file,
        _outside_jerk_condition,
    ),
)
