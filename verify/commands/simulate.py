"""``python -m verify simulate {joint-space,task-space,joint-space-jerk,fr3,ik}``: the Fig. 4 and
Fig. 5 scenarios, the jerk-limited Panda, the FR3 with its velocity envelope, and differential
IK on a velocity-commanded Panda.

Runs the scenario of :mod:`controllers.scenarios` and writes its artifact
(``joint_space.json``, ``task_space.json``, ``joint_space_jerk.json``, ``fr3.json`` or
``ik.json``) and
trajectories (``.npz``), both written atomically. Exits 1 when a method raised (it is recorded
in the artifact), 2 at once when an optional peer the scenario compares (klimits, Ruckig;
pink, mink, MuJoCo and their QP solvers, which the IK scenario checks per method) is not
installed (the message names the extra, :mod:`controllers.peers`), 0 otherwise.
"""

from __future__ import annotations

import importlib
import io

from verify.commands.options import add_qp_argument

#: scenario -> (module of controllers.scenarios, artifact class in verify.artifacts.scenarios,
#: the optional peers it runs: :mod:`controllers.peers`)
SCENARIOS = {
    "joint-space": ("controllers.scenarios.joint_space", "JointSpaceResults", ()),
    "task-space": ("controllers.scenarios.task_space", "TaskSpaceResults", ()),
    "joint-space-jerk": (
        "controllers.scenarios.joint_space_jerk",
        "JointSpaceJerkResults",
        ("klimits", "ruckig"),
    ),
    "fr3": ("controllers.scenarios.fr3", "FR3Results", ("klimits", "ruckig")),
    # its peers are checked per method by the scenario (controllers.scenarios.ik.require_peers)
    "ik": ("controllers.scenarios.ik", "IKResults", ()),
}
#: The scenarios, as ``simulate`` takes them.
CHOICES = tuple(SCENARIOS)

#: No store to keep consistent: a signal ends the command at once (:mod:`verify.interrupt`).
STOPS_AT_ONCE = True


def add_arguments(parser) -> None:
    parser.add_argument("scenario", choices=CHOICES, help="which scenario to run")
    parser.add_argument("--quick", action="store_true", help="shorter run for smoke tests")
    add_qp_argument(parser)


def run(args) -> int:
    import numpy as np

    from controllers import peers
    from controllers.qp import qp_path
    from verify.artifacts import scenarios
    from verify.output import write_file

    module, artifact, needs = SCENARIOS[args.scenario]
    peers.require(needs)  # before anything runs
    scenario = importlib.import_module(module)
    with qp_path(args.qp):
        output = scenario.run(quick=args.quick)
    cls = getattr(scenarios, artifact)
    results = cls.from_json({"schema_version": cls.SCHEMA_VERSION, **output.summary})
    path = results.write(args.out)
    buffer = io.BytesIO()
    np.savez(buffer, **output.arrays)
    write_file(args.out / cls.TRAJECTORIES.file, buffer.getvalue())
    print(scenario.format_summary(output.summary))
    print(f"wrote {path} and {args.out / cls.TRAJECTORIES.file}")
    return 0 if results.ok else 1
