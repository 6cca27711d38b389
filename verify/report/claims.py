"""The paper against this project: each claim and number of the paper beside ours.

Every row names where the paper makes the claim, what it says (and its number when it gives
one), what this project measured, and a verdict: ``reproduced``, ``not reproduced``,
``partly``, or ``not measured`` when the input it needs is absent.
"""

from __future__ import annotations

import math

import numpy as np

from .document import Table
from .formatting import num, verdict
from .inputs import ReportInputs, get

HEADER = ["where", "the paper", "paper's value", "this project", "verdict"]
#: Paper, Section V-B: Algorithm 4 with N = 1e6 took about 5 minutes.
PAPER_ALGORITHM4_SAMPLES = 1_000_000
PAPER_ALGORITHM4_SECONDS = 300.0
#: A number of the paper counts as reproduced within this relative difference.
NUMBER_TOLERANCE = 0.25
#: "Suitable for high-frequency control": the budget of a 1 kHz loop.
CONTROL_PERIOD = 1e-3


def _row(where, claim, paper, ours, result) -> list[str]:
    return [where, claim, paper, ours, verdict(result)]


def _absent(where, claim, paper, what) -> list[str]:
    return [where, claim, paper, f"{what} absent", verdict(None)]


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


def joint_space_rows(inputs: ReportInputs) -> list[list[str]]:
    js = inputs.joint_space
    claims = get(js, "paper_claims", default={}) or {}
    methods = get(js, "methods", default={}) or {}
    where = "Fig. 4"
    if js is None:
        return [
            _absent(
                "Fig. 4a",
                "naive bounds (2): the first joint violates q_max",
                "-",
                "joint_space.json",
            ),
            _absent(
                "Fig. 4b",
                "larger dt in (2): lower impact velocity, still a violation",
                "-",
                "joint_space.json",
            ),
            _absent(
                "Fig. 4c", "Algorithm 3: limits reached, never violated", "0", "joint_space.json"
            ),
            _absent(
                "Fig. 4d",
                "larger dt in Algorithm 3 removes the acceleration jumps",
                "-",
                "joint_space.json",
            ),
        ]
    rows = []

    def m(name, key):
        return get(methods, name, key)

    rows.append(
        _row(
            f"{where}a, V-A1",
            "naive bounds (2): the first joint violates its upper position limit",
            "violated",
            f"max position violation {num(m('naive', 'max_position_violation'))} rad, impact "
            f"{num(m('naive', 'impact_velocity'))} rad/s",
            get(claims, "naive_violates", "reproduced"),
        )
    )
    larger = ("naive_x2", "naive_x5", "naive_x20")
    rows.append(
        _row(
            f"{where}b, V-A1",
            "larger dt in (2) reduces the impact velocity but the limit is still violated",
            "reduced, still violated",
            "; ".join(
                f"{n}: impact {num(m(n, 'impact_velocity'))} rad/s, violation "
                f"{num(m(n, 'max_position_violation'))} rad"
                for n in larger
            ),
            get(claims, "larger_dt_lowers_impact_but_violates", "reproduced"),
        )
    )
    viability = ("viability", "viability_x2", "viability_x5", "viability_x20")
    worst = [
        max(m(n, k) or 0.0 for k in ("max_position_violation", "max_velocity_violation"))
        for n in viability
        if n in methods
    ]
    claim = get(claims, "viability_never_violates", default={}) or {}
    result = claim.get("reproduced")
    if result is False and claim.get("reproduced_within_one_ulp"):
        result = "reproduced within one ulp"
    rows.append(
        _row(
            f"{where}c-d, V-A2",
            "Algorithm 3 (dt and larger dt): position and velocity limits reached, never violated",
            "0",
            f"largest violation over the four variants {num(max(worst) if worst else None)} "
            "(continuous time; one ulp of 2 rad is 4.4e-16)",
            result,
        )
    )
    q_max = get(js, "parameters", "limits", "q_max", 0)
    osc = oscillation(inputs.trajectories("joint_space_trajectories.npz"), "viability", q_max)
    if osc is None or q_max is None:
        rows.append(
            _absent(
                f"{where}c, V-A2",
                "never reaches the steady state (q_max, 0); dq oscillates around zero",
                "-",
                "joint_space_trajectories.npz",
            )
        )
    else:
        rows.append(
            _row(
                f"{where}c, V-A2",
                "the system never reaches the steady state (q_max, 0); dq oscillates around 0",
                "qualitative",
                f"after reaching q_max: {osc['sign_changes']} sign changes of dq, "
                f"{osc['at_rest']} steps at rest at q_max",
                osc["reached"] and osc["sign_changes"] > 0 and osc["at_rest"] == 0,
            )
        )
    jumps = {n: m(n, "acceleration_jumps") for n in viability}
    rows.append(
        _row(
            f"{where}c-d, V-A2",
            "with dt the acceleration is discontinuous; larger dt removes the discontinuities",
            "qualitative",
            "acceleration jumps (> half the range in one step): "
            + ", ".join(f"{n} {num(v)}" for n, v in jumps.items()),
            get(claims, "larger_dt_smooths_viability", "reproduced"),
        )
    )
    if get(js, "quick"):
        rows[-1][3] += " (quick run: shorter horizon)"
    return rows


def task_space_rows(inputs: ReportInputs) -> list[list[str]]:
    ts = inputs.task_space
    if ts is None:
        return [
            _absent(
                "Fig. 5a",
                "naive (2), 2x dt: elbow hits its lower limit",
                "1.4 rad/s",
                "task_space.json",
            ),
            _absent(
                "Fig. 5a",
                "naive (2), 20x dt: lower impact, still an impact",
                "0.3 rad/s",
                "task_space.json",
            ),
            _absent(
                "Fig. 5b",
                "Algorithm 3, 2x dt: elbow reaches its limit at rest",
                "0 rad/s",
                "task_space.json",
            ),
        ]
    claims = get(ts, "paper_claims", default={}) or {}
    held = get(ts, "acceleration_hold", "methods", default={}) or {}
    held_claims = get(ts, "acceleration_hold", "paper_claims", default={}) or {}
    methods = get(ts, "methods", default={}) or {}

    def impact(source, name):
        return get(source, name, "elbow_impact_velocity")

    def ours(name):
        text = f"{num(impact(methods, name))} rad/s (torque held over the step)"
        if name in held:
            text += f"; {num(impact(held, name))} rad/s (acceleration held, Section IV)"
        return text

    def result(key, name=None, paper=None):
        a = get(claims, key, "reproduced")
        b = get(held_claims, key, "reproduced")
        if a is None or b is None or a == b:
            outcome = a
        else:
            return "partly (acceleration held only)" if b else "partly (torque held only)"
        if outcome and paper:
            values = [v for v in (impact(methods, name), impact(held, name)) if v is not None]
            if values and all(abs(v - paper) > NUMBER_TOLERANCE * paper for v in values):
                return "reproduced qualitatively (the number differs)"
        return outcome

    rows = [
        _row(
            "Fig. 5a, V-B1",
            "naive bounds (2), 2x dt: the elbow reaches its lower limit at high speed",
            "1.4 rad/s",
            ours("naive_x2"),
            result("naive_x2_impacts", "naive_x2", 1.4),
        ),
        _row(
            "Fig. 5a, V-B1",
            "naive bounds, 20x dt: a lower impact velocity, but still an impact",
            "0.3 rad/s",
            ours("naive_x20"),
            result("naive_x20_lower_impact", "naive_x20", 0.3),
        ),
        _row(
            "Fig. 5b, V-B2",
            "Algorithm 3, 2x dt: the elbow reaches its lower limit with zero velocity, no "
            "limit violated",
            "0 rad/s",
            ours("viability_x2")
            + "; max position violation "
            + f"{num(get(methods, 'viability_x2', 'max_position_violation'))} rad",
            result("viability_x2_at_rest"),
        ),
    ]
    errors = {
        n: get(methods, n, "final_ee_error") for n in ("naive_x2", "naive_x20", "viability_x2")
    }
    rows.append(
        _row(
            "V-B",
            "in every case the end effector reached the desired pose",
            "reached",
            "final pose error norm(log(H^-1 H_d)): "
            + ", ".join(f"{n} {num(v)}" for n, v in errors.items())
            + " (this project's target is deliberately beyond the elbow limit)",
            "not comparable",
        )
    )
    if get(ts, "quick"):
        for row in rows:
            row[3] += " (quick run)"
    return rows


def algorithm4_rows(inputs: ReportInputs) -> list[list[str]]:
    """Algorithm 4's run time: the scenario's run and, if benchmarked, bench's entry."""
    used = get(inputs.task_space, "algorithm4", "used")
    bench = get(inputs.benchmarks, "entries", "torque_bounds")
    claim = "Algorithm 4 with N = 1e6 samples takes about 5 minutes"
    parts, per_million = [], []
    if used is not None and used.get("samples") and used.get("seconds") is not None:
        scaled = used["seconds"] * PAPER_ALGORITHM4_SAMPLES / used["samples"]
        cached = " (read from cache: time of the original run)" if used.get("from_cache") else ""
        parts.append(
            f"task-space scenario: {used['samples']:,} samples in {used['seconds']:.3g} s on "
            f"{used.get('workers', 1)} worker(s){cached}, i.e. {scaled:.3g} s per 1e6"
        )
        per_million.append(scaled)
    if bench is not None and bench.get("seconds_per_item") is not None:
        scaled = bench.get("seconds_per_million") or bench["seconds_per_item"] * 1e6
        parts.append(
            f"bench: {bench['seconds_per_item'] * 1e6:.3g} us per sample, {scaled:.3g} s per 1e6"
        )
        per_million.append(scaled)
    if not parts:
        return [_absent("V-B", claim, "about 300 s", "task_space.json algorithm4 and bench")]
    best = min(per_million)
    result = (
        f"faster ({PAPER_ALGORITHM4_SECONDS / best:.0f}x)"
        if best < PAPER_ALGORITHM4_SECONDS
        else "slower"
    )
    return [_row("V-B", claim, "about 300 s", "; ".join(parts), result)]


def _worst_error(oracle: dict):
    errors = [oracle.get(k) for k in ("max_abs_err_lb", "max_abs_err_ub")]
    errors = [e for e in errors if e is not None]
    return max(errors) if errors else None


def exactness_rows(inputs: ReportInputs, fig3_shares: dict | None) -> list[list[str]]:
    cert = inputs.certificate
    rows = []
    claim = "Algorithm 3 is exact (not conservative): it solves (4) when (11) holds"
    if cert is None:
        rows.append(_absent("I, III-F", claim, "exact", "certificate.json"))
    else:
        parts = [
            f"{name}: max err {num(_worst_error(o))} rad/s^2 (tol {num(o.get('tolerance'))}), "
            f"{num(o.get('out_of_tolerance'))} of {num(o.get('n_compared'))} compared states "
            f"out of tolerance, {num(o.get('failures'))} failures (solver failures or "
            "feasibility disagreements)"
            for name, o in cert.get("oracles", {}).items()
        ]
        sets = get(cert, "scope", "certified_sets", default=[]) or []
        rows.append(
            _row(
                "I, III-F",
                claim,
                "exact",
                f"certified {str(cert.get('certified')).lower()} on {len(sets)} sets satisfying "
                "(11): " + "; ".join(parts),
                cert.get("certified"),
            )
        )
        outside = [p for p in cert.get("parameter_sets", []) if p.get("condition_11") is False]
        if outside:
            text = "; ".join(
                f"{p['name']}: exact {str(p.get('exact')).lower()}, ub excess "
                f"{num(get(p, 'outside_11', 'ub_excess'))} rad/s^2, "
                f"{num(get(p, 'outside_11', 'no_horizon_can_save'))} states in Vc without a "
                "feasible future"
                for p in outside
            )
            rows.append(
                _row(
                    "III-A2",
                    "when (11) does not hold, V differs from Vc (and Algorithm 3 is not exact)",
                    "V != Vc",
                    text,
                    all(p.get("exact") is False for p in outside),
                )
            )
        baxter = [
            p for p in cert.get("parameter_sets", []) if str(p.get("name", "")).startswith("baxter")
        ]
        if baxter:
            ok = sum(bool(p.get("condition_11")) for p in baxter)
            rows.append(
                _row(
                    "III-A2",
                    "(11) is typically verified because dt is small",
                    "typical",
                    f"{ok} of {len(baxter)} Baxter joint sets (dt 0.01 s and 0.02 s, "
                    "ddq_max 12 rad/s^2) satisfy (11)",
                    ok == len(baxter),
                )
            )
    if fig3_shares:
        active = {k: v for k, v in fig3_shares.items() if k[0] in "2345"}
        rows.append(
            _row(
                "Fig. 3",
                "for the Fig. 3 limits, four regions where a different upper bound is active",
                "4 regions",
                ", ".join(f"{k} {100 * v:.1f} %" for k, v in active.items()) + " of the grid",
                all(v > 0 for v in active.values()) and len(active) == 4,
            )
        )
    return rows


def efficiency_rows(inputs: ReportInputs) -> list[list[str]]:
    bench = inputs.benchmarks
    claim = "the method is computationally efficient, suitable for high-frequency control"
    if bench is None:
        return [_absent("Abstract, VI", claim, "-", "benchmarks.json")]
    single = get(bench, "entries", "core_single_call", "seconds_per_item")
    batch = get(bench, "entries", "core_batch", "seconds_per_item")
    step = get(bench, "entries", "controller_step", "seconds_per_item")
    share = get(bench, "entries", "controller_step", "bounds_share")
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
    return [
        _row(
            "Abstract, VI",
            claim,
            "qualitative",
            "; ".join(parts) or "no timing recorded",
            None if single is None else single < 0.1 * CONTROL_PERIOD,
        )
    ]


def figure1_rows() -> list[list[str]]:
    return [
        _row(
            "Fig. 1",
            "the bounds of [5] (Rubrecht) and [6] (Decre) are conservative; [6] is discontinuous",
            "qualitative",
            "[5] and [6] are not implemented here; Fig. 1 shows the viability boundary (8)-(9), "
            "the implicit position-acceleration boundary, eq. (2) at 1x-20x dt and the "
            "braking-distance heuristic instead",
            "not measured",
        )
    ]


def claims_table(inputs: ReportInputs, fig3_shares: dict | None = None) -> Table:
    rows = [
        *figure1_rows(),
        *exactness_rows(inputs, fig3_shares),
        *joint_space_rows(inputs),
        *task_space_rows(inputs),
        *algorithm4_rows(inputs),
        *efficiency_rows(inputs),
    ]
    return Table(HEADER, rows, "Each claim of the paper beside this project's measurement.")


def tally(table: Table) -> dict[str, int]:
    counts: dict[str, int] = {}
    for row in table.rows:
        counts[row[-1]] = counts.get(row[-1], 0) + 1
    return counts


def finite(value) -> bool:
    return value is not None and not (isinstance(value, float) and math.isnan(value))
