"""The robot model (thesis ch. 2): any serial arm from a URDF, on Pinocchio.

A :class:`RobotModel` loads a URDF (``<mimic>`` joints honoured), keeps the *planned* joints —
any number, root to tip — and locks every other movable joint at a given position with
``pinocchio.buildReducedModel`` (a locked directing joint locks its mimics with it). It provides,
vectorised over many samples:

- forward kinematics of the tip (plane coordinates for a planar arm, world coordinates
  otherwise), its orientation in the plane, and Jacobians (Pinocchio);
- inverse kinematics of planar arms: closed form for two revolute joints (thesis eq.
  2.27-2.36) and for three with a given tip orientation (the wrist point onto the 2R solution);
  damped least squares elsewhere (:mod:`robopath.robot.ik`); IK branches and the +-360 degree
  shift of each revolute joint chosen to fit the position limits (``elbow = "auto"``);
- joint torques by Pinocchio's RNEA (``rneaInParallel``, gravity included), the torques the
  locked joints must hold, and the tip's linear (classical) acceleration.

The arm is *planar* when its planned revolute joints turn about parallel axes and its prismatic
joints slide perpendicular to them (tested on the tip frame's Jacobian at several
configurations, mimic joints included); Cartesian paths need a planar arm, joint-space paths
(``curve = "joints"``) take any serial chain. The plane and its axes: :mod:`robopath.robot.plane`.

Angles are radians and everything is SI inside robopath; degrees only at the edges.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import (
    ElbowError,
    FrameNameError,
    JointNameError,
    KinematicsError,
    NotPlanarError,
    RobopathWarning,
    SingularKnotError,
    UnreachableKnotError,
    URDFError,
)
from . import ik as _ik
from .plane import PlanarGeometry, TwoLink, axis_label, default_plane, parse_plane, wrap
from ..units import to_si, to_user
from .urdf_file import check_urdf_file, check_urdf_text, mimics, quiet_stderr, urdf_joint_limits

__all__ = ["RobotModel", "load_robot", "joint_kind", "package_dirs"]

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_CONTINUOUS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
               "JointModelRevoluteUnboundedUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}

#: FK(IK) must meet every knot to this [m] and [rad].
IK_TOLERANCE = 1e-9

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def joint_kind(shortname: str) -> str | None:
    """``"revolute"``, ``"continuous"``, ``"prismatic"`` or None for a Pinocchio joint model name."""
    if shortname in _REVOLUTE:
        return "revolute"
    if shortname in _CONTINUOUS:
        return "continuous"
    if shortname in _PRISMATIC:
        return "prismatic"
    return None


class RobotModel:
    """A serial arm taken from a URDF, with N planned joints.

    Args:
        urdf: the URDF file (with ``urdf_xml``: the name used in messages).
        joints: the planned joints, root to tip; default (``None``): the first two movable
            joints, or every movable joint when ``all_joints`` is true.
        tip: the frame that follows the path; default: the chain's last frame.
        locked: positions of the other movable joints [rad for revolute, m for prismatic];
            default 0.
        payload: point mass at the tip [kg] (the thesis's m3).
        tip_offset: offset of the tip point in the tip frame [m], for URDFs whose last frame sits
            on a joint axis (e.g. example-robot-data's double pendulum).
        singularity_tolerance: a 2R knot is singular when ``|sin(theta2)|`` is below this [-].
        urdf_xml: the URDF's text, when it does not come from a file (e.g. from SCARA.DAT).
        locked_units: ``"si"`` (``locked`` in rad and m) or ``"user"`` (deg for revolute
            joints, m for prismatic ones, as in a config).
        plane: the arm's plane by two world axes (``"xz"``, ``"x-z"``...); default: automatic
            (:mod:`robopath.robot.plane`).
        gravity: gravity in the world frame [m/s^2]; default ``(0, 0, -9.81)``.
        all_joints: with ``joints=None``, plan every movable joint (joint-space paths).
        require_planar: raise :class:`NotPlanarError` when the planned joints do not move the
            tip in a plane (Cartesian paths need it).

    Raises:
        URDFError: the file is missing or is not URDF XML that Pinocchio accepts.
        JointNameError: a joint name does not exist, is not movable, or cannot be planned.
        FrameNameError: the tip frame does not exist.
        NotPlanarError: ``require_planar`` and the planned joints are not planar.
    """

    def __init__(
        self,
        urdf: str | Path,
        joints: Sequence[str] | None = None,
        tip: str | None = None,
        locked: Mapping[str, float] | None = None,
        payload: float = 0.0,
        tip_offset: Sequence[float] | None = None,
        singularity_tolerance: float = 1e-6,
        urdf_xml: str | None = None,
        locked_units: str = "si",
        plane: str | None = None,
        gravity: Sequence[float] | None = None,
        all_joints: bool = False,
        require_planar: bool = True,
    ) -> None:
        path = Path(urdf)
        self.urdf_path = path
        if urdf_xml is None:
            root = check_urdf_file(path)
            self.urdf_xml = path.read_text(encoding="utf-8", errors="replace")
        else:
            root = check_urdf_text(urdf_xml, path)
            self.urdf_xml = urdf_xml
        where = str(path)
        self.mimics = mimics(root, path)
        self.singularity_tolerance = float(singularity_tolerance)
        captured = quiet_stderr()
        try:
            with captured:
                full = pin.buildModelFromXML(self.urdf_xml, mimic=bool(self.mimics))
        except (ValueError, RuntimeError) as err:  # Pinocchio reports parse errors as bare ValueError
            said = f"; the URDF parser said: {captured.first_line}" if captured.first_line else ""
            raise URDFError(f"{path}: Pinocchio cannot read this URDF ({err}){said}", str(path),
                            file=where) from None
        if gravity is not None:
            full.gravity.linear = np.asarray(gravity, dtype=float).reshape(3)
        self.gravity = np.array(full.gravity.linear, dtype=float)
        self.full_model = full
        self.name = full.name
        movable = [full.names[i] for i in range(1, full.njoints) if full.joints[i].nv > 0]
        self.movable = movable
        listing = f"movable joints: {', '.join(movable) or 'none'}"
        if self.mimics:
            listing += "; mimic joints: " + ", ".join(
                f"{m.joint} (follows {m.directing})" for m in self.mimics.values())
        if joints is None:
            if all_joints:
                joints = list(movable)
            else:
                if len(movable) < 2:
                    raise JointNameError(f"{path}: the URDF has {len(movable)} movable joint(s); "
                                         "a Cartesian path needs at least two", movable, file=where)
                joints = movable[:2]
        joints = list(joints)
        if not joints:
            raise JointNameError(f"{path}: robot.joints is empty ({listing})", joints, file=where)
        for name in joints:
            if name in self.mimics:
                raise JointNameError(f"{path}: robot.joints: {name!r} is a mimic joint (it follows "
                                     f"{self.mimics[name].directing!r}); plan its directing joint",
                                     name, file=where)
            if not full.existJointName(name):
                raise JointNameError(f"{path}: robot.joints: no joint named {name!r} ({listing})",
                                     name, file=where)
            if name not in movable:
                raise JointNameError(f"{path}: robot.joints: joint {name!r} is not movable "
                                     f"({listing})", name, file=where)
        if len(set(joints)) != len(joints):
            dup = next(n for n in joints if joints.count(n) > 1)
            raise JointNameError(f"{path}: robot.joints names {dup!r} twice", joints, file=where)
        ids = [full.getJointId(n) for n in joints]
        if ids != sorted(ids):
            raise JointNameError(f"{path}: robot.joints must be ordered root to tip, got {joints}",
                                 joints, file=where)
        kinds = []
        for name, jid in zip(joints, ids):
            kind = joint_kind(full.joints[jid].shortname())
            if kind is None:
                raise JointNameError(
                    f"{path}: planned joint {name!r} is a {full.joints[jid].shortname()} joint "
                    f"with {full.joints[jid].nv} degrees of freedom; robopath plans revolute, "
                    "continuous and prismatic joints", name, file=where)
            kinds.append(kind)
        self.joint_kinds = kinds
        # Lock every other movable joint (and the mimics of a locked directing joint).
        locked = dict(locked or {})
        for name in locked:
            if name in self.mimics:
                raise JointNameError(f"{path}: robot.locked: {name!r} is a mimic joint; lock its "
                                     f"directing joint {self.mimics[name].directing!r}", name,
                                     file=where)
            if not full.existJointName(name) or name not in movable:
                raise JointNameError(f"{path}: robot.locked: no movable joint named {name!r} "
                                     f"({listing})", name, file=where)
            if name in joints:
                raise JointNameError(f"{path}: robot.locked: {name!r} is a planned joint", name,
                                     file=where)
        if locked_units not in ("si", "user"):
            raise ValueError(f"locked_units must be 'si' or 'user', got {locked_units!r}")
        self._prismatic = {n for n in movable
                           if joint_kind(full.joints[full.getJointId(n)].shortname()) == "prismatic"}
        if locked_units == "user":
            locked = {n: (v if n in self._prismatic else float(np.radians(v)))
                      for n, v in locked.items()}
        q_ref = pin.neutral(full)
        lock_ids = []
        for name in movable:
            if name in joints:
                continue
            jid = full.getJointId(name)
            lock_ids.append(jid)
            value = float(locked.get(name, 0.0))
            jm = full.joints[jid]
            if jm.nq == 2:  # unbounded revolute: cos, sin
                q_ref[jm.idx_q:jm.idx_q + 2] = [np.cos(value), np.sin(value)]
            elif jm.nq == 1:
                q_ref[jm.idx_q] = value
            elif name in locked:
                raise JointNameError(f"{path}: robot.locked: joint {name!r} has {jm.nq} "
                                     "coordinates; only 1-DOF joints can be locked at a value",
                                     name, file=where)
        for m in self.mimics.values():
            if full.getJointId(m.directing) in lock_ids:
                lock_ids.append(full.getJointId(m.joint))
        self.locked = {n: float(locked.get(n, 0.0)) for n in movable if n not in joints}
        self.locked_mimics = [m.joint for m in self.mimics.values() if m.directing in self.locked]
        self.followers = {m.joint: m for m in self.mimics.values() if m.directing in joints}
        self._q_locked = np.array(q_ref, dtype=float)
        try:
            model = pin.buildReducedModel(full, sorted(lock_ids), q_ref) if lock_ids else full.copy()
        except (ValueError, RuntimeError) as err:
            raise URDFError(f"{path}: cannot lock joints {sorted(self.locked)} ({err})",
                            sorted(self.locked), file=where) from None
        self.joint_names = joints
        self._jids = [model.getJointId(n) for n in joints]
        # Tip frame.
        if tip is None:
            fid = model.nframes - 1
            tip = model.frames[fid].name
        else:
            if not model.existFrame(tip):
                names = sorted({f.name for f in model.frames})
                raise FrameNameError(f"{path}: robot.tip: no frame named {tip!r} "
                                     f"(frames: {', '.join(names)})", tip, file=where)
            fid = model.getFrameId(tip)
        frame = model.frames[fid]
        placement = frame.placement
        if tip_offset is not None:
            offset = pin.SE3(np.eye(3), np.asarray(tip_offset, dtype=float).reshape(3))
            placement = placement * offset
            fid = model.addFrame(pin.Frame("robopath_tip", frame.parentJoint, fid, placement,
                                           pin.FrameType.OP_FRAME))
        self.tip_name = tip
        self.tip_offset = None if tip_offset is None else [float(v) for v in tip_offset]
        self._fid = fid
        self._tip_joint = model.frames[fid].parentJoint
        self.payload = float(payload)
        full_with_payload = full.copy()
        if self.payload:
            point = pin.Inertia(self.payload, np.zeros(3), np.zeros((3, 3)))
            model.inertias[self._tip_joint] = model.inertias[self._tip_joint] + placement.act(point)
            # In the full model the tip frame may hang on a locked joint (the SCARA's tool on
            # joint 4): the payload goes there, so the locked joints' holding torques carry it.
            ffrm = full.frames[full.getFrameId(tip)]
            fplace = ffrm.placement if tip_offset is None else ffrm.placement * pin.SE3(
                np.eye(3), np.asarray(tip_offset, dtype=float).reshape(3))
            fj = ffrm.parentJoint
            full_with_payload.inertias[fj] = full_with_payload.inertias[fj] + fplace.act(point)
        self.model = model
        self.data = model.createData()
        #: How :meth:`torque_derivatives` differentiates: "pinocchio" (computeRNEADerivatives),
        #: or "finite differences" on a model with mimic joints, which Pinocchio's derivatives
        #: refuse.
        self.torque_derivative_method = "finite differences" if any(
            model.joints[j].shortname().startswith("JointModelMimic")
            for j in range(1, model.njoints)) else "pinocchio"
        self._pool = pin.ModelPool(model, 1)
        self._full_dyn = full_with_payload
        self._full_pool = pin.ModelPool(full_with_payload, 1)
        self._continuous = [model.joints[j].shortname() in _CONTINUOUS for j in self._jids]
        if model.nv != len(joints):
            raise NotPlanarError(f"{path}: after locking the other joints the model has "
                                 f"{model.nv} degrees of freedom, expected {len(joints)}",
                                 model.nv, file=where)
        self.n_joints = len(joints)
        self.joint_units = ["m" if k == "prismatic" else "deg" for k in kinds]
        self._raw_limits = urdf_joint_limits(path if urdf_xml is None else urdf_xml)
        self.planar_error: str | None = None
        #: The obstacles' clearance model (set by the planner when a config has obstacles).
        self.clearance_model = None
        self.geometry: PlanarGeometry | None = self._planar_geometry(plane)
        #: The identified closed-form dynamics of a planar 2R arm (the optimisers' fast path,
        #: :mod:`robopath.robot.dynamics2r`), or None where it does not reproduce RNEA.
        self.dynamics2r = None
        if self.n_joints == 2 and all(k == "revolute" for k in kinds):
            from .dynamics2r import identify

            for sig in (1.0, -1.0):
                self.dynamics2r = identify(self.torques, sig)
                if self.dynamics2r is not None:
                    break
        if self.geometry is None and require_planar:
            raise NotPlanarError(f"{path}: {self.planar_error}", joints, file=where)

    # ------------------------------------------------------------------ geometry
    @property
    def planar(self) -> bool:
        """Whether the planned joints move the tip in a plane."""
        return self.geometry is not None

    def _world_jacobian(self, q: np.ndarray) -> np.ndarray:
        # (6, nv); Pinocchio returns a flat (6,) array for a one-joint model.
        return np.asarray(pin.computeFrameJacobian(self.model, self.data, q, self._fid, _LWA)
                          ).reshape(6, self.model.nv)

    def _planar_geometry(self, plane: str | None) -> PlanarGeometry | None:
        """The plane of the planned joints, or None (with :attr:`planar_error` saying why)."""
        rng = np.random.default_rng(12345)
        configs = [np.zeros(self.n_joints)] + [rng.uniform(-1.5, 1.5, self.n_joints)
                                               for _ in range(3)]
        jacs = [self._world_jacobian(self._q(c)) for c in configs]
        ang = jacs[0][3:, :]
        rev = [k for k in range(self.n_joints) if self.joint_kinds[k] != "prismatic"]
        normal = None
        for k in rev:
            w = ang[:, k]
            if np.linalg.norm(w) > 1e-9:
                normal = w / np.linalg.norm(w)
                break
        if self.n_joints < 2:
            self.planar_error = (f"a Cartesian path needs at least two planned joints, got "
                                 f"{self.joint_names}")
            return None
        if normal is None:
            lin = jacs[0][:3, :]
            cross = np.cross(lin[:, 0], lin[:, 1]) if self.n_joints >= 2 else np.zeros(3)
            if np.linalg.norm(cross) < 1e-9:
                self.planar_error = (f"planned joints {self.joint_names} do not span a plane "
                                     "(a Cartesian path needs two in-plane degrees of freedom)")
                return None
            normal = cross / np.linalg.norm(cross)
        for q, jac in zip(configs, jacs):
            w, v = jac[3:, :], jac[:3, :]
            off_axis = np.linalg.norm(np.cross(w.T, normal), axis=1)
            out_of_plane = np.abs(v.T @ normal)
            bad = np.flatnonzero((off_axis > 1e-9) | (out_of_plane > 1e-9))
            if bad.size:
                k = int(bad[0])
                what = ("slides out of the plane" if self.joint_kinds[k] == "prismatic" else
                        "turns about an axis not parallel to the others")
                self.planar_error = (
                    f"planned joints {self.joint_names} do not move the tip in a plane: joint "
                    f"{self.joint_names[k]!r} ({self.joint_kinds[k]}) {what} (plane normal "
                    f"{np.round(normal, 6).tolist()}; revolute joints need parallel axes, "
                    "prismatic joints must slide in the plane); use curve = \"joints\" for a "
                    "non-planar arm")
                return None
        two_revolute = self.n_joints == 2 and "prismatic" not in self.joint_kinds
        if self.n_joints < 2 or (not two_revolute and
                                 np.linalg.matrix_rank(jacs[1][:3, :], tol=1e-9) < 2):
            self.planar_error = (f"planned joints {self.joint_names} do not span a plane "
                                 "(a Cartesian path needs two in-plane degrees of freedom)")
            return None
        if plane is None:
            e1, e2, labels = default_plane(normal)
        else:
            e1, e2, labels = parse_plane(plane)
            n_plane = np.cross(e1, e2)
            if abs(abs(float(n_plane @ normal)) - 1.0) > 1e-9:
                raise NotPlanarError(
                    f"{self.urdf_path}: robot.plane = {plane!r} is not the arm's plane: its "
                    f"joints turn about {axis_label(normal)} {np.round(normal, 6).tolist()}, so "
                    f"the plane is \"{'/'.join(default_plane(normal)[2])}\" (or its sign variants)",
                    plane, file=str(self.urdf_path))
        n_plane = np.cross(e1, e2)
        signs = []
        for k in range(self.n_joints):
            if self.joint_kinds[k] == "prismatic":
                signs.append(0.0)
            else:
                signs.append(1.0 if float(ang[:, k] @ n_plane) > 0 else -1.0)
        to_plane = lambda p: np.array([p @ e1, p @ e2])  # noqa: E731
        pin.framesForwardKinematics(self.model, self.data, self._q(np.zeros(self.n_joints)))
        centres = [to_plane(self.data.oMi[j].translation) for j in self._jids]
        tip = to_plane(self.data.oMf[self._fid].translation)
        pts = centres + [tip]
        reach = float(sum(np.hypot(*(b - a)) for a, b in zip(pts[:-1], pts[1:])))
        for k, name in enumerate(self.joint_names):
            if self.joint_kinds[k] == "prismatic":
                lim = self._raw_limits.get(name, {})
                lo, up = lim.get("lower"), lim.get("upper")
                reach += max(abs(lo or 0.0), abs(up or 0.0)) if (lo is not None or up is not None) \
                    else 1.0
        two_link = None
        if self.n_joints == 2 and all(k != "prismatic" for k in self.joint_kinds) and \
                not self.followers:
            d1, d2 = centres[1] - centres[0], tip - centres[1]
            if np.hypot(*d1) < 1e-9 or np.hypot(*d2) < 1e-9:
                raise NotPlanarError(
                    f"{self.urdf_path}: degenerate arm: in-plane link lengths "
                    f"l1={np.hypot(*d1):.6g} m, l2={np.hypot(*d2):.6g} m (is the tip frame on "
                    "joint 2's axis? set robot.tip_offset)", (float(np.hypot(*d1)),
                                                             float(np.hypot(*d2))),
                    file=str(self.urdf_path))
            two_link = TwoLink.from_points(centres[0], centres[1], tip, signs[0], signs[1])
        return PlanarGeometry(n_plane / np.linalg.norm(n_plane), e1, e2, centres[0], labels,
                              tuple(signs), max(reach, 1e-3), two_link)

    def require_planar(self) -> PlanarGeometry:
        """The plane, or :class:`NotPlanarError` saying why there is none."""
        if self.geometry is None:
            raise NotPlanarError(f"{self.urdf_path}: {self.planar_error}", self.joint_names,
                                 file=str(self.urdf_path))
        return self.geometry

    # ------------------------------------------------------------------ helpers
    def _q(self, theta: np.ndarray) -> np.ndarray:
        """Planned joint values (n,) [rad, m] to a Pinocchio configuration vector."""
        if not any(self._continuous):
            return np.asarray(theta, dtype=float)
        q = []
        for value, unbounded in zip(theta, self._continuous):
            q.extend([np.cos(value), np.sin(value)] if unbounded else [value])
        return np.asarray(q)

    def _qs(self, theta: np.ndarray) -> np.ndarray:
        """Many joint vectors (k, n) to configurations (nq, k), Fortran order for the pool."""
        theta = np.asarray(theta, dtype=float)
        if not any(self._continuous):
            return np.asfortranarray(theta.T)
        cols = []
        for j, unbounded in enumerate(self._continuous):
            if unbounded:
                cols += [np.cos(theta[:, j]), np.sin(theta[:, j])]
            else:
                cols.append(theta[:, j])
        return np.asfortranarray(np.array(cols))

    def _batch(self, theta: np.ndarray) -> tuple[np.ndarray, bool]:
        theta = np.asarray(theta, dtype=float)
        single = theta.ndim == 1
        return np.atleast_2d(theta).reshape(-1, self.n_joints), single

    @property
    def tip_dim(self) -> int:
        """Coordinates of the tip's path: 2 for a planar arm, 3 otherwise."""
        return 2 if self.planar else 3

    # ------------------------------------------------------------------ kinematics
    def tip_world(self, theta: np.ndarray) -> np.ndarray:
        """The tip's position in the world frame, (3,) or (k, 3) [m]."""
        th, single = self._batch(theta)
        out = np.empty((len(th), 3))
        for i, row in enumerate(th):
            pin.framesForwardKinematics(self.model, self.data, self._q(row))
            out[i] = self.data.oMf[self._fid].translation
        return out[0] if single else out

    def forward_kinematics(self, theta: np.ndarray) -> np.ndarray:
        """Tip position: plane coordinates for a planar arm, world coordinates otherwise.

        Args:
            theta: joint values, (n,) or (k, n) [rad, m].

        Returns:
            (d,) or (k, d) [m], d = :attr:`tip_dim`.

        Two revolute joints in a plane use the closed form (eq. 2.27, vectorised; it equals
        Pinocchio's to 1e-12, tested), every other arm Pinocchio's frame placement.
        """
        g = self.geometry
        if g is not None and g.two_link is not None:
            th, single = self._batch(theta)
            out = g.two_link.point(th)
            return out[0] if single else out
        world = self.tip_world(theta)
        return world if g is None else g.to_plane(world)

    def orientation(self, theta: np.ndarray) -> np.ndarray:
        """Angle of the tip frame's x axis in the plane, from e1 towards e2 [rad], unwrapped
        along the samples (planar arms only)."""
        g = self.require_planar()
        th, single = self._batch(theta)
        out = np.empty(len(th))
        for i, row in enumerate(th):
            pin.framesForwardKinematics(self.model, self.data, self._q(row))
            x = self.data.oMf[self._fid].rotation[:, 0]
            out[i] = np.arctan2(x @ g.e2, x @ g.e1)
        out = np.unwrap(out)
        return out[0] if single else out

    def joint_points(self, theta: np.ndarray) -> np.ndarray:
        """Positions of the planned joints and the tip, (k, n + 1, d) [m] (for drawing the arm)."""
        th, _ = self._batch(theta)
        out = np.empty((len(th), self.n_joints + 1, 3))
        for i, row in enumerate(th):
            pin.framesForwardKinematics(self.model, self.data, self._q(row))
            for k, j in enumerate(self._jids):
                out[i, k] = self.data.oMi[j].translation
            out[i, -1] = self.data.oMf[self._fid].translation
        return out if self.geometry is None else self.geometry.to_plane(out)

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Jacobian of the tip's position, d(tip)/d(joints).

        Args:
            theta: joint values, (n,) or (k, n) [rad, m].

        Returns:
            (d, n) or (k, d, n) [m/rad, -]; d = :attr:`tip_dim` (in-plane rows for a planar arm).
        """
        th, single = self._batch(theta)
        out = np.empty((len(th), self.tip_dim, self.n_joints))
        g = self.geometry
        for i, row in enumerate(th):
            jac = self._world_jacobian(self._q(row))[:3, :]
            out[i] = jac if g is None else np.stack([g.e1, g.e2]) @ jac
        return out[0] if single else out

    def jacobian_determinant(self, theta: np.ndarray) -> np.ndarray:
        """Closed-form determinant of the 2R in-plane Jacobian (eq. B.14) [m^2].

        ``s1 s2 l1 l2 sin(offset2 + s2 theta2)`` with ``s1``, ``s2`` the joints' turning senses
        in the plane (``l1 l2 sin(theta2)`` for the thesis's SCARA). Two revolute joints only.
        """
        th = np.asarray(theta, dtype=float)
        tl = self._two_link()
        return tl.sign1 * tl.sign2 * tl.l1 * tl.l2 * np.sin(tl.sign2 * th[..., 1] + tl.offset2)

    def _two_link(self) -> TwoLink:
        g = self.require_planar()
        if g.two_link is None:
            raise ValueError("closed-form 2R geometry: exactly two planned revolute joints needed")
        return g.two_link

    # ------------------------------------------------------------------ limits in SI
    def _position_bounds(self, limits: Sequence | None) -> tuple[np.ndarray, np.ndarray]:
        lo = np.full(self.n_joints, -np.inf)
        up = np.full(self.n_joints, np.inf)
        for k, b in enumerate(limits or ()):
            if k < self.n_joints and b is not None:
                lo[k], up[k] = b
        return lo, up

    # ------------------------------------------------------------------ inverse kinematics
    def inverse_kinematics(self, points: np.ndarray, elbow: str = "positive",
                           previous: np.ndarray | None = None,
                           orientation: np.ndarray | None = None,
                           position_limits: Sequence | None = None) -> np.ndarray:
        """Joint values for a sequence of Cartesian knots (thesis eq. 2.27-2.36, KINMATIC).

        The first knot takes the branch whose second planned joint has the sign ``elbow``
        (``"auto"``: the branch whose whole path fits ``position_limits``, ``"positive"``
        where both fit); every later knot takes the solution nearest the previous knot's, and
        the revolute joints are unwrapped so they are continuous along the path. Each revolute
        joint's whole path is then shifted by the multiple of 360 degrees that fits its
        position limits, 0 where it already fits (or where none fits). A change of branch
        between knots (the elbow passing a fold) is warned about, naming the knots.

        Args:
            points: knots in the plane, (k, 2) [m].
            elbow: ``"positive"``, ``"negative"`` or ``"auto"``.
            previous: joint values (n,) the first knot should be nearest to (optional).
            orientation: the tip's angle in the plane per knot, (k,) [rad]; None: free (no
                orientation task; with 3+ joints the redundancy rule of
                :mod:`robopath.robot.ik`).
            position_limits: ``(lower, upper)`` or None per planned joint [rad, m].

        Returns:
            Joint values, (k, n) [rad, m].

        Raises:
            UnreachableKnotError: a knot is out of reach (names the knot).
            SingularKnotError: a 2R knot is on a singularity, det J = 0.
            ElbowError: no first-knot solution has the requested elbow sign.
            KinematicsError: the numerical IK did not meet a knot to 1e-9.
        """
        if elbow not in ("positive", "negative", "auto"):
            raise ValueError(f"elbow must be 'positive', 'negative' or 'auto', got {elbow!r}")
        self.require_planar()
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        orient = None if orientation is None else np.asarray(orientation, dtype=float).reshape(-1)
        lo, up = self._position_bounds(position_limits)
        if orient is not None and self.n_joints < 3:
            raise KinematicsError(f"path.orientation: a tip orientation needs 3 or more planned "
                                  f"joints; {self.joint_names} can only place the tip", None)
        branches = [elbow] if elbow != "auto" else ["positive", "negative"]
        first_error: Exception | None = None
        tried = []
        for branch in branches:
            try:
                q = self._ik_branch(pts, orient, branch, previous, lo, up)
            except ElbowError as err:
                first_error = first_error or err
                continue
            q = self._shift_to_limits(q, lo, up)
            fits = bool(np.all(q >= lo[None] - 1e-12) and np.all(q <= up[None] + 1e-12))
            tried.append((branch, q, fits))
            if fits:
                break
        if not tried:  # every branch asked for had no first-knot solution
            raise first_error  # type: ignore[misc]
        pick = next((t for t in tried if t[2]), tried[0])
        self.elbow_used = pick[0]
        q = pick[1]
        self._verify(pts, orient, q)
        self._warn_flips(q)
        return q

    def _ik_branch(self, pts: np.ndarray, orient: np.ndarray | None, branch: str,
                   previous: np.ndarray | None, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
        g = self.geometry
        assert g is not None
        if g.two_link is not None and orient is None:
            return self._ik_2r(pts, branch, previous)
        if orient is not None and self.n_joints == 3 and all(
                k != "prismatic" for k in self.joint_kinds) and not self.followers:
            return self._ik_3r(pts, orient, branch, previous)
        return self._ik_numeric(pts, orient, branch, previous, lo, up)

    def _where(self, i: int, p: np.ndarray) -> str:
        return f"knot {i + 1} at ({p[0]:.4f}, {p[1]:.4f}) m"

    def _pick_branch(self, candidates: list[np.ndarray], branch: str, i: int, p: np.ndarray,
                     joint: int = 1) -> np.ndarray:
        sign = 1.0 if branch == "positive" else -1.0
        pick = next((c for c in candidates if sign * wrap(c[joint]) > 0), None)
        if pick is None:  # possible when the tip is offset from link 2's line
            values = ", ".join(f"{np.degrees(wrap(c[joint])):+.2f}" for c in candidates)
            raise ElbowError(
                f"robot.elbow = {branch!r}: at {self._where(i, p)} no solution has joint "
                f"{self.joint_names[joint]!r} {branch} (the solutions: {values} deg); "
                "choose the other elbow", branch, index=i + 1)
        return np.array([float(wrap(v)) if self.joint_kinds[k] != "prismatic" else float(v)
                         for k, v in enumerate(pick)])

    def _nearest(self, candidates: list[np.ndarray], prev: np.ndarray) -> np.ndarray:
        unwrapped = [prev + wrap(c - prev) for c in candidates]
        return min(unwrapped, key=lambda c: float(np.sum((c - prev) ** 2)))

    def _two_link_candidates(self, tl: TwoLink, p: np.ndarray, i: int,
                             knot: np.ndarray | None = None) -> list[np.ndarray]:
        """The 2R solutions reaching ``p``; ``knot``: the knot when ``p`` is its wrist point."""
        c2, cands = tl.solutions(p)
        inner, outer = tl.annulus
        where = self._where(i, p if knot is None else knot)
        what = "it" if knot is None else (f"its wrist point (joint 3) at ({p[0]:.4f}, "
                                          f"{p[1]:.4f}) m, for the tip orientation asked for,")
        if abs(c2) > 1 + 1e-12:
            r = float(np.hypot(*(p - tl.origin)))
            g = self.geometry
            hint = ""
            if g is not None:
                hint = (f"; plane axes ({g.labels[0]}, {g.labels[1]}), joint 1 at "
                        f"({tl.origin[0]:.4f}, {tl.origin[1]:.4f}) m (robot.plane, robopath info)")
            reach = "the arm's annulus" if knot is None else "the annulus joints 1-2 reach"
            raise UnreachableKnotError(
                f"{where} is out of reach: {what} is {r:.4f} m from joint 1, outside {reach} "
                f"[{inner:.4f}, {outer:.4f}] m{hint}", tuple(p if knot is None else knot),
                index=i + 1)
        s2abs = np.sqrt(max(0.0, 1.0 - min(1.0, c2 * c2)))
        if s2abs < self.singularity_tolerance:
            raise SingularKnotError(
                f"{where} is singular{'' if knot is None else ' (at its wrist point)'}: "
                f"sin(theta2) = {s2abs:.3g}, det J = l1 l2 sin(theta2) = "
                f"{tl.l1 * tl.l2 * s2abs:.3g} m^2 (the arm is fully stretched or folded)",
                tuple(p if knot is None else knot), index=i + 1)
        return cands

    def _ik_2r(self, pts: np.ndarray, branch: str, previous: np.ndarray | None) -> np.ndarray:
        tl = self.geometry.two_link  # type: ignore[union-attr]
        out = np.empty((len(pts), 2))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        for i, p in enumerate(pts):
            cands = self._two_link_candidates(tl, p, i)
            pick = self._pick_branch(cands, branch, i, p) if prev is None else \
                self._nearest(cands, prev)
            out[i] = pick
            prev = pick
        return out

    def _three_link(self) -> tuple[TwoLink, np.ndarray, float, float]:
        """The 3R wrist geometry: 2R to joint 3's axis, joint 3 -> tip vector and tool angle."""
        g = self.geometry
        assert g is not None
        pin.framesForwardKinematics(self.model, self.data, self._q(np.zeros(3)))
        c = [g.to_plane(self.data.oMi[j].translation) for j in self._jids]
        tip = g.to_plane(self.data.oMf[self._fid].translation)
        x = self.data.oMf[self._fid].rotation[:, 0]
        if np.hypot(x @ g.e1, x @ g.e2) < 1e-9:
            raise KinematicsError("path.orientation: the tip frame's x axis is normal to the "
                                  "plane, so it has no angle in the plane", self.tip_name)
        psi0 = float(np.arctan2(x @ g.e2, x @ g.e1))
        tl = TwoLink.from_points(c[0], c[1], c[2], g.signs[0], g.signs[1])
        return tl, tip - c[2], psi0, g.signs[2]

    def _ik_3r(self, pts: np.ndarray, orient: np.ndarray, branch: str,
               previous: np.ndarray | None) -> np.ndarray:
        tl, r3, psi0, s3 = self._three_link()
        g = self.geometry
        assert g is not None
        out = np.empty((len(pts), 3))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        for i, (p, phi) in enumerate(zip(pts, orient)):
            rot = phi - psi0
            c, s = np.cos(rot), np.sin(rot)
            wrist = p - np.array([c * r3[0] - s * r3[1], s * r3[0] + c * r3[1]])
            cands = []
            for q12 in self._two_link_candidates(tl, wrist, i, knot=p):
                # phi - psi0 = s1 th1 + s2 th2 + s3 th3 (the in-plane angles add up).
                th3 = s3 * (rot - g.signs[0] * q12[0] - g.signs[1] * q12[1])
                cands.append(np.array([q12[0], q12[1], float(wrap(th3))]))
            pick = self._pick_branch(cands, branch, i, p) if prev is None else \
                self._nearest(cands, prev)
            out[i] = pick
            prev = pick
        return out

    def _task(self, p: np.ndarray, phi: float | None):
        g = self.geometry
        assert g is not None
        E = np.stack([g.e1, g.e2])

        def residual(q: np.ndarray) -> np.ndarray:
            pin.framesForwardKinematics(self.model, self.data, self._q(q))
            M = self.data.oMf[self._fid]
            r = p - E @ M.translation
            if phi is None:
                return r
            x = M.rotation[:, 0]
            return np.append(r, float(wrap(phi - np.arctan2(x @ g.e2, x @ g.e1))))

        def jacobian(q: np.ndarray) -> np.ndarray:
            jac = self._world_jacobian(self._q(q))
            rows = E @ jac[:3, :]
            if phi is None:
                return rows
            return np.vstack([rows, g.normal @ jac[3:, :]])

        return residual, jacobian

    def _ik_numeric(self, pts: np.ndarray, orient: np.ndarray | None, branch: str,
                    previous: np.ndarray | None, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
        n = self.n_joints
        finite = np.isfinite(lo) & np.isfinite(up)
        mid = np.zeros(n)
        mid[finite] = 0.5 * (lo[finite] + up[finite])
        half = np.full(n, np.inf)
        half[finite] = 0.5 * (up[finite] - lo[finite])
        task_dim = 2 + (orient is not None)
        redundant = n > task_dim
        out = np.empty((len(pts), n))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        elbow_joint = 1 if self.joint_kinds[1] != "prismatic" else None
        for i, p in enumerate(pts):
            phi = None if orient is None else float(orient[i])
            residual, jacobian = self._task(p, phi)
            if prev is None:
                rng = np.random.default_rng(0)
                span = np.where(finite, half, np.where(np.array(self.joint_kinds) == "prismatic",
                                                       0.5, np.pi))
                seeds = [mid] + [mid + span * rng.uniform(-1, 1, n) for _ in range(24)]
                sols = []
                for s in seeds:
                    q, err = _ik.solve(residual, jacobian, s, q_ref=mid if redundant else None,
                                       mid=mid, half_range=half)
                    if err < IK_TOLERANCE:
                        q = np.array([float(wrap(v)) if self.joint_kinds[k] != "prismatic"
                                      else float(v) for k, v in enumerate(q)])
                        sols.append(q)
                if not sols:
                    raise UnreachableKnotError(
                        f"{self._where(i, p)}: no joint values put the tip there (numerical IK "
                        f"from {len(seeds)} starts did not converge); it is probably out of reach",
                        tuple(p), index=i + 1)
                if elbow_joint is not None:
                    sign = 1.0 if branch == "positive" else -1.0
                    on_branch = [q for q in sols if sign * q[elbow_joint] > 0]
                    if not on_branch:
                        values = ", ".join(f"{np.degrees(q[elbow_joint]):+.2f}" for q in sols[:4])
                        raise ElbowError(
                            f"robot.elbow = {branch!r}: at {self._where(i, p)} no solution has "
                            f"joint {self.joint_names[elbow_joint]!r} {branch} (found: {values} "
                            "deg); choose the other elbow", branch, index=i + 1)
                    sols = on_branch
                cost = lambda q: float(np.sum((q - mid) ** 2))  # noqa: E731
                q = min(sols, key=cost)
            else:
                q, err = _ik.solve(residual, jacobian, prev, q_ref=prev if redundant else None,
                                   mid=mid, half_range=half)
                if err >= IK_TOLERANCE:
                    raise UnreachableKnotError(
                        f"{self._where(i, p)}: the numerical IK from knot {i}'s solution did not "
                        f"converge (residual {err:.3g}); the knot is probably out of reach or "
                        "on a singularity", tuple(p), index=i + 1)
                rev = np.array([k != "prismatic" for k in self.joint_kinds])
                q = np.where(rev, prev + wrap(q - prev), q)
            out[i] = q
            prev = q
        return out

    def _shift_to_limits(self, q: np.ndarray, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Shift each revolute joint's path by the multiple of 2 pi that fits its limits."""
        q = q.copy()
        for k in range(self.n_joints):
            if self.joint_kinds[k] == "prismatic" or not (np.isfinite(lo[k]) or np.isfinite(up[k])):
                continue
            mn, mx = float(q[:, k].min()), float(q[:, k].max())
            if mn >= lo[k] - 1e-12 and mx <= up[k] + 1e-12:
                continue
            for m in sorted(range(-3, 4), key=abs):
                s = 2 * np.pi * m
                if mn + s >= lo[k] - 1e-12 and mx + s <= up[k] + 1e-12:
                    q[:, k] += s
                    break
        return q

    def _verify(self, pts: np.ndarray, orient: np.ndarray | None, q: np.ndarray) -> None:
        """FK(IK) must meet every knot to :data:`IK_TOLERANCE` (names the first that fails)."""
        got = self.forward_kinematics(q)
        err = np.linalg.norm(got - pts, axis=1)
        bad = np.flatnonzero(err > IK_TOLERANCE)
        if bad.size:
            i = int(bad[0])
            raise KinematicsError(f"{self._where(i, pts[i])}: the joint values found put the tip "
                                  f"{err[i]:.3g} m away from it", tuple(pts[i]), index=i + 1)
        if orient is not None:
            phi = self.orientation(q)
            d = np.abs(wrap(phi - orient))
            bad = np.flatnonzero(d > IK_TOLERANCE)
            if bad.size:
                i = int(bad[0])
                raise KinematicsError(f"{self._where(i, pts[i])}: the tip's orientation is "
                                      f"{np.degrees(d[i]):.3g} deg off the requested one",
                                      tuple(pts[i]), index=i + 1)

    def _warn_flips(self, q: np.ndarray) -> None:
        """Warn where the elbow changes side between knots: the in-plane turn from link 1
        (joint 1 to joint 2) to link 2 (joint 2 to the next joint or the tip) changes sign."""
        if self.geometry is None or self.n_joints < 2 or self.joint_kinds[1] == "prismatic":
            return
        pts = self.joint_points(q)
        a, b = pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 1]
        side = np.sign(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        flips = [i for i in range(len(side) - 1) if side[i] * side[i + 1] < 0]
        if flips:
            pairs = ", ".join(f"{i + 1}-{i + 2}" for i in flips)
            warnings.warn(f"the IK branch flips between knots {pairs}: the elbow (joint "
                          f"{self.joint_names[1]!r}) passes a stretched or folded pose",
                          RobopathWarning, stacklevel=3)

    # ------------------------------------------------------------------ dynamics
    def torques(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                method: str = "pinocchio") -> np.ndarray:
        """Joint torques (forces for prismatic joints) by Pinocchio's RNEA, gravity included.

        Args:
            theta: joint values, (n,) or (k, n) [rad, m].
            dtheta: joint velocities, same shape [rad/s, m/s].
            ddtheta: joint accelerations, same shape [rad/s^2, m/s^2].
            method: ``"pinocchio"`` (RNEA, the reference) or ``"closed-form"``: the identified
                2R closed form where the arm has one (:attr:`dynamics2r`, verified against RNEA
                to 1e-10), RNEA otherwise.

        Returns:
            Torques of the planned joints, same shape [N m, N].
        """
        if method == "closed-form" and self.dynamics2r is not None:
            th, single = self._batch(theta)
            tau = self.dynamics2r.torques(th, np.asarray(dtheta, dtype=float).reshape(-1, 2),
                                          np.asarray(ddtheta, dtype=float).reshape(-1, 2))
            return tau[0] if single else tau
        th, single = self._batch(theta)
        v = np.asfortranarray(np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints).T)
        a = np.asfortranarray(np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints).T)
        tau = np.zeros((self.n_joints, len(th)), order="F")
        pin.rneaInParallel(1, self._pool, self._qs(th), v, a, tau)
        return tau[:, 0] if single else tau.T

    def torque_derivatives(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                           method: str = "pinocchio"
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Partial derivatives of :meth:`torques` with respect to the joint positions,
        velocities and accelerations.

        Pinocchio's ``computeRNEADerivatives`` (analytic) at each sample. Its derivatives refuse
        mimic joints: on a model with mimic joints they are central differences of
        :meth:`torques` instead (:attr:`torque_derivative_method` says which). With
        ``method = "closed-form"`` on a 2R arm, the identified closed form's analytic ones.

        Args:
            theta, dtheta, ddtheta: the planned joints' motion, (k, n) [rad, rad/s, rad/s^2].

        Returns:
            ``(dtau_dq, dtau_dv, dtau_da)``, each (k, n, n): entry ``[s, i, j]`` is the
            derivative of torque ``i`` with respect to joint ``j`` at sample ``s``
            [N m/rad, N m s/rad, N m s^2/rad; N/m... for prismatic joints].
        """
        th = np.atleast_2d(np.asarray(theta, dtype=float)).reshape(-1, self.n_joints)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        a = np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints)
        k, n = th.shape
        if method == "closed-form" and self.dynamics2r is not None:
            return self.dynamics2r.derivatives(th, v, a)
        if self.torque_derivative_method == "pinocchio":
            out = np.empty((3, k, n, n))
            model, data, rd = self.model, self.data, pin.computeRNEADerivatives
            qs = self._qs(th).T if any(self._continuous) else th
            try:
                for s in range(k):
                    out[0, s], out[1, s], out[2, s] = rd(model, data, qs[s], v[s], a[s])
                # The mass matrix is symmetric; Pinocchio fills at least its upper triangle.
                upper = np.triu(np.ones((n, n), dtype=bool))
                out[2] = np.where(upper, out[2], out[2].transpose(0, 2, 1))
                return out[0], out[1], out[2]
            except (RuntimeError, ValueError):  # mimic joints: not supported by Pinocchio
                self.torque_derivative_method = "finite differences"
        # Central differences, every direction in one batched RNEA call.
        eye = np.eye(n)
        step = 1e-6
        parts = []
        for which in range(3):
            base = [th, v, a]
            plus, minus = [], []
            for j in range(n):
                d = step * max(1.0, float(np.max(np.abs(base[which][:, j])))) * eye[j]
                up = [x.copy() for x in base]
                dn = [x.copy() for x in base]
                up[which] = up[which] + d
                dn[which] = dn[which] - d
                plus.append(up)
                minus.append(dn)
            stacked = [np.concatenate([p[i] for p in plus + minus]) for i in range(3)]
            tau = self.torques(*stacked).reshape(2, n, k, n)     # (+/-, direction, sample, torque)
            widths = np.array([2 * step * max(1.0, float(np.max(np.abs(base[which][:, j]))))
                               for j in range(n)])
            parts.append(((tau[0] - tau[1]) / widths[:, None, None]).transpose(1, 2, 0))
        return parts[0], parts[1], parts[2]

    def locked_torques(self, theta: np.ndarray, dtheta: np.ndarray,
                       ddtheta: np.ndarray) -> np.ndarray:
        """The torques the locked joints must hold, by RNEA on the full model.

        Args:
            theta, dtheta, ddtheta: the planned joints' motion, (k, n) [rad, rad/s, rad/s^2].

        Returns:
            (k, L) [N m, N], one column per :attr:`locked` joint, in its order.
        """
        names = list(self.locked)
        th = np.atleast_2d(np.asarray(theta, dtype=float))
        if not names:
            return np.zeros((len(th), 0))
        full = self._full_dyn
        q = self.full_configurations(th)
        v = np.zeros((len(th), full.nv))
        a = np.zeros((len(th), full.nv))
        for k, name in enumerate(self.joint_names):
            idx = full.joints[full.getJointId(name)].idx_v
            v[:, idx] = np.atleast_2d(dtheta)[:, k]
            a[:, idx] = np.atleast_2d(ddtheta)[:, k]
        tau = np.zeros((full.nv, len(th)), order="F")
        pin.rneaInParallel(1, self._full_pool, np.asfortranarray(q.T), np.asfortranarray(v.T),
                           np.asfortranarray(a.T), tau)
        cols = [full.joints[full.getJointId(n)].idx_v for n in names]
        return tau.T[:, cols]

    def tip_acceleration(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                         method: str = "pinocchio") -> np.ndarray:
        """The tip's linear (classical) acceleration: in the plane, or in the world for a
        non-planar arm.

        Gravity is not included (it is the acceleration of the point, eq. 2.46 without its
        gravity row).

        Args:
            theta: joint values, (n,) or (k, n) [rad, m].
            dtheta: joint velocities, same shape.
            ddtheta: joint accelerations, same shape.
            method: ``"pinocchio"``: Pinocchio's frame classical acceleration, one call per
                sample (the reference); ``"closed-form"``: the 2R formula (eq. 2.46) on the
                geometry read from the model, vectorised (15-40 times faster; the optimisers
                use it, and the tests check it equals Pinocchio's to 1e-9). Arms other than
                two revolute joints always use Pinocchio.

        Returns:
            Acceleration vectors, (d,) or (k, d) [m/s^2], d = :attr:`tip_dim`.
        """
        if method not in ("pinocchio", "closed-form"):
            raise ValueError(f"method must be 'pinocchio' or 'closed-form', got {method!r}")
        th, single = self._batch(theta)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        a = np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints)
        g = self.geometry
        if method == "closed-form" and g is not None and g.two_link is not None:
            tl = g.two_link
            pa = tl.offset1 + tl.sign1 * th[:, 0]
            pb = pa + tl.sign2 * th[:, 1] + tl.offset2
            w1 = tl.sign1 * v[:, 0]
            w12 = w1 + tl.sign2 * v[:, 1]
            al1 = tl.sign1 * a[:, 0]
            al12 = al1 + tl.sign2 * a[:, 1]
            ca, sa, cb, sb = np.cos(pa), np.sin(pa), np.cos(pb), np.sin(pb)
            res = np.stack([
                -tl.l1 * (sa * al1 + ca * w1 ** 2) - tl.l2 * (sb * al12 + cb * w12 ** 2),
                tl.l1 * (ca * al1 - sa * w1 ** 2) + tl.l2 * (cb * al12 - sb * w12 ** 2)], axis=1)
            return res[0] if single else res
        out = np.empty((len(th), 3))
        model, data, fid = self.model, self.data, self._fid
        fk, acc = pin.forwardKinematics, pin.getFrameClassicalAcceleration
        for i in range(len(th)):
            fk(model, data, self._q(th[i]), v[i], a[i])
            out[i] = acc(model, data, fid, _LWA).linear
        res = out if g is None else g.vectors_to_plane(out)
        return res[0] if single else res

    def tip_acceleration_derivatives(self, theta: np.ndarray, dtheta: np.ndarray,
                                     ddtheta: np.ndarray
                                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Derivatives of the closed-form 2R tip acceleration (eq. 2.46) with respect to the
        joint positions, velocities and accelerations, each (k, 2, 2) (``[s, axis, joint]``),
        or None for arms other than two revolute joints."""
        g = self.geometry
        if g is None or g.two_link is None:
            return None
        tl = g.two_link
        th, _ = self._batch(theta)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        a = np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints)
        s1, s2 = tl.sign1, tl.sign2
        pa = tl.offset1 + s1 * th[:, 0]
        pb = pa + s2 * th[:, 1] + tl.offset2
        w1 = s1 * v[:, 0]
        w12 = w1 + s2 * v[:, 1]
        al1 = s1 * a[:, 0]
        al12 = al1 + s2 * a[:, 1]
        ca, sa, cb, sb = np.cos(pa), np.sin(pa), np.cos(pb), np.sin(pb)
        l1, l2 = tl.l1, tl.l2
        k = len(th)
        # Partial derivatives in the in-plane variables (angle, rate, acceleration of each link).
        x_pa, x_pb = -l1 * (ca * al1 - sa * w1 ** 2), -l2 * (cb * al12 - sb * w12 ** 2)
        y_pa, y_pb = -l1 * (sa * al1 + ca * w1 ** 2), -l2 * (sb * al12 + cb * w12 ** 2)
        x_w1, x_w12 = -2 * l1 * ca * w1, -2 * l2 * cb * w12
        y_w1, y_w12 = -2 * l1 * sa * w1, -2 * l2 * sb * w12
        x_a1, x_a12 = -l1 * sa, -l2 * sb
        y_a1, y_a12 = l1 * ca, l2 * cb

        def chain(xa, xb, ya, yb):
            out = np.empty((k, 2, 2))
            out[:, 0, 0], out[:, 0, 1] = s1 * (xa + xb), s2 * xb
            out[:, 1, 0], out[:, 1, 1] = s1 * (ya + yb), s2 * yb
            return out

        return (chain(x_pa, x_pb, y_pa, y_pb), chain(x_w1, x_w12, y_w1, y_w12),
                chain(x_a1, x_a12, y_a1, y_a12))

    def tip_velocity(self, theta: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
        """The tip's linear velocity, J(q) qdot: in the plane, or in the world for a non-planar
        arm, (k, d) [m/s] (closed form for two revolute joints, Pinocchio's Jacobian else)."""
        th, single = self._batch(theta)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        g = self.geometry
        if g is not None and g.two_link is not None:
            tl = g.two_link
            pa = tl.offset1 + tl.sign1 * th[:, 0]
            pb = pa + tl.sign2 * th[:, 1] + tl.offset2
            w1 = tl.sign1 * v[:, 0]
            w12 = w1 + tl.sign2 * v[:, 1]
            res = np.stack([-tl.l1 * np.sin(pa) * w1 - tl.l2 * np.sin(pb) * w12,
                            tl.l1 * np.cos(pa) * w1 + tl.l2 * np.cos(pb) * w12], axis=1)
        else:
            jac = self.jacobian(th)
            res = np.einsum("kdn,kn->kd", jac.reshape(len(th), self.tip_dim, self.n_joints), v)
        return res[0] if single else res

    # ------------------------------------------------------------------ limits
    def urdf_limits(self) -> dict[str, list[tuple[float, float] | None]]:
        """Limits of the planned joints as written in the URDF, in SI units.

        A joint whose limits are all zero (lower = upper = 0, velocity = 0, effort = 0, as in
        example-robot-data's double pendulum) has no usable limits: they are reported as absent,
        with a :class:`RobopathWarning`, never as hard limits. Likewise a zero velocity or effort
        limit alone is treated as absent. Continuous joints have no position limits.

        Returns:
            ``{"position": [...], "velocity": [...], "torque": [...]}``, one ``(lower, upper)``
            pair or ``None`` per planned joint [rad or m, rad/s or m/s, N m or N].
        """
        out: dict[str, list[tuple[float, float] | None]] = {"position": [], "velocity": [],
                                                              "torque": []}
        for name, kind in zip(self.joint_names, self.joint_kinds):
            raw = self._raw_limits.get(name, {})
            lower, upper = raw.get("lower"), raw.get("upper")
            vel, eff = raw.get("velocity"), raw.get("effort")
            ignored = []
            if kind != "continuous" and lower is not None and upper is not None and upper > lower:
                out["position"].append((lower, upper))
            else:
                out["position"].append(None)
                if kind != "continuous" and (lower is not None or upper is not None):
                    ignored.append(f"position [{lower}, {upper}]")
            for key, value in (("velocity", vel), ("torque", eff)):
                if value is not None and value > 0:
                    out[key].append((-value, value))
                else:
                    out[key].append(None)
                    if value is not None:
                        ignored.append(f"{'effort' if key == 'torque' else key} {value}")
            if ignored:
                warnings.warn(f"{self.urdf_path}: joint {name!r} has unusable URDF limits "
                              f"({', '.join(ignored)}); treated as absent", RobopathWarning,
                              stacklevel=2)
        return out

    @property
    def locked_user(self) -> dict[str, float]:
        """The locked joints' positions in user units (deg for revolute joints, m prismatic)."""
        # 12 significant digits: the user's 30 deg comes back as 30, not 29.999999999999996.
        return {n: (v if n in self._prismatic else float(f"{np.degrees(v):.12g}"))
                for n, v in self.locked.items()}

    @property
    def locked_units(self) -> dict[str, str]:
        """The locked joints' user units: ``"m"`` for prismatic joints, ``"deg"`` otherwise."""
        return {n: ("m" if n in self._prismatic else "deg") for n in self.locked}

    def to_user(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., n) in SI to user units: degrees for revolute joints, m for prismatic."""
        return to_user(values, "position", self.joint_units)

    def from_user(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., n) in user units to SI (degrees to radians for revolute joints)."""
        return to_si(values, "position", self.joint_units)

    def describe(self) -> dict[str, Any]:
        """The arm as plain data: joints, kinds, locked joints, mimics, plane, reach, limits."""
        g = self.geometry
        out: dict[str, Any] = {
            "name": self.name, "urdf": str(self.urdf_path), "movable": list(self.movable),
            "joints": list(self.joint_names), "joint_kinds": list(self.joint_kinds),
            "joint_units": list(self.joint_units), "tip": self.tip_name,
            "tip_offset": self.tip_offset, "payload": self.payload,
            "locked": self.locked_user, "locked_mimics": list(self.locked_mimics),
            "locked_units": self.locked_units,
            "mimics": {m.joint: {"follows": m.directing, "multiplier": m.multiplier,
                                 "offset": m.offset} for m in self.mimics.values()},
            "gravity": self.gravity.tolist(), "planar": g is not None,
        }
        if g is None:
            out["not_planar"] = self.planar_error
        else:
            out["plane"] = "".join(g.labels)
            out["plane_axes"] = [g.e1.tolist(), g.e2.tolist()]
            out["plane_labels"] = list(g.labels)
            out["base"] = g.to_plane(np.zeros(3)).tolist()
            out["joint1"] = g.origin.tolist()
            out["reach"] = g.reach
            if g.two_link is not None:
                out["link_lengths"] = [g.two_link.l1, g.two_link.l2]
        limits = {}
        for name, u in zip(self.joint_names, self.joint_units):
            raw = self._raw_limits.get(name, {})
            if raw:  # user units: deg, deg/s (m, m/s for prismatic joints), N m (N)
                limits[name] = {k: (float(to_user(v, "position" if k in ("lower", "upper") else
                                                  "velocity", u)) if k != "effort" else v)
                                for k, v in raw.items()}
        out["urdf_limits"] = limits
        return out

    # ------------------------------------------------------------------ visualisation support
    def full_configurations(self, theta: np.ndarray) -> np.ndarray:
        """Configurations of the FULL model: locked joints at their values, planned at ``theta``.

        Args:
            theta: planned joint values, (k, n) [rad, m].

        Returns:
            (k, full_model.nq); the reduced -> full map goes by joint name (mimic joints have
            no coordinates of their own).
        """
        full = self.full_model
        q0 = self._q_locked.copy()

        def put(q: np.ndarray, name: str, value: np.ndarray | float) -> None:
            jm = full.joints[full.getJointId(name)]
            if jm.nq == 2:  # unbounded revolute: (cos, sin)
                q[..., jm.idx_q] = np.cos(value)
                q[..., jm.idx_q + 1] = np.sin(value)
            else:  # RobotModel only plans and locks 1-DOF joints
                q[..., jm.idx_q] = value

        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        q = np.repeat(q0[None, :], len(theta), axis=0)
        for j, name in enumerate(self.joint_names):
            put(q, name, theta[:, j])
        return q

    def tip_height(self, theta: np.ndarray) -> float:
        """The tip's coordinate along the plane's normal (constant in a planar motion) [m]."""
        g = self.require_planar()
        return float(self.tip_world(np.asarray(theta, dtype=float)) @ g.normal)

    def visual_model(self, package_dirs: Sequence[str]):
        """The URDF's visual geometry (a Pinocchio GeometryModel) on the FULL model.

        A visual whose mesh file cannot be found (resolved as Pinocchio does: ``package://`` and
        ``model://`` URIs and relative paths in ``package_dirs``, ``file://`` and absolute paths
        as they are) is drawn instead with its link's collision geometry (the primitives and the
        meshes that are found), or, for a link without one, with a cylinder from the link's
        origin to each child joint (radius 10 % of its length, at least 5 mm; a 20 mm sphere for
        a link without child joints). Each such link gets one :class:`RobopathWarning` line
        naming the link and the missing file.

        Args:
            package_dirs: folders searched for ``package://`` and relative mesh paths.

        Returns:
            The ``pinocchio.GeometryModel`` of the visuals.

        Raises:
            URDFError: a mesh file that exists cannot be loaded (names the folders searched).
        """
        import math
        import os
        import xml.etree.ElementTree as ET

        dirs = [str(d) for d in package_dirs]
        path = Path(self.urdf_path)

        def resolve(uri: str) -> str | None:
            """The file a mesh URI names, as Pinocchio's retrieveResourcePath finds it."""
            if "://" in uri:
                scheme, rest = uri.split("://", 1)
                if scheme == "file":
                    return rest if Path(rest).is_file() else None
                if scheme not in ("package", "model"):
                    return None
                candidates = [os.path.join(d, rest) for d in dirs]
            elif os.path.isabs(uri):
                candidates = [uri]
            else:
                candidates = [os.path.join(d, uri) for d in dirs]
            return next((c for c in candidates if Path(c).is_file()), None)

        def mesh_uri(element: ET.Element) -> str | None:
            mesh = element.find("geometry/mesh")
            return None if mesh is None else mesh.get("filename", "")

        def usable(element: ET.Element) -> bool:
            uri = mesh_uri(element)
            return element.find("geometry") is not None and (uri is None or resolve(uri))

        def cylinder(d: np.ndarray, material: ET.Element | None) -> ET.Element:
            """A visual cylinder from the link's origin to ``d`` (URDF cylinders lie along z)."""
            length = float(np.linalg.norm(d))
            u = d / length
            pitch, yaw = math.acos(max(-1.0, min(1.0, float(u[2])))), math.atan2(u[1], u[0])
            visual = ET.Element("visual")
            mid = 0.5 * d
            ET.SubElement(visual, "origin", xyz=" ".join(f"{v:.17g}" for v in mid),
                          rpy=f"0 {pitch:.17g} {yaw:.17g}")
            geometry = ET.SubElement(visual, "geometry")
            ET.SubElement(geometry, "cylinder", radius=f"{max(0.1 * length, 0.005):.17g}",
                          length=f"{length:.17g}")
            if material is not None:
                visual.append(material)
            return visual

        def patched() -> str | None:
            """The URDF with every missing visual mesh replaced (None: nothing is missing)."""
            try:
                root = ET.fromstring(self.urdf_xml)
            except ET.ParseError:  # pragma: no cover - the URDF was checked when loaded
                return None
            changed = False
            for link in root.findall("link"):
                visuals = link.findall("visual")
                missing = [v for v in visuals if mesh_uri(v) is not None and not resolve(mesh_uri(v))]
                if not missing:
                    continue
                changed = True
                name = link.get("name", "?")
                material = missing[0].find("material")
                replacement = []
                for col in link.findall("collision"):
                    if usable(col):
                        vis = ET.Element("visual")
                        for child in col:
                            if child.tag in ("origin", "geometry"):
                                vis.append(child)
                        if material is not None:
                            vis.append(material)
                        replacement.append(vis)
                if replacement:
                    how = "its collision geometry"
                else:
                    offsets = []
                    for joint in root.findall("joint"):
                        parent = joint.find("parent")
                        if parent is None or parent.get("link") != name:
                            continue
                        origin = joint.find("origin")
                        xyz = (origin.get("xyz") if origin is not None else None) or "0 0 0"
                        try:
                            d = np.array([float(v) for v in xyz.split()], dtype=float)
                        except ValueError:
                            continue
                        if d.shape == (3,) and np.linalg.norm(d) > 1e-6:
                            offsets.append(d)
                    if offsets:
                        replacement = [cylinder(d, material) for d in offsets]
                        how = (f"a cylinder to its child joint{'s' if len(offsets) > 1 else ''}"
                               " (no collision geometry)")
                    else:
                        vis = ET.Element("visual")
                        ET.SubElement(ET.SubElement(vis, "geometry"), "sphere", radius="0.02")
                        if material is not None:
                            vis.append(material)
                        replacement = [vis]
                        how = "a 20 mm sphere (no collision geometry, no child joint)"
                at = list(link).index(missing[0])
                for v in missing:
                    link.remove(v)
                for k, vis in enumerate(replacement):
                    link.insert(at + k, vis)
                files = ", ".join(dict.fromkeys(mesh_uri(v) for v in missing))
                warnings.warn(f"link {name}: mesh {files} not found (searched in: "
                              f"{', '.join(dirs) or 'no folder'}); drawn with {how}",
                              RobopathWarning, stacklevel=3)
            return ET.tostring(root, encoding="unicode") if changed else None

        xml = patched()
        try:
            with quiet_stderr():
                if xml is None and path.is_file() and path.suffix.lower() == ".urdf":
                    return pin.buildGeomFromUrdf(self.full_model, str(path),
                                                 pin.GeometryType.VISUAL, package_dirs=dirs)
                return pin.buildGeomFromUrdfString(self.full_model, xml or self.urdf_xml,
                                                   pin.GeometryType.VISUAL, package_dirs=dirs)
        except (ValueError, RuntimeError) as err:  # Pinocchio: "Mesh ... could not be found."
            raise URDFError(f"{path}: cannot load the visual geometry ({err}); package:// URIs "
                            f"and relative mesh paths are searched in: {', '.join(dirs)}",
                            str(path), file=str(path)) from None

    def meshcat_visualizer(self, viewer, package_dirs: Sequence[str], root: str = "robot",
                           mesh_object=None):
        """Pinocchio's MeshcatVisualizer for the full model, loaded into a meshcat ``viewer``.

        Args:
            viewer: a ``meshcat.Visualizer`` (or one of its sub-paths).
            package_dirs: folders searched for meshes.
            root: the scene node the robot is loaded under.
            mesh_object: optional ``f(mesh_file, rgba, override)`` giving the meshcat
                ``(geometry, material)`` of a visual's resolved mesh file (``rgba``: its colour;
                ``override``: the URDF gives it a material), or None to let Pinocchio load the
                file (e.g. :meth:`robopath.output.meshes.MeshLibrary.meshcat_object`).

        Returns:
            The ``pinocchio.visualize.MeshcatVisualizer``; ``display(q)`` takes full-model
            configurations (:meth:`full_configurations`).
        """
        from pinocchio.visualize import MeshcatVisualizer

        class _Visualizer(MeshcatVisualizer):
            def loadViewerGeometryObject(self, geometry_object, geometry_type, color=None):
                mesh_path = getattr(geometry_object, "meshPath", "")
                if mesh_object is not None and mesh_path and Path(mesh_path).is_file():
                    rgba = geometry_object.meshColor if color is None else color
                    obj = mesh_object(mesh_path, [float(c) for c in rgba],
                                      bool(geometry_object.overrideMaterial or color is not None))
                    if obj is not None:
                        node = self.viewer[self.getViewerNodeName(geometry_object, geometry_type)]
                        node.set_object(*obj)
                        return
                super().loadViewerGeometryObject(geometry_object, geometry_type, color)

        viz = _Visualizer(self.full_model, collision_model=None,
                          visual_model=self.visual_model(package_dirs))
        viz.initViewer(viewer=viewer)
        viz.loadViewerModel(rootNodeName=root)
        return viz

    def __repr__(self) -> str:
        g = self.geometry
        links = ""
        if g is not None and g.two_link is not None:
            links = f"l1={g.two_link.l1:.4g} m, l2={g.two_link.l2:.4g} m, "
        return (f"RobotModel({self.name!r}, joints={self.joint_names}, tip={self.tip_name!r}, "
                f"{links}payload={self.payload:g} kg)")


def package_dirs(urdf: str | Path | None = None) -> list[str]:
    """Folders searched for a URDF's meshes, as ROS resolves ``package://NAME/...``.

    The URDF's own folder (relative mesh paths), the parent of the nearest folder above the URDF
    that holds a ``package.xml`` (where ``package://`` resolves, e.g. example-robot-data's
    share folder), the folders of ``ROS_PACKAGE_PATH``, and the installed example-robot-data's
    share folder. Nothing else: not an arbitrary parent such as a shared temporary folder.

    Args:
        urdf: the URDF file (optional).

    Returns:
        Existing folders, most specific first, without duplicates.
    """
    import os
    from importlib.metadata import PackageNotFoundError, distribution

    dirs: list[str] = []
    if urdf is not None:
        here = Path(urdf).resolve().parent
        dirs.append(str(here))
        for parent in [here, *here.parents]:
            if (parent / "package.xml").is_file():
                dirs.append(str(parent.parent))
                break
    dirs += [d for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    try:
        share = Path(str(distribution("example-robot-data").locate_file("cmeel.prefix/share")))
        dirs.append(str(share))
    except PackageNotFoundError:  # pragma: no cover - a dependency
        pass
    return [d for d in dict.fromkeys(dirs) if Path(d).is_dir()]


def load_robot(urdf: str | Path, **kwargs) -> RobotModel:
    """Load an arm from a URDF; keyword arguments as :class:`RobotModel`."""
    return RobotModel(urdf, **kwargs)
