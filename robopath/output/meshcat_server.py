"""The live MeshCat server, bound to the loopback address only, and its subprocess entry point.

meshcat 0.3.2's ``meshcat-server`` serves HTTP and the websocket on every interface; this runs
the same server with every port bound to ``127.0.0.1`` (``python -m
robopath.output.meshcat_server meshcat-server --host 127.0.0.1``), in its own session, killed on
exit and exiting by itself when its parent dies. Its viewer page (:func:`viewer_page`) is
meshcat's with one script added, which frames the view a scene asks for (the camera's
:data:`VIEW_PROPERTY`: robopath's animation looks at the path's centre, as its HTML file does).
"""

from __future__ import annotations

import atexit
import os
import queue
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from ..exceptions import RobopathError

if TYPE_CHECKING:  # pragma: no cover
    import meshcat

__all__ = ["MeshcatServer", "SERVER_MARKER", "VIEW_HOOK_JS", "VIEW_PROPERTY", "close_visualizer",
           "viewer_page"]

SERVER_MARKER = "meshcat-server"

#: The camera's property that tells robopath's viewer page where to look: the orbit target, then
#: the camera's position, in three.js coordinates (world (x, y, z) -> (x, z, -y)) [m].
VIEW_PROPERTY = "robopath_view"

#: Script run in the live viewer's page before it connects: after each command, a
#: ``set_property`` of :data:`VIEW_PROPERTY` moves the orbit target and the camera (meshcat 0.3.2
#: has no command for the orbit target), and the view it then has (target and camera position,
#: read back) is kept on the page's root element as ``data-robopath-view`` (for tests).
VIEW_HOOK_JS = """
(function (viewer) {
  var handle = viewer.handle_command.bind(viewer);
  viewer.handle_command = function (cmd) {
    handle(cmd);
    if (cmd.type === "set_property" && cmd.property === "%s") {
      var v = cmd.value;
      viewer.controls.target.set(v[0], v[1], v[2]);
      viewer.camera.position.set(v[3], v[4], v[5]);
      viewer.controls.update();
      viewer.set_dirty();
      var t = viewer.controls.target, p = viewer.camera.position;
      document.documentElement.setAttribute("data-robopath-view",
                                            JSON.stringify([t.x, t.y, t.z, p.x, p.y, p.z]));
    }
  };
})(viewer);
""" % VIEW_PROPERTY


def viewer_page(viewer_root: str | Path | None = None) -> str | None:
    """meshcat's viewer page (``index.html``) with :data:`VIEW_HOOK_JS` run before it connects.

    Args:
        viewer_root: meshcat's viewer folder (default: ``meshcat.servers.zmqserver.VIEWER_ROOT``).

    Returns:
        The page, or None when meshcat's page does not have the expected ``viewer.connect()``
        (another meshcat version: its own page is served, looking at the origin).
    """
    if viewer_root is None:
        from meshcat.servers.zmqserver import VIEWER_ROOT as viewer_root
    try:
        page = Path(viewer_root, "index.html").read_text(encoding="utf-8")
    except OSError:
        return None
    anchor = "viewer.connect();"
    if page.count(anchor) != 1 or "var viewer = new MeshCat.Viewer" not in page:
        return None
    return page.replace(anchor, VIEW_HOOK_JS.strip() + "\n" + anchor)


def _read_lines(stream, out: "queue.Queue[str | None]") -> None:
    try:
        for raw in iter(stream.readline, b""):
            out.put(raw.decode("utf-8", "replace").strip())
    except (OSError, ValueError):
        pass
    out.put(None)


class MeshcatServer:
    """A MeshCat server subprocess whose ports are bound to the loopback address only.

    meshcat 0.3.2's ``meshcat-server`` binds its ZeroMQ socket to ``127.0.0.1`` but serves HTTP
    and the websocket on every interface (``Application.listen(port)``, no address), and its
    ``start_zmq_server_as_subprocess`` cannot forward more than one argument. This runs the same
    server (``meshcat.servers.zmqserver.ZMQWebSocketBridge``) through
    ``python -m robopath.output.meshcat_server meshcat-server --host 127.0.0.1``, which binds the web port
    to ``host`` too, and exits when its parent process dies.

    The subprocess runs in its own session (Ctrl-C in a terminal or Jupyter does not reach it);
    :meth:`stop` (also registered with ``atexit``, and run by ``with``) terminates its process
    group, then kills it if needed.

    Args:
        host: the address to bind (default ``127.0.0.1``).
        timeout: seconds to wait for the server to start.

    Attributes:
        process: the ``subprocess.Popen`` (None before :meth:`start`).
        zmq_url: ``tcp://127.0.0.1:PORT`` of the command socket.
        web_url: ``http://127.0.0.1:PORT/static/`` of the viewer.
    """

    def __init__(self, host: str = "127.0.0.1", timeout: float = 30.0) -> None:
        self.host = host
        self.timeout = float(timeout)
        self.process: subprocess.Popen | None = None
        self.zmq_url: str | None = None
        self.web_url: str | None = None
        self._stderr = None

    @property
    def pid(self) -> int | None:
        """The server's process id (also its process group id)."""
        return None if self.process is None else self.process.pid

    def start(self) -> "MeshcatServer":
        """Start the server and wait for its URLs.

        Raises:
            RobopathError: the server exited or did not report its URLs in time.
        """
        if self.process is not None:
            return self
        env = dict(os.environ)
        src = str(Path(__file__).resolve().parent.parent)
        env["PYTHONPATH"] = os.pathsep.join([src] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH")
                                                     else []))
        self._stderr = tempfile.TemporaryFile()
        cmd = [sys.executable, "-u", "-m", "robopath.output.meshcat_server", SERVER_MARKER,
               "--host", self.host]
        self.process = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                        stderr=self._stderr, env=env, start_new_session=True)
        atexit.register(self.stop)
        lines: queue.Queue[str | None] = queue.Queue()
        threading.Thread(target=_read_lines, args=(self.process.stdout, lines), daemon=True).start()
        deadline = time.monotonic() + self.timeout
        try:
            while self.zmq_url is None or self.web_url is None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise RobopathError(f"the meshcat server did not start in {self.timeout:g} s"
                                        f"{self._stderr_tail()}", None)
                try:
                    line = lines.get(timeout=remaining)
                except queue.Empty:
                    continue
                if line is None:
                    self.process.wait(timeout=5)
                    raise RobopathError("the meshcat server exited with code "
                                        f"{self.process.returncode}{self._stderr_tail()}", None)
                if line.startswith("zmq_url="):
                    self.zmq_url = line.split("=", 1)[1]
                elif line.startswith("web_url="):
                    self.web_url = line.split("=", 1)[1]
        except BaseException:
            self.stop()
            raise
        return self

    def _stderr_tail(self) -> str:
        if self._stderr is None:
            return ""
        try:
            self._stderr.seek(0)
            text = self._stderr.read().decode("utf-8", "replace").strip()
        except (OSError, ValueError):
            return ""
        return f":\n{text[-2000:]}" if text else ""

    def visualizer(self) -> "meshcat.Visualizer":
        """A ``meshcat.Visualizer`` connected to this server (10 s timeouts on its socket)."""
        import meshcat
        import zmq

        if self.zmq_url is None:
            raise RobopathError("the meshcat server is not running", None)
        vis = meshcat.Visualizer(zmq_url=self.zmq_url)
        for opt in (zmq.RCVTIMEO, zmq.SNDTIMEO):
            vis.window.zmq_socket.setsockopt(opt, 10_000)
        vis.window.zmq_socket.setsockopt(zmq.LINGER, 0)
        return vis

    def stop(self) -> None:
        """Terminate the server's process group (SIGTERM, then SIGKILL after 5 s); idempotent."""
        proc = self.process
        if proc is not None:
            if proc.poll() is None:
                for sig, wait in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
                    try:
                        os.killpg(proc.pid, sig)
                    except (ProcessLookupError, PermissionError):
                        pass
                    try:
                        proc.wait(timeout=wait)
                        break
                    except subprocess.TimeoutExpired:
                        continue
            else:  # the leader exited: make sure nothing of its group is left
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
            if proc.stdout is not None:
                proc.stdout.close()
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None
        self.process = None
        atexit.unregister(self.stop)

    def __enter__(self) -> "MeshcatServer":
        return self.start()

    def __exit__(self, *exc: Any) -> None:
        self.stop()


def close_visualizer(vis: Any) -> None:
    """Close a visualizer's ZeroMQ socket (best effort)."""
    sock = getattr(getattr(vis, "window", None), "zmq_socket", None)
    if sock is not None:
        try:
            sock.close(linger=0)
        except Exception:  # noqa: BLE001 - closing is best effort
            pass


# ---------------------------------------------------------------------- the server subprocess
def _server_main(argv: Sequence[str]) -> int:
    """Run meshcat's server with every port bound to ``--host`` (``python -m ... meshcat-server``)."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m robopath.output.meshcat_server meshcat-server",
                                     description="MeshCat server bound to one address only")
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--zmq-url", default=None)
    parser.add_argument("--port", type=int, default=None, help="web port (default: 7000 or next)")
    args = parser.parse_args(list(argv))

    import tornado.ioloop
    import tornado.web
    from meshcat.servers import zmqserver as zs

    host = args.host

    class _App(tornado.web.Application):
        def listen(self, port, address=None, **kwargs):  # noqa: D102 - bind to host only
            return super().listen(port, address=host, **kwargs)

    page = viewer_page(zs.VIEWER_ROOT)

    class _Page(tornado.web.RequestHandler):
        def get(self):  # noqa: D102 - the viewer page that frames robopath's view
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.set_header("Cache-Control", "no-store, no-cache, must-revalidate, max-age=0")
            self.write(page)

    class _Bridge(zs.ZMQWebSocketBridge):
        def make_app(self):  # noqa: D102 - meshcat's handlers, on a loopback-only app
            handlers = [(r"/static/(?:index\.html)?", _Page)] if page is not None else []
            return _App(handlers + [
                (r"/static/(.*)", zs.StaticFileHandlerNoCache,
                 {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML}),
                (r"/", zs.WebSocketHandler, {"bridge": self}),
            ])

    bridge = _Bridge(zmq_url=args.zmq_url, host=host, port=args.port)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    parent = os.getppid()
    loop = tornado.ioloop.IOLoop.current()

    def orphaned() -> None:
        if os.getppid() != parent:
            loop.stop()

    tornado.ioloop.PeriodicCallback(orphaned, 500).start()
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":  # pragma: no cover - the server subprocess
    if len(sys.argv) > 1 and sys.argv[1] == SERVER_MARKER:
        sys.exit(_server_main(sys.argv[2:]))
    sys.exit("usage: python -m robopath.output.meshcat_server meshcat-server [--host 127.0.0.1]")
