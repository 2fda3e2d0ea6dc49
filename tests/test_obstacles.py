"""Obstacles and clearance: distances, the certified minimum, planning around an obstacle.

Every number is checked against an independent computation written here: closed-form distances
between spheres, boxes, cylinders and capsules (own rotation matrices and segment distances),
dense sampling of the trajectory (and a bounded scalar minimisation of a closed-form distance),
and the own forward kinematics of the arms used.

- 1. distances of the arm's geometry (URDF ``<collision>`` and the automatic capsule) to every
  obstacle shape, and the penetration (negative) case, to 1e-9 m;
- 2. the certified minimum catches a small obstacle between coarse samples, within its
  tolerance of the densely sampled (and refined) true minimum;
- 3. Example 1 (Bezier) with a fixture just off the path: the unconstrained optimum collides
  (``check`` exits 3 naming link3), a clearance of 1 cm is planned feasibly and confirmed densely;
- 4. a knot inside (or too close to) an obstacle is an input error naming the knot (exit 2);
- 5. a 3R arm with ``<collision>`` elements plans around an obstacle;
- 6. ``[[obstacles]]`` validation; 7. ``clearance.png``.
"""

from __future__ import annotations

import copy
import json
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from robopath.cli import main
from robopath.config import config_from_dict
from robopath.constraints.clearance import CERTIFY_TOLERANCE, OPTIMISER_MARGIN, certified_min
from robopath.exceptions import ConfigError
from robopath.planner import build_problem, check, plan
from robopath.robot.collision import AUTO_RADIUS, ClearanceModel, Obstacle, attach_obstacles
from robopath.robot.model import RobotModel
from robopath.spline import JointSpline

from conftest import CONFIGS, URDF, make_config
from thesis_data import T2

# --------------------------------------------------------------------------------------------
# Independent geometry (no robopath, no coal)


def rot_rpy(roll, pitch, yaw):
    """URDF rotation R = Rz(yaw) Ry(pitch) Rx(roll), from the elementary rotations."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def point_box(p, size, centre, rpy=(0.0, 0.0, 0.0)):
    """Signed distance from a point to a solid box (negative inside) [m]."""
    local = rot_rpy(*rpy).T @ (np.asarray(p, float) - np.asarray(centre, float))
    half = 0.5 * np.asarray(size, float)
    out = np.maximum(np.abs(local) - half, 0.0)
    if np.any(out > 0):
        return float(np.linalg.norm(out))
    return -float(np.min(half - np.abs(local)))


def point_segment(p, a, b):
    p, a, b = (np.asarray(x, float) for x in (p, a, b))
    ab = b - a
    s = np.clip(np.dot(p - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + s * ab)))


def point_cylinder(p, radius, length, centre, rpy=(0.0, 0.0, 0.0)):
    """Distance from a point outside a solid cylinder (axis local z) to it [m]."""
    local = rot_rpy(*rpy).T @ (np.asarray(p, float) - np.asarray(centre, float))
    rho = math.hypot(local[0], local[1])
    return math.hypot(max(rho - radius, 0.0), max(abs(local[2]) - 0.5 * length, 0.0))


def segment_segment(p1, q1, p2, q2):
    """Least distance between segments [p1, q1] and [p2, q2] (Ericson, RTCD 5.1.9)."""
    p1, q1, p2, q2 = (np.asarray(x, float) for x in (p1, q1, p2, q2))
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    c, b = d1 @ r, d1 @ d2
    den = a * e - b * b
    s = float(np.clip((b * f - c * e) / den, 0.0, 1.0)) if den > 1e-15 else 0.0
    t = (b * s + f) / e
    if t < 0.0:
        t, s = 0.0, float(np.clip(-c / a, 0.0, 1.0))
    elif t > 1.0:
        t, s = 1.0, float(np.clip((b - c) / a, 0.0, 1.0))
    return float(np.linalg.norm(p1 + d1 * s - (p2 + d2 * t)))


def axis_ends(centre, rpy, length):
    """End points of a cylinder's or capsule's axis segment (local z)."""
    z = rot_rpy(*rpy)[:, 2]
    c = np.asarray(centre, float)
    return c - 0.5 * length * z, c + 0.5 * length * z


def dense_times(duration, n):
    return np.linspace(0.0, duration, n)


# --------------------------------------------------------------------------------------------
# Arms written here


LIMIT = '<limit lower="-6.2" upper="6.2" velocity="10" effort="500"/>'


def inertial(c, m, inertia):
    return (f'<inertial><origin xyz="{c} 0 0"/><mass value="{m}"/><inertia ixx="0.001" '
            f'iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/></inertial>')


# 2R arm about z: link "a" has no collision element (gets the automatic capsule), link "b"
# carries a sphere of radius RS centred on the tip.
L1, L2, RS = 0.35, 0.4, 0.05
TWO_R = f"""<?xml version="1.0"?>
<robot name="two_r_sphere">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <link name="a">{inertial(L1 / 2, 1.0, 0.01)}</link>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <link name="b">{inertial(L2 / 2, 1.0, 0.01)}
    <collision><origin xyz="{L2} 0 0"/><geometry><sphere radius="{RS}"/></geometry></collision>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="{L2} 0 0"/></joint>
  <link name="tip"/>
</robot>
"""

# 3R arm about z with a collision element on every link: a box, a cylinder along the link (its
# axis turned onto x), and a sphere of radius R3_TIP centred on the tip.
L3 = (0.5, 0.4, 0.2)
R3_TIP = 0.03
THREE_R = f"""<?xml version="1.0"?>
<robot name="three_r_collision">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <link name="upper">{inertial(0.25, 4.0, 0.09)}
    <collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.06 0.04"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="{L3[0]} 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <link name="fore">{inertial(0.18, 2.5, 0.035)}
    <collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry></collision>
  </link>
  <joint name="j3" type="revolute"><parent link="fore"/><child link="hand"/>
    <origin xyz="{L3[1]} 0 0"/><axis xyz="0 0 1"/>{LIMIT}</joint>
  <link name="hand">{inertial(0.08, 1.2, 0.006)}
    <collision><origin xyz="{L3[2]} 0 0"/><geometry><sphere radius="{R3_TIP}"/></geometry>
    </collision>
  </link>
  <joint name="tip_joint" type="fixed"><parent link="hand"/><child link="tip"/>
    <origin xyz="{L3[2]} 0 0"/></joint>
  <link name="tip"/>
</robot>
"""
THREE_R_LINKS = {"base", "upper", "fore", "hand", "tip"}
LOOSE_3R = {"velocity": [[-120, 120]] * 3, "acceleration": [[-400, 400]] * 3,
            "jerk": [[-3000, 3000]] * 3, "torque": [[-200, 200]] * 3}


def fk_2r(q):
    """Joint 2 and the tip of the 2R arm, (k, 3) each [m]."""
    q = np.atleast_2d(q)
    a, ab = q[:, 0], q[:, 0] + q[:, 1]
    elbow = np.column_stack([L1 * np.cos(a), L1 * np.sin(a), np.zeros(len(q))])
    tip = elbow + np.column_stack([L2 * np.cos(ab), L2 * np.sin(ab), np.zeros(len(q))])
    return elbow, tip


def fk_3r_tip(q):
    q = np.atleast_2d(q)
    phi = np.cumsum(q, axis=1)
    return np.column_stack([sum(l * np.cos(phi[:, i]) for i, l in enumerate(L3)),
                            sum(l * np.sin(phi[:, i]) for i, l in enumerate(L3))])


def fk_scara_tip(q):
    """The SCARA's joint-3 axis (x, y) (l1 = l2 = 0.5 m)."""
    q = np.atleast_2d(q)
    return np.column_stack([0.5 * np.cos(q[:, 0]) + 0.5 * np.cos(q[:, 0] + q[:, 1]),
                            0.5 * np.sin(q[:, 0]) + 0.5 * np.sin(q[:, 0] + q[:, 1])])


@pytest.fixture(scope="module")
def arm_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("obstacle_arms")
    out = {}
    for key, text in (("2r", TWO_R), ("3r", THREE_R)):
        path = d / f"{key}.urdf"
        path.write_text(text, encoding="utf-8")
        out[key] = path
    return out


@pytest.fixture(scope="module")
def arm2r(arm_files):
    return RobotModel(arm_files["2r"])


def pair_index(model, link, obstacle_index):
    """Index in ``model.pairs`` of the pair (geometry of ``link``, obstacle)."""
    hits = [p for p, (a, k) in enumerate(model.pairs)
            if model.links[a] == link and k == obstacle_index]
    assert len(hits) == 1, (link, obstacle_index, model.links, model.pairs)
    return hits[0]


# ---------------------------------------------------------------------------- TOML writing


def toml_value(v):
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else str(v)


def toml_text(data):
    """A small TOML writer: top-level scalars, tables, and arrays of tables (obstacles)."""
    lines = [f"{k} = {toml_value(v)}" for k, v in data.items() if not isinstance(v, (dict, list))]
    for key, value in data.items():
        if isinstance(value, dict):
            lines.append(f"[{key}]")
            lines += [f"{k} = {toml_value(x)}" for k, x in value.items()]
        elif isinstance(value, list):
            for item in value:
                lines.append(f"[[{key}]]")
                lines += [f"{k} = {toml_value(x)}" for k, x in item.items() if x is not None]
    return "\n".join(lines) + "\n"


def run_cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# ============================================================================================
# 1. Distances against closed forms


# Obstacles around the 2R arm at q = (0.3, 0.9) (tip near (0.51, 0.50)); a rotated box, a
# rotated capsule, a tilted cylinder and a sphere, none overlapping the arm.
OBSTACLES_2R = [
    Obstacle("sphere", (0.07,), (0.3, 0.75, 0.02), name="ball", index=0),
    Obstacle("box", (0.1, 0.2, 0.3), (0.72, 0.42, 0.05), (0.3, -0.2, 0.7), name="crate", index=1),
    Obstacle("capsule", (0.03, 0.25), (0.25, 0.75, 0.1), (0.4, 0.9, -0.3), name="pipe", index=2),
    Obstacle("cylinder", (0.04, 0.3), (-0.2, 0.5, 0.0), (0.0, 0.5, 0.0), index=3),
]
Q_2R = np.array([0.3, 0.9])


def expected_2r(q):
    """Closed-form distances, {(link, obstacle index): d} at joint values q."""
    elbow, tip = (x[0] for x in fk_2r(q))
    base = np.zeros(3)
    rc = max(0.01, min(0.05, 0.1 * L1))       # the documented capsule rule: 0.035 m
    ball, crate, pipe, cyl = OBSTACLES_2R
    pipe_ends = axis_ends(pipe.position, pipe.rpy, pipe.size[1])
    return {
        ("b", 0): float(np.linalg.norm(tip - ball.position)) - RS - ball.size[0],
        ("b", 1): point_box(tip, crate.size, crate.position, crate.rpy) - RS,
        ("b", 2): point_segment(tip, *pipe_ends) - RS - pipe.size[0],
        ("b", 3): point_cylinder(tip, cyl.size[0], cyl.size[1], cyl.position, cyl.rpy) - RS,
        # the automatic capsule of link a: segment base -> joint 2, radius AUTO_RADIUS(L1)
        ("a", 0): point_segment(ball.position, base, elbow) - rc - ball.size[0],
        ("a", 2): segment_segment(base, elbow, *pipe_ends) - rc - pipe.size[0],
    }


@pytest.fixture(scope="module")
def model2r(arm2r):
    return ClearanceModel(arm2r, OBSTACLES_2R)


def test_auto_capsule_rule_and_links(model2r):
    assert AUTO_RADIUS(0.35) == pytest.approx(0.035, abs=1e-15)
    assert AUTO_RADIUS(0.05) == pytest.approx(0.01, abs=1e-15)     # floor 1 cm
    assert AUTO_RADIUS(2.0) == pytest.approx(0.05, abs=1e-15)      # ceiling 5 cm
    assert sorted(model2r.links) == ["a", "b"]
    assert len(model2r.pairs) == 2 * len(OBSTACLES_2R)
    (name, radius, length), = model2r.auto_capsules
    assert name == "a" and radius == pytest.approx(0.035, abs=1e-12)
    assert length == pytest.approx(L1, abs=1e-12)


@pytest.mark.parametrize("q", [Q_2R, np.array([0.45, 0.7]), np.array([0.2, 1.05])],
                         ids=["q0", "q1", "q2"])
def test_distances_match_closed_forms(model2r, q):
    d = model2r.pair_distances(q[None])
    assert d.shape == (1, len(model2r.pairs))
    expected = expected_2r(q)
    for (link, k), value in expected.items():
        got = d[0, pair_index(model2r, link, k)]
        assert value > 0.0, (link, k, value)                 # these cases do not overlap
        assert got == pytest.approx(value, abs=1e-9), (link, OBSTACLES_2R[k].label, got, value)
    # distances() is the least pair, closest() names it.
    assert model2r.distances(q[None])[0] == pytest.approx(float(d.min()), abs=1e-15)
    c = model2r.closest(q)
    p = int(np.argmin(d[0]))
    a, k = model2r.pairs[p]
    assert c.min == pytest.approx(float(d[0, p]), abs=1e-15)
    assert (c.link, c.obstacle) == (model2r.links[a], OBSTACLES_2R[k].key)


def test_rotated_box_distance_depends_on_its_rotation(arm2r):
    # The same box turned: the closed form changes by centimetres, and coal follows it.
    q = Q_2R
    tip = fk_2r(q)[1][0]
    centre = tip + np.array([0.12, -0.05, 0.03])
    out = []
    for rpy in [(0.0, 0.0, 0.0), (0.0, 0.0, math.radians(40.0)), (0.5, -0.7, 1.1)]:
        ob = Obstacle("box", (0.1, 0.04, 0.2), tuple(centre), rpy, index=0)
        m = ClearanceModel(arm2r, [ob])
        got = m.pair_distances(q[None])[0, pair_index(m, "b", 0)]
        want = point_box(tip, ob.size, centre, rpy) - RS
        assert got == pytest.approx(want, abs=1e-9), (rpy, got, want)
        out.append(want)
    assert max(out) - min(out) > 0.01


def test_sphere_sphere_penetration_is_negative(arm2r):
    tip = fk_2r(Q_2R)[1][0]
    for offset, r in [(0.08, 0.07), (0.03, 0.02), (0.11, 0.07)]:
        centre = tip + offset * np.array([math.cos(1.0), math.sin(1.0), 0.0])
        m = ClearanceModel(arm2r, [Obstacle("sphere", (r,), tuple(centre), index=0)])
        got = m.pair_distances(Q_2R[None])[0, pair_index(m, "b", 0)]
        assert got == pytest.approx(offset - RS - r, abs=1e-9), (offset, r, got)
        assert got < 0
        assert m.closest(Q_2R).min < 0


def test_scara_quill_and_gripper_distances():
    # The SCARA's collision geometry: link3's quill cylinder (r 0.015 m, z in [-0.15, 0.15] on
    # the joint-3 axis, joint 3 locked at 0) and the gripper box (0.06 x 0.02 x 0.02 centred
    # 0.16 m below joint 3, turned by q1 + q2).
    robot = RobotModel(URDF)
    q = np.array([0.4, 1.1])
    axis = np.append(fk_scara_tip(q)[0], 0.0)
    side = np.array([math.cos(2.2), math.sin(2.2), 0.0])
    beside = axis + 0.08 * side + np.array([0.0, 0.0, -0.05])
    below = axis + np.array([0.004, 0.003, -0.21])
    obs = [Obstacle("sphere", (0.02,), tuple(beside), name="beside", index=0),
           Obstacle("sphere", (0.02,), tuple(below), name="below", index=1)]
    m = ClearanceModel(robot, obs)
    d = m.pair_distances(q[None])[0]
    quill = (0.015, 0.3, tuple(axis), (0.0, 0.0, 0.0))
    assert d[pair_index(m, "link3", 0)] == pytest.approx(0.08 - 0.015 - 0.02, abs=1e-9)
    assert d[pair_index(m, "link3", 1)] == pytest.approx(
        point_cylinder(below, *quill) - 0.02, abs=1e-9)
    gripper_centre = axis + np.array([0.0, 0.0, -0.16])
    yaw = (0.0, 0.0, float(q.sum()))
    for k, p in enumerate([beside, below]):
        want = point_box(p, (0.06, 0.02, 0.02), gripper_centre, yaw) - 0.02
        assert d[pair_index(m, "gripper", k)] == pytest.approx(want, abs=1e-9), k
    # Below the quill the gripper is the nearest (0.04 - 0.01 - 0.02 = 0.01 m from its face).
    c = m.closest(q)
    assert (c.link, c.obstacle, c.obstacle_label) == ("gripper", "below", "below")


# ============================================================================================
# 2. The certified minimum catches what coarse sampling misses


def test_certified_min_catches_a_small_obstacle_between_samples(arm2r):
    # Joint 1 sweeps 0 -> 0.6 -> 1.2 rad in 2 x 1 s, joint 2 holds 1.0 rad: the tip sphere runs
    # along an arc. A 1 cm sphere sits 3 cm off the arc where the tip passes at t = 0.75 s,
    # between the coarse samples at t = 0.5 and 1 s (3 per span), 12-15 cm from either.
    knots = np.array([[0.0, 1.0], [0.6, 1.0], [1.2, 1.0]])
    sp = JointSpline.fit(knots, np.array([1.0, 1.0]))
    tip_at = fk_2r(sp(np.array([0.75])))[1][0]
    radial = tip_at / np.linalg.norm(tip_at)
    centre = tip_at + 0.03 * radial
    r_ob = 0.01
    model = ClearanceModel(arm2r, [Obstacle("sphere", (r_ob,), tuple(centre), name="pin",
                                            index=0)])

    coarse = model.distances(sp(sp.sample_times(3))).min()
    assert coarse > 0.05                                    # coarse sampling: far from it

    # The true least distance: the tip sphere's closed form, densely, then refined.
    def tip_distance(t):
        return float(np.linalg.norm(fk_2r(sp(np.atleast_1d(t)))[1][0] - centre)) - RS - r_ob

    t = dense_times(sp.duration, 20001)
    tips = fk_2r(sp(t))[1]
    dense_tip = np.linalg.norm(tips - centre, axis=1) - RS - r_ob
    i = int(np.argmin(dense_tip))
    fine = minimize_scalar(tip_distance, bounds=(t[max(i - 2, 0)], t[min(i + 2, len(t) - 1)]),
                           method="bounded", options={"xatol": 1e-12})
    true_min, true_t = min(float(fine.fun), float(dense_tip[i])), float(fine.x)
    assert true_min == pytest.approx(0.03 - RS - r_ob, abs=1e-6)   # passes 3 cm from its centre
    dense_all = model.distances(sp(t))                       # every pair, densely (coal)
    assert dense_all.min() == pytest.approx(dense_tip.min(), abs=1e-9)

    res = certified_min(model, sp, samples_per_span=3, tol=1e-5)
    assert res.min < 0 and res.bound < 0
    assert coarse - res.bound > 0.07
    assert res.bound <= true_min + 1e-9, (res.bound, true_min)
    assert res.bound >= true_min - 1e-5 - 1e-9, (res.bound, true_min)
    assert res.bound <= dense_all.min() + 1e-9
    assert dense_all.min() - res.bound <= 1e-5 + 1e-7
    assert true_min - 1e-9 <= res.min <= true_min + 1e-5 + 1e-9
    assert res.time == pytest.approx(true_t, abs=5e-3)
    assert (res.link, res.obstacle, res.obstacle_label) == ("b", "pin", "pin")
    assert res.evaluations > len(sp.sample_times(3))


def test_certified_min_on_a_clear_path_is_tight(arm2r):
    # A rotated box 8 cm beyond the tip's final position, clear of the arm throughout: the bound
    # is within the tolerance of the dense minimum (every pair, densely).
    knots = np.array([[0.0, 1.0], [0.6, 1.0], [1.2, 1.0]])
    sp = JointSpline.fit(knots, np.array([1.0, 1.0]))
    end = fk_2r(knots[-1])[1][0]
    centre = tuple(end + 0.13 * end / np.linalg.norm(end))
    model = ClearanceModel(arm2r, [Obstacle("box", (0.1, 0.1, 0.1), centre, (0.0, 0.0, 0.3),
                                            index=0)])
    t = dense_times(sp.duration, 20001)
    dense = model.distances(sp(t)).min()
    res = certified_min(model, sp, samples_per_span=5, tol=1e-5)
    assert res.bound <= dense + 1e-9
    assert dense - res.bound <= 1e-5 + 1e-7
    assert res.obstacle == 0 and res.obstacle_label == "obstacle 0"
    assert res.link == "b" and dense > 0.02
    assert res.time == pytest.approx(sp.duration, abs=1e-9)   # nearest at the end, at rest


def test_lever_arms_bound_every_geometry(model2r):
    # R_1 reaches the tip sphere's far side: L1 + L2 + RS at least; R_2: L2 + RS at least.
    r = model2r.lever_arms(np.zeros((2, 2)))
    assert r.shape == (2,)
    assert r[0] >= L1 + L2 + RS - 1e-12
    assert r[1] >= L2 + RS - 1e-12
    assert r[0] > r[1]


# ============================================================================================
# 3. Example 1 (Bezier) with a fixture just off the path

# The designed Bezier curve's point where the SLSQP optimum's tip bulges most, its outward
# normal, and a box 0.04 x 0.06 x 0.1 m whose near face is 2 cm beyond it, turned onto n.
CP = np.array([-0.75121496, 0.45299198])
NORMAL = np.array([-0.62526426, -0.7804131])
FIXTURE_XY = CP + NORMAL * (0.0275 + 0.02)
FIXTURE = {"shape": "box", "size": [0.04, 0.06, 0.1],
           "position": [float(FIXTURE_XY[0]), float(FIXTURE_XY[1]), -0.07],
           "rpy": [0.0, 0.0, math.degrees(math.atan2(NORMAL[1], NORMAL[0]))], "name": "fixture"}


def example1(obstacles=None, clearance=None):
    data = tomllib.loads((CONFIGS / "example1_bezier.toml").read_text())
    data["robot"]["urdf"] = str(URDF)
    if obstacles:
        data["obstacles"] = copy.deepcopy(obstacles)
    if clearance is not None:
        data["limits"]["clearance"] = clearance
    return data


@pytest.fixture(scope="module")
def ex1_free():
    problem = build_problem(config_from_dict(example1()))
    return problem, plan(problem, method="slsqp")


@pytest.fixture(scope="module")
def ex1_clear():
    problem = build_problem(config_from_dict(example1([FIXTURE], 0.01)))
    return problem, plan(problem, method="slsqp")


def test_example1_fixture_geometry():
    # The box's near face is 2 cm beyond the curve point along n (box half-depth 0.02 m along
    # its local x = n): distance from the curve point, at the box's mid height, to the box.
    p = np.array([CP[0], CP[1], -0.07])
    assert point_box(p, FIXTURE["size"], FIXTURE["position"],
                     np.radians(FIXTURE["rpy"])) == pytest.approx(0.0275, abs=1e-9)


def test_example1_unconstrained_optimum_collides(ex1_free, tmp_path, capsys):
    problem, free = ex1_free
    assert free.feasible
    assert free.total_time == pytest.approx(5.8549, abs=2e-3)
    assert "clearance" not in free.to_dict()

    # The same intervals on the config with the fixture: check exits 3, naming link3 and a time.
    cfg = tmp_path / "fixture.toml"
    cfg.write_text(toml_text(example1([FIXTURE])))
    intervals = ",".join(repr(float(h)) for h in free.intervals)
    code, _, err = run_cli(capsys, "check", cfg, "--intervals", intervals)
    assert code == 3, err
    m = re.search(r"clearance: min (-?[0-9.e+-]+) m < lower limit 0 m at t = ([0-9.]+) s "
                  r"\(link 'link3' and fixture overlap: the arm collides; certified lower bound "
                  r"(-?[0-9.e+-]+) m\)", err)
    assert m, err
    found, reported_t, reported_min = float(m.group(1)), float(m.group(2)), float(m.group(3))
    assert reported_min <= found < 0
    assert found - reported_min <= CERTIFY_TOLERANCE + 1e-9

    # Independently: the quill meets the box on the unconstrained trajectory, densely.
    obst = build_problem(config_from_dict(example1([FIXTURE])))
    model = obst.robot.clearance_model
    sp = JointSpline.fit(obst.joint_knots, free.intervals)
    t = dense_times(sp.duration, 12001)
    d = model.pair_distances(sp(t))
    dmin = d.min(axis=1)
    i = int(np.argmin(dmin))
    a, _ = model.pairs[int(np.argmin(d[i]))]
    assert model.links[a] == "link3"
    assert dmin[i] < 0
    assert reported_min <= dmin[i] + 1e-9
    # The message gives the certified bound, within the re-check's tolerance of the least
    # distance (the dense sampling's own error is far below it: 0.5 ms steps).
    assert reported_min == pytest.approx(dmin[i], abs=CERTIFY_TOLERANCE + 2e-6)
    assert reported_t == pytest.approx(t[i], abs=0.01)
    # The overlap happens only near that time: the quill is clear a quarter second either way.
    far = np.abs(t - t[i]) > 0.25
    assert dmin[far].min() > 0


def test_example1_clearance_plan_is_feasible_and_slower(ex1_free, ex1_clear):
    _, free = ex1_free
    problem, res = ex1_clear
    assert res.feasible, res.violations
    assert res.total_time > free.total_time, (res.total_time, free.total_time)
    assert res.total_time == pytest.approx(6.20, abs=0.05), (res.total_time, free.total_time)
    cl = res.to_dict()["clearance"]
    assert cl["lower"] == pytest.approx(0.01)
    assert cl["bound"] >= 0.01, cl
    assert cl["min"] >= cl["bound"]
    assert cl["link"] == "link3" and cl["obstacle"] == "fixture"
    assert 0 <= cl["time"] <= res.total_time

    # Dense sampling of the planned trajectory, independent of the certified bound.
    model = problem.robot.clearance_model
    sp = res.spline
    np.testing.assert_allclose(sp.h, res.intervals, rtol=0, atol=0)
    t = dense_times(sp.duration, 12001)
    dmin = model.distances(sp(t))
    assert dmin.min() >= 0.01 - 1e-6, dmin.min()
    assert dmin.min() >= cl["bound"] - 1e-12
    assert dmin.min() - cl["bound"] <= CERTIFY_TOLERANCE + 1e-6
    # The limit binds: the optimum holds it with no more than the optimiser's margin to spare
    # (plus the bound's tolerance and the stretch of the re-check).
    assert dmin.min() - 0.01 < OPTIMISER_MARGIN + CERTIFY_TOLERANCE + 5e-4, dmin.min()
    assert cl["time"] == pytest.approx(t[int(np.argmin(dmin))], abs=0.02)


def _check_with_limit(tmp_path, capsys, intervals, limit):
    cfg = tmp_path / f"limit_{limit:.9f}.toml"
    cfg.write_text(toml_text(example1([FIXTURE], limit)))
    code, _, err = run_cli(capsys, "check", cfg, "--intervals",
                           ",".join(repr(float(h)) for h in intervals), "--json",
                           tmp_path / "c.json")
    return code, err, json.loads((tmp_path / "c.json").read_text())


def test_clearance_message_says_when_only_the_certified_bound_is_below_the_limit(
        ex1_clear, tmp_path, capsys):
    """A limit between the certified bound and the least distance found: exit 3 for the bound,
    and the message says the distances found hold the limit (no collision, no approach)."""
    _, res = ex1_clear
    cl = res.to_dict()["clearance"]
    assert cl["bound"] < cl["min"] - 1e-6, cl   # a gap to put the limit in
    limit = 0.5 * (cl["bound"] + cl["min"])
    code, err, data = _check_with_limit(tmp_path, capsys, res.intervals, limit)
    assert code == 3, err
    line = next(ln for ln in err.splitlines() if ln.startswith("  - clearance"))
    assert line == (f"  - clearance: certified lower bound {cl['bound']:.6g} m < lower limit "
                    f"{limit:.6g} m (link 'link3' and fixture: the least distance found, "
                    f"{cl['min']:.6g} m at t = {cl['time']:.4g} s, holds the limit, but a closer "
                    "approach between the samples is not ruled out)")
    assert "collide" not in err
    assert data["violations"] == [line[4:]]
    assert data["clearance"]["min"] == pytest.approx(cl["min"], abs=1e-12)


def test_clearance_message_says_closer_than_the_limit_without_touching(
        ex1_clear, tmp_path, capsys):
    _, res = ex1_clear
    cl = res.to_dict()["clearance"]
    limit = cl["min"] + 0.002
    code, err, data = _check_with_limit(tmp_path, capsys, res.intervals, limit)
    assert code == 3, err
    assert data["violations"] == [
        f"clearance: min {cl['min']:.6g} m < lower limit {limit:.6g} m at t = "
        f"{cl['time']:.4g} s (link 'link3' and fixture: closer than the limit, not touching; "
        f"certified lower bound {cl['bound']:.6g} m)"]
    assert "collide" not in err


# ============================================================================================
# 4. Knots inside or too close to an obstacle


def test_knot_inside_an_obstacle_is_exit_2(tmp_path, capsys):
    # A sphere centred on knot 3's quill axis (r 0.03 m): the quill (r 0.015 m) is inside it by
    # the sum of the radii.
    knot = T2["bezier"][2]
    data = make_config(T2["bezier"])
    data["obstacles"] = [{"shape": "box", "size": [0.05, 0.05, 0.05], "position": [2.0, 2.0, 0.0],
                          "name": "far crate"},
                         {"shape": "sphere", "size": [0.03], "position": [knot[0], knot[1], 0.0],
                          "name": "post"}]
    cfg = tmp_path / "inside.toml"
    cfg.write_text(toml_text(data))
    code, out, err = run_cli(capsys, "check", cfg, "--intervals", "1")
    assert code == 2, err
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("robopath: error: ")
    assert "knot 3" in line and "'link3'" in line and "post" in line, line
    assert "far crate" not in line
    assert f"({knot[0]:.4f}, {knot[1]:.4f})" in line, line
    m = re.search(r"penetration ([0-9.e+-]+) m", line)
    assert m, line
    assert float(m.group(1)) == pytest.approx(0.015 + 0.03, abs=1e-4)


def test_knot_closer_than_the_clearance_limit_is_an_input_error():
    # 5 cm beside knot 5's quill, 10 cm below joint 3: 0.05 - 0.015 - 0.02 = 0.015 m < 0.02 m.
    knot = T2["bezier"][4]
    data = make_config(T2["bezier"])
    data["limits"]["clearance"] = 0.02
    data["obstacles"] = [{"shape": "sphere", "size": [0.02],
                          "position": [knot[0] + 0.05, knot[1], -0.1]}]
    with pytest.raises(ConfigError) as info:
        build_problem(config_from_dict(data))
    msg = info.value.message
    assert "knot 5" in msg and "'link3'" in msg and "obstacle 0" in msg, msg
    assert "closer than limits.clearance" in msg, msg
    m = re.search(r"is ([0-9.e+-]+) m from obstacle 0", msg)
    assert m, msg
    assert float(m.group(1)) == pytest.approx(0.015, abs=1e-4)
    # With a limit of 1 cm the same knots are fine.
    data["limits"]["clearance"] = 0.01
    problem = build_problem(config_from_dict(data))
    c = problem.robot.clearance_model.closest(problem.joint_knots[4])
    assert c.min == pytest.approx(0.015, abs=1e-9) and c.link == "link3"


# ============================================================================================
# 5. A 3R arm with collision elements plans around an obstacle

PATH3 = [(0.75, 0.10), (0.55, 0.45), (0.15, 0.70), (-0.25, 0.60)]
# Beside span 2 of the unconstrained plan's tip path (outward), a 5 cm sphere 2 mm from the tip
# sphere there; the limit 4 mm makes the constraint bind.
POST_3R = {"shape": "sphere", "size": [0.05], "position": [0.62541, 0.39669, 0.0],
           "name": "post"}
# Three knots, two long spans, a 3 cm post 5 mm from the tip sphere of the unconstrained
# optimum; equal intervals clear it by 7.4 mm, so a plan holding 6 mm exists.
KNOTS_3R = [(0.75, 0.10), (0.15, 0.70), (-0.45, 0.40)]
POST_3R_SHORT = {"shape": "sphere", "size": [0.03], "position": [0.7137, 0.4002, 0.0],
                 "name": "post"}


def config_3r(urdf, path, obstacles=None, clearance=None):
    data = {"robot": {"urdf": str(urdf), "joints": ["j1", "j2", "j3"]},
            "path": path, "limits": copy.deepcopy(LOOSE_3R),
            "optimizer": {"method": "slsqp", "initial": 2.0}}
    if obstacles:
        data["obstacles"] = copy.deepcopy(obstacles)
    if clearance is not None:
        data["limits"]["clearance"] = clearance
    return config_from_dict(data)


def _dense_3r_clearance(problem, h, centre, radius, n=20001):
    """Tip-sphere distance to a sphere obstacle (own FK) and every pair (coal), densely."""
    sp = JointSpline.fit(problem.joint_knots, np.asarray(h, float))
    t = dense_times(sp.duration, n)
    q = sp(t)
    tip = fk_3r_tip(q)
    tip_d = np.hypot(tip[:, 0] - centre[0], tip[:, 1] - centre[1]) - R3_TIP - radius
    return t, tip_d, problem.robot.clearance_model.distances(q)


@pytest.mark.parametrize("case", ["bezier", "two-spans"])
def test_3r_plans_around_an_obstacle(arm_files, case):
    if case == "bezier":
        path = {"curve": "bezier", "points": [list(p) for p in PATH3], "samples": 7}
        post, limit = POST_3R, 0.004
    else:
        path = {"curve": "knots", "points": [list(p) for p in KNOTS_3R]}
        post, limit = POST_3R_SHORT, 0.006
    urdf = arm_files["3r"]
    free_problem = build_problem(config_3r(urdf, path))
    free = plan(free_problem, method="slsqp")
    assert free.feasible
    problem = build_problem(config_3r(urdf, path, [post], limit))
    centre, radius = post["position"], post["size"][0]
    # The knots are the path's (own FK) and clear the post.
    np.testing.assert_allclose(fk_3r_tip(problem.joint_knots), problem.cartesian_knots,
                               atol=1e-9)
    # Without the limit the optimum comes closer than the limit (the constraint binds).
    _, tip_free, all_free = _dense_3r_clearance(problem, free.intervals, centre, radius)
    assert all_free.min() < limit, all_free.min()

    # A feasible plan exists: the start, equal intervals of 2 s (the clearance does not depend on
    # a uniform time scale, only on the intervals' ratios).
    start = check(problem, 2.0)
    assert start.feasible, start.violations
    _, _, all_start = _dense_3r_clearance(problem, start.intervals, centre, radius)
    assert all_start.min() >= limit

    res = plan(problem, method="slsqp")
    assert res.feasible, (res.violations, res.total_time, free.total_time)
    t, tip_d, all_d = _dense_3r_clearance(problem, res.intervals, centre, radius)
    assert all_d.min() >= limit - 1e-6, (all_d.min(), limit)
    assert tip_d.min() >= limit - 1e-6
    assert res.total_time >= free.total_time - 1e-6, (res.total_time, free.total_time)
    cl = res.to_dict()["clearance"]
    assert cl["link"] in THREE_R_LINKS
    assert cl["link"] == "hand", cl                        # the tip sphere meets the post
    assert cl["obstacle"] == "post"
    assert cl["bound"] >= limit
    assert cl["bound"] <= all_d.min() + 1e-9
    assert tip_d.min() == pytest.approx(all_d.min(), abs=1e-9)


# ============================================================================================
# 6. [[obstacles]] validation


GOOD = {"shape": "box", "size": [0.1, 0.1, 0.1], "position": [1.5, 1.5, 0.0]}


@pytest.mark.parametrize("obstacles, field", [
    ([dict(GOOD, colour="red")], "obstacles[0].colour"),
    ([GOOD, dict(GOOD, size=[0.1, 0.2])], "obstacles[1].size"),
    ([{"shape": "sphere", "size": [0.1, 0.2], "position": [1.5, 1.5, 0.0]}], "obstacles[0].size"),
    ([{"shape": "capsule", "size": [0.1], "position": [1.5, 1.5, 0.0]}], "obstacles[0].size"),
    ([{"shape": "sphere", "size": [-0.1], "position": [1.5, 1.5, 0.0]}], "obstacles[0].size[0]"),
    ([dict(GOOD, size=[0.1, 0.0, 0.1])], "obstacles[0].size[1]"),
    ([dict(GOOD, name="crate"), dict(GOOD, name="crate", position=[-1.5, 1.5, 0.0])],
     "obstacles[1].name"),
    ([dict(GOOD, shape="cone")], "obstacles[0].shape"),
    ([dict(GOOD, position=[1.5, 1.5])], "obstacles[0].position"),
    ([{"shape": "box", "position": [1.5, 1.5, 0.0]}], "obstacles[0].size"),
    ([dict(GOOD, rpy=[0, 90])], "obstacles[0].rpy"),
], ids=["unknown-key", "box-2-sizes", "sphere-2-sizes", "capsule-1-size", "negative-size",
        "zero-size", "duplicate-name", "unknown-shape", "position-2", "missing-size", "rpy-2"])
def test_obstacle_config_errors_name_the_field(obstacles, field):
    data = make_config(T2["bezier"])
    data["obstacles"] = copy.deepcopy(obstacles)
    with pytest.raises(ConfigError) as info:
        config_from_dict(data)
    assert info.value.field == field, (info.value.field, info.value.message)
    assert field in info.value.message


def test_obstacle_config_is_read_in_user_units():
    data = make_config(T2["bezier"])
    data["obstacles"] = [dict(GOOD, rpy=[10, 20, 30], name="crate"),
                         {"shape": "capsule", "size": [0.05, 0.2], "position": [-1.5, 1.5, 0.0]}]
    data["limits"]["clearance"] = 0.005
    problem = build_problem(config_from_dict(data))
    model = problem.robot.clearance_model
    every = sorted(model.obstacles + model.skipped, key=lambda ob: ob.index)  # both far off
    assert [ob.label for ob in every] == ["crate", "obstacle 1"]
    assert every[0].rpy == pytest.approx(tuple(math.radians(v) for v in (10, 20, 30)))
    assert every[1].size == (0.05, 0.2)
    assert problem.limits.clearance == pytest.approx(0.005)
    # The capsule's length excludes its caps: distance from a point beyond its end.
    robot = problem.robot
    m = attach_obstacles(robot, [{"shape": "capsule", "size": [0.05, 0.2],
                                  "position": [0.0, 0.0, 0.0], "rpy": [0.0, 90.0, 0.0]}])
    q = robot.inverse_kinematics(np.array([[0.4, 0.0]]), elbow="positive")
    # The capsule's axis is world x, from -0.1 to 0.1 m; the quill stands at x = 0.4 m. (A
    # cylinder-capsule pair goes through coal's GJK, converged to about 1e-7 m, not the exact
    # sphere-shape formulas of the 1e-9 m tests above.)
    got = m.pair_distances(q)[0, pair_index(m, "link3", 0)]
    assert got == pytest.approx(0.4 - 0.1 - 0.05 - 0.015, abs=1e-6)


# ============================================================================================
# 7. Plots


def test_clearance_plot_only_with_obstacles(ex1_free, ex1_clear, tmp_path):
    from robopath.output.plots import plot_result

    problem, res = ex1_clear
    written = plot_result(res.to_dict(), tmp_path / "with", robot=problem.robot)
    names = {Path(p).name for p in written}
    assert "clearance.png" in names
    png = tmp_path / "with" / "clearance.png"
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    free_problem, free = ex1_free
    written = plot_result(free.to_dict(), tmp_path / "without", robot=free_problem.robot)
    assert "clearance.png" not in {Path(p).name for p in written}
    assert not (tmp_path / "without" / "clearance.png").exists()
    assert len(written) > 0


# ============================================================================================
# 8. Obstacles out of reach are left out (issue #21)

RING = [{"shape": "sphere", "size": [0.1], "name": f"far{k}",
         "position": [10 * math.cos(k * 2 * math.pi / 1000), 10 * math.sin(k * 2 * math.pi / 1000),
                      0.0]} for k in range(1000)]


def test_obstacles_out_of_reach_are_left_out_with_a_note(ex1_clear):
    """Example 1 with its fixture and 1000 spheres 10 m away (the arm reaches 1 m): one note,
    the same distance queries as the fixture alone, the same plan and clearance."""
    problem, near = ex1_clear
    ring = build_problem(config_from_dict(example1([FIXTURE] + RING, 0.01)))
    model = ring.robot.clearance_model
    assert [ob.label for ob in model.obstacles] == ["fixture"]
    assert len(model.skipped) == 1000 and len(model.pairs) == len(
        problem.robot.clearance_model.pairs)
    # The bound is sound: 10 m less the sphere's 0.1 m less the arm's reach (under 1.2 m).
    assert 8.5 < model.skipped_distance < 9.9
    note = [n for n in ring.notes if "out of the arm's reach" in n]
    assert note == [f"1000 of 1001 obstacles are out of the arm's reach (no point of it comes "
                    f"within {model.skipped_distance:.4g} m of them, beyond limits.clearance = "
                    "0.01 m): left out; the clearance is to the nearest of the other 1"]
    r = plan(ring, method="slsqp")
    assert r.feasible and r.total_time == pytest.approx(near.total_time, abs=1e-9)
    assert r.to_dict()["clearance"]["min"] == pytest.approx(near.to_dict()["clearance"]["min"],
                                                            abs=1e-12)
    # Rebuilt from its result file (plot, animate): left out as the plan left them out.
    from robopath.output.rebuild import robot_from_result

    rebuilt = robot_from_result(json.loads(r.to_json())).clearance_model
    assert [ob.label for ob in rebuilt.obstacles] == ["fixture"]
    assert rebuilt.skipped_distance == pytest.approx(model.skipped_distance, abs=1e-12)


def test_the_out_of_reach_bound_holds_at_random_configurations():
    """Obstacles 0.3 to 2.5 m from the SCARA's base (a locked quill stroke of 0.1 m): every one
    left out keeps at least the stated distance from every arm geometry, at 400 random
    configurations of the planned joints (coal on a model that leaves nothing out)."""
    rng = np.random.default_rng(7)
    obstacles = []
    for k in range(60):
        ang, dist = rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 2.5)
        obstacles.append({"shape": ["sphere", "box", "cylinder", "capsule"][k % 4],
                          "size": [[0.05], [0.1, 0.2, 0.1], [0.05, 0.3], [0.04, 0.2]][k % 4],
                          "position": [dist * math.cos(ang), dist * math.sin(ang),
                                       rng.uniform(-0.5, 0.5)],
                          "rpy": list(rng.uniform(-90, 90, 3))})
    robot = RobotModel(URDF, locked={"joint3": 0.1})
    pruned = attach_obstacles(robot, obstacles, 0.05)
    assert 5 <= len(pruned.skipped) <= 55, len(pruned.skipped)   # the test is not vacuous
    full = attach_obstacles(RobotModel(URDF, locked={"joint3": 0.1}), obstacles, math.inf)
    assert full.skipped == [] and len(full.obstacles) == 60
    q = rng.uniform(-math.pi, math.pi, (400, 2))
    d = full.pair_distances(q)
    skipped = {ob.index for ob in pruned.skipped}
    cols = [p for p, (_, k) in enumerate(full.pairs) if full.obstacles[k].index in skipped]
    assert d[:, cols].min() >= pruned.skipped_distance - 1e-9
    assert pruned.skipped_distance > 0.05


MIMIC_SIDE_ARM = """<robot name="m">
 <link name="base"/>
 <link name="l1"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/></geometry>
 </collision></link>
 <link name="l2"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.05"/></geometry>
 </collision></link>
 <link name="tool"/>
 <link name="side"><collision><origin xyz="1 0 0"/><geometry><sphere radius="0.1"/></geometry>
 </collision></link>
 <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
  <limit lower="-3.2" upper="3.2" effort="10" velocity="1"/></joint>
 <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
  <axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="10" velocity="1"/></joint>
 <joint name="jt" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="1 0 0"/></joint>
 <joint name="m" type="revolute"><parent link="base"/><child link="side"/><origin xyz="5 0 0"/>
  <axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="10" velocity="1"/>
  <mimic joint="j1" multiplier="1" offset="0"/></joint>
</robot>"""


def test_a_mimic_that_follows_a_planned_joint_sweeps_its_links_too(tmp_path):
    """A side link 5 m out on a mimic of joint 1 swings through (4, 0, 0) at q1 = pi: a
    sphere there is within reach (it was left out, 1.8 m "away", when only the planned
    joints counted as moving); one at (8, 0, 0) is not."""
    urdf = tmp_path / "mimic.urdf"
    urdf.write_text(MIMIC_SIDE_ARM)
    near = {"shape": "sphere", "size": [0.1], "position": [4.0, 0.0, 0.0], "name": "near"}
    far = {"shape": "sphere", "size": [0.1], "position": [8.0, 0.0, 0.0], "name": "far"}
    robot = RobotModel(urdf, joints=["j1", "j2"], tip="tool")
    model = attach_obstacles(robot, [near, far])
    assert [ob.label for ob in model.obstacles] == ["near"]
    assert [ob.label for ob in model.skipped] == ["far"]
    # The side link's ball: centre (5, 0, 0), radius 1 + 0.1; the far sphere's gap 1.8 m.
    assert model.skipped_distance == pytest.approx(8 - 5 - 1.1 - 0.1, abs=1e-9)
    d = model.pair_distances(np.array([[math.pi, 0.0]]))
    assert d.min() < 0                                   # the side link meets "near"
