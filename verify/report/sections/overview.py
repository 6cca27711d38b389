"""The overview: what the report is, its headline verdicts and the artifacts it read."""

from __future__ import annotations

from verify.artifacts.base import Artifact
from verify.formatting import ABSENT, yes_no

from ..document import Section, Table
from ..inputs import ARTIFACTS
from .context import Context


def _run_size(artifact: Artifact) -> str:
    """How big the run behind an artifact was (quick or not, states per set)."""
    config = getattr(artifact, "config", None)
    if isinstance(config, dict) and "samples" in config:
        return f"{config['samples']} states per set"
    quick = getattr(artifact, "quick", None)
    return ABSENT if quick is None else yes_no(quick)


def section(ctx: Context) -> Section:
    inputs = ctx.inputs
    section = Section("Overview")
    section.add(
        'A reference implementation of A. Del Prete, "Joint Position and Velocity Bounds in '
        'Discrete-Time Acceleration/Torque Control of Robot Manipulators", RA-L 2018: the '
        "closed form (Algorithm 3) certified against numerical oracles, compared with the "
        "heuristics it replaces, and the paper's two Baxter simulations. Equation, figure and "
        "algorithm numbers are the paper's."
    )
    headline = []
    if inputs.certificate is not None:
        headline.append(f"certified: {yes_no(inputs.certificate.certified)}")
    if inputs.claims is not None:
        tally = inputs.claims.tally()
        headline.append("paper claims: " + ", ".join(f"{v} {k}" for k, v in tally.items()))
    if ctx.failed:
        headline.append(f"sections that failed to build: {', '.join(ctx.failed)}")
    if headline:
        section.add("Summary: " + "; ".join(headline) + ".")
    rows = []
    for attribute, cls in ARTIFACTS.items():
        artifact = getattr(inputs, attribute)
        rows.append(
            [
                f"`{cls.SPEC.file}`",
                "loaded" if artifact is not None else inputs.problems.get(cls.SPEC.file, ABSENT),
                f"`{cls.SPEC.hint()}`",
                ABSENT if artifact is None else _run_size(artifact),
            ]
        )
    section.add(
        Table(
            ["artifact", "status", "written by", "quick run"],
            rows,
            "The artifacts this report is built from (all in the report's directory).",
        )
    )
    if inputs.benchmarks is not None and inputs.benchmarks.machine:
        section.add(
            "Machine (from `benchmarks.json`): "
            + ", ".join(f"{k} {v}" for k, v in inputs.benchmarks.machine.items())
            + "."
        )
    section.add(
        "Rebuild with `python -m verify report --out DIR` after the stages "
        "(`python -m verify all --out DIR` runs every stage, then the report); a missing "
        "artifact is named with its command, never recomputed by the report."
    )
    return section
