"""``claims.json``: each claim of the paper beside this project's measurement, and a verdict."""

from __future__ import annotations

from dataclasses import dataclass, field

from verify.artifacts import registry
from verify.artifacts.base import Artifact


@dataclass(frozen=True)
class ClaimVerdict:
    """One claim: where the paper makes it, what it says, its number, ours, the verdict."""

    where: str
    claim: str
    paper: str
    ours: str
    verdict: str


@dataclass(frozen=True)
class ClaimsJudgement(Artifact):
    """The verdicts of :data:`verify.claims.paper.CLAIMS` on the artifacts of one run."""

    SPEC = registry.CLAIMS

    claims: list[ClaimVerdict]
    #: Share of the Fig. 3 grid in each region (label -> share).
    fig3_shares: dict[str, float] = field(default_factory=dict)

    def tally(self) -> dict[str, int]:
        """Number of claims per verdict."""
        counts: dict[str, int] = {}
        for c in self.claims:
            counts[c.verdict] = counts.get(c.verdict, 0) + 1
        return counts
