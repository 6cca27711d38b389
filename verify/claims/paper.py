"""The paper in one place: its reference parameters, its claims, and the rule judging each.

A. Del Prete, "Joint Position and Velocity Bounds in Discrete-Time Acceleration/Torque
Control of Robot Manipulators", IEEE RA-L 2018. Section, figure and equation numbers are the
paper's. Each :class:`Claim` states where the paper makes it, what it says and its number
(when it gives one); its ``judge`` reads the artifacts of a run (:class:`Evidence`) and
returns this project's measurement and a verdict. ``python -m verify claims`` applies every
judge and writes ``claims.json``; the report only shows it.

Verdicts: ``reproduced``, ``not reproduced``, ``partly ...``, a qualified string such as
``reproduced within one ulp``, ``not measured`` when an artifact it needs is absent, or
:data:`verify.formatting.UNDECIDED` (``not enough evidence``) when a certificate's verdict
rests on fewer compared states than it needs (:data:`verify.artifacts.certificate.MIN_COMPARED`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from controllers.scenarios.metrics import MethodError, TaskSpaceMetrics, all_ran, completed_run
from verify.artifacts import registry
from verify.artifacts.bench import BenchResults
from verify.artifacts.certificate import MIN_COMPARED, Certificate
from verify.artifacts.claims import ClaimVerdict
from verify.artifacts.regions import StateSpace
from verify.artifacts.scenarios import (
    JointSpaceJerkResults,
    JointSpaceResults,
    ScenarioResults,
    TaskSpaceResults,
)
from verify.formatting import UNDECIDED, num, verdict
from verify.sets.definition import ParameterSet

# -- reference parameters --------------------------------------------------------------------

#: Fig. 1: q_max = -q_min = 1 rad, dq_max = 5 rad/s, ddq_max = 15 rad/s^2. The figure has no
#: time step; the paper's control step of Section V, 0.01 s, is used where one is needed.
FIG1 = ParameterSet("fig1", q_min=-1.0, q_max=1.0, dq_max=5.0, ddq_max=15.0, dt=0.01)
#: Fig. 3, as printed.
FIG3 = ParameterSet("fig3", q_min=-0.5, q_max=0.5, dq_max=2.0, ddq_max=10.0, dt=0.1)
#: Fig. 4, first Baxter joint: the paper gives q_max = 2 rad; q_min = -2 rad is the
#: symmetric choice (the lower limit is never approached in that scenario).
FIG4 = ParameterSet("fig4", q_min=-2.0, q_max=2.0, dq_max=2.0, ddq_max=12.0, dt=0.01)
#: Fig. 4: the larger time steps of the bounds, in multiples of dt.
FIG4_DT_MULTIPLES = (2, 5, 20)
#: Section V-B: the elbow's speed when it reaches its lower limit [rad/s].
FIG5_IMPACT_VELOCITY = {"naive_x2": 1.4, "naive_x20": 0.3, "viability_x2": 0.0}
#: Section V-B: Algorithm 4 with N = 1e6 samples took about 5 minutes.
ALGORITHM4_SAMPLES = 1_000_000
ALGORITHM4_SECONDS = 300.0

#: Elbow speed [rad/s] below which it "reaches its lower bound with zero velocity": the scale
#: of the QP solver's tolerance (an exact arrival at rest measures about 1e-9 rad/s).
AT_REST_SPEED = 1e-6
#: A number of the paper counts as reproduced within this relative difference.
NUMBER_TOLERANCE = 0.25
#: "Suitable for high-frequency control": the budget of a 1 kHz loop [s].
CONTROL_PERIOD = 1e-3

#: Robust bounds (the paper's future work, Section VI): the largest violation counted as none
#: with the torque held (the QP solver's tolerance scale, in the units of the limit), the
#: elbow speed counted as no impact [rad/s], and how much farther from its target than the
#: nominal Algorithm 3 the end effector may end (relative).
ROBUST_VIOLATION_TOLERANCE = 1e-9
ROBUST_IMPACT_SPEED = 0.01
ROBUST_EE_ERROR_RATIO = 1.1

NAIVE_LARGER = tuple(f"naive_x{m}" for m in FIG4_DT_MULTIPLES)
VIABILITY_ALL = ("viability", *(f"viability_x{m}" for m in FIG4_DT_MULTIPLES))
VIOLATIONS = ("max_position_violation", "max_velocity_violation", "max_acceleration_violation")


# -- what the judges read --------------------------------------------------------------------


@dataclass
class Evidence:
    """The artifacts of one run (``None`` where absent), the Fig. 3 region shares and the
    Fig. 1 curves."""

    certificate: Certificate | None = None
    joint_space: JointSpaceResults | None = None
    task_space: TaskSpaceResults | None = None
    benchmarks: BenchResults | None = None
    joint_space_trajectories: dict[str, np.ndarray] | None = None
    joint_space_jerk: JointSpaceJerkResults | None = None
    fig3_shares: dict[str, float] = field(default_factory=dict)
    state_space: StateSpace | None = None


#: What a judge returns: this project's measurement and the verdict (bool, text or None),
#: or ``None`` when the artifact the claim needs is absent.
Judgement = tuple[str, bool | str | None] | None


@dataclass(frozen=True)
class Claim:
    """A claim of the paper and the rule that judges it."""

    where: str
    statement: str
    paper: str
    needs: str
    judge: Callable[[Evidence], Judgement]

    def verdict(self, evidence: Evidence) -> ClaimVerdict:
        judged = self.judge(evidence)
        if judged is None:
            return ClaimVerdict(
                self.where, self.statement, self.paper, f"{self.needs} absent", verdict(None)
            )
        ours, result = judged
        return ClaimVerdict(self.where, self.statement, self.paper, ours, verdict(result))


# -- exactness (Sections I, III) -------------------------------------------------------------


def _exact(e: Evidence) -> Judgement:
    cert = e.certificate
    if cert is None:
        return None
    parts = []
    for name, o in cert.oracles.items():
        errors = [x for x in (o.max_abs_err_lb, o.max_abs_err_ub) if x is not None]
        parts.append(
            f"{name}: max err {num(max(errors) if errors else None)} rad/s^2 (tol "
            f"{num(o.tolerance)}), {o.out_of_tolerance} of {o.n_compared} compared states out "
            f"of tolerance, {o.failures} failures (solver failures or feasibility disagreements)"
        )
    text = (
        f"certified {str(cert.certified).lower()} on {len(cert.scope.certified_sets)} sets "
        "satisfying their condition ((11), the robust or the jerk condition): " + "; ".join(parts)
    )
    scope = [d for d in cert.details if d.condition_11]
    thin = [d for d in scope if not d.enough_evidence]
    if cert.certified or not thin or not all(d.agrees for d in scope):
        return text, cert.certified
    # Everything compared agrees, but some pairs compared too few states to pass.
    return (
        text + f"; {len(thin)} (set, oracle) pairs with fewer than {MIN_COMPARED} compared states",
        UNDECIDED,
    )


def outside_condition(certificate: Certificate, condition: str) -> Judgement:
    """The sets outside ``condition`` (a :attr:`ParameterSetVerdict.condition`): reproduced
    when the closed form is not exact on every one of them, not reproduced when it is exact on
    one on enough compared states, :data:`UNDECIDED` when it is exact on one on too few."""
    outside = [
        p
        for p in certificate.parameter_sets
        if p.outside_11 is not None and p.condition == condition
    ]
    if not outside:
        return f"no parameter set of the campaign violates {condition}", None
    text = "; ".join(
        f"{p.name}: exact {str(p.exact).lower()} on {p.exact_support} compared states, ub "
        f"excess {num(p.outside_11.ub_excess if p.outside_11 else None)} rad/s^2, "
        f"{num(p.outside_11.no_horizon_can_save if p.outside_11 else None)} states in the "
        "closed form's kernel without a feasible future"
        for p in outside
    )
    if any(p.exact and p.decided for p in outside):
        return text, False
    return text, True if all(p.decided for p in outside) else UNDECIDED


def _outside_11(e: Evidence) -> Judgement:
    if e.certificate is None:
        return None
    return outside_condition(e.certificate, "(11)")


def _condition_11_typical(e: Evidence) -> Judgement:
    if e.certificate is None:
        return None
    baxter = [p for p in e.certificate.parameter_sets if p.name.startswith("baxter")]
    if not baxter:
        return "no Baxter parameter set in the campaign", None
    ok = sum(p.condition_11 for p in baxter)
    return (
        f"{ok} of {len(baxter)} Baxter joint sets (dt 0.01 s and 0.02 s, ddq_max 12 rad/s^2) "
        "satisfy (11)",
        ok == len(baxter),
    )


def _fig3_regions(e: Evidence) -> Judgement:
    if not e.fig3_shares:
        return None
    active = {k: v for k, v in e.fig3_shares.items() if k[0] in "2345"}
    return (
        ", ".join(f"{k} {100 * v:.1f} %" for k, v in active.items()) + " of the grid",
        all(v > 0 for v in active.values()) and len(active) == 4,
    )


# -- Fig. 4: joint space (Section V-A) -------------------------------------------------------


def _quick(results: ScenarioResults | None) -> str:
    return " (quick run)" if results is not None and results.quick else ""


def _naive_violates(e: Evidence) -> Judgement:
    js = e.joint_space
    if js is None:
        return None
    violation = js.metric("naive", "max_position_violation")
    return (
        f"max position violation {num(violation)} rad, impact "
        f"{num(js.metric('naive', 'impact_velocity'))} rad/s",
        None if not all_ran(js.methods, ("naive",)) else violation > 0.0,
    )


def _larger_dt_still_violates(e: Evidence) -> Judgement:
    js = e.joint_space
    if js is None:
        return None
    text = "; ".join(
        f"{n}: impact {num(js.metric(n, 'impact_velocity'))} rad/s, violation "
        f"{num(js.metric(n, 'max_position_violation'))} rad"
        for n in NAIVE_LARGER
    )
    if not all_ran(js.methods, ("naive", *NAIVE_LARGER)):
        return text, None
    naive = js.metric("naive", "impact_velocity") or 0.0
    return text, all(
        js.metric(n, "max_position_violation") > 0.0
        and 0.0 < (js.metric(n, "impact_velocity") or 0.0) < naive
        for n in NAIVE_LARGER
    )


def _viability_never_violates(e: Evidence) -> Judgement:
    js = e.joint_space
    if js is None:
        return None
    ran = [n for n in VIABILITY_ALL if all_ran(js.methods, (n,))]
    shown = [
        max(js.metric(n, k) or 0.0 for k in ("max_position_violation", "max_velocity_violation"))
        for n in ran
    ]
    text = (
        f"largest violation over the four variants {num(max(shown) if shown else None)} "
        "(continuous time; one ulp of 2 rad is 4.4e-16)"
    )
    if len(ran) < len(VIABILITY_ALL):
        return text, None
    worst = max(max(js.metric(n, k) or 0.0 for k in VIOLATIONS) for n in ran)
    if worst == 0.0:
        return text, True
    # Rounding of the simulated state can push a joint braking along the boundary of the
    # viability kernel one ulp past it, which exact arithmetic would not.
    return text, "reproduced within one ulp" if worst <= np.spacing(FIG4.q_max) else False


def oscillation(trajectories: dict | None, method: str, q_max: float, joint: int = 0):
    """Sign changes of dq after the joint first comes within 1 mrad of ``q_max``, and the
    steps it spends at rest there (``|q - q_max|`` and ``|dq|`` below 1e-6)."""
    if not trajectories or f"{method}/q" not in trajectories:
        return None
    q = trajectories[f"{method}/q"][:, joint]
    dq = trajectories[f"{method}/dq"][:, joint]
    reached = np.flatnonzero(q >= q_max - 1e-3)
    if reached.size == 0:
        return {"reached": False, "sign_changes": 0, "at_rest": 0}
    after = dq[reached[0] :]
    signs = np.sign(after[np.abs(after) > 1e-9])
    at_rest = np.count_nonzero((np.abs(q - q_max) < 1e-6) & (np.abs(dq) < 1e-6))
    return {
        "reached": True,
        "sign_changes": int(np.count_nonzero(np.diff(signs) != 0)),
        "at_rest": int(at_rest),
    }


def _never_at_rest(e: Evidence) -> Judgement:
    js = e.joint_space
    if js is None:
        return None
    osc = oscillation(e.joint_space_trajectories, "viability", js.parameters["limits"]["q_max"][0])
    if osc is None:
        return None
    return (
        f"after reaching q_max: {osc['sign_changes']} sign changes of dq, "
        f"{osc['at_rest']} steps at rest at q_max",
        osc["reached"] and osc["sign_changes"] > 0 and osc["at_rest"] == 0,
    )


def _larger_dt_smooths(e: Evidence) -> Judgement:
    js = e.joint_space
    if js is None:
        return None
    jumps = {n: js.metric(n, "acceleration_jumps") for n in VIABILITY_ALL}
    text = "acceleration jumps (> half the range in one step): " + ", ".join(
        f"{n} {num(v)}" for n, v in jumps.items()
    )
    text += " (quick run: shorter horizon)" if js.quick else ""
    if not all_ran(js.methods, VIABILITY_ALL):
        return text, None
    return text, all(jumps[n] < jumps["viability"] for n in VIABILITY_ALL[1:])


# -- Fig. 5: task space (Section V-B) --------------------------------------------------------


def fig5_rules(methods: Mapping[str, TaskSpaceMetrics | MethodError]) -> dict[str, bool | None]:
    """The three statements of Fig. 5 on one set of results (``None``: a method is missing)."""
    fast_run, slow_run, rest_run = (completed_run(methods, n) for n in FIG5_IMPACT_VELOCITY)
    if fast_run is None or slow_run is None or rest_run is None:
        return dict.fromkeys(("naive_x2_impacts", "naive_x20_lower_impact", "viability_x2_at_rest"))
    fast, slow = fast_run.elbow_impact_velocity, slow_run.elbow_impact_velocity
    rest = rest_run.elbow_impact_velocity
    return {
        "naive_x2_impacts": bool(fast and fast_run.max_position_violation > 0.0),
        "naive_x20_lower_impact": bool(fast and slow and 0.0 < slow < fast),
        "viability_x2_at_rest": (rest or 0.0) <= AT_REST_SPEED
        and rest_run.max_position_violation == 0.0,
    }


def _fig5(rule: str, method: str, number: bool) -> Callable[[Evidence], Judgement]:
    """The judge of one Fig. 5 statement: both holds (torque, acceleration) must agree."""

    def judge(e: Evidence) -> Judgement:
        ts = e.task_space
        if ts is None:
            return None
        held = ts.acceleration_hold.methods if ts.acceleration_hold else {}
        torque_value = ts.metric(method, "elbow_impact_velocity")
        ours = f"{num(torque_value)} rad/s (torque held over the step)"
        values = [torque_value]
        if method in held:
            held_run = completed_run(held, method)
            values.append(None if held_run is None else held_run.elbow_impact_velocity)
            ours += f"; {num(values[-1])} rad/s (acceleration held, Section IV)"
        if method == "viability_x2":
            violation = ts.metric(method, "max_position_violation")
            ours += f"; max position violation {num(violation)} rad"
        ours += _quick(ts)
        a = fig5_rules(ts.methods)[rule]
        b = fig5_rules(held)[rule] if held else a
        if a is not None and b is not None and a != b:
            return ours, "partly (acceleration held only)" if b else "partly (torque held only)"
        paper = FIG5_IMPACT_VELOCITY[method]
        measured = [v for v in values if v is not None]
        far = all(abs(v - paper) > NUMBER_TOLERANCE * paper for v in measured)
        if a and number and measured and far:
            return ours, "reproduced qualitatively (the number differs)"
        return ours, a

    return judge


def _pose_reached(e: Evidence) -> Judgement:
    ts = e.task_space
    if ts is None:
        return None
    errors = {n: ts.metric(n, "final_ee_error") for n in FIG5_IMPACT_VELOCITY}
    return (
        "final pose error norm(log(H^-1 H_d)): "
        + ", ".join(f"{n} {num(v)}" for n, v in errors.items())
        + " (this project's target is deliberately beyond the elbow limit)"
        + _quick(ts),
        "not comparable",
    )


# -- robust bounds (Section VI, future work) -------------------------------------------------


def _fig4_with_errors(e: Evidence) -> Judgement:
    js = e.joint_space
    run = js.acceleration_errors if js is not None else None
    if run is None:
        return None
    methods = run.methods
    nominal = [n for n in methods if not n.startswith("robust")]
    robust = [n for n in methods if n.startswith("robust")]

    ran = {n: m for n in methods if (m := completed_run(methods, n)) is not None}

    def worst(name: str) -> float:
        return max(ran[name].value(k) or 0.0 for k in VIOLATIONS[:2])

    text = (
        f"|e| <= {num(run.bound[0])} rad/s^2 ({run.pieces} random pieces per step): "
        + ", ".join(f"{n} max violation {num(worst(n))}" for n in ran)
        + _quick(js)
    )
    if not nominal or not robust or len(ran) < len(methods):
        return text, None
    return text, worst("viability") > 0.0 and all(worst(n) == 0.0 for n in robust)


def _fig5_robust(e: Evidence) -> Judgement:
    ts = e.task_space
    if ts is None:
        return None
    robust = ts.robust_methods()
    if not robust:
        return "no robust method in the run", None
    parts: list[str] = []
    verdicts: list[bool | None] = []
    nominal = [ts.metric(n, "final_ee_error") for n in ("viability_x2", "viability")]
    reference = None if None in nominal else max(nominal)
    for name in robust:
        m = ts.methods[name]
        if isinstance(m, MethodError):
            parts.append(f"{name}: {m.error}")
            verdicts.append(None)
            continue
        violation = max(m.max_position_violation, m.max_velocity_violation)
        measured_impact = m.elbow_impact_velocity
        impact = measured_impact or 0.0
        ee = m.final_ee_error
        contact = (
            "the elbow never reaches its limit"
            if measured_impact is None
            else f"elbow impact {num(measured_impact)} rad/s"
        )
        parts.append(
            f"{name}: max violation {num(violation)}, {contact}, final pose error {num(ee)}"
        )
        if reference is None:  # nothing to compare the end effector with
            verdicts.append(None)
            continue
        verdicts.append(
            violation <= ROBUST_VIOLATION_TOLERANCE
            and impact <= ROBUST_IMPACT_SPEED
            and ee <= ROBUST_EE_ERROR_RATIO * reference
        )
    text = "; ".join(parts) + (
        f" (the larger final pose error of viability_x2 and viability: {num(reference)})"
    )
    return text + _quick(ts), None if None in verdicts else all(verdicts)


# -- Algorithm 4 and efficiency --------------------------------------------------------------


def _algorithm4_time(e: Evidence) -> Judgement:
    parts, per_million = [], []
    used = e.task_space.algorithm4.get("used") if e.task_space else None
    if used is not None and used.samples:
        scaled = used.seconds * ALGORITHM4_SAMPLES / used.samples
        cached = " (read from cache: time of the original run)" if used.from_cache else ""
        parts.append(
            f"task-space scenario: {used.samples:,} samples in {used.seconds:.3g} s on "
            f"{used.workers} worker(s){cached}, i.e. {scaled:.3g} s per 1e6"
        )
        per_million.append(scaled)
    per_item = e.benchmarks.entry("torque_bounds", "seconds_per_item") if e.benchmarks else None
    if per_item is not None:
        assert e.benchmarks is not None
        scaled = e.benchmarks.entry("torque_bounds", "seconds_per_million") or per_item * 1e6
        parts.append(f"bench: {per_item * 1e6:.3g} us per sample, {scaled:.3g} s per 1e6")
        per_million.append(scaled)
    if not parts:
        return None
    best = min(per_million)
    result = f"faster ({ALGORITHM4_SECONDS / best:.0f}x)" if best < ALGORITHM4_SECONDS else "slower"
    return "; ".join(parts), result


def _efficient(e: Evidence) -> Judgement:
    bench = e.benchmarks
    if bench is None:
        return None
    single = bench.entry("core_single_call", "seconds_per_item")
    batch = bench.entry("core_batch", "seconds_per_item")
    step = bench.entry("controller_step", "seconds_per_item")
    share = bench.entry("controller_step", "bounds_share")
    parts = []
    if single is not None:
        parts.append(
            f"one 7-joint call {single * 1e6:.3g} us ({100 * single / CONTROL_PERIOD:.2g} % "
            "of a 1 kHz period)"
        )
    if batch is not None:
        parts.append(f"batched {batch * 1e9:.3g} ns per joint-state")
    if step is not None:
        if share is None:
            note = ""
        elif share < 0.01:
            note = ", the bounds' share of it below the timing noise"
        else:
            note = f", the bounds {100 * share:.2g} % of it"
        parts.append(f"a whole QP step {step * 1e3:.3g} ms{note}")
    return (
        "; ".join(parts) or "no timing recorded",
        None if single is None else single < 0.1 * CONTROL_PERIOD,
    )


def _figure_1(e: Evidence) -> Judgement:
    """[6] as reconstructed (:func:`verify.studies.regions.decre_velocity_limit`) against the
    viability boundary (8) capped by the velocity limit: how far below it lies, and the
    steepest change between two neighbouring points of the curve (a jump would show as a
    slope far above ``1 / dt``, the steepest a ramp's bound can change)."""
    data = e.state_space
    curve = (
        None if data is None else next((h for h in data.heuristics if h.method == "decre"), None)
    )
    if data is None or curve is None:
        return None
    q = np.asarray(data.q)
    upper = np.asarray(curve.velocity.upper)
    gap = np.minimum(data.viability.upper, data.joint.dq_max) - upper
    slope = np.max(np.abs(np.diff(upper)) / np.diff(q))
    conservative = bool(np.all(gap >= -1e-12))
    return (
        f"[6] reconstructed (velocity held over each step of {curve.step:g} s): "
        f"{'below' if conservative else 'not everywhere below'} (8) by up to "
        f"{np.max(gap):.3g} rad/s, so conservative for acceleration control; continuous "
        f"(steepest slope {slope:.3g} 1/s against 1/dt = {1 / curve.step:.3g}), so the "
        "discontinuity the paper draws is not reproduced by the description it gives. "
        "[5] is not reconstructed: the paper describes it only as less conservative than "
        "[6] and continuous, not precisely enough to draw",
        "partly (conservative; no discontinuity)" if conservative else False,
    )


# -- the claims ------------------------------------------------------------------------------

CERT, JS, TS = (
    spec.file for spec in (registry.CERTIFICATE, registry.JOINT_SPACE, registry.TASK_SPACE)
)

#: Every claim of the paper that this project checks, in the report's order.
CLAIMS: tuple[Claim, ...] = (
    Claim(
        "Fig. 1",
        "the bounds of [5] (Rubrecht) and [6] (Decre) are conservative; [6] is discontinuous",
        "qualitative",
        "regions.json",
        _figure_1,
    ),
    Claim(
        "I, III-F",
        "Algorithm 3 is exact (not conservative): it solves (4) when (11) holds",
        "exact",
        CERT,
        _exact,
    ),
    Claim(
        "III-A2",
        "when (11) does not hold, V differs from Vc (and Algorithm 3 is not exact)",
        "V != Vc",
        CERT,
        _outside_11,
    ),
    Claim(
        "III-A2",
        "(11) is typically verified because dt is small",
        "typical",
        CERT,
        _condition_11_typical,
    ),
    Claim(
        "Fig. 3",
        "for the Fig. 3 limits, four regions where a different upper bound is active",
        "4 regions",
        "the Fig. 3 region map",
        _fig3_regions,
    ),
    Claim(
        "Fig. 4a, V-A1",
        "naive bounds (2): the first joint violates its upper position limit",
        "violated",
        JS,
        _naive_violates,
    ),
    Claim(
        "Fig. 4b, V-A1",
        "larger dt in (2) reduces the impact velocity but the limit is still violated",
        "reduced, still violated",
        JS,
        _larger_dt_still_violates,
    ),
    Claim(
        "Fig. 4c-d, V-A2",
        "Algorithm 3 (dt and larger dt): position and velocity limits reached, never violated",
        "0",
        JS,
        _viability_never_violates,
    ),
    Claim(
        "Fig. 4c, V-A2",
        "the system never reaches the steady state (q_max, 0); dq oscillates around 0",
        "qualitative",
        registry.JOINT_SPACE_TRAJECTORIES.file,
        _never_at_rest,
    ),
    Claim(
        "Fig. 4c-d, V-A2",
        "with dt the acceleration is discontinuous; larger dt removes the discontinuities",
        "qualitative",
        JS,
        _larger_dt_smooths,
    ),
    Claim(
        "Fig. 5a, V-B1",
        "naive bounds (2), 2x dt: the elbow reaches its lower limit at high speed",
        "1.4 rad/s",
        TS,
        _fig5("naive_x2_impacts", "naive_x2", number=True),
    ),
    Claim(
        "Fig. 5a, V-B1",
        "naive bounds, 20x dt: a lower impact velocity, but still an impact",
        "0.3 rad/s",
        TS,
        _fig5("naive_x20_lower_impact", "naive_x20", number=True),
    ),
    Claim(
        "Fig. 5b, V-B2",
        "Algorithm 3, 2x dt: the elbow reaches its lower limit with zero velocity, no limit "
        "violated",
        "0 rad/s",
        TS,
        _fig5("viability_x2_at_rest", "viability_x2", number=False),
    ),
    Claim(
        "V-B",
        "in every case the end effector reached the desired pose",
        "reached",
        TS,
        _pose_reached,
    ),
    Claim(
        "VI (future work)",
        "robust bounds, Fig. 4 with acceleration errors |e| <= 5 % of ddq_max: the nominal "
        "Algorithm 3 violates the limit, the robust bounds do not",
        "-",
        JS,
        _fig4_with_errors,
    ),
    Claim(
        "VI (future work)",
        "robust bounds, Fig. 5 with the torque held: no position or velocity violation "
        f"(<= {ROBUST_VIOLATION_TOLERANCE:g}), elbow impact <= {ROBUST_IMPACT_SPEED:g} rad/s, "
        "the end effector as close to its target as with the nominal bounds",
        "-",
        TS,
        _fig5_robust,
    ),
    Claim(
        "V-B",
        "Algorithm 4 with N = 1e6 samples takes about 5 minutes",
        "about 300 s",
        f"{registry.TASK_SPACE.file} algorithm4 and {registry.BENCHMARKS.file}",
        _algorithm4_time,
    ),
    Claim(
        "Abstract, VI",
        "the method is computationally efficient, suitable for high-frequency control",
        "qualitative",
        registry.BENCHMARKS.file,
        _efficient,
    ),
)


def judge_claims(evidence: Evidence) -> list[ClaimVerdict]:
    """Every claim of :data:`CLAIMS` judged on ``evidence``."""
    return [claim.verdict(evidence) for claim in CLAIMS]
