"""Arms beyond the thesis's SCARA, checked against computations written here.

- joint-space plans for 6- and 7-joint arms (example-robot-data's UR5 and Panda) with URDF
  velocity/torque limits plus jerk limits: every limit re-checked on a dense sampling of an
  independently built spline (scipy's clamped cubic spline), torques by Pinocchio's RNEA on a
  model built here, the tip's world position by Pinocchio FK here;
- mimic joints: closed-form FK with ``theta3 = m theta2 + c``, torques as the projection
  ``tau_j2 = tau2 + m tau3`` of a mimic-free model's RNEA, a locked directing joint locking its
  mimic, and the CLI's errors for a badly ordered mimic and a mimic joint in ``robot.joints``;
- the SCARA on an arc where joint 1 wraps past 180 deg: the knots must be the closed-form IK in
  the +-240 deg range (shifted by -360 deg from the wrapped value);
- the holding torque of a locked joint against a full-model RNEA;
- ``curve = "joints"`` planning every movable joint by default.
"""

from __future__ import annotations

import math
from importlib.metadata import distribution
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.interpolate import CubicSpline

from robopath.cli import main
from robopath.config import config_from_dict
from robopath.planner import build_problem, plan
from robopath.robot import RobotModel
from robopath.spline import JointSpline

ROOT = Path(__file__).resolve().parent.parent
SCARA_URDF = ROOT / "robopath" / "data" / "urdf" / "scara.urdf"
DEG = math.pi / 180.0


def erd(rel: str) -> Path:
    """A URDF of example-robot-data (its data live under cmeel.prefix/share)."""
    share = Path(distribution("example-robot-data").locate_file("cmeel.prefix/share"))
    path = share / "example-robot-data" / "robots" / rel
    assert path.is_file(), path
    return path


# ---------------------------------------------------------------------------- helpers


def clamped_spline(knots: np.ndarray, h: np.ndarray) -> CubicSpline:
    """The trajectory's spline rebuilt with scipy: cubic, C2, zero velocity at both ends."""
    times = np.concatenate([[0.0], np.cumsum(h)])
    return CubicSpline(times, knots, axis=0, bc_type="clamped")


def dense_times(h: np.ndarray, per_span: int) -> np.ndarray:
    times = np.concatenate([[0.0], np.cumsum(h)])
    return np.unique(np.concatenate([np.linspace(a, b, per_span) for a, b in
                                     zip(times[:-1], times[1:])]))


def span_midpoints(h: np.ndarray) -> np.ndarray:
    times = np.concatenate([[0.0], np.cumsum(h)])
    return 0.5 * (times[:-1] + times[1:])


def rnea_all(model: pin.Model, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Pinocchio RNEA, one call per sample, on a model built by the test."""
    data = model.createData()
    return np.array([pin.rnea(model, data, qi, vi, ai).copy() for qi, vi, ai in zip(q, v, a)])


def frame_position(model: pin.Model, q: np.ndarray, frame: str) -> np.ndarray:
    data = model.createData()
    fid = model.getFrameId(frame)
    out = []
    for qi in np.atleast_2d(q):
        pin.framesForwardKinematics(model, data, qi)
        out.append(data.oMf[fid].translation.copy())
    return np.array(out)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def write_toml(path: Path, data: dict) -> Path:
    """A tiny TOML writer for config dicts (tables of scalars, arrays and one-level tables)."""
    lines = []
    for section, table in data.items():
        lines.append(f"[{section}]")
        subtables = []
        for key, value in table.items():
            if isinstance(value, dict):
                subtables.append((key, value))
            else:
                lines.append(f"{key} = {toml_value(value)}")
        for key, value in subtables:
            lines.append(f"[{section}.{key}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in value.items()]
        lines.append("")
    path.write_text("\n".join(lines), encoding="utf-8")
    return path


def dense_limit_check(result, knots_rad: np.ndarray, model: pin.Model, q_full, limits_si: dict,
                      per_span: int = 200) -> dict[str, float]:
    """Check every limit on a dense sampling; return the largest |value| / limit per quantity.

    ``q_full(q, v, a)`` maps planned-joint samples to full-model (q, v, a) for the RNEA, and the
    planned joints' torques are taken from columns ``limits_si["torque_cols"]``.
    """
    h = np.asarray(result.intervals, dtype=float)
    cs = clamped_spline(knots_rad, h)
    t = dense_times(h, per_span)
    q, v, a = cs(t), cs(t, 1), cs(t, 2)
    jerk = cs(span_midpoints(h), 3)
    # The package's own spline is the same clamped cubic spline (eq. 3.26-3.30).
    own = JointSpline.fit(knots_rad, h)
    np.testing.assert_allclose(own(t), q, atol=1e-10)
    np.testing.assert_allclose(own(t, 1), v, atol=1e-9)
    np.testing.assert_allclose(result.spline(t), q, atol=1e-10)
    # Clamped: at rest at both ends.
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-12)
    fq, fv, fa = q_full(q, v, a)
    tau = rnea_all(model, fq, fv, fa)[:, limits_si["torque_cols"]]
    ratios = {}
    for name, values in (("position", q), ("velocity", v), ("jerk", jerk), ("torque", tau)):
        lo = np.array([b[0] for b in limits_si[name]])
        up = np.array([b[1] for b in limits_si[name]])
        scale = np.maximum(np.abs(lo), np.abs(up))
        # Hold every limit (exact extremes for velocity and jerk; torque within 1e-6 of the
        # limit's magnitude for the sampling between the package's samples).
        tol = (1e-6 if name == "torque" else 1e-9) * scale
        assert np.all(values <= up + tol), (name, values.max(axis=0), up)
        assert np.all(values >= lo - tol), (name, values.min(axis=0), lo)
        if name == "position":
            continue
        ratios[name] = float(np.max(np.maximum(values.max(axis=0) / up, values.min(axis=0) / lo)))
    # The result's reported extremes agree with the dense ones.
    table = result.to_dict()["constraints"]
    units = np.array([1.0 / DEG] * knots_rad.shape[1])
    np.testing.assert_allclose(np.array(table["velocity"]["max"]), v.max(axis=0) * units,
                               rtol=0, atol=1e-3 * np.abs(v).max() / DEG)
    np.testing.assert_allclose(np.array(table["velocity"]["min"]), v.min(axis=0) * units,
                               rtol=0, atol=1e-3 * np.abs(v).max() / DEG)
    np.testing.assert_allclose(np.array(table["jerk"]["max"]), jerk.max(axis=0) * units,
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.array(table["jerk"]["min"]), jerk.min(axis=0) * units,
                               rtol=1e-9, atol=1e-9)
    span = np.abs(tau).max()
    np.testing.assert_allclose(np.array(table["torque"]["max"]), tau.max(axis=0), rtol=0,
                               atol=1e-3 * span)
    np.testing.assert_allclose(np.array(table["torque"]["min"]), tau.min(axis=0), rtol=0,
                               atol=1e-3 * span)
    return ratios


# ---------------------------------------------------------------------------- 1. UR5, Panda

UR5_KNOTS_DEG = [
    [0, -90, 90, -90, -90, 0],
    [20, -80, 80, -80, -70, 20],
    [40, -70, 70, -100, -50, 40],
    [60, -60, 60, -110, -60, 20],
    [70, -75, 85, -95, -80, 0],
    [50, -95, 100, -80, -100, -20],
    [30, -105, 95, -70, -90, -10],
    [10, -100, 90, -85, -85, 0],
]
PANDA_JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
PANDA_KNOTS_DEG = [
    [0, -30, 0, -120, 0, 90, 45],
    [15, -20, 10, -110, 10, 100, 30],
    [30, -5, 20, -95, 25, 110, 10],
    [45, 10, 10, -80, 10, 120, -10],
    [35, 20, -5, -70, -10, 110, -30],
    [15, 5, -20, -85, -25, 95, -15],
    [0, -15, -10, -100, -10, 85, 10],
    [-10, -25, 0, -115, 0, 90, 30],
]


def _urdf_limits_si(path: Path, joints: list[str]) -> dict[str, list[tuple[float, float]]]:
    """Position, velocity and effort limits read from the URDF's XML here."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    by_name = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    out = {"position": [], "velocity": [], "torque": []}
    for name in joints:
        lim = by_name[name]
        out["position"].append((float(lim.get("lower")), float(lim.get("upper"))))
        out["velocity"].append((-float(lim.get("velocity")), float(lim.get("velocity"))))
        out["torque"].append((-float(lim.get("effort")), float(lim.get("effort"))))
    return out


@pytest.mark.parametrize("arm", ["ur5", "panda"])
def test_joint_space_plan_holds_urdf_and_jerk_limits(arm):
    if arm == "ur5":
        urdf = erd("ur_description/urdf/ur5_robot.urdf")
        knots_deg, robot_cfg, tip = UR5_KNOTS_DEG, {}, "tool0"
        joints = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                  "wrist_2_joint", "wrist_3_joint"]
        jerk = [300.0] * 6       # the jerk limits bind
    else:
        urdf = erd("panda_description/urdf/panda.urdf")
        knots_deg, tip = PANDA_KNOTS_DEG, "panda_hand_tcp"
        robot_cfg = {"joints": PANDA_JOINTS, "tip": tip}
        joints = PANDA_JOINTS
        # Loose jerk limits: the torque of panda_joint2 (87 N m) and the velocities bind.
        jerk = [20000.0] * 7
    n = len(joints)
    assert np.shape(knots_deg) == (8, n)
    cfg = {"robot": {"urdf": str(urdf), **robot_cfg},
           "path": {"curve": "joints", "points": knots_deg},
           "limits": {"jerk": [[-j, j] for j in jerk], "from_urdf": True},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    problem = build_problem(config_from_dict(cfg))
    robot = problem.robot
    assert robot.joint_names == joints
    assert robot.tip_name == tip
    assert not robot.planar
    result = plan(problem, method="slsqp")
    assert result.feasible, result.violations
    knots_rad = np.radians(np.asarray(knots_deg, dtype=float))
    np.testing.assert_allclose(problem.joint_knots, knots_rad, atol=1e-15)

    # Independent model: Pinocchio straight from the URDF (no mimic handling; the Panda's
    # fingers sit at 0 with no motion, which is where robopath locks them).
    model = pin.buildModelFromUrdf(str(urdf))
    idx_q = [model.joints[model.getJointId(j)].idx_q for j in joints]
    idx_v = [model.joints[model.getJointId(j)].idx_v for j in joints]
    assert all(model.joints[model.getJointId(j)].nq == 1 for j in joints)

    def q_full(q, v, a):
        fq = np.zeros((len(q), model.nq))
        fv = np.zeros((len(q), model.nv))
        fa = np.zeros((len(q), model.nv))
        fq[:, idx_q], fv[:, idx_v], fa[:, idx_v] = q, v, a
        return fq, fv, fa

    lim = _urdf_limits_si(urdf, joints)
    lim["jerk"] = [(-j * DEG, j * DEG) for j in jerk]
    lim["torque_cols"] = idx_v
    ratios = dense_limit_check(result, knots_rad, model, q_full, lim)
    # Minimum time: some limit is reached (within the optimiser's tolerance), none exceeded.
    assert 0.995 <= max(ratios.values()) <= 1.0 + 1e-6, ratios
    # T is at least the eq. 4.17 bound computed here: each span at the joints' top speeds.
    vmax = np.array([b[1] for b in lim["velocity"]])
    h_min = (np.abs(np.diff(knots_rad, axis=0)) / vmax).max(axis=1)
    assert np.all(result.intervals >= h_min - 1e-12)

    d = result.to_dict()
    assert d["joint_names"] == joints
    assert d["joint_units"] == ["deg"] * n
    np.testing.assert_allclose(d["joint_knots_deg"], knots_deg, atol=1e-10)
    cart = np.asarray(d["cartesian_knots"], dtype=float)
    assert cart.shape == (8, 3)
    fq, _, _ = q_full(knots_rad, knots_rad, knots_rad)
    np.testing.assert_allclose(cart, frame_position(model, fq, tip), atol=1e-12)
    if arm == "panda":
        # The fingers are locked at 0 (finger 2 mimics finger 1 and is locked with it).
        assert robot.locked == {"panda_finger_joint1": 0.0}
        assert robot.locked_mimics == ["panda_finger_joint2"]
        assert set(d["locked_joints"]) == {"panda_finger_joint1"}
        assert d["locked_joints"]["panda_finger_joint1"]["position"] == 0.0
    else:
        assert robot.locked == {} and d["locked_joints"] == {}


# ---------------------------------------------------------------------------- 2. mimic joints

MIMIC_M, MIMIC_C = -0.5, 0.1
L1, L2, L3, L4 = 0.4, 0.3, 0.2, 0.15


def _link(name: str, length: float, mass: float) -> str:
    return (f'<link name="{name}"><inertial><origin xyz="{length / 2} 0 0"/>'
            f'<mass value="{mass}"/><inertia ixx="0.001" iyy="0.004" izz="0.005" ixy="0" '
            f'ixz="0" iyz="0"/></inertial></link>')


def _joint(name: str, parent: str, child: str, x: float, mimic: str | None = None) -> str:
    mim = "" if mimic is None else \
        f'<mimic joint="{mimic}" multiplier="{MIMIC_M}" offset="{MIMIC_C}"/>'
    return (f'<joint name="{name}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/>'
            f'<limit lower="-3" upper="3" velocity="2" effort="50"/>{mim}</joint>')


def mimic_urdf(tmp_path: Path, four: bool = False, directing_later: bool = False) -> Path:
    """j1, j2, j3 about z (j3 = -0.5 j2 + 0.1), tip 0.2 m beyond j3; ``four``: a j4 after j3.

    ``directing_later``: j2 mimics j3 instead (its directing joint comes later).
    """
    parts = ['<?xml version="1.0"?>', '<robot name="mimic_arm">', '<link name="base"/>',
             _joint("j1", "base", "l1", 0.0), _link("l1", L1, 2.0)]
    if directing_later:
        parts += [_joint("j2", "l1", "l2", L1, mimic="j3"), _link("l2", L2, 1.5),
                  _joint("j3", "l2", "l3", L2), _link("l3", L3, 1.0)]
    else:
        parts += [_joint("j2", "l1", "l2", L1), _link("l2", L2, 1.5),
                  _joint("j3", "l2", "l3", L2, mimic="j2"), _link("l3", L3, 1.0)]
    last = "l3"
    if four:
        parts += [_joint("j4", "l3", "l4", L3), _link("l4", L4, 0.5)]
        last = "l4"
        tip_x = L4
    else:
        tip_x = L3
    parts += [f'<joint name="tip_joint" type="fixed"><parent link="{last}"/>'
              f'<child link="tip"/><origin xyz="{tip_x} 0 0"/></joint>', '<link name="tip"/>',
              "</robot>"]
    name = "mimic4.urdf" if four else ("mimic_bad.urdf" if directing_later else "mimic3.urdf")
    path = tmp_path / name
    path.write_text("\n".join(parts), encoding="utf-8")
    return path


def mimic_fk(t1, t2, t4=None):
    """Closed-form tip of the mimic arm in the xy plane, theta3 = m theta2 + c."""
    t1, t2 = np.asarray(t1, dtype=float), np.asarray(t2, dtype=float)
    t3 = MIMIC_M * t2 + MIMIC_C
    a1, a2, a3 = t1, t1 + t2, t1 + t2 + t3
    x = L1 * np.cos(a1) + L2 * np.cos(a2)
    y = L1 * np.sin(a1) + L2 * np.sin(a2)
    if t4 is None:
        return np.stack([x + L3 * np.cos(a3), y + L3 * np.sin(a3)], axis=-1)
    a4 = a3 + np.asarray(t4, dtype=float)
    return np.stack([x + L3 * np.cos(a3) + L4 * np.cos(a4),
                     y + L3 * np.sin(a3) + L4 * np.sin(a4)], axis=-1)


GRAVITY_IN_PLANE = [0.0, -9.81, 0.0]
MIMIC_POINTS = [[0.75, 0.10], [0.65, 0.30], [0.50, 0.45], [0.30, 0.55], [0.10, 0.60],
                [-0.10, 0.55]]


def _free_model(path: Path) -> pin.Model:
    """The URDF without mimic handling: j3 is an independent joint here."""
    model = pin.buildModelFromUrdf(str(path))
    assert model.nv == (4 if "mimic4" in path.name else 3)
    model.gravity.linear = np.array(GRAVITY_IN_PLANE)
    return model


def projected_torques(model: pin.Model, q12, v12, a12):
    """[tau_j1, tau_j2 + m tau_j3] of the mimic-free model with j3's motion given explicitly."""
    q12, v12, a12 = (np.atleast_2d(x) for x in (q12, v12, a12))
    q = np.column_stack([q12, MIMIC_M * q12[:, 1] + MIMIC_C])
    v = np.column_stack([v12, MIMIC_M * v12[:, 1]])
    a = np.column_stack([a12, MIMIC_M * a12[:, 1]])
    tau = rnea_all(model, q, v, a)
    return np.column_stack([tau[:, 0], tau[:, 1] + MIMIC_M * tau[:, 2]])


def test_mimic_joint_kinematics_and_torques(tmp_path):
    path = mimic_urdf(tmp_path)
    cfg = {"robot": {"urdf": str(path), "plane": "xy", "gravity": GRAVITY_IN_PLANE},
           "path": {"curve": "knots", "points": MIMIC_POINTS},
           "limits": {"velocity": [[-90, 90], [-90, 90]], "jerk": [[-300, 300], [-300, 300]],
                      "torque": [[-19, 19], [-7, 7]]},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    problem = build_problem(config_from_dict(cfg))
    robot = problem.robot
    assert robot.joint_names == ["j1", "j2"]          # the mimic j3 is not movable by itself
    assert set(robot.followers) == {"j3"}
    m = robot.mimics["j3"]
    assert (m.directing, m.multiplier, m.offset) == ("j2", MIMIC_M, MIMIC_C)
    assert robot.locked == {} and robot.locked_mimics == []
    q = problem.joint_knots
    # The IK knots: the closed form (with theta3 = -0.5 theta2 + 0.1) puts the tip on them...
    np.testing.assert_allclose(mimic_fk(q[:, 0], q[:, 1]), MIMIC_POINTS, atol=1e-9)
    # ...and robopath's FK is that closed form.
    np.testing.assert_allclose(robot.forward_kinematics(q), mimic_fk(q[:, 0], q[:, 1]),
                               atol=1e-12)
    rng = np.random.default_rng(7)
    qr = rng.uniform(-2.5, 2.5, (20, 2))
    np.testing.assert_allclose(robot.forward_kinematics(qr), mimic_fk(qr[:, 0], qr[:, 1]),
                               atol=1e-12)
    # Torques: the projection of a mimic-free RNEA.
    free = _free_model(path)
    vr, ar = rng.uniform(-2, 2, (20, 2)), rng.uniform(-5, 5, (20, 2))
    expected = projected_torques(free, qr, vr, ar)
    assert np.abs(expected[:, 1]).max() > 0.5
    plain = rnea_all(free, np.column_stack([qr, MIMIC_M * qr[:, 1] + MIMIC_C]),
                     np.column_stack([vr, MIMIC_M * vr[:, 1]]),
                     np.column_stack([ar, MIMIC_M * ar[:, 1]]))
    assert np.abs(plain[:, 1] - expected[:, 1]).max() > 0.1   # the projection matters
    np.testing.assert_allclose(robot.torques(qr, vr, ar), expected, rtol=0, atol=1e-9)
    # Gravity alone (the plane holds gravity): the projection is not just tau2.
    g_only = projected_torques(free, qr, 0 * vr, 0 * ar)
    np.testing.assert_allclose(robot.torques(qr, 0 * vr, 0 * ar), g_only, atol=1e-9)

    result = plan(problem, method="slsqp")
    assert result.feasible, result.violations
    h = result.intervals
    cs = clamped_spline(q, h)
    t = dense_times(h, 200)
    tau = projected_torques(free, cs(t), cs(t, 1), cs(t, 2))
    assert np.all(np.abs(tau) <= np.array([19.0, 7.0]) * (1 + 1e-6)), np.abs(tau).max(axis=0)
    table = result.to_dict()["constraints"]["torque"]
    np.testing.assert_allclose(table["max"], tau.max(axis=0), atol=1e-3 * np.abs(tau).max())
    np.testing.assert_allclose(table["min"], tau.min(axis=0), atol=1e-3 * np.abs(tau).max())


def test_locked_directing_joint_locks_its_mimic(tmp_path):
    path = mimic_urdf(tmp_path, four=True)
    locked_deg = 40.0
    robot = RobotModel(path, joints=["j1", "j4"], locked={"j2": locked_deg},
                       locked_units="user", plane="xy", gravity=GRAVITY_IN_PLANE)
    assert robot.locked == pytest.approx({"j2": math.radians(locked_deg)}, abs=1e-15)
    assert robot.locked_mimics == ["j3"]
    assert robot.followers == {}
    assert robot.n_joints == 2
    rng = np.random.default_rng(11)
    q = rng.uniform(-2.5, 2.5, (15, 2))
    t2 = np.full(len(q), math.radians(locked_deg))
    expected = mimic_fk(q[:, 0], t2, q[:, 1])
    np.testing.assert_allclose(robot.forward_kinematics(q), expected, atol=1e-12)
    world = robot.tip_world(q)
    np.testing.assert_allclose(world[:, :2], expected, atol=1e-12)
    np.testing.assert_allclose(world[:, 2], 0.0, atol=1e-12)
    # Not the FK with j3 at 0 (the mimic's value matters): theta3 = -0.5 * 40 deg + 0.1 rad.
    assert np.abs(mimic_fk(q[:, 0], t2 * 0, q[:, 1]) - expected).max() > 1e-2
    # Planned torques and j2's holding torque from the mimic-free model (j3 = m j2 + c, at rest).
    free = _free_model(path)
    v, a = rng.uniform(-2, 2, (15, 2)), rng.uniform(-5, 5, (15, 2))
    fq = np.column_stack([q[:, 0], t2, MIMIC_M * t2 + MIMIC_C, q[:, 1]])
    fv = np.column_stack([v[:, 0], 0 * t2, 0 * t2, v[:, 1]])
    fa = np.column_stack([a[:, 0], 0 * t2, 0 * t2, a[:, 1]])
    tau = rnea_all(free, fq, fv, fa)
    np.testing.assert_allclose(robot.torques(q, v, a), tau[:, [0, 3]], atol=1e-9)
    assert np.abs(tau[:, 2]).max() > 0.1                      # j3's share is not negligible
    np.testing.assert_allclose(robot.locked_torques(q, v, a)[:, 0],
                               tau[:, 1] + MIMIC_M * tau[:, 2], atol=1e-9)


def _error_lines(err: str) -> list[str]:
    return [ln for ln in err.splitlines() if ln.startswith("robopath: error:")]


def test_cli_mimic_directing_later_is_an_input_error(tmp_path, capsys):
    path = mimic_urdf(tmp_path, directing_later=True)
    cfg = write_toml(tmp_path / "bad.toml", {
        "robot": {"urdf": str(path), "plane": "xy"},
        "path": {"curve": "knots", "points": MIMIC_POINTS},
        "limits": {"velocity": [[-90, 90], [-90, 90]]},
        "optimizer": {"method": "slsqp", "initial": 1.0}})
    code = main(["plan", str(cfg), "--quiet"])
    out, err = capsys.readouterr()
    assert code == 2
    lines = _error_lines(err)
    assert len(lines) == 1, err
    assert "'j2'" in lines[0] and "'j3'" in lines[0], lines[0]
    assert "Traceback" not in err + out


def test_cli_mimic_joint_in_robot_joints_is_an_input_error(tmp_path, capsys):
    path = mimic_urdf(tmp_path)
    cfg = write_toml(tmp_path / "mimic_planned.toml", {
        "robot": {"urdf": str(path), "joints": ["j1", "j3"], "plane": "xy"},
        "path": {"curve": "knots", "points": MIMIC_POINTS},
        "limits": {"velocity": [[-90, 90], [-90, 90]]},
        "optimizer": {"method": "slsqp", "initial": 1.0}})
    code = main(["plan", str(cfg), "--quiet"])
    out, err = capsys.readouterr()
    assert code == 2
    lines = _error_lines(err)
    assert len(lines) == 1, err
    assert "'j3'" in lines[0] and "mimic" in lines[0], lines[0]
    assert "Traceback" not in err + out


# ---------------------------------------------------------------------------- 3. SCARA wrap

SCARA_LIMITS = {"position": [[-240, 240], [-270, 270]], "velocity": [[-200, 200], [-150, 150]],
                "acceleration": [[-90, 90], [-70, 70]], "jerk": [[-60, 60], [-60, 60]],
                "torque": [[-20, 20], [-10, 10]], "tip_acceleration": 19.62}


def _scara_arc():
    """Knots on an arc of radius 0.7 m; joint 1 (positive elbow) runs -180.6 -> -90.6 deg."""
    l1 = l2 = 0.5
    r = 0.7
    c2 = (r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    t2 = math.acos(c2)                                   # positive elbow
    alpha = math.atan2(l2 * math.sin(t2), l1 + l2 * math.cos(t2))
    t1 = np.radians(np.linspace(-180.6, -90.6, 9))
    phi = t1 + alpha                                     # the tip's polar angle
    pts = np.column_stack([r * np.cos(phi), r * np.sin(phi)])
    # Closed-form IK (thesis eq. 2.27-2.36) written here, with atan2 in (-180, 180] deg:
    t1_ik = np.arctan2(pts[:, 1], pts[:, 0]) - alpha
    return pts, t1_ik, np.full(9, t2)


def test_scara_wrap_fits_position_limits():
    pts, t1_ik, t2_ik = _scara_arc()
    # The naive (wrapped) first knot is +179.4 deg; continued from there the path would end
    # at +269.4 deg, beyond +240: the knots must be the closed form shifted by -360 deg.
    wrapped0 = math.degrees(math.atan2(math.sin(t1_ik[0]), math.cos(t1_ik[0])))
    assert wrapped0 == pytest.approx(179.4, abs=1e-9)
    assert math.degrees(t1_ik[-1]) + 360 > 240
    expected = np.column_stack([t1_ik, t2_ik])
    assert np.degrees(expected[:, 0]).min() == pytest.approx(-180.6, abs=1e-9)
    assert np.degrees(expected[:, 0]).max() == pytest.approx(-90.6, abs=1e-9)

    cfg = {"robot": {"urdf": str(SCARA_URDF)},           # elbow: "auto", the default
           "path": {"curve": "knots", "points": pts.tolist()},
           "limits": SCARA_LIMITS,
           "optimizer": {"method": "slsqp", "initial": 3.0}}
    config = config_from_dict(cfg)
    assert config.robot.elbow == "auto"
    problem = build_problem(config)
    np.testing.assert_allclose(problem.joint_knots, expected, atol=1e-9)
    assert np.all(np.abs(np.degrees(problem.joint_knots[:, 0])) <= 240)
    result = plan(problem, method="slsqp")
    assert result.feasible, result.violations
    np.testing.assert_allclose(result.to_dict()["joint_knots_deg"], np.degrees(expected),
                               atol=1e-7)
    # Independent: the planned spline's joint 1 stays inside +-240 deg all along.
    cs = clamped_spline(expected, result.intervals)
    q1 = np.degrees(cs(dense_times(result.intervals, 100))[:, 0])
    assert q1.min() >= -240 and q1.max() <= 240

    # Without position limits nothing is shifted: joint 1 continues from the wrapped +179.4.
    free = dict(SCARA_LIMITS)
    del free["position"]
    cfg2 = {**cfg, "limits": free}
    problem2 = build_problem(config_from_dict(cfg2))
    np.testing.assert_allclose(problem2.joint_knots[:, 0], t1_ik + 2 * math.pi, atol=1e-9)
    np.testing.assert_allclose(problem2.joint_knots[:, 1], t2_ik, atol=1e-9)


# ---------------------------------------------------------------------------- 4. locked torque


def vertical_3r_urdf(tmp_path: Path) -> Path:
    inertial = ('<inertial><origin xyz="{c} 0 0"/><mass value="{m}"/><inertia ixx="0.002" '
                'iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>')
    lim = '<limit lower="-3" upper="3" velocity="3" effort="80"/>'
    text = f"""<?xml version="1.0"?>
<robot name="vertical3r">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>{lim}</joint>
  <link name="a">{inertial.format(c=0.2, m=2.0)}</link>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>{lim}</joint>
  <link name="b">{inertial.format(c=0.15, m=1.5)}</link>
  <joint name="j3" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>{lim}</joint>
  <link name="c">{inertial.format(c=0.15, m=3.0)}</link>
  <joint name="tip_joint" type="fixed"><parent link="c"/><child link="tip"/>
    <origin xyz="0.2 0 0"/></joint>
  <link name="tip"/>
</robot>
"""
    path = tmp_path / "vertical3r.urdf"
    path.write_text(text, encoding="utf-8")
    return path


def test_locked_joint_holding_torque(tmp_path):
    path = vertical_3r_urdf(tmp_path)
    points = [[0.55, 0.45], [0.45, 0.60], [0.30, 0.70], [0.10, 0.72], [-0.10, 0.65]]
    cfg = {"robot": {"urdf": str(path), "joints": ["j1", "j2"], "locked": {"j3": 30.0},
                     "plane": "xz"},
           "path": {"curve": "knots", "points": points},
           "limits": {"velocity": [[-90, 90], [-90, 90]], "jerk": [[-400, 400], [-400, 400]],
                      "torque": [[-60, 60], [-30, 30]]},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    problem = build_problem(config_from_dict(cfg))
    robot = problem.robot
    assert robot.locked == pytest.approx({"j3": math.radians(30)}, abs=1e-15)
    result = plan(problem, method="slsqp")
    assert result.feasible, result.violations
    d = result.to_dict()
    assert list(d["locked_joints"]) == ["j3"]

    model = pin.buildModelFromUrdf(str(path))      # default gravity (0, 0, -9.81): vertical
    q = problem.joint_knots
    # The knots are on the path (plane "xz": coordinates (x, z) of the tip).
    fq = np.column_stack([q, np.full(len(q), math.radians(30))])
    tip = frame_position(model, fq, "tip")
    np.testing.assert_allclose(tip[:, [0, 2]], points, atol=1e-9)
    h = result.intervals
    cs = clamped_spline(q, h)
    t = dense_times(h, 1000)
    k = len(t)
    tau = rnea_all(model,
                   np.column_stack([cs(t), np.full(k, math.radians(30))]),
                   np.column_stack([cs(t, 1), np.zeros(k)]),
                   np.column_stack([cs(t, 2), np.zeros(k)]))
    tau3 = tau[:, 2]
    assert np.abs(tau3).max() > 1.0                 # gravity loads it
    got = d["locked_joints"]["j3"]["torque"]
    assert tau3.max() - tau3.min() > 0.1 * np.abs(tau3).max()   # it varies along the path
    static = rnea_all(model, np.column_stack([cs(t), np.full(k, math.radians(30))]),
                      np.zeros((k, 3)), np.zeros((k, 3)))[:, 2]
    assert abs(static.min() - tau3.min()) > 0.02 * abs(tau3.min())  # the motion counts too
    assert got["min"] == pytest.approx(tau3.min(), rel=0.01)
    assert got["max"] == pytest.approx(tau3.max(), rel=0.01)
    # The planned joints' torques by the same RNEA hold their limits.
    assert np.all(np.abs(tau[:, :2]) <= np.array([60.0, 30.0]) * (1 + 1e-6))
    # The locked position as the config gave it, in degrees (30, not 29.999999999999996: the
    # result's limits are likewise reported without the radian round trip's binary noise).
    assert d["locked_joints"]["j3"]["position"] == 30


# ---------------------------------------------------------------------------- 5. joints default


def test_joint_path_plans_every_movable_joint_by_default():
    model = pin.buildModelFromUrdf(str(SCARA_URDF))
    movable = [model.names[i] for i in range(1, model.njoints) if model.joints[i].nv > 0]
    assert movable == ["joint1", "joint2", "joint3", "joint4"]
    knots = [[0, 30, -0.05, 0], [20, 50, -0.10, 30], [40, 60, -0.15, 60], [60, 40, -0.10, 30]]
    cfg = {"robot": {"urdf": str(SCARA_URDF)},
           "path": {"curve": "joints", "points": knots},
           "limits": {"velocity": [[-200, 200], [-150, 150], [-0.5, 0.5], [-360, 360]],
                      "jerk": [[-600, 600], [-600, 600], [-2, 2], [-900, 900]]},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    problem = build_problem(config_from_dict(cfg))
    robot = problem.robot
    assert robot.joint_names == movable
    assert robot.joint_kinds == ["revolute", "revolute", "prismatic", "revolute"]
    assert robot.locked == {}
    result = plan(problem, method="slsqp")
    assert result.feasible, result.violations
    d = result.to_dict()
    assert d["joint_names"] == movable
    assert d["joint_units"] == ["deg", "deg", "m", "deg"]
    assert d["locked_joints"] == {}
    q = np.asarray(knots, dtype=float) * np.array([DEG, DEG, 1.0, DEG])
    np.testing.assert_allclose(problem.joint_knots, q, atol=1e-15)
    # Joint 3 slides along the axis normal to joints 1-2's plane: not planar, world coordinates.
    cart = np.asarray(d["cartesian_knots"], dtype=float)
    assert cart.shape == (4, 3)
    np.testing.assert_allclose(cart, frame_position(model, q, "tool"), atol=1e-12)
    # Independent: the SCARA's tool point in closed form.
    x = 0.5 * np.cos(q[:, 0]) + 0.5 * np.cos(q[:, 0] + q[:, 1])
    y = 0.5 * np.sin(q[:, 0]) + 0.5 * np.sin(q[:, 0] + q[:, 1])
    np.testing.assert_allclose(cart, np.column_stack([x, y, q[:, 2] - 0.17]), atol=1e-12)
    # Velocity and jerk limits hold on the rebuilt spline.
    h = result.intervals
    cs = clamped_spline(q, h)
    v = cs(dense_times(h, 200), 1)
    vlim = np.array([200 * DEG, 150 * DEG, 0.5, 360 * DEG])
    assert np.all(np.abs(v) <= vlim * (1 + 1e-9))
    jerk = cs(span_midpoints(h), 3)
    jlim = np.array([600 * DEG, 600 * DEG, 2.0, 900 * DEG])
    assert np.all(np.abs(jerk) <= jlim * (1 + 1e-9))
    assert max((np.abs(v) / vlim).max(), (np.abs(jerk) / jlim).max()) >= 0.995
