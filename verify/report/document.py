"""A report as data (sections of paragraphs, tables and figures), rendered to Markdown and HTML.

Both renderings come from the same :class:`Section` list, so ``report.md`` and
``index.html`` cannot disagree. The HTML page is self-contained apart from the PNG figures
beside it, and opens offline.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field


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
table { border-collapse: collapse; margin: 0.5rem 0 1rem; font-size: 0.9rem; }
th, td { border: 1px solid #ccc; padding: 0.25rem 0.6rem; text-align: right; }
th { background: #f3f3f3; }
td:first-child, th:first-child, td.text { text-align: left; }
td { vertical-align: top; } .scroll { overflow-x: auto; }
figure { margin: 1rem 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption, caption { font-size: 0.9rem; color: #555; }
code { background: #f6f6f6; padding: 0 0.2rem; }
nav a { margin-right: 0.8rem; }
"""


def _inline(text: str) -> str:
    """Escape text, turning `code` spans into <code> (the only inline markup used)."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))


def _cell(text: str) -> str:
    """A table cell: numbers stay right-aligned, prose (long cells) is left-aligned."""
    css = ' class="text"' if len(text) > 24 else ""
    return f"<td{css}>{_inline(text)}</td>"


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
                caption = f"<caption>{_inline(block.caption)}</caption>" if block.caption else ""
                head = "".join(f"<th>{_inline(h)}</th>" for h in block.header)
                rows = "".join(
                    "<tr>" + "".join(_cell(c) for c in row) + "</tr>" for row in block.rows
                )
                body.append(
                    f'<div class="scroll"><table>{caption}<thead><tr>{head}</tr></thead>'
                    f"{rows}</table></div>"
                )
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
