"""``python -m verify claims``: judge the paper's claims on the artifacts in ``--out``.

Reads whatever of ``certificate.json``, ``joint_space.json`` (and its trajectories),
``task_space.json`` and ``benchmarks.json`` is there (a claim whose artifact is absent is
``not measured``), computes the Fig. 3 region map and writes ``claims.json``. An artifact
that is there but malformed is an error (exit 2, one line), not an absent one.
"""

from __future__ import annotations

import sys
import zipfile


def add_arguments(parser) -> None:
    pass


def run(args) -> int:
    import numpy as np

    from verify import paper
    from verify.artifacts.base import ArtifactError, MalformedArtifactError
    from verify.artifacts.bench import BenchResults
    from verify.artifacts.certificate import Certificate
    from verify.artifacts.claims import ClaimsJudgement
    from verify.artifacts.scenarios import JointSpaceResults, TaskSpaceResults
    from verify.studies.regions import region_map, region_shares

    evidence = paper.Evidence()
    for name, cls in (
        ("certificate", Certificate),
        ("joint_space", JointSpaceResults),
        ("task_space", TaskSpaceResults),
        ("benchmarks", BenchResults),
    ):
        try:
            setattr(evidence, name, cls.read(args.out))
        except MalformedArtifactError:
            raise  # an error (exit 2), not an absent artifact to judge as "not measured"
        except ArtifactError as error:
            print(f"claims: {error}", file=sys.stderr)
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
    evidence.fig3_shares = region_shares(region_map(paper.FIG3.limits, paper.FIG3.dt)[2])
    judgement = ClaimsJudgement(paper.judge_claims(evidence), evidence.fig3_shares)
    path = judgement.write(args.out)
    tally = ", ".join(f"{v} {k}" for k, v in judgement.tally().items())
    print(f"claims: {tally}; wrote {path}")
    return 0
