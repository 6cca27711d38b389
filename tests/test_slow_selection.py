"""The ``slow`` selection: modules mark themselves, and a long unmarked module is named."""

from __future__ import annotations

import ast

from tests.conftest import TESTS, unmarked_slow_modules


def _marks_itself_slow(path) -> bool:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(
            isinstance(target, ast.Name) and target.id == "pytestmark" for target in node.targets
        ):
            return "slow" in ast.unparse(node.value)
    return False


def test_the_solver_and_campaign_modules_mark_themselves_slow():
    marked = {path.relative_to(TESTS).as_posix() for path in TESTS.rglob("test_*.py")}
    marked = {name for name in marked if _marks_itself_slow(TESTS / name)}
    for expected in ("verify/test_campaign.py", "verify/test_oracles.py", "verify/test_report.py"):
        assert expected in marked
    assert "core/test_limits.py" not in marked


def test_a_long_unmarked_module_is_named_and_its_slowest_test_is_left_out():
    durations = {
        "tests/a.py": [9.0, 9.0, 12.0],  # 18 s without its slowest test
        "tests/b.py": [40.0, 0.1],  # one slow first call (compilation): 0.1 s
        "tests/c.py": [30.0, 30.0],  # marked
        "tests/d.py": [6.0, 5.0, 5.5],  # 10.5 s
    }
    late = unmarked_slow_modules(durations, marked={"tests/c.py"}, budget=10.0)
    assert late == [("tests/a.py", 18.0), ("tests/d.py", 10.5)]
    assert unmarked_slow_modules(durations, marked=set(durations), budget=10.0) == []
