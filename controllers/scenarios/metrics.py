"""What each bounds method of a scenario measured: typed metrics, or the error it raised.

A scenario (Fig. 4, :mod:`controllers.scenarios.joint_space`; Fig. 5,
:mod:`controllers.scenarios.task_space`; the jerk-limited Panda and Fig. 4 with a jerk limit,
:mod:`controllers.scenarios.joint_space_jerk`; differential IK on a velocity-commanded Panda,
:mod:`controllers.scenarios.ik`) runs every bounds method and records, per method,
one frozen dataclass of this module: the measurements of a run that completed, or a
:class:`MethodError` for a method that raised (the scenario's ``ok`` is then false). Their
JSON form (:meth:`Metrics.to_dict`, :func:`method_from_dict`) is the per-method entry of the
scenario artifacts, ``{"methods": {name: {"max_position_violation": ..., ...}}}``, and a
failed method ``{"error": "Type: message"}``.

Violations are measured in continuous time (Section IV: the position between two steps
follows the step's parabola) in the units of the limit, ``0.0`` when none; impact velocities
are ``None`` when the joint never reaches its limit.

Reading a metric by name (:meth:`Metrics.value`, :func:`check_field`) refuses a name the
metrics type does not have (:class:`UnknownMetricError`), so a renamed field fails loudly
instead of reading as absent. This module holds data only (no numerical code), so the report
can read it without loading the controllers.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Self, TypeVar


class UnknownMetricError(LookupError):
    """A metric was asked for by a name that its metrics type does not have.

    Attributes:
        name: The name asked for.
        types: The metrics types searched.
    """

    def __init__(self, name: str, types: Iterable[type[Metrics]]) -> None:
        self.name = name
        self.types = tuple(types)
        known = sorted({f for t in self.types for f in t.field_names()})
        labels = ", ".join(t.__name__ for t in self.types)
        super().__init__(f"no metric {name!r} in {labels}; known metrics: {', '.join(known)}")


class MetricsFormatError(ValueError):
    """A JSON entry of ``methods`` is neither a failed method nor any expected metrics type.

    Attributes:
        keys: The keys of the entry.
        missing: Keys of the closest expected type absent from the entry.
        unknown: Keys of the entry that type does not have.
    """

    def __init__(self, keys, missing, unknown, expected: str) -> None:
        self.keys, self.missing, self.unknown = tuple(keys), tuple(missing), tuple(unknown)
        super().__init__(
            f"a method's metrics do not match {expected}: missing {list(self.missing)}, "
            f"unknown {list(self.unknown)}"
        )


@dataclass(frozen=True)
class MethodError:
    """A bounds method that raised instead of completing its run.

    Attributes:
        error: ``"ExceptionType: message"``.
    """

    error: str

    @classmethod
    def from_exception(cls, exception: BaseException) -> MethodError:
        return cls(f"{type(exception).__name__}: {exception}")

    def to_dict(self) -> dict[str, str]:
        """``{"error": ...}``, the JSON form of a failed method."""
        return {Metrics.ERROR_KEY: self.error}


class Metrics:
    """Base of the frozen metrics dataclasses: JSON form and strict access by name."""

    #: The key that marks a failed method in JSON, which no metrics type may use.
    ERROR_KEY: ClassVar[str] = "error"

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))  # type: ignore[arg-type]

    def to_dict(self) -> dict[str, Any]:
        """The JSON-ready entry: every field by name, in declaration order (nested metrics as
        their own entries)."""
        return dataclasses.asdict(self)  # type: ignore[call-overload]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Self:
        """The metrics from their :meth:`to_dict` form; any missing or unknown key raises
        :class:`MetricsFormatError`."""
        names = cls.field_names()
        missing = [name for name in names if name not in data]
        unknown = [key for key in data if key not in names]
        if missing or unknown:
            raise MetricsFormatError(data, missing, unknown, cls.__name__)
        return cls(**data)

    def value(self, name: str) -> Any:
        """The metric ``name``; :class:`UnknownMetricError` if this type has no such field."""
        check_field(name, type(self))
        return getattr(self, name)


M = TypeVar("M", bound=Metrics)


def nested(metrics_type: type[M], value: Any) -> Any:
    """``value`` read by ``metrics_type.from_dict`` where it is a JSON entry (a mapping), kept
    where it is already typed (or ``None``): for the nested metrics of a metrics type."""
    return metrics_type.from_dict(value) if isinstance(value, Mapping) else value


def check_field(name: str, *types: type[Metrics]) -> None:
    """Refuse ``name`` (:class:`UnknownMetricError`) unless one of ``types`` has that field."""
    if not any(name in t.field_names() for t in types):
        raise UnknownMetricError(name, types)


def method_from_dict(data: Mapping[str, Any], *types: type[M]) -> M | MethodError:
    """One JSON entry of ``methods``: a :class:`MethodError` for ``{"error": ...}``, else the
    one of ``types`` whose fields are exactly the entry's keys."""
    if not types:
        raise TypeError("method_from_dict needs the metrics types the entry may have")
    if set(data) == {Metrics.ERROR_KEY}:
        return MethodError(data[Metrics.ERROR_KEY])
    for metrics_type in types:
        if set(metrics_type.field_names()) == set(data):
            return metrics_type.from_dict(data)
    closest = min(types, key=lambda t: len(set(t.field_names()) ^ set(data))).field_names()
    raise MetricsFormatError(
        data,
        [name for name in closest if name not in data],
        [key for key in data if key not in closest],
        " or ".join(t.__name__ for t in types),
    )


def methods_to_dict(methods: Mapping[str, Metrics | MethodError]) -> dict[str, dict[str, Any]]:
    """The ``methods`` object of a scenario artifact."""
    return {name: entry.to_dict() for name, entry in methods.items()}


def methods_from_dict(
    data: Mapping[str, Mapping[str, Any]], *types: type[M]
) -> dict[str, M | MethodError]:
    """:func:`method_from_dict` for every method of a ``methods`` object."""
    return {name: method_from_dict(entry, *types) for name, entry in data.items()}


def read_methods(methods: Mapping[str, Any], *types: type[M]) -> dict[str, M | MethodError]:
    """``methods`` with its JSON entries read by :func:`method_from_dict` and its typed
    entries kept (for a container built either from JSON or by a scenario)."""
    return {
        name: method_from_dict(entry, *types) if isinstance(entry, Mapping) else entry
        for name, entry in methods.items()
    }


def completed_run(methods: Mapping[str, M | MethodError], name: str) -> M | None:
    """The metrics of ``name``, ``None`` where it is not in ``methods`` or raised."""
    entry = methods.get(name)
    return None if entry is None or isinstance(entry, MethodError) else entry


def all_ran(methods: Mapping[str, Metrics | MethodError], names: Iterable[str]) -> bool:
    """Whether every one of ``names`` is in ``methods`` and completed its run."""
    return all(completed_run(methods, name) is not None for name in names)


def none_failed(*groups: Mapping[str, Metrics | MethodError]) -> bool:
    """Whether no method of any group raised (a scenario's ``ok``)."""
    return not any(isinstance(e, MethodError) for group in groups for e in group.values())


def method_lines(
    methods: Mapping[str, M | MethodError], width: int, row: Callable[[M], str]
) -> list[str]:
    """The printed table's lines: per method its name (padded to ``width``) and ``row`` of
    its metrics, or ``ERROR`` and the message of a method that raised."""
    return [
        f"{name:<{width}}" + (f"ERROR {m.error}" if isinstance(m, MethodError) else row(m))
        for name, m in methods.items()
    ]


# -- Arrival and settling at a limit, in every scenario --------------------------------------


@dataclass(frozen=True)
class SettlingJointMetrics(Metrics):
    """Per joint (lists of ``n``), as in :class:`SettlingMetrics`; ``None`` where a joint never
    came within the contact distance of a limit (contact, RMS) or never came to rest (rest
    time, gaps)."""

    contact_time: list[float | None]
    acceleration_rms_after_contact: list[float | None]
    acceleration_jumps: list[int]
    rest_time: list[float | None]
    rest_gap: list[float | None]
    rest_gap_relative: list[float | None]


@dataclass(frozen=True)
class SettlingMetrics(Metrics):
    """How the joints driven toward a limit arrive and settle there
    (:mod:`controllers.settling`, docs/metrics.md): the commanded accelerations after the
    first contact (the chattering of Fig. 4c), when the joint comes to rest and how far from
    its limit. The scalars summarize :attr:`joints`; :attr:`per_joint` holds every joint.

    Attributes:
        joints: The joints summarized (indices): those the scenario drives toward a limit.
        acceleration_rms_after_contact: Largest over them of the RMS of the commands from the
            step of the first contact on [rad/s^2] (``None``: none made contact).
        acceleration_jumps: Their joint-steps where the command changes by more than half
            the acceleration range.
        rest_time: The latest time from which each of them stays at rest to the end [s]
            (``None``: one never comes to rest, "never").
        rest_gap: Largest distance of a rest position to the nearest limit, in the limit's
            units (negative: beyond it; ``None`` likewise).
        rest_gap_relative: Largest rest gap as a share of the joint's range.
        per_joint: The same per joint.
    """

    joints: list[int]
    acceleration_rms_after_contact: float | None
    acceleration_jumps: int
    rest_time: float | None
    rest_gap: float | None
    rest_gap_relative: float | None
    per_joint: SettlingJointMetrics

    def __post_init__(self) -> None:
        object.__setattr__(self, "per_joint", nested(SettlingJointMetrics, self.per_joint))


# -- Fig. 4: the joint-space scenario ---------------------------------------------------------


@dataclass(frozen=True)
class JointSpaceMetrics(Metrics):
    """One method of the joint-space scenario (controller (31)-(32), acceleration held over
    each step).

    Attributes:
        max_position_violation: Largest position-limit violation [rad].
        max_velocity_violation: Largest velocity-limit violation [rad/s].
        max_acceleration_violation: Largest violation of the acceleration limits by the
            commands [rad/s^2].
        steps_with_violation: Steps where any limit is violated.
        repaired_bounds: Joint-steps where an empty interval of bounds was resolved.
        acceleration_jumps: Joint-steps where the command changes by more than half the
            acceleration range (the discontinuities of Fig. 4c).
        solver_failures: Steps where the QP solver failed.
        solver_statuses: Steps per solver status.
        step_time_median_ms: Median controller step time [ms].
        step_time_p90_ms: 90th percentile of the step time [ms].
        impact_velocity: Speed of the first joint when it reaches its upper limit [rad/s].
        bounds_dt: Time step the bounds are computed with [s] (a multiple of ``dt``).
        settling: The first joint's arrival and rest at its limit.
    """

    max_position_violation: float
    max_velocity_violation: float
    max_acceleration_violation: float
    steps_with_violation: int
    repaired_bounds: int
    acceleration_jumps: int
    solver_failures: int
    solver_statuses: dict[str, int]
    step_time_median_ms: float
    step_time_p90_ms: float
    impact_velocity: float | None
    bounds_dt: float
    settling: SettlingMetrics

    def __post_init__(self) -> None:
        object.__setattr__(self, "settling", nested(SettlingMetrics, self.settling))


@dataclass(frozen=True)
class AccelerationErrorMetrics(JointSpaceMetrics):
    """One method of the joint-space scenario under random acceleration errors (nominal or
    robust bounds).

    Attributes:
        first_joint_gap: The first joint's closest approach to its upper limit [rad]
            (negative: beyond it).
    """

    first_joint_gap: float


# -- Fig. 5: the task-space scenario ----------------------------------------------------------


@dataclass(frozen=True)
class TaskSpaceMetrics(Metrics):
    """One method of the task-space scenario (QP (33)-(34), torque held over each step).

    Attributes:
        elbow_impact_velocity: Elbow speed when it first reaches its lower limit [rad/s].
        elbow_contact_time: When it first reaches it [s].
        elbow_min_position: The elbow's lowest position [rad].
        max_position_violation: Largest position-limit violation [rad].
        max_velocity_violation: Largest velocity-limit violation [rad/s].
        position_violation_per_joint: Largest position violation per joint [rad].
        final_ee_error: Norm of ``log(H(q)^-1 H_d)`` at the end.
        final_ee_position_error: Norm of its linear part [m].
        final_ee_rotation_error: Norm of its angular part [rad].
        max_torque_ratio: Largest ``|tau| / tau_max``.
        repaired_bounds: Joint-steps where an empty interval of bounds was resolved.
        solver_failures: Steps where the QP solver failed.
        step_time_median_ms: Median controller step time [ms].
        step_time_p90_ms: 90th percentile of the step time [ms].
        elbow_gap: The elbow's closest approach to its lower limit [rad] (negative: beyond).
        bounds_dt: Time step the bounds are computed with [s].
        settling: The elbow's arrival and rest at its limit (the commanded accelerations,
            the velocities at the control steps).
    """

    elbow_impact_velocity: float | None
    elbow_contact_time: float | None
    elbow_min_position: float
    max_position_violation: float
    max_velocity_violation: float
    position_violation_per_joint: list[float]
    final_ee_error: float
    final_ee_position_error: float
    final_ee_rotation_error: float
    max_torque_ratio: float
    repaired_bounds: int
    solver_failures: int
    step_time_median_ms: float
    step_time_p90_ms: float
    elbow_gap: float
    bounds_dt: float
    settling: SettlingMetrics

    def __post_init__(self) -> None:
        object.__setattr__(self, "settling", nested(SettlingMetrics, self.settling))


@dataclass(frozen=True)
class RobustTaskSpaceMetrics(TaskSpaceMetrics):
    """A robust method of the task-space scenario, against the drift of the held torque; per
    joint by name.

    Attributes:
        drift_bound_max: The largest per-step error bound ``E(q, dq)`` of the run [rad/s^2].
        acc_error_max: The largest error the bounds used [rad/s^2].
        lowered_error_steps: Steps where the error was lowered (no robust kernel for ``E``).
        elbow_margin: ``E dt_b^2 / 2`` of the elbow at the last step [rad].
        measured_drift_max: The largest drift measured on the simulated steps [rad/s^2].
        measured_drift_ratio_max: Its largest ratio to the ``E`` used (at most 1 where the
            error model held).
    """

    drift_bound_max: dict[str, float]
    acc_error_max: dict[str, float]
    lowered_error_steps: dict[str, int]
    elbow_margin: float
    measured_drift_max: dict[str, float]
    measured_drift_ratio_max: dict[str, float]

    @property
    def lowered_joints(self) -> list[str]:
        """Joints whose error was lowered on at least one step."""
        return [name for name, steps in self.lowered_error_steps.items() if steps > 0]


@dataclass(frozen=True)
class AccelerationErrorRun:
    """The joint-space scenario under random acceleration errors ``|e(t)| <= bound`` (per
    joint), piecewise constant over ``pieces`` pieces of each step, seeded; per method its
    :class:`AccelerationErrorMetrics` (or its error)."""

    bound: list[float]
    pieces: int
    seed: int
    methods: dict[str, AccelerationErrorMetrics | MethodError]

    def __post_init__(self) -> None:
        object.__setattr__(self, "methods", read_methods(self.methods, AccelerationErrorMetrics))

    def to_dict(self) -> dict[str, Any]:
        """The ``acceleration_errors`` object of the joint-space artifact."""
        return {
            "bound": self.bound,
            "pieces": self.pieces,
            "seed": self.seed,
            "methods": methods_to_dict(self.methods),
        }


# -- The jerk-limited Panda, and Fig. 4 with a jerk limit --------------------------------------


@dataclass(frozen=True)
class JerkJointMetrics(Metrics):
    """Per-joint values (lists of ``n``), as in :class:`JerkMetrics`; ``impact_velocity`` is
    ``None`` for a joint that never reached a position limit."""

    position_violation: list[float]
    velocity_violation: list[float]
    acceleration_violation: list[float]
    jerk_violation: list[float]
    steps_over_jerk_limit: list[int]
    unsafe_commands: list[int]
    impact_velocity: list[float | None]
    tracking_error_rms: list[float]


@dataclass(frozen=True)
class JerkMetrics(Metrics):
    """What a method's runs measured on a jerk-limited robot (:mod:`controllers.jerk.metrics`:
    the acceleration held over each step, the jerk ``|a_k - a_{k-1}| / dt`` the robot's
    interface checks).

    Attributes:
        max_position_violation: Worst excursion beyond ``[q_min, q_max]``, continuous time [rad].
        max_velocity_violation: Worst ``|dq| - dq_max`` [rad/s].
        max_acceleration_violation: Worst excursion of a command beyond its limits [rad/s^2].
        max_jerk_violation: Worst ``|a_k - a_{k-1}| / dt - dddq_max`` [rad/s^3].
        steps_over_jerk_limit: Joint-steps over the jerk limit (beyond rounding).
        unsafe_commands: Joint-steps at a jerk-viable state whose command left the exact
            jerk-limited interval (a violation is then unavoidable).
        max_impact_velocity: Fastest speed at which a joint first reached a position limit
            [rad/s] (``None``: no joint reached one).
        tracking_error_rms: RMS over joints and samples of ``q - clip(q_ref)``, the reference
            clipped into the position limits [rad].
        repaired_bounds: Joint-steps where the method's interval was empty and a rule fired.
        solver_failures: Steps where QP (31) failed and the safe action was used.
        step_time_median_ms: Median wall time of a control step [ms].
        step_time_p90_ms: Its 90th percentile [ms].
        per_joint: The same per joint.
    """

    max_position_violation: float
    max_velocity_violation: float
    max_acceleration_violation: float
    max_jerk_violation: float
    steps_over_jerk_limit: int
    unsafe_commands: int
    max_impact_velocity: float | None
    tracking_error_rms: float
    repaired_bounds: int
    solver_failures: int
    step_time_median_ms: float
    step_time_p90_ms: float
    per_joint: JerkJointMetrics

    def __post_init__(self) -> None:
        object.__setattr__(self, "per_joint", nested(JerkJointMetrics, self.per_joint))

    @classmethod
    def extend(cls, metrics: JerkMetrics, **added: Any) -> Self:
        """``metrics`` with the fields ``cls`` adds to :class:`JerkMetrics`."""
        return cls(**{name: getattr(metrics, name) for name in JerkMetrics.field_names()}, **added)


@dataclass(frozen=True)
class PlantMetrics(Metrics):
    """A method's runs on another plant than the held acceleration
    (:mod:`controllers.jerk.linear_plant`), pooled over the runs.

    Attributes:
        plant: What the plant does within a step.
        max_position_violation: Worst excursion beyond ``[q_min, q_max]``, continuous time [rad].
        max_velocity_violation: Worst ``|dq| - dq_max``, continuous time [rad/s].
        max_acceleration_violation: Worst excursion of a command beyond its limits [rad/s^2].
        max_jerk_violation: Worst ``|a_k - a_{k-1}| / dt - dddq_max`` [rad/s^3].
        steps_over_jerk_limit: Joint-steps over the jerk limit (beyond rounding).
        tracking_error_rms: RMS of ``q - clip(q_ref)`` [rad].
    """

    plant: str
    max_position_violation: float
    max_velocity_violation: float
    max_acceleration_violation: float
    max_jerk_violation: float
    steps_over_jerk_limit: int
    tracking_error_rms: float


@dataclass(frozen=True)
class AdmittedShare(Metrics):
    """A method's interval against the exact jerk-limited one, over sampled jerk-viable states
    (:mod:`controllers.jerk.admitted`); per joint in lists.

    Attributes:
        states: Joint-states sampled.
        admitted_share: Share of the exact interval the method admits.
        unsafe_share: Share of the states where it admits a command outside the exact one.
    """

    states: int
    admitted_share: float
    unsafe_share: float
    per_joint_admitted_share: list[float]
    per_joint_unsafe_share: list[float]


@dataclass(frozen=True)
class JerkScenarioMetrics(JerkMetrics):
    """One method of the jerk-limited Panda scenario
    (:mod:`controllers.scenarios.joint_space_jerk`): its metrics pooled over every run, then
    per run.

    Attributes:
        bounds_dt: Time step the bounds are computed with [s].
        admitted_share: :attr:`AdmittedShare.admitted_share` (``None``: the method computes a
            trajectory, not an interval).
        unsafe_share: :attr:`AdmittedShare.unsafe_share` (``None`` likewise).
        admitted: The whole comparison (``None`` likewise).
        runs: The metrics of each run by name.
        settling: Every joint's arrival and rest at its limit in the ``limits`` run.
        reference: What the method was given to track: the reference as given, or clipped
            into the position limits (a method without a position term).
        bounds_time_median_ms: Median wall time of the method's interval alone, without QP
            (31) [ms] (``None``: the method computes the command itself, and
            :attr:`step_time_median_ms` is its own call).
        linear_plant: The same runs on klimits' plant, the acceleration interpolated linearly
            within a step (``None``: measured for the klimits methods only).
    """

    bounds_dt: float
    admitted_share: float | None
    unsafe_share: float | None
    admitted: AdmittedShare | None
    runs: dict[str, JerkMetrics]
    settling: SettlingMetrics
    reference: str
    bounds_time_median_ms: float | None
    linear_plant: PlantMetrics | None

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "admitted", nested(AdmittedShare, self.admitted))
        object.__setattr__(self, "settling", nested(SettlingMetrics, self.settling))
        object.__setattr__(self, "linear_plant", nested(PlantMetrics, self.linear_plant))
        runs = {name: nested(JerkMetrics, run) for name, run in self.runs.items()}
        object.__setattr__(self, "runs", runs)


@dataclass(frozen=True)
class EnvelopeMetrics(Metrics):
    """A method's velocities against a position-dependent velocity envelope
    (:mod:`controllers.jerk.metrics`, :func:`~controllers.jerk.metrics.envelope_violation`):
    at every sample after a command, ``max(dq_k - upper(q_k), lower(q_k) - dq_k, 0)``, pooled
    over the runs.

    Attributes:
        max_envelope_violation: Worst excursion beyond the envelope [rad/s].
        steps_outside_envelope: Joint-steps beyond it by more than the tolerance of
            :data:`controllers.jerk.metrics.ENVELOPE_COUNT_TOLERANCE`.
        per_joint_envelope_violation: The worst excursion per joint [rad/s].
        per_joint_steps_outside_envelope: The joint-steps beyond it per joint.
    """

    max_envelope_violation: float
    steps_outside_envelope: int
    per_joint_envelope_violation: list[float]
    per_joint_steps_outside_envelope: list[int]


@dataclass(frozen=True)
class FR3ScenarioMetrics(JerkScenarioMetrics):
    """One method of the FR3 scenario (:mod:`controllers.scenarios.fr3`): the jerk scenario's
    metrics, the velocity envelope's, and what the robot would report.

    Attributes:
        envelope: The velocities against the FR3's velocity envelope.
        franka_errors: The libfranka errors (``franka::Errors`` flags) the robot would raise
            for the limits this method's runs violated beyond the tolerance, in the order
            position, velocity envelope, acceleration, jerk (empty: none).
    """

    envelope: EnvelopeMetrics
    franka_errors: list[str]

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "envelope", nested(EnvelopeMetrics, self.envelope))

    @classmethod
    def from_scenario(cls, metrics: JerkScenarioMetrics, **added: Any) -> Self:
        """``metrics`` with the fields ``cls`` adds to :class:`JerkScenarioMetrics`."""
        names = JerkScenarioMetrics.field_names()
        return cls(**{name: getattr(metrics, name) for name in names}, **added)


@dataclass(frozen=True)
class Fig4JerkMetrics(JerkMetrics):
    """One method of Fig. 4 rerun with a jerk limit.

    Attributes:
        acceleration_jumps: Joint-steps where the command changes by more than half the
            acceleration range (the discontinuities of Fig. 4c).
        settling: The first joint's arrival and rest at its limit.
    """

    acceleration_jumps: int
    settling: SettlingMetrics

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "settling", nested(SettlingMetrics, self.settling))


# -- Differential IK on a velocity-commanded Panda ---------------------------------------------


@dataclass(frozen=True)
class IKRunMetrics(Metrics):
    """One run of a differential-IK method (:mod:`controllers.scenarios.ik`): the command
    ``v_k`` held over step ``k``, ``q_{k+1} = q_k + dt v_k``, so the samples bound the
    position; accelerations are the command changes ``(v_k - v_{k-1}) / dt``.

    Attributes:
        dt: Control period [s].
        steps: Steps simulated.
        qp_failures: Steps where the QP had no solution (the previous configuration is held,
            zero velocity).
        first_failure_step: The first of them (``None``: none).
        max_position_violation: Worst excursion beyond ``[q_min, q_max]`` [rad].
        max_velocity_violation: Worst ``|v| - dq_max`` [rad/s].
        max_acceleration_violation: Worst excursion of ``(v_k - v_{k-1}) / dt`` beyond the
            acceleration limits [rad/s^2].
        max_acceleration_ratio: Largest ``|v_k - v_{k-1}| / (dt ddq_max)``: the command change
            in multiples of the acceleration limit.
        chattering: Joint-steps where the acceleration changes sign while the joint is within
            :data:`~controllers.scenarios.ik_measure.CHATTER_DISTANCE` of a position limit.
        tracking_error: ``reach``: mean distance of the end effector to its target [m];
            ``limits``: RMS of ``q - clip(q_ref)`` over joints and steps [rad].
        step_time_median_ms: Median wall time of one IK step (limits, QP build and solve) [ms].
        step_time_p90_ms: Its 90th percentile [ms].
    """

    dt: float
    steps: int
    qp_failures: int
    first_failure_step: int | None
    max_position_violation: float
    max_velocity_violation: float
    max_acceleration_violation: float
    max_acceleration_ratio: float
    chattering: int
    tracking_error: float
    step_time_median_ms: float
    step_time_p90_ms: float


@dataclass(frozen=True)
class IKMetrics(Metrics):
    """One method of the differential-IK scenario: the library and QP solver it runs on, the
    worst over its runs, and each run by name (``f"{task}_{rate}"``).

    Attributes:
        library: ``pink`` or ``mink``.
        qp_solver: The QP solver (through qpsolvers).
        qp_failures: Steps without a QP solution, summed over the runs.
        max_position_violation: Worst over the runs [rad].
        max_velocity_violation: Worst over the runs [rad/s].
        max_acceleration_violation: Worst over the runs [rad/s^2].
        max_acceleration_ratio: Worst over the runs.
        chattering: Summed over the runs.
        runs: :class:`IKRunMetrics` of each run.
    """

    library: str
    qp_solver: str
    qp_failures: int
    max_position_violation: float
    max_velocity_violation: float
    max_acceleration_violation: float
    max_acceleration_ratio: float
    chattering: int
    runs: dict[str, IKRunMetrics]

    def __post_init__(self) -> None:
        runs = {name: nested(IKRunMetrics, run) for name, run in self.runs.items()}
        object.__setattr__(self, "runs", runs)

    @classmethod
    def pooled(cls, library: str, qp_solver: str, runs: dict[str, IKRunMetrics]) -> Self:
        """The method's metrics from its runs: failures and chattering summed, violations
        the worst."""
        values = runs.values()
        return cls(
            library=library,
            qp_solver=qp_solver,
            qp_failures=sum(r.qp_failures for r in values),
            max_position_violation=max(r.max_position_violation for r in values),
            max_velocity_violation=max(r.max_velocity_violation for r in values),
            max_acceleration_violation=max(r.max_acceleration_violation for r in values),
            max_acceleration_ratio=max(r.max_acceleration_ratio for r in values),
            chattering=sum(r.chattering for r in values),
            runs=runs,
        )
