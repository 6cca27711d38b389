"""``python -m verify simulate {joint-space,task-space}``: the Fig. 4 and Fig. 5 scenarios."""

from __future__ import annotations

import importlib

#: scenario -> module of controllers.scenarios exposing run(out_dir, quick) -> dict
SCENARIOS = {
    "joint-space": "controllers.scenarios.joint_space",
    "task-space": "controllers.scenarios.task_space",
}


def add_arguments(parser) -> None:
    parser.add_argument("scenario", choices=sorted(SCENARIOS), help="which scenario to run")
    parser.add_argument("--quick", action="store_true", help="shorter run for smoke tests")


def run(args) -> int:
    scenario = importlib.import_module(SCENARIOS[args.scenario])
    summary = scenario.run(args.out, quick=args.quick)
    print(scenario.format_summary(summary))
    return 0 if summary.get("ok", True) else 1
