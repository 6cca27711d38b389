"""``certify --urdf`` end to end with the real oracles, then ``--resume`` and ``audit``."""

from __future__ import annotations

import json

import pytest

from tests.verify.test_robot_sets import URDF
from verify import cli

pytestmark = pytest.mark.slow


def test_urdf_joints_certify_resume_and_audit(tmp_path, capsys):
    """Two joints of a URDF are certified against the three oracles; the store holds the
    sets themselves, so ``--resume`` rebuilds the same configuration (every task kept) and
    ``audit`` re-solves stored states from the stored sets."""
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(URDF, encoding="utf-8")
    out = tmp_path / "out"
    argv = ["certify", "--out", str(out), "--urdf", str(urdf), "--dt", "0.01"]
    argv += ["--ddq-max", "10,20", "--samples", "12", "--workers", "1", "--no-progress"]
    assert cli.main(argv) == 0
    captured = capsys.readouterr()
    assert "certified: true" in captured.out and "left out (continuous" in captured.err
    cert = json.loads((out / "certificate.json").read_text())
    sets = {p["name"]: p for p in cert["parameter_sets"]}
    assert set(sets) == {"tiny_hinge", "tiny_slide"}
    assert (sets["tiny_slide"]["q_max"], sets["tiny_slide"]["ddq_max"]) == (0.25, 20.0)
    assert cli.main([*argv, "--resume"]) == 0
    assert ", 2 resumed," in capsys.readouterr().out
    assert cli.main(["audit", "--out", str(out), "--no-progress", "--samples", "2"]) == 0
    assert "audit: everything agrees" in capsys.readouterr().out
