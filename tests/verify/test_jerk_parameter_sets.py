"""Jerk sets in configuration files and the built-in jerk sets (Franka's published limits)."""

import pytest

from controllers.franka_limits import FR3, PANDA
from verify.models.jerk_limited.keys import has_jerk, jerk_step
from verify.models.jerk_limited.sets import jerk_parameter_sets
from verify.sets.config_file import load_parameter_sets, parameter_sets_to_toml
from verify.sets.definition import ConfigError, ParameterSet

TABLE = """
[[parameter_sets]]
name = "j"
q_min = -1.0
q_max = 1.0
dq_max = 2.0
ddq_max = 10.0
dt = 0.001
"""


def load(tmp_path, extra: str):
    path = tmp_path / "c.toml"
    path.write_text(TABLE + extra, encoding="utf-8")
    return load_parameter_sets(path)


def test_jerk_max_is_read(tmp_path):
    (params,) = load(tmp_path, "jerk_max = 5000\n")
    assert (
        params.jerk_max == 5000.0 and has_jerk(params) and jerk_step(params) == pytest.approx(5.0)
    )
    (plain,) = load(tmp_path, "")
    assert plain.jerk_max is None and not has_jerk(plain)
    assert "jerk_max" not in plain.to_dict() and params.to_dict()["jerk_max"] == 5000.0


@pytest.mark.parametrize(
    "value, words",
    [
        ("0", "must be positive"),
        ("-3.0", "must be positive"),
        ('"fast"', "must be a number"),
        ("true", "must be a number"),
        ("inf", "must be finite"),
        ("nan", "must be finite"),
    ],
)
def test_bad_jerk_max_names_the_field(tmp_path, value, words):
    with pytest.raises(
        ConfigError,
        match=rf"c\.toml: parameter_sets\[0\] \(name 'j'\).*"
        rf"'jerk_max'.*{words}",
    ):
        load(tmp_path, f"jerk_max = {value}\n")


def test_jerk_and_errors_together_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="jerk_max cannot be combined with error bounds"):
        load(tmp_path, "jerk_max = 5000\naccel_error = 1.0\n")


def test_parameter_set_checks_jerk_max_itself():
    with pytest.raises(ConfigError, match=r"jerk_max = -1.0 is outside the supported range"):
        ParameterSet("x", -1.0, 1.0, 1.0, 1.0, 0.01, jerk_max=-1.0)


def test_toml_round_trip(tmp_path):
    sets = jerk_parameter_sets()
    path = tmp_path / "jerk.toml"
    path.write_text(parameter_sets_to_toml(sets), encoding="utf-8")
    assert load_parameter_sets(path) == sets


def test_builtin_jerk_sets_carry_the_published_limits():
    sets = {p.name: p for p in jerk_parameter_sets()}
    assert len(sets) == 16
    p4 = sets["panda_joint4_jerk"]
    assert (p4.q_min, p4.q_max, p4.dq_max, p4.ddq_max, p4.jerk_max, p4.dt) == (
        -3.0718,
        -0.0698,
        2.175,
        12.5,
        6250.0,
        1e-3,
    )
    f6 = sets["fr3_joint6_jerk"]
    assert (f6.q_min, f6.q_max, f6.dq_max, f6.ddq_max, f6.jerk_max) == (
        0.5445,
        4.5169,
        4.18,
        10.0,
        5000.0,
    )
    fig4 = sets["fig4_jerk"]
    assert (fig4.q_min, fig4.q_max, fig4.dq_max, fig4.ddq_max, fig4.dt) == (-2, 2, 2, 12, 0.01)
    out = sets["violates_jerk"]
    # The recovery displacement ddq_max^3 / J^2 exceeds the range: outside the condition.
    assert out.ddq_max**3 / out.jerk_max**2 > out.q_max - out.q_min
    # Every Franka joint: J dt is the per-step change the interface checks (Panda 3.75 .. 10).
    assert {jerk_step(p) for p in sets.values() if p.name.startswith("fr3")} == {5.0}
    assert len(PANDA.q_min) == len(FR3.q_min) == 7
