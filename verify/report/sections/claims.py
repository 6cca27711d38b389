"""The paper against this project: every claim of ``claims.json`` with its verdict."""

from __future__ import annotations

from verify.artifacts import registry

from ..document import Section, Table
from ..inputs import missing
from .context import Context

HEADER = ["where", "the paper", "paper's value", "this project", "verdict"]


def section(ctx: Context) -> Section:
    section = Section("The paper against this project")
    judgement = ctx.inputs.claims
    if judgement is None:
        return section.add(missing("the paper's claims", registry.CLAIMS, ctx.inputs))
    tally = ", ".join(f"{v} {k}" for k, v in judgement.tally().items())
    return section.add(
        f"Verdicts: {tally}.",
        Table(
            HEADER,
            [[c.where, c.claim, c.paper, c.ours, c.verdict] for c in judgement.claims],
            "Each claim of the paper beside this project's measurement.",
        ),
    )
