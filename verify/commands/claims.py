"""``python -m verify claims``: judge the paper's claims on the artifacts in ``--out``.

Reads whatever of ``certificate.json``, ``joint_space.json`` (and its trajectories),
``task_space.json``, ``benchmarks.json`` and ``joint_space_jerk.json`` is there (a claim
whose artifact is absent is ``not measured``), computes the Fig. 3 region map and writes
``claims.json``.
"""

from __future__ import annotations

import sys


def add_arguments(parser) -> None:
    pass


def run(args) -> int:
    import numpy as np

    from verify import jerk_claims, paper
    from verify.artifacts.base import ArtifactError
    from verify.artifacts.bench import BenchResults
    from verify.artifacts.certificate import Certificate
    from verify.artifacts.claims import ClaimsJudgement
    from verify.artifacts.scenarios import (
        JointSpaceJerkResults,
        JointSpaceResults,
        TaskSpaceResults,
    )
    from verify.studies.regions import region_map, region_shares

    evidence = paper.Evidence()
    for name, cls in (
        ("certificate", Certificate),
        ("joint_space", JointSpaceResults),
        ("task_space", TaskSpaceResults),
        ("benchmarks", BenchResults),
        ("joint_space_jerk", JointSpaceJerkResults),
    ):
        try:
            setattr(evidence, name, cls.read(args.out))
        except ArtifactError as error:
            print(f"claims: {error}", file=sys.stderr)
    trajectories = args.out / JointSpaceResults.TRAJECTORIES.file
    if trajectories.is_file():
        with np.load(trajectories) as data:
            evidence.joint_space_trajectories = {key: data[key] for key in data.files}
    evidence.fig3_shares = region_shares(region_map(paper.FIG3.limits, paper.FIG3.dt)[2])
    verdicts = paper.judge_claims(evidence)
    verdicts += [claim.verdict(evidence) for claim in jerk_claims.CLAIMS]
    judgement = ClaimsJudgement(verdicts, evidence.fig3_shares)
    path = judgement.write(args.out)
    tally = ", ".join(f"{v} {k}" for k, v in judgement.tally().items())
    print(f"claims: {tally}; wrote {path}")
    return 0
