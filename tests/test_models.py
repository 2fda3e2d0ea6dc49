"""Models users hold (issue #22): ``rp.plan(model=pin.Model | RobotWrapper, tip=...)``.

The model is written back as URDF text (robopath.robot.from_model); the checks here are
Pinocchio's own: RNEA and frame placements of the given model against the rebuilt one, and the
same plans as from the URDF file.
"""

from __future__ import annotations

import tomllib

import numpy as np
import pinocchio as pin
import pytest

import robopath as rp
from conftest import CONFIGS, URDF
from robopath.robot import erd, package_dirs
from robopath.robot.from_model import urdf_from_model

EXAMPLE1 = CONFIGS / "example1_bezier.toml"


def _animate_elsewhere(result, tmp_path):
    """``robopath animate`` of the result's JSON in another process: (its run, the JSON)."""
    import os
    import subprocess
    import sys

    path = tmp_path / "r.json"
    path.write_text(result.to_json())
    out = subprocess.run([sys.executable, "-m", "robopath", "animate", str(path), "--html",
                          str(tmp_path / "a.html")], capture_output=True, text=True,
                         timeout=120, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    return out, path


def _heavier_link2():
    """The SCARA's model with link 2 four times heavier (a model changed from its file)."""
    heavy = pin.buildModelFromUrdf(str(URDF))
    heavy.inertias[2] = pin.Inertia(4.0 * heavy.inertias[2].mass, heavy.inertias[2].lever,
                                    4.0 * heavy.inertias[2].inertia)
    return heavy


def example1_without_urdf() -> dict:
    data = tomllib.loads(EXAMPLE1.read_text())
    data["robot"].pop("urdf")
    return data


@pytest.mark.parametrize("name", ["scara", "erd:ur5", "erd:panda"])
def test_a_model_written_back_as_urdf_is_the_same_model(name):
    path = URDF if name == "scara" else erd.resolve(name)
    given = pin.buildModelFromUrdf(str(path))
    rebuilt = pin.buildModelFromXML(urdf_from_model(given))
    assert (rebuilt.nq, rebuilt.nv, rebuilt.njoints) == (given.nq, given.nv, given.njoints)
    assert list(rebuilt.names) == list(given.names)
    np.testing.assert_array_equal(rebuilt.lowerPositionLimit, given.lowerPositionLimit)
    np.testing.assert_array_equal(rebuilt.effortLimit, given.effortLimit)
    d1, d2 = given.createData(), rebuilt.createData()
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = pin.randomConfiguration(given)
        v, a = rng.normal(size=given.nv), rng.normal(size=given.nv)
        np.testing.assert_allclose(pin.rnea(rebuilt, d2, q, v, a), pin.rnea(given, d1, q, v, a),
                                   atol=1e-12, rtol=1e-12)
        pin.framesForwardKinematics(given, d1, q)
        pin.framesForwardKinematics(rebuilt, d2, q)
        for f in given.frames:
            np.testing.assert_allclose(d2.oMf[rebuilt.getFrameId(f.name)].homogeneous,
                                       d1.oMf[given.getFrameId(f.name)].homogeneous, atol=1e-12)


def test_example1_from_a_model_and_from_a_robot_wrapper_plans_the_thesis_time():
    from_file = rp.plan(str(EXAMPLE1), method="slsqp")
    model = pin.buildModelFromUrdf(str(URDF))
    r = rp.plan(example1_without_urdf(), model=model, tip="tool", method="slsqp")
    assert r.feasible and r.total_time == pytest.approx(5.8549, abs=2e-3)
    assert r.total_time == pytest.approx(from_file.total_time, abs=1e-9)
    assert r.to_dict()["robot"]["urdf"] == "mem:scara"
    # A config file's robot.urdf gives way to model=, as to any keyword.
    over = rp.plan(str(EXAMPLE1), model=model, tip="tool", method="slsqp")
    assert over.total_time == r.total_time and over.to_dict()["robot"]["urdf"] == "mem:scara"
    wrapper = pin.RobotWrapper.BuildFromURDF(str(URDF), package_dirs=package_dirs(URDF))
    w = rp.plan(example1_without_urdf(), model=wrapper, tip="tool", method="slsqp")
    assert w.total_time == pytest.approx(from_file.total_time, abs=1e-9)
    np.testing.assert_allclose(w.to_dict()["constraints"]["torque"]["max"],
                               from_file.to_dict()["constraints"]["torque"]["max"], atol=1e-9)


def test_a_ur5_robot_wrapper_plans_joint_waypoints_as_its_urdf_does(tmp_path):
    path = erd.resolve("erd:ur5")
    wrapper = pin.RobotWrapper.BuildFromURDF(str(path), package_dirs=package_dirs(path))
    keys = dict(curve="joints", points=[[0, -90, 90, 0, 0, 0], [30, -60, 60, 10, 20, 0],
                                        [60, -90, 90, 0, 0, 0]], method="slsqp",
                limits={"velocity": [[-90, 90]] * 6, "acceleration": [[-180, 180]] * 6,
                        "jerk": [[-720, 720]] * 6})
    r = rp.plan(model=wrapper, **keys)
    ref = rp.plan(urdf="erd:ur5", **keys)
    assert r.feasible and r.joint_names == ref.joint_names and len(r.joint_names) == 6
    assert r.total_time == pytest.approx(ref.total_time, abs=1e-9)
    # A later command in another process cannot find the model: it says so.
    out, result = _animate_elsewhere(r, tmp_path)
    assert out.returncode == 2, out.stderr
    assert out.stderr.strip() == (
        f"robopath: error: {result}: robot.urdf: mem:ur5 is a model from memory "
        "(rp.plan(model=...)) that this process does not hold; a later command needs the URDF "
        "file: plan with urdf= (the file) instead (a file of that name: write ./mem:ur5)")
    assert not (tmp_path / "a.html").exists()


def test_what_a_model_cannot_be_is_one_line():
    with pytest.raises(rp.RobopathError) as info:
        rp.plan(example1_without_urdf(), model="scara.urdf")
    assert info.value.message == ("model=: expected a pinocchio.Model or a "
                                  "pinocchio.RobotWrapper, got str")
    floating = pin.buildModelFromUrdf(str(URDF), pin.JointModelFreeFlyer())
    with pytest.raises(rp.RobopathError, match=r"model=: joint 'root_joint' is a "
                                               r"JointModelFreeFlyer, which robopath cannot "
                                               r"plan \(revolute and prismatic joints only\)"):
        rp.plan(example1_without_urdf(), model=floating, tip="tool")
    with pytest.raises(TypeError, match="not both"):
        rp.plan(example1_without_urdf(), model=pin.buildModelFromUrdf(str(URDF)),
                scara_dat=str(CONFIGS / "SCARA.DAT"))


def test_urdf_beside_model_names_the_file_later_commands_rebuild(tmp_path):
    """urdf= beside model=: the file's own model is planned from the file (the result names
    it, and a later process animates it); a changed model is planned as given, named
    mem:NAME, with the file recorded as its source."""
    model = pin.buildModelFromUrdf(str(URDF))
    same = rp.plan(example1_without_urdf(), model=model, urdf=str(URDF), tip="tool",
                   method="slsqp")
    ref = rp.plan(str(EXAMPLE1), method="slsqp")
    assert same.total_time == pytest.approx(ref.total_time, abs=1e-12)
    assert same.robot["urdf"] == str(URDF.resolve()) and "model_source" not in same.robot
    out, _ = _animate_elsewhere(same, tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "a.html").stat().st_size > 100_000
    heavy = _heavier_link2()
    changed = rp.plan(example1_without_urdf(), model=heavy, urdf=str(URDF), tip="tool",
                      method="slsqp")
    assert changed.robot["urdf"].startswith("mem:scara")
    assert changed.robot["model_source"] == str(URDF)
    tau, tau_ref = (np.asarray(r.to_dict()["constraints"]["torque"]["max"]) for r in
                    (changed, ref))
    assert abs(tau[1]) > 2.0 * abs(tau_ref[1])          # joint 2 carries the heavier link
    wrapper = pin.RobotWrapper.BuildFromURDF(str(erd.resolve("erd:ur5")),
                                             package_dirs=package_dirs(erd.resolve("erd:ur5")))
    r = rp.plan(model=wrapper, urdf="erd:ur5", curve="joints", method="slsqp",
                points=[[0, -90, 90, 0, 0, 0], [30, -60, 60, 10, 20, 0]],
                limits={"velocity": [[-90, 90]] * 6})
    assert r.robot["urdf"] == str(erd.resolve("erd:ur5"))
    with pytest.raises(rp.URDFError, match="beside model=: cannot read it"):
        rp.plan(example1_without_urdf(), model=model, urdf=str(tmp_path / "no.urdf"))


def test_a_tool_frame_added_in_code_is_kept_and_plannable():
    """An OP frame added with addFrame on joint 2 (its parent frame the universe, as
    pin.Frame(name, joint, placement, type) leaves it) is the tip: the same plan as the
    URDF's own tool frame at the same place."""
    model = pin.buildModelFromUrdf(str(URDF))
    tool = model.frames[model.getFrameId("tool")]
    jid = model.getJointId("joint2")
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    at = data.oMi[jid].actInv(data.oMf[model.getFrameId("tool")])   # tool in joint 2's frame
    model.addFrame(pin.Frame("my_tool", jid, at, pin.FrameType.OP_FRAME))
    assert tool.parentJoint != jid          # the URDF's tool hangs on joint 4 (locked at 0)
    r = rp.plan(example1_without_urdf(), model=model, tip="my_tool", method="slsqp")
    ref = rp.plan(str(EXAMPLE1), method="slsqp")
    assert r.total_time == pytest.approx(ref.total_time, abs=1e-9)


def test_models_a_urdf_cannot_say_are_refused_in_one_line():
    model = pin.buildModelFromUrdf(str(URDF))
    f = model.getFrameId("link1")
    frame = model.frames[f]
    frame.placement = pin.SE3(np.eye(3), np.array([0.1, 0.0, 0.0]))
    model.frames[f] = frame
    with pytest.raises(rp.RobopathError, match=r"model=: link 'link1' is not at its joint "
                                               r"'joint1'"):
        urdf_from_model(model)
    bare = pin.Model()
    bare.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "j1")
    with pytest.raises(rp.RobopathError, match=r"model=: the model has no link frames"):
        urdf_from_model(bare)
    fid = bare.addJointFrame(1, 0)
    bare.addBodyFrame("l1", 1, pin.SE3.Identity(), fid)
    bare.addJoint(1, pin.JointModelRZ(), pin.SE3.Identity(), "j2")
    with pytest.raises(rp.RobopathError, match=r"model=: joint 'j2' has no link frame"):
        urdf_from_model(bare)
    fid = bare.addJointFrame(2, bare.getFrameId("l1"))
    bare.addBodyFrame("l2", 2, pin.SE3.Identity(), fid)
    with pytest.raises(rp.RobopathError, match=r"model=: the model has no root link frame"):
        urdf_from_model(bare)       # j1's parent is the universe itself, no link


def _example1_with_fixture(clearance=0.01):
    from test_obstacles import FIXTURE

    data = example1_without_urdf()
    data["obstacles"] = [dict(FIXTURE)]
    data["limits"]["clearance"] = clearance
    return data


def test_geometry_beside_model_is_the_clearance_and_the_drawing(tmp_path):
    """geometry= (or a RobotWrapper's own models): the clearance to an obstacle is computed
    on the given collision geometry (the same plan as from the file; without it the
    automatic capsules give another) and animate draws the given visuals, no file needed."""
    ref_data = _example1_with_fixture()
    ref_data["robot"]["urdf"] = str(URDF)
    ref = rp.plan(ref_data, method="slsqp")
    model = pin.buildModelFromUrdf(str(URDF))
    collision = pin.buildGeomFromUrdf(model, str(URDF), pin.GeometryType.COLLISION)
    visual = pin.buildGeomFromUrdf(model, str(URDF), pin.GeometryType.VISUAL)
    given = rp.plan(_example1_with_fixture(), model=model, geometry=(collision, visual),
                    tip="tool", method="slsqp")
    # The automatic capsules come closer (8 mm less at knot 1: the 1 cm limit is refused).
    capsules = rp.plan(_example1_with_fixture(0.0), model=model, tip="tool", method="slsqp")
    c_ref, c_given, c_caps = (r.to_dict()["clearance"] for r in (ref, given, capsules))
    assert given.feasible and given.total_time == pytest.approx(ref.total_time, abs=1e-9)
    assert c_given["min"] == pytest.approx(c_ref["min"], abs=1e-9)
    assert c_given["link"] == c_ref["link"] and c_given["link"] in {
        model.frames[o.parentFrame].name for o in collision.geometryObjects}
    assert abs(c_caps["min"] - c_ref["min"]) > 1e-4        # the capsules are another shape
    wrapper = pin.RobotWrapper.BuildFromURDF(str(URDF), package_dirs=package_dirs(URDF))
    own = rp.plan(_example1_with_fixture(), model=wrapper, tip="tool", method="slsqp")
    assert own.to_dict()["clearance"]["min"] == pytest.approx(c_ref["min"], abs=1e-9)
    # The drawing: the given visuals, in this process, with no URDF file named.
    page = rp.animate(given, tmp_path / "given.html")
    from_file = rp.animate(ref, tmp_path / "file.html")
    assert given.robot["urdf"].startswith("mem:scara")
    from robopath.output.animation import build_scene

    scenes = [build_scene(r.to_dict(), robot=rp.problem(r).robot, meshes=False)
              for r in (given, ref)]
    names = [sorted(v.name for v in s.robot_drawing.visuals) for s in scenes]
    assert names[0] == names[1] and len(names[0]) == visual.ngeoms
    assert page.stat().st_size == pytest.approx(from_file.stat().st_size, rel=0.02)


def test_geometry_without_a_model_or_of_a_wrong_type_is_one_line():
    model = pin.buildModelFromUrdf(str(URDF))
    collision = pin.buildGeomFromUrdf(model, str(URDF), pin.GeometryType.COLLISION)
    with pytest.raises(TypeError, match="geometry= .* goes with model="):
        rp.plan(str(EXAMPLE1), geometry=collision)
    with pytest.raises(rp.RobopathError) as info:
        rp.plan(example1_without_urdf(), model=model, geometry="scara.urdf", tip="tool")
    assert info.value.message == ("geometry=: expected a pinocchio.GeometryModel (for "
                                  "clearance and drawing) or a (collision, visual) pair of "
                                  "them, got str")


def test_urdf_beside_model_is_found_as_the_config_finds_it(tmp_path, monkeypatch):
    """A relative urdf= is the config file's neighbour when the source is a file (as the
    config resolves robot.urdf), the current folder's otherwise; a file that is not the
    model's (other joints) is refused; the source is recorded for that plan only."""
    import shutil

    folder = tmp_path / "cfg"
    folder.mkdir()
    shutil.copy(URDF, folder / "scara.urdf")
    cfg = folder / "ex1.toml"
    cfg.write_text(EXAMPLE1.read_text().replace('urdf = "../urdf/scara.urdf"',
                                               'urdf = "scara.urdf"'))
    heavy = _heavier_link2()
    monkeypatch.chdir(tmp_path)         # no scara.urdf here: only the config's folder has it
    r = rp.plan(cfg, model=heavy, urdf="scara.urdf", tip="tool", method="slsqp")
    assert r.robot["model_source"] == str((folder / "scara.urdf").resolve())
    assert r.robot["urdf"].startswith("mem:scara")
    with pytest.raises(rp.URDFError, match="cannot read it"):      # keywords: the cwd's
        rp.plan(example1_without_urdf(), model=heavy, urdf="scara.urdf", tip="tool")
    again = rp.plan(example1_without_urdf(), model=heavy, tip="tool", method="slsqp")
    assert "model_source" not in again.robot                      # not the earlier plan's
    assert again.total_time == pytest.approx(r.total_time, abs=1e-12)
    with pytest.raises(rp.RobopathError, match=r"urdf=erd:ur5 beside model=: its joints "
                                               r"\['shoulder_pan_joint'"):
        rp.plan(example1_without_urdf(), model=heavy, urdf="erd:ur5", tip="tool")
