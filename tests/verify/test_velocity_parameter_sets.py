"""Velocity sets: the ``command`` and ``ddq_min`` keys in a configuration file (parsed,
round-tripped, bad values refused with one clear line) and the built-in sets' limits against
the published values."""

from __future__ import annotations

import math
import tomllib

import pytest

from verify.models import model_of
from verify.models.velocity.keys import ddq_min, is_velocity_set
from verify.models.velocity.sets import UR5_DDQ_MAX, velocity_parameter_sets
from verify.sets.config_file import (
    default_parameter_sets,
    load_parameter_sets,
    parameter_sets_to_toml,
    parse_parameter_sets,
)
from verify.sets.definition import ConfigError

TABLE = """
[[parameter_sets]]
name = "v"
q_min = -1.0
q_max = 1.0
dq_max = 2.0
ddq_max = 10.0
dt = 0.01
"""


def parse(extra: str):
    return parse_parameter_sets(tomllib.loads(TABLE + extra), "sets.toml")


def test_command_velocity_makes_a_velocity_set_with_asymmetric_limits():
    (params,) = parse('command = "velocity"\nddq_min = -4.0\n')
    assert is_velocity_set(params) and model_of(params).name == "velocity"
    assert ddq_min(params) == -4.0 and params.condition_11
    # the longer ramp, braking a positive command by 4 dt per step: 2 / 0.04 = 50 steps
    assert params.stopping_steps == 50 + 2
    assert parse_parameter_sets(tomllib.loads(parameter_sets_to_toml([params]))) == [params]
    (default,) = parse('command = "acceleration"\n')
    assert not default.options and model_of(default).name == "nominal"


def test_a_bad_command_is_refused_naming_the_table_and_the_values(tmp_path):
    path = tmp_path / "sets.toml"
    path.write_text(TABLE + 'command = "speed"\n')
    with pytest.raises(ConfigError) as error:
        load_parameter_sets(path)
    message = str(error.value)
    assert "parameter_sets[0] (name 'v')" in message and "'speed'" in message
    assert "['acceleration', 'velocity']" in message and "\n" not in message
    with pytest.raises(ConfigError, match="must be one of"):
        parse("command = 1\n")


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        ("ddq_min = -4.0\n", "differs from -ddq_max"),  # asymmetric, not a velocity set
        ('command = "velocity"\nddq_min = 4.0\n', "must be negative"),
        ('command = "velocity"\ndddq_max = 5000.0\n', "cannot be combined"),
        ('command = "velocity"\nsettle = true\n', "cannot be combined"),
        ('command = "velocity"\nddq_error = 0.5\n', "cannot be combined"),
    ],
)
def test_velocity_keys_refused_where_no_program_covers_them(extra, match):
    with pytest.raises(ConfigError, match=match):
        parse(extra)


def test_the_built_in_velocity_sets_carry_the_published_limits():
    sets = {p.name: p for p in velocity_parameter_sets()}
    assert len(sets) == 27 and all(is_velocity_set(p) for p in sets.values())
    assert set(sets) <= {p.name for p in default_parameter_sets()}
    # Franka's Panda: joint 4 (the elbow), position [-3.0718, -0.0698], 2.175 rad/s, 12.5 rad/s^2
    elbow = sets["panda_joint4_velocity_1khz"]
    assert (elbow.q_min, elbow.q_max, elbow.dq_max, elbow.ddq_max, elbow.dt) == (
        -3.0718,
        -0.0698,
        2.175,
        12.5,
        0.001,
    )
    panda = [sets[f"panda_joint{j}_velocity_500hz"].ddq_max for j in range(1, 8)]
    assert panda == [15, 7.5, 10, 12.5, 15, 20, 20]
    # the UR5 of example-robot-data: +-2 pi, elbow +-pi, 3.15 / 3.2 rad/s; 5 rad/s^2
    ur5 = [p for name, p in sets.items() if name.startswith("ur5_") and name.endswith("1khz")]
    assert len(ur5) == 6 and {p.ddq_max for p in ur5} == {UR5_DDQ_MAX}
    assert [p.dq_max for p in ur5] == [3.15, 3.15, 3.15, 3.2, 3.2, 3.2]
    assert sets["ur5_elbow_joint_velocity_500hz"].q_max == pytest.approx(math.pi, abs=1e-10)
    assert sets["ur5_shoulder_pan_joint_velocity_500hz"].q_max == pytest.approx(
        2 * math.pi, abs=1e-10
    )
    asymmetric = [p for p in sets.values() if ddq_min(p) != -p.ddq_max]
    assert [p.name for p in asymmetric] == ["velocity_asymmetric"]
