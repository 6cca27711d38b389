"""What the robust bounds cost: the share of Algorithm 3's interval given up, per error ``E``.

On the stratified states of the Fig. 4 joint (:func:`verify.sampling.strata.sample_states`) that lie
in ``Vc`` (eq. (10)), for each ``E`` of :data:`FRACTIONS` (times ``ddq_max``) the robust
interval of :func:`core.robust_acc_bounds` (acceleration error ``E``, no state error) is
compared with Algorithm 3's ``A = [lb, ub]``, beside the heuristic "tighten each bound by
``E``", ``[lb + E, ub - E]``. The heuristic ignores that braking can only count on
``|ddq_min| - E`` against an error ``+E`` (``docs/robust_bounds.md``): where it admits an
acceleration outside the robust interval it is *unsafe* (some admissible error sequence
leaves the limits). The robust interval is taken before the core's empty-interval policy
(the tightest of its constraints), so a state outside the robust kernel counts as giving up
its whole interval. States where ``A`` is a point (``|A| <= tol``) are left out of the share.
"""

from __future__ import annotations

import math

import numpy as np

import core
from verify.artifacts.robustness import CostAtError, RobustnessCost, ShareGivenUp
from verify.claims import paper as paper_claims
from verify.sampling.strata import sample_states
from verify.sets.definition import ParameterSet

#: ``E`` as fractions of ``ddq_max``.
FRACTIONS = (0.0, 0.01, 0.02, 0.05, 0.10, 0.20, 0.30)
SAMPLES = 20_000
QUICK_SAMPLES = 2_000
SEED = 13


def share_given_up(nominal_width, lb, ub, in_kernel) -> ShareGivenUp:
    """The statistics of :class:`ShareGivenUp` for the intervals ``[lb, ub]`` (per state);
    ``in_kernel`` marks the states of ``K_E``."""
    width = np.clip(ub - lb, 0.0, None)
    given_up = np.clip(1.0 - width / nominal_width, 0.0, 1.0)
    inside = given_up[in_kernel]
    return ShareGivenUp(
        median=float(np.median(given_up)),
        p90=float(np.percentile(given_up, 90)),
        mean=float(np.mean(given_up)),
        p90_in_robust_kernel=float(np.percentile(inside, 90)) if inside.size else math.nan,
        empty=float(np.mean(~(lb <= ub))),
    )


def unsafe_share(lb, ub, robust_lb, robust_ub, tol: float) -> float:
    """Share of states where ``[lb, ub]`` is not empty and admits an acceleration outside the
    robust interval by more than ``tol`` (any, where the robust interval is empty)."""
    beyond = (lb < robust_lb - tol) | (ub > robust_ub + tol)
    return float(np.mean((lb <= ub) & (~(robust_lb <= robust_ub) | beyond)))


def cost_at(params: ParameterSet, q, dq, fraction: float, tol: float) -> CostAtError:
    """:class:`CostAtError` at ``E = fraction ddq_max`` on the states ``(q, dq)``."""
    limits, dt = params.limits, params.dt
    acc_error = fraction * params.ddq_max
    nominal = core.acc_bounds_with_info(q, dq, limits, dt)
    lb, ub = nominal.lower.max(axis=0)[:, 0], nominal.upper.min(axis=0)[:, 0]
    robust = core.robust_acc_bounds_with_info(
        q, dq, limits, dt, core.ErrorBounds(ddq=np.array([acc_error]))
    )
    robust_lb, robust_ub = robust.lower.max(axis=0)[:, 0], robust.upper.min(axis=0)[:, 0]
    width, in_kernel = ub - lb, robust_lb <= robust_ub
    tight_lb, tight_ub = lb + acc_error, ub - acc_error
    return CostAtError(
        fraction=fraction,
        acc_error=acc_error,
        outside_robust_kernel=float(np.mean(~in_kernel)),
        robust=share_given_up(width, robust_lb, robust_ub, in_kernel),
        tightened=share_given_up(width, tight_lb, tight_ub, in_kernel),
        tightened_unsafe=unsafe_share(tight_lb, tight_ub, robust_lb, robust_ub, tol),
    )


def run_robustness_cost_study(
    quick: bool = False, params: ParameterSet = paper_claims.FIG4, fractions=None
) -> RobustnessCost:
    """The cost of the module docstring for every ``E`` of ``fractions``."""
    fractions = FRACTIONS if fractions is None else fractions
    sample = sample_states(params, QUICK_SAMPLES if quick else SAMPLES, seed=SEED)
    q, dq = sample.q[:, None], sample.dq[:, None]
    tol = 1e-9 * params.ddq_max
    nominal = core.acc_bounds_with_info(q, dq, params.limits, params.dt)
    width = nominal.upper.min(axis=0)[:, 0] - nominal.lower.max(axis=0)[:, 0]
    keep = core.is_viable(q, dq, params.limits)[:, 0] & (width > tol)
    q, dq = q[keep], dq[keep]
    return RobustnessCost(
        quick=quick,
        parameter_set=params.name,
        q_min=params.q_min,
        q_max=params.q_max,
        dq_max=params.dq_max,
        ddq_max=params.ddq_max,
        dt=params.dt,
        n_states=int(q.shape[0]),
        tol=tol,
        errors=[cost_at(params, q, dq, f, tol) for f in fractions],
    )


def format_cost(study: RobustnessCost) -> str:
    """The printed table: per ``E``, the share given up by each method and where it fails."""
    lines = [
        f"robustness cost on {study.n_states} stratified states in Vc of {study.parameter_set} "
        f"(share of Algorithm 3's interval given up)",
        f"{'E/ddq_max':>9}{'E':>6}{'out K_E':>8} | robust {'median':>7}{'p90':>6}"
        f"{'p90 K_E':>8}{'mean':>7} | tighten {'median':>7}{'p90':>6}{'p90 K_E':>8}{'mean':>7}"
        f"{'empty':>7}{'unsafe':>7}",
    ]
    for e in study.errors:
        r, t = e.robust, e.tightened
        lines.append(
            f"{e.fraction:>9.0%}{e.acc_error:>6.2f}{e.outside_robust_kernel:>8.1%} | "
            f"{'':7}{r.median:>7.1%}{r.p90:>6.0%}{r.p90_in_robust_kernel:>8.1%}{r.mean:>7.1%}"
            f" | {'':8}{t.median:>7.1%}{t.p90:>6.0%}{t.p90_in_robust_kernel:>8.1%}"
            f"{t.mean:>7.1%}{t.empty:>7.1%}{e.tightened_unsafe:>7.1%}"
        )
    return "\n".join(lines)
