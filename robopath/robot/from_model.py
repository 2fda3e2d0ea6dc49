"""Models users hold: a ``pinocchio.Model`` (or a ``RobotWrapper``'s) written back as URDF text.

robopath reads its arms from URDF: the joints' kinds, axes, origins and limits, the links'
inertials, the tree of links and fixed frames (tips, tool frames). A Pinocchio model built
from a URDF keeps all of it, so :func:`urdf_from_model` writes it out again and the rest of
robopath reads that text as any URDF (``mem:NAME`` in messages and results: the model came from
memory). The round trip is exact up to the printing of floats (17 significant digits): the
rebuilt model's joint placements, inertias and limits equal the given model's (a test compares
their RNEA).

What a URDF cannot say, or a model does not keep, is refused with one line naming it: joints
other than revolute (aligned or not, bounded or continuous) and prismatic (free-flyers,
spherical, planar, composite, mimic joints), and models without link frames (built by hand).
A model keeps no mimic relation unless it was built with ``mimic=True`` (then refused: give the
URDF), and no geometry: ``geometry=`` beside it (or a ``RobotWrapper``'s own collision and
visual models, :mod:`robopath.robot.memory`) gives clearance and the drawings their shapes;
without, clearance uses robopath's automatic capsules and animation needs the URDF file
(``urdf=`` beside ``model=``).
"""

from __future__ import annotations

import math
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from ..exceptions import RobotModelError

__all__ = ["urdf_from_model", "model_of", "MEMORY_PREFIX"]

#: How a model from memory is named where a URDF path would be (``mem:scara``).
MEMORY_PREFIX = "mem:"

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def model_of(obj: Any) -> "pin.Model":
    """The ``pinocchio.Model`` of ``obj``: a Model itself, or a ``RobotWrapper``'s ``model``.

    Raises:
        RobotModelError: anything else (one line naming the accepted types).
    """
    if isinstance(obj, pin.Model):
        return obj
    inner = getattr(obj, "model", None)
    if isinstance(inner, pin.Model) and hasattr(obj, "data"):     # a RobotWrapper
        return inner
    raise RobotModelError(f"model=: expected a pinocchio.Model or a pinocchio.RobotWrapper, "
                          f"got {type(obj).__name__}", type(obj).__name__)


def _f(x: float) -> str:
    return repr(float(x))


def _vec(v: Any) -> str:
    return " ".join(_f(x) for x in np.asarray(v, dtype=float).reshape(-1))


def _origin(placement: "pin.SE3") -> str:
    rpy = pin.rpy.matrixToRpy(placement.rotation)
    return f'<origin xyz="{_vec(placement.translation)}" rpy="{_vec(rpy)}"/>'


def _joint_kind(jmodel: Any, name: str) -> tuple[str, tuple[float, float, float]]:
    """URDF type and axis of a Pinocchio joint model."""
    short = jmodel.shortname()
    if short.startswith("JointModelMimic"):
        raise RobotModelError(f"model=: joint {name!r} is a mimic joint ({short}); a model "
                              "keeps mimic joints only when built with mimic=True and robopath "
                              "reads them from the URDF: give urdf= instead", name)
    for prefix, kind in (("JointModelRUB", "continuous"), ("JointModelR", "revolute"),
                         ("JointModelP", "prismatic")):
        if short.startswith(prefix):
            rest = short[len(prefix):]
            if rest in _AXES:
                return kind, _AXES[rest]
            break
    unaligned = {"JointModelRevoluteUnaligned": "revolute",
                 "JointModelRevoluteUnboundedUnaligned": "continuous",
                 "JointModelPrismaticUnaligned": "prismatic"}
    if short in unaligned:
        concrete = jmodel.extract() if hasattr(jmodel, "extract") else jmodel
        return unaligned[short], tuple(float(a) for a in np.asarray(concrete.axis).reshape(3))
    raise RobotModelError(f"model=: joint {name!r} is a {short}, which robopath cannot plan "
                          "(revolute and prismatic joints only)", name)


def urdf_from_model(model: "pin.Model") -> str:
    """The URDF text of a Pinocchio model built from a URDF (module docstring).

    Args:
        model: the model (its ``frames`` name the links and fixed frames).

    Returns:
        URDF XML: one link per body frame, one joint per joint and per fixed frame.

    Raises:
        RobotModelError: a joint URDF cannot express, or a model without link frames.
    """
    for j in range(1, model.njoints):      # what the joints are, before how they hang
        _joint_kind(model.joints[j], model.names[j])
    frames = model.frames
    bodies = [f for f in range(len(frames)) if frames[f].type == pin.FrameType.BODY]
    if not bodies or model.njoints > 1 and not any(
            frames[f].parentJoint > 0 for f in bodies):
        raise RobotModelError("model=: the model has no link frames (built by hand, not from a "
                              "URDF?): give urdf= (the URDF file) instead", model.name)
    # The body frame each joint moves (its child link): the one hanging on its joint frame.
    child_of: dict[int, int] = {}
    for f in bodies:
        up = frames[frames[f].parentFrame]
        if up.type == pin.FrameType.JOINT and frames[f].parentJoint > 0:
            child_of.setdefault(frames[f].parentJoint, f)
    for j, f in child_of.items():
        if not np.allclose(frames[f].placement.homogeneous, np.eye(4), atol=1e-12):
            raise RobotModelError(f"model=: link {frames[f].name!r} is not at its joint "
                                  f"{model.names[j]!r} (in a URDF a child link's frame is its "
                                  "joint's): give urdf= (the file) instead", frames[f].name)
    missing = [model.names[j] for j in range(1, model.njoints) if j not in child_of]
    if missing:
        raise RobotModelError(f"model=: joint {missing[0]!r} has no link frame (a model built "
                              "by hand?): give urdf= (the file) instead", missing[0])
    roots = [f for f in bodies if frames[f].parentJoint == 0 and frames[f].parentFrame == 0]
    if not roots or any(frames[frames[child_of[j]].parentFrame].parentFrame == 0
                        for j in child_of if model.parents[j] == 0):
        raise RobotModelError("model=: the model has no root link frame (built by hand, not "
                              "from a URDF?): give urdf= (the URDF file) instead", model.name)
    links, joints = [], []
    inertial_done: set[int] = set()
    for f in bodies:
        fr = frames[f]
        j = fr.parentJoint
        inertial = ""
        if j > 0 and child_of.get(j) == f and j not in inertial_done:
            inertial_done.add(j)
            inertia = model.inertias[j]
            local = fr.placement.inverse()        # joint frame -> link frame
            com = local.act(np.asarray(inertia.lever, dtype=float))
            rot = local.rotation @ np.asarray(inertia.inertia) @ local.rotation.T
            if inertia.mass > 0 or np.any(rot):
                inertial = (f'<inertial><origin xyz="{_vec(com)}" rpy="0 0 0"/>'
                            f'<mass value="{_f(inertia.mass)}"/>'
                            f'<inertia ixx="{_f(rot[0, 0])}" ixy="{_f(rot[0, 1])}" '
                            f'ixz="{_f(rot[0, 2])}" iyy="{_f(rot[1, 1])}" iyz="{_f(rot[1, 2])}" '
                            f'izz="{_f(rot[2, 2])}"/></inertial>')
        links.append(f"<link name={quoteattr(fr.name)}>{inertial}</link>")
        up = frames[fr.parentFrame]
        if fr.parentFrame == 0 or up.type == pin.FrameType.BODY:
            continue                              # the root link (on the universe)
        if up.type == pin.FrameType.JOINT:
            kind, axis = _joint_kind(model.joints[j], up.name)
            parent = frames[up.parentFrame]
            origin = parent.placement.inverse() * model.jointPlacements[j]
            jm = model.joints[j]
            if kind == "continuous":
                limit = (f'<limit effort="{_f(model.effortLimit[jm.idx_v])}" '
                         f'velocity="{_f(model.velocityLimit[jm.idx_v])}"/>')
            else:
                limit = (f'<limit lower="{_f(model.lowerPositionLimit[jm.idx_q])}" '
                         f'upper="{_f(model.upperPositionLimit[jm.idx_q])}" '
                         f'effort="{_f(model.effortLimit[jm.idx_v])}" '
                         f'velocity="{_f(model.velocityLimit[jm.idx_v])}"/>')
            joints.append(f"<joint name={quoteattr(up.name)} type=\"{kind}\">"
                          f"<parent link={quoteattr(parent.name)}/>"
                          f"<child link={quoteattr(fr.name)}/>{_origin(origin)}"
                          f'<axis xyz="{_vec(axis)}"/>{limit}</joint>')
        elif up.type == pin.FrameType.FIXED_JOINT:
            parent = frames[up.parentFrame]
            origin = parent.placement.inverse() * up.placement
            joints.append(f"<joint name={quoteattr(up.name)} type=\"fixed\">"
                          f"<parent link={quoteattr(parent.name)}/>"
                          f"<child link={quoteattr(fr.name)}/>{_origin(origin)}</joint>")
    # Operational frames (a tool point added in code): a fixed joint from the link of their
    # joint (whatever their parent frame) and an empty link each.
    for f in range(len(frames)):
        fr = frames[f]
        if fr.type != pin.FrameType.OP_FRAME:
            continue
        home = child_of.get(fr.parentJoint) if fr.parentJoint > 0 else \
            (roots[0] if roots else None)
        if home is None:
            raise RobotModelError(f"model=: frame {fr.name!r} hangs on no link", fr.name)
        parent = frames[home]
        links.append(f"<link name={quoteattr(fr.name)}/>")
        joints.append(f"<joint name={quoteattr(fr.name + '_robopath_fixed')} type=\"fixed\">"
                      f"<parent link={quoteattr(parent.name)}/><child link={quoteattr(fr.name)}/>"
                      f"{_origin(parent.placement.inverse() * fr.placement)}</joint>")
    if not math.isfinite(float(np.sum(model.gravity.linear))):
        raise RobotModelError("model=: its gravity is not finite", model.name)
    return (f"<robot name={quoteattr(model.name or 'robot')}>" + "".join(links) +
            "".join(joints) + "</robot>")
