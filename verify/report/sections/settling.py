"""Settling at a limit: what the paper expected of Fig. 4c against what the runs measured.

Section V-A on Fig. 4c: "The system never reached the steady state (q_max, 0) ... this
behavior is sound, because we did not bound jerk"; its remedy, bounds computed with a larger
``dt`` (Fig. 4d), is conservative. The section draws Fig. 4's first joint and one Panda joint
at their limits (:mod:`verify.report.settling_figures`) and states, from the scenarios'
settling metrics (:class:`~controllers.scenarios.metrics.SettlingMetrics`), how each method
arrives: acceleration jumps, RMS acceleration after the first contact, time to rest and the
rest position's gap to the limit.
"""

from __future__ import annotations

from verify.artifacts import registry
from verify.artifacts.scenarios import JointSpaceJerkResults, ScenarioResults
from verify.formatting import num

from ..document import Section
from ..inputs import missing
from ..settling_figures import Panel, joint_series, settling_figure
from .context import Context

#: The Fig. 4 methods drawn and described: exact, settling, larger dt.
FIG4_METHODS = ("viability", "viability_settle", "viability_x2", "viability_x20")
#: The Panda methods: exact jerk bounds, their settling version, 2 dt, Ruckig.
PANDA_METHODS = ("jerk_viability", "jerk_viability_settle", "jerk_viability_x2", "ruckig")
#: The Panda joint drawn is the one where this method's commands after contact are largest.
PANDA_CHOICE = "jerk_viability"
#: A rest gap within this share of the range counts as at the limit (the tests' tolerance).
REST_AT_LIMIT = 1e-6

PAPER = (
    "The paper expected (Section V-A, Fig. 4c): with Algorithm 3 at the controller's dt "
    '"the system never reached the steady state (q_max, 0)", which it calls sound "because '
    'we did not bound jerk"; its remedy, bounds computed with a larger dt (Fig. 4d), is '
    "conservative."
)


def _per_joint(results: ScenarioResults, method: str, joint: int):
    """``(rms, jumps, rest time, gap, relative gap)`` of ``joint``, ``None`` if not run."""
    entry = results.completed(method)
    if entry is None:
        return None
    s = entry.value("settling").per_joint
    return (
        s.acceleration_rms_after_contact[joint],
        s.acceleration_jumps[joint],
        s.rest_time[joint],
        s.rest_gap[joint],
        s.rest_gap_relative[joint],
    )


def jumps_phrase(jumps: int) -> str:
    return f"{jumps} acceleration jump{'' if jumps == 1 else 's'}"


def gap_phrase(gap: float, relative: float) -> str:
    """Where a joint rests: ``gap`` rad inside its limit (negative: beyond it)."""
    if gap == 0.0:
        return "exactly at the limit"
    side = "inside" if gap > 0.0 else "beyond"
    return f"{num(abs(gap))} rad {side} the limit ({num(abs(relative))} of the range)"


def describe(results: ScenarioResults, method: str, joint: int, steps: int) -> str:
    """One method's arrival at the limit, in words, from its settling metrics."""
    values = _per_joint(results, method, joint)
    if values is None:
        return f"`{method}` did not run"
    rms, jumps, rest, gap, relative = values
    contact = (
        "never comes within the contact distance of a limit"
        if rms is None
        else f"RMS acceleration {num(rms)} rad/s^2 after the first contact"
    )
    at_rest = (
        "never at rest by the end of the run"
        if rest is None
        else f"at rest from {num(rest)} s, {gap_phrase(gap, relative)}"
    )
    return f"`{method}`: {jumps_phrase(jumps)} in {steps} steps, {contact}, {at_rest}"


def verdict(results: ScenarioResults, joint: int = 0) -> str:
    """The paper's expectation against the runs, in one sentence built from the metrics of
    :data:`FIG4_METHODS` (exact, settling, larger dt)."""
    exact, settle, *larger = (_per_joint(results, m, joint) for m in FIG4_METHODS)
    if exact is None or settle is None or None in larger:
        return ""
    if exact[2] is None:
        parts = ["So Algorithm 3 at dt never comes to rest, as the paper says"]
    else:
        parts = [f"So Algorithm 3 at dt comes to rest at {num(exact[2])} s, unlike the paper"]
    resting = [v for v in larger if v[2] is not None]
    if len(resting) == len(larger):
        gap = max(abs(v[4]) for v in resting)
        where = "at the limit itself" if gap <= REST_AT_LIMIT else "away from the limit"
        times = ", ".join(f"{num(v[2])} s" for v in resting)
        parts.append(
            f"the larger dt does come to rest, {where} (within {num(gap)} of the range), "
            f"after {times}"
        )
    else:
        parts.append("the larger dt does not always come to rest")
    if settle[2] is not None:
        parts.append(
            f"the settling bounds at the controller's dt rest at {num(settle[2])} s, "
            f"{gap_phrase(settle[3], settle[4])}, with {jumps_phrase(settle[1])}"
        )
    else:
        parts.append("the settling bounds do not come to rest either")
    return "; ".join(parts) + "."


def _steps(results: ScenarioResults, run: str | None = None) -> int:
    params = results.parameters
    if run is None:
        return int(params.get("n_steps", 0))
    return int(params.get("runs", {}).get(run, {}).get("n_steps", 0))


def _panda_joint(jerk: JointSpaceJerkResults) -> int:
    entry = jerk.completed(PANDA_CHOICE)
    if entry is None:
        return 0
    rms = [
        -1.0 if v is None else v for v in entry.settling.per_joint.acceleration_rms_after_contact
    ]
    return max(range(len(rms)), key=rms.__getitem__)


def _earliest_contact(results: ScenarioResults, methods, joint: int) -> float | None:
    times = []
    for method in methods:
        entry = results.completed(method)
        if entry is not None:
            times.append(entry.value("settling").per_joint.contact_time[joint])
    present = [t for t in times if t is not None]
    return min(present) if present else None


def _panel(ctx: Context, spec, results: ScenarioResults, prefix: str, methods, joint, title):
    """The column of one scenario, ``None`` without its trajectory file."""
    trajectories = ctx.inputs.trajectories(spec)
    if trajectories is None:
        return None
    series = joint_series(trajectories, prefix, methods, joint)
    limits = results.parameters["limits"]
    contact = _earliest_contact(results, methods, joint)
    return Panel(title, tuple(methods), series, limits, joint, contact)


def section(ctx: Context) -> Section:
    section = Section("Settling at a limit")
    js, jerk = ctx.inputs.joint_space, ctx.inputs.joint_space_jerk
    if js is None:
        return section.add(missing("this section", registry.JOINT_SPACE, ctx.inputs))
    measured = [describe(js, m, 0, _steps(js)) for m in FIG4_METHODS]
    text = f"{PAPER} Measured, Fig. 4's first joint: " + "; ".join(measured) + ". "
    text += verdict(js)
    spec = registry.JOINT_SPACE_TRAJECTORIES
    panels = [_panel(ctx, spec, js, "", FIG4_METHODS, 0, "Fig. 4 first joint at q_max")]
    if jerk is not None:
        joint = _panda_joint(jerk)
        names = jerk.parameters.get("joint_names") or []
        name = names[joint] if joint < len(names) else f"joint {joint}"
        panda = [describe(jerk, m, joint, _steps(jerk, "limits")) for m in PANDA_METHODS]
        text += f" The jerk-limited Panda at 1 kHz, {name} in the `limits` run: "
        text += "; ".join(panda) + "."
        spec = registry.JOINT_SPACE_JERK_TRAJECTORIES
        title = f"Panda {name} at its limit"
        panels.append(_panel(ctx, spec, jerk, "limits/", PANDA_METHODS, joint, title))
    section.add(
        text + " Contact: within 1e-6 of the joint's range of a limit (continuous time); rest: "
        "|dq| <= 1e-9 dq_max and |ddq| <= 1e-9 ddq_max from then to the end."
    )
    drawn = [p for p in panels if p is not None]
    absent = [m for p in drawn for m in p.absent]
    name = "settling.png"
    if settling_figure(drawn, ctx.fig_dir / name):
        section.add(
            *ctx.trajectory_figure(
                name,
                absent,
                "Settling",
                "Settling at the limit: position beyond the limit in mrad (continuous time; "
                "lines leaving the axis below are still approaching), velocity and held "
                "acceleration, from just before the first contact to the end of the run.",
            )
        )
    if jerk is None:
        section.add(missing("the Panda part", registry.JOINT_SPACE_JERK, ctx.inputs))
    return section
