"""The arm in a MeshCat scene, drawn from its visual geometry as plain data.

:meth:`robopath.robot.RobotModel.visuals` gives each URDF visual (mesh file or primitive, size,
scale, colour, placement); :class:`RobotDrawing` loads them into a ``meshcat.Visualizer`` under
``<root>/visuals/<name>`` and places them (``set_transform``, in the viewer or in an animation
frame) from :meth:`~robopath.robot.RobotModel.visual_placements`. The scene is the one
Pinocchio's ``MeshcatVisualizer`` draws (the same nodes, objects, materials and transforms): the
primitives as meshcat shapes (cylinders and cones turned from meshcat's y axis to the URDF's
z), mesh files as light meshes (:class:`~robopath.output.meshes.MeshLibrary`) or, without the
``meshes`` extra, as the files themselves (COLLADA with its textures inline), with a
Phong material of the visual's colour.
"""

from __future__ import annotations

import base64
import uuid
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..exceptions import RobopathWarning

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import Arm
    from ..robot.visuals import VisualGeometry
    from .meshes import MeshLibrary

__all__ = ["RobotDrawing", "meshcat_geometry", "phong_material"]

#: meshcat's cylinders stand on their y axis, the URDF's on z.
_Y_TO_Z = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0],
                    [0.0, 0.0, 0.0, 1.0]])
_COLLADA = "{http://www.collada.org/2005/11/COLLADASchema}"


def _color_int(rgba: Sequence[float]) -> int:
    """An RGB colour 0..1 as three.js's 0xRRGGBB (truncated, as Pinocchio converts it)."""
    return int(rgba[0] * 255) * 256 ** 2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)


def phong_material(rgba: Sequence[float]) -> Any:
    """The meshcat Phong material of a visual's colour (transparent when its alpha is not 1).

    Args:
        rgba: red, green, blue, alpha, 0..1.

    Returns:
        A ``meshcat.geometry.MeshPhongMaterial``.
    """
    import meshcat.geometry as mg

    material = mg.MeshPhongMaterial()
    material.color = _color_int(rgba)
    if float(rgba[3]) != 1.0:
        material.transparent = True
        material.opacity = float(rgba[3])
    return material


class _ColladaFile:
    """A COLLADA file sent as it is (``_meshfile_object``), its textures inline as data URLs."""

    def __init__(self, path: str, node_path: Any, material: Any | None) -> None:
        self.uuid = str(uuid.uuid1())
        self.path = node_path
        self.material = material
        self.intrinsic_transform = np.eye(4)
        file = Path(path)
        self.text = file.read_text()
        self.resources: dict[str, str] = {}
        images = ET.parse(file).find(f"{_COLLADA}library_images")
        for image in [] if images is None else [Path(e.text or "") for e in images.iter()
                                                if e.tag.count("init_from")]:
            found = image if image.is_absolute() else (file.parent / image).resolve()
            if not found.is_file():
                raise UserWarning(f"Texture '{image}' not found.")
            data = base64.b64encode(found.read_bytes()).decode("utf-8")
            self.resources[str(image)] = f"data:image/png;base64,{data}"

    def lower(self) -> dict[str, Any]:
        """The ``set_object`` command (what ``window.send`` asks for)."""
        data = {"type": "set_object", "path": self.path.lower() if self.path is not None else "",
                "object": {"metadata": {"version": 4.5, "type": "Object"}, "geometries": [],
                           "materials": [],
                           "object": {"uuid": self.uuid, "type": "_meshfile_object",
                                      "format": "dae", "data": self.text,
                                      "resources": self.resources,
                                      "matrix": list(self.intrinsic_transform.flatten())}}}
        if self.material is not None:
            self.material.lower_in_object(data)
        return data


def meshcat_geometry(visual: "VisualGeometry") -> Any:
    """The meshcat geometry of a primitive or triangle visual (None for a mesh file or an
    unsupported geometry).

    Args:
        visual: one of :meth:`robopath.robot.RobotModel.visuals`.

    Returns:
        A ``meshcat.geometry.Geometry``, a ``meshcat.geometry.Points`` object (a mesh without
        triangles), or None.
    """
    import meshcat.geometry as mg

    size = visual.size
    if visual.shape == "box":
        return mg.Box(tuple(size))
    if visual.shape == "sphere":
        return mg.Sphere(size[0])
    if visual.shape in ("cylinder", "cone"):
        cylinder = mg.Cylinder(size[0], size[1]) if visual.shape == "cylinder" else \
            mg.Cylinder(size[0], 0, size[1], 0)
        cylinder.intrinsic_transform = lambda: _Y_TO_Z  # along z, as in the URDF
        return cylinder
    if visual.shape == "ellipsoid":
        return mg.Ellipsoid(list(size))
    if visual.vertices is not None and visual.faces is not None:
        vertices = np.asarray(visual.vertices).astype(np.float32)
        if len(visual.faces):
            return mg.TriangularMeshGeometry(vertices, np.asarray(visual.faces, dtype=int))
        return mg.Points(mg.PointsGeometry(vertices.T, color=np.ones((3, len(vertices)))),
                         mg.PointsMaterial(size=0.002))
    return None


@dataclass
class RobotDrawing:
    """The arm's visuals loaded in a MeshCat scene.

    Attributes:
        visuals: the visuals drawn (:meth:`robopath.robot.RobotModel.visuals`), in order.
        nodes: their scene paths, ``<root>/visuals/<name>``.
    """

    visuals: list["VisualGeometry"]
    nodes: list[str]

    @classmethod
    def load(cls, visualizer: Any, robot: "Arm", package_dirs: Sequence[str],
             root: str = "robot", meshes: "MeshLibrary | None" = None) -> "RobotDrawing":
        """Load the arm's visuals into a meshcat viewer.

        Args:
            visualizer: a ``meshcat.Visualizer`` (or one of its sub-paths).
            robot: the arm.
            package_dirs: folders searched for meshes.
            root: the scene node the robot is loaded under.
            meshes: sends mesh files as light meshes (None: the files as they are).

        Returns:
            The drawing; :meth:`place` puts the visuals where the arm is.

        Raises:
            URDFError: a mesh file that exists cannot be loaded.
        """
        visuals = robot.visuals(package_dirs)
        group = f"{root}/visuals"
        drawn, nodes = [], []
        for visual in visuals:
            node = visualizer[f"{group}/{visual.name}"]
            try:
                ok = _load_visual(node, visual, meshes)
            except Exception as err:  # noqa: BLE001 - as Pinocchio: one visual left out, said so
                warnings.warn(f"visual {visual.name}: cannot be drawn ({err}); left out",
                              RobopathWarning, stacklevel=2)
                ok = False
            if ok:
                drawn.append(visual)
                nodes.append(f"{group}/{visual.name}")
        visualizer[group].set_property("visible", True)
        return cls(drawn, nodes)

    def place(self, visualizer: Any, placements: np.ndarray) -> None:
        """Put the visuals at their placements (a viewer, or an animation frame's visualizer).

        Args:
            visualizer: where to send ``set_transform`` (``meshcat.Visualizer`` or
                ``Animation.at_frame(...)``).
            placements: (len(visuals), 4, 4) world placements [m]
                (:meth:`robopath.robot.RobotModel.visual_placements`); each visual's scale is
                applied here.
        """
        for visual, node, placement in zip(self.visuals, self.nodes, placements):
            scale = np.diag(np.concatenate([np.asarray(visual.scale, dtype=float), [1.0]]))
            visualizer[node].set_transform(np.asarray(placement, dtype=float) @ scale)


def _load_visual(node: Any, visual: "VisualGeometry", meshes: "MeshLibrary | None") -> bool:
    """Send one visual's object to its node; False when it cannot be drawn (warned)."""
    import meshcat.geometry as mg

    if visual.shape == "mesh":
        if meshes is not None:
            light = meshes.meshcat_object(visual.mesh_file, list(visual.rgba), visual.material)
            if light is not None:
                node.set_object(*light)
                return True
        suffix = Path(visual.mesh_file).suffix.lower()
        material = phong_material(visual.rgba)
        if suffix == ".dae":
            node.window.send(_ColladaFile(visual.mesh_file, node.path,
                                          material if visual.material else None))
            return True
        if suffix in (".obj", ".stl"):
            loader = mg.ObjMeshGeometry if suffix == ".obj" else mg.StlMeshGeometry
            node.set_object(loader.from_file(visual.mesh_file), material)
            return True
    obj = meshcat_geometry(visual)
    if obj is None:
        what = visual.detail or visual.shape
        warnings.warn(f"visual {visual.name}: its geometry ({what}) cannot be drawn; left out",
                      RobopathWarning, stacklevel=3)
        return False
    if isinstance(obj, mg.Object):
        node.set_object(obj)
    else:
        node.set_object(obj, phong_material(visual.rgba))
    return True
