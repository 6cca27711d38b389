"""The built-in robust sets: the Fig. 4 joint with acceleration errors and state noise, and
the Fig. 5 elbow with its torque drift (:func:`robust_parameter_sets`)."""

from __future__ import annotations

from verify.claims import paper as paper_claims
from verify.sets.config_file import baxter_parameter_sets
from verify.sets.definition import ParameterSet

#: Torque-drift bound ``E`` of the Fig. 5 elbow (``right_e1``) [rad/s^2]: the largest per-step
#: bound ``E(q, dq) = dt J(q, dq) + R`` of :mod:`controllers.torque_drift` along the Fig. 5
#: run when ``R`` was twice the largest of 20 000 uniform samples (7.501 full run, 8.37
#: ``--quick``, rounded up). With the searched ``R`` (``docs/drift.md``) the run's largest,
#: ``methods.robust_viability.drift_bound_max.right_e1`` of ``task_space.json``, is 14.3:
#: above a third of this set's ``ddq_max``, beyond which the inner horizon program answers
#: "outside scope", so the set keeps 8.4 as a representative elbow error, not the run's
#: bound. The box-wide offline ``E`` (41.8) exceeds the elbow's braking capability: no
#: robust kernel would exist for it.
FIG5_ELBOW_DRIFT = 8.4
#: Acceleration limit of the Fig. 5 elbow [rad/s^2]: its Algorithm 4 braking capability
#: ``min(-ddq_lb, ddq_ub)`` with the Fig. 5 torque limits (``algorithm4.used`` of the same
#: ``task_space.json``: -30.2566 .. 31.2859), rounded down. The drift above is measured for
#: commands in that acceleration box, so the set uses it instead of the 12 rad/s^2 of the
#: other Baxter sets.
FIG5_ELBOW_DDQ_MAX = 30.25
#: Acceleration errors of the Fig. 4 robust sets, in percent of ``ddq_max``.
FIG4_ERROR_PERCENT = (5, 20)
#: State noise of the Fig. 4 robust sets: position [rad] and velocity [rad/s].
FIG4_STATE_NOISE = (1e-3, 1e-2)


def robust_parameter_sets() -> list[ParameterSet]:
    """Robust sets: the Fig. 4 joint with acceleration errors of 5 % and 20 % of
    ``ddq_max``, with state noise only, with both (20 % and the noise), and the Fig. 5 elbow
    (the position and velocity limits of the built-in ``right_e1`` set at 0.01 s, with
    :data:`FIG5_ELBOW_DDQ_MAX`) with its torque drift :data:`FIG5_ELBOW_DRIFT`."""
    fig4, (eq, edq) = paper_claims.FIG4, FIG4_STATE_NOISE
    errors = {percent: fig4.ddq_max * percent / 100 for percent in FIG4_ERROR_PERCENT}
    sets = [fig4.replace(name=f"fig4_E{p}", accel_error=e) for p, e in errors.items()]
    sets.append(fig4.replace(name="fig4_noise", position_error=eq, velocity_error=edq))
    worst = max(FIG4_ERROR_PERCENT)
    sets.append(
        fig4.replace(
            name=f"fig4_E{worst}_noise",
            accel_error=errors[worst],
            position_error=eq,
            velocity_error=edq,
        )
    )
    elbow = next(
        p for p in baxter_parameter_sets(time_steps=(0.01,)) if p.name.startswith("baxter_right_e1")
    )
    sets.append(
        elbow.replace(
            name="fig5_elbow_drift",
            ddq_max=FIG5_ELBOW_DDQ_MAX,
            accel_error=FIG5_ELBOW_DRIFT,
        )
    )
    return sets
