"""Settle sets in configuration files, the built-in settle sets and what is refused."""

import pytest

from verify.models.jerk_limited.keys import has_jerk
from verify.models.robust.keys import is_robust
from verify.models.settle.sets import settle_parameter_sets
from verify.sets.config_file import load_parameter_sets, parameter_sets_to_toml
from verify.sets.definition import ConfigError, ParameterSet

TABLE = """
[[parameter_sets]]
name = "s"
q_min = -1.0
q_max = 1.0
dq_max = 2.0
ddq_max = 10.0
dt = 0.01
"""


def load(tmp_path, extra: str):
    path = tmp_path / "c.toml"
    path.write_text(TABLE + extra, encoding="utf-8")
    return load_parameter_sets(path)


def test_the_settle_key_round_trips(tmp_path):
    (params,) = load(tmp_path, "settle = true\n")
    assert params.settle and not is_robust(params) and not has_jerk(params)
    assert params.to_dict()["settle"] is True
    text = parameter_sets_to_toml([params])
    assert "settle = true" in text
    path = tmp_path / "again.toml"
    path.write_text(text, encoding="utf-8")
    assert load_parameter_sets(path) == [params]
    (plain,) = load(tmp_path, "settle = false\n")
    assert not plain.settle and "settle" not in plain.to_dict()
    assert "settle" not in parameter_sets_to_toml([plain])


@pytest.mark.parametrize("value", ['"yes"', "1", "1.0"])
def test_the_settle_key_is_a_boolean(tmp_path, value):
    with pytest.raises(ConfigError, match=r"parameter_sets\[0\] \(name 's'\).*'settle'.*true or"):
        load(tmp_path, f"settle = {value}\n")


@pytest.mark.parametrize("errors", ["ddq_error = 0.5", "q_error = 1e-3", "dq_error = 1e-2"])
def test_robust_settle_sets_are_refused(tmp_path, errors):
    with pytest.raises(ConfigError, match="settle cannot be combined with error bounds"):
        load(tmp_path, f"settle = true\n{errors}\n")
    with pytest.raises(ConfigError, match="no robust settling bounds"):
        ParameterSet("r", -1.0, 1.0, 2.0, 10.0, 0.01, accel_error=0.5, settle=True)


def test_the_built_in_settle_sets():
    """The Fig. 4 joint (the paper's Baxter-like joint: q_max = 2 rad, 2 rad/s, 12 rad/s^2,
    10 ms) and Panda joint 7 at 1 kHz (Franka's published limits), named as settle sets."""
    sets = {p.name: p for p in settle_parameter_sets()}
    fig4, panda = sets["fig4_settle"], sets["panda_joint7_settle"]
    assert (fig4.q_min, fig4.q_max, fig4.dq_max, fig4.ddq_max, fig4.dt) == (
        -2.0,
        2.0,
        2.0,
        12.0,
        0.01,
    )
    assert (panda.q_max, panda.dq_max, panda.ddq_max, panda.dt) == (2.8973, 2.61, 20.0, 0.001)
    assert all(p.settle and p.name.endswith("_settle") and p.condition_11 for p in sets.values())
    assert not any(has_jerk(p) for p in sets.values())
