"""Parameter sets of a robot's joints: ``certify --urdf FILE`` and ``certify --robot NAME``.

The position limits ``q_min, q_max`` and the velocity limits ``dq_max`` of (3) are read from
the URDF by pinocchio (``pinocchio.buildModelFromUrdf``: ``lowerPositionLimit``,
``upperPositionLimit``, ``velocityLimit``); a URDF carries no acceleration or jerk limits, so
the control period ``--dt``, the acceleration limit ``--ddq-max`` (and ``--ddq-min``), the jerk
limit ``--dddq-max`` and the error bounds ``--ddq-error``, ``--q-error``, ``--dq-error`` of the
robust bounds are given on the command line: one number for every joint, or one number per
joint, comma-separated, in the model's joint order (the joints left out below excluded).
``--robot NAME`` is a robot of ``example-robot-data``
(:func:`controllers.robot.example_robot_urdf`).

Only joints of one coordinate with finite limits are certified: a continuous joint (its
position is ``(cos, sin)`` in pinocchio, no position limits), a joint of several coordinates
or one with no positive velocity limit is left out with a note. ``--joints`` keeps the named
ones. Each joint becomes the set ``ROBOT_JOINT``
(:func:`verify.sets.config_file.joint_set_name`), validated as one table of per-joint lists of
a configuration file (:func:`verify.sets.config_file.parse_joint_table`), so every check and
message of the file applies; the campaign stores the sets themselves, not the URDF.
"""

from __future__ import annotations

import math
import os
import sys
import tempfile
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from verify.sets.definition import ConfigError, ParameterSet

#: The per-joint options and the configuration key each fills (``core.JointLimits``,
#: ``core.ErrorBounds`` names).
JOINT_OPTIONS = {
    "--ddq-max": "ddq_max",
    "--ddq-min": "ddq_min",
    "--dddq-max": "dddq_max",
    "--ddq-error": "ddq_error",
    "--q-error": "q_error",
    "--dq-error": "dq_error",
}
#: The options a robot's campaign cannot do without, and what each is.
REQUIRED_OPTIONS = {
    "--dt": "the control period [s]",
    "--ddq-max": "the acceleration limit [rad/s^2], which a URDF does not carry",
}


def _dest(option: str) -> str:
    return option.removeprefix("--").replace("-", "_")


def add_arguments(parser) -> None:
    """``--urdf`` / ``--robot`` (instead of ``--config``), ``--joints``, ``--dt`` and the
    per-joint limits of :data:`JOINT_OPTIONS`."""
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--urdf", type=Path, default=None, help="certify the joints of a URDF")
    source.add_argument(
        "--robot", default=None, help="certify the joints of an example-robot-data robot (ur5, ...)"
    )
    parser.add_argument(
        "--joints", default=None, help="with --urdf/--robot: comma-separated joint names to keep"
    )
    parser.add_argument("--dt", type=float, default=None, help="control period [s]")
    per_joint = "one number, or one per joint, comma-separated"
    units = {"ddq": "rad/s^2", "dddq": "rad/s^3", "q": "rad", "dq": "rad/s"}
    for option, key in JOINT_OPTIONS.items():
        unit = units[key.split("_")[0]]
        parser.add_argument(option, default=None, help=f"{key} [{unit}]: {per_joint}")


@dataclass(frozen=True)
class UrdfJoints:
    """The certifiable joints of a URDF and their limits, and the joints left out."""

    robot: str
    names: tuple[str, ...]
    q_min: tuple[float, ...]
    q_max: tuple[float, ...]
    dq_max: tuple[float, ...]
    skipped: tuple[tuple[str, str], ...]  # (joint, why)


@contextmanager
def _quiet_stderr():
    """Send file descriptor 2 to a temporary file (urdfdom prints its errors there, in
    several lines) and yield the file, so that a failure stays one line."""
    sys.stderr.flush()
    with tempfile.TemporaryFile() as captured:
        saved = os.dup(2)
        os.dup2(captured.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def _first_line(captured) -> str:
    captured.seek(0)
    lines = captured.read().decode("utf-8", "replace").split("\n")
    return next((" ".join(line.split()) for line in lines if line.strip()), "")


def read_urdf(path: str | Path) -> UrdfJoints:
    """The joints of ``path`` with one coordinate, finite position limits ``q_min < q_max``
    and a finite velocity limit ``> 0``, read by ``pinocchio.buildModelFromUrdf``; every
    other joint is in ``skipped`` with the reason."""
    import pinocchio as pin

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: URDF file not found")
    with _quiet_stderr() as captured:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (ValueError, RuntimeError) as error:
            detail = _first_line(captured) or str(error)
            raise ConfigError(f"{path}: not a URDF pinocchio can read ({detail})") from None
    names, q_min, q_max, dq_max, skipped = [], [], [], [], []
    for jid in range(1, model.njoints):
        joint, name = model.joints[jid], model.names[jid]
        if joint.nq != 1 or joint.nv != 1:
            why = (
                "continuous" if (joint.nq, joint.nv) == (2, 1) else f"{joint.nv} degrees of freedom"
            )
            skipped.append((name, f"{why}, no position limits"))
            continue
        lo = float(model.lowerPositionLimit[joint.idx_q])
        hi = float(model.upperPositionLimit[joint.idx_q])
        speed = float(model.velocityLimit[joint.idx_v])
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            skipped.append((name, f"no finite position limits ({lo:g}, {hi:g})"))
        elif not (math.isfinite(speed) and speed > 0.0):
            skipped.append((name, f"velocity limit {speed:g}"))
        else:
            names.append(name)
            q_min.append(lo)
            q_max.append(hi)
            dq_max.append(speed)
    robot = model.name or path.stem
    return UrdfJoints(robot, *map(tuple, (names, q_min, q_max, dq_max, skipped)))


def keep_joints(joints: UrdfJoints, keep: list[str]) -> UrdfJoints:
    """Only the joints named in ``keep`` (in the model's order); an unknown name or one left
    out of the certifiable joints is a :class:`ConfigError`."""
    unknown = [name for name in keep if name not in joints.names]
    if unknown:
        raise ConfigError(
            f"--joints: no certifiable joint {unknown} in {joints.robot}; joints: "
            f"{', '.join(joints.names)}"
        )
    index = [i for i, name in enumerate(joints.names) if name in keep]

    def pick(values):
        return tuple(values[i] for i in index)

    return UrdfJoints(
        joints.robot,
        pick(joints.names),
        pick(joints.q_min),
        pick(joints.q_max),
        pick(joints.dq_max),
        joints.skipped,
    )


def per_joint_value(option: str, text: str, names: tuple[str, ...]) -> float | list[float]:
    """``text`` of a per-joint option: one number (every joint) or one per joint."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise ConfigError(
            f"{option}: expected a number, or one comma-separated number per joint, got {text!r}"
        ) from None
    if len(values) == 1:
        return values[0]
    if len(values) != len(names):
        raise ConfigError(
            f"{option}: {len(values)} values for {len(names)} joints ({', '.join(names)})"
        )
    return values


def joint_parameter_sets(
    name: str, joints: UrdfJoints, dt: float, options: dict[str, str], where: str
) -> list[ParameterSet]:
    """One set per joint, named ``NAME_JOINT``: the URDF's limits, ``dt``, and the values of
    the per-joint ``options`` (:data:`JOINT_OPTIONS`, by option name, as typed); messages
    start with ``where``."""
    from verify.sets.config_file import parse_joint_table

    table: dict = {
        "name": name,
        "joints": list(joints.names),
        "q_min": list(joints.q_min),
        "q_max": list(joints.q_max),
        "dq_max": list(joints.dq_max),
        "dt": dt,
    }
    for option, text in options.items():
        table[JOINT_OPTIONS[option]] = per_joint_value(option, text, joints.names)
    return parse_joint_table(table, where)


def from_args(args, log: Callable[[str], None]) -> list[ParameterSet] | None:
    """The sets of ``--urdf``/``--robot`` and the limits options (``None`` without either;
    a limits option without them, or a missing :data:`REQUIRED_OPTIONS`, is a
    :class:`ConfigError` naming the option). ``log`` gets one note per joint left out."""
    given = [o for o in ("--dt", "--joints", *JOINT_OPTIONS) if getattr(args, _dest(o)) is not None]
    if args.urdf is None and args.robot is None:
        if given:
            raise ConfigError(f"{', '.join(given)}: only with --urdf FILE or --robot NAME")
        return None
    source = f"--urdf {args.urdf}" if args.urdf is not None else f"--robot {args.robot}"
    for option, what in REQUIRED_OPTIONS.items():
        if getattr(args, _dest(option)) is None:
            raise ConfigError(f"{source} needs {option}, {what}")
    if args.urdf is not None:
        path, name = args.urdf, None
    else:
        from controllers.robot import example_robot_urdf

        try:
            path, name = example_robot_urdf(args.robot), args.robot
        except FileNotFoundError as error:
            raise ConfigError(f"--robot: {error}") from None
    joints = read_urdf(path)
    name = name or joints.robot
    for joint, why in joints.skipped:
        log(f"{name}: joint {joint} left out ({why})")
    if args.joints is not None:
        joints = keep_joints(joints, [j.strip() for j in args.joints.split(",") if j.strip()])
    if not joints.names:
        raise ConfigError(f"{source}: no joint with finite position and velocity limits")
    options = {o: getattr(args, _dest(o)) for o in JOINT_OPTIONS}
    given_options = {o: text for o, text in options.items() if text is not None}
    return joint_parameter_sets(name, joints, args.dt, given_options, source)
