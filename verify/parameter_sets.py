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

and optionally the error bounds of the robust bounds (default 0; any nonzero makes the set
robust, see :mod:`verify.parameter_set`)::

    accel_error = 0.6       # rad/s^2, |e(t)| on the applied acceleration
    position_error = 1e-3   # rad, on the measured position
    velocity_error = 1e-2   # rad/s, on the measured velocity

and optionally a jerk limit (absent: unlimited; see :mod:`verify.parameter_set`)::

    jerk_max = 5000.0       # rad/s^3, |a_k - a_{k-1}| <= jerk_max dt

Every problem raises :class:`~verify.parameter_set.ConfigError` naming the file, the table
(index and name) and the field. Without a file, :func:`default_parameter_sets` gives the
paper's sets (Figs. 1, 3, 4), the seven Baxter right-arm joints at two time steps and one
set that violates condition (11), the robust sets and the jerk sets of
:func:`verify.jerk_sets.jerk_parameter_sets`.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from pathlib import Path

from verify import paper_claims
from verify.parameter_set import ERROR_FIELDS, FIELDS, JERK_FIELD, ConfigError, ParameterSet

#: Acceleration limit of the Baxter sets [rad/s^2]: the paper's Fig. 4 value (Section V-A
#: uses ddq_max = 12 rad/s^2 for the first joint; the URDF has no acceleration limits).
BAXTER_DDQ_MAX = 12.0
#: Control time steps of the Baxter sets [s]: the paper's 0.01 s and twice it.
BAXTER_TIME_STEPS = (0.01, 0.02)

#: Top-level keys a configuration file may hold.
TOP_LEVEL_KEYS = ("parameter_sets",)


def _where(path, index: int, table) -> str:
    name = table.get("name") if isinstance(table, dict) else None
    label = f"parameter_sets[{index}]"
    if isinstance(name, str) and name:
        label += f" (name {name!r})"
    return f"{path}: {label}"


def _check_table(path, index: int, table) -> ParameterSet:
    """Validate one ``[[parameter_sets]]`` table field by field."""
    where = _where(path, index, table)
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: expected a table, got {type(table).__name__}")
    unknown = sorted(set(table) - set(FIELDS) - set(ERROR_FIELDS) - {JERK_FIELD})
    if unknown:
        raise ConfigError(
            f"{where}: unknown key(s) {unknown}; a parameter set has exactly {list(FIELDS)} "
            f"and optionally {[*ERROR_FIELDS, JERK_FIELD]}"
        )
    for field in FIELDS:
        if field not in table:
            raise ConfigError(f"{where}: missing key {field!r}")
    name = table["name"]
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{where}: field 'name' must be a non-empty string, got {name!r}")
    optional = [field for field in (*ERROR_FIELDS, JERK_FIELD) if field in table]
    for field in (*FIELDS[1:], *optional):
        value = table[field]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(
                f"{where}: field {field!r} must be a number, got {type(value).__name__} {value!r}"
            )
        if not math.isfinite(value):
            raise ConfigError(f"{where}: field {field!r} must be finite, got {value!r}")
    if table["q_min"] >= table["q_max"]:
        raise ConfigError(
            f"{where}: field 'q_min' must be < q_max, got q_min={table['q_min']} >= "
            f"q_max={table['q_max']}"
        )
    for field in ("dq_max", "ddq_max", "dt"):
        if table[field] <= 0:
            raise ConfigError(f"{where}: field {field!r} must be positive, got {table[field]}")
    if JERK_FIELD in table and table[JERK_FIELD] <= 0:
        raise ConfigError(
            f"{where}: field {JERK_FIELD!r} must be positive, got {table[JERK_FIELD]}"
        )
    for field in (f for f in optional if f in ERROR_FIELDS):
        if table[field] < 0:
            raise ConfigError(f"{where}: field {field!r} must be >= 0, got {table[field]}")
    try:
        return ParameterSet(**{field: table[field] for field in (*FIELDS, *optional)})
    except ConfigError as error:  # anything ParameterSet checks beyond the above
        detail = str(error).removeprefix(f"parameter set {name!r}: ")
        raise ConfigError(f"{where}: {detail}") from None


def check_unique(sets: list[ParameterSet], where: str = "parameter sets") -> list[ParameterSet]:
    """Refuse two sets with the same name (names key the store and the certificate)."""
    seen: dict[str, int] = {}
    for index, params in enumerate(sets):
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
    sets = [_check_table(path, index, table) for index, table in enumerate(tables)]
    return check_unique(sets, str(path))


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
            text = file.read().decode("utf-8")
        data = tomllib.loads(text)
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
    return parse_parameter_sets(data, path)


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
    sets = [replace(fig4, name=f"fig4_E{p}", accel_error=e) for p, e in errors.items()]
    sets.append(replace(fig4, name="fig4_noise", position_error=eq, velocity_error=edq))
    worst = max(FIG4_ERROR_PERCENT)
    sets.append(
        replace(
            fig4,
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
        replace(
            elbow,
            name="fig5_elbow_drift",
            ddq_max=FIG5_ELBOW_DDQ_MAX,
            accel_error=FIG5_ELBOW_DRIFT,
        )
    )
    return sets


def default_parameter_sets() -> list[ParameterSet]:
    """The built-in campaign: 3 paper sets, 14 Baxter sets, 1 set violating (11), the
    5 robust sets of :func:`robust_parameter_sets` and the 16 jerk sets of
    :func:`verify.jerk_sets.jerk_parameter_sets` (one outside the jerk condition)."""
    from verify.jerk_sets import jerk_parameter_sets

    sets = [
        *paper_parameter_sets(),
        *baxter_parameter_sets(),
        violating_parameter_set(),
        *robust_parameter_sets(),
        *jerk_parameter_sets(),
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
        for field in ERROR_FIELDS:
            if getattr(params, field):
                lines.append(f"{field} = {getattr(params, field)!r}")
        if params.jerk_max is not None:
            lines.append(f"{JERK_FIELD} = {params.jerk_max!r}")
        lines.append("")
    return "\n".join(lines)
