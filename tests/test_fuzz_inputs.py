"""Fuzzing the inputs issue #21 added checks for: limit magnitudes, inertias, branched trees,
obstacle sets and sweep addresses. Each property is judged by a predicate written here from
the documentation (docs/reliability.md's table, the physics of a rigid body, the URDF's tree),
not by robopath's own code; every case is in-process and cheap (no optimiser runs).
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from urllib.parse import urlsplit

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from conftest import CONFIGS, URDF
from robopath.config import config_from_dict
from robopath.exceptions import ConfigError, FrameNameError, RobopathError
from robopath.robot.collision import attach_obstacles
from robopath.robot.model import RobotModel


def _settings(n: int):
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    print_blob=False, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                             HealthCheck.too_slow,
                                                             HealthCheck.filter_too_much])


EXAMPLE1 = tomllib.loads((CONFIGS / "example1_bezier.toml").read_text())
EXAMPLE1["robot"]["urdf"] = str(URDF)

# ----------------------------------------------------------------------- limit magnitudes
#: docs/reliability.md's table, revolute joints (deg, deg/s, ... N m): floor, ceiling; and
#: whether the range must contain zero (the arm is at rest at the path's ends).
DOCUMENTED = {"velocity": (1e-3, 1e6, True), "acceleration": (1e-3, 1e8, True),
              "jerk": (1e-3, 1e10, True), "torque": (1e-6, 1e7, False)}

SPECIAL = [0.0, -0.0, 1e-12, -1e-12, 1e-3, -1e-3, 5e-4, 1e6, -1e6, 1e12, -1e12, 1e308, -1e308,
           math.inf, -math.inf, math.nan]
VALUE = st.one_of(st.sampled_from(SPECIAL), st.floats(-1e12, 1e12, allow_nan=False),
                  st.floats(-10.0, 10.0, allow_nan=False))


def documented_sound(family: str, lower: float, upper: float) -> bool:
    floor, ceiling, zero = DOCUMENTED[family]
    if not (math.isfinite(lower) and math.isfinite(upper)) or not lower < upper:
        return False
    if zero and not lower < 0 < upper:
        return False
    return all(v == 0 or floor <= abs(v) <= ceiling for v in (lower, upper))


#: Magnitudes about the documented floors and ceilings (1e-7 to 1e11, log-uniform).
NEAR = st.floats(-7.0, 11.0).map(lambda e: float(f"{10 ** e:.3g}"))


@_settings(100)
@given(family=st.sampled_from(sorted(DOCUMENTED)),
       pair=st.one_of(st.tuples(VALUE, VALUE), st.tuples(NEAR.map(lambda v: -v), NEAR)))
def test_limit_magnitudes_are_accepted_exactly_as_documented(family, pair):
    """Read and built (the config's checks, then the planner's with the joints' kinds)."""
    lower, upper = pair
    from robopath.planner import build_problem

    data = copy.deepcopy(EXAMPLE1)
    data["limits"][family] = [[lower, upper], list(data["limits"][family][1])]
    try:
        problem = build_problem(config_from_dict(data, CONFIGS / "example1_bezier.toml"))
    except ConfigError as err:
        assert "\n" not in err.message and f"limits.{family}" in err.message, err.message
        assert not documented_sound(family, lower, upper), err.message
        event("refused")
        return
    event("accepted")
    assert documented_sound(family, lower, upper), (lower, upper)
    got = problem.limits[family][0]
    scale = 1.0 if family == "torque" else math.pi / 180      # SI inside: rad/s, ...
    assert tuple(got) == pytest.approx((lower * scale, upper * scale), rel=1e-12)


# ------------------------------------------------------------------------------- inertias
LINK2 = re.compile(r'(<link name="link2">.*?<mass value=")[^"]*("/>\s*<inertia )[^/]*(/>)', re.S)


def physical(mass: float, inertia: np.ndarray) -> bool:
    """A rigid body: non-negative mass, a positive semi-definite inertia whose principal
    moments satisfy the triangle inequality (each at most the sum of the others)."""
    a, b, c = np.linalg.eigvalsh(inertia)
    return mass >= 0 and a >= 0 and c <= a + b


def rotated(moments, angles) -> np.ndarray:
    """The inertia with principal ``moments`` turned by rotations about z, y, x [rad]."""
    (cz, sz), (cy, sy), (cx, sx) = [(math.cos(a), math.sin(a)) for a in angles]
    r = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ \
        np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) @ \
        np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    return r @ np.diag(moments) @ r.T


#: A body from its principal moments (a, b and c = t (a + b): t > 1 breaks the triangle
#: inequality), turned; or any symmetric matrix.
INERTIA = st.one_of(
    st.builds(lambda a, b, t, angles: rotated([a, b, t * (a + b)], angles),
              st.floats(1e-3, 0.05), st.floats(1e-3, 0.05), st.floats(0.05, 1.5),
              st.lists(st.floats(-3.2, 3.2), min_size=3, max_size=3)),
    st.builds(lambda d, o: np.array([[d[0], o[0], o[1]], [o[0], d[1], o[2]], [o[1], o[2], d[2]]]),
              st.lists(st.floats(-0.02, 0.05), min_size=3, max_size=3),
              st.lists(st.floats(-0.02, 0.02), min_size=3, max_size=3)))


@_settings(40)
@given(mass=st.one_of(st.floats(0.01, 10.0), st.floats(-2.0, 10.0)), m=INERTIA)
def test_inertias_are_refused_exactly_when_no_body_has_them(tmp_path_factory, mass, m):
    m = 0.5 * (m + m.T)
    diag, off = np.diag(m).tolist(), [float(m[0, 1]), float(m[0, 2]), float(m[1, 2])]
    a, b, c = np.linalg.eigvalsh(m)
    scale = max(float(np.max(np.abs(m))), 1e-6)
    # Away from the boundaries (robopath allows a relative rounding tolerance there).
    assume(abs(mass) > 1e-3 and abs(a) > 1e-4 * scale and abs(c - a - b) > 1e-4 * scale)
    text = LINK2.sub(lambda g: f'{g.group(1)}{mass!r}{g.group(2)}ixx="{diag[0]!r}" '
                     f'iyy="{diag[1]!r}" izz="{diag[2]!r}" ixy="{off[0]!r}" ixz="{off[1]!r}" '
                     f'iyz="{off[2]!r}"{g.group(3)}', URDF.read_text(), count=1)
    assert text != URDF.read_text()
    path = tmp_path_factory.mktemp("inertia") / "arm.urdf"
    path.write_text(text)
    try:
        robot = RobotModel(path)
    except RobopathError as err:
        assert "link 'link2'" in err.message and "\n" not in err.message, err.message
        assert not physical(mass, m), err.message
        event("refused")
        return
    event("accepted")
    assert physical(mass, m)
    assert robot.joint_names == ["joint1", "joint2"]


# -------------------------------------------------------------------------- branched trees
@st.composite
def trees(draw):
    """A URDF tree of 3 to 7 links: each link's parent an earlier link, joined by a revolute
    joint about z, a prismatic one along x or a fixed one, at an offset in the plane."""
    n = draw(st.integers(3, 7))
    links = ['<link name="l0"/>']
    joints = []
    for k in range(1, n):
        parent = draw(st.one_of(st.just(k - 1), st.integers(0, k - 1)))   # chains, forks
        kind = draw(st.sampled_from(["revolute", "revolute", "prismatic", "fixed"]))
        x, y = draw(st.floats(0.1, 0.6)), draw(st.floats(-0.3, 0.3))
        links.append(f'<link name="l{k}"><inertial><mass value="1"/><inertia ixx="0.01" '
                     'iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>')
        axis = '<axis xyz="1 0 0"/>' if kind == "prismatic" else '<axis xyz="0 0 1"/>'
        limit = '' if kind == "fixed" else \
            '<limit lower="-1" upper="1" effort="10" velocity="1"/>'
        joints.append(f'<joint name="j{k}" type="{kind}"><parent link="l{parent}"/>'
                      f'<child link="l{k}"/><origin xyz="{x!r} {y!r} 0"/>{axis}{limit}</joint>')
    return '<robot name="tree">' + "".join(links + joints) + "</robot>"


@_settings(40)
@given(text=trees())
def test_a_tree_of_any_shape_plans_on_a_tip_its_joints_move_or_names_its_branches(
        tmp_path_factory, text):
    import pinocchio as pin

    path = tmp_path_factory.mktemp("tree") / "tree.urdf"
    path.write_text(text)
    try:
        robot = RobotModel(path)
    except FrameNameError as err:
        assert "\n" not in err.message
        if "branches at link" not in err.message:
            event("another frame error")
            return
        event("branches named")
        accepted = re.search(r"accepted: (.*)\)", err.message)
        assert accepted, err.message
        for tip in re.findall(r'"([^"]+)"', accepted.group(1)):
            try:
                RobotModel(path, tip=tip)
            except FrameNameError as again:     # a suggestion that is then refused
                raise AssertionError(f"robot.tip = {tip!r} suggested, then: "
                                     f"{again.message}") from None
            except RobopathError:
                pass        # fewer than two joints move it, or they are not planar: said so
        return
    except RobopathError as err:
        assert "\n" not in err.message
        event(type(err).__name__)
        return
    event("planned")
    # Planned: the tip frame is moved by every planned joint (never on another branch).
    full = pin.buildModelFromXML(text)
    tip_joint = full.frames[full.getFrameId(robot.tip_name)].parentJoint
    for name in robot.joint_names:
        assert tip_joint in full.subtrees[full.getJointId(name)], (name, robot.tip_name, text)


# --------------------------------------------------------------------------- obstacle sets
OBSTACLE = st.fixed_dictionaries({
    "shape": st.sampled_from(["sphere", "box", "cylinder", "capsule"]),
    "size": st.lists(st.floats(0.01, 0.5), min_size=3, max_size=3),
    "position": st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3),
    "rpy": st.lists(st.floats(-180.0, 180.0), min_size=3, max_size=3)})
SIZES = {"sphere": 1, "box": 3, "cylinder": 2, "capsule": 2}


@_settings(15)
@given(obstacles=st.lists(OBSTACLE, min_size=2, max_size=12), limit=st.floats(0.0, 0.3),
       seed=st.integers(0, 2 ** 16))
def test_obstacles_left_out_never_come_closer_than_stated(obstacles, limit, seed):
    obstacles = [dict(o, size=o["size"][:SIZES[o["shape"]]]) for o in obstacles]
    pruned = attach_obstacles(RobotModel(URDF, locked={"joint3": 0.05}), obstacles, limit)
    assert len(pruned.obstacles) >= 1
    assert len(pruned.obstacles) + len(pruned.skipped) == len(obstacles)
    event(f"{'some' if pruned.skipped else 'none'} left out")
    if not pruned.skipped:
        return
    assert pruned.skipped_distance > limit
    full = attach_obstacles(RobotModel(URDF, locked={"joint3": 0.05}), obstacles, math.inf)
    q = np.random.default_rng(seed).uniform(-math.pi, math.pi, (40, 2))
    d = full.pair_distances(q)
    skipped = {ob.index for ob in pruned.skipped}
    cols = [p for p, (_, k) in enumerate(full.pairs) if full.obstacles[k].index in skipped]
    assert d[:, cols].min() >= pruned.skipped_distance - 1e-9


# ------------------------------------------------------------------------- sweep addresses
HOSTS = ["127.0.0.1", "localhost", "", "::1", "[::1]", "a b", "127.0.0.1:1", "é"]
PORTS = ["8786", "1", "65535", "0", "65536", "-1", "x", "", "99999999999"]


@_settings(200)
@given(address=st.one_of(
    st.builds(lambda s, h, p, tail: f"{s}{h}{':' + p if p is not None else ''}{tail}",
              st.sampled_from(["tcp://", "tls://", "http://", "", "tcp:/", "inproc://"]),
              st.sampled_from(HOSTS), st.none() | st.sampled_from(PORTS),
              st.sampled_from(["", "/", "/x", "?a", "#f"])),
    st.text(max_size=40)))
def test_an_address_is_refused_at_once_unless_it_is_tcp_host_port(address):
    """Only parsing: nothing connects (tests never reach another address)."""
    from robopath.executor import check_address

    try:
        check_address(address)
    except ConfigError as err:
        assert err.field == "--address" and "\n" not in err.message
        event("refused")
        return
    event("accepted")
    parts = urlsplit(address)
    assert parts.scheme in ("tcp", "tls") and parts.hostname
    assert parts.port is not None and 1 <= parts.port <= 65535
    assert parts.path in ("", "/")


def test_the_documented_table_is_robopaths():
    """The predicate above is docs/reliability.md's table, and the families' own ranges."""
    from robopath.constraints import family

    for name, (floor, ceiling, _) in DOCUMENTED.items():
        assert family(name).magnitudes["deg"] == (floor, ceiling), name
    doc = (CONFIGS.parent.parent.parent / "docs" / "reliability.md").read_text()
    assert "| velocity | 1e-3 to 1e6 deg/s |" in doc and "| torque | 1e-6 to 1e7 N m |" in doc
    with pytest.raises(AssertionError):
        assert documented_sound("velocity", 1e-4, 1.0)
