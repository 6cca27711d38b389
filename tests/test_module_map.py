"""docs/modules.md names every module of the three packages, and only those."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("core", "controllers", "verify")


def _modules_on_disk() -> set[str]:
    names = set()
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            if "__pycache__" in path.parts:
                continue
            name = path.relative_to(ROOT).with_suffix("").as_posix().replace("/", ".")
            names.add(name.removesuffix(".__init__"))
    return names


def _modules_on_the_page() -> list[str]:
    text = (ROOT / "docs" / "modules.md").read_text()
    return re.findall(r"^\| `([a-z0-9_.]+)` \| .+ \|$", text, flags=re.M)


def test_the_module_map_names_every_module_once():
    listed = _modules_on_the_page()
    assert len(listed) == len(set(listed)), "a module is listed twice"
    on_disk = _modules_on_disk()
    assert sorted(on_disk - set(listed)) == [], "modules missing from docs/modules.md"
    assert sorted(set(listed) - on_disk) == [], "docs/modules.md names modules that do not exist"
