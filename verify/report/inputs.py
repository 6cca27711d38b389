"""What the report reads: the artifacts of the stages, in one directory.

:func:`load_inputs` reads every artifact that is there; one that is absent or unreadable is
``None`` with the reason (which names the command that makes it) in ``problems``, and the
sections that need it say so (:func:`missing`); one that is there but malformed is listed
in ``malformed`` too (the ``report`` command then exits 2). Nothing is recomputed here.
"""

from __future__ import annotations

import typing
import zipfile
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from verify.artifacts.base import Artifact, ArtifactError, MalformedArtifactError
from verify.artifacts.bench import BenchResults
from verify.artifacts.certificate import Certificate
from verify.artifacts.claims import ClaimsJudgement
from verify.artifacts.conservativeness import ConservativenessStudy
from verify.artifacts.horizon_study import HorizonStudy
from verify.artifacts.outside_11 import Outside11Study
from verify.artifacts.regions import RegionsStudy
from verify.artifacts.registry import ArtifactSpec
from verify.artifacts.robustness import RobustnessCost, SurvivalStudy
from verify.artifacts.scenarios import (
    FR3Results,
    IKResults,
    JointSpaceJerkResults,
    JointSpaceResults,
    TaskSpaceResults,
)


@dataclass
class ReportInputs:
    """The loaded artifacts; ``None`` where absent, with the reason in ``problems``.

    Each field typed ``<Artifact class> | None`` is an artifact the report reads
    (:data:`ARTIFACTS`, in this order)."""

    out: Path
    certificate: Certificate | None = None
    regions: RegionsStudy | None = None
    horizon_study: HorizonStudy | None = None
    conservativeness: ConservativenessStudy | None = None
    outside_11: Outside11Study | None = None
    robustness_cost: RobustnessCost | None = None
    survival: SurvivalStudy | None = None
    joint_space: JointSpaceResults | None = None
    task_space: TaskSpaceResults | None = None
    joint_space_jerk: JointSpaceJerkResults | None = None
    fr3: FR3Results | None = None
    ik: IKResults | None = None
    benchmarks: BenchResults | None = None
    claims: ClaimsJudgement | None = None
    problems: dict[str, str] = field(default_factory=dict)
    #: The files among ``problems`` that are there but malformed (an error, not an absence).
    malformed: list[str] = field(default_factory=list)
    _npz: dict[str, dict | None] = field(default_factory=dict)

    def trajectories(self, spec: ArtifactSpec) -> dict[str, np.ndarray] | None:
        """The ``.npz`` of ``spec`` as a dict of arrays, or ``None`` (reason in ``problems``)."""
        if spec.file not in self._npz:
            path = self.out / spec.file
            try:
                with np.load(path) as data:
                    self._npz[spec.file] = {key: data[key] for key in data.files}
            except (OSError, ValueError, zipfile.BadZipFile) as error:
                self.problems[spec.file] = (
                    f"`{spec.file}` is missing or unreadable ({type(error).__name__}): "
                    f"run `{spec.hint()}`"
                )
                self._npz[spec.file] = None
        return self._npz[spec.file]


def _artifact_fields() -> dict[str, type[Artifact]]:
    """The fields of :class:`ReportInputs` that hold an artifact, and its class."""
    hints = typing.get_type_hints(ReportInputs)
    found = {}
    for name in (f.name for f in fields(ReportInputs)):
        cls = next(iter(typing.get_args(hints[name])), None)  # ``X | None`` -> X
        if isinstance(cls, type) and issubclass(cls, Artifact):
            found[name] = cls
    return found


#: The artifacts of the report: attribute of :class:`ReportInputs` -> class (whose ``SPEC``
#: in :mod:`verify.artifacts.registry` names its file and command), in the fields' order.
ARTIFACTS: dict[str, type[Artifact]] = _artifact_fields()


def load_inputs(out: Path) -> ReportInputs:
    """Read every artifact of :data:`ARTIFACTS` in ``out``."""
    inputs = ReportInputs(out=Path(out))
    for attribute, cls in ARTIFACTS.items():
        try:
            setattr(inputs, attribute, cls.read(out))
        except MalformedArtifactError as error:
            inputs.problems[cls.SPEC.file] = str(error)
            inputs.malformed.append(cls.SPEC.file)
        except ArtifactError as error:
            inputs.problems[cls.SPEC.file] = str(error)
    return inputs


def missing(what: str, spec: ArtifactSpec, inputs: ReportInputs) -> str:
    """The paragraph a section shows when its artifact is absent."""
    reason = inputs.problems.get(spec.file, f"`{spec.file}` is missing: run `{spec.hint()}`")
    return f"Not available: {what} needs `{spec.file}`; {reason}."


__all__ = ["ARTIFACTS", "ReportInputs", "load_inputs", "missing"]
