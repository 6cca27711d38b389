"""Every file name the stages write, and the command that writes it.

A reader that finds an artifact missing names the command from here
(:meth:`ArtifactSpec.hint`); nothing is recomputed behind the user's back.
"""

from __future__ import annotations

from dataclasses import dataclass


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
JOINT_SPACE = ArtifactSpec("joint_space.json", ("simulate", "joint-space"))
JOINT_SPACE_TRAJECTORIES = ArtifactSpec("joint_space_trajectories.npz", ("simulate", "joint-space"))
TASK_SPACE = ArtifactSpec("task_space.json", ("simulate", "task-space"))
TASK_SPACE_TRAJECTORIES = ArtifactSpec("task_space_trajectories.npz", ("simulate", "task-space"))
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
    BENCHMARKS,
    CLAIMS,
    REPORT_HTML,
    REPORT_MARKDOWN,
    REPORT_SCREENSHOT,
)
