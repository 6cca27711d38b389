"""The README's Python examples run as written: every ```python block, in order, in one
namespace (a later block may use what an earlier one defined), read at test time."""

from __future__ import annotations

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCK = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(text: str) -> list[str]:
    """The bodies of the ```python fences of a Markdown text, in order."""
    return BLOCK.findall(text)


def test_python_blocks_are_found_and_only_those():
    text = "```python\na = 1\n```\n\n```sh\nmake\n```\n```python\nb = a + 1\n```\n"
    assert python_blocks(text) == ["a = 1\n", "b = a + 1\n"]


def test_the_readme_python_blocks_run():
    blocks = python_blocks(README.read_text(encoding="utf-8"))
    assert blocks, "the README has no ```python block"
    namespace: dict = {"__name__": "readme"}
    for number, block in enumerate(blocks, 1):
        # a failure's traceback names the block: "README.md, python block <number>"
        exec(compile(block, f"README.md, python block {number}", "exec"), namespace)
