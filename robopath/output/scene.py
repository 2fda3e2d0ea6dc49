"""The animation's MeshCat scene: the arm, its path, the knots, the obstacles and the motion.

:func:`build_scene` draws a planned result in a ``meshcat.Visualizer`` (a live server's, or a
serverless :class:`~robopath.output.html_page.SceneRecorder` for the HTML page): the arm from
its visual geometry (:class:`~robopath.output.robot_scene.RobotDrawing`), the Cartesian path as
a line in the arm's plane lifted to the tip's height, the knots as small spheres, the obstacles;
the motion is a :class:`meshcat.animation.Animation` whose keyframes follow the trajectory's own
clock (:func:`frame_times`), and the camera frames the workspace.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import InputError
from .html_page import SceneRecorder
from .meshcat_server import VIEW_PROPERTY
from .rebuild import robot_from_result
from .robot_scene import RobotDrawing

if TYPE_CHECKING:  # pragma: no cover
    import meshcat
    import meshcat.animation

    from ..robot import RobotModel
    from .meshes import MeshLibrary

__all__ = ["AnimationScene", "DEFAULT_FPS", "build_scene", "frame_times", "package_dirs"]

#: Default animation frame rate [frames/s].
DEFAULT_FPS = 30.0
_PATH_COLOR = 0x1F77B4      # the path line (matplotlib's tab:blue, as in robopath.output.plots)
_KNOT_COLOR = 0xFF7F0E      # the knots (tab:orange)
_TRACE_COLOR = 0x2CA02C     # the tip's trace, when the designed curve cannot be rebuilt
_OBSTACLE_COLOR = 0x888888  # obstacles, half transparent
_CAMERA_FOV = 40.0          # vertical field of view [deg] (meshcat's default is 75)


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
    from ..robot import package_dirs as robot_package_dirs

    return robot_package_dirs(None if robot is None else robot.urdf_path)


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
        robot_drawing: the arm's visuals in the scene
            (:class:`~robopath.output.robot_scene.RobotDrawing`; None if the robot is not drawn).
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
    robot_drawing: RobotDrawing | None = None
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
        if self.robot_drawing is None:
            return
        self.visualizer.set_animation(self.animation, play=play, repetitions=repetitions)


def _camera(vis: "meshcat.Visualizer | None", robot: "RobotModel",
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
        The target (workspace centre) and the camera position, world coordinates [m] (``vis``
        None: computed only, nothing sent).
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
    if vis is None:
        return centre, position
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


def build_scene(data: dict[str, Any], visualizer: "meshcat.Visualizer | None" = None,
                fps: float = DEFAULT_FPS, robot: "RobotModel | None" = None, *,
                draw_robot: bool = True, draw_path: bool = True,
                meshes: "MeshLibrary | bool | None" = True,
                camera: bool = True) -> AnimationScene:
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
            with its own settings; False or None: the mesh files as they are (full size).
        camera: send the camera's view (False: keep the view a live viewer shows, such as
            the user's orbit, when it receives the next plan).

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
        visualizer = meshcat.Visualizer(window=SceneRecorder(title, label))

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
        drawing = RobotDrawing.load(visualizer, robot, package_dirs(robot), root="robopath/robot",
                                    meshes=meshes)
        if meshes is not None:
            meshes.report()
        placements = robot.visual_placements(drawing.visuals, theta)
        drawing.place(visualizer, placements[0])
        for k, (t, placed) in enumerate(zip(times, placements)):
            # Keyframe number t * fps: three.js plays it at t (k / fps, and T for the last).
            frame = anim.at_frame(visualizer, float(t * fps) if k == len(times) - 1 else k)
            drawing.place(frame, placed)
        scene.robot_drawing = drawing

    base = world_of(robot.geometry.origin[None, :]) if planar else np.zeros((1, 3))
    scene.camera_target, scene.camera_position = _camera(
        visualizer if camera else None, robot,
        np.vstack([world_of(trace), world_of(cart), base]))
    window = getattr(visualizer, "window", None)
    if isinstance(window, SceneRecorder):
        window.camera = (scene.camera_target, scene.camera_position)
    return scene
