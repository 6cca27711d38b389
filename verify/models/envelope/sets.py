"""The built-in envelope sets: the FR3's 7 joints at 1 kHz with its velocity envelope, and two
FR3-like joints whose envelope is placed otherwise.

* ``fr3_joint<j>_envelope``: :func:`controllers.franka_limits.fr3_limits` (positions
  ``[q_lower, q_upper]``, ``dq_max = V``, ``ddq_max`` 10, jerk 5000, libfranka's envelope
  numbers and margin 1e-3).
* ``fr3like_inner_envelope``: FR3 joint 2's limits with an envelope whose ``q_upper`` lies
  0.004 rad inside the upper position limit and ``q_lower`` 0.05 rad beyond the lower one,
  a larger offset and a smaller deceleration, margin 5e-3: the layer reaches beyond the
  upper limit and the lower branch never clamps.
* ``fr3like_fast_envelope``: FR3 joint 6's limits with ``decel`` above the braking (12
  against ``ddq_max`` 10, as joints 5 and 7) and jerk 8000: the joint cannot follow the
  branch down, so states on the envelope near a limit are unsaveable.

The campaign's sets have symmetric acceleration limits (``ddq_min = -ddq_max``: the horizon
oracles' frame), so the hidden variants differ in their envelopes and jerk limits, not in
``ddq_min``.
"""

from __future__ import annotations

from verify.sets.definition import ParameterSet


def envelope_keys(v_max, offset, decel, q_upper, q_lower, margin) -> dict[str, float]:
    """The envelope keys of one joint (:mod:`verify.models.envelope.keys`)."""
    return {
        "envelope_v_max": float(v_max),
        "envelope_offset": float(offset),
        "envelope_decel": float(decel),
        "envelope_q_upper": float(q_upper),
        "envelope_q_lower": float(q_lower),
        "envelope_margin": float(margin),
    }


def fr3_envelope_sets() -> list[ParameterSet]:
    """One set per FR3 joint with :func:`controllers.franka_limits.fr3_limits`."""
    from controllers.franka_limits import CONTROL_PERIOD, fr3_limits

    limits = fr3_limits()
    env = limits.velocity_envelope
    assert env is not None and limits.dddq_max is not None
    return [
        ParameterSet(
            f"fr3_joint{j + 1}_envelope",
            q_min=float(limits.q_min[j]),
            q_max=float(limits.q_max[j]),
            dq_max=float(limits.dq_max[j]),
            ddq_max=float(limits.ddq_max[j]),
            dt=CONTROL_PERIOD,
            options={
                "jerk_max": float(limits.dddq_max[j]),
                **envelope_keys(
                    env.v_max[j],
                    env.offset[j],
                    env.decel[j],
                    env.q_upper[j],
                    env.q_lower[j],
                    env.margin[j],
                ),
            },
        )
        for j in range(limits.n_joints)
    ]


def fr3_like_envelope_sets() -> list[ParameterSet]:
    """The two FR3-like sets of the module docstring."""
    fr3 = fr3_envelope_sets()
    second, sixth = fr3[1], fr3[5]
    return [
        second.replace(
            name="fr3like_inner_envelope",
            **envelope_keys(2.3, 0.45, 2.0, second.q_max - 0.004, second.q_min - 0.05, 5e-3),
        ),
        sixth.replace(
            name="fr3like_fast_envelope",
            jerk_max=8000.0,
            **envelope_keys(4.18, 0.35, 12.0, sixth.q_max, sixth.q_min, 1e-3),
        ),
    ]


def envelope_parameter_sets() -> list[ParameterSet]:
    """The 7 FR3 envelope sets and the 2 FR3-like ones."""
    return [*fr3_envelope_sets(), *fr3_like_envelope_sets()]
