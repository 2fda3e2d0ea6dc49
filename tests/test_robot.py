"""Tests of robopath.robot (the Pinocchio robot model) against the thesis and independent models.

Reference values are typed in from Yildirim (1989); the thesis text is never read at test time:

- Table 1: l1 = l2 = 0.5 m, lc1 = lc2 = 0.25 m, m1 = m2 = 3.38 kg, Izz = 0.0039 kg m^2.
- Eq. 2.43: the closed-form joint torques of the 2-link arm with a point mass m3 at the tip.
- Eq. 2.46: the tip's acceleration in the base frame (its gravity row left out).
- Eq. B.12 / B.14: the Jacobian and det J = l1 l2 sin(theta2).
- Tables 2 and 8 (Cartesian knots [m]) and Tables 3 and 9 (joint angles [deg]).

The two example-robot-data arms are checked against an Euler-Lagrange model written here from the
URDF's inertial parameters (xml.etree, homogeneous transforms, no Pinocchio).
"""

from __future__ import annotations

import importlib.metadata
import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robopath.curves import make_curve
from robopath.exceptions import (
    FrameNameError,
    InputError,
    JointNameError,
    KinematicsError,
    NotPlanarError,
    RobotModelError,
    SingularKnotError,
    UnreachableKnotError,
    URDFError,
)
from robopath.exceptions import RobopathWarning
from robopath.robot import PlanarGeometry, RobotModel

SCARA_URDF = Path(__file__).resolve().parents[1] / "robopath" / "data" / "urdf" / "scara.urdf"

# Table 1 (thesis), SI units.
L1 = L2 = 0.5
LC1 = LC2 = 0.25
M1 = M2 = 3.38
IZ1 = IZ2 = 0.0039
PAYLOAD = 1.5  # m3 [kg]
G = 9.81       # Pinocchio's default gravity magnitude [m/s^2], along -z

# Control points of Example 1 (Fig. 6.2) and Example 2 (Fig. 6.23) [m].
EX1_POINTS = [(-0.8, 0.5), (-0.45, 0.1), (0.1, 0.8), (0.5, 0.3), (0.8, 0.55)]
EX2_POINTS = [(-0.95, 0.2), (-0.5, 0.2), (-0.1, 0.8), (0.4, 0.8), (0.9, 0.4)]

# Tables 2 and 8: Cartesian knots [m], printed to 1 mm.
KNOTS = {
    1: {
        "bezier": [(-0.800, 0.500), (-0.609, 0.386), (-0.395, 0.385), (-0.172, 0.427),
                   (0.050, 0.466), (0.263, 0.481), (0.461, 0.476), (0.640, 0.481),
                   (0.800, 0.550)],
        "bspline": [(-0.800, 0.500), (-0.551, 0.324), (-0.327, 0.331), (-0.123, 0.423),
                    (0.063, 0.500), (0.236, 0.494), (0.408, 0.450), (0.592, 0.444),
                    (0.800, 0.550)],
        "parabolic": [(-0.800, 0.500), (-0.614, 0.268), (-0.450, 0.100), (-0.035, 0.030),
                      (0.100, 0.800), (0.288, 0.609), (0.500, 0.300), (0.640, 0.396),
                      (0.800, 0.550)],
    },
    2: {
        "bezier": [(-0.950, 0.200), (-0.729, 0.247), (-0.510, 0.355), (-0.290, 0.481),
                   (-0.066, 0.588), (0.166, 0.648), (0.405, 0.643), (0.651, 0.561),
                   (0.900, 0.400)],
        "bspline": [(-0.950, 0.200), (-0.655, 0.249), (-0.428, 0.369), (-0.243, 0.516),
                    (-0.075, 0.650), (0.102, 0.730), (0.309, 0.731), (0.568, 0.629),
                    (0.900, 0.400)],
        "parabolic": [(-0.950, 0.200), (-0.705, 0.171), (-0.500, 0.200), (-0.232, 0.403),
                      (-0.100, 0.800), (0.126, 0.836), (0.400, 0.800), (0.673, 0.657),
                      (0.900, 0.400)],
    },
}

# Tables 3 and 9: joint angles (joint 1, joint 2) [deg], printed to 0.01 deg.
ANGLES = {
    1: {
        "bezier": [(128.62, 38.74), (103.75, 87.72), (79.24, 112.98), (49.37, 125.17),
                   (21.80, 124.15), (4.52, 113.57), (-2.58, 97.01), (0.14, 73.56),
                   (20.63, 27.75)],
        "bspline": [(128.62, 38.74), (99.26, 100.52), (72.31, 124.56), (42.38, 127.76),
                    (23.13, 119.48), (7.65, 113.66), (-4.79, 105.21), (-5.44, 84.62),
                    (20.63, 27.75)],
        "parabolic": [(128.62, 38.74), (108.52, 95.84), (104.92, 125.10), (52.22, 174.75),
                      (46.60, 72.54), (17.07, 95.31), (-23.37, 108.66), (-9.43, 82.40),
                      (20.63, 27.75)],
    },
    2: {
        "bezier": [(154.24, 27.75), (121.56, 79.40), (93.60, 103.08), (65.32, 111.65),
                   (42.61, 107.52), (27.61, 96.03), (17.24, 81.07), (10.02, 61.51),
                   (13.99, 19.95)],
        "bspline": [(154.24, 27.75), (113.67, 91.00), (83.67, 111.19), (60.04, 110.38),
                    (47.45, 98.26), (39.58, 84.95), (29.63, 74.88), (15.85, 64.08),
                    (13.99, 19.95)],
        "parabolic": [(154.24, 27.75), (122.83, 87.06), (100.78, 114.83), (57.57, 124.61),
                      (60.85, 72.54), (49.16, 64.55), (36.87, 53.13), (24.41, 38.80),
                      (13.99, 19.95)],
    },
}
CONTROL_POINTS = {1: EX1_POINTS, 2: EX2_POINTS}

# Example 2, parabolic blending, knot 8: Table 9's angles (24.41, 38.80) deg put the tip at
# (0.6807, 0.6530) m, 7.7 mm from Table 8's printed knot (0.673, 0.657) m -- far more than the
# 1 mm printing resolution. One of the two tables has a misprint there (IK of the printed knot
# gives joint 2 = 39.72 deg); that knot is checked on its own below.
INCONSISTENT_KNOT = (2, "parabolic", 8)

# Half the printing resolution of the knots [m] and of the angles [deg].
KNOT_ROUNDING = 0.0005
ANGLE_ROUNDING = 0.005


# --------------------------------------------------------------------------------------------
# Independent reference formulas (typed from the thesis)

def tau_eq_2_43(q, qd, qdd, m1, m2, m3, l1, l2, lc1, lc2, iz1, iz2):
    """Eq. 2.43a-b: joint torques of the horizontal 2-link arm with tip point mass m3 [N m]."""
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    c2, s2 = np.cos(q[..., 1]), np.sin(q[..., 1])
    d1, d2 = qd[..., 0], qd[..., 1]
    a1, a2 = qdd[..., 0], qdd[..., 1]
    h = m2 * l1 * lc2 * s2 + m3 * l1 * l2 * s2
    tau1 = ((m1 * lc1**2 + m2 * l1**2 + m2 * lc2**2 + 2 * m2 * l1 * lc2 * c2 + m3 * l1**2
             + m3 * l2**2 + 2 * m3 * l1 * l2 * c2 + iz1 + iz2) * a1
            + (m2 * lc2**2 + m2 * l1 * lc2 * c2 + m3 * l2**2 + m3 * l1 * l2 * c2 + iz2) * a2
            - h * d2**2
            - 2 * h * d1 * d2)
    tau2 = ((m2 * l1 * lc2 * c2 + m2 * lc2**2 + m3 * l2**2 + m3 * l1 * l2 * c2 + iz2) * a1
            + (m2 * lc2**2 + m3 * l2**2 + iz2) * a2
            + h * d1**2)
    return np.stack([tau1, tau2], axis=-1)


def tip_acc_eq_2_46(q, qd, qdd, l1, l2):
    """Eq. 2.46, rows 1-2: the tip's acceleration in the base frame [m/s^2]."""
    q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
    t1, t12 = q[..., 0], q[..., 0] + q[..., 1]
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t12), np.cos(t12)
    w1, w12 = qd[..., 0], qd[..., 0] + qd[..., 1]
    a1, a12 = qdd[..., 0], qdd[..., 0] + qdd[..., 1]
    ax = -l1 * s1 * a1 - l2 * s12 * a12 - l1 * c1 * w1**2 - l2 * c12 * w12**2
    ay = l1 * c1 * a1 + l2 * c12 * a12 - l1 * s1 * w1**2 - l2 * s12 * w12**2
    return np.stack([ax, ay], axis=-1)


def jacobian_b_12(q, l1, l2):
    """Eq. B.12: the 2R Jacobian [m/rad]."""
    q = np.asarray(q, dtype=float)
    t1, t12 = q[..., 0], q[..., 0] + q[..., 1]
    j = np.empty(q.shape[:-1] + (2, 2))
    j[..., 0, 0] = -l1 * np.sin(t1) - l2 * np.sin(t12)
    j[..., 0, 1] = -l2 * np.sin(t12)
    j[..., 1, 0] = l1 * np.cos(t1) + l2 * np.cos(t12)
    j[..., 1, 1] = l2 * np.cos(t12)
    return j


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, 2))
    qd = rng.uniform(-3.5, 3.5, (n, 2))
    qdd = rng.uniform(-8.0, 8.0, (n, 2))
    return q, qd, qdd


# --------------------------------------------------------------------------------------------
# Fixtures and helpers

@pytest.fixture(scope="module")
def scara():
    return RobotModel(SCARA_URDF)


@pytest.fixture(scope="module")
def scara_payload():
    return RobotModel(SCARA_URDF, payload=PAYLOAD)


def erd_urdf(filename: str) -> Path:
    """A URDF shipped by example-robot-data (>= 6 ships data only, under cmeel.prefix)."""
    dist = importlib.metadata.distribution("example-robot-data")
    matches = [f for f in (dist.files or []) if f.name == filename
               and "example-robot-data/robots" in f.as_posix()]
    assert matches, f"example-robot-data does not ship {filename}"
    path = Path(dist.locate_file(matches[0]))
    assert path.is_file(), path
    return path


@pytest.fixture(scope="module")
def twodof():
    return RobotModel(erd_urdf("TwoDofs.urdf"))


@pytest.fixture(scope="module")
def pendulum():
    return RobotModel(erd_urdf("double_pendulum.urdf"), tip_offset=[0.0, 0.0, 0.2])


def two_link_urdf(axis2="0 0 1", type2="revolute", name="two_link"):
    """A small SCARA-like URDF (Table 1 links) with a configurable joint 2."""
    inertial = ('<inertial><origin xyz="0.25 0 0"/><mass value="3.38"/>'
                '<inertia ixx="0.0039" iyy="0.0011" izz="0.0039" ixy="0" ixz="0" iyz="0"/>'
                '</inertial>')
    limit = '<limit lower="-3" upper="3" velocity="1" effort="1"/>'
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>{limit}</joint>
  <link name="a">{inertial}</link>
  <joint name="j2" type="{type2}"><parent link="a"/><child link="b"/>
    <origin xyz="0.5 0 0"/><axis xyz="{axis2}"/>{limit}</joint>
  <link name="b">{inertial}</link>
  <joint name="tip_joint" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="0.5 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


# --------------------------------------------------------------------------------------------
# 1. RNEA torques = eq. 2.43 (horizontal arm: no gravity); 8. payload

@pytest.mark.parametrize("payload", [0.0, PAYLOAD])
def test_torques_equal_eq_2_43_vectorised(scara, scara_payload, payload):
    robot = scara_payload if payload else scara
    q, qd, qdd = random_states(1000, seed=243)
    tau = robot.torques(q, qd, qdd)
    expected = tau_eq_2_43(q, qd, qdd, M1, M2, payload, L1, L2, LC1, LC2, IZ1, IZ2)
    assert tau.shape == (1000, 2)
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-9)
    assert np.abs(expected).max() > 5.0  # the states exercise every term


@pytest.mark.parametrize("payload", [0.0, PAYLOAD])
def test_torques_equal_eq_2_43_single_state(scara, scara_payload, payload):
    robot = scara_payload if payload else scara
    q, qd, qdd = random_states(25, seed=2431)
    for i in range(len(q)):
        tau = robot.torques(q[i], qd[i], qdd[i])
        assert tau.shape == (2,)
        expected = tau_eq_2_43(q[i], qd[i], qdd[i], M1, M2, payload, L1, L2, LC1, LC2,
                               IZ1, IZ2)
        np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-9)
    # A hand-checked state: q = 0, qd = (1, 1), qdd = (1, 1), no payload (eq. 2.43 by hand:
    # tau1 = (0.21125 + 0.845 + 0.21125 + 0.4225 + 0.0078) + (0.21125 + 0.21125 + 0.0039)).
    np.testing.assert_allclose(scara.torques([0, 0], [1, 1], [1, 1]), [2.75795, 0.8528],
                               atol=1e-12)


def test_payload_changes_torques_as_eq_2_43_predicts(scara, scara_payload):
    # Eq. 2.43 is linear in the masses: the payload adds exactly its own m3 terms.
    q, qd, qdd = random_states(1000, seed=3)
    delta = scara_payload.torques(q, qd, qdd) - scara.torques(q, qd, qdd)
    expected = tau_eq_2_43(q, qd, qdd, 0.0, 0.0, PAYLOAD, L1, L2, LC1, LC2, 0.0, 0.0)
    np.testing.assert_allclose(delta, expected, rtol=0, atol=1e-9)
    assert np.abs(delta).max() > 1.0
    assert scara_payload.payload == PAYLOAD and scara.payload == 0.0


def test_horizontal_scara_has_no_gravity_torque(scara, scara_payload):
    q, _, _ = random_states(200, seed=5)
    zeros = np.zeros_like(q)
    for robot in (scara, scara_payload):
        np.testing.assert_allclose(robot.torques(q, zeros, zeros), 0.0, atol=1e-12)


def test_geometry_of_the_thesis_scara(scara, scara_payload):
    for robot in (scara, scara_payload):
        g = robot.geometry
        assert isinstance(g, PlanarGeometry)
        assert g.l1 == pytest.approx(0.5, abs=1e-12)
        assert g.l2 == pytest.approx(0.5, abs=1e-12)
        assert g.offset1 == pytest.approx(0.0, abs=1e-12)
        assert g.offset2 == pytest.approx(0.0, abs=1e-12)
        assert g.sign2 == 1.0
        np.testing.assert_allclose(g.origin, [0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(g.normal, [0, 0, 1], atol=1e-12)
        np.testing.assert_allclose(g.e1, [1, 0, 0], atol=1e-12)
        np.testing.assert_allclose(g.e2, [0, 1, 0], atol=1e-12)
    assert scara.joint_names == ["joint1", "joint2"]
    assert scara.tip_name == "tool"
    assert scara.locked == {"joint3": 0.0, "joint4": 0.0}
    assert scara.model.nv == 2
    assert "l1=0.5 m" in repr(scara) and "payload=1.5 kg" in repr(scara_payload)


def test_scara_urdf_limits_are_table_4(scara):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # usable limits: no warning
        limits = scara.urdf_limits()
    deg = math.radians
    np.testing.assert_allclose(limits["position"], [(-deg(240), deg(240)), (-deg(270), deg(270))],
                               atol=1e-8)
    np.testing.assert_allclose(limits["velocity"], [(-deg(200), deg(200)), (-deg(150), deg(150))],
                               atol=1e-8)
    assert limits["torque"] == [(-20.0, 20.0), (-10.0, 10.0)]


# --------------------------------------------------------------------------------------------
# 2. Tip acceleration = eq. 2.46

@pytest.mark.parametrize("method", ["pinocchio", "closed-form"])
def test_tip_acceleration_equals_eq_2_46(scara, scara_payload, method):
    q, qd, qdd = random_states(1000, seed=246)
    expected = tip_acc_eq_2_46(q, qd, qdd, L1, L2)
    for robot in (scara, scara_payload):  # the payload does not change kinematics
        acc = robot.tip_acceleration(q, qd, qdd, method=method)
        assert acc.shape == (1000, 2)
        np.testing.assert_allclose(acc, expected, rtol=0, atol=1e-9)
    single = scara.tip_acceleration(q[7], qd[7], qdd[7], method=method)
    assert single.shape == (2,)
    np.testing.assert_allclose(single, expected[7], rtol=0, atol=1e-9)


def test_tip_acceleration_rejects_unknown_method(scara):
    with pytest.raises(ValueError, match="closed-form"):
        scara.tip_acceleration(np.zeros(2), np.zeros(2), np.zeros(2), method="exact")


# --------------------------------------------------------------------------------------------
# 3. IK of the thesis's knots = Tables 3 and 9

@pytest.mark.parametrize("example", [1, 2])
@pytest.mark.parametrize("kind", ["bezier", "bspline"])
def test_ik_of_exact_knots_gives_tables_3_and_9(scara, example, kind):
    knots = make_curve(kind, CONTROL_POINTS[example], order=4).knots(9)
    # The curve's knots are the printed ones (Tables 2 / 8) before rounding.
    np.testing.assert_allclose(knots, KNOTS[example][kind], rtol=0, atol=KNOT_ROUNDING + 1e-9)
    theta = np.degrees(scara.inverse_kinematics(knots, elbow="positive"))
    np.testing.assert_allclose(theta, ANGLES[example][kind], rtol=0, atol=0.01)


@pytest.mark.parametrize("example", [1, 2])
@pytest.mark.parametrize("kind", ["bezier", "bspline", "parabolic"])
def test_ik_of_printed_knots_gives_tables_3_and_9(scara, example, kind):
    """IK of the 1-mm-rounded printed knots.

    Tolerance per knot and joint: 0.05 deg, or -- near the singularities, where the rounding
    of a knot by up to 0.5 mm per coordinate moves the angles more -- the linearised bound
    sum_k |J^-1_jk| * 0.5 mm (plus the 0.005 deg rounding of the printed angles). Example 1's
    parabolic knot 4 (-0.035, 0.030) is 4.6 cm from joint 1 (theta2 = 174.75 deg, nearly
    folded), where that bound is 0.9 deg for joint 1.
    """
    knots = np.array(KNOTS[example][kind])
    table = np.array(ANGLES[example][kind])
    theta = scara.inverse_kinematics(knots, elbow="positive")
    # The bound uses the Jacobian B.12 at the thesis's own angles (independent of the model).
    jinv = np.linalg.inv(jacobian_b_12(np.radians(table), L1, L2))
    bound = np.degrees(np.abs(jinv).sum(axis=2) * KNOT_ROUNDING) + ANGLE_ROUNDING
    tol = np.maximum(0.05, 1.05 * bound)
    err = np.abs(np.degrees(theta) - table)
    rows = [i for i in range(9) if (example, kind, i + 1) != INCONSISTENT_KNOT]
    assert np.all(err[rows] <= tol[rows]), (err[rows], tol[rows])


@pytest.mark.parametrize("example", [1, 2])
@pytest.mark.parametrize("kind", ["bezier", "bspline", "parabolic"])
def test_fk_of_table_angles_gives_printed_knots(scara, example, kind):
    # Both roundings together: 0.5 mm per coordinate of the knot, 0.005 deg per angle.
    tol = math.hypot(KNOT_ROUNDING, KNOT_ROUNDING) + math.radians(ANGLE_ROUNDING) * (2 * L1 + L2)
    xy = scara.forward_kinematics(np.radians(ANGLES[example][kind]))
    dist = np.linalg.norm(xy - np.array(KNOTS[example][kind]), axis=1)
    rows = [i for i in range(9) if (example, kind, i + 1) != INCONSISTENT_KNOT]
    assert np.all(dist[rows] <= tol), dist


def test_thesis_misprint_example_2_parabolic_knot_8(scara):
    """Table 8 / Table 9 disagree at Example 2, parabolic knot 8 (documented, not a model bug)."""
    example, kind, k = INCONSISTENT_KNOT
    xy = scara.forward_kinematics(np.radians(ANGLES[example][kind][k - 1]))
    np.testing.assert_allclose(xy, [0.6807, 0.6530], atol=1e-4)
    assert np.linalg.norm(xy - KNOTS[example][kind][k - 1]) > 0.007
    theta = np.degrees(scara.inverse_kinematics([KNOTS[example][kind][k - 1]]))[0]
    assert theta[0] == pytest.approx(24.41, abs=0.05)   # joint 1 agrees
    assert theta[1] == pytest.approx(39.72, abs=0.01)   # joint 2: 39.72, not the printed 38.80


def test_ik_first_and_last_knots_are_the_control_points(scara):
    # The end knots are exact (P0, P4), so all three columns agree to the printed 0.01 deg.
    # (One IK call per point: within one call the later knots follow the nearest solution.)
    theta = np.degrees([scara.inverse_kinematics([p])[0] for p in
                        (EX1_POINTS[0], EX1_POINTS[-1], EX2_POINTS[0], EX2_POINTS[-1])])
    np.testing.assert_allclose(theta, [(128.62, 38.74), (20.63, 27.75), (154.24, 27.75),
                                       (13.99, 19.95)], atol=ANGLE_ROUNDING + 1e-6)


# --------------------------------------------------------------------------------------------
# 4. FK o IK = identity; elbows; continuity

def _annulus_point(robot, frac, phi):
    """A point at fraction ``frac`` across the reachable annulus, at angle ``phi`` about joint 1."""
    g = robot.geometry
    inner, outer = abs(g.l1 - g.l2), g.l1 + g.l2
    r = inner + frac * (outer - inner)
    return g.origin + r * np.array([np.cos(phi), np.sin(phi)])


def _antiparallel_robot(tmp_dir: Path) -> RobotModel:
    path = tmp_dir / "antiparallel.urdf"
    path.write_text(two_link_urdf(axis2="0 0 -1", name="antiparallel"))
    return RobotModel(path)


@pytest.fixture(scope="module")
def all_arms(scara, twodof, pendulum, tmp_path_factory):
    return {"scara": scara, "twodof": twodof, "pendulum": pendulum,
            "antiparallel": _antiparallel_robot(tmp_path_factory.mktemp("anti"))}


@settings(max_examples=150, deadline=None)
@given(frac=st.floats(0.02, 0.98), phi=st.floats(-math.pi, math.pi),
       elbow=st.sampled_from(["positive", "negative"]),
       arm=st.sampled_from(["scara", "twodof", "pendulum", "antiparallel"]))
def test_fk_of_ik_is_identity(all_arms, frac, phi, elbow, arm):
    robot = all_arms[arm]
    p = _annulus_point(robot, frac, phi)
    theta = robot.inverse_kinematics([p], elbow=elbow)[0]
    np.testing.assert_allclose(robot.forward_kinematics(theta), p, rtol=0, atol=1e-9)
    # The first knot takes the requested elbow (sign of joint 2) and wrapped angles.
    assert theta[1] > 0 if elbow == "positive" else theta[1] < 0
    assert np.all(np.abs(theta) <= np.pi + 1e-12)


@settings(max_examples=60, deadline=None)
@given(frac=st.floats(0.02, 0.98), phi=st.floats(-math.pi, math.pi))
def test_both_elbows_reach_the_same_point_mirrored(scara, frac, phi):
    p = _annulus_point(scara, frac, phi)
    up = scara.inverse_kinematics([p], elbow="positive")[0]
    down = scara.inverse_kinematics([p], elbow="negative")[0]
    assert up[1] == pytest.approx(-down[1], abs=1e-9)
    np.testing.assert_allclose(scara.forward_kinematics(np.stack([up, down])), [p, p], atol=1e-9)


@pytest.mark.parametrize("elbow", ["positive", "negative"])
def test_ik_is_continuous_across_the_180_degree_line(scara, elbow):
    # Two turns of a circle of radius 0.7 m about the base: joint 1 crosses +-180 deg twice.
    phi = np.linspace(0.0, 4 * np.pi, 721)
    pts = 0.7 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    theta = scara.inverse_kinematics(pts, elbow=elbow)
    np.testing.assert_allclose(scara.forward_kinematics(theta), pts, atol=1e-9)
    steps = np.abs(np.diff(theta, axis=0))
    assert steps.max() < math.radians(1.5)       # step of the path: 1 deg about the base
    assert theta[-1, 0] - theta[0, 0] == pytest.approx(4 * np.pi, abs=1e-9)  # unwrapped
    assert np.ptp(theta[:, 1]) < 1e-9             # constant elbow on a circle


def test_ik_is_continuous_on_a_wavy_path_round_the_base(scara):
    # Two clockwise turns with the radius varying 0.35-0.85 m, negative elbow: both joints are
    # unwrapped knot to knot (joint 1 ends exactly two turns lower, no 360 deg jumps).
    phi = np.linspace(0.0, -4 * np.pi, 500)
    r = 0.6 + 0.25 * np.sin(5 * phi)
    pts = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1)
    theta = scara.inverse_kinematics(pts, elbow="negative")
    np.testing.assert_allclose(scara.forward_kinematics(theta), pts, atol=1e-9)
    assert np.abs(np.diff(theta, axis=0)).max() < math.radians(5)
    assert theta[-1, 0] - theta[0, 0] == pytest.approx(-4 * np.pi, abs=1e-9)
    assert np.all(theta[:, 1] < 0)  # stays on its elbow


def test_ik_previous_selects_the_nearest_branch(scara):
    p = [(0.3, 0.6)]
    base = scara.inverse_kinematics(p, elbow="positive")[0]
    near = scara.inverse_kinematics(p, previous=base + [2 * np.pi, -0.2])[0]
    np.testing.assert_allclose(near, base + [2 * np.pi, 0.0], atol=1e-12)
    other = scara.inverse_kinematics(p, previous=[base[0], -base[1]])[0]
    assert other[1] < 0  # nearer to the negative elbow


# --------------------------------------------------------------------------------------------
# 5. Jacobian

def test_jacobian_matches_finite_differences_and_b_12(scara, twodof, pendulum):
    q, _, _ = random_states(60, seed=12)
    h = 1e-6
    for robot in (scara, twodof, pendulum):
        jac = robot.jacobian(q)
        assert jac.shape == (60, 2, 2)
        for k in range(2):
            dq = np.zeros(2)
            dq[k] = h
            fd = (robot.forward_kinematics(q + dq) - robot.forward_kinematics(q - dq)) / (2 * h)
            np.testing.assert_allclose(jac[:, :, k], fd, rtol=0, atol=1e-6)
    np.testing.assert_allclose(scara.jacobian(q), jacobian_b_12(q, L1, L2), rtol=0, atol=1e-12)
    assert scara.jacobian(q[0]).shape == (2, 2)


def test_jacobian_determinant_is_l1_l2_sin_theta2(all_arms):
    q, _, _ = random_states(300, seed=14)
    np.testing.assert_allclose(all_arms["scara"].jacobian_determinant(q),
                               L1 * L2 * np.sin(q[:, 1]), rtol=0, atol=1e-12)
    for name, robot in all_arms.items():
        det_pin = np.linalg.det(robot.jacobian(q))
        g = robot.geometry
        np.testing.assert_allclose(det_pin, robot.jacobian_determinant(q), rtol=0, atol=1e-12,
                                   err_msg=name)
        if g.offset2 == 0.0:  # the link-2 offset of the arms from example-robot-data is 0
            np.testing.assert_allclose(det_pin, g.l1 * g.l2 * np.sin(q[:, 1]), atol=1e-12)


def test_antiparallel_joint_axes(all_arms):
    """Joint 2's axis opposite to joint 1's: kinematics and the closed form follow Pinocchio."""
    robot = all_arms["antiparallel"]
    assert robot.geometry.sign2 == -1.0
    q, qd, qdd = random_states(200, seed=21)
    # In the thesis's convention the relative angle is -theta2 (joint 2 turns clockwise).
    mirrored = q * [1, -1]
    np.testing.assert_allclose(robot.forward_kinematics(q),
                               np.stack([L1 * np.cos(q[:, 0]) + L2 * np.cos(mirrored.sum(1)),
                                         L1 * np.sin(q[:, 0]) + L2 * np.sin(mirrored.sum(1))],
                                        axis=1), atol=1e-12)
    np.testing.assert_allclose(robot.tip_acceleration(q, qd, qdd, method="closed-form"),
                               robot.tip_acceleration(q, qd, qdd, method="pinocchio"),
                               rtol=0, atol=1e-9)
    np.testing.assert_allclose(robot.tip_acceleration(q, qd, qdd, method="closed-form"),
                               tip_acc_eq_2_46(mirrored, qd * [1, -1], qdd * [1, -1], L1, L2),
                               rtol=0, atol=1e-9)
    # Torques: eq. 2.43 in the mirrored joint, its second torque flipped.
    tau = robot.torques(q, qd, qdd)
    ref = tau_eq_2_43(mirrored, qd * [1, -1], qdd * [1, -1], M1, M2, 0.0, L1, L2, LC1, LC2,
                      IZ1, IZ2)
    np.testing.assert_allclose(tau, ref * [1, -1], rtol=0, atol=1e-9)


@pytest.mark.parametrize("arm", ["scara", "twodof", "pendulum", "antiparallel"])
def test_closed_form_forward_kinematics_equals_pinocchio(all_arms, arm):
    """forward_kinematics of a 2R arm is the closed form; Pinocchio's frame placement, brought
    into the plane, must agree (axis signs, link offsets, a base off the origin)."""
    robot = all_arms[arm]
    q, _, _ = random_states(300, seed=27)
    q = q * 3.0
    pin_plane = robot.geometry.to_plane(robot.tip_world(q))
    np.testing.assert_allclose(robot.forward_kinematics(q), pin_plane, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.forward_kinematics(q[5]), pin_plane[5], rtol=0, atol=1e-12)


@pytest.mark.parametrize("arm", ["twodof", "pendulum"])
def test_closed_form_tip_acceleration_equals_pinocchio_on_other_arms(all_arms, arm):
    robot = all_arms[arm]
    q, qd, qdd = random_states(300, seed=31)
    np.testing.assert_allclose(robot.tip_acceleration(q, qd, qdd, method="closed-form"),
                               robot.tip_acceleration(q, qd, qdd), rtol=0, atol=1e-12)


# --------------------------------------------------------------------------------------------
# 6. Other planar arms: example-robot-data, against an independent Euler-Lagrange model

def _rpy_matrix(rpy):
    r, p, y = rpy
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(axis, angle):
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def _floats(text, default):
    return np.array([float(v) for v in text.split()]) if text else np.array(default, float)


class LagrangeArm:
    """A serial arm read from a URDF with xml.etree; dynamics by Euler-Lagrange.

    T(q, qd) = sum over links of 1/2 m |v_c|^2 + 1/2 w^T R I R^T w, with the centre-of-mass
    velocity v_c = sum_j qd_j a_j x (c - o_j) from this class's own forward kinematics;
    V(q) = -sum m g . c. M(q) is the Hessian of T in qd (exact, by polarisation: T is quadratic),
    dM/dq and dV/dq are central differences, and
    tau = M qdd + (dM/dt) qd - 1/2 [qd^T (dM/dq_k) qd]_k + dV/dq.
    """

    def __init__(self, path: Path, gravity=(0.0, 0.0, -G)):
        root = ET.parse(path).getroot()
        self.gravity = np.array(gravity, dtype=float)
        self.links = {}
        for link in root.findall("link"):
            inertial = link.find("inertial")
            if inertial is None:
                continue
            origin = inertial.find("origin")
            xyz = _floats(origin.get("xyz") if origin is not None else None, [0, 0, 0])
            rpy = _floats(origin.get("rpy") if origin is not None else None, [0, 0, 0])
            i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
            inertia = np.array([[i["ixx"], i["ixy"], i["ixz"]],
                                [i["ixy"], i["iyy"], i["iyz"]],
                                [i["ixz"], i["iyz"], i["izz"]]])
            mass = float(inertial.find("mass").get("value"))
            self.links[link.get("name")] = (mass, xyz, _rpy_matrix(rpy), inertia)
        joints = {}
        for joint in root.findall("joint"):
            origin = joint.find("origin")
            axis = joint.find("axis")
            joints[joint.find("child").get("link")] = dict(
                name=joint.get("name"), type=joint.get("type"),
                parent=joint.find("parent").get("link"),
                xyz=_floats(origin.get("xyz") if origin is not None else None, [0, 0, 0]),
                rot=_rpy_matrix(_floats(origin.get("rpy") if origin is not None else None,
                                        [0, 0, 0])),
                axis=_floats(axis.get("xyz") if axis is not None else None, [1, 0, 0]))
        # Serial chain from the root link (the one that is nobody's child).
        children = {j["parent"]: child for child, j in joints.items()}
        names = {l.get("name") for l in root.findall("link")}
        link = next(n for n in names if n not in joints)
        self.chain = []  # (child link, joint dict), root to tip
        while link in children:
            link = children[link]
            self.chain.append((link, joints[link]))
        self.movable = [j["name"] for _, j in self.chain if j["type"] in ("revolute", "continuous")]

    def frames(self, q):
        """World pose of every link and world (origin, axis) of every movable joint."""
        rot, pos = np.eye(3), np.zeros(3)
        poses, axes, k = {}, [], 0
        for link, j in self.chain:
            pos = pos + rot @ j["xyz"]
            rot = rot @ j["rot"]
            if j["type"] in ("revolute", "continuous"):
                axes.append((pos.copy(), rot @ (j["axis"] / np.linalg.norm(j["axis"]))))
                rot = rot @ _axis_angle(j["axis"], q[k])
                k += 1
            poses[link] = (rot, pos)
        return poses, axes

    def point(self, q, link, offset):
        rot, pos = self.frames(q)[0][link]
        return pos + rot @ np.asarray(offset, dtype=float)

    def _bodies(self, q):
        poses, axes = self.frames(q)
        out = []
        for n, (link, _) in enumerate(self.chain):
            if link not in self.links:
                continue
            mass, com, com_rot, inertia = self.links[link]
            rot, pos = poses[link]
            c = pos + rot @ com
            # Joints that move this link: the movable joints up to and including its own.
            n_moving = sum(1 for _, j in self.chain[:n + 1]
                           if j["type"] in ("revolute", "continuous"))
            out.append((mass, c, rot @ com_rot @ inertia @ (rot @ com_rot).T, axes[:n_moving]))
        return out

    def kinetic(self, q, qd):
        total = 0.0
        for mass, c, inertia_world, axes in self._bodies(q):
            v = sum((qd[k] * np.cross(a, c - o) for k, (o, a) in enumerate(axes)), np.zeros(3))
            w = sum((qd[k] * a for k, (o, a) in enumerate(axes)), np.zeros(3))
            total += 0.5 * mass * v @ v + 0.5 * w @ inertia_world @ w
        return total

    def potential(self, q):
        return -sum(mass * self.gravity @ c for mass, c, _, _ in self._bodies(q))

    def mass_matrix(self, q):
        n = len(self.movable)
        e = np.eye(n)
        m = np.empty((n, n))
        for i in range(n):
            m[i, i] = 2.0 * self.kinetic(q, e[i])
            for j in range(i):
                m[i, j] = m[j, i] = (self.kinetic(q, e[i] + e[j]) - self.kinetic(q, e[i])
                                     - self.kinetic(q, e[j]))
        return m

    def torques(self, q, qd, qdd, h=1e-6):
        q, qd, qdd = (np.asarray(x, dtype=float) for x in (q, qd, qdd))
        n = len(q)
        dm = []  # dM/dq_k
        dv = np.empty(n)
        for k in range(n):
            dq = np.zeros(n)
            dq[k] = h
            dm.append((self.mass_matrix(q + dq) - self.mass_matrix(q - dq)) / (2 * h))
            dv[k] = (self.potential(q + dq) - self.potential(q - dq)) / (2 * h)
        mdot = sum(qd[k] * dm[k] for k in range(n))
        coriolis = mdot @ qd - 0.5 * np.array([qd @ dm[k] @ qd for k in range(n)])
        return self.mass_matrix(q) @ qdd + coriolis + dv


@pytest.mark.parametrize("arm, urdf", [("twodof", "TwoDofs.urdf"),
                                       ("pendulum", "double_pendulum.urdf")])
def test_other_arms_torques_match_euler_lagrange(all_arms, arm, urdf):
    robot = all_arms[arm]
    ref = LagrangeArm(erd_urdf(urdf))
    assert ref.movable == robot.joint_names
    q, qd, qdd = random_states(40, seed=60)
    tau = robot.torques(q, qd, qdd)
    expected = np.array([ref.torques(*s) for s in zip(q, qd, qdd)])
    np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-6)
    for i in (0, 1):  # single-state calls
        np.testing.assert_allclose(robot.torques(q[i], qd[i], qdd[i]), expected[i], atol=1e-6)
    assert np.abs(expected).max() > 1e-3  # not trivially zero
    gravity = robot.torques(q, np.zeros_like(q), np.zeros_like(q))
    gravity_ref = np.array([ref.torques(s, [0, 0], [0, 0]) for s in q])
    np.testing.assert_allclose(gravity, gravity_ref, rtol=0, atol=1e-6)
    if arm == "pendulum":  # vertical: gravity acts
        assert np.abs(gravity).max() > 0.1
        assert np.all(np.abs(gravity[:, 0]) > 0) and np.abs(gravity[:, 1]).max() > 0.05
    else:  # horizontal: no gravity torque
        np.testing.assert_allclose(gravity, 0.0, atol=1e-12)


@pytest.mark.parametrize("arm, urdf, link, offset", [
    ("twodof", "TwoDofs.urdf", "Tip", [0, 0, 0]),
    ("pendulum", "double_pendulum.urdf", "link2", [0, 0, 0.2]),
])
def test_other_arms_forward_kinematics_match_own_fk(all_arms, arm, urdf, link, offset):
    robot = all_arms[arm]
    ref = LagrangeArm(erd_urdf(urdf))
    g = robot.geometry
    q, _, _ = random_states(50, seed=61)
    world = np.array([ref.point(s, link, offset) for s in q])
    np.testing.assert_allclose(robot.forward_kinematics(q),
                               np.stack([world @ g.e1, world @ g.e2], axis=1), atol=1e-12)
    # The out-of-plane coordinate is constant: the arm is planar.
    assert np.ptp(world @ g.normal) < 1e-12


def test_other_arms_geometry(twodof, pendulum):
    g = twodof.geometry
    assert (g.l1, g.l2) == (pytest.approx(0.089), pytest.approx(0.122))
    np.testing.assert_allclose(g.normal, [0, 0, 1], atol=1e-12)
    assert twodof.joint_names == ["J1", "J2"] and twodof.tip_name == "Tip"
    p = pendulum.geometry
    np.testing.assert_allclose(p.normal, [1, 0, 0], atol=1e-12)  # a vertical plane (y, z)
    np.testing.assert_allclose([p.e1, p.e2], [[0, 1, 0], [0, 0, 1]], atol=1e-12)
    assert (p.l1, p.l2) == (pytest.approx(0.1), pytest.approx(0.2))
    assert p.offset1 == pytest.approx(np.pi / 2)  # link 1 points up at zero configuration
    assert pendulum.tip_offset == [0.0, 0.0, 0.2]


def test_double_pendulum_without_tip_offset_is_degenerate():
    with pytest.raises(NotPlanarError, match="tip_offset"):
        RobotModel(erd_urdf("double_pendulum.urdf"))


def test_double_pendulum_zero_limits_are_absent_with_warning(pendulum):
    with pytest.warns(RobopathWarning, match="unusable URDF limits") as record:
        limits = pendulum.urdf_limits()
    assert limits == {"position": [None, None], "velocity": [None, None],
                      "torque": [None, None]}
    messages = " ".join(str(w.message) for w in record)
    assert "joint1" in messages and "joint2" in messages and "treated as absent" in messages


def test_twodof_limits_are_read(twodof):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        limits = twodof.urdf_limits()
    assert limits == {"position": [(-3.14, 3.14)] * 2, "velocity": [(-1.0, 1.0)] * 2,
                      "torque": [(-30.0, 30.0)] * 2}


# --------------------------------------------------------------------------------------------
# 7. Errors: type and message

def test_missing_file(tmp_path):
    missing = tmp_path / "no_such_robot.urdf"
    with pytest.raises(URDFError, match="not found") as info:
        RobotModel(missing)
    assert str(missing) in str(info.value)
    assert info.value.file == str(missing)
    assert isinstance(info.value, RobotModelError) and isinstance(info.value, InputError)


def test_malformed_xml(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<robot name="x"><link name="a"></robot')
    with pytest.raises(URDFError, match="malformed") as info:
        RobotModel(path)
    assert str(path) in str(info.value)


def test_malformed_xml_text():
    with pytest.raises(URDFError, match="malformed") as info:
        RobotModel("from_dat.urdf", urdf_xml="<robot><link")
    assert "from_dat.urdf" in str(info.value)


def test_valid_xml_but_not_urdf(tmp_path):
    path = tmp_path / "drawing.urdf"
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg"><g/></svg>')
    with pytest.raises(URDFError, match="not a URDF file") as info:
        RobotModel(path)
    assert str(path) in str(info.value) and "svg" in str(info.value)


def test_robot_root_that_pinocchio_rejects(tmp_path):
    path = tmp_path / "empty.urdf"
    path.write_text('<robot name="empty"/>')
    with pytest.raises(URDFError, match="Pinocchio cannot read") as info:
        RobotModel(path)
    assert str(path) in str(info.value)


def test_urdf_without_two_movable_joints(tmp_path):
    path = tmp_path / "one_link.urdf"
    path.write_text('<robot name="one"><link name="a"/></robot>')
    with pytest.raises(JointNameError, match="0 movable joint"):
        RobotModel(path)


def test_unknown_joint_name():
    # Pinocchio's getJointId returns njoints for an unknown name; the model must not use it.
    with pytest.raises(JointNameError, match="no joint named 'elbow'") as info:
        RobotModel(SCARA_URDF, joints=["joint1", "elbow"])
    assert info.value.value == "elbow" and "joint1, joint2, joint3, joint4" in str(info.value)


def test_non_movable_joint_name():
    with pytest.raises(JointNameError, match="'universe' is not movable"):
        RobotModel(SCARA_URDF, joints=["universe", "joint2"])


@pytest.mark.parametrize("joints, exc, match", [
    (["joint1"], NotPlanarError, "at least two planned joints"),
    (["joint1", "joint1"], JointNameError, "twice"),
    (["joint2", "joint1"], JointNameError, "root to tip"),
])
def test_bad_joint_lists(joints, exc, match):
    with pytest.raises(exc, match=match):
        RobotModel(SCARA_URDF, joints=joints)


def test_unknown_tip_frame():
    with pytest.raises(FrameNameError, match="no frame named 'hand'") as info:
        RobotModel(SCARA_URDF, tip="hand")
    assert "tool" in str(info.value) and info.value.value == "hand"


def test_non_planar_urdf(tmp_path):
    path = tmp_path / "non_planar.urdf"
    path.write_text(two_link_urdf(axis2="1 0 0"))
    with pytest.raises(NotPlanarError, match="not parallel") as info:
        RobotModel(path)
    assert "['j1', 'j2']" in str(info.value) and str(path) in str(info.value)


def test_prismatic_planned_joint():
    with pytest.raises(NotPlanarError, match="'joint3' \\(prismatic\\) slides out of the plane"):
        RobotModel(SCARA_URDF, joints=["joint1", "joint3"])


def test_prismatic_joint_in_a_two_joint_urdf(tmp_path):
    path = tmp_path / "prismatic.urdf"
    path.write_text(two_link_urdf(type2="prismatic"))
    with pytest.raises(NotPlanarError, match="'j2' \\(prismatic\\) slides out of the plane"):
        RobotModel(path)


@pytest.mark.parametrize("locked, match", [
    ({"joint9": 0.1}, "no movable joint named 'joint9'"),
    ({"tool_joint": 0.0}, "no movable joint named 'tool_joint'"),
    ({"joint1": 0.1}, "'joint1' is a planned joint"),
])
def test_bad_locked_joints(locked, match):
    with pytest.raises(JointNameError, match=match) as info:
        RobotModel(SCARA_URDF, locked=locked)
    assert "robot.locked" in str(info.value)


def test_locked_joint_value_is_used():
    # Locking joint 4 (a roll about z at the tip) or joint 3 (vertical slide) keeps the arm.
    robot = RobotModel(SCARA_URDF, locked={"joint3": -0.1, "joint4": 1.0})
    assert robot.locked == {"joint3": -0.1, "joint4": 1.0}
    assert (robot.geometry.l1, robot.geometry.l2) == (pytest.approx(0.5), pytest.approx(0.5))
    np.testing.assert_allclose(robot.forward_kinematics([0.3, 0.4]),
                               [0.5 * np.cos(0.3) + 0.5 * np.cos(0.7),
                                0.5 * np.sin(0.3) + 0.5 * np.sin(0.7)], atol=1e-12)


def test_unreachable_knot_names_its_index_and_coordinates(scara):
    with pytest.raises(UnreachableKnotError) as info:
        scara.inverse_kinematics([(0.5, 0.5), (1.2, -0.3), (0.3, 0.3)])
    err = info.value
    assert err.index == 2
    assert "knot 2" in str(err) and "(1.2000, -0.3000)" in str(err) and "out of reach" in str(err)
    assert err.value == (1.2, -0.3)
    assert isinstance(err, KinematicsError) and isinstance(err, InputError)


def test_singular_knot_fully_stretched(scara):
    with pytest.raises((SingularKnotError, UnreachableKnotError)) as info:
        scara.inverse_kinematics([(0.2, 0.5), (0.4, 0.1), (1.0, 0.0)])
    assert info.value.index == 3 and "knot 3" in str(info.value)
    assert isinstance(info.value, SingularKnotError)  # exactly at reach: c2 = 1 exactly
    assert "singular" in str(info.value) and "(1.0000, 0.0000)" in str(info.value)


def test_singular_knot_folded(scara):
    # l1 = l2: the base itself is reachable only with the arm folded (theta2 = 180 deg).
    with pytest.raises(SingularKnotError, match=r"knot 1 at \(0.0000, 0.0000\) m is singular") \
            as info:
        scara.inverse_kinematics([(0.0, 0.0)])
    assert info.value.index == 1


def test_ik_rejects_unknown_elbow(scara):
    with pytest.raises(ValueError, match="elbow"):
        scara.inverse_kinematics([(0.5, 0.5)], elbow="up")


def test_elbow_sign_that_no_solution_has_is_an_error(tmp_path):
    """With the tip offset sideways from link 2 (here by 16.7 deg), both IK solutions can have
    joint 2 of one sign: asking for the other is an error naming the knot, not a silent swap."""
    from robopath.exceptions import ElbowError

    robot = RobotModel(SCARA_URDF, tip_offset=[0.0, 0.15, 0.05])
    point = robot.forward_kinematics(np.radians([30.0, -10.0]))
    solutions = [robot.inverse_kinematics(point[None], elbow="negative")[0, 1]]
    assert np.degrees(solutions[0]) < 0
    with pytest.raises(ElbowError, match="no solution has joint 'joint2' positive") as info:
        robot.inverse_kinematics(point[None], elbow="positive")
    assert info.value.index == 1
