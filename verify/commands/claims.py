"""``python -m verify claims``: judge the paper's claims on the artifacts in ``--out``.

Reads whatever of ``certificate.json``, ``joint_space.json`` (and its trajectories),
``task_space.json``, ``benchmarks.json``, ``joint_space_jerk.json`` and ``regions.json`` (the
Fig. 3 region map) is there (a claim whose artifact is absent is ``not measured``) and writes
``claims.json``; with none of them there (a typo in ``--out``) it exits 2 and writes nothing.
An artifact that is there but malformed is an error (exit 2, one line), not an absent one.
"""

from __future__ import annotations

import sys
import zipfile

#: No store to keep consistent: a signal ends the command at once (:mod:`verify.interrupt`).
STOPS_AT_ONCE = True
#: ``claims`` judges what is there: ``--out`` must hold an artifact, it is never created.
MAKES_OUT_DIR = True


def add_arguments(parser) -> None:
    pass


def run(args) -> int:
    import numpy as np

    from verify.artifacts.base import Artifact, ArtifactError, MalformedArtifactError
    from verify.artifacts.bench import BenchResults
    from verify.artifacts.certificate import Certificate
    from verify.artifacts.claims import ClaimsJudgement
    from verify.artifacts.regions import RegionsStudy
    from verify.artifacts.scenarios import (
        JointSpaceJerkResults,
        JointSpaceResults,
        TaskSpaceResults,
    )
    from verify.claims import paper as paper_claims
    from verify.models.jerk_limited import claims as jerk_claims
    from verify.output import check_inputs

    def read(cls):
        try:
            return cls.read(args.out)
        except MalformedArtifactError:
            raise  # an error (exit 2), not an absent artifact to judge as "not measured"
        except ArtifactError as error:
            print(f"claims: {error}", file=sys.stderr)
            return None

    inputs: dict[str, type[Artifact]] = {
        "certificate": Certificate,
        "joint_space": JointSpaceResults,
        "task_space": TaskSpaceResults,
        "benchmarks": BenchResults,
        "joint_space_jerk": JointSpaceJerkResults,
    }
    specs = [cls.SPEC for cls in inputs.values()] + [RegionsStudy.SPEC]
    check_inputs(args.out, specs, "claims")
    evidence = paper_claims.Evidence()
    for name, cls in inputs.items():
        setattr(evidence, name, read(cls))
    trajectories = args.out / JointSpaceResults.TRAJECTORIES.file
    if trajectories.is_file():
        try:
            with np.load(trajectories) as data:
                evidence.joint_space_trajectories = {key: data[key] for key in data.files}
        except (OSError, ValueError, zipfile.BadZipFile) as error:
            raise MalformedArtifactError(
                f"`{trajectories.name}` is unreadable ({type(error).__name__}): "
                f"rerun `{JointSpaceResults.TRAJECTORIES.hint()}`"
            ) from None
    regions = read(RegionsStudy)
    if regions is not None:
        evidence.fig3_shares = regions.regions.shares()
        evidence.state_space = regions.state_space
    verdicts = paper_claims.judge_claims(evidence)
    verdicts += [claim.verdict(evidence) for claim in jerk_claims.CLAIMS]
    judgement = ClaimsJudgement(verdicts, evidence.fig3_shares)
    path = judgement.write(args.out)
    tally = ", ".join(f"{v} {k}" for k, v in judgement.tally().items())
    print(f"claims: {tally}; wrote {path}")
    return 0
