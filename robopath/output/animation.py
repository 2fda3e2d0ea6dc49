"""3D animation of a planned trajectory in MeshCat (the arm, its path and the optimal timing).

The arm is drawn from its URDF's visual geometry with Pinocchio's
:class:`pinocchio.visualize.MeshcatVisualizer`; the Cartesian path is a MeshCat line in the arm's
plane, lifted to the tip's height, and the knots are small spheres. The motion is a
:class:`meshcat.animation.Animation` whose keyframes follow the trajectory's own clock: frame ``k``
is at ``t_k = k / fps`` with the joint angles ``spline(t_k)``, plus a last frame at ``T`` exactly
(when ``T * fps`` is not a whole number), so the clip lasts the optimal time ``T``.

Two ways to look at it:

* :func:`static_html` / ``animate_result(data, html=FILE)``: one self-contained HTML file (the
  MeshCat viewer's JavaScript inline, the scene and the animation embedded, no external URL). It
  is built **without a MeshCat server**: a recording stand-in for meshcat's ``ViewerWindow`` keeps
  the scene tree the server would keep, and ``meshcat.Visualizer.static_html()`` asks it for the
  page. Unlike meshcat's own page (one asynchronous ``fetch`` per command) the commands are
  embedded as one JSON list and replayed synchronously, in order, each distinct mesh is embedded
  once (the other visuals of it are instances: clones sharing its geometry,
  :func:`html_instances`), and the camera's orbit target is moved to the workspace's centre.
* :func:`serve_result` / ``animate_result(data)``: a live MeshCat server bound to ``127.0.0.1``
  only (meshcat 0.3.2's ``meshcat-server`` serves HTTP on every interface; :class:`MeshcatServer`
  runs the same server with its web port bound to the loopback address), playing the animation
  in a loop until Ctrl-C, then shutting the server down (its whole process group). Its viewer
  page frames the path as the HTML file does (the camera's ``robopath_view`` property).

Mesh files are sent as light meshes (:mod:`robopath.output.meshes`: decimated, binary, cached on
disk) when the ``meshes`` extra is installed, else at full size with one warning line; a missing
mesh file is drawn with the link's collision geometry (or a cylinder), with one warning line
(:meth:`robopath.robot.RobotModel.visual_model`).

meshcat and Pinocchio's visualizer are imported inside the functions: importing this module is
cheap. ``python -m robopath.output.meshcat_server meshcat-server`` runs the loopback-only server (what
:class:`MeshcatServer` starts).
"""

from __future__ import annotations

import base64
import html as html_lib
import math
import os
import re
import time
import webbrowser
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Sequence

import numpy as np

from ..exceptions import InputError, RobopathError
from .files import write_atomic
from .meshcat_server import (SERVER_MARKER, VIEW_PROPERTY, MeshcatServer,  # noqa: F401
                             close_visualizer)
from .rebuild import robot_from_result

if TYPE_CHECKING:  # pragma: no cover
    import meshcat
    import meshcat.animation

    from ..robot import RobotModel
    from .meshes import MeshLibrary

__all__ = ["AnimationScene", "MeshcatServer", "animate_result", "build_scene", "external_urls",
           "frame_times", "html_commands", "html_instances", "inline_html", "package_dirs",
           "serve_result", "static_html", "DEFAULT_FPS", "SERVER_MARKER"]

#: Default animation frame rate [frames/s].
DEFAULT_FPS = 30.0
#: Word on the command line of the server subprocess (so ``pgrep -f meshcat-server`` finds it).

_PATH_COLOR = 0x1F77B4      # the path line (matplotlib's tab:blue, as in robopath.output.plots)
_KNOT_COLOR = 0xFF7F0E      # the knots (tab:orange)
_TRACE_COLOR = 0x2CA02C     # the tip's trace, when the designed curve cannot be rebuilt
_OBSTACLE_COLOR = 0x888888  # obstacles, half transparent
_CAMERA_FOV = 40.0          # vertical field of view [deg] (meshcat's default is 75)
# XML namespace names are identifiers, not resources: the browser never loads them.
_NAMESPACE_URLS = ("http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg",
                   "http://www.w3.org/1999/xlink", "http://www.w3.org/1998/Math/MathML",
                   "http://www.w3.org/XML/1998/namespace", "http://www.w3.org/2000/xmlns/")


# ---------------------------------------------------------------------------------------- timing
def frame_times(duration: float, fps: float = DEFAULT_FPS) -> np.ndarray:
    """The animation's frame times on the trajectory's own clock.

    Frame ``k`` is at ``k / fps`` for every ``k / fps < T``, and the last frame is at ``T``
    exactly; so there are ``floor(T * fps) + 1`` frames when ``T * fps`` is a whole number, and one
    more otherwise.

    Args:
        duration: the trajectory's duration T [s], > 0.
        fps: frames per second, > 0.

    Returns:
        Increasing times from 0 to T, (n_frames,) [s].

    Raises:
        ValueError: a non-positive or non-finite duration or frame rate.
    """
    duration, fps = float(duration), float(fps)
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be positive and finite, got {duration}")
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be positive and finite, got {fps}")
    n = int(math.floor(duration * fps * (1 + 1e-12)))
    t = np.arange(n + 1, dtype=float) / fps
    if duration - t[-1] > 1e-9 * max(1.0, duration):
        t = np.append(t, duration)
    else:
        t[-1] = duration
    return t


# ------------------------------------------------------------------------------------- geometry
def package_dirs(robot: "RobotModel | None" = None) -> list[str]:
    """Folders that resolve ``package://`` URIs and relative mesh paths of a URDF.

    example-robot-data installs its robots in ``<site-packages>/cmeel.prefix/share`` (found
    through ``importlib.metadata``), where ``package://example-robot-data/robots/...`` resolves;
    the URDF's own folder and its parent come next.

    Args:
        robot: the robot whose URDF folder is added (optional).

    Returns:
        Existing folders, most specific first, without duplicates.
    """
    from ..robot.model import package_dirs as _package_dirs

    return _package_dirs(None if robot is None else robot.urdf_path)


def _to_world(robot: "RobotModel", plane: np.ndarray, height: float) -> np.ndarray:
    """Plane coordinates (k, 2) [m] to world points (k, 3) [m] at ``height`` along the normal."""
    return robot.geometry.to_world(np.atleast_2d(np.asarray(plane, dtype=float))[:, :2], height)


def _design_curve(data: dict[str, Any], knots: np.ndarray, samples: int = 400) -> np.ndarray | None:
    """Dense points of the result's designed curve (the knots themselves for ``"knots"``), or
    None when it cannot be rebuilt (:func:`robopath.output.rebuild.curve_from_result`)."""
    from .rebuild import curve_from_result

    if str(data.get("curve", "")).strip().lower() in ("knots", "joints"):
        return np.asarray(knots, dtype=float)
    curve = curve_from_result(data)
    if curve is None:
        return None
    s0, s1 = curve.path_interval
    return np.asarray(curve(np.linspace(s0, s1, samples)), dtype=float)[:, :2]


# ------------------------------------------------------------------------- serverless recording
class _SceneRecorder:
    """A stand-in for ``meshcat.visualizer.ViewerWindow`` that needs no server.

    It keeps the scene tree as ``meshcat-server`` does (the same rules for objects, properties,
    transforms, animations and deletions), so ``meshcat.Visualizer(window=_SceneRecorder()).static_html()`` builds the
    page the server would build, in a simpler form: the commands are decoded and run
    synchronously, in tree order, with the animation last (see :func:`_scene_html`).
    """

    def __init__(self, title: str = "robopath", label: str = "") -> None:
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()
        self.title = title
        self.label = label
        self.camera: tuple[np.ndarray, np.ndarray] | None = None
        self.zmq_url = None
        self.web_url = None
        self.server_proc = None

    def send(self, command: Any) -> None:
        """Record one meshcat command (``SetObject``, ``SetTransform``, ``SetAnimation``...)."""
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        cmd = data["type"]
        path = [p for p in str(data.get("path", "")).split("/") if p]
        packed = umsgpack.packb(data)
        node = find_node(self.tree, path)
        if cmd == "set_transform":
            node.transform = packed
        elif cmd == "set_object":
            node.object = packed
            node.properties = []
        elif cmd == "set_property":
            node.properties.append(packed)
        elif cmd == "set_animation":
            node.animation = packed
        elif cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
        else:
            raise RobopathError(f"meshcat command {cmd!r} cannot be recorded", cmd)

    def commands(self) -> list[bytes]:
        """The scene as msgpack blobs: objects, properties and transforms, then animations."""
        from meshcat.servers.tree import walk

        out, animations = [], []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                animations.append(node.animation)
        return out + animations

    def get_scene(self) -> str:
        """The self-contained HTML page (what ``Visualizer.static_html()`` returns)."""
        return _scene_html(self.commands(), self.title, self.label, self.camera)

    def request_web_url(self) -> None:
        return None

    def open(self) -> "_SceneRecorder":
        return self

    def wait(self) -> str:
        return "ok"

    def close(self) -> None:
        return None


_HTML_TEMPLATE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#robopath-label {{ position: absolute; left: 10px; bottom: 10px; padding: 4px 8px;
  font: 14px sans-serif; color: #222; background: rgba(255, 255, 255, 0.75);
  border-radius: 3px; pointer-events: none; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="robopath-label">{label}</div>
<script>
{mainminjs}
</script>
<script id="robopath-scene" type="application/json">
{commands}
</script>
<script id="robopath-instances" type="application/json">
{instances}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  // Each command is a base64 msgpack blob, as sent to the browser by meshcat-server. They are
  // replayed synchronously and in order (objects first, the animation last).
  var commands = JSON.parse(document.getElementById("robopath-scene").textContent);
  // Each mesh is embedded once: the other visuals of the same mesh are clones of the first
  // (sharing its geometry), with their own placement in the node and, if it differs, material.
  var instances = JSON.parse(document.getElementById("robopath-instances").textContent);
  function split(path) {{ return path.split("/").filter(function (p) {{ return p.length > 0; }}); }}
  function instantiate() {{
    var materials = new MeshCat.THREE.MaterialLoader();
    instances.list.forEach(function (inst) {{
      var obj = viewer.scene_tree.find(split(inst.source).concat(["<object>"])).object.clone();
      if (inst.matrix) {{
        obj.matrix.fromArray(inst.matrix);
        obj.matrix.decompose(obj.position, obj.quaternion, obj.scale);
      }}
      if (inst.material) {{ obj.material = materials.parse(inst.material); }}
      viewer.set_object(split(inst.path), obj);
    }});
  }}
  for (var i = 0; i < commands.length; i++) {{
    if (i === instances.at) {{ instantiate(); }}
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var j = 0; j < raw.length; j++) {{ bytes[j] = raw.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
  if (instances.at >= commands.length) {{ instantiate(); }}
  // Look at the workspace's centre (meshcat 0.3.2 has no command for the orbit target).
  var camera = {camera};
  if (camera !== null) {{
    viewer.controls.target.set(camera.target[0], camera.target[1], camera.target[2]);
    viewer.camera.position.set(camera.position[0], camera.position[1], camera.position[2]);
    viewer.controls.update();
    viewer.set_dirty();
  }}
}})();
</script>
</body>
</html>
"""


#: set_object commands smaller than this are embedded as they are (spheres, boxes, lines) [bytes]
_SHARE_MIN_BYTES = 4096


def _mesh_key(obj: dict[str, Any]) -> tuple[str, Any, Any] | None:
    """What makes two meshcat objects the same mesh: a hash of the geometry (the file's text for
    a ``_meshfile_object``), with the object's matrix and material (None if not shareable)."""
    import hashlib
    import json

    import umsgpack

    inner = obj.get("object") or {}
    if inner.get("type") == "_meshfile_object":  # the viewer takes the file's own materials
        payload: Any = [inner.get("format"), inner.get("data"), inner.get("resources")]
        material = None
    else:
        geometries, materials = obj.get("geometries") or [], obj.get("materials") or []
        if inner.get("type") != "Mesh" or len(geometries) != 1 or len(materials) > 1:
            return None
        payload = {k: v for k, v in geometries[0].items() if k != "uuid"}
        material = {k: v for k, v in materials[0].items() if k != "uuid"} if materials else None
        try:
            json.dumps(material)
        except (TypeError, ValueError):  # a texture or other binary: not shared
            return None
    digest = hashlib.sha256(umsgpack.packb(payload)).hexdigest()
    return digest, inner.get("matrix"), material


def _share_meshes(commands: Sequence[bytes]) -> tuple[list[bytes], list[dict[str, Any]], int]:
    """Keep the first ``set_object`` of each distinct mesh; the later ones become instances.

    Returns:
        The commands kept, the instances (``path``, ``source`` path, ``matrix`` and, when it
        differs from the source's, ``material``) and the index of the first command after the
        objects (the first animation), where the page creates the instances.
    """
    import umsgpack

    kept: list[bytes] = []
    instances: list[dict[str, Any]] = []
    seen: dict[str, tuple[str, Any]] = {}
    at = None
    for blob in commands:
        if at is None and b"set_animation" in blob[:64]:
            cmd = umsgpack.unpackb(blob)
            if cmd.get("type") == "set_animation":
                at = len(kept)
        if len(blob) < _SHARE_MIN_BYTES or b"set_object" not in blob[:64]:
            kept.append(blob)
            continue
        cmd = umsgpack.unpackb(blob)
        key = _mesh_key(cmd.get("object") or {}) if cmd.get("type") == "set_object" else None
        if key is None:
            kept.append(blob)
            continue
        digest, matrix, material = key
        if digest not in seen:
            seen[digest] = (cmd["path"], material)
            kept.append(blob)
            continue
        source, source_material = seen[digest]
        inst: dict[str, Any] = {"path": cmd["path"], "source": source}
        if matrix is not None:
            inst["matrix"] = [float(v) for v in matrix]
        if material != source_material:
            inst["material"] = material
        instances.append(inst)
    return kept, instances, len(kept) if at is None else at


def _scene_html(commands: Sequence[bytes], title: str, label: str,
                camera: tuple[np.ndarray, np.ndarray] | None = None) -> str:
    """The page: meshcat's viewer inline, the commands, and the camera's target and position."""
    import json

    from meshcat.servers.zmqserver import VIEWER_ROOT

    js = Path(VIEWER_ROOT, "main.min.js").read_text(encoding="utf-8")
    if re.search(r"</script", js, re.IGNORECASE):  # pragma: no cover - not in meshcat 0.3.2
        js = re.sub(r"</(script)", r"<\\/\1", js, flags=re.IGNORECASE)
    commands, instances, at = _share_meshes(commands)
    blobs = json.dumps([base64.b64encode(c).decode("ascii") for c in commands])
    shared = json.dumps({"at": at, "list": instances}).replace("</", "<\\/")
    cam = "null"
    if camera is not None:
        # The orbit controls work in three.js world coordinates (y up): (x, y, z) -> (x, z, -y).
        t, p = (np.asarray(v, dtype=float) for v in camera)
        cam = json.dumps({"target": [t[0], t[2], -t[1]], "position": [p[0], p[2], -p[1]]})
    return _HTML_TEMPLATE.format(title=html_lib.escape(title), label=html_lib.escape(label),
                                 mainminjs=js, commands=blobs, instances=shared, camera=cam)


def html_commands(page: str) -> list[dict[str, Any]]:
    """Decode the MeshCat commands embedded in a page written by :func:`static_html`.

    Args:
        page: the HTML text.

    Returns:
        The commands in replay order, as msgpack-decoded dicts (``type``, ``path``, ...).

    Raises:
        ValueError: the page has no embedded robopath scene.
    """
    import json

    import umsgpack

    m = re.search(r'<script id="robopath-scene" type="application/json">\s*(.*?)\s*</script>',
                  page, re.DOTALL)
    if m is None:
        raise ValueError("not a robopath animation page (no embedded scene)")
    return [umsgpack.unpackb(base64.b64decode(b)) for b in json.loads(m.group(1))]


def html_instances(page: str) -> list[dict[str, Any]]:
    """The mesh instances of a page written by :func:`static_html`.

    Each distinct mesh is embedded once, in the first ``set_object`` command that draws it
    (:func:`html_commands`); every other visual of the same mesh is an instance: ``path`` (its
    node), ``source`` (the node whose object it clones, sharing the geometry), ``matrix`` and,
    when it differs from the source's, ``material``.

    Raises:
        ValueError: the page has no embedded robopath scene.
    """
    import json

    m = re.search(r'<script id="robopath-instances" type="application/json">\s*(.*?)\s*</script>',
                  page, re.DOTALL)
    if m is None:
        if "robopath-scene" in page:
            return []
        raise ValueError("not a robopath animation page (no embedded scene)")
    return list(json.loads(m.group(1))["list"])


def external_urls(page: str) -> list[str]:
    """The URLs in a page that a browser could load from the network.

    Every ``http://``, ``https://``, ``ws://``, ``wss://`` or protocol-relative (``//host``)
    address in a ``src``/``href``/``action`` attribute, a CSS ``url(...)`` or ``@import``, plus any
    other ``http(s)://`` or ``ws(s)://`` text except XML namespace names
    (``http://www.w3.org/1999/xhtml`` ...) and the same-origin template ``ws://${location.host}``
    of meshcat's (never called) websocket ``connect()``.

    Args:
        page: the HTML text.

    Returns:
        The offending URLs (empty for a self-contained page).
    """
    found = []
    attr = re.compile(r"""(?:src|href|action|srcset|data)\s*=\s*["']?\s*((?:https?:|wss?:)?//[^"'\s>]+)""",
                      re.IGNORECASE)
    css = re.compile(r"""(?:url\(|@import\s+)\s*["']?\s*((?:https?:|wss?:)?//[^"'\s)]+)""",
                     re.IGNORECASE)
    for rx in (attr, css):
        found += [m.group(1) for m in rx.finditer(page)]
    for m in re.finditer(r"""(?:https?|wss?)://[^\s"'<>)\\]+""", page, re.IGNORECASE):
        url = m.group(0)
        if any(url.startswith(ns) for ns in _NAMESPACE_URLS):
            continue
        if url.split("//", 1)[1].startswith("${location."):
            continue  # meshcat's ``connect()`` default, ws://${location.host}: same origin, unused
        found.append(url)
    return list(dict.fromkeys(found))


# ---------------------------------------------------------------------------------------- scene
@dataclass
class AnimationScene:
    """A MeshCat scene with the arm, its path and the time-optimal animation.

    Attributes:
        visualizer: the ``meshcat.Visualizer`` the scene was drawn in.
        animation: the ``meshcat.animation.Animation`` (not yet sent; see :meth:`send_animation`).
        times: frame times, ``frame_times(T, fps)`` [s].
        joint_angles: planned joint angles at the frames, ``spline(times)``, (n_frames, 2) [rad].
        configurations: full-model configurations at the frames, (n_frames, full nq).
        fps: frames per second.
        duration: the clip's duration, the trajectory's T [s].
        path_points: the drawn path in world coordinates, (k, 3) [m] (empty if not drawn).
        knot_points: the knots in world coordinates, (n, 3) [m] (empty if not drawn).
        path_kind: ``"curve"`` (the designed curve), ``"trace"`` (the tip's trace from the
            trajectory, when the curve cannot be rebuilt) or ``""`` (not drawn).
        pinocchio_visualizer: the ``pinocchio.visualize.MeshcatVisualizer`` (None if the robot
            is not drawn).
        camera_target: the point the camera looks at (the workspace's centre), world [m].
        camera_position: the camera's position, world [m].
    """

    visualizer: Any
    animation: Any
    times: np.ndarray
    joint_angles: np.ndarray
    configurations: np.ndarray
    fps: float
    duration: float
    path_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    knot_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    path_kind: str = ""
    pinocchio_visualizer: Any = None
    camera_target: np.ndarray = field(default_factory=lambda: np.zeros(3))
    camera_position: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def n_frames(self) -> int:
        """Number of keyframes."""
        return len(self.times)

    def send_animation(self, repetitions: float = math.inf, play: bool = True) -> None:
        """Send the animation to the viewer (``set_animation``).

        Args:
            repetitions: how many times to play it; ``math.inf`` loops forever.
            play: start playing at once.
        """
        if self.pinocchio_visualizer is None:
            return
        self.visualizer.set_animation(self.animation, play=play, repetitions=repetitions)


def _camera(vis: "meshcat.Visualizer", robot: "RobotModel",
            points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Place the default camera to look down on the arm's plane at an angle.

    For a horizontal plane the camera stands behind the base (opposite the path's centroid),
    65 degrees above the plane; for a vertical plane it faces the plane from 25 degrees above.
    The field of view is narrowed to 40 degrees (less perspective distortion than meshcat's 75) and
    the distance fits the workspace (base, knots and the tip's trace).

    meshcat 0.3.2's orbit controls always look at the world origin and it has no command to move
    their target, so the scene's own camera looks at the origin from far enough to see the whole
    workspace (what a plain meshcat viewer shows); the static page then moves the target to the
    workspace's centre and the camera closer (see :func:`_scene_html`), and so does robopath's
    live viewer page, told by the camera's ``robopath_view`` property (target then position,
    three.js coordinates; :data:`robopath.output.meshcat_server.VIEW_HOOK_JS`).

    Returns:
        The target (workspace centre) and the camera position, world coordinates [m].
    """
    g = robot.geometry
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    reach = g.reach if g is not None else float(np.max(np.linalg.norm(points, axis=1)))
    radius = max(float(np.max(np.linalg.norm(points - centre, axis=1))), 0.2 * reach, 1e-3)
    up = np.array([0.0, 0.0, 1.0])
    n = np.asarray(g.normal, dtype=float) if g is not None else None
    if n is None:  # a non-planar arm: from the front right, 35 degrees above
        view = np.array([math.cos(math.radians(35)) * math.cos(math.radians(-45)),
                         math.cos(math.radians(35)) * math.sin(math.radians(-45)),
                         math.sin(math.radians(35))])
    elif abs(n @ up) > 0.7:  # horizontal plane (a SCARA): look down from behind the base
        base = _to_world(robot, g.origin[None, :], float(centre @ n))[0]
        back = base - centre
        back -= (back @ n) * n
        if np.linalg.norm(back) < 1e-6 * radius:
            back = -np.asarray(g.e2, dtype=float)
        back /= np.linalg.norm(back)
        view = math.cos(math.radians(65)) * back + math.sin(math.radians(65)) * up
    else:  # vertical plane: face it from the side where the plane's e1 points right
        normal = n - (n @ up) * up
        normal /= np.linalg.norm(normal)
        if np.cross(-normal, up) @ np.asarray(g.e1, dtype=float) < 0:
            normal = -normal
        view = math.cos(math.radians(25)) * normal + math.sin(math.radians(25)) * up
    view /= np.linalg.norm(view)
    fit = 1.1 / math.tan(math.radians(_CAMERA_FOV / 2))  # distance / radius to fit a sphere
    position = centre + fit * radius * view
    # A live viewer's orbit controls look at the world origin: back off from there instead.
    reach = max(float(np.max(np.linalg.norm(points, axis=1))), radius)
    live = fit * reach * view
    camera = vis["/Cameras/default/rotated/<object>"]
    camera.set_property("fov", _CAMERA_FOV)
    # The camera lives in the "rotated" frame (three.js y-up): world (x, y, z) -> (x, z, -y).
    camera.set_property("position", [float(live[0]), float(live[2]), float(-live[1])])
    # robopath's live viewer page (meshcat_server.VIEW_HOOK_JS) moves the orbit target and the
    # camera to this view, the static page's; a plain meshcat viewer ignores the property.
    camera.set_property(VIEW_PROPERTY, [float(v) for p in (centre, position)
                                        for v in (p[0], p[2], -p[1])])
    return centre, position


def _draw_obstacle(visualizer: Any, index: int, ob: dict[str, Any], mg: Any) -> None:
    """One obstacle in the scene (meshcat's cylinders stand on their y axis: turned to z)."""
    from ..obstacles import rpy_matrix

    pose = np.eye(4)
    pose[:3, :3] = rpy_matrix([math.radians(float(v)) for v in ob.get("rpy") or (0, 0, 0)])
    pose[:3, 3] = np.asarray(ob["position"], dtype=float)
    y_to_z = np.eye(4)
    y_to_z[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    material = mg.MeshLambertMaterial(color=_OBSTACLE_COLOR, opacity=0.6, transparent=True)
    size = [float(v) for v in ob["size"]]
    node = visualizer[f"robopath/obstacles/{index:02d}"]
    if ob["shape"] == "box":
        node.set_object(mg.Box(size), material)
        node.set_transform(pose)
    elif ob["shape"] == "sphere":
        node.set_object(mg.Sphere(size[0]), material)
        node.set_transform(pose)
    else:
        radius, length = size
        node["body"].set_object(mg.Cylinder(length, radius), material)
        node["body"].set_transform(y_to_z)
        if ob["shape"] == "capsule":
            for k, z in enumerate((-length / 2, length / 2)):
                cap = np.eye(4)
                cap[2, 3] = z
                node[f"cap{k}"].set_object(mg.Sphere(radius), material)
                node[f"cap{k}"].set_transform(cap)
        node.set_transform(pose)


def _robot_visualizer(robot: "RobotModel", visualizer: Any, meshes: "MeshLibrary | None") -> Any:
    """The robot's visualizer with its mesh files sent as light meshes (when the arm's
    ``meshcat_visualizer`` takes the ``mesh_object`` hook and ``meshes`` is given)."""
    import inspect

    dirs = package_dirs(robot)
    method = robot.meshcat_visualizer
    try:
        hook = meshes is not None and "mesh_object" in inspect.signature(method).parameters
    except (TypeError, ValueError):  # pragma: no cover - a builtin
        hook = False
    if not hook:
        return method(visualizer, dirs, root="robopath/robot")
    viz = method(visualizer, dirs, root="robopath/robot", mesh_object=meshes.meshcat_object)
    meshes.report()
    return viz


def build_scene(data: dict[str, Any], visualizer: "meshcat.Visualizer | None" = None,
                fps: float = DEFAULT_FPS, robot: "RobotModel | None" = None, *,
                draw_robot: bool = True, draw_path: bool = True,
                meshes: "MeshLibrary | bool | None" = True) -> AnimationScene:
    """Draw a planned result in a MeshCat viewer and build its animation.

    Args:
        data: a result JSON (as loaded by :func:`robopath.output.rebuild.load_result`).
        visualizer: the ``meshcat.Visualizer`` to draw in; default: a serverless recorder (for
            :func:`static_html`).
        fps: frames per second.
        robot: the :class:`~robopath.robot.RobotModel`; default: rebuilt from ``data["robot"]``.
        draw_robot: draw the arm (and animate it).
        draw_path: draw the path line and the knots.
        meshes: how mesh files are sent: True (the default) as light meshes,
            decimated and cached (:mod:`robopath.output.meshes`; full size, with one warning
            line, without the ``meshes`` extra); a :class:`~robopath.output.meshes.MeshLibrary`
            with its own settings; False or None as Pinocchio sends them (full size).

    Returns:
        The scene (the animation is built but not sent: call :meth:`AnimationScene.send_animation`).

    Raises:
        InputError: the result has no robot entry; URDFError (an InputError): its URDF or a mesh
            cannot be loaded.
        ValueError: a non-positive frame rate or duration.
    """
    import meshcat
    import meshcat.animation
    import meshcat.geometry as mg

    from ..spline import JointSpline
    from .meshes import MeshLibrary

    if meshes is True:
        meshes = MeshLibrary()
    elif not meshes:
        meshes = None

    if robot is None:
        robot = robot_from_result(data)
        if robot is None:
            raise InputError("the result has no robot entry: cannot draw the arm (animate a "
                             "result JSON written by robopath plan or check)", None)
    from ..units import to_si
    from .rebuild import result_joints

    _, units = result_joints(data)
    knots_si = to_si(np.asarray(data["joint_knots_deg"], dtype=float), "position", units)
    spline = JointSpline.fit(knots_si, np.asarray(data["intervals"], dtype=float))
    duration = spline.duration
    times = frame_times(duration, fps)
    theta = np.asarray(spline(times), dtype=float)
    qs = robot.full_configurations(theta)
    if visualizer is None:
        title = str(data.get("title") or "robopath")
        label = f"{title}: T = {duration:.4f} s"
        visualizer = meshcat.Visualizer(window=_SceneRecorder(title, label))

    anim = meshcat.animation.Animation(default_framerate=fps)
    scene = AnimationScene(visualizer, anim, times, theta, qs, float(fps), duration)
    planar = robot.geometry is not None
    if planar:
        height = robot.tip_height(theta[0])
        cart = np.asarray(data["cartesian_knots"], dtype=float)[:, :2]
        trace = robot.forward_kinematics(theta)
        scale = robot.geometry.reach
        world_of = lambda pts: _to_world(robot, pts, height)  # noqa: E731
    else:  # world coordinates throughout
        cart = robot.tip_world(robot.from_user(np.asarray(data["joint_knots_deg"], dtype=float)))
        trace = robot.tip_world(theta)
        scale = max(float(np.max(np.linalg.norm(trace, axis=1))), 0.1)
        world_of = lambda pts: np.asarray(pts, dtype=float)  # noqa: E731

    if draw_path:
        pts = _design_curve(data, cart) if planar else None
        scene.path_kind = "curve"
        if pts is None:
            pts, scene.path_kind = trace, "trace"
        world = world_of(pts)
        color = _PATH_COLOR if scene.path_kind == "curve" else _TRACE_COLOR
        visualizer["robopath/path"].set_object(
            mg.Line(mg.PointsGeometry(world.T.astype(np.float32)),
                    mg.LineBasicMaterial(color=color, linewidth=3)))
        scene.path_points = world
        knots_world = world_of(cart)
        radius = 0.012 * scale
        for i, p in enumerate(knots_world):
            node = visualizer[f"robopath/knots/{i + 1:02d}"]
            node.set_object(mg.Sphere(radius), mg.MeshLambertMaterial(color=_KNOT_COLOR))
            tf = np.eye(4)
            tf[:3, 3] = p
            node.set_transform(tf)
        scene.knot_points = knots_world

    for i, ob in enumerate(data.get("obstacles") or []):
        _draw_obstacle(visualizer, i, ob, mg)

    if draw_robot:
        viz = _robot_visualizer(robot, visualizer, meshes)
        viz.display(qs[0])
        try:
            for k, (t, q) in enumerate(zip(times, qs)):
                # Keyframe number t * fps: three.js plays it at t (k / fps, and T for the last).
                viz.viewer = anim.at_frame(visualizer, float(t * fps) if k == len(times) - 1 else k)
                viz.display(q)
        finally:
            viz.viewer = visualizer
        scene.pinocchio_visualizer = viz

    base = world_of(robot.geometry.origin[None, :]) if planar else np.zeros((1, 3))
    scene.camera_target, scene.camera_position = _camera(
        visualizer, robot, np.vstack([world_of(trace), world_of(cart), base]))
    window = getattr(visualizer, "window", None)
    if isinstance(window, _SceneRecorder):
        window.camera = (scene.camera_target, scene.camera_position)
    return scene


def static_html(data: dict[str, Any], fps: float = DEFAULT_FPS, robot: "RobotModel | None" = None,
                *, draw_robot: bool = True, draw_path: bool = True) -> str:
    """A self-contained HTML page of the animation (no server, no external URL).

    Args:
        data: a result JSON.
        fps: frames per second.
        robot: the robot model (default: rebuilt from the result).
        draw_robot: draw and animate the arm; False (with ``draw_path=False``) gives the empty
            scene, same viewer and camera.
        draw_path: draw the path and the knots.

    Returns:
        The HTML text (the MeshCat viewer's JavaScript inline, about 0.9 MB plus the scene).
    """
    scene = build_scene(data, None, fps, robot, draw_robot=draw_robot, draw_path=draw_path)
    scene.send_animation(repetitions=math.inf)
    return scene.visualizer.static_html()


def inline_html(data: dict[str, Any], fps: float = DEFAULT_FPS, robot: "RobotModel | None" = None,
                height: int = 450):
    """The animation for a Jupyter cell: an ``<iframe srcdoc>`` of :func:`static_html`.

    Works without a MeshCat server (the page is embedded in the notebook's output).

    Returns:
        An ``IPython.display.HTML`` object.
    """
    from IPython.display import HTML

    page = static_html(data, fps, robot)
    srcdoc = page.replace("&", "&amp;").replace('"', "&quot;")
    return HTML(f'<div style="width: 100%; height: {int(height)}px; resize: both; overflow: hidden">'
                f'<iframe srcdoc="{srcdoc}" style="width: 100%; height: 100%; border: none">'
                '</iframe></div>')


# ---------------------------------------------------------------------------------- live server
def serve_result(data: dict[str, Any], fps: float = DEFAULT_FPS, robot: "RobotModel | None" = None,
                 duration: float | None = None, open_browser: bool = False,
                 ready: Callable[[MeshcatServer], Any] | None = None, pause: float = 1.0) -> str:
    """Play the animation in a live MeshCat viewer on ``127.0.0.1`` until Ctrl-C.

    Starts a :class:`MeshcatServer` (loopback only), draws the scene, prints the viewer's URL and
    replays the animation every ``T + pause`` seconds. Ctrl-C (KeyboardInterrupt) ends it
    quietly; on any exit the server's process group is terminated.

    Args:
        data: a result JSON.
        fps: frames per second.
        robot: the robot model (default: rebuilt from the result).
        duration: stop after this many seconds (default: run until Ctrl-C); for tests.
        open_browser: open the URL in the default web browser.
        ready: called with the running server once the scene is loaded (for tests).
        pause: seconds between two playbacks.

    Returns:
        The viewer's URL (the server is stopped when this returns).
    """
    server = MeshcatServer()
    vis = None
    url = ""
    try:
        server.start()
        vis = server.visualizer()
        scene = build_scene(data, vis, fps, robot)
        scene.send_animation(repetitions=1)
        url = str(server.web_url)
        print(f"robopath: the animation plays at {url} (T = {scene.duration:.4f} s, "
              f"{scene.n_frames} frames at {fps:g} fps); Ctrl-C to stop", flush=True)
        if open_browser:
            webbrowser.open(url, new=2)
        if ready is not None:
            ready(server)
        start = time.monotonic()
        last = start
        period = scene.duration + max(0.0, float(pause))
        while True:
            now = time.monotonic()
            if duration is not None and now - start >= duration:
                break
            if now - last >= period:
                scene.send_animation(repetitions=1)
                last = now
            wait = period - (now - last)
            if duration is not None:
                wait = min(wait, duration - (now - start))
            time.sleep(max(0.0, min(wait, 0.25)))
    except KeyboardInterrupt:
        print("robopath: stopped", flush=True)
    finally:
        if vis is not None:
            close_visualizer(vis)
        server.stop()
    return url


def animate_result(data: dict[str, Any], html: str | Path | None = None, fps: float = DEFAULT_FPS,
                   robot: "RobotModel | None" = None, open_browser: bool = False) -> Path | None:
    """Animate a planned trajectory: the arm moving along its path in real time.

    Args:
        data: a result JSON (as loaded by :func:`robopath.output.rebuild.load_result`).
        html: write a self-contained HTML file here (no server needed to build or view it);
            None: serve the animation live on ``127.0.0.1`` until Ctrl-C.
        fps: frames per second of the keyframes.
        robot: the robot model (default: rebuilt from the result's ``robot`` entry).
        open_browser: open the HTML file or the live viewer in the default web browser.

    Returns:
        The HTML file written, or None in live mode.

    Raises:
        InputError: the robot cannot be rebuilt (no robot entry, URDF or mesh not found);
            OutputError: the file cannot be written.
    """
    if html is None:
        serve_result(data, fps, robot, open_browser=open_browser)
        return None
    page = static_html(data, fps, robot)
    bad = external_urls(page)
    if bad:  # pragma: no cover - guarded by the tests
        raise RobopathError(f"the animation page would load external URLs: {bad[:3]}", bad)
    path = write_atomic(Path(html), page)
    _default_mode(path)
    if open_browser:
        webbrowser.open(path.resolve().as_uri(), new=2)
    return path


def _default_mode(path: Path) -> None:
    """Give a file the mode a plain ``open()`` would (``write_atomic``'s temporary file is 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    try:
        os.chmod(path, 0o666 & ~mask)
    except OSError:  # pragma: no cover - e.g. a file system without modes
        pass
