"""The import graph of the packages: no cycles, and a report that only renders.

The graph is read from the source with :mod:`ast` (every ``import`` statement, including
those inside functions), so a lazy import counts like any other.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("core", "verify", "controllers")


def _modules() -> dict[str, Path]:
    modules = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    return modules


MODULES = _modules()


def _resolve(name: str) -> str | None:
    """The module of ours that ``import name`` loads (``None`` for third-party ones)."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def imports(module: str) -> set[str]:
    """The modules of ours imported anywhere in ``module``."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                anchor = anchor[: len(anchor) - node.level + 1]
                base = ".".join([*anchor, base] if base else anchor)
            names = [f"{base}.{alias.name}" for alias in node.names]
        else:
            continue
        for name in names:
            target = _resolve(name)
            if target is not None and target != module:
                found.add(target)
    return found


GRAPH = {module: imports(module) for module in MODULES}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as a list of modules, or ``None`` (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for succ in sorted(graph.get(node, ())):
            if state.get(succ) == 1:
                return [*stack[stack.index(succ) :], succ]
            if succ not in state and (cycle := visit(succ)):
                return cycle
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_find_cycle_finds_a_known_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_the_import_graph_has_no_cycle():
    assert find_cycle(GRAPH) is None


def _reachable(module: str) -> set[str]:
    seen, todo = set(), [module]
    while todo:
        for succ in GRAPH[todo.pop()]:
            if succ not in seen:
                seen.add(succ)
                todo.append(succ)
    return seen


def test_core_imports_neither_verify_nor_controllers():
    for module in (m for m in MODULES if m.split(".")[0] == "core"):
        assert not {m.split(".")[0] for m in GRAPH[module]} - {"core"}, module


def test_controllers_never_import_verify():
    for module in (m for m in MODULES if m.split(".")[0] == "controllers"):
        assert not any(m.split(".")[0] == "verify" for m in GRAPH[module]), module


@pytest.mark.parametrize(
    "forbidden",
    [
        "verify.cli",
        "verify.commands",
        "verify.campaign",
        "verify.oracles",
        "verify.studies",
    ],
)
def test_the_report_imports_no_solver_cli_or_campaign(forbidden):
    report = [m for m in MODULES if m.startswith("verify.report")]
    for module in report:
        reached = _reachable(module)
        assert not any(m == forbidden or m.startswith(forbidden + ".") for m in reached), (
            module,
            sorted(m for m in reached if m.startswith(forbidden)),
        )


def test_no_report_module_imports_core():
    """The report draws the artifacts; every number of it is computed by a stage."""
    for module in (m for m in MODULES if m.startswith("verify.report")):
        assert not {m for m in GRAPH[module] if m.split(".")[0] == "core"}, module


#: The curated core API that verify and controllers may use (and the exceptions).
CORE_API = {"core", "core.paper", "core.torque"}
ALLOWED_CORE_INTERNALS = {
    ("controllers.registry", "core.limits"),
    ("controllers.robust.providers", "core.limits"),
    # the robust provider asks core which joint's robust kernel is empty, and why
    ("controllers.robust.providers", "core.robust.viability"),
    ("controllers.simulation", "core.limits"),
}


def test_public_code_uses_only_the_curated_core_api():
    for module in MODULES:
        if module.split(".")[0] == "core":
            continue
        for target in GRAPH[module]:
            if target.split(".")[0] == "core" and target not in CORE_API:
                assert (module, target) in ALLOWED_CORE_INTERNALS, (module, target)
