"""Shared test configuration: explicit, deterministic hypothesis profiles, and the ``slow``
marker.

``HYPOTHESIS_PROFILE=ci`` (what ``make test`` sets) derandomizes every property so that CI
runs are reproducible; ``dev`` explores more examples with fresh randomness.

A module whose tests run numerical oracles, campaigns, Dask clusters, subprocesses, whole
scenarios or the report's stages marks itself ``pytestmark = pytest.mark.slow``. ``make check``
runs the others (``pytest -m "not slow"``), ``make test`` all of them. So that a slow module
that forgets its mark does not join ``make check`` unnoticed, a run's summary names every
unmarked module whose tests, its slowest one left out, took longer than
:data:`UNMARKED_BUDGET` seconds together (the slowest may be the one that compiles the
kernel on a cold numba cache, which says nothing about the module).
"""

import os
from pathlib import Path

from hypothesis import HealthCheck, settings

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


#: Seconds of test time (a module's slowest test left out) above which a module not marked
#: ``slow`` is named in the summary.
UNMARKED_BUDGET = 20.0


def unmarked_slow_modules(
    durations: dict[str, list[float]], marked: set[str], budget: float = UNMARKED_BUDGET
) -> list[tuple[str, float]]:
    """The modules not in ``marked`` whose test durations, the slowest left out, sum to more
    than ``budget``, slowest first: the ones that belong to the ``slow`` selection but do not
    say so."""
    late = [
        (module, sum(seconds) - max(seconds))
        for module, seconds in durations.items()
        if module not in marked and seconds
    ]
    return sorted(((m, s) for m, s in late if s > budget), key=lambda item: -item[1])


_durations: dict[str, dict[str, float]] = {}
_marked: set[str] = set()


def pytest_collection_modifyitems(config, items):
    _marked.update(item.nodeid.split("::")[0] for item in items if item.get_closest_marker("slow"))


def pytest_runtest_logreport(report):
    tests = _durations.setdefault(report.nodeid.split("::")[0], {})
    tests[report.nodeid] = tests.get(report.nodeid, 0.0) + report.duration


def pytest_terminal_summary(terminalreporter):
    durations = {module: list(tests.values()) for module, tests in _durations.items()}
    late = unmarked_slow_modules(durations, _marked)
    if late:
        terminalreporter.section("modules not marked slow that ran long")
        for module, seconds in late:
            terminalreporter.write_line(
                f"{module}: {seconds:.1f} s; mark it `pytestmark = pytest.mark.slow`"
            )
