"""The robot model (thesis ch. 2): kinematics and dynamics of a planar arm from its URDF, on Pinocchio.

This is the only module that imports Pinocchio. A :class:`RobotModel` loads any URDF, keeps the two
*planned* joints (revolute, parallel axes) and locks every other movable joint at a given position
with ``pinocchio.buildReducedModel``. It then provides, vectorised over many samples:

- forward kinematics of the tip in the arm's plane and the in-plane Jacobian (Pinocchio);
- inverse kinematics of the 2R arm in closed form (thesis eq. 2.27-2.36) with the link lengths and
  angle offsets read from the model, the first knot on the configured elbow, every later knot on the
  solution nearest the previous one, unwrapped so the angles are continuous;
- reach and singularity checks (Appendix B.3: det J = l1 l2 sin(theta2));
- joint torques by Pinocchio's RNEA (``rneaInParallel``, gravity included) and the tip's linear
  (classical) acceleration from Pinocchio's frame accelerations.

Angles are radians and everything is SI inside robopath; degrees only at the edges.

The arm's plane is the plane perpendicular to the planned joints' common axis ``n``. Plane
coordinates are ``(p . e1, p . e2)`` of a world point ``p``, with ``e1`` the first of the world's x, y,
z axes that is not parallel to ``n``, projected on the plane, and ``e2 = n x e1``. For the SCARA
(``n`` = z) they are the base frame's x and y.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import (
    ElbowError,
    FrameNameError,
    RobopathWarning,
    JointNameError,
    NotPlanarError,
    SingularKnotError,
    UnreachableKnotError,
    URDFError,
)

__all__ = ["RobotModel", "PlanarGeometry", "RobopathWarning", "load_robot"]

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
_CONTINUOUS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ",
               "JointModelRevoluteUnboundedUnaligned"}
_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}


@dataclass(frozen=True)
class PlanarGeometry:
    """The 2R geometry of the planned joints, read from the model at the zero configuration.

    Attributes:
        normal: the joints' common axis in the world frame (unit vector).
        e1: first in-plane axis in the world frame (unit vector).
        e2: second in-plane axis, ``normal x e1`` (unit vector).
        origin: joint 1's axis in plane coordinates [m].
        l1: distance from joint 1's axis to joint 2's axis in the plane [m].
        l2: distance from joint 2's axis to the tip in the plane [m].
        offset1: angle of link 1 (joint 1 to joint 2) in the plane at zero configuration [rad].
        offset2: angle of link 2 relative to link 1 at zero configuration [rad].
        sign2: +1 when joint 2's axis points along ``normal`` (joint 1's axis), -1 when it
            points the opposite way (then a positive joint 2 angle turns link 2 clockwise in the
            plane); the in-plane relative angle of link 2 is ``offset2 + sign2 * theta2``.
    """

    normal: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    origin: np.ndarray
    l1: float
    l2: float
    offset1: float
    offset2: float
    sign2: float = 1.0

    def to_plane(self, p: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` [m] to plane coordinates ``(..., 2)`` [m]."""
        p = np.asarray(p, dtype=float)
        return np.stack([p @ self.e1, p @ self.e2], axis=-1)

    def vectors_to_plane(self, v: np.ndarray) -> np.ndarray:
        """World vectors ``(..., 3)`` to their in-plane components ``(..., 2)``."""
        return self.to_plane(v)


def _check_urdf_file(path: Path) -> ET.Element:
    """Check that ``path`` exists and is URDF XML; return the XML root."""
    if not path.is_file():
        raise URDFError(f"URDF file not found: {path}", str(path), file=str(path))
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise URDFError(f"{path}: malformed URDF XML ({err})", str(path), file=str(path)) from None
    if root.tag != "robot":
        raise URDFError(f"{path}: not a URDF file (root element <{root.tag}>, expected <robot>)",
                        root.tag, file=str(path))
    return root


def _urdf_joint_limits(source: Path | str) -> dict[str, dict[str, float]]:
    """The ``<limit>`` of every joint as written in the URDF (SI units), read with yourdfpy.

    Pinocchio turns URDF limits into its own defaults (e.g. infinite for a missing one), so the
    raw values are read from the file: robopath must tell "0" from "absent".

    Args:
        source: the URDF file, or its text (already checked to be URDF XML).

    Returns:
        ``{joint name: {"lower", "upper", "velocity", "effort"}}`` with the attributes present.
    """
    import io

    import yourdfpy

    handle = io.StringIO(source) if isinstance(source, str) else str(source)
    urdf = yourdfpy.URDF.load(handle, build_scene_graph=False, load_meshes=False,
                              load_collision_meshes=False)
    out: dict[str, dict[str, float]] = {}
    for name, joint in urdf.joint_map.items():
        if joint.limit is None:
            continue
        out[name] = {key: float(getattr(joint.limit, key)) for key in
                     ("lower", "upper", "velocity", "effort")
                     if getattr(joint.limit, key, None) is not None}
    return out


def _plane_axes(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    for axis in np.eye(3):
        e1 = axis - (axis @ normal) * normal
        if np.linalg.norm(e1) > 1e-6:
            e1 = e1 / np.linalg.norm(e1)
            return e1, np.cross(normal, e1)
    raise AssertionError("unreachable")  # pragma: no cover


class RobotModel:
    """A planar two-joint arm taken from a URDF.

    Args:
        urdf: the URDF file (with ``urdf_xml``: the name used in messages).
        joints: the two planned joints, root to tip; default: the first two movable joints.
        tip: the frame that follows the path; default: the chain's last frame.
        locked: positions of the other movable joints [rad for revolute, m for prismatic];
            default 0.
        payload: point mass at the tip [kg] (the thesis's m3).
        tip_offset: offset of the tip point in the tip frame [m], for URDFs whose last frame sits
            on a joint axis (e.g. example-robot-data's double pendulum).
        singularity_tolerance: a knot is singular when ``|sin(theta2)|`` is below this [-].
        urdf_xml: the URDF's text, when it does not come from a file (e.g. from SCARA.DAT).
        locked_units: ``"si"`` (``locked`` in rad and m) or ``"user"`` (deg for revolute
            joints, m for prismatic ones, as in a config).

    Raises:
        URDFError: the file is missing or is not URDF XML that Pinocchio accepts.
        JointNameError: a joint name does not exist, is not movable, or cannot be planned.
        FrameNameError: the tip frame does not exist.
        NotPlanarError: the planned joints are not revolute with parallel axes.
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
    ) -> None:
        path = Path(urdf)
        if urdf_xml is None:
            _check_urdf_file(path)
            self.urdf_xml = path.read_text(encoding="utf-8", errors="replace")
        else:
            try:
                ET.fromstring(urdf_xml)
            except ET.ParseError as err:
                raise URDFError(f"{path}: malformed URDF XML ({err})", str(path),
                                file=str(path)) from None
            self.urdf_xml = urdf_xml
        self.urdf_path = path
        self.singularity_tolerance = float(singularity_tolerance)
        try:
            if urdf_xml is None:
                full = pin.buildModelFromUrdf(str(path))
            else:
                full = pin.buildModelFromXML(urdf_xml)
        except (ValueError, RuntimeError) as err:  # Pinocchio reports parse errors as bare ValueError
            raise URDFError(f"{path}: Pinocchio cannot read this URDF ({err})", str(path),
                            file=str(path)) from None
        self.full_model = full
        self.name = full.name
        movable = [full.names[i] for i in range(1, full.njoints) if full.joints[i].nv > 0]
        if joints is None:
            if len(movable) < 2:
                raise JointNameError(f"{path}: the URDF has {len(movable)} movable joint(s); "
                                     "two revolute joints are needed", movable, file=str(path))
            joints = movable[:2]
        joints = list(joints)
        if len(joints) != 2:
            raise JointNameError(f"{path}: robot.joints must name exactly two planned joints, "
                                 f"got {joints}", joints, file=str(path))
        for name in joints:
            if not full.existJointName(name):
                raise JointNameError(f"{path}: robot.joints: no joint named {name!r} "
                                     f"(movable joints: {', '.join(movable)})", name, file=str(path))
            if name not in movable:
                raise JointNameError(f"{path}: robot.joints: joint {name!r} is not movable "
                                     f"(movable joints: {', '.join(movable)})", name, file=str(path))
        if joints[0] == joints[1]:
            raise JointNameError(f"{path}: robot.joints names {joints[0]!r} twice", joints,
                                 file=str(path))
        ids = [full.getJointId(n) for n in joints]
        if ids[0] > ids[1]:
            raise JointNameError(f"{path}: robot.joints must be ordered root to tip, got {joints}",
                                 joints, file=str(path))
        for name, jid in zip(joints, ids):
            kind = full.joints[jid].shortname()
            if kind not in _REVOLUTE | _CONTINUOUS:
                raise NotPlanarError(f"{path}: planned joint {name!r} is {kind}, not revolute",
                                     name, file=str(path))
        # Lock every other movable joint.
        locked = dict(locked or {})
        for name in locked:
            if not full.existJointName(name) or name not in movable:
                raise JointNameError(f"{path}: robot.locked: no movable joint named {name!r} "
                                     f"(movable joints: {', '.join(movable)})", name, file=str(path))
            if name in joints:
                raise JointNameError(f"{path}: robot.locked: {name!r} is a planned joint", name,
                                     file=str(path))
        if locked_units not in ("si", "user"):
            raise ValueError(f"locked_units must be 'si' or 'user', got {locked_units!r}")
        self._prismatic = {n for n in movable
                           if full.joints[full.getJointId(n)].shortname() in _PRISMATIC}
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
                                     name, file=str(path))
        model = pin.buildReducedModel(full, lock_ids, q_ref) if lock_ids else full.copy()
        self.locked = {n: float(locked.get(n, 0.0)) for n in movable if n not in joints}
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
                                     f"(frames: {', '.join(names)})", tip, file=str(path))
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
        if self.payload:
            point = pin.Inertia(self.payload, np.zeros(3), np.zeros((3, 3)))
            model.inertias[self._tip_joint] = model.inertias[self._tip_joint] + placement.act(point)
        self.model = model
        self.data = model.createData()
        self._pool = pin.ModelPool(model, 1)
        self._continuous = [model.joints[j].shortname() in _CONTINUOUS for j in self._jids]
        if model.nv != 2:
            raise NotPlanarError(f"{path}: after locking the other joints the model has "
                                 f"{model.nv} degrees of freedom, expected 2", model.nv,
                                 file=str(path))
        self.geometry = self._planar_geometry(path)
        self._raw_limits = _urdf_joint_limits(path if urdf_xml is None else urdf_xml)

    # ------------------------------------------------------------------ geometry
    def _planar_geometry(self, path: Path) -> PlanarGeometry:
        q = self._q(np.zeros(2))
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        axes = []
        for k, jid in enumerate(self._jids):
            jac = pin.getJointJacobian(self.model, self.data, jid, pin.ReferenceFrame.WORLD)
            w = jac[3:, k]
            axes.append(w / np.linalg.norm(w))
        if np.linalg.norm(np.cross(axes[0], axes[1])) > 1e-9:
            raise NotPlanarError(f"{path}: planned joints {self.joint_names} are not parallel "
                                 f"(axes {np.round(axes[0], 6).tolist()} and "
                                 f"{np.round(axes[1], 6).tolist()})", self.joint_names,
                                 file=str(path))
        normal = axes[0]
        e1, e2 = _plane_axes(normal)
        to_plane = lambda p: np.array([p @ e1, p @ e2])  # noqa: E731
        c1 = to_plane(self.data.oMi[self._jids[0]].translation)
        c2 = to_plane(self.data.oMi[self._jids[1]].translation)
        tip = to_plane(self.data.oMf[self._fid].translation)
        d1, d2 = c2 - c1, tip - c2
        l1, l2 = float(np.hypot(*d1)), float(np.hypot(*d2))
        if l1 < 1e-9 or l2 < 1e-9:
            raise NotPlanarError(f"{path}: degenerate arm: in-plane link lengths l1={l1:.6g} m, "
                                 f"l2={l2:.6g} m (is the tip frame on joint 2's axis? set "
                                 "robot.tip_offset)", (l1, l2), file=str(path))
        a1 = float(np.arctan2(d1[1], d1[0]))
        a2 = float(np.arctan2(d2[1], d2[0])) - a1
        sign2 = 1.0 if float(axes[0] @ axes[1]) > 0 else -1.0  # antiparallel axes
        return PlanarGeometry(normal, e1, e2, c1, l1, l2, a1, a2, sign2)

    # ------------------------------------------------------------------ helpers
    def _q(self, theta: np.ndarray) -> np.ndarray:
        """Planned joint angles (2,) [rad] to a Pinocchio configuration vector."""
        if not any(self._continuous):
            return np.asarray(theta, dtype=float)
        q = []
        for value, unbounded in zip(theta, self._continuous):
            q.extend([np.cos(value), np.sin(value)] if unbounded else [value])
        return np.asarray(q)

    def _qs(self, theta: np.ndarray) -> np.ndarray:
        """Many angle pairs (k, 2) to configurations (nq, k), Fortran order for the pool."""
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

    @staticmethod
    def _batch(theta: np.ndarray) -> tuple[np.ndarray, bool]:
        theta = np.asarray(theta, dtype=float)
        single = theta.ndim == 1
        return np.atleast_2d(theta), single

    # ------------------------------------------------------------------ kinematics
    def forward_kinematics(self, theta: np.ndarray) -> np.ndarray:
        """Tip position in the plane.

        Args:
            theta: joint angles, (2,) or (k, 2) [rad].

        Returns:
            Plane coordinates of the tip, (2,) or (k, 2) [m].
        """
        th, single = self._batch(theta)
        out = np.empty((len(th), 2))
        for i, row in enumerate(th):
            pin.framesForwardKinematics(self.model, self.data, self._q(row))
            out[i] = self.geometry.to_plane(self.data.oMf[self._fid].translation)
        return out[0] if single else out

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """In-plane Jacobian of the tip's position, d(x, y)/d(theta1, theta2).

        Args:
            theta: joint angles, (2,) or (k, 2) [rad].

        Returns:
            (2, 2) or (k, 2, 2) [m/rad].
        """
        th, single = self._batch(theta)
        out = np.empty((len(th), 2, 2))
        basis = np.stack([self.geometry.e1, self.geometry.e2])
        for i, row in enumerate(th):
            q = self._q(row)
            jac = pin.computeFrameJacobian(self.model, self.data, q, self._fid,
                                           pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            out[i] = basis @ jac[:3, :]
        return out[0] if single else out

    def jacobian_determinant(self, theta: np.ndarray) -> np.ndarray:
        """Closed-form determinant of the in-plane Jacobian, ``l1 l2 sin(theta2)`` (eq. B.14) [m^2].

        With offsets and an antiparallel joint 2 it is ``sign2 l1 l2 sin(offset2 + sign2 theta2)``.
        """
        th = np.asarray(theta, dtype=float)
        g = self.geometry
        return g.sign2 * g.l1 * g.l2 * np.sin(g.sign2 * th[..., 1] + g.offset2)

    def inverse_kinematics(self, points: np.ndarray, elbow: str = "positive",
                           previous: np.ndarray | None = None) -> np.ndarray:
        """Joint angles for a sequence of Cartesian knots (thesis eq. 2.27-2.36, KINMATIC).

        The first knot takes the solution whose second planned joint has the sign ``elbow``
        (unless ``previous`` is given); every later knot takes the solution nearest the previous
        knot's, and both angles are unwrapped so they are continuous along the path.

        Args:
            points: Cartesian knots in the plane, (k, 2) [m].
            elbow: ``"positive"`` or ``"negative"``: sign of the second planned joint at knot 1.
            previous: joint angles (2,) [rad] the first knot should be nearest to (optional).

        Returns:
            Joint angles, (k, 2) [rad].

        Raises:
            UnreachableKnotError: a knot is outside the reachable annulus (names the knot).
            SingularKnotError: a knot is on a singularity, det J = l1 l2 sin(theta2) = 0.
        """
        if elbow not in ("positive", "negative"):
            raise ValueError(f"elbow must be 'positive' or 'negative', got {elbow!r}")
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        g = self.geometry
        out = np.empty((len(pts), 2))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        inner, outer = abs(g.l1 - g.l2), g.l1 + g.l2
        for i, p in enumerate(pts):
            dx, dy = p - g.origin
            r2 = dx * dx + dy * dy
            c2 = (r2 - g.l1 ** 2 - g.l2 ** 2) / (2 * g.l1 * g.l2)       # eq. 2.29
            where = f"knot {i + 1} at ({p[0]:.4f}, {p[1]:.4f}) m"
            if abs(c2) > 1 + 1e-12:
                raise UnreachableKnotError(
                    f"{where} is out of reach: its distance {np.sqrt(r2):.4f} m from joint 1 is "
                    f"outside the arm's annulus [{inner:.4f}, {outer:.4f}] m", tuple(p), index=i + 1)
            c2 = min(1.0, max(-1.0, c2))
            s2abs = np.sqrt(1.0 - c2 * c2)                              # eq. 2.30
            if s2abs < self.singularity_tolerance:
                raise SingularKnotError(
                    f"{where} is singular: sin(theta2) = {s2abs:.3g}, det J = l1 l2 sin(theta2) = "
                    f"{g.l1 * g.l2 * s2abs:.3g} m^2 (the arm is fully stretched or folded)",
                    tuple(p), index=i + 1)
            candidates = []
            for s2 in (s2abs, -s2abs):
                th2 = np.arctan2(s2, c2)                                # eq. 2.31
                k1, k2 = g.l1 + g.l2 * c2, g.l2 * s2                     # eq. 2.33a
                th1 = np.arctan2(k1 * dy - k2 * dx, k1 * dx + k2 * dy)   # eq. 2.34-2.36
                candidates.append(np.array([th1 - g.offset1, g.sign2 * (th2 - g.offset2)]))
            if prev is None:
                # "positive" means the second planned joint is positive at the first knot.
                sign = 1.0 if elbow == "positive" else -1.0
                pick = next((c for c in candidates if sign * _wrap(c[1]) > 0), None)
                if pick is None:  # possible when the tip is offset from link 2's line
                    values = ", ".join(f"{np.degrees(_wrap(c[1])):+.2f}" for c in candidates)
                    raise ElbowError(
                        f"robot.elbow = {elbow!r}: at {where} no solution has joint "
                        f"{self.joint_names[1]!r} {elbow} (the two solutions: {values} deg); "
                        "choose the other elbow", elbow, index=i + 1)
                pick = np.array([_wrap(pick[0]), _wrap(pick[1])])
            else:
                unwrapped = [prev + _wrap(c - prev) for c in candidates]
                pick = min(unwrapped, key=lambda c: float(np.sum((c - prev) ** 2)))
            out[i] = pick
            prev = pick
        return out

    # ------------------------------------------------------------------ dynamics
    def torques(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray) -> np.ndarray:
        """Joint torques by Pinocchio's RNEA, gravity included.

        Args:
            theta: joint angles, (2,) or (k, 2) [rad].
            dtheta: joint velocities, same shape [rad/s].
            ddtheta: joint accelerations, same shape [rad/s^2].

        Returns:
            Torques of the planned joints, same shape [N m].
        """
        th, single = self._batch(theta)
        v = np.asfortranarray(np.atleast_2d(np.asarray(dtheta, dtype=float)).T)
        a = np.asfortranarray(np.atleast_2d(np.asarray(ddtheta, dtype=float)).T)
        tau = np.zeros((2, len(th)), order="F")
        pin.rneaInParallel(1, self._pool, self._qs(th), v, a, tau)
        return tau[:, 0] if single else tau.T

    def tip_acceleration(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                         method: str = "pinocchio") -> np.ndarray:
        """The tip's linear (classical) acceleration in the plane.

        Gravity is not included (it is the acceleration of the point, eq. 2.46 without its
        gravity row).

        Args:
            theta: joint angles, (2,) or (k, 2) [rad].
            dtheta: joint velocities, same shape [rad/s].
            ddtheta: joint accelerations, same shape [rad/s^2].
            method: ``"pinocchio"``: Pinocchio's frame classical acceleration, one call per
                sample (the reference); ``"closed-form"``: the 2R formula (eq. 2.46) on the
                geometry read from the model, vectorised (15-40 times faster; the
                optimisers use it, and the tests check it equals Pinocchio's to 1e-9).

        Returns:
            In-plane acceleration vectors, (2,) or (k, 2) [m/s^2].
        """
        th, single = self._batch(theta)
        v = np.atleast_2d(np.asarray(dtheta, dtype=float))
        a = np.atleast_2d(np.asarray(ddtheta, dtype=float))
        if method == "closed-form":
            g = self.geometry
            pa = th[:, 0] + g.offset1
            pb = pa + g.sign2 * th[:, 1] + g.offset2
            w1, w12 = v[:, 0], v[:, 0] + g.sign2 * v[:, 1]
            al1, al12 = a[:, 0], a[:, 0] + g.sign2 * a[:, 1]
            ca, sa, cb, sb = np.cos(pa), np.sin(pa), np.cos(pb), np.sin(pb)
            res = np.stack([
                -g.l1 * (sa * al1 + ca * w1 ** 2) - g.l2 * (sb * al12 + cb * w12 ** 2),
                g.l1 * (ca * al1 - sa * w1 ** 2) + g.l2 * (cb * al12 - sb * w12 ** 2)], axis=1)
            return res[0] if single else res
        if method != "pinocchio":
            raise ValueError(f"method must be 'pinocchio' or 'closed-form', got {method!r}")
        out = np.empty((len(th), 3))
        model, data, fid = self.model, self.data, self._fid
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        fk, acc = pin.forwardKinematics, pin.getFrameClassicalAcceleration
        for i in range(len(th)):
            fk(model, data, self._q(th[i]), v[i], a[i])
            out[i] = acc(model, data, fid, frame).linear
        res = self.geometry.vectors_to_plane(out)
        return res[0] if single else res

    # ------------------------------------------------------------------ limits
    def urdf_limits(self) -> dict[str, list[tuple[float, float] | None]]:
        """Limits of the planned joints as written in the URDF, in SI units.

        A joint whose limits are all zero (lower = upper = 0, velocity = 0, effort = 0, as in
        example-robot-data's double pendulum) has no usable limits: they are reported as absent,
        with a :class:`RobopathWarning`, never as hard limits. Likewise a zero velocity or effort
        limit alone is treated as absent.

        Returns:
            ``{"position": [...], "velocity": [...], "torque": [...]}``, one ``(lower, upper)``
            pair or ``None`` per planned joint [rad, rad/s, N m].
        """
        out: dict[str, list[tuple[float, float] | None]] = {"position": [], "velocity": [],
                                                              "torque": []}
        for name in self.joint_names:
            raw = self._raw_limits.get(name, {})
            lower, upper = raw.get("lower"), raw.get("upper")
            vel, eff = raw.get("velocity"), raw.get("effort")
            ignored = []
            if lower is not None and upper is not None and upper > lower:
                out["position"].append((lower, upper))
            else:
                out["position"].append(None)
                if lower is not None or upper is not None:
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
        return {n: (v if n in self._prismatic else float(np.degrees(v)))
                for n, v in self.locked.items()}

    # ------------------------------------------------------------------ visualisation support
    def full_configurations(self, theta: np.ndarray) -> np.ndarray:
        """Configurations of the FULL model: locked joints at their values, planned at ``theta``.

        Args:
            theta: planned joint angles, (k, 2) [rad].

        Returns:
            (k, full_model.nq); the reduced -> full map goes by joint name.
        """
        full = self.full_model
        q0 = np.asarray(pin.neutral(full), dtype=float)

        def put(q: np.ndarray, name: str, value: np.ndarray | float) -> None:
            jm = full.joints[full.getJointId(name)]
            if jm.nq == 2:  # unbounded revolute: (cos, sin)
                q[..., jm.idx_q] = np.cos(value)
                q[..., jm.idx_q + 1] = np.sin(value)
            else:  # RobotModel only plans and locks 1-DOF joints
                q[..., jm.idx_q] = value

        for name, value in self.locked.items():
            put(q0, name, float(value))
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        q = np.repeat(q0[None, :], len(theta), axis=0)
        for j, name in enumerate(self.joint_names):
            put(q, name, theta[:, j])
        return q

    def tip_height(self, theta: np.ndarray) -> float:
        """The tip's coordinate along the plane's normal (constant in a planar motion) [m]."""
        pin.framesForwardKinematics(self.model, self.data, self._q(np.asarray(theta, dtype=float)))
        return float(self.data.oMf[self._fid].translation @ self.geometry.normal)

    def visual_model(self, package_dirs: Sequence[str]):
        """The URDF's visual geometry (a Pinocchio GeometryModel) on the FULL model.

        Args:
            package_dirs: folders searched for ``package://`` and relative mesh paths.

        Raises:
            URDFError: a mesh cannot be found or loaded (names the folders searched).
        """
        path = Path(self.urdf_path)
        try:
            if path.is_file() and path.suffix.lower() == ".urdf":
                return pin.buildGeomFromUrdf(self.full_model, str(path), pin.GeometryType.VISUAL,
                                             package_dirs=list(package_dirs))
            return pin.buildGeomFromUrdfString(self.full_model, self.urdf_xml,
                                               pin.GeometryType.VISUAL,
                                               package_dirs=list(package_dirs))
        except (ValueError, RuntimeError) as err:  # Pinocchio: "Mesh ... could not be found."
            raise URDFError(f"{path}: cannot load the visual geometry ({err}); package:// URIs "
                            f"and relative mesh paths are searched in: {', '.join(package_dirs)}",
                            str(path), file=str(path)) from None

    def meshcat_visualizer(self, viewer, package_dirs: Sequence[str], root: str = "robot"):
        """Pinocchio's MeshcatVisualizer for the full model, loaded into a meshcat ``viewer``.

        Args:
            viewer: a ``meshcat.Visualizer`` (or one of its sub-paths).
            package_dirs: folders searched for meshes.
            root: the scene node the robot is loaded under.

        Returns:
            The ``pinocchio.visualize.MeshcatVisualizer``; ``display(q)`` takes full-model
            configurations (:meth:`full_configurations`).
        """
        from pinocchio.visualize import MeshcatVisualizer

        viz = MeshcatVisualizer(self.full_model, collision_model=None,
                                visual_model=self.visual_model(package_dirs))
        viz.initViewer(viewer=viewer)
        viz.loadViewerModel(rootNodeName=root)
        return viz

    def __repr__(self) -> str:
        g = self.geometry
        return (f"RobotModel({self.name!r}, joints={self.joint_names}, tip={self.tip_name!r}, "
                f"l1={g.l1:.4g} m, l2={g.l2:.4g} m, payload={self.payload:g} kg)")


def _wrap(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap angles to (-pi, pi] [rad]."""
    return -((-np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi)


def load_robot(urdf: str | Path, **kwargs) -> RobotModel:
    """Load a planar arm from a URDF; keyword arguments as :class:`RobotModel`."""
    return RobotModel(urdf, **kwargs)
