"""The animation in a live MeshCat viewer on ``127.0.0.1``, replayed until Ctrl-C.

:func:`serve_result` starts a loopback-only :class:`~robopath.output.meshcat_server.MeshcatServer`
(meshcat 0.3.2's ``meshcat-server`` serves HTTP on every interface), draws the scene
(:func:`robopath.output.scene.build_scene`) and plays the animation in a loop; on any exit the
server's whole process group is shut down. Its viewer page frames the path as the HTML page does
(the camera's ``robopath_view`` property).
"""

from __future__ import annotations

import time
import webbrowser
from typing import TYPE_CHECKING, Any, Callable

from ..interrupt import Terminated
from .meshcat_server import MeshcatServer, close_visualizer
from .scene import DEFAULT_FPS, build_scene

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import RobotModel

__all__ = ["serve_result"]


def serve_result(data: dict[str, Any], fps: float = DEFAULT_FPS, robot: "RobotModel | None" = None,
                 duration: float | None = None, open_browser: bool = False,
                 ready: Callable[[MeshcatServer], Any] | None = None, pause: float = 1.0) -> str:
    """Play the animation in a live MeshCat viewer on ``127.0.0.1`` until Ctrl-C.

    Starts a :class:`MeshcatServer` (loopback only), draws the scene, prints the viewer's URL and
    replays the animation every ``T + pause`` seconds. Ctrl-C (KeyboardInterrupt) ends it
    quietly (SIGTERM propagates: the command exits 143); on any exit the server's process group
    is terminated.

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
    except KeyboardInterrupt as err:
        if isinstance(err, Terminated):
            raise               # SIGTERM: the command line exits 143
        print("robopath: stopped", flush=True)
    finally:
        if vis is not None:
            close_visualizer(vis)
        server.stop()
    return url
