"""The raw URDF joint limits robopath reads from the XML are yourdfpy's, on every URDF that
example-robot-data ships (and "0" stays "0", "absent" stays absent)."""

from __future__ import annotations

from importlib.metadata import distribution
from pathlib import Path

import pytest
import yourdfpy

from robopath.exceptions import URDFError
from robopath.robot.urdf_file import urdf_joint_limits

SHARE = Path(distribution("example-robot-data").locate_file("cmeel.prefix/share"))
URDFS = sorted((SHARE / "example-robot-data" / "robots").rglob("*.urdf"))


def yourdfpy_limits(path: Path) -> dict[str, dict[str, float]]:
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False,
                              load_collision_meshes=False)
    return {name: {k: float(getattr(j.limit, k)) for k in ("lower", "upper", "velocity", "effort")
                   if getattr(j.limit, k, None) is not None}
            for name, j in urdf.joint_map.items() if j.limit is not None}


def test_there_are_urdfs_to_compare():
    readable = 0
    for path in URDFS:
        try:
            yourdfpy_limits(path)
            readable += 1
        except Exception:  # noqa: BLE001
            pass
    assert len(URDFS) > 20 and readable >= len(URDFS) - 2   # nearly all are compared


@pytest.mark.parametrize("path", URDFS, ids=[p.relative_to(SHARE).as_posix() for p in URDFS])
def test_the_limits_are_yourdfpys(path):
    try:
        expected = yourdfpy_limits(path)
    except Exception:  # noqa: BLE001 - a file yourdfpy itself cannot read: nothing to compare
        pytest.skip("yourdfpy cannot read it")
    assert urdf_joint_limits(path) == expected


def test_zero_and_absent_and_bad_values():
    text = """<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="0" upper="0" velocity="0" effort="0"/></joint>
      <joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
        <limit effort="3.5"/></joint></robot>"""
    assert urdf_joint_limits(text) == {"j1": {"lower": 0.0, "upper": 0.0, "velocity": 0.0,
                                              "effort": 0.0}, "j2": {"effort": 3.5}}
    with pytest.raises(URDFError, match="j1"):
        urdf_joint_limits(text.replace('velocity="0"', 'velocity="fast"'))
