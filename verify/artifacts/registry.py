"""Every file name the stages write, and the command that writes it.

A reader that finds an artifact missing names the command from here
(:meth:`ArtifactSpec.hint`); nothing is recomputed behind the user's back.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple


@dataclass(frozen=True)
class ArtifactSpec:
    """One output file and the ``python -m verify`` arguments that produce it."""

    file: str
    command: tuple[str, ...]

    def hint(self) -> str:
        """How to produce the file, for messages."""
        return f"python -m verify {' '.join(self.command)}"


CERTIFICATE = ArtifactSpec("certificate.json", ("certify",))
STORE = ArtifactSpec("campaign.sqlite", ("certify",))
#: Written only with a signing key (verify.signature); not in :data:`ALL`.
SIGNATURE = ArtifactSpec("signature.json", ("certify",))
JOINT_SPACE = ArtifactSpec("joint_space.json", ("simulate", "joint-space"))
JOINT_SPACE_TRAJECTORIES = ArtifactSpec("joint_space_trajectories.npz", ("simulate", "joint-space"))
TASK_SPACE = ArtifactSpec("task_space.json", ("simulate", "task-space"))
TASK_SPACE_TRAJECTORIES = ArtifactSpec("task_space_trajectories.npz", ("simulate", "task-space"))
JOINT_SPACE_JERK = ArtifactSpec("joint_space_jerk.json", ("simulate", "joint-space-jerk"))
JOINT_SPACE_JERK_TRAJECTORIES = ArtifactSpec(
    "joint_space_jerk_trajectories.npz", ("simulate", "joint-space-jerk")
)
FR3 = ArtifactSpec("fr3.json", ("simulate", "fr3"))
FR3_TRAJECTORIES = ArtifactSpec("fr3_trajectories.npz", ("simulate", "fr3"))
IK = ArtifactSpec("ik.json", ("simulate", "ik"))
IK_TRAJECTORIES = ArtifactSpec("ik_trajectories.npz", ("simulate", "ik"))
BENCHMARKS = ArtifactSpec("benchmarks.json", ("bench",))
HORIZON_STUDY = ArtifactSpec("horizon_study.json", ("study", "horizon"))
REGIONS = ArtifactSpec("regions.json", ("study", "regions"))
CONSERVATIVENESS = ArtifactSpec("conservativeness.json", ("study", "conservativeness"))
OUTSIDE_11 = ArtifactSpec("outside_11.json", ("study", "outside-11"))
ROBUSTNESS_COST = ArtifactSpec("robustness_cost.json", ("study", "robustness-cost"))
ROBUST_SURVIVAL = ArtifactSpec("robust_survival.json", ("study", "survival"))
DRIFT_STUDY = ArtifactSpec("drift_study.json", ("study", "drift"))
CLAIMS = ArtifactSpec("claims.json", ("claims",))
REPORT_HTML = ArtifactSpec("index.html", ("report",))
REPORT_MARKDOWN = ArtifactSpec("report.md", ("report",))
REPORT_SCREENSHOT = ArtifactSpec("report.png", ("report",))

#: The directory of the report's figures (relative to the report).
FIGURE_DIR = "figures"


class Stage(NamedTuple):
    """One command of the main job (``python -m verify all``) and whether ``all --quick``
    passes it ``--quick``."""

    command: tuple[str, ...]
    quick: bool


#: Every registered file, in the order ``python -m verify all`` writes them.
ALL: tuple[ArtifactSpec, ...] = (
    CERTIFICATE,
    STORE,
    REGIONS,
    HORIZON_STUDY,
    CONSERVATIVENESS,
    OUTSIDE_11,
    ROBUSTNESS_COST,
    ROBUST_SURVIVAL,
    JOINT_SPACE,
    JOINT_SPACE_TRAJECTORIES,
    TASK_SPACE,
    TASK_SPACE_TRAJECTORIES,
    JOINT_SPACE_JERK,
    JOINT_SPACE_JERK_TRAJECTORIES,
    FR3,
    FR3_TRAJECTORIES,
    IK,
    IK_TRAJECTORIES,
    BENCHMARKS,
    CLAIMS,
    REPORT_HTML,
    REPORT_MARKDOWN,
    REPORT_SCREENSHOT,
)

#: The commands that ``all --quick`` runs in full: the regions and outside-(11) studies (short
#: already), the claims and the report (they only read).
FULL_IN_QUICK = frozenset({("study", "regions"), ("study", "outside-11"), ("claims",), ("report",)})


def main_job() -> tuple[Stage, ...]:
    """The stages of the main job: the commands of :data:`ALL`, each once, in its order."""
    commands = dict.fromkeys(spec.command for spec in ALL)
    return tuple(Stage(command, command not in FULL_IN_QUICK) for command in commands)
