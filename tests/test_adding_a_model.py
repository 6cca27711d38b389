"""docs/adding_a_model.md: a section per package, and every file or folder it names exists."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "adding_a_model.md"


def _named_paths() -> list[str]:
    spans = re.findall(r"`([^`\s]+)`", PAGE.read_text())
    return [s for s in spans if "/" in s and "<" not in s and re.fullmatch(r"[\w./-]+", s)]


def test_the_page_has_a_section_per_package():
    headings = re.findall(r"^## (\w+)$", PAGE.read_text(), flags=re.M)
    assert {"core", "verify", "controllers"} <= set(headings)


def test_every_path_the_page_names_exists():
    named = _named_paths()
    assert len(named) > 10
    missing = [path for path in named if not (ROOT / path.rstrip("/")).exists()]
    assert missing == [], f"docs/adding_a_model.md names paths that do not exist: {missing}"
