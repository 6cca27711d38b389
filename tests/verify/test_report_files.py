"""What the report writes and reads, under hostile contents of ``--out``: malformed numbers in
artifacts (exit 2, one line), set names that differ only in punctuation (one figure each) or
hold Markdown (escaped in report.md), and symlinks (never followed; nothing deleted that the
report did not write)."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import pytest

from tests.verify.conftest import double_factory
from verify.artifacts.base import MalformedArtifactError, parse_json
from verify.artifacts.certificate import Certificate
from verify.campaign import CampaignConfig, run_campaign
from verify.commands import main
from verify.report.build import build_report
from verify.report.document import Section, Table, to_markdown
from verify.report.files import MANIFEST, figure_name
from verify.sets.definition import ParameterSet

HUGE = "9" * 400
#: Two sets violating (11) whose names differ only in punctuation, and one holding markup.
NAMES = ("v-1", "v_1", "<b>*x*</b>|[y](z)")


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> Path:
    """A finished campaign (the closed-form double as the inner horizon oracle) on three
    sets violating (11), with its outside-11 study."""
    out = tmp_path_factory.mktemp("campaign")
    sets = tuple(ParameterSet(name, -0.05, 0.05, 0.5, 10.0, 0.1) for name in NAMES)
    config = CampaignConfig(parameter_sets=sets, samples=8, oracles=("ipopt",))
    run_campaign(config, out, progress=False, oracle_factory=double_factory)
    assert main(["study", "outside-11", "--out", str(out)]) == 0
    return out


def copy_of(campaign: Path, tmp_path: Path) -> Path:
    out = tmp_path / "out"
    out.mkdir()
    for name in ("certificate.json", "outside_11.json", "campaign.sqlite"):
        (out / name).write_bytes((campaign / name).read_bytes())
    return out


def with_huge_number(path: Path) -> None:
    """Replace the first float of ``path`` by a 400-digit integer, as in the report."""
    text = path.read_text()
    replaced = re.sub(r'("(?:dt|q)": )(-?[0-9.e+-]+)', rf"\g<1>{HUGE}", text, count=1)
    assert replaced != text
    path.write_text(replaced)


@pytest.mark.parametrize(
    ("artifact", "argv"),
    [
        ("certificate.json", ["audit"]),
        ("certificate.json", ["claims"]),
        ("certificate.json", ["report", "--no-browser"]),
        ("outside_11.json", ["report", "--no-browser"]),
    ],
)
def test_a_400_digit_number_is_exit_2_with_one_line(campaign, tmp_path, capsys, artifact, argv):
    out = copy_of(campaign, tmp_path)
    with_huge_number(out / artifact)
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err) and "OverflowError" not in "\n".join(err)
    line = err[-1]
    assert line.startswith(f"{argv[0]}: error: `{artifact}` is") and "out of the range" in line


@pytest.mark.parametrize(
    "text", [f'{{"x": {HUGE}}}', '{"x": 1e400}', '{"x": NaN}', '{"x": -Infinity}']
)
def test_numbers_no_float_holds_are_malformed(text):
    with pytest.raises(ValueError):
        parse_json(text)
    assert parse_json('{"x": 1.5e300, "n": 12}') == {"x": 1.5e300, "n": 12}


def test_a_malformed_field_names_its_path(campaign, tmp_path):
    out = copy_of(campaign, tmp_path)
    data = json.loads((out / "certificate.json").read_text())
    data["parameter_sets"][0]["dt"] = "fast"
    (out / "certificate.json").write_text(json.dumps(data))
    with pytest.raises(MalformedArtifactError, match=r"parameter_sets.*dt: expected a number"):
        Certificate.read(out)


def test_sets_differing_in_punctuation_get_one_figure_each(campaign, tmp_path):
    out = copy_of(campaign, tmp_path)
    result = build_report(out, log=lambda m: None)
    outside = sorted(p.name for p in result.figures if p.name.startswith("outside11_"))
    assert len(outside) == len(NAMES) == len(set(outside))
    assert {figure_name("outside11", n) for n in NAMES} == set(outside)
    html = (out / "index.html").read_text()
    for name in outside:
        assert html.count(f"figures/{name}") == 1


@pytest.mark.parametrize("name", ["v-1", "v_1", "a/../../b", "..", "é", "v.1", "V_1"])
def test_figure_names_are_plain_file_names(name):
    file = figure_name("p", name)
    assert "/" not in file and not file.startswith(".") and file.endswith(".png")
    assert re.fullmatch(r"p_[A-Za-z0-9_-]+\.png", file)


def test_figure_names_are_injective():
    names = ["v-1", "v_1", "v-2d1", "v_2d1", "v 1", "v1", "-", "_", "--", "-2d"]
    assert len({figure_name("p", n) for n in names}) == len(names)


def test_report_md_escapes_set_names(campaign, tmp_path):
    out = copy_of(campaign, tmp_path)
    build_report(out, log=lambda m: None)
    markdown = (out / "report.md").read_text()
    raw = NAMES[2]
    outside_code = re.sub(r"`[^`]*`", "", markdown)
    assert raw not in outside_code and "<b>" not in outside_code
    assert r"\<b\>\*x\*\</b\>" in outside_code  # the name, escaped, in the tables
    html = (out / "index.html").read_text()
    assert "<b>*x*</b>" not in html  # as before: the HTML escapes it


def test_markdown_table_cells_and_titles_are_escaped():
    section = Section("a # b <i>").add(
        Table(["name", "v"], [["x|y", "`c|d`"], ["*e*", "line\nbreak"]]), "[l](javascript:x)"
    )
    text = to_markdown("T_1", [section])
    assert "# T\\_1" in text and "## a \\# b \\<i\\>" in text
    assert "| x\\|y | `c\\|d` |" in text
    assert "| \\*e\\* | line break |" in text
    assert "\\[l\\](javascript:x)" in text


def test_an_index_html_symlink_is_refused_and_its_target_kept(campaign, tmp_path, capsys):
    out = copy_of(campaign, tmp_path)
    outside = tmp_path / "outside.html"
    outside.write_text("not the report's")
    (out / "index.html").symlink_to(outside)
    assert main(["report", "--no-browser", "--out", str(out)]) == 2
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith("report: error:") and "index.html is a symlink" in line
    assert outside.read_text() == "not the report's"
    assert (out / "index.html").is_symlink()


def test_a_figures_symlink_is_refused_and_nothing_deleted(campaign, tmp_path, capsys):
    out = copy_of(campaign, tmp_path)
    elsewhere = tmp_path / "pictures"
    elsewhere.mkdir()
    (elsewhere / "holiday.png").write_bytes(b"png")
    (out / "figures").symlink_to(elsewhere, target_is_directory=True)
    assert main(["report", "--no-browser", "--out", str(out)]) == 2
    assert "figures is a symlink" in capsys.readouterr().err.strip().splitlines()[-1]
    assert [p.name for p in elsewhere.iterdir()] == ["holiday.png"]


def test_the_report_deletes_only_what_it_wrote(campaign, tmp_path):
    out = copy_of(campaign, tmp_path)
    first = build_report(out, log=lambda m: None)
    mine = first.figures[0]
    (out / "figures" / "my_own.png").write_bytes(b"user file")
    (out / "report-7.png").write_bytes(b"user file")
    listed = json.loads((out / MANIFEST).read_text())
    assert f"figures/{mine.name}" in listed and "figures/my_own.png" not in listed
    # A figure of the first report replaced by a symlink: neither removed nor written through
    # (its section fails, naming it).
    target = tmp_path / "target.png"
    target.write_bytes(b"keep")
    mine.unlink()
    mine.symlink_to(target)
    second = build_report(out, log=lambda m: None)
    assert (out / "figures" / "my_own.png").read_bytes() == b"user file"
    assert (out / "report-7.png").read_bytes() == b"user file"
    assert target.read_bytes() == b"keep" and mine.is_symlink()
    assert any(f"{mine} is a symlink" in error for error in second.errors.values())


def test_files_are_written_by_rename_never_through_a_hard_link(campaign, tmp_path):
    out = copy_of(campaign, tmp_path)
    build_report(out, log=lambda m: None)
    twin = tmp_path / "twin.md"
    os.link(out / "report.md", twin)
    before = twin.read_text()
    (out / "certificate.json").unlink()  # the report changes
    build_report(out, log=lambda m: None)
    assert twin.read_text() == before != (out / "report.md").read_text()
