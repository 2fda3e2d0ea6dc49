"""example-robot-data's robots by name (``urdf = "erd:ur5"``; robopath/robot/erd.py): a config,
``robopath info`` and the API resolve the name to the installed package's file, and the result
records that file, its SHA-256 and the package's version, computed here independently."""

from __future__ import annotations

import hashlib
import json
from importlib.metadata import distribution, version
from pathlib import Path

import pytest

import robopath as rp
from robopath.config import config_from_dict, load_config
from robopath.robot import erd
from robopath.sweep import load_sweep

from conftest import CONFIGS, one_message, run

ROBOTS = Path(str(distribution("example-robot-data").locate_file(
    "cmeel.prefix/share/example-robot-data/robots"))).resolve()
UR5 = ROBOTS / "ur_description" / "urdf" / "ur5_robot.urdf"
PANDA = ROBOTS / "panda_description" / "urdf" / "panda.urdf"

UR5_CONFIG = """\
[robot]
urdf = "erd:ur5"
[path]
curve = "joints"
points = [[0, -90, 90, 0, 90, 0], [20, -80, 80, 10, 80, 10], [40, -70, 60, 20, 70, 20]]
[limits]
from_urdf = true
jerk = [[-500, 500], [-500, 500], [-500, 500], [-500, 500], [-500, 500], [-500, 500]]
"""


@pytest.fixture()
def ur5_config(tmp_path) -> Path:
    path = tmp_path / "ur5.toml"
    path.write_text(UR5_CONFIG)
    return path


def test_names_resolve_to_the_package_files(ur5_config):
    assert UR5.is_file() and PANDA.is_file()
    assert load_config(ur5_config).robot.urdf == UR5
    cfg = config_from_dict({"robot": {"urdf": "erd:panda"}, "path": {"points": [[0.1, 0.2]]}})
    assert cfg.robot.urdf == PANDA
    assert erd.resolve("erd:ur5_robot") == UR5           # the file's stem names it too
    assert erd.resolve("erd:UR5") == UR5                 # case-insensitive


def test_the_names_are_every_urdf_of_the_package():
    files = sorted(p for sub in ("urdf", "robots") for p in ROBOTS.glob(f"*/{sub}/*.urdf"))
    found = erd.robots()
    # every file has a name; the aliases add names, never files
    assert sorted(set(found.values())) == files
    assert len(found) == len(files) + len(erd.ALIASES)
    assert found["ur5"] == found["ur5_robot"] == UR5
    # a stem two folders share is named by its folder
    anymal = {k for k in found if k.endswith("anymal")}
    assert anymal == {"anymal_b_simple/anymal", "anymal_c_simple/anymal"}


def test_plan_records_the_resolved_file_its_hash_and_the_version(capsys, tmp_path, ur5_config):
    out = tmp_path / "out"
    code, stdout, _ = run(capsys, "plan", ur5_config, "--optimizer", "slsqp", "--quiet",
                          "--json", out / "r.json")
    assert code == 0
    robot = json.loads((out / "r.json").read_text())["robot"]
    assert robot["urdf"] == str(UR5)
    assert robot["urdf_sha256"] == hashlib.sha256(UR5.read_bytes()).hexdigest()
    assert robot["example_robot_data_version"] == version("example-robot-data")
    assert robot["example_robot_data_name"] == "ur5_robot"
    assert robot["joints"][0] == "shoulder_pan_joint" and len(robot["joints"]) == 6


def test_a_file_of_another_origin_records_no_version(capsys, tmp_path):
    code, _, _ = run(capsys, "check", CONFIGS / "example1_bezier.toml", "--intervals",
                     "1,1,1,1,1,1,1,1", "--quiet", "--json", tmp_path / "r.json")
    robot = json.loads((tmp_path / "r.json").read_text())["robot"]
    assert code == 3 and "urdf_sha256" in robot
    assert "example_robot_data_version" not in robot


def test_the_api_takes_a_name():
    r = rp.plan(urdf="erd:ur5", curve="joints", method="slsqp",
                points=[[0, -90, 90, 0, 90, 0], [40, -70, 60, 20, 70, 20]],
                limits={"from_urdf": True, "jerk": [[-500, 500]] * 6})
    assert r.feasible
    assert r.to_dict()["robot"]["urdf"] == str(UR5)


def test_info_by_name(capsys):
    code, out, _ = run(capsys, "info", "erd:ur5")
    assert code == 0
    assert out.splitlines()[0] == f"robot 'ur5' ({UR5})"
    assert "  shoulder_pan_joint: planned (revolute, deg)" in out
    code, out, _ = run(capsys, "info", "erd:panda", "--json")
    assert code == 0 and json.loads(out)["urdf"] == str(PANDA)


def test_info_lists_the_names(capsys):
    code, out, _ = run(capsys, "info", "erd:")
    assert code == 0
    lines = out.splitlines()
    assert "ur5  ur_description/urdf/ur5_robot.urdf" in lines
    assert "panda  panda_description/urdf/panda.urdf" in lines
    assert len(lines) == len(erd.robots())
    code, out, _ = run(capsys, "info", "erd:", "--json")
    names = json.loads(out)
    assert code == 0 and names == list(erd.robots()) and {"ur5", "panda"} <= set(names)


def test_an_unknown_name_is_one_line_naming_the_field(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(UR5_CONFIG.replace("erd:ur5", "erd:ur6"))
    code, _, err = run(capsys, "plan", bad)
    line = one_message(err)
    assert code == 2
    assert f"{bad}: robot.urdf: 'erd:ur6': no such example-robot-data robot" in line
    assert "did you mean ur5, ur3, ur10?" in line
    code, _, err = run(capsys, "info", "erd:ur6")
    assert code == 2 and "URDF: 'erd:ur6': no such" in one_message(err)
    bad.write_text(UR5_CONFIG.replace("erd:ur5", "erd:"))
    code, _, err = run(capsys, "plan", bad)
    assert code == 2 and "robot.urdf: 'erd:': no robot named; give erd:NAME" in one_message(err)


def test_a_sweep_axis_takes_names(tmp_path):
    base = tmp_path / "ur5.toml"
    base.write_text(UR5_CONFIG)
    study = tmp_path / "study.toml"
    study.write_text('base = "ur5.toml"\n[[axis]]\nkey = "robot.urdf"\n'
                     'values = ["erd:ur5", "erd:ur10"]\n')
    sweep = load_sweep(study)
    assert sweep.axes[0].values == (str(UR5), str(erd.resolve("erd:ur10")))
    study.write_text(study.read_text().replace("erd:ur10", "erd:ur11"))
    with pytest.raises(rp.ConfigError, match=r"axis 1 \(robot.urdf\).*'erd:ur11'"):
        load_sweep(study)
