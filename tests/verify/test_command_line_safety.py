"""The command line never loses data, never writes outside ``--out`` or through a symlink,
and ends every bad input with exit 2 and one line (in process; the subprocess cases are in
``test_command_line_process.py``)."""

from __future__ import annotations

import json
import os
import sys
import tomllib
from pathlib import Path

import pytest

import verify.campaign
import verify.commands
from tests.verify.conftest import FIG3_TOML
from verify import signature
from verify.artifacts import registry
from verify.artifacts.base import MalformedArtifactError
from verify.artifacts.certificate import Certificate
from verify.artifacts.claims import ClaimsJudgement
from verify.commands import build_parser, main
from verify.output import LOCK_NAME, OutputFileError, OutputLock
from verify.sets.config_file import load_parameter_sets
from verify.sets.definition import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def one_error_line(capsys, *words: str) -> str:
    """The single stderr line of a refused command; it holds every one of ``words``."""
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    for word in words:
        assert word in lines[0], (word, lines[0])
    return lines[0]


def tree(path: Path) -> dict[str, bytes]:
    """Every regular file under ``path`` and its bytes (to show nothing changed)."""
    return {
        p.relative_to(path).as_posix(): p.read_bytes()
        for p in sorted(path.rglob("*"))
        if p.is_file() and not p.is_symlink()
    }


# -- symlinks, atomic writes ---------------------------------------------------------------


def test_a_symlinked_lock_is_refused_and_its_target_kept(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    out = tmp_path / "out"
    out.mkdir()
    (out / LOCK_NAME).symlink_to(target)
    with pytest.raises(OutputFileError, match="is a symlink"), OutputLock(out, "certify"):
        pass
    assert target.read_text() == "keep me"
    assert (out / LOCK_NAME).is_symlink()


def test_a_fifo_as_lock_is_refused(tmp_path):
    os.mkfifo(tmp_path / LOCK_NAME)
    with pytest.raises(OutputFileError, match="not a regular file"), OutputLock(tmp_path, "x"):
        pass


def claims() -> ClaimsJudgement:
    return ClaimsJudgement(claims=[])


def test_an_artifact_is_never_written_through_a_symlink(tmp_path):
    target = tmp_path / "elsewhere.json"
    target.write_text("not yours")
    (tmp_path / registry.CLAIMS.file).symlink_to(target)
    with pytest.raises(OutputFileError, match="is a symlink"):
        claims().write(tmp_path)
    assert target.read_text() == "not yours"


def test_an_artifact_replaces_the_old_file_by_rename(tmp_path):
    """A hard link to the previous file keeps the previous bytes: the new artifact is a new
    file renamed over the name (atomic), not the old one rewritten in place."""
    path = tmp_path / registry.CLAIMS.file
    path.write_text("old\n")
    os.link(path, tmp_path / "old-link")
    written = claims().write(tmp_path)
    assert written == path
    assert (tmp_path / "old-link").read_text() == "old\n"
    assert json.loads(path.read_text())["schema_version"] == ClaimsJudgement.SCHEMA_VERSION
    assert sorted(p.name for p in tmp_path.iterdir()) == ["claims.json", "old-link"]


# -- --out -------------------------------------------------------------------------------


@pytest.mark.parametrize("out", ["", " "])
def test_an_empty_out_is_a_usage_error(tmp_path, monkeypatch, capsys, out):
    monkeypatch.chdir(tmp_path)
    assert main(["claims", "--out", out]) == 2
    one_error_line(capsys, "--out", "empty")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("exists", [False, True])
@pytest.mark.parametrize("argv", [["report", "--no-browser"], ["claims"]])
def test_a_reader_without_artifacts_names_the_stages_and_writes_nothing(
    tmp_path, capsys, exists, argv
):
    out = tmp_path / "typo"
    if exists:
        out.mkdir()
    assert main([*argv, "--out", str(out)]) == 2
    line = one_error_line(capsys, str(out), "python -m verify all")
    for spec in (registry.CERTIFICATE, registry.JOINT_SPACE_JERK, registry.DRIFT_STUDY):
        if spec.file in line:  # every artifact the report reads is named with its command
            assert spec.hint() in line
    assert registry.CERTIFICATE.file in line and registry.CERTIFICATE.hint() in line
    assert out.exists() == exists
    assert not exists or list(out.iterdir()) == []


def test_a_study_whose_input_is_missing_creates_nothing(tmp_path, capsys):
    out = tmp_path / "typo"
    assert main(["study", "outside-11", "--out", str(out)]) == 2
    one_error_line(capsys, registry.STORE.file, registry.STORE.hint())
    assert not out.exists()


# -- certify: no silent overwrite ----------------------------------------------------------


@pytest.fixture
def config(tmp_path) -> Path:
    path = tmp_path / "fig3.toml"
    path.write_text(FIG3_TOML)
    return path


def certify(out: Path, config: Path, *extra: str) -> int:
    argv = ["certify", "--out", str(out), "--config", str(config), "--samples", "2"]
    return main([*argv, "--workers", "1", "--no-progress", *extra])


@pytest.mark.parametrize("present", [registry.STORE.file, registry.CERTIFICATE.file])
def test_certify_refuses_to_replace_a_campaign_silently(tmp_path, config, capsys, present):
    out = tmp_path / "out"
    out.mkdir()
    (out / present).write_bytes(b"a previous campaign")
    before = tree(out)
    assert certify(out, config) == 2
    one_error_line(capsys, str(out), present, "--resume", "--force")
    assert tree(out) == before


def test_resume_without_a_campaign_is_an_error_naming_the_directory(tmp_path, config, capsys):
    out = tmp_path / "new"
    assert certify(out, config, "--resume") == 2
    one_error_line(capsys, str(out), registry.STORE.file, "--resume")
    assert not out.exists()


def test_resume_and_force_exclude_each_other(tmp_path, config, capsys):
    assert certify(tmp_path / "out", config, "--resume", "--force") == 2
    one_error_line(capsys, "--force", "--resume")


@pytest.mark.parametrize(
    "name", [registry.CERTIFICATE.file, registry.STORE.file, f"{registry.STORE.file}-journal"]
)
def test_certify_refuses_a_symlink_among_its_files_before_running(tmp_path, config, capsys, name):
    target = tmp_path / "target"
    target.write_text("keep")
    out = tmp_path / "out"
    out.mkdir()
    (out / name).symlink_to(target)
    for flag in ("--force", "--resume"):
        assert certify(out, config, flag) == 2
        one_error_line(capsys, name, "symlink")
        assert target.read_text() == "keep"


@pytest.mark.parametrize("store_exists", [False, True])
def test_the_interrupt_message_names_the_store_only_when_it_exists(
    monkeypatch, tmp_path, config, capsys, store_exists
):
    out = tmp_path / "out"

    def interrupted(*args, **kwargs):
        if store_exists:
            out.mkdir()
            (out / registry.STORE.file).write_bytes(b"")
        raise KeyboardInterrupt

    monkeypatch.setattr(verify.campaign, "run_campaign", interrupted)
    assert certify(out, config) == 130
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert (str(out / registry.STORE.file) in last) == store_exists, last
    assert ("--resume" in last) == store_exists, last


def test_all_replaces_its_own_campaign(monkeypatch, tmp_path):
    """``all`` is the main job: it passes ``--force`` to certify (and to no other stage)."""
    calls = []
    monkeypatch.setattr(verify.commands, "main", lambda argv: calls.append(argv) or 0)
    assert main(["all", "--out", str(tmp_path)]) == 0
    forced = [argv[0] for argv in calls if "--force" in argv]
    assert forced == ["certify"]


# -- flags and help ------------------------------------------------------------------------


@pytest.mark.parametrize("flag", ["--samples", "--sample"])
def test_audit_takes_samples_and_the_deprecated_sample(flag, capsys):
    assert build_parser().parse_args(["audit", flag, "3"]).samples == 3
    note = capsys.readouterr().err
    assert ("deprecated" in note) == (flag == "--sample")


def test_audit_samples_and_all_exclude_each_other(capsys):
    assert main(["audit", "--samples", "3", "--all"]) == 2
    one_error_line(capsys, "--all", "--samples")


def test_the_top_level_help_lists_every_command_and_subcommand(monkeypatch, capsys):
    monkeypatch.setenv("COLUMNS", "1000")  # no line is wrapped (textwrap breaks at hyphens)
    assert main(["--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    specs = [v for v in vars(registry).values() if isinstance(v, registry.ArtifactSpec)]
    words = {word for spec in specs for word in spec.command} | {"audit", "all"}
    assert {"drift", "joint-space-jerk"} <= words
    for word in words:
        assert f" {word} " in f" {text.replace('|', ' ').replace(':', ' ')} ", word


# -- hostile inputs ------------------------------------------------------------------------

HUGE = "1" + "0" * 400


def toml(tmp_path: Path, extra: str, name: str = "a") -> Path:
    path = tmp_path / "c.toml"
    fields = {"q_min": "-0.5", "q_max": "0.5", "dq_max": "2.0", "ddq_max": "10.0", "dt": "0.1"}
    for line in extra.splitlines():
        key, value = (part.strip() for part in line.split("=", 1))
        fields[key] = value
    body = "\n".join(f"{k} = {v}" for k, v in fields.items())
    path.write_text(f"[[parameter_sets]]\nname = {json.dumps(name)}\n{body}\n")
    return path


@pytest.mark.parametrize(
    "extra",
    [
        f"q_max = {HUGE}",
        f"dt = {HUGE}",
        f"accel_error = {HUGE}",
        f"jerk_max = {HUGE}",
        "jerk_max = 1e-310",
        "jerk_max = 5e-324",
        "jerk_max = 1e300",
    ],
)
def test_numbers_no_set_can_use_are_refused_naming_the_field(tmp_path, extra):
    field = extra.split("=")[0].strip()
    with pytest.raises(ConfigError, match=field) as error:
        load_parameter_sets(toml(tmp_path, extra))
    assert "\n" not in str(error.value) and len(str(error.value)) < 300


def test_a_jerk_limit_within_the_range_is_accepted(tmp_path):
    (params,) = load_parameter_sets(toml(tmp_path, "jerk_max = 5000"))
    assert params.jerk_max == 5000.0


@pytest.mark.parametrize("name", ["a\x1b[31mred", "bell\x07", "csi\x9b2J", "line\u2028break"])
def test_names_with_control_characters_are_refused(tmp_path, name):
    with pytest.raises(ConfigError, match="control character") as error:
        load_parameter_sets(toml(tmp_path, "", name=name))
    assert error.value.args[0].isprintable()


def test_a_deep_certificate_is_malformed_not_a_crash(tmp_path):
    depth = 100_000
    (tmp_path / registry.CERTIFICATE.file).write_text("[" * depth + "]" * depth)
    with pytest.raises(MalformedArtifactError, match="nested too deeply"):
        Certificate.read(tmp_path)


@pytest.mark.parametrize(
    "content",
    [
        {"algorithm": "x", "store_digest": "d", "certificate_sha256": "", "mac": "é" * 64},
        "[" * 100_000 + "]" * 100_000,
        ["not", "an", "object"],
    ],
)
def test_an_unreadable_signature_fails_the_check(tmp_path, content):
    text = content if isinstance(content, str) else json.dumps(content)
    (tmp_path / signature.SIGNATURE_NAME).write_text(text, encoding="utf-8")
    verdict = signature.check(tmp_path, b"key", "d", finished=False)
    assert not verdict.ok and "unreadable" in verdict.line


@pytest.mark.parametrize("kind", ["device", "fifo", "large"])
def test_a_key_file_that_is_no_key_is_refused(tmp_path, kind):
    path = tmp_path / "key"
    if kind == "device":
        path = Path("/dev/zero")
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        path.write_bytes(b"k" * (signature.MAX_KEY_BYTES + 1))
    with pytest.raises(ConfigError, match=signature.KEY_FILE_ENV):
        signature.load_key({signature.KEY_FILE_ENV: str(path)})


def test_a_key_file_is_read(tmp_path):
    (tmp_path / "key").write_bytes(b"secret")
    assert signature.load_key({signature.KEY_FILE_ENV: str(tmp_path / "key")}) == b"secret"


# -- optional peers ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "peer"),
    [
        (["bench", "--quick"], "klimits"),
        (["bench", "--quick"], "pink"),
        (["simulate", "joint-space-jerk", "--quick"], "ruckig"),
        (["simulate", "ik", "--quick"], "pink"),
    ],
)
def test_a_missing_peer_is_one_line_naming_the_extra(monkeypatch, tmp_path, capsys, argv, peer):
    monkeypatch.setitem(sys.modules, peer, None)  # makes `import peer` fail
    assert main([*argv, "--out", str(tmp_path)]) == 2
    one_error_line(capsys, peer, "pip install -e '.[peers]'")
    assert list(tmp_path.iterdir()) == []


def test_the_peers_extra_pins_the_peers_and_dev_includes_it():
    from controllers.peers import PEERS

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    assert sorted(pin.split("==")[0] for pin in extras["peers"]) == sorted(PEERS.values())
    assert all("==" in pin for pin in extras["peers"])
    assert set(extras["peers"]) <= set(extras["dev"])
    readme = (ROOT / "README.md").read_text()
    assert "pip install -e '.[peers]'" in readme
    for pin in extras["peers"]:  # the versions the README's results name
        assert pin.split("==")[1] in readme, pin


def test_a_deep_stale_lock_file_is_taken_over(tmp_path):
    (tmp_path / LOCK_NAME).write_text("[" * 4096)
    notes: list[str] = []
    with OutputLock(tmp_path, "certify", notes.append):
        holder = json.loads((tmp_path / LOCK_NAME).read_text())
    assert holder == {"pid": os.getpid(), "command": "certify"}


def test_a_deep_report_manifest_lists_nothing_to_delete(tmp_path):
    from verify.report.files import MANIFEST, remove_previous

    (tmp_path / MANIFEST).write_text("[" * 100_000)
    (tmp_path / "mine.txt").write_text("kept")
    remove_previous(tmp_path)
    assert (tmp_path / "mine.txt").read_text() == "kept"
    assert json.loads((tmp_path / MANIFEST).read_text()) == []


def test_an_endless_configuration_file_is_refused():
    with pytest.raises(ConfigError, match="/dev/zero: larger than"):
        load_parameter_sets("/dev/zero")


def test_an_interruption_a_callback_swallowed_is_not_reported_twice(monkeypatch):
    """Inside ``handling``, "Exception ignored" reports (the KeyboardInterrupt a ctypes
    callback dropped, a half-built object's destructor) are silent once a signal arrived."""
    import signal
    import types

    from verify import interrupt

    reported = []
    monkeypatch.setattr(sys, "unraisablehook", reported.append)

    def unraisable(error):
        return types.SimpleNamespace(exc_value=error)

    with interrupt.handling():
        sys.unraisablehook(unraisable(KeyboardInterrupt()))  # no signal yet: reported
        with pytest.raises(KeyboardInterrupt):
            signal.raise_signal(signal.SIGTERM)
        sys.unraisablehook(unraisable(KeyboardInterrupt()))  # the signal's: silent
        sys.unraisablehook(unraisable(AttributeError("_ptr")))  # its consequence: silent
        with pytest.raises(KeyboardInterrupt):
            interrupt.check()
    assert [type(r.exc_value) for r in reported] == [KeyboardInterrupt]
    assert sys.unraisablehook == reported.append
