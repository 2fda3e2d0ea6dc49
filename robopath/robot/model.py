"""The robot model (thesis ch. 2): any serial arm from a URDF, on Pinocchio.

A :class:`RobotModel` loads a URDF (``<mimic>`` joints honoured), keeps the *planned* joints —
any number, root to tip — and locks every other movable joint at a given position with
``pinocchio.buildReducedModel`` (a locked directing joint locks its mimics with it). This module
holds the model, its reduction, its plane and its forward kinematics (plane coordinates for a
planar arm, world coordinates otherwise, the orientation in the plane, Jacobians), vectorised
over many samples; the model's other jobs live beside it, one module each:

- inverse kinematics of planar arms: :mod:`robopath.robot.ik` (closed form for two revolute
  joints, thesis eq. 2.27-2.36, and for three with a given tip orientation; damped least
  squares elsewhere; the branch and the +-360 degree shifts chosen to fit the position limits);
- joint torques by Pinocchio's RNEA, their derivatives, the locked joints' holding torques and
  the tip's acceleration and velocity: :mod:`robopath.robot.dynamics`;
- the URDF's joint limits and the user units: :mod:`robopath.robot.joint_limits`;
- the arm as plain data (``robopath info``): :mod:`robopath.robot.info`;
- the visual geometry as plain data for drawing: :mod:`robopath.robot.visuals`.

The arm is *planar* when its planned revolute joints turn about parallel axes and its prismatic
joints slide perpendicular to them (tested on the tip frame's Jacobian at several
configurations, mimic joints included); Cartesian paths need a planar arm, joint-space paths
(``curve = "joints"``) take any serial chain. The plane and its axes: :mod:`robopath.robot.plane`.

Angles are radians and everything is SI inside robopath; degrees only at the edges.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import (FrameNameError, JointNameError, NotPlanarError, RobopathWarning,
                          URDFError)
from .dynamics import Dynamics
from .ik import IK_TOLERANCE, InverseKinematics  # noqa: F401 - IK_TOLERANCE: re-exported
from .inertia import inertia_problem, massless_joints
from .info import Description
from .joint_limits import JointLimits
from .plane import (PlanarGeometry, TwoLink, axis_label, default_plane, parse_plane,
                    plane_value)
from .tree import LinkTree, default_tip, link_length_problem, tip_chain
from .urdf_file import check_urdf_file, check_urdf_text, mimics, quiet_stderr, urdf_joint_limits
from . import visuals as _visuals
from .visuals import VisualGeometry, package_dirs

__all__ = ["RobotModel", "load_robot", "joint_kind", "package_dirs", "IK_TOLERANCE"]

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_CONTINUOUS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
               "JointModelRevoluteUnboundedUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}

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


class RobotModel(InverseKinematics, Dynamics, JointLimits, Description):
    """A serial arm taken from a URDF, with N planned joints.

    Its inverse kinematics, dynamics, limits and description come from the mixins of
    :mod:`~robopath.robot.ik`, :mod:`~robopath.robot.dynamics`,
    :mod:`~robopath.robot.joint_limits` and :mod:`~robopath.robot.info`.

    Args:
        urdf: the URDF file (with ``urdf_xml``: the name used in messages).
        joints: the planned joints, root to tip; default (``None``): the first two movable
            joints, or every movable joint when ``all_joints`` is true.
        tip: the frame that follows the path; default: the chain's last frame. In a tree that
            branches among the movable joints (:mod:`robopath.robot.tree`) a given tip also
            chooses the default joints (the first two movable joints on its chain), and a
            default that would be a guess is a :class:`FrameNameError` naming the branches.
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
        strict_tip: raise :class:`FrameNameError` where the default tip would be a guess
            between branches; False: use the guess and keep the sentence in
            :attr:`tip_problem` (``robopath info``).

    Raises:
        URDFError: the file is missing or is not URDF XML that Pinocchio accepts.
        JointNameError: a joint name does not exist, is not movable, or cannot be planned.
        FrameNameError: the tip frame does not exist, or (``strict_tip``) is not given where
            the tree branches and robopath would have to guess it.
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
        strict_tip: bool = True,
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
        tree = LinkTree(full)
        too_long = link_length_problem(tree)
        if too_long:
            raise URDFError(f"{path}: {too_long[0]}", too_long[1], file=where)
        #: Where the URDF's tree branches among the movable joints (:mod:`robopath.robot.tree`).
        self.forks = tree.forks
        joints_given = joints is not None
        if joints is None and tip is not None and not all_joints and tree.forks and \
                full.existFrame(tip):
            chain = tip_chain(tree, full, tip, movable)
            if len(chain) < 2:
                raise JointNameError(f"{path}: robot.tip = {tip!r} is moved by {len(chain)} "
                                     f"movable joint(s) ({', '.join(chain) or 'none'}); a "
                                     "Cartesian path needs at least two", tip, file=where)
            joints = chain[:2]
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
        # Torques are always reported: the bodies the planned joints move must be physical;
        # one that only the locked joints' holding torques use is a warning.
        moved = {int(i) for n in joints for i in full.subtrees[full.getJointId(n)]}
        unphysical = inertia_problem(full, moved)
        if unphysical:
            raise URDFError(f"{path}: {unphysical}", unphysical, file=where)
        others = inertia_problem(full, set(range(1, full.njoints)) - moved)
        if others:
            import warnings

            warnings.warn(f"{path}: {others}; the locked joints' holding torques use it",
                          RobopathWarning, stacklevel=2)
        try:
            model = pin.buildReducedModel(full, sorted(lock_ids), q_ref) if lock_ids else full.copy()
        except (ValueError, RuntimeError) as err:
            raise URDFError(f"{path}: cannot lock joints {sorted(self.locked)} ({err})",
                            sorted(self.locked), file=where) from None
        self.joint_names = joints
        self._jids = [model.getJointId(n) for n in joints]
        # Tip frame.
        self.tip_problem: str | None = None
        if tip is None:
            guess = model.frames[model.nframes - 1].name
            if all_joints and not joints_given:  # a joint-space path: the tip only reports
                tip = guess                      # (the chain's last frame, as before)
            else:
                tip, self.tip_problem = default_tip(tree, full, joints, joints_given, guess)
            if self.tip_problem and strict_tip:
                raise FrameNameError(f"{path}: {self.tip_problem}", guess, file=where)
            fid = model.getFrameId(tip)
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
        #: Planned joints (by position) that move no mass: "whole" subtree, or their own "part".
        self.massless = massless_joints(model, self._jids)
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
        self.elbow_used: str | None = None      # the IK branch the last knots took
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
                value = plane_value(normal)
                fits = (f"robot.plane = \"{value}\" (or a sign variant such as "
                        f"\"{value[0]}-{value[1]}\")" if value is not None else
                        "no pair of world axes: leave robot.plane unset (the in-plane axes are "
                        f"then {' and '.join(default_plane(normal)[2])})")
                raise NotPlanarError(
                    f"{self.urdf_path}: robot.plane = {plane!r} is not the arm's plane: its "
                    f"joints turn about {axis_label(normal)} "
                    f"{[round(float(c), 6) + 0.0 for c in normal]}, so the plane is {fits}",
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
        """The URDF's visual geometry on the FULL model (:func:`robopath.robot.visuals.visual_model`).

        Args:
            package_dirs: folders searched for ``package://`` and relative mesh paths.

        Returns:
            The ``pinocchio.GeometryModel`` of the visuals.
        """
        return _visuals.visual_model(self, package_dirs)

    def visuals(self, package_dirs: Sequence[str]) -> list[VisualGeometry]:
        """The URDF's visual geometry as plain data (:func:`robopath.robot.visuals.visual_geometries`).

        Args:
            package_dirs: folders searched for ``package://`` and relative mesh paths.

        Returns:
            One :class:`~robopath.robot.visuals.VisualGeometry` per visual, in the URDF's order.
        """
        return _visuals.visual_geometries(self, package_dirs)

    def visual_placements(self, visuals: Sequence[VisualGeometry],
                          theta: np.ndarray) -> np.ndarray:
        """World placements of the visuals for planned joint values.

        Args:
            visuals: from :meth:`visuals`.
            theta: planned joint values, (k, n) [rad, m] (locked joints at their values).

        Returns:
            (k, len(visuals), 4, 4) homogeneous transforms [m], without the visuals' scale.
        """
        return _visuals.visual_placements(self, visuals, self.full_configurations(theta))

    def __repr__(self) -> str:
        g = self.geometry
        links = ""
        if g is not None and g.two_link is not None:
            links = f"l1={g.two_link.l1:.4g} m, l2={g.two_link.l2:.4g} m, "
        return (f"RobotModel({self.name!r}, joints={self.joint_names}, tip={self.tip_name!r}, "
                f"{links}payload={self.payload:g} kg)")


def load_robot(urdf: str | Path, **kwargs) -> RobotModel:
    """Load an arm from a URDF; keyword arguments as :class:`RobotModel`."""
    return RobotModel(urdf, **kwargs)
