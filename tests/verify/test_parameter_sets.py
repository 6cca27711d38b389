"""Parameter sets from TOML and the built-in defaults (verify.sets.config_file)."""

from __future__ import annotations

import pytest

from verify.models.envelope.keys import has_envelope
from verify.models.jerk_limited.keys import has_jerk, jerk_limits
from verify.models.robust.keys import error_bounds, is_robust
from verify.models.settle.sets import jerk_settle_parameter_sets, settle_parameter_sets
from verify.sets.config_file import (
    BAXTER_DDQ_MAX,
    default_parameter_sets,
    load_parameter_sets,
    parameter_sets_to_toml,
)
from verify.sets.definition import ConfigError, ParameterSet

GOOD = """
[[parameter_sets]]
name = "a"
q_min = -1.0
q_max = 1
dq_max = 2.0
ddq_max = 10.0
dt = 0.01

[[parameter_sets]]
name = "b"
q_min = -0.5
q_max = 0.5
dq_max = 2.0
ddq_max = 10.0
dt = 0.1
"""


def write(tmp_path, text: str):
    path = tmp_path / "sets.toml"
    path.write_text(text)
    return path


def test_loads_valid_file(tmp_path):
    sets = load_parameter_sets(write(tmp_path, GOOD))
    assert [p.name for p in sets] == ["a", "b"]
    assert sets[0] == ParameterSet("a", -1.0, 1.0, 2.0, 10.0, 0.01)
    assert isinstance(sets[0].q_max, float)


def table(**fields) -> str:
    body = {"name": '"x"', "q_min": -1, "q_max": 1, "dq_max": 2, "ddq_max": 10, "dt": 0.01}
    body.update(fields)
    lines = ["[[parameter_sets]]"] + [f"{k} = {v}" for k, v in body.items() if v is not None]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (table(dq_max=None), ["parameter_sets[0]", "'x'", "missing key 'dq_max'"]),
        (table(dq_max='"fast"'), ["parameter_sets[0]", "'dq_max'", "must be a number"]),
        (table(dt=-0.1), ["'dt'", "must be positive"]),
        (table(ddq_max=0), ["'ddq_max'", "must be positive"]),
        (table(q_min=1, q_max=1), ["'q_min'", "must be < q_max"]),
        (table(q_min=2, q_max=1), ["'q_min'", "must be < q_max"]),
        (table(dq_max="nan"), ["'dq_max'", "finite"]),
        (table(dq_max="true"), ["'dq_max'", "must be a number"]),
        (table(ddq_min=-5), ["ddq_min = -5 differs from -ddq_max = -10", "symmetric"]),
        (table(ddq_maximum=5), ["unknown key", "ddq_maximum"]),
        (table(jerk_max=5, dddq_max=5), ["'jerk_max' is the old name of 'dddq_max'"]),
        (
            table(q_min="[-1, -2]", q_max="[1, 2, 3]"),
            ["per-joint lists of different lengths", "'q_min': 2", "'q_max': 3"],
        ),
        (table(joints='["a"]', q_min="[-1, -2]"), ["different lengths", "'joints': 1"]),
        (table(joints='["a", "a"]'), ["'joints' names a joint twice"]),
        (table(joints="[]"), ["'joints' must be a non-empty list"]),
        (
            table(name='"a"', q_min="[-1, -2]") + table(name='"a_joint2"'),
            ["parameter_sets[1]: duplicate name 'a_joint2'", "used by parameter_sets[0]"],
        ),
        (table(q_min="[-1, 'x']", q_max="[1, 2]"), ["'x_joint2'", "'q_min' must be a number"]),
        (table(name='""'), ["'name'", "non-empty string"]),
        (table() + table(), ["parameter_sets[1]", "duplicate name 'x'", "parameter_sets[0]"]),
        ("title = 'x'\n" + table(), ["unknown top-level key", "title"]),
        ("", ["no [[parameter_sets]]"]),
        ("parameter_sets = 3\n", ["non-empty array of tables"]),
        ("[[parameter_sets]\n", ["invalid TOML"]),
    ],
)
def test_invalid_files_name_file_table_and_field(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as error:
        load_parameter_sets(path)
    message = str(error.value)
    assert str(path) in message
    for word in words:
        assert word in message


def test_second_table_is_named_in_the_error(tmp_path):
    path = write(tmp_path, table() + table(name='"y"', q_max=-3))
    with pytest.raises(ConfigError, match=r"parameter_sets\[1\] \(name 'y'\).*q_min"):
        load_parameter_sets(path)


def test_missing_file():
    with pytest.raises(ConfigError, match="not found"):
        load_parameter_sets("/nonexistent/sets.toml")


def test_defaults():
    sets = default_parameter_sets()
    names = [p.name for p in sets]
    settle = len(settle_parameter_sets()) + len(jerk_settle_parameter_sets())
    velocity = 27  # the Panda's 7 and the UR5's 6 joints at two rates, one asymmetric
    envelope = 9  # the FR3's 7 joints with its velocity envelope and 2 FR3-like joints
    assert len(names) == len(set(names)) == 3 + 14 + 1 + 5 + 16 + settle + velocity + envelope
    by_name = {p.name: p for p in sets}
    assert by_name["fig3"] == ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
    assert by_name["fig1"] == ParameterSet("fig1", -1.0, 1.0, 5.0, 15.0, 0.01)
    assert by_name["fig4"] == ParameterSet("fig4", -2.0, 2.0, 2.0, 12.0, 0.01)
    baxter = [p for p in sets if p.name.startswith("baxter_right_")]
    assert len(baxter) == 14
    assert {p.dt for p in baxter} == {0.01, 0.02}
    assert all(p.ddq_max == BAXTER_DDQ_MAX for p in baxter)
    s1 = by_name["baxter_right_s1_dt0.01"]
    assert (s1.q_min, s1.q_max, s1.dq_max) == (-2.147, 1.047, 1.5)
    violating = [p.name for p in sets if not p.condition_11]
    assert violating == ["violates_11", "violates_jerk"]
    assert len([p for p in sets if has_jerk(p) and not p.settle and not has_envelope(p)]) == 16
    assert len([p for p in sets if has_envelope(p)]) == envelope
    robust = {p.name: p for p in sets if is_robust(p)}
    assert sorted(robust) == sorted(
        ["fig4_E5", "fig4_E20", "fig4_noise", "fig4_E20_noise", "fig5_elbow_drift"]
    )
    fig4 = by_name["fig4"]
    assert robust["fig4_E5"].accel_error == pytest.approx(0.05 * fig4.ddq_max, rel=1e-15)
    assert robust["fig4_E20"].accel_error == pytest.approx(0.20 * fig4.ddq_max, rel=1e-15)
    for name in ("fig4_E5", "fig4_E20", "fig4_noise", "fig4_E20_noise"):
        p = robust[name]
        assert (p.q_min, p.q_max, p.dq_max, p.ddq_max, p.dt) == (-2.0, 2.0, 2.0, 12.0, 0.01)
    assert (robust["fig4_noise"].accel_error, robust["fig4_noise"].position_error) == (0.0, 1e-3)
    elbow, e1 = robust["fig5_elbow_drift"], by_name["baxter_right_e1_dt0.01"]
    assert (elbow.q_min, elbow.q_max, elbow.dq_max, elbow.dt) == (
        e1.q_min,
        e1.q_max,
        e1.dq_max,
        e1.dt,
    )


def test_toml_round_trip(tmp_path):
    sets = default_parameter_sets()
    path = write(tmp_path, parameter_sets_to_toml(sets))
    assert load_parameter_sets(path) == sets


PER_JOINT = """
[[parameter_sets]]
name = "arm"
joints = ["shoulder", "arm_elbow"]
q_min = [-2.0, -0.5]
q_max = [2.0, 2.5]
dq_max = [1.5, 2.0]
ddq_max = 10.0
ddq_min = -10.0
dt = 0.01
"""

ONE_PER_TABLE = """
[[parameter_sets]]
name = "arm_shoulder"
q_min = -2.0
q_max = 2.0
dq_max = 1.5
ddq_max = 10.0
dt = 0.01

[[parameter_sets]]
name = "arm_elbow"
q_min = -0.5
q_max = 2.5
dq_max = 2.0
ddq_max = 10.0
dt = 0.01
"""


def test_a_per_joint_table_is_one_set_per_joint(tmp_path, capsys):
    """A table of per-joint lists gives the sets of one table per joint (a joint name that
    already starts with the table's name is not prefixed twice)."""
    per_joint = load_parameter_sets(write(tmp_path, PER_JOINT))
    assert per_joint == load_parameter_sets(write(tmp_path, ONE_PER_TABLE))
    assert capsys.readouterr().err == ""


def test_per_joint_lists_without_names_number_the_joints(tmp_path):
    text = table(q_min="[-1, -0.5, -0.2]", dq_max="[2, 3, 4]", jerk_max=None)
    sets = load_parameter_sets(write(tmp_path, text))
    assert [p.name for p in sets] == ["x_joint1", "x_joint2", "x_joint3"]
    assert [(p.q_min, p.q_max, p.dq_max) for p in sets] == [(-1, 1, 2), (-0.5, 1, 3), (-0.2, 1, 4)]


def test_api_names_and_old_names_give_the_same_sets(tmp_path, capsys):
    """``ddq_error, q_error, dq_error`` (core.ErrorBounds) and ``dddq_max`` (core.JointLimits)
    fill the fields the old names fill; only the old names print the note, once."""
    new = load_parameter_sets(write(tmp_path, table(ddq_error=0.6, q_error=1e-3, dq_error=1e-2)))
    assert capsys.readouterr().err == ""
    old = table(accel_error=0.6, position_error=1e-3, velocity_error=1e-2)
    assert load_parameter_sets(write(tmp_path, old + old.replace('"x"', '"y"')))[0] == new[0]
    errors = error_bounds(new[0])
    assert errors.ddq[0] == 0.6 and errors.q[0] == 1e-3 and errors.dq[0] == 1e-2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "deprecated" in err
    for word in ("accel_error", "ddq_error", "q_error", "dq_error", "core.ErrorBounds"):
        assert word in err
    jerk = load_parameter_sets(write(tmp_path, table(dddq_max=5000)))
    assert jerk == load_parameter_sets(write(tmp_path, table(jerk_max=5000)))
    assert jerk_limits(jerk[0]).dddq_max[0] == 5000.0
    assert "'jerk_max'" in capsys.readouterr().err


def test_toml_writes_the_api_names(tmp_path, capsys):
    sets = default_parameter_sets()
    text = parameter_sets_to_toml(sets)
    assert "dddq_max = " in text and "ddq_error = " in text and "jerk_max" not in text
    assert load_parameter_sets(write(tmp_path, text)) == sets
    assert capsys.readouterr().err == ""
