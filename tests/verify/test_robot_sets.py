"""A robot's joints as parameter sets: ``certify --urdf`` and ``--robot`` (verify.sets.robot)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from controllers.robot import arm_joint_names, arm_limits, baxter_arm, example_robot_urdf
from verify.commands import build_parser, main
from verify.sets.config_file import baxter_parameter_sets
from verify.sets.definition import ConfigError, ParameterSet
from verify.sets.robot import from_args, per_joint_value, read_urdf

#: Four joints: two with limits (a revolute and a prismatic one), a continuous one and a
#: revolute one without a velocity limit.
URDF = """<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1.25" upper="2.5" velocity="1.75" effort="10"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
    <limit velocity="3.0" effort="10"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="l2"/><child link="l3"/><axis xyz="1 0 0"/>
    <limit lower="0.0" upper="0.25" velocity="0.5" effort="10"/>
  </joint>
  <joint name="stuck" type="revolute">
    <parent link="l3"/><child link="l4"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" velocity="0" effort="10"/>
  </joint>
</robot>
"""


@pytest.fixture
def urdf(tmp_path):
    path = tmp_path / "tiny.urdf"
    path.write_text(URDF, encoding="utf-8")
    return path


def test_urdf_limits_are_pinocchios(urdf):
    """The joints kept carry pinocchio's model limits, which are the numbers written above;
    the continuous joint and the one without a velocity limit are left out, with reasons."""
    joints = read_urdf(urdf)
    model = pin.buildModelFromUrdf(str(urdf))
    assert joints.robot == "tiny" and joints.names == ("hinge", "slide")
    ids = [model.getJointId(name) for name in joints.names]
    q = [model.joints[i].idx_q for i in ids]
    v = [model.joints[i].idx_v for i in ids]
    np.testing.assert_array_equal(joints.q_min, model.lowerPositionLimit[q])
    np.testing.assert_array_equal(joints.q_max, model.upperPositionLimit[q])
    np.testing.assert_array_equal(joints.dq_max, model.velocityLimit[v])
    assert (joints.q_min, joints.q_max, joints.dq_max) == ((-1.25, 0.0), (2.5, 0.25), (1.75, 0.5))
    skipped = dict(joints.skipped)
    assert set(skipped) == {"spin", "stuck"} and "continuous" in skipped["spin"]


def sets_of(*options: str, notes: list[str] | None = None) -> list[ParameterSet] | None:
    """The sets ``certify OPTIONS`` builds from ``--urdf``/``--robot``."""
    args = build_parser().parse_args(["certify", *options])
    return from_args(args, (notes if notes is not None else []).append)


def test_baxter_arm_from_robot_equals_the_builtin_sets():
    """``--robot baxter --joints <right arm>`` gives the built-in Baxter sets (read through
    :mod:`controllers.robot`'s reduced model) up to their names."""
    joints = ",".join(arm_joint_names("right"))
    sets = sets_of("--robot", "baxter", "--joints", joints, "--dt", "0.01", "--ddq-max", "12")
    assert sets is not None
    builtin = baxter_parameter_sets(time_steps=(0.01,))
    assert [p.name for p in sets] == [f"baxter_{j}" for j in arm_joint_names("right")]
    assert [p.to_dict() | {"name": ""} for p in sets] == [
        p.to_dict() | {"name": ""} for p in builtin
    ]
    limits = arm_limits(baxter_arm("right"), 12.0)
    np.testing.assert_array_equal([p.dq_max for p in sets], limits.dq_max)


def test_per_joint_values():
    names = ("a", "b", "c")
    assert per_joint_value("--ddq-max", "12", names) == 12.0
    assert per_joint_value("--ddq-max", "10,12.5,1e1", names) == [10.0, 12.5, 10.0]
    with pytest.raises(ConfigError, match=r"--ddq-max: 2 values for 3 joints \(a, b, c\)"):
        per_joint_value("--ddq-max", "10,12", names)
    with pytest.raises(ConfigError, match="--q-error: expected a number"):
        per_joint_value("--q-error", "1,x,3", names)


def run_certify(tmp_path, capsys, *options: str) -> tuple[int, str]:
    out = tmp_path / "out"
    code = main(["certify", "--out", str(out), "--workers", "1", "--no-progress", *options])
    err = capsys.readouterr().err
    assert not out.exists()
    return code, err


def test_per_joint_options_reach_each_joint(urdf, tmp_path, capsys):
    """One number per joint, in the model's order of the joints kept, and the API's names."""
    argv = ["--urdf", str(urdf), "--dt", "0.01", "--ddq-max", "10,20"]
    notes: list[str] = []
    sets = sets_of(*argv, "--ddq-error", "0.5", "--q-error=1e-3,0", "--dq-error", "0", notes=notes)
    assert sets == [
        ParameterSet(
            "tiny_hinge", -1.25, 2.5, 1.75, 10.0, 0.01, accel_error=0.5, position_error=1e-3
        ),
        ParameterSet("tiny_slide", 0.0, 0.25, 0.5, 20.0, 0.01, accel_error=0.5),
    ]
    assert len(notes) == 2 and "spin" in notes[0] and "stuck" in notes[1]
    jerk = sets_of(*argv[:4], "--ddq-max", "10", "--dddq-max", "5000", "--joints", "slide")
    assert jerk == [ParameterSet("tiny_slide", 0.0, 0.25, 0.5, 10.0, 0.01, jerk_max=5000.0)]
    assert sets_of(*argv, "--ddq-min=-10,-20") == sets_of(*argv)  # the symmetric ddq_min
    assert sets_of("--samples", "3") is None  # no robot: the file or the built-in sets


@pytest.mark.parametrize(
    ("options", "words"),
    [
        (["--robot", "ur5"], ["--robot ur5 needs --dt"]),
        (["--robot", "ur5", "--dt", "0.002"], ["needs --ddq-max"]),
        (["--dt", "0.002", "--ddq-max", "10"], ["--dt, --ddq-max: only with --urdf"]),
        (["--robot", "no_such_robot", "--dt", "0.01", "--ddq-max", "1"], ["no URDF", "ur5"]),
        (["--robot", "ur5", "--dt", "0.002", "--ddq-max", "10,1"], ["2 values for 6 joints"]),
        (["--robot", "ur5", "--dt", "0.002", "--ddq-max", "10", "--ddq-min", "-5"], ["symmetric"]),
        (["--robot", "ur5", "--dt", "0.002", "--ddq-max", "10", "--joints", "x"], ["--joints"]),
        (["--robot", "ur5", "--dt", "0", "--ddq-max", "10"], ["'dt' must be positive"]),
        (["--robot", "ur5", "--urdf", "x.urdf"], ["not allowed with argument"]),
        (["--robot", "ur5", "--config", "x.toml", "--dt", "1", "--ddq-max", "1"], ["--config"]),
    ],
)
def test_bad_options_exit_2_with_one_line(tmp_path, capsys, options, words):
    code, err = run_certify(tmp_path, capsys, *options)
    assert code == 2 and err.count("\n") == 1, err
    for word in words:
        assert word in err


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (None, ["URDF file not found"]),
        ("<robot name='x'><link name='a'/>", ["not a URDF pinocchio can read", "XML"]),
        ("not xml at all", ["not a URDF pinocchio can read"]),
    ],
)
def test_bad_urdf_exits_2_with_one_line(tmp_path, capsys, text, words):
    path = tmp_path / "robot.urdf"
    if text is not None:
        path.write_text(text, encoding="utf-8")
    code, err = run_certify(tmp_path, capsys, "--urdf", str(path), "--dt", "0.01", "--ddq-max", "1")
    assert code == 2 and err.count("\n") == 1, err
    assert str(path) in err
    for word in words:
        assert word in err


def test_a_urdf_without_certifiable_joints_exits_2(tmp_path, capsys):
    """Every joint left out: one note each, then the error line."""
    path = tmp_path / "robot.urdf"
    path.write_text(URDF.replace('velocity="1.75"', 'velocity="0"').replace('"0.5"', '"0"'))
    code, err = run_certify(tmp_path, capsys, "--urdf", str(path), "--dt", "0.01", "--ddq-max", "1")
    lines = err.splitlines()
    assert code == 2 and len(lines) == 5 and all("left out" in line for line in lines[:4])
    assert "no joint with finite position and velocity limits" in lines[4]


def test_example_robot_data_names():
    assert example_robot_urdf("ur5").name == "ur5_robot.urdf"
    assert {example_robot_urdf(n).name for n in ("panda", "baxter")} == {
        "panda.urdf",
        "baxter.urdf",
    }
    with pytest.raises(FileNotFoundError, match="ur5"):
        example_robot_urdf("no_such_robot")
