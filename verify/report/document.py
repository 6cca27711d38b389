"""A report as data (sections of paragraphs, tables and figures), rendered to Markdown and HTML.

Both renderings come from the same :class:`Section` list, so ``report.md`` and
``index.html`` cannot disagree. The HTML page is self-contained apart from the PNG figures
beside it, and opens offline.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

from verify.formatting import ABSENT


@dataclass
class Table:
    """Rows of cells under a header; cells are already formatted strings."""

    header: list[str]
    rows: list[list[str]]
    caption: str = ""


@dataclass
class Figure:
    """A PNG file beside the report, with its caption."""

    path: str
    caption: str


@dataclass
class Section:
    """A titled section: an ordered mix of paragraphs (str), tables and figures."""

    title: str
    blocks: list[str | Table | Figure] = field(default_factory=list)

    def add(self, *blocks: str | Table | Figure) -> Section:
        self.blocks.extend(blocks)
        return self


#: The characters that are Markdown markup outside a code span (backslash-escaped there).
MARKDOWN_SPECIAL = frozenset("\\*_[]<>&~#!")


def _md_inline(text: str) -> str:
    """Text as Markdown that shows it literally, as :func:`_inline` does in HTML: `code`
    spans stay code (the only inline markup used), every other Markdown character is
    escaped, and a line break becomes a space (a name can never start a new block)."""
    parts = " ".join(text.splitlines()).split("`")
    pieces = []
    for i, part in enumerate(parts):
        if i % 2 and i < len(parts) - 1:
            pieces.append(f"`{part}`")
        else:  # text, or the text after an unpaired (literal) backtick
            escaped = "".join(f"\\{c}" if c in MARKDOWN_SPECIAL else c for c in part)
            pieces.append(f"\\`{escaped}" if i % 2 else escaped)
    return "".join(pieces)


def _md_row(cells: list[str]) -> str:
    """A table row; ``|`` separates cells in Markdown even inside a code span."""
    return "| " + " | ".join(_md_inline(c).replace("|", "\\|") for c in cells) + " |"


def to_markdown(title: str, sections: list[Section]) -> str:
    """The report as GitHub-flavoured Markdown, every text escaped (:func:`_md_inline`)."""
    lines = [f"# {_md_inline(title)}", ""]
    for section in sections:
        lines += [f"## {_md_inline(section.title)}", ""]
        for block in section.blocks:
            if isinstance(block, Table):
                if block.caption:
                    lines += [f"*{_md_inline(block.caption)}*", ""]
                lines.append(_md_row(block.header))
                lines.append("|" + "---|" * len(block.header))
                lines += [_md_row(row) for row in block.rows]
            elif isinstance(block, Figure):
                caption = _md_inline(block.caption)
                lines.append(f"![{caption}]({block.path})")
                lines += ["", f"*{caption}*"]
            else:
                lines.append(_md_inline(block))
            lines.append("")
    return "\n".join(lines)


_CSS = """
body { font-family: system-ui, sans-serif; max-width: 70rem; margin: 2rem auto; padding: 0 1rem;
       color: #222; line-height: 1.45; }
figure.table { margin: 0.5rem 0 1rem; max-width: 100%; }
.scroll { overflow-x: auto; max-width: 100%; }
table { border-collapse: collapse; font-size: 0.875rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.4rem; text-align: right; }
th { background: #f3f3f3; }
td:first-child, th:first-child, td.text { text-align: left; }
td { vertical-align: top; }
td.num { white-space: nowrap; font-variant-numeric: tabular-nums; }
figure { margin: 1rem 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.9rem; color: #555; overflow-wrap: break-word; }
figure.table figcaption { margin-bottom: 0.25rem; }
code { background: #f6f6f6; padding: 0 0.2rem; }
nav a { margin-right: 0.8rem; }
@media (max-width: 60rem) { table { font-size: 0.8rem; } th, td { padding: 0.2rem 0.3rem; } }
"""

#: A cell that is one number: an optional comparison, a sign, digits, an exponent and a
#: unit of at most two letters or a percent sign (``6.89e-05``, ``-4.5 %``, ``1.23 ms``,
#: ``>= 5 %``), or ``inf`` or the absent mark. It never wraps (:data:`NUMERIC_CLASS`).
_NUMBER = re.compile(
    r"(?:[<>]=? ?)?[-+]?(?:\d[\d,]*(?:\.\d*)?|\.\d+)(?:e[-+]?\d+)?(?: ?(?:%|[a-zµ]{1,2}))?"
    rf"|[-+]?inf|{ABSENT}"
)
#: The class of a numeric cell (``white-space: nowrap`` in the page's CSS).
NUMERIC_CLASS = "num"
#: A prose cell longer than this is left-aligned.
PROSE = 24


def _inline(text: str) -> str:
    """Escape text, turning `code` spans into <code> (the only inline markup used)."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


#: Where a long identifier may break: after a ``_`` or a ``.`` followed by a letter.
_JOINT = re.compile(r"([_.])(?=[A-Za-z])")


def _breakable(text: str) -> str:
    """:func:`_inline`, with a line-break opportunity inside a long identifier (after each
    ``_`` or ``.`` before a letter: ``calculate_valid_acceleration_range``,
    ``AccBoundsCalculator.__call__``), so that a header or a prose cell of a wide table
    wraps inside its box instead of widening it."""
    return _JOINT.sub(r"\1<wbr>", _inline(text))


def _cell(text: str, name: bool = False) -> str:
    """A table cell: a number never wraps and stays right-aligned; prose longer than
    :data:`PROSE` characters is left-aligned and may break inside an identifier, except in
    the row's ``name`` (its first cell), which breaks only at spaces."""
    if _NUMBER.fullmatch(text.strip()):
        return f'<td class="{NUMERIC_CLASS}">{_inline(text)}</td>'
    if len(text) <= PROSE:
        return f"<td>{_inline(text)}</td>"
    return f'<td class="text">{_inline(text) if name else _breakable(text)}</td>'


def _row(cells: list[str]) -> str:
    return "<tr>" + "".join(_cell(c, name=i == 0) for i, c in enumerate(cells)) + "</tr>"


def _table(table: Table) -> str:
    """A table in a box that scrolls horizontally when the table is wider than the page;
    its caption sits above the box as text of the page's width, so it wraps and is never
    cut by the scrolling box."""
    caption = f"<figcaption>{_inline(table.caption)}</figcaption>" if table.caption else ""
    head = "".join(f"<th>{_breakable(h)}</th>" for h in table.header)
    rows = "".join(_row(row) for row in table.rows)
    return (
        f'<figure class="table">{caption}<div class="scroll"><table><thead><tr>{head}</tr>'
        f"</thead><tbody>{rows}</tbody></table></div></figure>"
    )


def to_html(title: str, sections: list[Section]) -> str:
    """The report as one HTML page."""
    anchors = [f"s{i}" for i in range(len(sections))]
    nav = " ".join(
        f'<a href="#{a}">{html.escape(s.title)}</a>' for a, s in zip(anchors, sections, strict=True)
    )
    body = [f"<h1>{html.escape(title)}</h1>", f"<nav>{nav}</nav>"]
    for anchor, section in zip(anchors, sections, strict=True):
        body.append(f'<h2 id="{anchor}">{html.escape(section.title)}</h2>')
        for block in section.blocks:
            if isinstance(block, Table):
                body.append(_table(block))
            elif isinstance(block, Figure):
                src, alt = html.escape(block.path), html.escape(block.caption)
                body.append(
                    f'<figure><img src="{src}" alt="{alt}">'
                    f"<figcaption>{_inline(block.caption)}</figcaption></figure>"
                )
            else:
                body.append(f"<p>{_inline(block)}</p>")
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>"
        f"<body>{''.join(body)}</body></html>\n"
    )
