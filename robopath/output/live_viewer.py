"""The animation in a live MeshCat viewer on ``127.0.0.1``: replayed until Ctrl-C
(:func:`serve_result`, ``robopath animate``), or kept open for a session (:class:`LiveViewer`,
``rp.viewer()``: a notebook shows one page that each new plan is sent to).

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

from ..exceptions import RobopathError
from ..interrupt import Terminated
from .frame_rate import check_frame_rate
from .meshcat_server import MeshcatServer, close_visualizer
from .scene import DEFAULT_FPS, build_scene

if TYPE_CHECKING:  # pragma: no cover
    from ..robot import RobotModel

__all__ = ["serve_result", "LiveViewer"]


class LiveViewer:
    """One live MeshCat viewer on ``127.0.0.1`` for a whole session: each :meth:`show` sends a
    result's scene and animation to the same server, so a page showing :attr:`url` (a
    browser tab, or the notebook's :meth:`iframe`) stays and plays every new plan, instead of
    a new page per plan (about 1 MB each).

    Args:
        fps: frames per second of the animations.
        resolve: turns what :meth:`show` is given into ``(result JSON, robot model or None)``
            (the API's: a PlanResult, a dict or a file); default: a result JSON dict, as is.

    Attributes:
        server: the :class:`MeshcatServer` (started here; :meth:`close`, ``with``, or the
            process's exit stops it).
        shown: how many results were sent.
        scene: the last :class:`~robopath.output.scene.AnimationScene` sent (None before).
    """

    def __init__(self, fps: float = DEFAULT_FPS,
                 resolve: Callable[[Any], tuple[dict[str, Any], Any]] | None = None) -> None:
        self.fps = float(fps)
        self._resolve = resolve or (lambda data: (data, None))
        self.server = MeshcatServer().start()
        try:
            self.visualizer = self.server.visualizer()
        except BaseException:
            self.server.stop()
            raise
        self.shown = 0
        self.scene = None

    @property
    def url(self) -> str:
        """The viewer page's URL (``http://127.0.0.1:PORT/static/``)."""
        return str(self.server.web_url)

    def show(self, result: Any) -> Any:
        """Send ``result``'s scene and its looping animation to the viewer (the last one's
        path, knots and obstacles removed first).

        Returns:
            The :class:`~robopath.output.scene.AnimationScene` sent.
        """
        import zmq

        self._check_running()
        data, robot = self._resolve(result)
        check_frame_rate(self.fps, data["intervals"])
        try:
            # The last scene out, whatever it held (another arm, more knots) or how far a
            # failed show got; the camera is placed once, so an orbit the user made stays.
            for node in ("robopath/robot", "robopath/path", "robopath/knots",
                         "robopath/obstacles"):
                self.visualizer[node].delete()
            self.scene = build_scene(data, self.visualizer, self.fps, robot,
                                     camera=self.shown == 0)
            self.scene.send_animation()
        except zmq.ZMQError as err:   # a reply that did not come (10 s) leaves the socket stuck
            close_visualizer(self.visualizer)
            self._check_running()
            self.visualizer = self.server.visualizer()      # a new socket for the next show
            raise RobopathError(f"the meshcat server at {self.url} did not answer ({err}); "
                                "show the result again", None) from None
        self.shown += 1
        return self.scene

    def _check_running(self) -> None:
        """Raise where the server is closed or has exited."""
        proc = self.server.process
        if proc is None:
            raise RobopathError("this viewer is closed: open another with rp.viewer()", None)
        if proc.poll() is not None:
            code = proc.returncode
            self.close()
            raise RobopathError(f"the meshcat server exited (code {code}): open another "
                                "viewer with rp.viewer()", code)

    def iframe(self, height: int = 450) -> Any:
        """The viewer page for a notebook cell: an ``IPython.display.HTML`` iframe of
        :attr:`url` (the page, loaded once by the browser, receives every later plan)."""
        from IPython.display import HTML

        return HTML(f'<iframe src="{self.url}" style="width: 100%; height: {int(height)}px; '
                    'border: none"></iframe>')

    def close(self) -> None:
        """Stop the server (idempotent)."""
        close_visualizer(self.visualizer)
        self.server.stop()

    def __enter__(self) -> "LiveViewer":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def __repr__(self) -> str:
        proc = self.server.process
        state = "closed" if proc is None or proc.poll() is not None else self.url
        return f"LiveViewer({state}, {self.shown} shown)"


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
