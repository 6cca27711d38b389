"""The artifact registry is the one list of the main job's files: the report, the main job and
the reports folder's table follow it."""

import re
from pathlib import Path

from verify.artifacts import registry
from verify.commands.run_all import STAGES
from verify.report.inputs import ARTIFACTS

ROOT = Path(__file__).resolve().parents[2]
#: Every registered file (the main job's, and those it does not write).
REGISTERED = [v for v in vars(registry).values() if isinstance(v, registry.ArtifactSpec)]


def table_rows() -> list[tuple[list[str], str]]:
    """``reports/README.md``'s table: the files of each row and the first command named."""
    rows = []
    for line in (ROOT / "reports" / "README.md").read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[0].startswith("`"):
            files = re.findall(r"`([^`]+)`", cells[0])
            rows.append((files, re.findall(r"`([^`]+)`", cells[1])[0]))
    return rows


def test_the_reports_table_lists_each_registered_file_with_its_command():
    written_by = {file: command for files, command in table_rows() for file in files}
    for spec in REGISTERED:
        assert written_by.get(spec.file) == " ".join(spec.command), spec
    data = {f for f in written_by if re.fullmatch(r"[a-z0-9_]+\.(json|npz|sqlite)", f)}
    assert data <= {spec.file for spec in REGISTERED}


def test_the_report_reads_every_json_file_of_the_main_job():
    read = [cls.SPEC for cls in ARTIFACTS.values()]
    assert read == [spec for spec in registry.ALL if spec.file.endswith(".json")]


def test_the_main_job_runs_each_producer_once_in_the_registry_order():
    commands = [command for command, _ in STAGES]
    assert len(set(commands)) == len(commands)
    assert commands == sorted(commands, key=[s.command for s in registry.ALL].index)
    assert set(commands) == {spec.command for spec in registry.ALL}
    assert {command for command, quick in STAGES if not quick} == registry.FULL_IN_QUICK
