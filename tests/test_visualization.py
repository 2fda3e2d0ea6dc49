"""Tests of robopath.visualization: the MeshCat animation, its static HTML and the live server.

Without a browser: the frames follow the trajectory's clock, the keyframes place the arm where
Pinocchio puts it, the HTML is self-contained and built without any server, and the live server
listens on 127.0.0.1 only and leaves no process behind. With headless Chromium (installed by
``.ci/install-browser.sh``; skipped otherwise): the arm is drawn, and the browser's animation clip
lasts T with the expected number of keyframes.
"""

from __future__ import annotations

import asyncio
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from robopath.output import animation as vis
from robopath.config import load_config
from robopath.planner import build_problem, plan
from robopath.output.rebuild import robot_from_result, trajectory_from_result

ROOT = Path(__file__).resolve().parent.parent
FPS = 30.0


@pytest.fixture(scope="module")
def result() -> dict:
    """Example 1 (Bezier) planned with SLSQP, as its result JSON."""
    problem = build_problem(load_config(ROOT / "configs" / "example1_bezier.toml"))
    return plan(problem, method="slsqp").to_dict()


@pytest.fixture(scope="module")
def robot(result):
    return robot_from_result(result)


@pytest.fixture(scope="module")
def scene(result, robot) -> vis.AnimationScene:
    return vis.build_scene(result, fps=FPS, robot=robot)


@pytest.fixture(scope="module")
def page(result, robot) -> str:
    return vis.static_html(result, FPS, robot)


def _animation(commands: list[dict]) -> dict:
    found = [c for c in commands if c["type"] == "set_animation"]
    assert len(found) == 1
    return found[0]


# ----------------------------------------------------------------------------------- the clock
def test_frame_times_end_at_T_exactly():
    t = vis.frame_times(1.0, 30.0)
    assert len(t) == 31 and t[-1] == 1.0
    np.testing.assert_allclose(t, np.arange(31) / 30.0, rtol=0, atol=1e-15)
    T = 5.8549
    t = vis.frame_times(T, 30.0)
    assert len(t) == math.floor(T * 30) + 2
    np.testing.assert_array_equal(t[:-1], np.arange(len(t) - 1) / 30.0)
    assert t[-1] == T and 0 < t[-1] - t[-2] <= 1 / 30.0
    for bad in ((0.0, 30.0), (1.0, 0.0), (math.inf, 30.0), (1.0, math.nan)):
        with pytest.raises(ValueError):
            vis.frame_times(*bad)


def test_frames_follow_the_trajectory_clock(result, scene):
    T = result["total_time"]
    spline = trajectory_from_result(result)["spline"]
    assert scene.duration == pytest.approx(T, abs=1e-12)
    assert scene.n_frames == math.floor(T * FPS) + (1 if float(T * FPS).is_integer() else 2)
    k = np.arange(scene.n_frames - 1)
    np.testing.assert_allclose(scene.times[:-1], k / FPS, rtol=0, atol=1e-12)
    assert scene.times[-1] == pytest.approx(T, abs=1e-12)
    np.testing.assert_allclose(scene.joint_angles, spline(scene.times), rtol=0, atol=1e-12)
    # The clip's keys are frame numbers t * fps at the clip's frame rate: key time = t_k.
    clips = scene.animation.lower()
    assert clips and all(c["clip"]["fps"] == FPS for c in clips)
    for c in clips:
        for track in c["clip"]["tracks"]:
            times = np.array([key["time"] for key in track["keys"]]) / FPS
            np.testing.assert_allclose(times, scene.times, rtol=0, atol=1e-12)


def test_keyframes_place_the_arm_where_pinocchio_does(robot, scene):
    """The keyframe of every visual equals its placement at spline(t_k), and the tip is on the path."""
    import pinocchio as pin

    geom = robot.visual_model(vis.package_dirs(robot))
    data, gdata = robot.full_model.createData(), geom.createData()
    clips = {c["path"]: c["clip"] for c in scene.animation.lower()}
    link2 = [o for o in geom.geometryObjects if o.name.startswith("link2")]
    assert link2, "the SCARA URDF has link2 visuals"
    gid = geom.getGeometryId(link2[0].name)
    track = {t["name"]: t for t in clips[f"/meshcat/robopath/robot/visuals/{link2[0].name}"]["tracks"]}
    positions = np.array([key["value"] for key in track[".position"]["keys"]])
    tool = robot.full_model.getFrameId(robot.tip_name)
    for k in range(0, scene.n_frames, 7):
        q = scene.configurations[k]
        pin.framesForwardKinematics(robot.full_model, data, q)
        pin.updateGeometryPlacements(robot.full_model, data, geom, gdata)
        np.testing.assert_allclose(positions[k], gdata.oMg[gid].translation, atol=1e-9)
        # Reduced -> full by joint names: the full model's tip is the reduced model's tip.
        tip = robot.geometry.to_plane(data.oMf[tool].translation)
        np.testing.assert_allclose(tip, robot.forward_kinematics(scene.joint_angles[k]), atol=1e-9)
    # Locked joints sit at their locked values.
    for name, value in robot.locked.items():
        jm = robot.full_model.joints[robot.full_model.getJointId(name)]
        np.testing.assert_allclose(scene.configurations[:, jm.idx_q], value)


def _robot_commands(draw) -> list[dict]:
    """The scene commands ``draw(visualizer)`` records under robopath/robot/visuals, with the
    random uuids left out (a serverless recorder, as for the HTML page)."""
    import json

    import meshcat
    import umsgpack

    from robopath.output.html_page import SceneRecorder

    recorder = SceneRecorder()
    draw(meshcat.Visualizer(window=recorder))
    out = []
    for blob in recorder.commands():
        cmd = umsgpack.unpackb(blob)
        if cmd["path"].startswith("/meshcat/robopath/robot/visuals"):
            text = json.dumps(cmd, sort_keys=True, default=lambda o: bytes(o.data).hex()
                              if hasattr(o, "data") else repr(o))
            out.append(json.loads(re.sub(r'"[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-'
                                         r'[0-9a-f]{12}"', '"uuid"', text)))
    return out


def assert_same_scene_as_pinocchio(robot, theta, meshes=None) -> None:
    """robopath's drawing of the arm (plain data from robot/, meshcat in output/) is the scene
    Pinocchio's MeshcatVisualizer draws: the same nodes, objects, materials and placements."""
    from pinocchio.visualize import MeshcatVisualizer

    from robopath.output.robot_scene import RobotDrawing

    dirs = vis.package_dirs(robot)

    def pinocchio_scene(viewer):
        viz = MeshcatVisualizer(robot.full_model, None, robot.visual_model(dirs))
        viz.initViewer(viewer=viewer)
        viz.loadViewerModel(rootNodeName="robopath/robot")
        viz.display(robot.full_configurations(theta)[0])

    def robopath_scene(viewer):
        drawing = RobotDrawing.load(viewer, robot, dirs, root="robopath/robot", meshes=meshes)
        drawing.place(viewer, robot.visual_placements(drawing.visuals, theta)[0])

    ours, theirs = _robot_commands(robopath_scene), _robot_commands(pinocchio_scene)
    assert [c["path"] for c in ours] == [c["path"] for c in theirs]
    for a, b in zip(ours, theirs):
        if a["type"] == "set_transform":
            np.testing.assert_allclose(a["matrix"], b["matrix"], rtol=0, atol=1e-12)
        else:
            assert a == b


def test_the_arm_is_the_scene_pinocchio_draws(robot, scene):
    assert_same_scene_as_pinocchio(robot, scene.joint_angles[[5]])


def test_scara_dat_arm_is_the_scene_pinocchio_draws():
    from robopath.robot import build_robot

    arm, _ = build_robot(ROOT / "configs" / "SCARA.DAT")
    assert_same_scene_as_pinocchio(arm, np.array([[0.3, -1.1]]))


def test_visual_placements_are_pinocchios(robot, scene):
    """The plain-data visuals and their placements: what Pinocchio's geometry model gives."""
    import pinocchio as pin

    from robopath.robot import Arm

    assert not hasattr(Arm, "meshcat_visualizer") and not hasattr(robot, "meshcat_visualizer")
    geom = robot.visual_model(vis.package_dirs(robot))
    visuals = robot.visuals(vis.package_dirs(robot))
    assert [v.name for v in visuals] == [o.name for o in geom.geometryObjects]
    assert {v.shape for v in visuals} <= {"box", "cylinder", "sphere", "mesh"}
    placed = robot.visual_placements(visuals, scene.joint_angles)
    assert placed.shape == (scene.n_frames, len(visuals), 4, 4)
    data, gdata = robot.full_model.createData(), geom.createData()
    for k in (0, scene.n_frames // 2, scene.n_frames - 1):
        pin.forwardKinematics(robot.full_model, data, scene.configurations[k])
        pin.updateGeometryPlacements(robot.full_model, data, geom, gdata)
        for i, v in enumerate(visuals):
            np.testing.assert_allclose(placed[k, i], gdata.oMg[i].homogeneous, atol=1e-12)
            obj = geom.geometryObjects[i]
            assert v.parent_joint == robot.full_model.names[obj.parentJoint]
            np.testing.assert_allclose(v.rgba, obj.meshColor)
            np.testing.assert_allclose(v.scale, obj.meshScale)


def test_path_is_drawn_in_the_plane_at_tip_height(result, robot, scene):
    assert scene.path_kind == "curve"
    knots = np.asarray(result["cartesian_knots"])
    np.testing.assert_allclose(robot.geometry.to_plane(scene.knot_points), knots, atol=1e-12)
    heights = scene.path_points @ robot.geometry.normal
    tip_height = robot.tip_height(scene.joint_angles[0])
    np.testing.assert_allclose(heights, tip_height, atol=1e-12)
    # The drawn curve passes through the knots (its first and last points are knots 1 and n).
    plane = robot.geometry.to_plane(scene.path_points)
    np.testing.assert_allclose(plane[[0, -1]], knots[[0, -1]], atol=1e-9)


# ---------------------------------------------------------------------------------------- HTML
def test_html_is_self_contained(page):
    assert vis.external_urls(page) == []
    assert not re.search(r"""<(?:script|link|img|iframe)[^>]*\s(?:src|href)\s*=""", page, re.I)
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:)?//""", page, re.I)
    assert "MeshCat.Viewer" in page


def test_external_urls_are_detected():
    assert vis.external_urls('<script src="https://cdn.example.org/three.js"></script>') == [
        "https://cdn.example.org/three.js"]
    assert vis.external_urls("<link href='//fonts.example.org/a.css'>") == ["//fonts.example.org/a.css"]
    assert vis.external_urls("<style>@import url(http://x.org/s.css)</style>")
    assert vis.external_urls('e.createElementNS("http://www.w3.org/1999/xhtml","canvas")') == []
    assert vis.external_urls("e=`ws://${location.host}`") == []


def test_html_holds_the_scene_and_the_animation(result, scene, page):
    commands = vis.html_commands(page)
    types = [c["type"] for c in commands]
    assert types[-1] == "set_animation", "the page replays the animation last"
    paths = {c["path"] for c in commands if c["type"] == "set_object"}
    assert "/meshcat/robopath/path" in paths and any(p.startswith("/meshcat/robopath/robot/visuals/") for p in paths)
    assert sum(p.startswith("/meshcat/robopath/knots/") for p in paths) == len(result["cartesian_knots"])
    anim = _animation(commands)
    assert anim["options"]["play"] is True and anim["options"]["repetitions"] == math.inf
    T = result["total_time"]
    for a in anim["animations"]:
        clip = a["clip"]
        assert clip["fps"] == FPS
        for track in clip["tracks"]:
            keys = [key["time"] / clip["fps"] for key in track["keys"]]
            assert len(keys) == scene.n_frames
            assert keys[0] == 0.0 and keys[-1] == pytest.approx(T, abs=1e-9)
            assert max(np.diff(keys)) <= 1 / FPS + 1e-12


def test_html_is_built_without_any_server(result, robot, monkeypatch, tmp_path):
    """No meshcat server, no subprocess: the page comes from the serverless recorder."""
    import meshcat.servers.zmqserver as zs
    import meshcat.visualizer as mv

    mask = os.umask(0)
    os.umask(mask)

    def refuse(*args, **kwargs):
        raise AssertionError("no server or subprocess may be started for the static HTML")

    monkeypatch.setattr(zs, "start_zmq_server_as_subprocess", refuse)
    monkeypatch.setattr(mv, "start_zmq_server_as_subprocess", refuse)
    monkeypatch.setattr(subprocess, "Popen", refuse)
    out = vis.animate_result(result, html=tmp_path / "sub" / "anim.html", robot=robot)
    assert out == tmp_path / "sub" / "anim.html"
    assert out.read_text(encoding="utf-8").lstrip().startswith("<!DOCTYPE html>")
    assert [p.name for p in out.parent.iterdir()] == ["anim.html"]  # atomic: no temporary left
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask  # a normal file mode, not mkstemp's 0600


def test_empty_scene_has_the_same_viewer_and_nothing_drawn(result, robot):
    empty = vis.static_html(result, FPS, robot, draw_robot=False, draw_path=False)
    types = [c["type"] for c in vis.html_commands(empty)]
    assert "set_object" not in types and "set_animation" not in types
    assert vis.external_urls(empty) == []


def test_result_without_robot_is_refused(result):
    from robopath.exceptions import RobopathError

    bare = {k: v for k, v in result.items() if k != "robot"}
    with pytest.raises(RobopathError, match="no robot"):
        vis.static_html(bare)


# --------------------------------------------------------------------------------- live server
def _listening(pid: int) -> list[tuple[str, int]]:
    """(address, port) of the TCP sockets process ``pid`` listens on (from /proc)."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        m = re.fullmatch(r"socket:\[(\d+)\]", target)
        if m:
            inodes.add(m.group(1))
    out = []
    for table, family in (("/proc/net/tcp", socket.AF_INET), ("/proc/net/tcp6", socket.AF_INET6)):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if f[3] != "0A" or f[9] not in inodes:  # 0A = LISTEN
                continue
            hexaddr, hexport = f[1].split(":")
            raw = bytes.fromhex(hexaddr)
            if family == socket.AF_INET:
                addr = socket.inet_ntop(family, raw[::-1])
            else:
                addr = socket.inet_ntop(family, b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4)))
            out.append((addr, int(hexport, 16)))
    return out


def _gone(pid: int) -> bool:
    try:
        os.killpg(pid, 0)
    except ProcessLookupError:
        return True
    stat = Path(f"/proc/{pid}/stat")
    return not stat.exists() or stat.read_text().rsplit(")", 1)[1].split()[0] == "Z"


def _other_address() -> str | None:
    """A non-loopback IPv4 address of this machine, if any."""
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("192.0.2.1", 9))  # TEST-NET-1: no packet is sent for UDP connect
            addr = s.getsockname()[0]
    except OSError:
        return None
    return None if addr.startswith("127.") or addr == "0.0.0.0" else addr


async def _websocket_scene(url: str, quiet: float = 1.0) -> list[dict]:
    """The messages a browser connecting to the server receives (until ``quiet`` s of silence)."""
    import tornado.websocket
    import umsgpack

    conn = await tornado.websocket.websocket_connect(url, connect_timeout=5)
    out = []
    try:
        while True:
            try:
                msg = await asyncio.wait_for(conn.read_message(), quiet)
            except asyncio.TimeoutError:
                break
            if msg is None:
                break
            out.append(umsgpack.unpackb(msg))
    finally:
        conn.close()
    return out


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_live_server_binds_loopback_only_and_leaves_nothing(result, robot, capsys):
    seen: dict = {}

    def ready(server: vis.MeshcatServer) -> None:
        seen["pid"] = server.pid
        seen["cmdline"] = Path(f"/proc/{server.pid}/cmdline").read_bytes().split(b"\0")
        seen["listening"] = _listening(server.pid)
        seen["url"] = server.web_url
        with urllib.request.urlopen(server.web_url, timeout=5) as reply:
            seen["status"], seen["page"] = reply.status, reply.read().decode("utf-8")
        port = int(server.web_url.rsplit(":", 1)[1].split("/")[0])
        other = _other_address()
        if other is not None:
            with pytest.raises(OSError):
                socket.create_connection((other, port), timeout=2).close()
        ws = "ws://" + server.web_url.split("//", 1)[1].split("/", 1)[0] + "/"
        seen["ws"] = asyncio.run(_websocket_scene(ws))

    url = vis.serve_result(result, FPS, robot, duration=0.5, ready=ready)
    assert url == seen["url"] and url.startswith("http://127.0.0.1:")
    assert vis.SERVER_MARKER.encode() in seen["cmdline"]
    assert seen["listening"], "the server listens on a web port and a ZeroMQ port"
    assert {addr for addr, _ in seen["listening"]} == {"127.0.0.1"}, seen["listening"]
    assert len(seen["listening"]) == 2
    assert seen["status"] == 200 and "MeshCat" in seen["page"]
    types = [m["type"] for m in seen["ws"]]
    assert "set_object" in types and "set_animation" in types, types
    assert url in capsys.readouterr().out
    assert _gone(seen["pid"]), "the meshcat server process group is gone"
    with pytest.raises(urllib.error.URLError):
        urllib.request.urlopen(url, timeout=2)


def test_live_server_stops_on_ctrl_c(result, robot):
    seen: dict = {}

    def interrupt(server: vis.MeshcatServer) -> None:
        seen["pid"] = server.pid
        raise KeyboardInterrupt

    vis.serve_result(result, FPS, robot, duration=30.0, ready=interrupt)
    assert _gone(seen["pid"])


def test_sigterm_ends_the_live_viewer_with_143(result, tmp_path):
    """``robopath animate RESULT`` (the live viewer) on SIGTERM: exit 143 with robopath's
    line (Ctrl-C's quiet "stopped" and exit 0 are for a person at the terminal), no
    traceback, the meshcat server's process group gone."""
    import json

    import psutil

    path = tmp_path / "r.json"
    path.write_text(json.dumps(result), encoding="utf-8")
    proc = subprocess.Popen([sys.executable, "-m", "robopath", "animate", str(path)],
                            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"))
    try:
        lines = []                        # robopath's line comes once the scene is loaded
        while not any("the animation plays at http://127.0.0.1:" in ln for ln in lines):
            lines.append(proc.stdout.readline().decode())
            assert lines[-1] and len(lines) < 20, lines
        servers = [c.pid for c in psutil.Process(proc.pid).children(recursive=True)]
        assert servers
        proc.send_signal(signal.SIGTERM)
        out, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    err = err.decode()
    assert proc.returncode == 143, err
    assert "Traceback" not in err
    assert [ln for ln in err.splitlines() if ln.strip()] == ["robopath: terminated (SIGTERM)"]
    assert all(_gone(pid) for pid in servers)


def test_server_stop_is_idempotent_and_kills_the_group():
    server = vis.MeshcatServer().start()
    pid = server.pid
    assert server.zmq_url.startswith("tcp://127.0.0.1:")
    server.stop()
    server.stop()
    assert _gone(pid) and server.process is None


# ------------------------------------------------------------------------------------- browser
def _chromium() -> str | None:
    if os.access("/usr/bin/chromium", os.X_OK):
        return "/usr/bin/chromium"
    return shutil.which("chromium") or shutil.which("chromium-browser")


CHROMIUM = _chromium()
needs_chromium = pytest.mark.skipif(CHROMIUM is None,
                                    reason="Chromium not installed: run .ci/install-browser.sh")


def _chromium_args(profile: Path, *extra: str) -> list[str]:
    return [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--no-first-run", "--disable-quic", "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader", f"--user-data-dir={profile}", "--window-size=800,600",
            "--virtual-time-budget=5000", *extra]


def _run_browsers(jobs: list[list[str]], timeout: float = 240.0) -> list[str]:
    """Run the Chromium command lines in parallel; kill each one's process group at the end.

    The timeout is a hang's: a page that renders in 5-15 s idle took over 60 s with two test
    workers and two CPU-bound processes sharing the 2 cores."""
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                              stdin=subprocess.DEVNULL, start_new_session=True) for cmd in jobs]
    outs = []
    try:
        for p in procs:
            try:
                out, _ = p.communicate(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.communicate()
                pytest.fail(f"headless Chromium hung for {timeout} s: {p.args[-1]}")
            outs.append(out.decode("utf-8", "replace"))
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)  # renderer/GPU children, if any are left
            except ProcessLookupError:
                pass
            if p.poll() is None:
                p.wait(timeout=10)
    return outs


_PROBE = """<pre id="robopath-probe"></pre><script>
(function () {
  var a = viewer.animator, out = {actions: a.actions.length, duration: a.duration, keys: []};
  a.actions.forEach(function (act) {
    act.getClip().tracks.forEach(function (t) { out.keys.push(t.times.length); });
  });
  out.last = a.actions.length ? a.actions[0].getClip().tracks[0].times.slice(-1)[0] : null;
  document.getElementById("robopath-probe").textContent = "PROBE" + JSON.stringify(out) + "END";
})();
</script></body>"""


@needs_chromium
def test_browser_draws_the_arm_and_plays_T(result, robot, scene, page, tmp_path):
    import json

    from matplotlib.image import imread

    files = {
        "full": page,
        "empty": vis.static_html(result, FPS, robot, draw_robot=False, draw_path=False),
        "path": vis.static_html(result, FPS, robot, draw_robot=False),
        "probe": page.replace("</body>", _PROBE, 1),
    }
    for name, text in files.items():
        (tmp_path / f"{name}.html").write_text(text, encoding="utf-8")
    jobs = [_chromium_args(tmp_path / f"profile-{n}", f"--screenshot={tmp_path / n}.png",
                           (tmp_path / f"{n}.html").as_uri()) for n in ("full", "empty", "path")]
    jobs.append(_chromium_args(tmp_path / "profile-probe", "--dump-dom",
                               (tmp_path / "probe.html").as_uri()))
    outs = _run_browsers(jobs)

    shots = {n: imread(tmp_path / f"{n}.png")[..., :3] for n in ("full", "empty", "path")}
    assert all(s.shape == (600, 800, 3) for s in shots.values())
    def diff(a: str, b: str) -> tuple[float, float]:
        """Mean absolute pixel difference [0-1] and the fraction of pixels that changed."""
        d = np.abs(shots[a] - shots[b])
        return float(np.mean(d)), float(np.mean(np.any(d > 0.1, axis=-1)))

    drawn, drawn_px = diff("full", "empty")
    arm, arm_px = diff("full", "path")
    print(f"full vs empty: {drawn:.4f} ({drawn_px:.1%} of pixels), "
          f"full vs path only: {arm:.4f} ({arm_px:.1%})")
    # The arm covers about 3 % of the 800 x 600 frame; identical scenes differ by 0.
    assert drawn > 0.003 and drawn_px > 0.01, f"the scene is not drawn ({drawn:.4f}, {drawn_px:.3f})"
    assert arm > 0.003 and arm_px > 0.01, f"the arm is not drawn ({arm:.4f}, {arm_px:.3f})"

    m = re.search(r"PROBE(.*?)END", outs[-1])
    assert m, "the page's script did not run in the browser"
    probe = json.loads(m.group(1))
    assert probe["actions"] == len(scene.animation.clips) > 0
    assert probe["duration"] == pytest.approx(result["total_time"], abs=1e-6)
    assert probe["last"] == pytest.approx(result["total_time"], abs=1e-6)
    assert set(probe["keys"]) == {scene.n_frames}


@needs_chromium
def test_browser_live_viewer_draws_the_arm(result, robot, tmp_path):
    """The live server's page gets the scene over its websocket and shows the moving arm."""
    from matplotlib.image import imread

    shot = tmp_path / "live.png"
    seen: dict = {}

    def ready(server: vis.MeshcatServer) -> None:
        seen["pid"] = server.pid
        _run_browsers([_chromium_args(tmp_path / "profile-live", f"--screenshot={shot}",
                                      server.web_url)])

    vis.serve_result(result, FPS, robot, duration=0.1, ready=ready)
    assert _gone(seen["pid"])
    img = imread(shot)[..., :3]
    # The SCARA's links: orange (0.95, 0.55, 0.15) and blue (0.20, 0.45, 0.85) in its URDF.
    shaded = img / np.maximum(img.max(axis=-1, keepdims=True), 1e-6)
    orange = np.all(np.abs(shaded - np.array([1.0, 0.58, 0.16])) < 0.06, axis=-1)  # not the knots
    assert orange.mean() > 0.002, f"no orange link in the live viewer ({orange.mean():.4f})"


def test_one_live_viewer_shows_each_new_plan_on_the_same_page(result, tmp_path):
    """rp.viewer(): one server and one page for a session; each show() replaces the path,
    the knots and the animation (a 15-knot plan after the 9-knot one), the page in Chromium
    draws the arm, and close() leaves no process."""
    import robopath as rp
    from matplotlib.image import imread

    longer = rp.plan(ROOT / "configs" / "example1_bezier.toml", method="slsqp", samples=15)
    with rp.viewer(fps=15) as v:
        url, pid = v.url, v.server.pid
        first = v.show(result)
        second = v.show(longer)
        assert (v.url, v.server.pid, v.shown) == (url, pid, 2)
        assert len(first.knot_points) == 9 and len(second.knot_points) == 15
        assert second.duration == pytest.approx(longer.total_time)
        assert second.times[-1] == pytest.approx(longer.total_time, abs=1e-12)
        assert np.diff(second.times).max() <= 1 / 15 + 1e-12      # the viewer's own fps
        shot = tmp_path / "live.png"
        _run_browsers([_chromium_args(tmp_path / "profile-v", f"--screenshot={shot}", url)]) \
            if CHROMIUM is not None else None
        assert url.startswith("http://127.0.0.1:") and url in repr(v)
    assert _gone(pid) and v.server.process is None
    with pytest.raises(rp.RobopathError, match="closed"):
        v.show(result)
    # A server that died under it: one message, and the viewer reads closed.
    import os
    import signal

    dead = rp.viewer(fps=15)
    os.killpg(dead.server.pid, signal.SIGKILL)
    dead.server.process.wait(timeout=10)
    with pytest.raises(rp.RobopathError, match=r"the meshcat server exited \(code -9\)"):
        dead.show(result)
    assert "closed" in repr(dead) and dead.server.process is None
    if CHROMIUM is None:
        pytest.skip("Chromium not installed: run .ci/install-browser.sh (the rest passed)")
    img = imread(shot)[..., :3]
    shaded = img / np.maximum(img.max(axis=-1, keepdims=True), 1e-6)
    orange = np.all(np.abs(shaded - np.array([1.0, 0.58, 0.16])) < 0.06, axis=-1)
    assert orange.mean() > 0.002, f"no orange link in the live viewer ({orange.mean():.4f})"


def test_missing_mesh_names_the_link_and_the_search_path(result, tmp_path):
    """A missing mesh no longer aborts (docs/animation.md): one warning names the link, the
    file and where it was searched, and the page is drawn with the link's collision shape."""
    from robopath.exceptions import RobopathWarning

    urdf = tmp_path / "scara_mesh.urdf"
    text = (ROOT / "urdf" / "scara.urdf").read_text(encoding="utf-8")
    text = text.replace('<geometry><cylinder radius="0.08" length="0.4"/></geometry>',
                        '<geometry><mesh filename="package://nowhere/base.stl"/></geometry>', 1)
    assert "package://nowhere" in text
    urdf.write_text(text, encoding="utf-8")
    data = dict(result, robot=dict(result["robot"], urdf=str(urdf)))
    with pytest.warns(RobopathWarning, match=r"mesh package://nowhere/base\.stl not found "
                                             r"\(searched in: .*\); drawn with"):
        page = vis.static_html(data)
    assert isinstance(page, str) and len(page) > 1000
