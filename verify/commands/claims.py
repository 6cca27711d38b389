"""``python -m verify claims``: judge the paper's claims on the artifacts in ``--out``.

Reads whatever of ``certificate.json``, ``joint_space.json`` (and its trajectories),
``task_space.json``, ``benchmarks.json``, ``joint_space_jerk.json`` and ``regions.json`` (the
Fig. 3 region map) is there (a claim whose artifact is absent is ``not measured``) and writes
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
    from verify.artifacts.regions import RegionsStudy
    from verify.artifacts.scenarios import (
        JointSpaceJerkResults,
        JointSpaceResults,
        TaskSpaceResults,
    )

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
    try:
        evidence.fig3_shares = RegionsStudy.read(args.out).regions.shares()
    except ArtifactError as error:
        print(f"claims: {error}", file=sys.stderr)
    verdicts = paper.judge_claims(evidence)
    verdicts += [claim.verdict(evidence) for claim in jerk_claims.CLAIMS]
    judgement = ClaimsJudgement(verdicts, evidence.fig3_shares)
    path = judgement.write(args.out)
    tally = ", ".join(f"{v} {k}" for k, v in judgement.tally().items())
    print(f"claims: {tally}; wrote {path}")
    return 0
