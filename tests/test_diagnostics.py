"""Arm diagnostics that tell the truth (issue #21, part 7): suggestions that are accepted values,
readable planes, ``info --tip/--tip-offset``, robopath's one-line errors from the API, branched
URDFs named with their branches; and (part 3) absurd link lengths refused, knots inside an
obstacle reported with their true depth."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import robopath as rp
from conftest import CONFIGS, one_message, run
from robopath.cli import main
from robopath.exceptions import ConfigError, FrameNameError, URDFError
from robopath.robot import RobotModel, erd
from robopath.robot.collision import AUTO_RADIUS
from robopath.robot.scara_dat import read_scara_dat
from robopath.robot.plane import axis_label

EXAMPLE1 = CONFIGS / "example1_bezier.toml"
URDF = CONFIGS.parent / "urdf" / "scara.urdf"


def test_the_plane_a_message_suggests_is_accepted(tmp_path, capsys):
    cfg = tmp_path / "xz.toml"
    text = EXAMPLE1.read_text().replace('"../urdf/scara.urdf"', f'"{URDF}"')
    cfg.write_text(text.replace("[robot]", '[robot]\nplane = "xz"'))
    assert main(["plan", str(cfg), "--optimizer", "slsqp", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "robot.plane = 'xz' is not the arm's plane: its joints turn about z [0.0, 0.0, 1.0]" \
        in err
    suggested = re.findall(r'robot\.plane = "([^"]+)" \(or a sign variant such as "([^"]+)"\)',
                           err)
    assert suggested == [("xy", "x-y")]
    for value in suggested[0]:          # both plan
        cfg.write_text(text.replace("[robot]", f'[robot]\nplane = "{value}"'))
        assert main(["plan", str(cfg), "--optimizer", "slsqp", "--quiet"]) == 0, value
        capsys.readouterr()


def test_tilted_directions_print_without_negative_zeros():
    v = np.array([-1e-17, 0.9553, 0.2955])
    assert axis_label(v) == "(0, 0.955, 0.295)"
    assert axis_label(np.array([0.0, 0.0, -1.0])) == "-z"


def test_info_takes_the_tip_and_its_offset(capsys):
    assert main(["info", "erd:ur5", "--tip", "tool0", "--tip-offset", "0,0,0.1"]) == 0
    assert "tip frame: tool0 + [0, 0, 0.1] m in it;" in capsys.readouterr().out
    assert main(["info", "erd:ur5", "--tip", "nosuch"]) == 2
    err = capsys.readouterr().err
    assert "--tip: no frame named 'nosuch'" in err and "robot.tip" not in err
    assert main(["info", "erd:ur5", "--tip-offset", "0,0"]) == 2
    assert capsys.readouterr().err.strip() == ("robopath: error: --tip-offset: expected X,Y,Z "
                                               "[m], got '0,0'")
    assert main(["info", "erd:ur5", "--tip-offset", "1e999,0,0", "--json"]) == 2   # no Infinity
    assert capsys.readouterr().err.strip() == ("robopath: error: --tip-offset: expected X,Y,Z "
                                               "[m], got '1e999,0,0'")


@pytest.mark.parametrize("intervals, words", [
    ("1,2,3", "expected a number or a list of numbers [s], got '1,2,3'"),
    ([1, "a"], "expected a number or a list of numbers [s], got [1, 'a']"),
    ([[1, 2], [3, 4]], "expected a number or a flat list of numbers [s], got an array of "
                       "shape (2, 2)"),
    (True, "expected a number or a list of numbers [s], got True"),
])
def test_api_type_errors_are_robopaths_one_line_errors(intervals, words):
    r = rp.check(str(EXAMPLE1), 2.0)
    with pytest.raises(rp.RobopathError) as info:
        rp.check(r, intervals)
    assert str(info.value) == f"intervals: {words}"
    assert "\n" not in str(info.value)


# ----------------------------------------------------------------- branched trees (part 7)
_INERTIAL = ('<inertial><origin xyz="{c} 0 0"/><mass value="1"/><inertia ixx="0.01" '
             'iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>')
_LIMIT = '<limit lower="-6" upper="6" velocity="10" effort="100"/>'


def _link(name: str, massive: bool = True) -> str:
    return f'<link name="{name}">{_INERTIAL.format(c=0.2) if massive else ""}</link>'


def _joint(name: str, parent: str, child: str, xyz: str = "0 0 0",
           kind: str = "revolute") -> str:
    axis = "" if kind == "fixed" else '<axis xyz="0 0 1"/>' + _LIMIT
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}"/>{axis}</joint>')


def two_arms_urdf() -> str:
    """Two planar 2R arms (0.5 m, 0.4 m) on one base, at (0, 0) and (0, 1) m."""
    return ('<robot name="two_arms">' + _link("base", False)
            + "".join(_link(n) for n in ("a1", "a2", "b1", "b2"))
            + _link("a_tip", False) + _link("b_tip", False)
            + _joint("a_j1", "base", "a1") + _joint("a_j2", "a1", "a2", "0.5 0 0")
            + _joint("a_tipj", "a2", "a_tip", "0.4 0 0", "fixed")
            + _joint("b_j1", "base", "b1", "0 1 0") + _joint("b_j2", "b1", "b2", "0.5 0 0")
            + _joint("b_tipj", "b2", "b_tip", "0.4 0 0", "fixed") + "</robot>")


def gripper_urdf() -> str:
    """A planar 2R arm (0.5 m, 0.4 m to the palm) whose palm carries two sliding fingers."""
    return ('<robot name="gripper">' + _link("base", False) + _link("l1") + _link("l2")
            + _link("palm", False) + _link("f1") + _link("f2") + _link("f1_tip", False)
            + _link("f2_tip", False)
            + _joint("j1", "base", "l1") + _joint("j2", "l1", "l2", "0.5 0 0")
            + _joint("palm_j", "l2", "palm", "0.4 0 0", "fixed")
            + _joint("finger1", "palm", "f1", "0 0.02 0", "prismatic")
            + _joint("finger2", "palm", "f2", "0 -0.02 0", "prismatic")
            + _joint("f1_tipj", "f1", "f1_tip", "0.05 0 0", "fixed")
            + _joint("f2_tipj", "f2", "f2_tip", "0.05 0 0", "fixed") + "</robot>")


def arm_config(urdf, robot: str = "", points=((0.5, 0.5), (0.4, 0.6), (0.3, 0.5)),
               extra: str = "") -> str:
    """A knots config on ``urdf`` (reachable by both arms of :func:`two_arms_urdf`)."""
    knots = [[float(v) for v in p] for p in points]
    return (f'[robot]\nurdf = "{urdf}"\n{robot}\n[limits]\nvelocity = [[-100, 100], '
            f'[-100, 100]]\n[path]\ncurve = "knots"\npoints = {knots}\n'
            f'[optimizer]\nmethod = "slsqp"\n{extra}')


def _accepted(line: str) -> list[str]:
    found = re.search(r"\(accepted: ([^)]*)\)", line)
    assert found, line
    return re.findall(r'"([^"]+)"', found.group(1))


@pytest.mark.parametrize("build, message", [
    (two_arms_urdf, "robot.tip is not given and the tree branches at link 'base': branch 1 ends "
                    "at link 'a_tip' (joints a_j1, a_j2), branch 2 ends at link 'b_tip' (joints "
                    "b_j1, b_j2); set robot.tip = \"<frame>\" (accepted: \"a_tip\", \"b_tip\"); "
                    "robot.joints then defaults to the first two movable joints on its chain"),
    (gripper_urdf, "robot.tip is not given and the tree branches at link 'palm': branch 1 ends "
                   "at link 'f1_tip' (joint finger1), branch 2 ends at link 'f2_tip' (joint "
                   "finger2), below the planned joints ['j1', 'j2']; set robot.tip = \"<frame>\" "
                   "(accepted: \"palm\", \"f1_tip\", \"f2_tip\")"),
])
def test_a_branched_urdf_names_its_branches_and_asks_for_the_tip(tmp_path, capsys, build,
                                                                 message):
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(build())
    cfg = tmp_path / "arm.toml"
    cfg.write_text(arm_config(urdf))
    out = tmp_path / "out"
    code, _, err = run(capsys, "plan", cfg, "--out", out, "--quiet")
    assert code == 2
    assert one_message(err) == f"robopath: error: {urdf}: {message}"
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["arm.toml",
                                                                               "arm.urdf"]
    with pytest.raises(rp.RobopathError) as info:       # the API: robopath's error, its value
        RobotModel(urdf)
    assert isinstance(info.value, FrameNameError) and info.value.value in ("b_tip", "f2_tip")
    for tip in _accepted(message):                      # every suggested value plans
        cfg.write_text(arm_config(urdf, f'tip = "{tip}"'))
        code, _, err = run(capsys, "plan", cfg, "--quiet")
        assert code == 0, (tip, err)
        assert RobotModel(urdf, tip=tip).tip_name == tip


def test_a_branched_urdf_planned_on_one_chain_keeps_its_default_tip(tmp_path):
    urdf = tmp_path / "two_arms.urdf"
    urdf.write_text(two_arms_urdf())
    # The chain's last frame is on the planned branch: as before.
    assert RobotModel(urdf, joints=["b_j1", "b_j2"]).tip_name == "b_tip"
    # The planned joints choose the branch: its one leaf (was b_tip, "do not span a plane").
    arm = RobotModel(urdf, joints=["a_j1", "a_j2"])
    assert arm.tip_name == "a_tip" and arm.tip_problem is None
    assert arm.geometry.two_link.l1 == pytest.approx(0.5)
    assert arm.geometry.two_link.l2 == pytest.approx(0.4)
    # The tip chooses the default joints.
    assert RobotModel(urdf, tip="b_tip").joint_names == ["b_j1", "b_j2"]
    # A serial arm with a fixed side branch (the panda's hand frame beside its fingers).
    panda = RobotModel(erd.resolve("erd:panda"), require_planar=False)
    assert panda.tip_name == "panda_hand_tcp" and panda.tip_problem is None
    # Every joint planned (a joint-space path: the tip only reports): the chain's last frame,
    # as before, although the fingers branch below the hand.
    every = RobotModel(erd.resolve("erd:panda"), require_planar=False, all_joints=True)
    assert every.tip_name == "panda_hand_tcp" and every.tip_problem is None
    assert len(every.joint_names) >= 8


def test_info_lists_the_branches(tmp_path, capsys):
    urdf = tmp_path / "two_arms.urdf"
    urdf.write_text(two_arms_urdf())
    code, out, err = run(capsys, "info", urdf)
    assert code == 0, err
    lines = out.splitlines()
    assert ("tree branches at link base: branch 1: a_tip (joints a_j1, a_j2); branch 2: b_tip "
            "(joints b_j1, b_j2)") in lines
    assert any(ln.startswith("tip: a guess (a_tip): robot.tip is not given") for ln in lines)
    code, out, _ = run(capsys, "info", urdf, "--tip", "b_tip", "--json")
    desc = json.loads(out)
    assert code == 0 and desc["tip"] == "b_tip" and desc["joints"] == ["b_j1", "b_j2"]
    assert desc["tip_problem"] is None
    assert desc["branches"] == [{"link": "base", "branches": [
        {"ends": ["a_tip"], "joints": ["a_j1", "a_j2"]},
        {"ends": ["b_tip"], "joints": ["b_j1", "b_j2"]}]}]


# ------------------------------------------------------- absurd geometry, obstacles (part 3)
def planar_2r_urdf(l1: str = "0.5", l2: str = "0.4") -> str:
    """A horizontal 2R arm without collision geometry (robopath gives it capsules)."""
    return ('<robot name="planar_2r">' + _link("base", False) + _link("a") + _link("b")
            + _link("tip", False) + _joint("j1", "base", "a") + _joint("j2", "a", "b", f"{l1} 0 0")
            + _joint("tj", "b", "tip", f"{l2} 0 0", "fixed") + "</robot>")


def test_an_absurd_link_length_is_refused_naming_the_joint(tmp_path, capsys):
    urdf = tmp_path / "huge.urdf"
    urdf.write_text(planar_2r_urdf(l1="1e30"))
    cfg = tmp_path / "huge.toml"
    cfg.write_text(arm_config(urdf, points=((0.6, 0.2), (0.5, 0.4))))
    code, _, err = run(capsys, "plan", cfg, "--quiet")
    assert code == 2
    assert one_message(err) == (
        f"robopath: error: {urdf}: joint 'j2' puts link 'b' 1e+30 m from link 'a': robopath "
        "accepts links up to 1000 m (URDF lengths are metres; a longer one is a typo or a unit "
        "slip, and would swamp the other links' lengths in double precision)")
    with pytest.raises(URDFError) as info:
        RobotModel(urdf)
    assert info.value.value == 1e30
    dat = tmp_path / "SCARA.DAT"                        # the same ceiling, on its line
    lines = (CONFIGS / "SCARA.DAT").read_text().splitlines()
    dat.write_text("\n".join(["1e30, 0.5"] + lines[1:]) + "\n")
    with pytest.raises(ConfigError) as info:
        read_scara_dat(dat)
    assert info.value.message == (f"{dat}: line 1: link lengths [1e+30, 0.5] m: robopath "
                                  "accepts links up to 1000 m (a longer one is a typo or a unit "
                                  "slip)") and info.value.value == 1e30
    # Within the ceiling, links so disparate the workspace is a thin annulus: out of reach.
    urdf.write_text(planar_2r_urdf(l1="999"))
    code, _, err = run(capsys, "plan", cfg, "--quiet")
    assert code == 2
    assert one_message(err) == (
        "robopath: error: knot 1 at (0.6000, 0.2000) m is out of reach: it is 0.6325 m from "
        "joint 1, outside the arm's annulus [998.6000, 999.4000] m; plane axes (x, y), joint 1 "
        "at (0.0000, 0.0000) m (robot.plane, robopath info)")


@pytest.mark.parametrize("shape, size, offset, depth", [
    # A sphere of radius r centred d beyond the tip on link b's axis: the capsule (radius
    # AUTO_RADIUS(0.4) = 0.04 m, ending at the tip) is inside it by r + 0.04 - d.
    ("sphere", [0.1], 0.03, 0.1 + 0.04 - 0.03),
    ("sphere", [0.5], 0.2, 0.5 + 0.04 - 0.2),
    # A flat box centred on the tip: the least way out is along z, half its height + 0.04.
    ("box", [0.3, 0.3, 0.1], 0.0, 0.05 + 0.04),
])
def test_a_knot_inside_an_obstacle_reports_the_true_depth(tmp_path, capsys, shape, size, offset,
                                                          depth):
    urdf = tmp_path / "2r.urdf"
    urdf.write_text(planar_2r_urdf())
    arm = RobotModel(urdf)
    knot = np.array([0.6, 0.2])
    elbow, tip = arm.joint_points(arm.inverse_kinematics(knot[None]))[0][1:]
    assert AUTO_RADIUS(0.4) == pytest.approx(0.04)
    centre = tip + offset * (tip - elbow) / np.linalg.norm(tip - elbow)
    cfg = tmp_path / "inside.toml"
    cfg.write_text(arm_config(urdf, points=(knot, (0.5, 0.4)), extra=(
        f'[[obstacles]]\nshape = "{shape}"\nsize = {size}\n'
        f'position = [{float(centre[0])!r}, {float(centre[1])!r}, 0.0]\nname = "post"\n')))
    code, _, err = run(capsys, "check", cfg, "--intervals", "1")
    assert code == 2
    line = one_message(err)
    assert line.startswith(f"robopath: error: {cfg}: knot 1 at (0.6000, 0.2000) m: link 'b' is "
                           "inside post (penetration "), line
    assert float(re.search(r"penetration ([0-9.e+-]+) m\)$", line).group(1)) == \
        pytest.approx(depth, abs=5e-5)


# ------------------------------------------------------------------------------ bounded work
def test_more_obstacles_than_the_documented_limit_are_refused(tmp_path, capsys):
    from robopath.config import MAX_OBSTACLES

    text = (CONFIGS / "example1_bezier.toml").read_text().replace(
        '"../urdf/scara.urdf"', json.dumps(str(CONFIGS.parent / "urdf" / "scara.urdf")))
    ball = '[[obstacles]]\nshape = "sphere"\nsize = [0.1]\nposition = [20.0, 0.0, 0.0]\n'
    cfg = tmp_path / "many.toml"
    cfg.write_text(text + "\n" + ball * (MAX_OBSTACLES + 1))
    assert main(["plan", str(cfg), "--quiet", "--out", str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.strip() == (f"robopath: error: {cfg}: obstacles: 10001 "
                                               "obstacles (at most 10000)")
    assert not (tmp_path / "out").exists()


def test_a_result_file_over_the_size_limit_is_refused_before_it_is_parsed(tmp_path, capsys,
                                                                          monkeypatch):
    """The limit (64 MiB) lowered to a real result's size less one byte: refused, naming the
    file; at its size exactly, the same file plots."""
    from robopath.output import rebuild

    result = tmp_path / "r.json"
    assert main(["plan", str(CONFIGS / "example1_bezier.toml"), "--optimizer", "slsqp",
                 "--quiet", "--json", str(result)]) == 0
    size = result.stat().st_size
    monkeypatch.setattr(rebuild, "MAX_RESULT_BYTES", size - 1)
    assert main(["plot", str(result), "--out", str(tmp_path / "figs")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"robopath: error: {result}: more than {(size - 1) / 2 ** 20:.4g} MiB, "
                   "larger than any result robopath writes"), err
    assert not (tmp_path / "figs").exists()
    with pytest.raises(ConfigError, match="larger than any result"):
        rebuild.load_result(result)
    monkeypatch.setattr(rebuild, "MAX_RESULT_BYTES", size)
    assert rebuild.load_result(result)["total_time"] > 0


def test_a_urdf_number_the_parser_cannot_read_is_refused_not_dropped(tmp_path, capsys):
    """urdfdom prints an error for ixy="0,0" and drops the link's inertia (zeros, mass kept):
    robopath refuses the file naming the link, the element and the text."""
    urdf = tmp_path / "arm.urdf"
    text = (CONFIGS.parent / "urdf" / "scara.urdf").read_text()
    assert text.count('ixy="0"') >= 2
    urdf.write_text(text.replace('ixy="0"', 'ixy="0,0"', 2).replace('ixy="0,0"', 'ixy="0"', 1))
    with pytest.raises(URDFError) as info:
        RobotModel(urdf)
    assert info.value.message == (f"{urdf}: link 'link2': <inertia ixy=\"0,0\">: expected 1 "
                                  "number (the URDF parser cannot read it and would ignore "
                                  "the element)")
    assert main(["info", str(urdf)]) == 2
    assert capsys.readouterr().err.strip() == f"robopath: error: {info.value.message}"
