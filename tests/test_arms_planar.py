"""Planar arms beyond the thesis's SCARA: 3R (horizontal and vertical), RP, vertical 2R.

Every reference value is computed here, independently of robopath and Pinocchio:

- forward kinematics of a planar chain in closed form (sums of link vectors);
- the joint torques of a planar 3R chain and of an RP arm from Lagrangians written out in closed
  form (mass matrix, Christoffel symbols of its analytic derivatives, gravity from the potential);
- Bezier curves and their derivatives by the Bernstein sum;
- the redundancy rule of ``orientation = "free"`` by the 3R self-motion, parametrised here by the
  tip angle with a closed-form 2R solution of the wrist point.

The URDFs are written here: links along their x axes, joints about z (a horizontal arm, gravity
normal to the plane) or about +y (a vertical arm in the world x-z plane, gravity -z in the plane).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from robopath.config import config_from_dict
from robopath.exceptions import ConfigError, NotPlanarError
from robopath.planner import build_problem, plan
from robopath.robot import RobotModel
from robopath.robot.ik import LIMIT_WEIGHT

G = 9.81  # Pinocchio's default gravity magnitude [m/s^2], along world -z

# 3R link parameters [m, kg, kg m^2]: lengths, COM distances along each link, masses, and the
# moment of inertia about the joint axis through the COM.
L3R = (0.5, 0.4, 0.2)
LC3R = (0.25, 0.18, 0.08)
M3R = (4.0, 2.5, 1.2)
I3R = (0.09, 0.035, 0.006)
NAMES3 = ["j1", "j2", "j3"]

# The vertical arms' first joint sits at this world point [m] (its y is off the plane's origin).
BASE_VERTICAL = (0.0, 0.1, 0.3)

# RP arm: joint 2 (prismatic, along link a's x) sits D0P from joint 1, the tip DTIP beyond it.
RP_D0P, RP_DTIP = 0.3, 0.2
RP_LC1, RP_M1, RP_I1 = 0.15, 3.0, 0.05      # link a: COM along x, mass, axis inertia
RP_CB, RP_M2, RP_I2 = 0.05, 1.5, 0.02       # link b: COM along x (in its frame), mass, inertia

# A Bezier path in reach of the 3R arm [m] (plane coordinates).
PATH3 = [(0.75, 0.10), (0.55, 0.45), (0.15, 0.70), (-0.25, 0.60)]
# The same path for the vertical arm, whose joint 1 is at (x, z) = (0, 0.3) [m].
PATH3V = [(x + BASE_VERTICAL[0], z + BASE_VERTICAL[2]) for x, z in PATH3]


# --------------------------------------------------------------------------------------------
# URDF writers

def _inertial(lc, m, inertia):
    # The same moment about y and z, so the inertia about either joint axis is `inertia`.
    return (f'<inertial><origin xyz="{lc} 0 0"/><mass value="{m}"/>'
            f'<inertia ixx="0.001" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/>'
            '</inertial>')


_LIMIT = '<limit lower="-6.2" upper="6.2" velocity="10" effort="500"/>'


def three_link_urdf(axis="0 0 1", base="0 0 0", name="three_link"):
    l1, l2, l3 = L3R
    links = [_inertial(lc, m, i) for lc, m, i in zip(LC3R, M3R, I3R)]
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="{base}"/><axis xyz="{axis}"/>{_LIMIT}</joint>
  <link name="l1">{links[0]}</link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="{l1} 0 0"/><axis xyz="{axis}"/>{_LIMIT}</joint>
  <link name="l2">{links[1]}</link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="{l2} 0 0"/><axis xyz="{axis}"/>{_LIMIT}</joint>
  <link name="l3">{links[2]}</link>
  <joint name="tip_joint" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="{l3} 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


def rp_urdf(axis="0 0 1", base="0 0 0", name="rp_arm"):
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="turn" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="{base}"/><axis xyz="{axis}"/>{_LIMIT}</joint>
  <link name="a">{_inertial(RP_LC1, RP_M1, RP_I1)}</link>
  <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="{RP_D0P} 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.25" upper="0.6" velocity="1" effort="200"/></joint>
  <link name="b">{_inertial(RP_CB, RP_M2, RP_I2)}</link>
  <joint name="tip_joint" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="{RP_DTIP} 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


def two_link_vertical_urdf(name="vertical_2r"):
    return f"""<?xml version="1.0"?>
<robot name="{name}">
  <link name="base"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="{' '.join(map(str, BASE_VERTICAL))}"/><axis xyz="0 1 0"/>{_LIMIT}</joint>
  <link name="a">{_inertial(0.25, 3.0, 0.06)}</link>
  <joint name="elbow" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/>{_LIMIT}</joint>
  <link name="b">{_inertial(0.2, 2.0, 0.03)}</link>
  <joint name="tip_joint" type="fixed"><parent link="b"/><child link="tip"/>
    <origin xyz="0.4 0 0"/></joint>
  <link name="tip"/>
</robot>
"""


@pytest.fixture(scope="module")
def urdfs(tmp_path_factory):
    d = tmp_path_factory.mktemp("planar_arms")
    base_v = " ".join(map(str, BASE_VERTICAL))
    files = {
        "3r_h": three_link_urdf(),
        "3r_v": three_link_urdf(axis="0 1 0", base=base_v, name="three_link_vertical"),
        "rp_h": rp_urdf(),
        "rp_v": rp_urdf(axis="0 1 0", base=base_v, name="rp_vertical"),
        "2r_v": two_link_vertical_urdf(),
    }
    out = {}
    for key, text in files.items():
        path = d / f"{key}.urdf"
        path.write_text(text)
        out[key] = path
    return out


# --------------------------------------------------------------------------------------------
# Independent references

def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def bernstein(n, i, u):
    u = np.asarray(u, dtype=float)
    return math.comb(n, i) * u ** i * (1 - u) ** (n - i)


def bezier(points, u):
    """Bezier point at parameters u by the Bernstein sum, (k, d)."""
    P = np.asarray(points, dtype=float)
    n = len(P) - 1
    return sum(bernstein(n, i, u)[:, None] * P[i] for i in range(n + 1))


def bezier_derivative(points, u):
    """dP/du = n sum_i (P_{i+1} - P_i) B_{i,n-1}(u), (k, d)."""
    P = np.asarray(points, dtype=float)
    n = len(P) - 1
    return n * sum(bernstein(n - 1, i, u)[:, None] * (P[i + 1] - P[i]) for i in range(n))


class Planar3R:
    """Closed-form kinematics and Lagrangian dynamics of a planar 3R chain.

    ``sign`` is the joints' turning sense in the plane coordinates (+1 counter-clockwise);
    the in-plane absolute link angles are ``phi_i = sign (q1 + ... + qi)``. ``g_plane`` is
    gravity's in-plane components [m/s^2]; ``origin`` joint 1's plane position [m].
    """

    def __init__(self, sign=1.0, g_plane=(0.0, 0.0), origin=(0.0, 0.0)):
        self.s = float(sign)
        self.g = np.asarray(g_plane, dtype=float)
        self.origin = np.asarray(origin, dtype=float)

    def angles(self, q):
        q = np.atleast_2d(q)
        return self.s * np.cumsum(q, axis=1)

    def fk(self, q):
        phi = self.angles(q)
        x = self.origin[0] + sum(l * np.cos(phi[:, i]) for i, l in enumerate(L3R))
        y = self.origin[1] + sum(l * np.sin(phi[:, i]) for i, l in enumerate(L3R))
        return np.stack([x, y], axis=1)

    def orientation(self, q):
        return self.angles(q)[:, 2]

    @staticmethod
    def mass_matrix_and_derivatives(q):
        """M(q) (3, 3) and dM/dq_k (3, 3, 3) [k, i, j] for one configuration, closed form."""
        l1, l2, _ = L3R
        lc1, lc2, lc3 = LC3R
        m1, m2, m3 = M3R
        i1, i2, i3 = I3R
        _, q2, q3 = q
        c2, c3, c23 = np.cos(q2), np.cos(q3), np.cos(q2 + q3)
        s2, s3, s23 = np.sin(q2), np.sin(q3), np.sin(q2 + q3)
        a = m2 * l1 * lc2 + m3 * l1 * l2
        b = m3 * l1 * lc3
        d = m3 * l2 * lc3
        M = np.empty((3, 3))
        M[0, 0] = (i1 + i2 + i3 + m1 * lc1**2 + m2 * (l1**2 + lc2**2)
                   + m3 * (l1**2 + l2**2 + lc3**2) + 2 * a * c2 + 2 * b * c23 + 2 * d * c3)
        M[0, 1] = i2 + i3 + m2 * lc2**2 + m3 * (l2**2 + lc3**2) + a * c2 + b * c23 + 2 * d * c3
        M[0, 2] = i3 + m3 * lc3**2 + b * c23 + d * c3
        M[1, 1] = i2 + i3 + m2 * lc2**2 + m3 * (l2**2 + lc3**2) + 2 * d * c3
        M[1, 2] = i3 + m3 * lc3**2 + d * c3
        M[2, 2] = i3 + m3 * lc3**2
        M[1, 0], M[2, 0], M[2, 1] = M[0, 1], M[0, 2], M[1, 2]
        dM = np.zeros((3, 3, 3))
        # d/dq2
        dM[1, 0, 0] = -2 * a * s2 - 2 * b * s23
        dM[1, 0, 1] = dM[1, 1, 0] = -a * s2 - b * s23
        dM[1, 0, 2] = dM[1, 2, 0] = -b * s23
        # d/dq3
        dM[2, 0, 0] = -2 * b * s23 - 2 * d * s3
        dM[2, 0, 1] = dM[2, 1, 0] = -b * s23 - 2 * d * s3
        dM[2, 0, 2] = dM[2, 2, 0] = -b * s23 - d * s3
        dM[2, 1, 1] = -2 * d * s3
        dM[2, 1, 2] = dM[2, 2, 1] = -d * s3
        return M, dM

    def gravity(self, q):
        """dV/dq with V = -sum_i m_i g . p_ci (closed form)."""
        phi = self.angles(q)[0]
        dirs = np.stack([-np.sin(phi), np.cos(phi)], axis=1)  # d u(phi_j) / d phi_j
        out = np.zeros(3)
        for k in range(3):
            for i in range(k, 3):
                # d p_ci / d q_k = sign (sum_{j=k}^{i-1} l_j u'(phi_j) + lc_i u'(phi_i))
                dp = sum(L3R[j] * dirs[j] for j in range(k, i)) + LC3R[i] * dirs[i]
                out[k] -= M3R[i] * (self.g @ (self.s * dp))
        return out

    def torques(self, q, qd, qdd):
        q, qd, qdd = (np.atleast_2d(x) for x in (q, qd, qdd))
        out = np.empty_like(q)
        for n in range(len(q)):
            M, dM = self.mass_matrix_and_derivatives(q[n])
            # Christoffel symbols of the first kind: c_k = sum_ij G_kij qd_i qd_j,
            # G_kij = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k).
            gam = 0.5 * (np.einsum("ikj->kij", dM) + np.einsum("jki->kij", dM) - dM)
            cor = np.einsum("kij,i,j->k", gam, qd[n], qd[n])
            out[n] = M @ qdd[n] + cor + self.gravity(q[n])
        return out

    def elbow_solutions(self, wrist):
        """The 2R solutions (q1, q2) putting joint 3 at plane point ``wrist``, q2 > 0 first."""
        l1, l2, _ = L3R
        dx, dy = np.asarray(wrist, dtype=float) - self.origin
        c = (dx * dx + dy * dy - l1 * l1 - l2 * l2) / (2 * l1 * l2)
        out = []
        for s2 in (math.sqrt(1 - c * c), -math.sqrt(1 - c * c)):
            a2 = math.atan2(s2, c)                       # in-plane elbow angle
            a1 = math.atan2(dy, dx) - math.atan2(l2 * s2, l1 + l2 * c)
            out.append(np.array([self.s * a1, self.s * a2]))
        return out

    def self_motion(self, p, psi, branch=0):
        """The joint vector with the tip at ``p`` and tip angle ``psi`` (the 3R self-motion)."""
        wrist = np.asarray(p, dtype=float) - L3R[2] * np.array([np.cos(psi), np.sin(psi)])
        q12 = self.elbow_solutions(wrist)[branch]
        q3 = self.s * psi - q12[0] - q12[1]
        return np.array([q12[0], q12[1], q3])


def rp_reference(q, qd, qdd, g_plane_fn=None):
    """Lagrangian torques of the RP arm: tau_1 [N m] on the revolute, f_2 [N] on the slide.

    With rho = d0p + s + cb the distance from joint 1 to link b's COM:
    T = 1/2 (I1 + m1 lc1^2 + I2 + m2 rho^2) th'^2 + 1/2 m2 s'^2, so
    tau_1 = (I1 + m1 lc1^2 + I2 + m2 rho^2) th'' + 2 m2 rho s' th' + G_1,
    f_2 = m2 (s'' - rho th'^2) + G_2.
    """
    th, s = q[:, 0], q[:, 1]
    thd, sd = qd[:, 0], qd[:, 1]
    thdd, sdd = qdd[:, 0], qdd[:, 1]
    rho = RP_D0P + s + RP_CB
    tau1 = (RP_I1 + RP_M1 * RP_LC1**2 + RP_I2 + RP_M2 * rho**2) * thdd + 2 * RP_M2 * rho * sd * thd
    f2 = RP_M2 * (sdd - rho * thd**2)
    if g_plane_fn is not None:
        g1, g2 = g_plane_fn(th, rho)
        tau1, f2 = tau1 + g1, f2 + g2
    return np.stack([tau1, f2], axis=1)


def random_states(n, n_joints, seed, prismatic=()):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, (n, n_joints))
    for k in prismatic:
        q[:, k] = rng.uniform(-0.2, 0.5, n)
    qd = rng.uniform(-3.0, 3.0, (n, n_joints))
    qdd = rng.uniform(-8.0, 8.0, (n, n_joints))
    return q, qd, qdd


def config_3r(urdf, orientation=None, vertical=False, limits=None, samples=9, points=None,
              curve="bezier"):
    robot = {"urdf": str(urdf), "joints": list(NAMES3)}
    if points is None:
        points = PATH3V if vertical else PATH3
    if vertical:
        robot["plane"] = "xz"
    path = {"curve": curve, "points": [list(p) for p in points], "samples": samples}
    if orientation is not None:
        path["orientation"] = orientation
    data = {"robot": robot, "path": path, "optimizer": {"method": "slsqp", "initial": 2.0}}
    if limits is not None:
        data["limits"] = limits
    return config_from_dict(data)


LOOSE_3R = {"velocity": [[-120, 120]] * 3, "acceleration": [[-400, 400]] * 3,
            "jerk": [[-3000, 3000]] * 3, "torque": [[-200, 200]] * 3}


@pytest.fixture(scope="module")
def arm3h(urdfs):
    return RobotModel(urdfs["3r_h"], joints=NAMES3)


@pytest.fixture(scope="module")
def arm3v(urdfs):
    return RobotModel(urdfs["3r_v"], joints=NAMES3, plane="xz")


@pytest.fixture(scope="module")
def ref3v():
    # Joints about +y in the x-z plane: e1 x e2 = x x z = -y, so they turn clockwise (sign -1);
    # gravity (0, 0, -9.81) has plane components (0, -9.81).
    return Planar3R(sign=-1.0, g_plane=(0.0, -G), origin=(BASE_VERTICAL[0], BASE_VERTICAL[2]))


# --------------------------------------------------------------------------------------------
# 1. The 3R arm with a tip orientation

def test_3r_geometry_and_closed_form_fk(arm3h, arm3v, ref3v):
    assert arm3h.n_joints == 3 and arm3h.joint_names == NAMES3
    assert arm3h.joint_kinds == ["revolute"] * 3 and arm3h.joint_units == ["deg"] * 3
    assert arm3h.geometry.labels == ("x", "y") and arm3h.geometry.signs == (1.0, 1.0, 1.0)
    assert arm3v.geometry.labels == ("x", "z") and arm3v.geometry.signs == (-1.0, -1.0, -1.0)
    np.testing.assert_allclose(arm3v.geometry.origin, [BASE_VERTICAL[0], BASE_VERTICAL[2]],
                               atol=1e-12)
    q, _, _ = random_states(12, 3, seed=1)
    ref_h = Planar3R()
    np.testing.assert_allclose(arm3h.forward_kinematics(q), ref_h.fk(q), atol=1e-12)
    np.testing.assert_allclose(wrap(arm3h.orientation(q) - ref_h.orientation(q)), 0, atol=1e-12)
    np.testing.assert_allclose(arm3v.forward_kinematics(q), ref3v.fk(q), atol=1e-12)
    np.testing.assert_allclose(wrap(arm3v.orientation(q) - ref3v.orientation(q)), 0, atol=1e-12)
    # The world tip: y stays at the base's y, x and z are the plane coordinates.
    world = arm3v.tip_world(q)
    np.testing.assert_allclose(world[:, [0, 2]], ref3v.fk(q), atol=1e-12)
    np.testing.assert_allclose(world[:, 1], BASE_VERTICAL[1], atol=1e-12)


@pytest.mark.parametrize("vertical", [False, True], ids=["horizontal", "vertical"])
@pytest.mark.parametrize("orientation", [35.0, "tangent", [10.0, 60.0, 120.0, 150.0]],
                         ids=["constant", "tangent", "per-point"])
def test_3r_knots_meet_position_and_orientation(urdfs, vertical, orientation):
    urdf = urdfs["3r_v" if vertical else "3r_h"]
    problem = build_problem(config_3r(urdf, orientation=orientation, vertical=vertical))
    robot = problem.robot
    u = np.linspace(0.0, 1.0, 9)
    ctrl = PATH3V if vertical else PATH3
    knots = bezier(ctrl, u)
    np.testing.assert_allclose(problem.cartesian_knots, knots, atol=1e-12)
    if orientation == "tangent":
        d = bezier_derivative(ctrl, u)
        expected = np.arctan2(d[:, 1], d[:, 0])
    elif isinstance(orientation, list):
        # The angles ride along as a third Bezier coordinate: the Bernstein blend of the angles.
        angles = np.radians(orientation)
        expected = sum(bernstein(3, i, u) * angles[i] for i in range(4))
    else:
        expected = np.full(9, np.radians(orientation))
    assert problem.orientation_knots is not None
    np.testing.assert_allclose(wrap(problem.orientation_knots - expected), 0, atol=1e-12)
    q = problem.joint_knots
    assert q.shape == (9, 3)
    np.testing.assert_allclose(robot.forward_kinematics(q), knots, atol=1e-9, rtol=0)
    np.testing.assert_allclose(wrap(robot.orientation(q) - expected), 0, atol=1e-9, rtol=0)
    # The same against this file's closed-form chain (independent of Pinocchio).
    ref = Planar3R(sign=-1.0, origin=(BASE_VERTICAL[0], BASE_VERTICAL[2])) if vertical \
        else Planar3R()
    np.testing.assert_allclose(ref.fk(q), knots, atol=1e-9, rtol=0)
    np.testing.assert_allclose(wrap(ref.orientation(q) - expected), 0, atol=1e-9, rtol=0)
    if vertical:
        world = robot.tip_world(q)
        np.testing.assert_allclose(world[:, 0], knots[:, 0], atol=1e-9, rtol=0)
        np.testing.assert_allclose(world[:, 2], knots[:, 1], atol=1e-9, rtol=0)


def test_3r_model_ik_with_orientation_on_the_negative_elbow(arm3h):
    u = np.linspace(0.0, 1.0, 7)
    knots = bezier(PATH3, u)
    phi = np.radians(np.linspace(20.0, 140.0, 7))
    for elbow, sign in (("positive", 1.0), ("negative", -1.0)):
        q = arm3h.inverse_kinematics(knots, elbow=elbow, orientation=phi)
        assert sign * q[0, 1] > 0
        np.testing.assert_allclose(Planar3R().fk(q), knots, atol=1e-9, rtol=0)
        np.testing.assert_allclose(wrap(Planar3R().orientation(q) - phi), 0, atol=1e-9)


@pytest.mark.parametrize("gravity", ["default", "off"])
def test_3r_vertical_torques_equal_the_lagrangian(urdfs, gravity, ref3v):
    if gravity == "off":
        robot = RobotModel(urdfs["3r_v"], joints=NAMES3, plane="xz", gravity=[0.0, 0.0, 0.0])
        ref = Planar3R(sign=-1.0, g_plane=(0.0, 0.0))
    else:
        robot = RobotModel(urdfs["3r_v"], joints=NAMES3, plane="xz")
        ref = ref3v
    q, qd, qdd = random_states(40, 3, seed=7)
    np.testing.assert_allclose(robot.torques(q, qd, qdd), ref.torques(q, qd, qdd),
                               atol=1e-9, rtol=0)
    # Single state in, single row out.
    np.testing.assert_allclose(robot.torques(q[3], qd[3], qdd[3]), ref.torques(q[3], qd[3],
                                                                              qdd[3])[0],
                               atol=1e-9, rtol=0)


def test_3r_vertical_static_gravity_torques_closed_form(arm3v):
    """At rest the torques are the gravity moments; a spot check written out by hand."""
    q = np.array([0.3, -0.7, 1.1])
    a1, a12, a123 = q[0], q[0] + q[1], q.sum()
    # Rotation about +y by a: link x axis -> (cos a, 0, -sin a); height of the COMs below joint 1
    # is -(...) sin, so V = -g sum m_i (...) and dV/dq_k = -g sum_{i >= k} m_i d(...)/dq_k.
    l1, l2, _ = L3R
    lc1, lc2, lc3 = LC3R
    m1, m2, m3 = M3R
    t3 = -G * m3 * lc3 * np.cos(a123)
    t2 = -G * (m2 * lc2 * np.cos(a12) + m3 * (l2 * np.cos(a12) + lc3 * np.cos(a123)))
    t1 = -G * (m1 * lc1 * np.cos(a1) + m2 * (l1 * np.cos(a1) + lc2 * np.cos(a12))
               + m3 * (l1 * np.cos(a1) + l2 * np.cos(a12) + lc3 * np.cos(a123)))
    np.testing.assert_allclose(arm3v.torques(q, np.zeros(3), np.zeros(3)), [t1, t2, t3],
                               atol=1e-9, rtol=0)


def test_3r_horizontal_torques_equal_the_lagrangian_gravity_normal_to_plane(arm3h):
    q, qd, qdd = random_states(30, 3, seed=8)
    np.testing.assert_allclose(arm3h.torques(q, qd, qdd), Planar3R().torques(q, qd, qdd),
                               atol=1e-9, rtol=0)


def test_3r_tip_acceleration_equals_finite_differences(arm3v, ref3v):
    """The in-plane tip acceleration: d^2/dt^2 FK(q + qd t + qdd t^2 / 2) at t = 0."""
    q, qd, qdd = random_states(6, 3, seed=9)
    h = 1e-4
    got = arm3v.tip_acceleration(q, qd, qdd)
    for n in range(len(q)):
        traj = lambda t: ref3v.fk(q[n] + qd[n] * t + 0.5 * qdd[n] * t * t)[0]  # noqa: E731
        fd = (traj(h) - 2 * traj(0.0) + traj(-h)) / (h * h)
        np.testing.assert_allclose(got[n], fd, atol=1e-5, rtol=0)


def _peak(result, joint):
    v = result.evaluation.values["torque"]
    return max(abs(float(v.max[joint])), abs(float(v.min[joint])))


@pytest.fixture(scope="module")
def loose_plan_3r(urdfs):
    cfg = config_3r(urdfs["3r_v"], orientation="tangent", vertical=True, limits=LOOSE_3R,
                    samples=7)
    problem = build_problem(cfg)
    return problem, plan(problem, method="slsqp")


def test_3r_plan_is_feasible_and_names_its_joints(loose_plan_3r):
    problem, result = loose_plan_3r
    assert result.feasible, result.violations
    assert result.total_time > 0
    out = result.to_dict()
    assert out["feasible"] is True
    assert out["joint_names"] == NAMES3
    assert out["joint_units"] == ["deg", "deg", "deg"]
    np.testing.assert_allclose(out["joint_knots_deg"], np.degrees(problem.joint_knots),
                               atol=1e-9)
    if "orientation_knots_deg" in out:
        np.testing.assert_allclose(out["orientation_knots_deg"],
                                   np.degrees(problem.orientation_knots), atol=1e-9)
    # The re-check's torque extremes are those of the joint spline through this file's
    # Lagrangian (dense sampling; the evaluator's extremes are refined within 0.1 %).
    sp = result.spline
    t = np.linspace(0.0, sp.times[-1], 4001)
    qs, vs, accs = sp.state(t)
    ref = Planar3R(sign=-1.0, g_plane=(0.0, -G), origin=(BASE_VERTICAL[0], BASE_VERTICAL[2]))
    tau = ref.torques(qs, vs, accs)
    v = result.evaluation.values["torque"]
    scale = np.abs(tau).max(axis=0)
    np.testing.assert_allclose(v.max, tau.max(axis=0), atol=2e-3 * scale.max())
    np.testing.assert_allclose(v.min, tau.min(axis=0), atol=2e-3 * scale.max())
    # Every limit holds along the dense samples too.
    assert np.all(np.abs(vs) <= np.radians(120.0) * (1 + 1e-6))
    assert np.all(np.abs(accs) <= np.radians(400.0) * (1 + 1e-6))
    assert np.all(np.abs(tau) <= 200.0 * (1 + 1e-6))


def test_3r_tightened_joint_3_torque_limit_binds(urdfs):
    """On the horizontal arm (no gravity torque: every torque scales down with a slower plan),
    joint 3's torque limit set to 60 % of the loose plan's peak |tau3| becomes the active one."""
    loose_problem = build_problem(config_3r(urdfs["3r_h"], orientation="tangent",
                                            limits=LOOSE_3R, samples=7))
    loose = plan(loose_problem, method="slsqp")
    assert loose.feasible, loose.violations
    peak = _peak(loose, 2)
    assert peak > 0.05
    new = 0.6 * peak
    limits = dict(LOOSE_3R)
    limits["torque"] = [[-200, 200], [-200, 200], [-new, new]]
    problem = build_problem(config_3r(urdfs["3r_h"], orientation="tangent", limits=limits,
                                      samples=7))
    np.testing.assert_array_equal(problem.joint_knots, loose_problem.joint_knots)
    assert problem.limits.torque[2] == pytest.approx((-new, new))
    tight = plan(problem, method="slsqp")
    assert tight.feasible, tight.violations
    assert _peak(tight, 2) == pytest.approx(new, rel=0.01)
    assert _peak(tight, 2) <= new * (1 + 1e-6)
    assert tight.total_time > loose.total_time
    # The binding peak is real: the joint spline through this file's Lagrangian reaches it.
    sp = tight.spline
    t = np.linspace(0.0, sp.times[-1], 6001)
    tau = Planar3R().torques(*sp.state(t))
    assert np.abs(tau[:, 2]).max() == pytest.approx(new, rel=0.01)
    assert np.abs(tau[:, 2]).max() <= new * (1 + 1e-3)


# --------------------------------------------------------------------------------------------
# 2. The 3R arm with a free orientation (the redundancy rule)

def _null_direction(robot, q):
    J = robot.jacobian(q)  # (2, 3) in-plane position Jacobian
    n = np.cross(J[0], J[1])
    return n / np.linalg.norm(n), J


@pytest.mark.parametrize("orientation", [None, "free"], ids=["omitted", "free"])
def test_3r_free_orientation_is_deterministic_continuous_and_exact(urdfs, orientation):
    cfg = config_3r(urdfs["3r_h"], orientation=orientation)
    a = build_problem(cfg)
    b = build_problem(config_3r(urdfs["3r_h"], orientation=orientation))
    assert a.orientation_knots is None
    np.testing.assert_array_equal(a.joint_knots, b.joint_knots)
    q = a.joint_knots
    knots = bezier(PATH3, np.linspace(0, 1, 9))
    np.testing.assert_allclose(a.robot.forward_kinematics(q), knots, atol=1e-9, rtol=0)
    np.testing.assert_allclose(Planar3R().fk(q), knots, atol=1e-9, rtol=0)
    # Continuity: the knots are ~0.1-0.2 m apart; no joint jumps by more than 0.4 rad
    # (a branch switch or a 2 pi jump would be several radians), and the first knot is on the
    # positive elbow (config default "auto", the positive branch fits without limits).
    jumps = np.abs(np.diff(q, axis=0))
    assert jumps.max() < 0.4, jumps
    assert q[0, 1] > 0


def _rule_gradient(q, q_ref, mid, half):
    w = np.where(np.isfinite(half), LIMIT_WEIGHT / np.where(np.isfinite(half), half, 1.0) ** 2,
                 0.0)
    return (q - q_ref) + w * (q - mid)


def _rule_cost(q, q_ref, mid, half):
    w = np.where(np.isfinite(half), LIMIT_WEIGHT / np.where(np.isfinite(half), half, 1.0) ** 2,
                 0.0)
    return 0.5 * np.sum((q - q_ref) ** 2) + 0.5 * np.sum(w * (q - mid) ** 2)


@pytest.mark.parametrize("limits_deg", [None, [[-30, 150], [10, 170], [-160, 40]]],
                         ids=["no-limits", "position-limits"])
def test_3r_free_first_knot_minimises_the_documented_cost(urdfs, limits_deg):
    limits = None if limits_deg is None else {"position": limits_deg}
    problem = build_problem(config_3r(urdfs["3r_h"], orientation="free", limits=limits))
    robot = problem.robot
    q = problem.joint_knots
    if limits_deg is None:
        mid, half = np.zeros(3), np.full(3, np.inf)
    else:
        lim = np.radians(np.asarray(limits_deg, dtype=float))
        mid, half = lim.mean(axis=1), 0.5 * (lim[:, 1] - lim[:, 0])
        assert np.all(q >= lim[:, 0] - 1e-12) and np.all(q <= lim[:, 1] + 1e-12)
    # First order: the cost's gradient has no component along the self-motion (null space).
    n, J = _null_direction(robot, q[0])
    np.testing.assert_allclose(J @ n, 0, atol=1e-12)
    grad = _rule_gradient(q[0], mid, mid, half)
    assert abs(grad @ n) < 1e-7 * max(1.0, np.linalg.norm(grad))
    # Second order and globally on the elbow branch: along the self-motion (parametrised by the
    # tip angle psi, closed-form 2R for the wrist), the first knot is the cost's minimum.
    ref = Planar3R()
    p0 = problem.cartesian_knots[0]
    psi0 = float(ref.orientation(q[0])[0])
    np.testing.assert_allclose(wrap(ref.self_motion(p0, psi0) - q[0]), 0, atol=1e-9)
    c0 = _rule_cost(q[0], mid, mid, half)
    for dpsi in (-1e-3, 1e-3, -1e-2, 1e-2):
        qq = ref.self_motion(p0, psi0 + dpsi)
        qq = q[0] + wrap(qq - q[0])
        np.testing.assert_allclose(ref.fk(qq)[0], p0, atol=1e-12)
        assert _rule_cost(qq, mid, mid, half) > c0
    best = np.inf
    for psi in np.linspace(-np.pi, np.pi, 3601):
        try:
            qq = ref.self_motion(p0, psi)
        except ValueError:  # wrist out of reach
            continue
        qq = wrap(qq)
        if limits_deg is not None and not (np.all(qq >= lim[:, 0]) and np.all(qq <= lim[:, 1])):
            continue
        best = min(best, _rule_cost(qq, mid, mid, half))
    assert np.isfinite(best)
    assert c0 <= best + 1e-9


def test_3r_free_later_knots_minimise_motion_from_the_previous_knot(urdfs):
    """After the first knot the reference is the previous knot's solution (ik.py)."""
    problem = build_problem(config_3r(urdfs["3r_h"], orientation="free"))
    q = problem.joint_knots
    mid, half = np.zeros(3), np.full(3, np.inf)
    for i in range(1, len(q)):
        n, _ = _null_direction(problem.robot, q[i])
        grad = _rule_gradient(q[i], q[i - 1], mid, half)
        assert abs(grad @ n) < 1e-7, (i, grad @ n)


# --------------------------------------------------------------------------------------------
# 3. The RP arm (a revolute joint, then a prismatic joint along the link)

RP_PATH = [(0.45, -0.15), (0.62, 0.05), (0.55, 0.35), (0.40, 0.42)]


@pytest.fixture(scope="module")
def rp_h(urdfs):
    return RobotModel(urdfs["rp_h"], joints=["turn", "slide"])


def test_rp_kinds_units_and_geometry(rp_h):
    assert rp_h.joint_kinds == ["revolute", "prismatic"]
    assert rp_h.joint_units == ["deg", "m"]
    assert rp_h.geometry.labels == ("x", "y")
    assert rp_h.geometry.signs[1] == 0.0
    q = np.array([[0.4, 0.1], [-1.2, 0.35], [2.5, -0.2]])
    r = RP_D0P + RP_DTIP + q[:, 1]
    np.testing.assert_allclose(rp_h.forward_kinematics(q),
                               np.stack([r * np.cos(q[:, 0]), r * np.sin(q[:, 0])], 1),
                               atol=1e-12)


def test_rp_ik_of_knots_is_the_closed_form(rp_h):
    knots = bezier(RP_PATH, np.linspace(0, 1, 9))
    q = rp_h.inverse_kinematics(knots)
    # Closed form: theta = atan2(y, x), s = |p| - (d0p + dtip) (the branch nearest zero here).
    th = np.arctan2(knots[:, 1], knots[:, 0])
    s = np.hypot(knots[:, 0], knots[:, 1]) - (RP_D0P + RP_DTIP)
    np.testing.assert_allclose(wrap(q[:, 0] - th), 0, atol=1e-9)
    np.testing.assert_allclose(q[:, 1], s, atol=1e-9)
    r = RP_D0P + RP_DTIP + q[:, 1]
    np.testing.assert_allclose(np.stack([r * np.cos(q[:, 0]), r * np.sin(q[:, 0])], 1), knots,
                               atol=1e-9, rtol=0)
    np.testing.assert_allclose(rp_h.forward_kinematics(q), knots, atol=1e-9, rtol=0)


def test_rp_horizontal_torques_equal_the_lagrangian(rp_h):
    q, qd, qdd = random_states(40, 2, seed=11, prismatic=(1,))
    np.testing.assert_allclose(rp_h.torques(q, qd, qdd), rp_reference(q, qd, qdd),
                               atol=1e-9, rtol=0)


def test_rp_vertical_torques_equal_the_lagrangian(urdfs):
    robot = RobotModel(urdfs["rp_v"], joints=["turn", "slide"], plane="xz")
    assert robot.geometry.labels == ("x", "z")
    q, qd, qdd = random_states(40, 2, seed=12, prismatic=(1,))

    def grav(th, rho):
        # About +y, link x -> (cos th, 0, -sin th): COM heights -lc1 sin th and -rho sin th
        # (plus the base's), V = g (m1 z1 + m2 z2).
        return (-G * (RP_M1 * RP_LC1 + RP_M2 * rho) * np.cos(th), -G * RP_M2 * np.sin(th))

    np.testing.assert_allclose(robot.torques(q, qd, qdd), rp_reference(q, qd, qdd, grav),
                               atol=1e-9, rtol=0)
    # The tip in the x-z plane: x = r cos th, z = base_z - r sin th.
    r = RP_D0P + RP_DTIP + q[:, 1]
    np.testing.assert_allclose(robot.forward_kinematics(q),
                               np.stack([r * np.cos(q[:, 0]),
                                         BASE_VERTICAL[2] - r * np.sin(q[:, 0])], 1),
                               atol=1e-12)


def test_rp_config_with_prismatic_limits_in_metres_plans(urdfs):
    data = {
        "robot": {"urdf": str(urdfs["rp_h"]), "joints": ["turn", "slide"]},
        "path": {"curve": "bezier", "points": [list(p) for p in RP_PATH], "samples": 7},
        "limits": {"position": [[-90, 90], [-0.05, 0.30]],
                   "velocity": [[-90, 90], [-0.5, 0.5]],
                   "acceleration": [[-300, 300], [-2.0, 2.0]],
                   "torque": [[-60, 60], [-40, 40]]},
        "optimizer": {"method": "slsqp", "initial": 2.0},
    }
    problem = build_problem(config_from_dict(data))
    # Metres stay metres (not degrees to radians); degrees become radians.
    assert problem.limits.position[1] == pytest.approx((-0.05, 0.30))
    assert problem.limits.velocity[1] == pytest.approx((-0.5, 0.5))
    assert problem.limits.position[0] == pytest.approx((np.radians(-90), np.radians(90)))
    knots = bezier(RP_PATH, np.linspace(0, 1, 7))
    np.testing.assert_allclose(problem.joint_knots[:, 1],
                               np.hypot(knots[:, 0], knots[:, 1]) - RP_D0P - RP_DTIP, atol=1e-9)
    result = plan(problem, method="slsqp")
    assert result.feasible, result.violations
    out = result.to_dict()
    assert out["joint_names"] == ["turn", "slide"]
    assert out["joint_units"] == ["deg", "m"]
    table = out["constraints"]
    assert table["position"]["upper"] == pytest.approx([90.0, 0.30])
    assert table["velocity"]["upper"] == pytest.approx([90.0, 0.5])
    # The prismatic joint's velocity is reported in m/s: its peak is within the 0.5 m/s limit
    # and equals the spline's own (SI, no degree conversion).
    sp = result.spline
    t = np.linspace(0, sp.times[-1], 4001)
    _, v, _ = sp.state(t)
    assert table["velocity"]["max"][1] == pytest.approx(v[:, 1].max(), abs=1e-6)
    assert table["velocity"]["max"][0] == pytest.approx(np.degrees(v[:, 0].max()), abs=1e-4)
    assert np.all(np.abs(v[:, 1]) <= 0.5 * (1 + 1e-6))


# --------------------------------------------------------------------------------------------
# 4. The vertical 2R arm and its plane

VERTICAL_POINTS = np.array([(0.6, 0.5), (0.4, 0.9), (0.1, 1.0), (-0.3, 0.8), (0.5, -0.1)])


def test_vertical_2r_reaches_points_given_in_x_z(urdfs):
    robot = RobotModel(urdfs["2r_v"], plane="xz")
    g = robot.geometry
    assert g.labels == ("x", "z")
    np.testing.assert_allclose(g.e1, [1, 0, 0])
    np.testing.assert_allclose(g.e2, [0, 0, 1])
    np.testing.assert_allclose(abs(g.normal @ [0, 1, 0]), 1.0)
    for elbow in ("positive", "negative"):
        q = robot.inverse_kinematics(VERTICAL_POINTS, elbow=elbow)
        world = robot.tip_world(q)
        np.testing.assert_allclose(world[:, 0], VERTICAL_POINTS[:, 0], atol=1e-9, rtol=0)
        np.testing.assert_allclose(world[:, 2], VERTICAL_POINTS[:, 1], atol=1e-9, rtol=0)
        np.testing.assert_allclose(world[:, 1], BASE_VERTICAL[1], atol=1e-12)
        # Closed form: about +y, the in-plane angles are -q1 and -(q1 + q2).
        x = BASE_VERTICAL[0] + 0.5 * np.cos(q[:, 0]) + 0.4 * np.cos(q[:, 0] + q[:, 1])
        z = BASE_VERTICAL[2] - 0.5 * np.sin(q[:, 0]) - 0.4 * np.sin(q[:, 0] + q[:, 1])
        np.testing.assert_allclose(np.stack([x, z], 1), VERTICAL_POINTS, atol=1e-9, rtol=0)


def test_vertical_2r_default_plane_is_x_z(urdfs):
    robot = RobotModel(urdfs["2r_v"])
    assert robot.geometry.labels == ("x", "z")
    np.testing.assert_allclose(robot.geometry.e1, [1, 0, 0])
    np.testing.assert_allclose(robot.geometry.e2, [0, 0, 1])
    q = robot.inverse_kinematics(VERTICAL_POINTS)
    np.testing.assert_allclose(robot.tip_world(q)[:, [0, 2]], VERTICAL_POINTS, atol=1e-9,
                               rtol=0)


def test_vertical_2r_config_plane_x_z(urdfs):
    data = {"robot": {"urdf": str(urdfs["2r_v"]), "plane": "xz"},
            "path": {"curve": "knots", "points": VERTICAL_POINTS[:4].tolist()}}
    problem = build_problem(config_from_dict(data))
    np.testing.assert_allclose(problem.robot.tip_world(problem.joint_knots)[:, [0, 2]],
                               VERTICAL_POINTS[:4], atol=1e-9, rtol=0)


@pytest.mark.parametrize("plane", ["xy", "yz"])
def test_vertical_2r_wrong_plane_is_not_planar_error(urdfs, plane):
    with pytest.raises(NotPlanarError) as info:
        RobotModel(urdfs["2r_v"], plane=plane)
    assert plane in str(info.value)


# --------------------------------------------------------------------------------------------
# 5. Limit entries must have one pair per planned joint

@pytest.mark.parametrize("key", ["velocity", "torque", "position"])
def test_limit_count_mismatch_names_the_field_and_joints(urdfs, key):
    limits = {key: [[-100, 100], [-100, 100]]}
    with pytest.raises(ConfigError) as info:
        build_problem(config_3r(urdfs["3r_h"], orientation=30.0, limits=limits))
    msg = str(info.value)
    assert f"limits.{key}" in msg
    for name in NAMES3:
        assert name in msg
    assert "2" in msg and "3" in msg
