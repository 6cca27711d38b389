"""The report's sections, one module each, in report order (:data:`SECTIONS`).

A section module's ``section(ctx)`` builds its :class:`~verify.report.document.Section`
from the artifacts in ``ctx.inputs`` (:class:`~verify.report.sections.context.Context`);
when one is absent the section says which and names the command that makes it.
"""

from __future__ import annotations

from collections.abc import Callable

from ..document import Section
from . import (
    algorithm4,
    baselines,
    certification,
    claims,
    fig1,
    fig3,
    fig4,
    fig5,
    fr3,
    horizon,
    ik,
    jerk,
    outside_11,
    overview,
    performance,
    robustness,
    settling,
)
from .context import Context

#: The sections after the overview, in report order (the overview is built last, since it
#: summarises the others, and placed first).
SECTIONS: tuple[Callable[[Context], Section], ...] = (
    fig1.section,
    fig3.section,
    fig4.section,
    fig5.section,
    jerk.section,
    fr3.section,
    settling.section,
    ik.section,
    certification.section,
    horizon.section,
    outside_11.section,
    baselines.section,
    robustness.section,
    claims.section,
    algorithm4.section,
    performance.section,
)
#: The first section, a summary of the others.
OVERVIEW = overview.section

__all__ = ["OVERVIEW", "SECTIONS", "Context"]
