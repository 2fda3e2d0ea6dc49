"""The robot's visual geometry as plain data, for drawing it (:mod:`robopath.output` draws it).

Pinocchio reads the URDF's visuals (:func:`visual_model`, with a stand-in for a mesh file that
cannot be found); :func:`visual_geometries` turns them into :class:`VisualGeometry` records —
name, mesh file or primitive shape and size, scale, colour, parent frame and joint, placement —
and :func:`visual_placements` gives each one's world placement for full-model configurations.
Nothing here draws: the meshcat scene is built from this data in
:mod:`robopath.output.robot_scene` (only ``robopath.output`` imports meshcat).
"""

from __future__ import annotations

import math
import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import RobopathWarning, URDFError
from .urdf_file import quiet_stderr


__all__ = ["VisualGeometry", "MESH_FILE_SUFFIXES", "package_dirs", "visual_geometries",
           "visual_model", "visual_placements"]

#: Mesh files a meshcat viewer reads itself; other mesh files are given as triangles.
MESH_FILE_SUFFIXES = (".dae", ".obj", ".stl")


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


def visual_model(robot: Any, package_dirs: Sequence[str]) -> Any:
    """The URDF's visual geometry (a Pinocchio GeometryModel) on the FULL model.

    A visual whose mesh file cannot be found (resolved as Pinocchio does: ``package://`` and
    ``model://`` URIs and relative paths in ``package_dirs``, ``file://`` and absolute paths
    as they are) is drawn instead with its link's collision geometry (the primitives and the
    meshes that are found), or, for a link without one, with a cylinder from the link's
    origin to each child joint (radius 10 % of its length, at least 5 mm; a 20 mm sphere for
    a link without child joints). Each such link gets one :class:`RobopathWarning` line
    naming the link and the missing file.

    Args:
        robot: the robot model.
        package_dirs: folders searched for ``package://`` and relative mesh paths.

    Returns:
        The ``pinocchio.GeometryModel`` of the visuals.

    Raises:
        URDFError: a mesh file that exists cannot be loaded (names the folders searched).
    """
    from . import memory

    given = memory.geometry(str(robot.urdf_path), "visual", robot.full_model)
    if given is not None:          # rp.plan(model=, geometry=): drawn as given
        return given
    dirs = [str(d) for d in package_dirs]
    path = Path(robot.urdf_path)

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
            root = ET.fromstring(robot.urdf_xml)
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
                return pin.buildGeomFromUrdf(robot.full_model, str(path),
                                             pin.GeometryType.VISUAL, package_dirs=dirs)
            return pin.buildGeomFromUrdfString(robot.full_model, xml or robot.urdf_xml,
                                               pin.GeometryType.VISUAL, package_dirs=dirs)
    except (ValueError, RuntimeError) as err:  # Pinocchio: "Mesh ... could not be found."
        raise URDFError(f"{path}: cannot load the visual geometry ({err}); package:// URIs "
                        f"and relative mesh paths are searched in: {', '.join(dirs)}",
                        str(path), file=str(path)) from None


@dataclass(frozen=True, eq=False)
class VisualGeometry:
    """One visual of the URDF, as plain data (what a viewer needs to draw it).

    Attributes:
        name: Pinocchio's name of the visual, ``<link>_<index>``.
        shape: ``"mesh"`` (a mesh file), ``"box"``, ``"sphere"``, ``"cylinder"``, ``"cone"``,
            ``"ellipsoid"``, ``"triangles"`` (a mesh given by ``vertices`` and ``faces`` only)
            or ``"unsupported"`` (a geometry no viewer draws; ``detail`` says which).
        size: box: its sides (x, y, z) [m]; sphere: (radius,); cylinder and cone (along the
            visual's z axis): (length, radius); ellipsoid: its radii; else ``()`` [m].
        mesh_file: the resolved mesh file (``"mesh"``), else ``""``.
        scale: the mesh's scale per axis [-] (applied to the placement: ``placement @
            diag(scale, 1)``).
        rgba: the colour, 0..1 (the URDF's material, or Pinocchio's default grey).
        material: the URDF gives the visual a material (it colours the whole mesh; otherwise a
            mesh file keeps its own colours).
        parent_frame: the frame the visual is attached to.
        parent_joint: the joint that frame moves with (``"universe"`` for the fixed base).
        placement: the visual's placement in its parent joint's frame, (4, 4) [m].
        vertices: (V, 3) [m] for ``"triangles"`` and for a mesh file a viewer cannot read
            itself (not :data:`MESH_FILE_SUFFIXES`), else None.
        faces: (F, 3) vertex indices with ``vertices``, else None.
        detail: the geometry's type, for ``"unsupported"``.
    """

    name: str
    shape: str
    size: tuple[float, ...]
    mesh_file: str
    scale: tuple[float, float, float]
    rgba: tuple[float, float, float, float]
    material: bool
    parent_frame: str
    parent_joint: str
    placement: np.ndarray
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    detail: str = ""


def _triangles(geometry: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """The vertices and triangles of a coal mesh or convex shape (None for other geometry)."""
    import coal

    if isinstance(geometry, coal.BVHModelBase):
        n, tri, points = geometry.num_tris, geometry.tri_indices, geometry.vertices
    elif isinstance(geometry, coal.ConvexBase):
        n, tri, points = geometry.num_polygons, geometry.polygons, geometry.points
    else:
        return None
    faces = np.array([[tri(k)[i] for i in range(3)] for k in range(n)], dtype=np.int64
                     ).reshape(-1, 3)
    return np.asarray(points(), dtype=float).reshape(-1, 3), faces


def _shape(obj: Any) -> tuple[str, tuple[float, ...], str]:
    """The shape, size and (for unsupported geometry) the type of a visual's geometry."""
    import coal

    geom = obj.geometry
    if isinstance(geom, coal.Box):
        return "box", tuple(float(v) for v in 2.0 * np.asarray(geom.halfSide)), ""
    if isinstance(geom, coal.Sphere):
        return "sphere", (float(geom.radius),), ""
    if isinstance(geom, coal.Cylinder):
        return "cylinder", (2.0 * float(geom.halfLength), float(geom.radius)), ""
    if isinstance(geom, coal.Cone):
        return "cone", (2.0 * float(geom.halfLength), float(geom.radius)), ""
    if isinstance(geom, coal.Ellipsoid):
        return "ellipsoid", tuple(float(v) for v in np.asarray(geom.radii)), ""
    if isinstance(geom, coal.ConvexBase):
        return "triangles", (), ""
    if isinstance(geom, coal.ShapeBase):  # capsules, planes...: not in a URDF's visuals
        return "unsupported", (), type(geom).__name__
    if obj.meshPath and Path(obj.meshPath).is_file():
        return "mesh", (), ""
    if isinstance(geom, coal.BVHModelBase):
        return "triangles", (), ""
    return "unsupported", (), type(geom).__name__


def visual_geometries(robot: Any, package_dirs: Sequence[str]) -> list[VisualGeometry]:
    """The robot's visuals as plain data, on its FULL model (locked joints included).

    Args:
        robot: the robot model.
        package_dirs: folders searched for ``package://`` and relative mesh paths.

    Returns:
        One :class:`VisualGeometry` per visual, in the URDF's order (a missing mesh file already
        replaced as :func:`visual_model` does, with its warning).

    Raises:
        URDFError: a mesh file that exists cannot be loaded.
    """
    full = robot.full_model
    out = []
    for obj in visual_model(robot, package_dirs).geometryObjects:
        shape, size, detail = _shape(obj)
        mesh_file = obj.meshPath if shape == "mesh" else ""
        vertices = faces = None
        if shape == "triangles" or (shape == "mesh" and
                                    Path(mesh_file).suffix.lower() not in MESH_FILE_SUFFIXES):
            tri = _triangles(obj.geometry)
            if tri is not None:
                vertices, faces = tri
            elif shape == "triangles":
                shape, detail = "unsupported", type(obj.geometry).__name__
        out.append(VisualGeometry(
            name=obj.name, shape=shape, size=size, mesh_file=mesh_file,
            scale=tuple(float(v) for v in np.asarray(obj.meshScale).reshape(3)),
            rgba=tuple(float(v) for v in np.asarray(obj.meshColor).reshape(4)),
            material=bool(obj.overrideMaterial), parent_frame=full.frames[obj.parentFrame].name,
            parent_joint=full.names[obj.parentJoint],
            placement=np.array(obj.placement.homogeneous, dtype=float),
            vertices=vertices, faces=faces, detail=detail))
    return out


def visual_placements(robot: Any, visuals: Sequence[VisualGeometry],
                      configurations: np.ndarray) -> np.ndarray:
    """World placements of the visuals, as Pinocchio's ``updateGeometryPlacements`` gives them.

    Args:
        robot: the robot model.
        visuals: from :func:`visual_geometries`.
        configurations: full-model configurations, (k, full nq)
            (:meth:`~robopath.robot.model.RobotModel.full_configurations`).

    Returns:
        (k, len(visuals), 4, 4): each visual's parent joint placement times its own placement
        [m] (its ``scale`` not applied).
    """
    full = robot.full_model
    data = full.createData()
    qs = np.atleast_2d(np.asarray(configurations, dtype=float))
    joints = [full.getJointId(v.parent_joint) for v in visuals]
    local = np.array([v.placement for v in visuals], dtype=float).reshape(-1, 4, 4)
    out = np.empty((len(qs), len(visuals), 4, 4))
    for k, q in enumerate(qs):
        pin.forwardKinematics(full, data, q)
        world = np.array([data.oMi[j].homogeneous for j in joints]).reshape(-1, 4, 4)
        out[k] = world @ local
    return out
