"""Shared test configuration: explicit, deterministic hypothesis profiles, and the ``slow``
marker.

``HYPOTHESIS_PROFILE=ci`` (what ``make test`` sets) derandomizes every property so that CI
runs are reproducible; ``dev`` explores more examples with fresh randomness.

Every test of a module in :data:`SLOW_MODULES` is marked ``slow``: those run numerical
oracles, campaigns, Dask clusters, subprocesses, whole scenarios or the report's stages.
``make check`` runs the others (``pytest -m "not slow"``), ``make test`` all of them.
"""

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

SLOW_MODULES = frozenset(
    {
        "controllers/test_joint_space_jerk_scenario.py",
        "core/test_compilation.py",
        "controllers/test_scenario_joint_space.py",
        "controllers/test_scenario_task_space.py",
        "controllers/test_scenario_task_space_robust.py",
        "verify/test_audit.py",
        "verify/test_audit_forgery.py",
        "verify/test_campaign.py",
        "verify/test_certify_cli.py",
        "verify/test_command_line_process.py",
        "verify/test_dask_executor.py",
        "verify/test_drift_study.py",
        "verify/test_jerk_campaign.py",
        "verify/test_jerk_closed_form.py",
        "verify/test_lock.py",
        "verify/test_oracle_scaling.py",
        "verify/test_oracles.py",
        "verify/test_oracles_bracket.py",
        "verify/test_oracles_horizon.py",
        "verify/test_oracles_near_limits.py",
        "verify/test_reexamination.py",
        "verify/test_settle_campaign.py",
        "verify/test_reliability_cli.py",
        "verify/test_reliability_fuzz.py",
        "verify/test_report.py",
        "verify/test_robust_campaign.py",
        "verify/test_robust_oracles.py",
        "verify/test_robot_certify.py",
        "verify/test_signals.py",
    }
)
TESTS = Path(__file__).resolve().parent

settings.register_profile(
    "ci",
    derandomize=True,
    max_examples=200,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=1000, deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "slow: solvers, campaigns, clusters, subprocesses or whole scenarios"
    )


def pytest_collection_modifyitems(config, items):
    for item in items:
        module = Path(item.path).resolve()
        if module.is_relative_to(TESTS) and module.relative_to(TESTS).as_posix() in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)
