"""Robust parameter sets in a campaign: config keys, the kernel, sampler, certificate, audit.

The closed form of a robust set is :func:`core.robust_acc_bounds` and its kernel the robust
one in measured coordinates (:mod:`verify.sets.viability`); the references here are written from
eqs. (8)-(9) with the braking ``ddq_max - E`` and the four corners of the estimation box,
not taken from :mod:`verify.sets.viability`.
"""

from __future__ import annotations

import json
import math
import sqlite3
from dataclasses import replace

import numpy as np
import pytest

import core
from verify import cli
from verify.campaign import CampaignConfig
from verify.campaign.rows import closed_form
from verify.claims.paper import FIG4
from verify.models.robust.dense import RobustDenseTimeOracle
from verify.models.robust.keys import error_bounds, is_robust
from verify.models.robust.socp import RobustSocpHorizonOracle
from verify.oracles import build_oracle
from verify.oracles.socp import SocpHorizonOracle
from verify.sampling.budget import states_per_set
from verify.sampling.strata import sample_states
from verify.sets import viability as viability_set
from verify.sets.config_file import (
    FIG5_ELBOW_DDQ_MAX,
    FIG5_ELBOW_DRIFT,
    load_parameter_sets,
    parameter_sets_to_toml,
    robust_parameter_sets,
)
from verify.sets.definition import ConfigError, ParameterSet
from verify.store import STORE_NAME, row_digest

pytestmark = pytest.mark.slow

TABLE = """
[[parameter_sets]]
name = "r"
q_min = -2.0
q_max = 2.0
dq_max = 2.0
ddq_max = 12.0
dt = 0.01
"""
BOTH = replace(FIG4, name="both", accel_error=2.4, position_error=1e-3, velocity_error=1e-2)


def load(tmp_path, extra: str) -> ParameterSet:
    path = tmp_path / "sets.toml"
    path.write_text(TABLE + extra)
    (params,) = load_parameter_sets(path)
    return params


def test_error_keys_default_to_zero(tmp_path):
    params = load(tmp_path, "")
    assert (params.accel_error, params.position_error, params.velocity_error) == (0.0, 0.0, 0.0)
    assert not is_robust(params)
    assert params.condition_11 == bool(core.satisfies_discretization_condition(FIG4.limits, 0.01))


def test_error_keys_are_read(tmp_path):
    params = load(tmp_path, "accel_error = 0.6\nposition_error = 1e-3\nvelocity_error = 1\n")
    assert (params.accel_error, params.position_error, params.velocity_error) == (0.6, 1e-3, 1.0)
    assert is_robust(params)
    expected = core.satisfies_robust_discretization_condition(
        params.limits, params.dt, core.ErrorBounds(ddq=0.6, q=1e-3, dq=1.0)
    )
    assert params.condition_11 == bool(expected[0])


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        ("accel_error = -0.1\n", ["sets.toml", "parameter_sets[0] (name 'r')", "'accel_error'"]),
        ("position_error = nan\n", ["'position_error'", "finite"]),
        ('velocity_error = "0.1"\n', ["'velocity_error'", "must be a number"]),
        ("velocity_error = true\n", ["'velocity_error'", "must be a number"]),
        ("accel_err = 0.1\n", ["unknown key(s) ['accel_err']", "ddq_error"]),
        ("accel_error = 12.0\n", ["'r'", "robust kernel is empty", "braking"]),
        ("position_error = 2.1\n", ["'r'", "robust kernel is empty", "position range"]),
    ],
)
def test_invalid_error_keys_name_the_file_set_and_field(tmp_path, extra, words):
    with pytest.raises(ConfigError) as error:
        load(tmp_path, extra)
    message = str(error.value)
    for word in words:
        assert word in message, message


def test_parameter_set_validates_its_errors():
    for field in ("accel_error", "position_error", "velocity_error"):
        with pytest.raises(ConfigError, match=f"'x': {field} must be >= 0"):
            ParameterSet("x", -1.0, 1.0, 1.0, 10.0, 0.01, **{field: -1e-9})
        with pytest.raises(ConfigError, match=f"'x': {field} must be finite"):
            ParameterSet("x", -1.0, 1.0, 1.0, 10.0, 0.01, **{field: math.inf})


def test_robust_sets_round_trip_through_toml(tmp_path):
    sets = robust_parameter_sets()
    path = tmp_path / "robust.toml"
    path.write_text(parameter_sets_to_toml(sets))
    assert load_parameter_sets(path) == sets
    assert all(is_robust(p) and p.condition_11 for p in sets)


def test_outside_the_robust_condition_is_not_claimed():
    """Fig. 3 satisfies (11); with velocity noise 0.5 rad/s the robust analogue fails."""
    fig3 = ParameterSet("fig3", -0.5, 0.5, 2.0, 10.0, 0.1)
    noisy = replace(fig3, name="noisy", velocity_error=0.5)
    assert fig3.condition_11 and not noisy.condition_11


def test_oracle_names_select_the_robust_variant():
    socp = build_oracle("socp", BOTH, n_steps=5)
    assert type(socp) is RobustSocpHorizonOracle
    assert (socp.errors.ddq, socp.errors.q, socp.errors.dq) == (2.4, 1e-3, 1e-2)
    assert type(build_oracle("socp", FIG4, n_steps=5)) is SocpHorizonOracle
    assert type(build_oracle("dense", BOTH)) is RobustDenseTimeOracle
    assert BOTH.stopping_steps == math.ceil(2.0 / (9.6 * 0.01)) + 2


def test_robust_sets_get_twice_the_robust_horizon():
    config = CampaignConfig((FIG4, BOTH), samples=1)
    assert config.options_for(FIG4, "socp") == {"n_steps": FIG4.stopping_steps}
    assert config.options_for(BOTH, "ipopt") == {"n_steps": 2 * BOTH.stopping_steps}
    assert config.options_for(BOTH, "dense") == {}


def in_robust_kernel(q: float, dq: float, p: ParameterSet) -> bool:
    """Every corner of the estimation box in F and in (8)-(9) with braking ddq_max - E.

    A corner is its distance to each limit and its velocity: ``(q_max - q) - s eq`` for the
    sign ``s`` of its position offset (the difference to a near limit is exact).
    """
    b = p.ddq_max - p.accel_error
    for s in (-1.0, 1.0):
        room_up, room_down = (
            (p.q_max - q) - s * p.position_error,
            (q - p.q_min) + s * p.position_error,
        )
        for cv in (dq - p.velocity_error, dq + p.velocity_error):
            if min(room_up, room_down) < 0.0 or abs(cv) > p.dq_max:
                return False
            if cv > math.sqrt(2 * b * room_up) or cv < -math.sqrt(2 * b * room_down):
                return False
    return True


def test_kernel_is_the_box_in_the_robust_kernel():
    rng = np.random.default_rng(3)
    q, dq = rng.uniform(-2.05, 2.05, 4000), rng.uniform(-2.1, 2.1, 4000)
    for p in (FIG4, BOTH):
        viable = viability_set.is_viable(q, dq, p)
        expected = [in_robust_kernel(a, b, p) for a, b in zip(q, dq, strict=True)]
        assert viable.tolist() == expected
        assert np.array_equal(viability_set.viability_margin(q, dq, p) >= 0.0, viable)
    assert np.array_equal(
        viability_set.is_viable(q, dq, FIG4),
        core.is_viable(q[:, None], dq[:, None], FIG4.limits)[:, 0],
    )


def test_sampler_maps_the_strata_to_the_robust_kernel():
    sample = sample_states(BOTH, 240, seed=1)
    cf = closed_form(sample)
    strata = np.array(sample.stratum)
    counts = sample.counts()
    assert all(counts[s] > 0 for s in counts), counts
    viable = np.array(
        [in_robust_kernel(a, b, BOTH) for a, b in zip(sample.q, sample.dq, strict=True)]
    )
    np.testing.assert_array_equal(cf.viable, viable)
    assert not viable[strata == "outside"].any() and viable[strata != "outside"].all()
    cap = BOTH.dq_max - BOTH.velocity_error
    assert np.all(np.abs(sample.dq[strata == "velocity_limit"]) == cap)
    # The exact corners: the box touches (q_max, 0) (resp. (q_min, 0)), the next float beyond
    # puts its corner outside F.
    corner_q, corner_dq = sample.q[strata == "corner"], sample.dq[strata == "corner"]
    high, low = corner_q[corner_dq == -1e-2].max(), corner_q[corner_dq == 1e-2].min()
    assert (BOTH.q_max - high) - 1e-3 >= 0.0 > (BOTH.q_max - math.nextafter(high, 3.0)) - 1e-3
    assert (low - BOTH.q_min) - 1e-3 >= 0.0 > (math.nextafter(low, -3.0) - BOTH.q_min) - 1e-3
    lb, ub = core.robust_acc_bounds(
        sample.q[:, None], sample.dq[:, None], BOTH.limits, BOTH.dt, error_bounds(BOTH)
    )
    np.testing.assert_array_equal(cf.lb, lb[:, 0])
    np.testing.assert_array_equal(cf.ub, ub[:, 0])


@pytest.fixture(scope="module")
def robust_campaign(tmp_path_factory):
    """One robust set (acceleration error and state noise), 20 samples (20 states: a robust
    set gets half of --samples, but at least min(--samples, 20)), dense and SOCP."""
    root = tmp_path_factory.mktemp("robust")
    config = root / "both.toml"
    config.write_text(parameter_sets_to_toml([BOTH]))
    out = root / "run"
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", "20"]
    code = cli.main([*argv, "--workers", "1", "--oracles", "dense,socp", "--no-progress"])
    return code, out


def test_small_robust_campaign_is_certified(robust_campaign):
    code, out = robust_campaign
    assert code == 0
    cert = json.loads((out / "certificate.json").read_text())
    assert cert["certified"] is True
    (entry,) = cert["parameter_sets"]
    assert {k: entry[k] for k in ("accel_error", "position_error", "velocity_error")} == {
        "accel_error": 2.4,
        "position_error": 1e-3,
        "velocity_error": 1e-2,
    }
    assert entry["condition_11"] is True and entry["exact"] is True
    assert entry["stopping_steps"] == BOTH.stopping_steps
    for name in ("dense", "socp"):
        summary = cert["oracles"][name]
        assert summary["n_states"] == states_per_set(BOTH, 20) == 20
        assert summary["failures"] == 0
        assert summary["max_abs_err_ub"] <= summary["tolerance"]


def test_stored_closed_form_is_the_robust_one(robust_campaign):
    _, out = robust_campaign
    with sqlite3.connect(out / STORE_NAME) as connection:
        stored = connection.execute(
            "SELECT state, cf_lb, cf_ub FROM results WHERE oracle = 'dense'"
        ).fetchall()
    rows = [(json.loads(s)["q"], json.loads(s)["dq"], lb, ub) for s, lb, ub in stored]
    q, dq, lb, ub = (np.array(column, dtype=float) for column in zip(*rows, strict=True))
    robust = core.robust_acc_bounds(
        q[:, None], dq[:, None], BOTH.limits, BOTH.dt, error_bounds(BOTH)
    )
    nominal = core.acc_bounds(q[:, None], dq[:, None], BOTH.limits, BOTH.dt)
    np.testing.assert_array_equal(lb, robust[0][:, 0])
    np.testing.assert_array_equal(ub, robust[1][:, 0])
    assert np.any(ub != nominal[1][:, 0])


def test_audit_of_a_robust_set(robust_campaign, capsys, tmp_path):
    _, out = robust_campaign
    assert cli.main(["audit", "--out", str(out), "--no-progress", "--samples", "3"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    recomputed = 2 * states_per_set(BOTH, 20)  # the dense and SOCP rows of each state
    assert lines[0] == f"audit: ok closed form: {recomputed} rows recomputed, 0 differ"
    assert lines[-1] == f"audit: everything agrees ({out})"
    # A nominal closed form stored in place of the robust one (digest recomputed) is found.
    copy = tmp_path / "copy"
    copy.mkdir()
    (copy / STORE_NAME).write_bytes((out / STORE_NAME).read_bytes())
    (copy / "certificate.json").write_bytes((out / "certificate.json").read_bytes())
    with sqlite3.connect(copy / STORE_NAME) as connection:
        stored = connection.execute(
            "SELECT state_index, state, cf_ub FROM results WHERE oracle = 'dense'"
        ).fetchall()
        states = [(i, json.loads(s)["q"], json.loads(s)["dq"], ub) for i, s, ub in stored]
        nominal = {
            i: float(core.acc_bounds([[q]], [[dq]], BOTH.limits, BOTH.dt)[1][0, 0])
            for i, q, dq, _ in states
        }
        index = next(i for i, _, _, ub in states if nominal[i] != ub)
        connection.execute(
            "UPDATE results SET cf_ub = ? WHERE state_index = ?", (nominal[index], index)
        )
        names = [c[1] for c in connection.execute("PRAGMA table_info(results)")][:-1]
        rows = connection.execute(
            f"SELECT {', '.join(names)} FROM results WHERE state_index = ?", (index,)
        ).fetchall()
        for row in rows:
            connection.execute(
                "UPDATE results SET digest = ? WHERE state_index = ? AND oracle = ?",
                (row_digest(row), index, row[names.index("oracle")]),
            )
    assert cli.main(["audit", "--out", str(copy), "--no-progress", "--samples", "1"]) == 1
    failed = f"audit: FAIL closed form: {recomputed} rows recomputed, 2 differ"
    assert failed in capsys.readouterr().out


def test_elbow_drift_set_is_a_representative_error_within_the_oracles_scope(tmp_path):
    """The Fig. 5 elbow set: its E is below the largest per-step drift bound of the Fig. 5 run
    (the searched bound exceeds what the inner horizon program answers, so the set is a
    representative elbow error, not the run's bound), at most a third of its ddq_max (the inner
    program's scope), and its ddq_max at most the elbow's Algorithm 4 braking capability."""
    from controllers.scenarios import task_space

    summary = task_space.run(quick=True, cache_dir=tmp_path).summary
    drift = summary["methods"]["robust_viability"]["drift_bound_max"]["right_e1"]
    assert drift >= FIG5_ELBOW_DRIFT
    assert FIG5_ELBOW_DRIFT <= FIG5_ELBOW_DDQ_MAX / 3
    box = summary["algorithm4"]["used"]
    assert min(-box["lb"]["right_e1"], box["ub"]["right_e1"]) >= FIG5_ELBOW_DDQ_MAX
