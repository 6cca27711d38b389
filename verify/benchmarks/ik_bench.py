"""Benchmark of one differential-IK step in pink with the exact velocity bounds.

``ik_step`` times one pink IK step (:class:`controllers.scenarios.ik_steps.PinkStep`: the
limits' rows, pink's ``build_ik`` and daqp through qpsolvers, as in ``simulate ik``) on
the Panda at 1 kHz with :class:`controllers.ik.PinkViabilityLimit` alone, beside the same step
on the same state with pink's three limits (``ConfigurationLimit``, ``VelocityLimit``,
``AccelerationLimit``). The state: the ready posture shifted by 0.1 rad on every joint,
every joint moving at a fifth of its velocity limit, the reach task's first target (out of
reach). Both steps must find a solution before anything is timed.
"""

from __future__ import annotations

import warnings

import numpy as np

from controllers.panda import panda_arm
from controllers.scenarios import ik
from controllers.scenarios.ik_methods import METHODS, IKLimits
from controllers.scenarios.ik_steps import PinkStep

from .entries import Entry
from .timing import measure

DT = ik.RATES["1khz"]


def ik_step(quick: bool = False) -> Entry:
    """One pink IK step with the exact limit against one with pink's three limits."""
    limits = ik.panda_ik_limits()
    model = panda_arm()
    setup = IKLimits(model, limits, ik.ARM_JOINTS)
    q = np.clip(ik.Q_READY + 0.1, limits.q_min, limits.q_max)
    v_prev = 0.2 * limits.dq_max
    target = ik.REACH_TARGETS[0]
    steps = {}
    for name in ("pink_exact", "pink_acceleration"):
        method = METHODS[name]
        step = PinkStep(model, "reach", method.limits(setup), method.solver)
        step.set_target(target)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            solved = step(q, v_prev, DT)
        if solved is None:
            raise AssertionError(f"the {name} IK step found no solution")
        steps[name] = step
    repeats = 3 if quick else 7
    with warnings.catch_warnings():  # qpsolvers' sparse conversions
        warnings.simplefilter("ignore")
        timing = measure(lambda: steps["pink_exact"](q, v_prev, DT), repeats=repeats)
        baseline = measure(lambda: steps["pink_acceleration"](q, v_prev, DT), repeats=repeats)
    return Entry(
        "ik_step",
        "pink IK step on the Panda at 1 kHz (reach task, daqp) with PinkViabilityLimit alone",
        timing,
        1,
        "step",
        "the same step with pink's ConfigurationLimit + VelocityLimit + AccelerationLimit",
        baseline,
        1,
    )
