"""3D animation of a planned trajectory in MeshCat (the arm, its path and the optimal timing).

The scene (:mod:`robopath.output.scene`): the arm drawn from its URDF's visual geometry
(:mod:`robopath.output.robot_scene`, from the plain data of :mod:`robopath.robot.visuals`), the
Cartesian path as a MeshCat line in the arm's plane, lifted to the tip's height, and the knots as
small spheres. The motion is a :class:`meshcat.animation.Animation` whose keyframes follow the
trajectory's own clock: frame ``k`` is at ``t_k = k / fps`` with the joint angles
``spline(t_k)``, plus a last frame at ``T`` exactly (when ``T * fps`` is not a whole number), so
the clip lasts the optimal time ``T``.

Two ways to look at it:

* :func:`static_html` / ``animate_result(data, html=FILE)``: one self-contained HTML file (the
  MeshCat viewer's JavaScript inline, the scene and the animation embedded, no external URL),
  built **without a MeshCat server** (:mod:`robopath.output.html_page`: a recording stand-in
  for meshcat's ``ViewerWindow``; each distinct mesh embedded once, :func:`html_instances`; the
  camera's orbit target at the workspace's centre).
* :func:`serve_result` / ``animate_result(data)``: a live MeshCat server bound to ``127.0.0.1``
  only, playing the animation in a loop until Ctrl-C (:mod:`robopath.output.live_viewer`).

Mesh files are sent as light meshes (:mod:`robopath.output.meshes`: decimated, binary, cached on
disk) when the ``meshes`` extra is installed, else at full size with one warning line; a missing
mesh file is drawn with the link's collision geometry (or a cylinder), with one warning line
(:func:`robopath.robot.visuals.visual_model`).

This module gathers the public functions of those modules. meshcat is imported inside the
functions: importing it is cheap. ``python -m robopath.output.meshcat_server meshcat-server``
runs the loopback-only server (what :class:`MeshcatServer` starts).
"""

from __future__ import annotations

import math
import os
import webbrowser
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..exceptions import RobopathError
from .files import write_atomic
from .html_page import external_urls, html_commands, html_instances  # noqa: F401 - re-exported
from .live_viewer import serve_result
from .meshcat_server import SERVER_MARKER, VIEW_PROPERTY, MeshcatServer  # noqa: F401
from .rebuild import robot_from_result  # noqa: F401 - re-exported (as before the split)
from .scene import (DEFAULT_FPS, AnimationScene, build_scene, frame_times,  # noqa: F401
                    package_dirs)

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import RobotModel

__all__ = ["AnimationScene", "MeshcatServer", "animate_result", "build_scene", "external_urls",
           "frame_times", "html_commands", "html_instances", "inline_html", "package_dirs",
           "serve_result", "static_html", "DEFAULT_FPS", "SERVER_MARKER", "VIEW_PROPERTY"]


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
