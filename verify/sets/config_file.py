"""Parameter sets of a certification campaign: a TOML file or the built-in defaults.

A configuration file holds one ``[[parameter_sets]]`` table per set, with the six fields
of the ``certify`` command (README, "Command line")::

    [[parameter_sets]]
    name = "fig3"
    q_min = -0.5      # rad
    q_max = 0.5       # rad
    dq_max = 2.0      # rad/s
    ddq_max = 10.0    # rad/s^2 (symmetric: ddq_min = -ddq_max, as in the paper)
    dt = 0.1          # s

and optionally the error bounds of the robust bounds, named as the fields of
``core.ErrorBounds(ddq, q, dq)`` (default 0; any nonzero makes the set robust, see
:mod:`verify.sets.definition`)::

    ddq_error = 0.6     # rad/s^2, |e(t)| on the applied acceleration
    q_error = 1e-3      # rad, on the measured position
    dq_error = 1e-2     # rad/s, on the measured velocity

a jerk limit (``core.JointLimits.dddq_max``; absent: unlimited)::

    dddq_max = 5000.0   # rad/s^3, |a_k - a_{k-1}| <= dddq_max dt

the flag of a settle set (:mod:`verify.sets.definition`: the settling bounds
``core.acc_bounds(..., settle=True)`` are under test; refused with error bounds)::

    settle = true

a velocity envelope of libfranka's form on a jerk set (:mod:`verify.models.envelope.keys`;
``envelope_margin`` optional, default 1e-3)::

    envelope_v_max = 2.62     # rad/s, V
    envelope_offset = 0.3     # rad/s
    envelope_decel = 6.0      # rad/s^2
    envelope_q_upper = 2.7501 # rad
    envelope_q_lower = -2.7501
    envelope_margin = 1e-3    # rad/s

the commanded quantity of a velocity-commanded joint (``command``, default
``"acceleration"``, the paper's joint; :mod:`verify.models.velocity.keys`): the velocity
command is held over each step, ``q_{k+1} = q_k + dt v_k``, and ``ddq_max`` (and
``ddq_min``) bound its change per step over ``dt``::

    command = "velocity"
    ddq_min = -4.0      # rad/s^2, optional (default -ddq_max)

and ``ddq_min``, accepted only as ``-ddq_max`` outside velocity sets: the acceleration
oracles, the sampler and the stopping horizon assume symmetric acceleration limits, so an
asymmetric set is refused there. The old
names ``accel_error``, ``position_error``, ``velocity_error`` and ``jerk_max`` are still read,
with a warning on stderr naming the new ones (:func:`load_parameter_sets`).

One table may hold several joints: fields given as lists of one length ``n`` (one value
per joint; scalars are shared) make ``n`` sets, named ``NAME_joint1`` .. ``NAME_joint<n>``,
or ``NAME_JOINT`` with a list of names ``joints = ["shoulder", ...]``
(:func:`expand_joints`)::

    [[parameter_sets]]
    name = "arm"
    joints = ["shoulder", "elbow"]
    q_min = [-2.0, -0.5]
    q_max = [2.0, 2.5]
    dq_max = [1.5, 2.0]
    ddq_max = 10.0
    dt = 0.01

Every problem raises :class:`~verify.sets.definition.ConfigError` naming the file, the table
(index and name) and the field. Without a file, :func:`default_parameter_sets` gives the
paper's sets (Figs. 1, 3, 4), the seven Baxter right-arm joints at two time steps and one
set that violates condition (11), the robust sets, the jerk sets of
:func:`verify.models.jerk_limited.sets.jerk_parameter_sets`, the settle sets of
:func:`verify.models.settle.sets.settle_parameter_sets`, the velocity sets of
:func:`verify.models.velocity.sets.velocity_parameter_sets` and the envelope sets of
:func:`verify.models.envelope.sets.envelope_parameter_sets`.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

from verify.claims import paper as paper_claims
from verify.formatting import shortened
from verify.models.envelope.keys import ENVELOPE_FIELDS
from verify.models.jerk_limited.keys import JERK_FIELD
from verify.models.robust.keys import ERROR_FIELDS
from verify.models.settle.keys import SETTLE_FIELD, settles
from verify.models.velocity.keys import COMMAND_FIELD, DDQ_MIN_FIELD, VELOCITY
from verify.sets.definition import FIELDS, ConfigError, ParameterSet, finite_float

#: Acceleration limit of the Baxter sets [rad/s^2]: the paper's Fig. 4 value (Section V-A
#: uses ddq_max = 12 rad/s^2 for the first joint; the URDF has no acceleration limits).
BAXTER_DDQ_MAX = 12.0
#: Control time steps of the Baxter sets [s]: the paper's 0.01 s and twice it.
BAXTER_TIME_STEPS = (0.01, 0.02)

#: The largest configuration file read [bytes] (a thousand sets take about 130 kB).
MAX_CONFIG_BYTES = 1 << 24
#: Top-level keys a configuration file may hold.
TOP_LEVEL_KEYS = ("parameter_sets",)
#: The optional keys by the names of :class:`core.JointLimits` (``dddq_max``) and
#: :class:`core.ErrorBounds` (``ddq``, ``q``, ``dq`` errors), each the
#: :class:`~verify.sets.definition.ParameterSet` field it fills.
API_KEYS = {
    "ddq_error": "accel_error",
    "q_error": "position_error",
    "dq_error": "velocity_error",
    "dddq_max": JERK_FIELD,
}
#: The old names of those keys (the field names), still read with a deprecation note.
DEPRECATED_KEYS = {field: key for key, field in API_KEYS.items()}
#: The velocity envelope's keys (:mod:`verify.models.envelope.keys`), each its own field.
ENVELOPE_KEYS = {key: key for key in ENVELOPE_FIELDS}
#: Every optional key a set's table may hold, mapped to the field it fills.
OPTIONAL_KEYS = {
    **API_KEYS,
    **{old: API_KEYS[new] for old, new in DEPRECATED_KEYS.items()},
    **ENVELOPE_KEYS,
}
#: ``core.JointLimits.ddq_min``: accepted when it is ``-ddq_max`` (the only case certified).
DDQ_MIN_KEY = "ddq_min"
#: The optional list of joint names of a per-joint table.
JOINTS_KEY = "joints"
#: The optional flag of a settle set, a boolean (:data:`verify.models.settle.keys.SETTLE_FIELD`).
SETTLE_KEY = SETTLE_FIELD
#: The optional commanded quantity, a string (:data:`verify.models.velocity.keys.COMMAND_FIELD`).
COMMAND_KEY = COMMAND_FIELD


def _where(path, index: int | None, table) -> str:
    """``PATH: parameter_sets[INDEX] (name NAME)``, or ``PATH: set NAME`` for a table built in
    code (``index`` ``None``)."""
    name = table.get("name") if isinstance(table, dict) else None
    named = isinstance(name, str) and name
    if index is None:
        return f"{path}: set {name!r}" if named else str(path)
    label = f"parameter_sets[{index}]"
    if named:
        label += f" (name {name!r})"
    return f"{path}: {label}"


def joint_set_name(name: str, joint: str) -> str:
    """The name of a joint's set: ``NAME_JOINT``, or ``JOINT`` when it already starts with
    ``NAME_`` (robot ``panda``, joint ``panda_joint1``: ``panda_joint1``)."""
    return joint if joint.startswith(f"{name}_") else f"{name}_{joint}"


def _joint_names(where: str, table: dict) -> list[str] | None:
    """The ``joints`` list of a table (``None`` if absent): distinct non-empty strings."""
    joints = table.get(JOINTS_KEY)
    if joints is None:
        return None
    if (
        not isinstance(joints, list)
        or not joints
        or not all(isinstance(j, str) and j.strip() for j in joints)
    ):
        raise ConfigError(f"{where}: field {JOINTS_KEY!r} must be a non-empty list of names")
    if len(set(joints)) != len(joints):
        raise ConfigError(f"{where}: field {JOINTS_KEY!r} names a joint twice: {joints}")
    return joints


def expand_joints(path, index: int | None, table: dict) -> list[dict]:
    """One table per joint: a table whose fields are lists of one length ``n`` (scalars are
    shared by every joint), or with a ``joints`` list of ``n`` names, stands for ``n`` sets,
    named ``NAME_JOINT`` (:func:`joint_set_name`) or, without ``joints``, ``NAME_joint1`` ..
    ``NAME_joint<n>``. A table of scalars without ``joints`` is one set, itself."""
    where = _where(path, index, table)
    joints = _joint_names(where, table)
    lists = {key: value for key, value in table.items() if isinstance(value, list)}
    lists.pop(JOINTS_KEY, None)
    if joints is None and not lists:
        return [table]
    lengths = {key: len(value) for key, value in lists.items()}
    if joints is not None:
        lengths[JOINTS_KEY] = len(joints)
    if len(set(lengths.values())) != 1:
        raise ConfigError(f"{where}: per-joint lists of different lengths {lengths}")
    (n,) = set(lengths.values())
    if n == 0:
        raise ConfigError(f"{where}: per-joint lists are empty")
    name = _check_name(where, table.get("name"))
    names = (
        [joint_set_name(name, j) for j in joints]
        if joints
        else [f"{name}_joint{i + 1}" for i in range(n)]
    )
    scalars = {key: value for key, value in table.items() if key not in lengths}
    return [
        {**scalars, **{key: value[i] for key, value in lists.items()}, "name": names[i]}
        for i in range(n)
    ]


def _check_name(where: str, name) -> str:
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{where}: field 'name' must be a non-empty string, got {name!r}")
    return name


def _check_number(where: str, key: str, value) -> None:
    shown = shortened(repr(value))
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(
            f"{where}: field {key!r} must be a number, got {type(value).__name__} {shown}"
        )
    if finite_float(value) is None:
        raise ConfigError(f"{where}: field {key!r} must be finite in a float, got {shown}")


def _check_table(path, index: int | None, table) -> ParameterSet:
    """Validate one set's table (one joint, scalars) field by field."""
    where = _where(path, index, table)
    for field in FIELDS:
        if field not in table:
            raise ConfigError(f"{where}: missing key {field!r}")
    name = _check_name(where, table["name"])
    optional = [key for key in (*OPTIONAL_KEYS, DDQ_MIN_KEY) if key in table]
    for key in (*FIELDS[1:], *optional):
        _check_number(where, key, table[key])
    if table["q_min"] >= table["q_max"]:
        raise ConfigError(
            f"{where}: field 'q_min' must be < q_max, got q_min={table['q_min']} >= "
            f"q_max={table['q_max']}"
        )
    jerk = [key for key in optional if OPTIONAL_KEYS.get(key) == JERK_FIELD]
    for key in ("dq_max", "ddq_max", "dt", *jerk):
        if table[key] <= 0:
            raise ConfigError(f"{where}: field {key!r} must be positive, got {table[key]}")
    for key in (k for k in optional if OPTIONAL_KEYS.get(k) in ERROR_FIELDS):
        if table[key] < 0:
            raise ConfigError(f"{where}: field {key!r} must be >= 0, got {table[key]}")
    velocity = table.get(COMMAND_KEY) == VELOCITY
    if DDQ_MIN_KEY in table and not velocity and table[DDQ_MIN_KEY] != -table["ddq_max"]:
        raise ConfigError(
            f"{where}: {DDQ_MIN_KEY} = {table[DDQ_MIN_KEY]} differs from -ddq_max = "
            f"{-table['ddq_max']}: certify checks symmetric acceleration limits only (the "
            "oracles' near-limit frame, the sampler and the stopping horizon assume "
            "ddq_min = -ddq_max); leave ddq_min out or set it to -ddq_max, or certify a "
            f"velocity-commanded joint ({COMMAND_KEY} = {VELOCITY!r})"
        )
    values = {field: table[field] for field in FIELDS}
    values.update({OPTIONAL_KEYS[key]: table[key] for key in optional if key != DDQ_MIN_KEY})
    if SETTLE_KEY in table:
        if not isinstance(table[SETTLE_KEY], bool):
            raise ConfigError(
                f"{where}: field {SETTLE_KEY!r} must be true or false, got "
                f"{shortened(repr(table[SETTLE_KEY]))}"
            )
        values[SETTLE_FIELD] = table[SETTLE_KEY]
    if COMMAND_KEY in table:
        values[COMMAND_FIELD] = table[COMMAND_KEY]
    if velocity and DDQ_MIN_KEY in table:
        values[DDQ_MIN_FIELD] = table[DDQ_MIN_KEY]
    try:
        return ParameterSet(**values)
    except ConfigError as error:  # anything ParameterSet checks beyond the above
        detail = str(error).removeprefix(f"parameter set {name!r}: ")
        raise ConfigError(f"{where}: {detail}") from None


def _check_keys(path, index: int | None, table) -> None:
    """Refuse a non-table, unknown keys, and a field given by its old and new names."""
    where = _where(path, index, table)
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: expected a table, got {type(table).__name__}")
    extra = {DDQ_MIN_KEY, JOINTS_KEY, SETTLE_KEY, COMMAND_KEY}
    unknown = sorted(set(table) - set(FIELDS) - set(OPTIONAL_KEYS) - extra)
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {unknown}; a parameter set has exactly {list(FIELDS)} "
            "and optionally "
            f"{[*API_KEYS, *ENVELOPE_KEYS, SETTLE_KEY, COMMAND_KEY, DDQ_MIN_KEY, JOINTS_KEY]}"
        )
    for old, new in DEPRECATED_KEYS.items():
        if old in table and new in table:
            raise ConfigError(f"{where}: {old!r} is the old name of {new!r}; give only {new!r}")


def _check_tables(path, index: int | None, table) -> list[ParameterSet]:
    """The sets of one ``[[parameter_sets]]`` table (one per joint of a per-joint table)."""
    _check_keys(path, index, table)
    return [_check_table(path, index, one) for one in expand_joints(path, index, table)]


def deprecated_keys(data: dict) -> list[str]:
    """The old key names (:data:`DEPRECATED_KEYS`) a parsed document uses."""
    tables = data.get("parameter_sets")
    tables = tables if isinstance(tables, list) else []
    return sorted(
        {key for t in tables if isinstance(t, dict) for key in t if key in DEPRECATED_KEYS}
    )


def check_unique(
    sets: list[ParameterSet], where: str = "parameter sets", tables: list[int] | None = None
) -> list[ParameterSet]:
    """Refuse two sets with the same name (names key the store and the certificate); the
    message names the index of each set's table (``tables``, default: the set's own)."""
    tables = list(range(len(sets))) if tables is None else tables
    seen: dict[str, int] = {}
    for index, params in zip(tables, sets, strict=True):
        if params.name in seen:
            raise ConfigError(
                f"{where}: parameter_sets[{index}]: duplicate name {params.name!r} "
                f"(already used by parameter_sets[{seen[params.name]}])"
            )
        seen[params.name] = index
    return sets


def parse_parameter_sets(data: dict, path: str | Path = "<config>") -> list[ParameterSet]:
    """Parameter sets from an already parsed TOML document."""
    unknown = sorted(set(data) - set(TOP_LEVEL_KEYS))
    if unknown:
        raise ConfigError(
            f"{path}: unknown top-level key(s) {unknown}; expected [[parameter_sets]] tables"
        )
    tables = data.get("parameter_sets")
    if tables is None:
        raise ConfigError(f"{path}: no [[parameter_sets]] table")
    if not isinstance(tables, list) or not tables:
        raise ConfigError(f"{path}: 'parameter_sets' must be a non-empty array of tables")
    indexed = [(i, p) for i, table in enumerate(tables) for p in _check_tables(path, i, table)]
    return check_unique([p for _, p in indexed], str(path), [i for i, _ in indexed])


def parse_joint_table(table: dict, where: str) -> list[ParameterSet]:
    """The sets of one table built in code (a robot's per-joint lists, :mod:`verify.sets.robot`),
    checked as a file's table; messages start with ``where``."""
    return check_unique(_check_tables(where, None, table), where)


def load_parameter_sets(path: str | Path) -> list[ParameterSet]:
    """Read and validate a TOML file of ``[[parameter_sets]]`` tables.

    Every failure -- missing, a directory, unreadable, binary or not UTF-8, invalid or too
    deeply nested TOML, a bad field -- is a :class:`ConfigError` naming the file.
    """
    path = Path(path)
    if "\x00" in str(path):
        raise ConfigError(f"{str(path)!r}: a file name cannot hold a NUL character")
    if path.is_dir():
        raise ConfigError(f"{path}: is a directory, not a configuration file")
    try:
        with path.open("rb") as file:
            raw = file.read(MAX_CONFIG_BYTES + 1)  # never all of an endless device
        if len(raw) > MAX_CONFIG_BYTES:
            raise ConfigError(f"{path}: larger than {MAX_CONFIG_BYTES} bytes, not a configuration")
        data = tomllib.loads(raw.decode("utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: configuration file not found") from None
    except OSError as error:
        raise ConfigError(f"{path}: cannot read the configuration ({error.strerror})") from None
    except UnicodeDecodeError as error:
        raise ConfigError(
            f"{path}: not a UTF-8 text file (byte {error.start}); a configuration is TOML"
        ) from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: invalid TOML: {error}") from None
    except RecursionError:
        raise ConfigError(f"{path}: invalid TOML: nested too deeply") from None
    sets = parse_parameter_sets(data, path)
    old = deprecated_keys(data)
    if old:
        print(
            f"warning: {path}: deprecated key(s) {old}: write "
            f"{[DEPRECATED_KEYS[key] for key in old]} (the names of core.JointLimits and "
            "core.ErrorBounds)",
            file=sys.stderr,
        )
    return sets


def paper_parameter_sets() -> list[ParameterSet]:
    """The parameter sets of the paper's figures.

    * ``fig1``: Fig. 1 gives no time step; 0.01 s (the paper's control step, Section V) is
      used.
    * ``fig3``: Fig. 3, exactly as printed (dt = 0.1 s).
    * ``fig4``: Fig. 4 gives only ``q_max = 2`` rad for the first Baxter joint; the symmetric
      ``q_min = -2`` rad is used (the lower limit is never approached in that scenario).
    """
    return [paper_claims.FIG1, paper_claims.FIG3, paper_claims.FIG4]


def baxter_parameter_sets(
    side: str = "right",
    ddq_max: float = BAXTER_DDQ_MAX,
    time_steps: tuple[float, ...] = BAXTER_TIME_STEPS,
) -> list[ParameterSet]:
    """One set per Baxter arm joint and time step, with the URDF position/velocity limits.

    The limits are read through :func:`controllers.robot.baxter_arm` and
    :func:`controllers.robot.arm_limits`; the URDF has no acceleration limits, so every
    joint gets ``ddq_max`` (default 12 rad/s^2, the paper's Fig. 4 value).
    """
    from controllers.robot import arm_joint_names, arm_limits, baxter_arm

    limits = arm_limits(baxter_arm(side), ddq_max)
    sets = []
    for dt in time_steps:
        for j, joint in enumerate(arm_joint_names(side)):
            sets.append(
                ParameterSet(
                    f"baxter_{joint}_dt{dt:g}",
                    q_min=float(limits.q_min[j]),
                    q_max=float(limits.q_max[j]),
                    dq_max=float(limits.dq_max[j]),
                    ddq_max=float(limits.ddq_max[j]),
                    dt=dt,
                )
            )
    return sets


def violating_parameter_set() -> ParameterSet:
    """A set outside condition (11): ``dq_max = 0.5 < dt ddq_max = 1``.

    With ``q`` in [-0.05, 0.05] rad and dt = 0.1 s, ``V`` is strictly smaller than ``Vc``;
    the campaign measures how far Algorithm 3 is from (4) there instead of assuming it.
    """
    params = ParameterSet("violates_11", q_min=-0.05, q_max=0.05, dq_max=0.5, ddq_max=10.0, dt=0.1)
    assert not params.condition_11
    return params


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


def default_parameter_sets() -> list[ParameterSet]:
    """The built-in campaign: 3 paper sets, 14 Baxter sets, 1 set violating (11), the
    5 robust sets of :func:`robust_parameter_sets`, the 16 jerk sets of
    :func:`verify.models.jerk_limited.sets.jerk_parameter_sets` (one outside the jerk condition),
    the settle sets of :func:`verify.models.settle.sets.settle_parameter_sets`, the 27
    velocity sets of :func:`verify.models.velocity.sets.velocity_parameter_sets` and the 9
    envelope sets of :func:`verify.models.envelope.sets.envelope_parameter_sets`."""
    from verify.models.envelope.sets import envelope_parameter_sets
    from verify.models.jerk_limited.sets import jerk_parameter_sets
    from verify.models.settle import sets as settle_sets
    from verify.models.velocity.sets import velocity_parameter_sets

    sets = [
        *paper_parameter_sets(),
        *baxter_parameter_sets(),
        violating_parameter_set(),
        *robust_parameter_sets(),
        *jerk_parameter_sets(),
        *settle_sets.settle_parameter_sets(),
        *settle_sets.jerk_settle_parameter_sets(),
        *velocity_parameter_sets(),
        *envelope_parameter_sets(),
    ]
    return check_unique(sets, "built-in parameter sets")


def parameter_sets_to_toml(sets: list[ParameterSet]) -> str:
    """Serialise parameter sets in the format :func:`load_parameter_sets` reads."""
    lines = []
    for params in sets:
        lines.append("[[parameter_sets]]")
        lines.append(f'name = "{params.name}"')
        for field in FIELDS[1:]:
            lines.append(f"{field} = {getattr(params, field)!r}")
        for key, field in API_KEYS.items():
            value = getattr(params, field)
            if value:
                lines.append(f"{key} = {value!r}")
        for key in ENVELOPE_KEYS:
            if key in params.options:
                lines.append(f"{key} = {params.options[key]!r}")
        if settles(params):
            lines.append(f"{SETTLE_KEY} = true")
        if COMMAND_FIELD in params.options:
            lines.append(f'{COMMAND_KEY} = "{params.options[COMMAND_FIELD]}"')
        if DDQ_MIN_FIELD in params.options:
            lines.append(f"{DDQ_MIN_KEY} = {params.options[DDQ_MIN_FIELD]!r}")
        lines.append("")
    return "\n".join(lines)
