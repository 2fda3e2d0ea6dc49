"""Obstacles and the arm's clearance to them, on Pinocchio's collision models and coal.

The arm's collision geometry is the URDF's ``<collision>`` elements (``buildGeomFromUrdf``); a
moving link that has none gets a capsule from its joint to the next joint (or to the tip frame
for the last link), of radius ``max(0.01, min(0.05, 0.1 * length))`` m (:data:`AUTO_RADIUS`);
a link with neither collision geometry nor length (a bare frame) gets nothing. Obstacles are coal
shapes fixed in the world (:class:`Obstacle`). Distances are coal's, between every arm geometry
and every obstacle (negative when they overlap, as coal's signed distance reports it).

:meth:`ClearanceModel.lever_arms` gives, per planned joint, ``R_j``: the farthest any collision
geometry beyond joint j can be from joint j's origin, whatever the configuration (1 for a
prismatic joint), so no point of the arm moves faster than ``sum_j |qdot_j| R_j``; the clearance
constraint (:mod:`robopath.constraints.clearance`) certifies its sampling with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence

import coal
import numpy as np
import pinocchio as pin

from ..exceptions import URDFError
from ..obstacles import label as obstacle_label
from ..obstacles import rpy_matrix

if TYPE_CHECKING:  # pragma: no cover
    from .model import RobotModel

__all__ = ["Obstacle", "ClearanceModel", "AUTO_RADIUS", "Clearance",
           "obstacles_from_dicts", "attach_obstacles", "clearance_violation"]


def AUTO_RADIUS(length: float) -> float:  # noqa: N802 - a documented rule, named as a constant
    """Radius of the capsule given to a link without collision geometry [m]."""
    return max(0.01, min(0.05, 0.1 * length))


@dataclass(frozen=True)
class Obstacle:
    """A fixed obstacle in the world frame.

    Attributes:
        shape: ``box`` | ``sphere`` | ``cylinder`` | ``capsule``.
        size: see :data:`SHAPES` [m].
        position: its centre in the world frame [m].
        rpy: its orientation (roll, pitch, yaw) [rad].
        name: an optional name.
        index: its 0-based index in the config.
    """

    shape: str
    size: tuple[float, ...]
    position: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    name: str | None = None
    index: int = 0

    @property
    def label(self) -> str:
        """How messages name it: its name, else ``obstacle <index>``."""
        return obstacle_label(self.name, self.index)

    @property
    def key(self) -> int | str:
        """How the result JSON names it: its name, else its 0-based index."""
        return self.name if self.name else self.index

    def geometry(self) -> "coal.CollisionGeometry":
        """The coal shape."""
        s = self.size
        if self.shape == "box":
            return coal.Box(*s)
        if self.shape == "sphere":
            return coal.Sphere(s[0])
        if self.shape == "cylinder":
            return coal.Cylinder(s[0], s[1])
        if self.shape == "capsule":
            return coal.Capsule(s[0], s[1])
        raise ValueError(f"unknown obstacle shape {self.shape!r}")

    @property
    def bounding_radius(self) -> float:
        """The radius of the least sphere about its centre that holds it [m]."""
        s = self.size
        if self.shape == "box":           # coal's box takes the side lengths
            return 0.5 * math.sqrt(s[0] ** 2 + s[1] ** 2 + s[2] ** 2)
        if self.shape == "sphere":
            return s[0]
        if self.shape == "cylinder":      # radius, length
            return math.hypot(s[0], 0.5 * s[1])
        return s[0] + 0.5 * s[1]          # capsule: radius, length of its axis

    def placement(self) -> pin.SE3:
        """Its pose in the world frame."""
        return pin.SE3(rpy_matrix(self.rpy), np.asarray(self.position, dtype=float))

    def to_dict(self) -> dict:
        """User units: metres and degrees."""
        return {"shape": self.shape, "size": list(self.size), "position": list(self.position),
                "rpy": [math.degrees(v) for v in self.rpy], "name": self.name}


def obstacles_from_dicts(items: Sequence[dict]) -> list[Obstacle]:
    """Obstacles from their user-unit dicts (a config's ``[[obstacles]]``: m, deg)."""
    return [Obstacle(o["shape"], tuple(float(v) for v in o["size"]),
                     tuple(float(v) for v in o["position"]),
                     tuple(math.radians(float(v)) for v in o.get("rpy") or (0.0, 0.0, 0.0)),
                     o.get("name"), i) for i, o in enumerate(items)]


@dataclass
class Clearance:
    """The least distance between the arm and the obstacles.

    Attributes:
        min: the least distance found [m] (attained at ``time``).
        bound: a certified lower bound of the true least distance [m] (``min - tol`` at worst).
        link: the arm link (URDF link name) concerned.
        obstacle: the obstacle (its :attr:`Obstacle.key`).
        obstacle_label: the obstacle as messages name it.
        time: when [s] (None for a single configuration).
        evaluations: distance queries made (configurations).
    """

    min: float
    bound: float
    link: str
    obstacle: int | str
    obstacle_label: str
    time: float | None = None
    evaluations: int = 0


class ClearanceModel:
    """The arm's collision geometry and the obstacles, for distance queries.

    Args:
        robot: the arm.
        obstacles: the obstacles.
        package_dirs: folders searched for collision meshes.

    Raises:
        URDFError: the collision geometry cannot be loaded.
    """

    def __init__(self, robot: "RobotModel", obstacles: Sequence[Obstacle],
                 package_dirs: Sequence[str] = (), clearance_limit: float = 0.0) -> None:
        self.robot = robot
        self.obstacles = list(obstacles)
        full = robot.full_model
        self.model = full
        self.data = full.createData()
        path = robot.urdf_path
        from .urdf_file import quiet_stderr

        from . import memory

        given = memory.geometry(str(path), "collision", full)   # rp.plan(model=, geometry=)
        try:
            with quiet_stderr():
                if given is not None:
                    geom = given
                elif path.is_file() and path.suffix.lower() == ".urdf":
                    geom = pin.buildGeomFromUrdf(full, str(path), pin.GeometryType.COLLISION,
                                                 package_dirs=list(package_dirs))
                else:
                    geom = pin.buildGeomFromUrdfString(full, robot.urdf_xml,
                                                       pin.GeometryType.COLLISION,
                                                       package_dirs=list(package_dirs))
        except (ValueError, RuntimeError) as err:
            raise URDFError(f"{path}: cannot load the collision geometry ({err})", str(path),
                            file=str(path)) from None
        self._add_capsules(geom)
        self.n_arm = geom.ngeoms
        self.links = [full.frames[o.parentFrame].name for o in geom.geometryObjects]
        #: Obstacles out of the arm's reach (:meth:`_out_of_reach`), left out of every query,
        #: and the least distance any point of the arm keeps from them [m] (inf: none).
        self.skipped: list[Obstacle] = []
        self.skipped_distance = math.inf
        self._out_of_reach(geom, clearance_limit)
        for ob in self.obstacles:
            geom.addGeometryObject(pin.GeometryObject(f"robopath_obstacle_{ob.index}", 0, 0,
                                                      ob.placement(), ob.geometry()))
        self.pairs = []
        for a in range(self.n_arm):
            for k in range(len(self.obstacles)):
                geom.addCollisionPair(pin.CollisionPair(a, self.n_arm + k))
                self.pairs.append((a, k))
        self.geom = geom
        self.gdata = pin.GeometryData(geom)
        for req in self.gdata.distanceRequests:
            req.enable_signed_distance = True
            # GJK's default tolerance (1e-6) leaves distances ~1e-7 m off and dependent on the
            # previous query (its warm start): too coarse for the sparse optimiser's
            # differences of the clearance (steps of 1e-6 rad).
            req.gjk_tolerance = 1e-12
        self.auto_capsules = list(self._auto)
        self._radius = self._reach_factors()

    def _out_of_reach(self, geom: pin.GeometryModel, limit: float) -> None:
        """Leave out the obstacles no point of the arm can come within ``limit`` [m] of.

        Each arm geometry sweeps at most a ball: a geometry fixed in the world (no planned
        joint moves it) its own bounding sphere; one moved by the planned joints, the sphere
        about the origin of the first planned joint above it (fixed: the joints above it are
        locked) of radius the levers down to the geometry plus the geometry's reach (as
        :meth:`lever_arms`). An obstacle is out of reach when its bounding sphere is farther
        than ``limit`` from every such ball. The nearest obstacle is always kept (the clearance
        is then the distance to it). The revolute mimics that follow planned joints move too
        (each the root of the geometry below it, like a planned joint). Not applied with a
        prismatic planned or mimic joint (a stroke lengthens the levers without a bound known
        here).
        """
        robot, full = self.robot, self.model
        if len(self.obstacles) < 2 or any(k == "prismatic" for k in robot.joint_kinds) or \
                any(m.kind == "prismatic" for m in robot.followers.values()):
            return
        q = robot.full_configurations(np.zeros((1, robot.n_joints)))[0]
        data = full.createData()
        pin.forwardKinematics(full, data, q)
        gdata = pin.GeometryData(geom)
        pin.updateGeometryPlacements(full, data, geom, gdata)
        # The joints that move: the planned ones and the (revolute) mimics that follow them.
        planned = {full.getJointId(name) for name in [*robot.joint_names, *robot.followers]}
        lever = {j: float(np.linalg.norm(full.jointPlacements[j].translation))
                 for j in range(1, full.njoints)}
        for name, value in robot.locked.items():
            if robot.locked_units.get(name) == "m":
                lever[full.getJointId(name)] += abs(value)
        centres, radii = [], []
        for g, o in enumerate(geom.geometryObjects[:self.n_arm]):
            shape = o.geometry
            shape.computeLocalAABB()
            local = np.asarray(shape.aabb_center, dtype=float)
            root, p, chain, walked = None, o.parentJoint, 0.0, 0.0
            while p > 0:       # the first planned joint above (root-most), and the levers
                if p in planned:
                    root, chain = p, walked
                walked += lever[p]
                p = full.parents[p]
            if root is None:   # fixed in the world
                centres.append(gdata.oMg[g].act(local))
                radii.append(float(shape.aabb_radius))
            else:
                reach = float(np.linalg.norm(o.placement.act(local))) + float(shape.aabb_radius)
                centres.append(np.asarray(data.oMi[root].translation, dtype=float))
                radii.append(chain + reach)
        centres, radii = np.array(centres), np.array(radii)
        gaps = []
        for ob in self.obstacles:
            d = np.linalg.norm(centres - np.asarray(ob.position, dtype=float), axis=1)
            gaps.append(float(np.min(d - radii)) - ob.bounding_radius)
        gaps = np.array(gaps)
        far = gaps > limit
        far[int(np.argmin(gaps))] = False
        if far.any():
            self.skipped = [ob for ob, f in zip(self.obstacles, far) if f]
            self.skipped_distance = float(np.min(gaps[far]))
            self.obstacles = [ob for ob, f in zip(self.obstacles, far) if not f]

    def lever_arms(self, knots: np.ndarray) -> np.ndarray:
        """``R_j`` per planned joint [m] (1 for a prismatic joint), for a trajectory whose
        prismatic joints stay within ``max |knots|`` (they lengthen the levers beyond them).

        Args:
            knots: the trajectory's joint values (k, n) bounding its prismatic joints' strokes
                [rad, m].
        """
        radius = self._radius.copy()
        if self._prismatic_planned:
            q = np.abs(np.atleast_2d(knots)).max(axis=0)
            extra = float(sum(q[k] for k in self._prismatic_planned))
            radius = np.where(radius > 0, radius + extra, radius)
            for k in self._prismatic_planned:
                radius[k] = 1.0
        q = np.abs(np.atleast_2d(knots)).max(axis=0)
        for m in self.robot.followers.values():  # a mimic moves with its directing joint
            k = self.robot.joint_names.index(m.directing)
            if m.kind == "prismatic":  # it slides |m| qdot fast and lengthens the levers
                stroke = abs(m.multiplier) * float(q[k]) + abs(m.offset)
                radius = np.where(radius > 0, radius + stroke, radius)
                radius[k] += abs(m.multiplier)
            else:
                radius[k] += abs(m.multiplier) * float(np.max(radius))
        return radius

    # ------------------------------------------------------------------ construction
    def _add_capsules(self, geom: pin.GeometryModel) -> None:
        """A capsule for every moving link that has no collision geometry (module docstring)."""
        full = self.model
        has = {o.parentJoint for o in geom.geometryObjects}
        data = full.createData()
        pin.framesForwardKinematics(full, data, pin.neutral(full))
        tip = self.robot.model.frames[self.robot._fid]
        tip_world = None
        if full.existFrame(tip.name):
            tip_world = data.oMf[full.getFrameId(tip.name)].translation
        self._auto = []
        for j in range(1, full.njoints):
            if j in has:
                continue
            children = [c for c in range(1, full.njoints) if full.parents[c] == j]
            if children:
                end_local = full.jointPlacements[children[0]].translation
            elif tip_world is not None and full.frames[full.getFrameId(tip.name)].parentJoint == j:
                end_local = data.oMi[j].actInv(tip_world)
            else:
                continue
            length = float(np.linalg.norm(end_local))
            if length < 1e-6:
                continue
            axis = end_local / length
            z = np.array([0.0, 0.0, 1.0])
            v = np.cross(z, axis)
            if np.linalg.norm(v) < 1e-12:
                rot = np.eye(3) if axis[2] > 0 else np.diag([1.0, -1.0, -1.0])
            else:
                rot = pin.exp3(v / np.linalg.norm(v) * math.acos(max(-1.0, min(1.0, axis[2]))))
            body = next((f for f in range(full.nframes) if full.frames[f].parentJoint == j
                         and full.frames[f].type == pin.FrameType.BODY), 0)
            radius = AUTO_RADIUS(length)
            geom.addGeometryObject(pin.GeometryObject(
                f"{full.frames[body].name}_robopath_capsule", j, body,
                pin.SE3(rot, 0.5 * end_local), coal.Capsule(radius, length)))
            self._auto.append((full.frames[body].name, radius, length))

    def _reach_factors(self) -> np.ndarray:
        """``R_j`` per planned joint (module docstring), configuration-independent."""
        full = self.model
        robot = self.robot
        n = robot.n_joints
        out = np.zeros(n)
        planned = [full.getJointId(name) for name in robot.joint_names]
        extent = []
        for o in self.geom.geometryObjects[:self.n_arm]:
            g = o.geometry
            g.computeLocalAABB()
            centre = o.placement.act(np.asarray(g.aabb_center, dtype=float))
            extent.append((o.parentJoint, float(np.linalg.norm(centre)) + float(g.aabb_radius)))
        lever = {j: float(np.linalg.norm(full.jointPlacements[j].translation))
                 for j in range(1, full.njoints)}
        stroke = {j: 0.0 for j in range(1, full.njoints)}
        for name, value in robot.locked.items():
            jid = full.getJointId(name)
            if name in robot.locked_units and robot.locked_units[name] == "m":
                stroke[jid] = abs(value)
        for k, jid in enumerate(planned):
            if robot.joint_kinds[k] == "prismatic":
                out[k] = 1.0
                continue
            best = 0.0
            for parent, reach in extent:
                chain, p = 0.0, parent
                while p > jid:  # walk up to joint jid: sum the levers on the way
                    chain += lever[p] + stroke[p]
                    p = full.parents[p]
                if p == jid:
                    best = max(best, chain + reach)
            out[k] = best
        self._prismatic_planned = [k for k in range(n) if robot.joint_kinds[k] == "prismatic"]
        self._planned_ids = planned
        return out

    # ------------------------------------------------------------------ queries
    def pair_distances(self, theta: np.ndarray) -> np.ndarray:
        """Distance of every (arm geometry, obstacle) pair, (k, P) [m], at joint values (k, n)."""
        theta = np.atleast_2d(np.asarray(theta, dtype=float))
        qs = self.robot.full_configurations(theta)
        out = np.empty((len(qs), len(self.pairs)))
        for i, q in enumerate(qs):
            pin.computeDistances(self.model, self.data, self.geom, self.gdata, q)
            out[i] = [r.min_distance for r in self.gdata.distanceResults]
        return out

    def distances(self, theta: np.ndarray) -> np.ndarray:
        """The least distance over every pair, (k,) [m]."""
        if not self.pairs:
            return np.full(len(np.atleast_2d(theta)), np.inf)
        return self.pair_distances(theta).min(axis=1)

    def closest(self, theta: np.ndarray) -> Clearance:
        """The least distance at one configuration, with the link and obstacle concerned."""
        d = self.pair_distances(np.asarray(theta, dtype=float)[None])[0]
        p = int(np.argmin(d))
        a, k = self.pairs[p]
        ob = self.obstacles[k]
        return Clearance(float(d[p]), float(d[p]), self.links[a], ob.key, ob.label, None, 1)


def attach_obstacles(robot: "RobotModel", items: Sequence[dict],
                     clearance_limit: float = 0.0) -> "ClearanceModel":
    """Build the clearance model of ``robot`` for obstacles in user units and attach it
    (those out of reach by more than ``clearance_limit`` [m] left out:
    :attr:`ClearanceModel.skipped`)."""
    from .visuals import package_dirs

    model = ClearanceModel(robot, obstacles_from_dicts(items), package_dirs(robot.urdf_path),
                           clearance_limit)
    robot.clearance_model = model
    return model


def clearance_violation(info: dict[str, Any], lower: float) -> str:
    """The violation line of a clearance below its limit, saying what the re-check found.

    The certified re-check reports the least distance it found (``min``, attained at ``time``)
    and a certified lower bound of the true least distance (``bound``); the limit is violated
    when the bound is below it. Three findings, said as such:

    * ``min < 0``: the arm overlaps the obstacle at ``time`` (it collides);
    * ``0 <= min < lower``: the arm comes closer than the limit, without touching;
    * ``min >= lower > bound``: every distance found holds the limit, but the certificate cannot
      rule out a closer approach between the samples (within its tolerance).

    Args:
        info: the clearance's certificate (``min``, ``bound`` [m], ``time`` [s], ``link``,
            ``obstacle_label``), as the re-check records it.
        lower: the clearance limit [m].

    Returns:
        One line, starting ``clearance:``.
    """
    found, bound, t = float(info["min"]), float(info["bound"]), info.get("time")
    when = "" if t is None else f" at t = {float(t):.4g} s"
    pair = f"link {info['link']!r} and {info['obstacle_label']}"
    if found < 0:
        return (f"clearance: min {found:.6g} m < lower limit {lower:.6g} m{when} ({pair} "
                f"overlap: the arm collides; certified lower bound {bound:.6g} m)")
    if found < lower:
        return (f"clearance: min {found:.6g} m < lower limit {lower:.6g} m{when} ({pair}: "
                f"closer than the limit, not touching; certified lower bound {bound:.6g} m)")
    return (f"clearance: certified lower bound {bound:.6g} m < lower limit {lower:.6g} m "
            f"({pair}: the least distance found, {found:.6g} m{when}, holds the limit, but a "
            "closer approach between the samples is not ruled out)")
