"""Parameter sets from TOML and the built-in defaults (verify.parameter_sets)."""

from __future__ import annotations

import pytest

from verify.parameter_set import ConfigError, ParameterSet
from verify.parameter_sets import (
    BAXTER_DDQ_MAX,
    default_parameter_sets,
    load_parameter_sets,
    parameter_sets_to_toml,
)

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
        (table(ddq_min=-5), ["unknown key", "ddq_min"]),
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
    assert len(names) == len(set(names)) == 3 + 14 + 1 + 5 + 16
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
    assert len([p for p in sets if p.jerk]) == 16
    robust = {p.name: p for p in sets if p.robust}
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
