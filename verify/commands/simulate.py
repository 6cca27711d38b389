"""``python -m verify simulate {joint-space,task-space,joint-space-jerk}``: the Fig. 4 and
Fig. 5 scenarios, and the jerk-limited Panda.

Runs the scenario of :mod:`controllers.scenarios` and writes its artifact
(``joint_space.json``, ``task_space.json`` or ``joint_space_jerk.json``) and trajectories
(``.npz``). Exits 1 when a
method raised (it is recorded in the artifact), 0 otherwise.
"""

from __future__ import annotations

import importlib

from verify.commands.options import add_qp_argument

#: scenario -> (module of controllers.scenarios, artifact class in verify.artifacts.scenarios)
SCENARIOS = {
    "joint-space": ("controllers.scenarios.joint_space", "JointSpaceResults"),
    "task-space": ("controllers.scenarios.task_space", "TaskSpaceResults"),
    "joint-space-jerk": ("controllers.scenarios.joint_space_jerk", "JointSpaceJerkResults"),
}


#: No store to keep consistent: a signal ends the command at once (:mod:`verify.interrupt`).
STOPS_AT_ONCE = True


def add_arguments(parser) -> None:
    parser.add_argument("scenario", choices=sorted(SCENARIOS), help="which scenario to run")
    parser.add_argument("--quick", action="store_true", help="shorter run for smoke tests")
    add_qp_argument(parser)


def run(args) -> int:
    import numpy as np

    from controllers.qp import qp_path
    from verify.artifacts import scenarios

    module, artifact = SCENARIOS[args.scenario]
    scenario = importlib.import_module(module)
    with qp_path(args.qp):
        output = scenario.run(quick=args.quick)
    cls = getattr(scenarios, artifact)
    results = cls.from_json({"schema_version": cls.SCHEMA_VERSION, **output.summary})
    path = results.write(args.out)
    np.savez(args.out / cls.TRAJECTORIES.file, **output.arrays)
    print(scenario.format_summary(output.summary))
    print(f"wrote {path} and {args.out / cls.TRAJECTORIES.file}")
    return 0 if results.ok else 1
