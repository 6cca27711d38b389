"""Hand-made metrics of each type, for the tests that judge or render them: every field
set (violations and counters zero, no impact), ``changes`` replacing some."""

from __future__ import annotations

from controllers.scenarios.metrics import (
    AccelerationErrorMetrics,
    JointSpaceMetrics,
    RobustTaskSpaceMetrics,
    TaskSpaceMetrics,
)

#: A joint that touched its limit at 1.1 s and rests there from 1.2 s (the first of two).
SETTLING_PER_JOINT = {
    "contact_time": [1.1, None],
    "acceleration_rms_after_contact": [0.5, None],
    "acceleration_jumps": [0, 0],
    "rest_time": [1.2, 0.0],
    "rest_gap": [0.0, 1.5],
    "rest_gap_relative": [0.0, 0.4],
}
SETTLING = {
    "joints": [0],
    "acceleration_rms_after_contact": 0.5,
    "acceleration_jumps": 0,
    "rest_time": 1.2,
    "rest_gap": 0.0,
    "rest_gap_relative": 0.0,
    "per_joint": SETTLING_PER_JOINT,
}
JOINT_SPACE = {
    "max_position_violation": 0.0,
    "max_velocity_violation": 0.0,
    "max_acceleration_violation": 0.0,
    "steps_with_violation": 0,
    "repaired_bounds": 0,
    "acceleration_jumps": 0,
    "solver_failures": 0,
    "solver_statuses": {"solved": 400},
    "step_time_median_ms": 0.1,
    "step_time_p90_ms": 0.2,
    "impact_velocity": None,
    "bounds_dt": 0.01,
    "settling": SETTLING,
}
TASK_SPACE = {
    "elbow_impact_velocity": None,
    "elbow_contact_time": None,
    "elbow_min_position": 0.1,
    "max_position_violation": 0.0,
    "max_velocity_violation": 0.0,
    "position_violation_per_joint": [0.0] * 7,
    "final_ee_error": 0.1,
    "final_ee_position_error": 0.05,
    "final_ee_rotation_error": 0.08,
    "max_torque_ratio": 0.5,
    "repaired_bounds": 0,
    "solver_failures": 0,
    "step_time_median_ms": 0.3,
    "step_time_p90_ms": 0.4,
    "elbow_gap": 0.15,
    "bounds_dt": 0.02,
    "settling": SETTLING,
}
ROBUST = {
    "drift_bound_max": {"right_e0": 30.0, "right_e1": 8.0},
    "acc_error_max": {"right_e0": 20.0, "right_e1": 8.0},
    "lowered_error_steps": {"right_e0": 38, "right_e1": 0},
    "elbow_margin": 0.0004,
    "measured_drift_max": {"right_e0": 6.0, "right_e1": 1.5},
    "measured_drift_ratio_max": {"right_e0": 0.3, "right_e1": 0.2},
}


def joint_space_metrics(**changes) -> JointSpaceMetrics:
    return JointSpaceMetrics(**{**JOINT_SPACE, **changes})


def error_metrics(**changes) -> AccelerationErrorMetrics:
    return AccelerationErrorMetrics(**{**JOINT_SPACE, "first_joint_gap": 1e-6, **changes})


def task_space_metrics(**changes) -> TaskSpaceMetrics:
    return TaskSpaceMetrics(**{**TASK_SPACE, **changes})


def robust_task_space_metrics(**changes) -> RobustTaskSpaceMetrics:
    return RobustTaskSpaceMetrics(**{**TASK_SPACE, **ROBUST, **changes})


#: The jerk-limited Panda (two joints here): the metrics of one run, as the scenario writes them.
JERK_PER_JOINT = {
    "position_violation": [0.0, 0.002],
    "velocity_violation": [0.0, 0.0],
    "acceleration_violation": [0.0, 0.0],
    "jerk_violation": [0.0, 0.0],
    "steps_over_jerk_limit": [0, 0],
    "unsafe_commands": [0, 3],
    "impact_velocity": [None, 0.29],
    "tracking_error_rms": [0.5, 0.6],
}
JERK = {
    "max_position_violation": 0.002,
    "max_velocity_violation": 0.0,
    "max_acceleration_violation": 0.0,
    "max_jerk_violation": 0.0,
    "steps_over_jerk_limit": 0,
    "unsafe_commands": 3,
    "max_impact_velocity": 0.29,
    "tracking_error_rms": 0.55,
    "repaired_bounds": 12,
    "solver_failures": 0,
    "step_time_median_ms": 0.13,
    "step_time_p90_ms": 0.2,
    "per_joint": JERK_PER_JOINT,
}
ADMITTED = {
    "states": 200,
    "admitted_share": 0.998,
    "unsafe_share": 0.0,
    "per_joint_admitted_share": [0.997, 0.999],
    "per_joint_unsafe_share": [0.0, 0.0],
}
#: The same runs on klimits' plant (the acceleration linear within a step).
LINEAR_PLANT = {
    "plant": "linear acceleration within a step (klimits' model)",
    "max_position_violation": 2e-8,
    "max_velocity_violation": 0.0,
    "max_acceleration_violation": 0.0,
    "max_jerk_violation": 1.5e-6,
    "steps_over_jerk_limit": 2,
    "tracking_error_rms": 0.55,
}
#: One method of the scenario: pooled metrics, then its interval and each run.
JERK_SCENARIO = {
    **JERK,
    "bounds_dt": 0.002,
    "admitted_share": 0.998,
    "unsafe_share": 0.0,
    "admitted": ADMITTED,
    "runs": {"limits": JERK, "random_0": {**JERK, "unsafe_commands": 0}},
    "settling": SETTLING,
    "reference": "as given",
    "bounds_time_median_ms": 0.05,
    "linear_plant": LINEAR_PLANT,
}
#: A method without an interval (it computes a trajectory) nor a position term.
JERK_TRAJECTORY = {
    **JERK_SCENARIO,
    "admitted_share": None,
    "unsafe_share": None,
    "admitted": None,
    "reference": "clipped into the position limits (no position term)",
    "bounds_time_median_ms": None,
    "linear_plant": None,
}
#: One method of Fig. 4 with a jerk limit.
FIG4_JERK = {**JERK, "acceleration_jumps": 25, "settling": SETTLING}
