"""Tests of mesh-heavy animations (robopath.output.meshes): example-robot-data's ``asr_twodof``.

Its URDF draws seven visuals from four distinct COLLADA files (31 MB of DAE text, 107 000
triangles); Pinocchio's visualizer embedded one DAE per visual, a 37 MB page. Checked here:

- the animation page is under 10 MB and embeds each distinct mesh once (the other visuals are
  instances of it), every visual is still drawn and animated;
- the decimated mesh keeps its bounding box (against coal's assimp loader, independent of
  trimesh), stays within the triangle budget and keeps the file's colours;
- the light meshes are cached on disk: a second animation builds nothing;
- a missing mesh file falls back to the link's collision geometry (or a cylinder to its child
  joint) with one warning line, exit 0;
- without the ``meshes`` extra the page has the full meshes (each once) and one line says how to
  install it; an arm without mesh files (the SCARA) gets no such line;
- the live viewer frames the path like the HTML file (its page's orbit target and camera);
- with headless Chromium: the page renders and draws the arm.
"""

from __future__ import annotations

import asyncio
import hashlib
import json
import os
import re
import subprocess
import sys
import time
import urllib.request
import warnings
from importlib.metadata import distribution
from pathlib import Path

import numpy as np
import pytest

from robopath.cli import main
from robopath.config import config_from_dict
from robopath.exceptions import RobopathWarning
from robopath.output import animation as vis
from robopath.output import meshes
from robopath.planner import build_problem, plan

from test_visualization import (CHROMIUM, _chromium_args, _run_browsers, _websocket_scene,
                                assert_same_scene_as_pinocchio, needs_chromium)

pytest.importorskip("trimesh", reason="the meshes extra: pip install 'robopath[meshes]'")
pytest.importorskip("fast_simplification", reason="the meshes extra: pip install 'robopath[meshes]'")
pytest.importorskip("collada", reason="the meshes extra: pip install 'robopath[meshes]'")

SHARE = Path(str(distribution("example-robot-data").locate_file("cmeel.prefix/share")))
ASR_DIR = SHARE / "example-robot-data" / "robots" / "asr_twodof_description"
ASR_URDF = ASR_DIR / "urdf" / "TwoDofs.urdf"
C_FLANGE = ASR_DIR / "qb_meshes" / "dae" / "qb_c_flange_m.dae"
FRAME = ASR_DIR / "qb_meshes" / "dae" / "qbmove_frame_m.dae"
FPS = 10.0
#: The seven visuals and the mesh file each draws (Pinocchio names them <link>_<index>).
VISUALS = {"ground_0": "Base2Dof_4040_m.dae", "ground_1": "qb_base_flange_m.dae",
           "ground_2": "qbmove_frame_m.dae", "Link1_0": "qb_c_flange_m.dae",
           "Link1_1": "qbmove_frame_m.dae", "Link2_0": "qb_c_flange_m.dae",
           "Link2_1": "qbmove_frame_m.dae"}
NODE = "/meshcat/robopath/robot/visuals/"
ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """A fresh light-mesh cache for this module (never the user's ~/.cache)."""
    root = tmp_path_factory.mktemp("robopath-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROBOPATH_CACHE_DIR", str(root))
        meshes._MEMO.clear()
        yield root / "meshes"
    meshes._MEMO.clear()


@pytest.fixture(scope="module")
def result() -> dict:
    """A short joint-space plan of asr_twodof's two joints (SLSQP, URDF limits and a jerk limit)."""
    assert ASR_URDF.is_file(), ASR_URDF
    cfg = {"title": "asr_twodof",
           "robot": {"urdf": str(ASR_URDF), "joints": ["J1", "J2"]},
           "path": {"curve": "joints", "points": [[0, 0], [40, 30], [80, -20]]},
           "limits": {"from_urdf": True, "jerk": [[-300, 300], [-300, 300]]},
           "optimizer": {"method": "slsqp", "initial": 1.0}}
    out = plan(build_problem(config_from_dict(cfg)), method="slsqp")
    assert out.feasible
    return out.to_dict()


def _write_result(result: dict, folder: Path, urdf: Path | None = None) -> Path:
    data = dict(result) if urdf is None else dict(result, robot=dict(result["robot"], urdf=str(urdf)))
    path = folder / "result.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def _mesh_digest(obj: dict) -> str:
    """Hash of a set_object's geometry arrays (its positions and indices)."""
    geometry = obj["geometries"][0]["data"]
    h = hashlib.sha256(bytes(geometry["attributes"]["position"]["array"].data))
    h.update(bytes(geometry["index"]["array"].data))
    return h.hexdigest()


@pytest.fixture(scope="module")
def page(result, cache, tmp_path_factory) -> tuple[str, float, int]:
    """``robopath animate --html`` of the plan: the page, its build time [s] and its size [B]."""
    folder = tmp_path_factory.mktemp("asr")
    rjson = _write_result(result, folder)
    out = folder / "asr.html"
    start = time.perf_counter()
    assert main(["animate", str(rjson), "--html", str(out), "--fps", f"{FPS:g}"]) == 0
    elapsed = time.perf_counter() - start
    return out.read_text(encoding="utf-8"), elapsed, out.stat().st_size


# ------------------------------------------------------------------------------ size and sharing
def test_asr_page_is_under_10_MB_and_embeds_each_mesh_once(page):
    text, elapsed, size = page
    dae_bytes = sum(next(ASR_DIR.rglob(name)).stat().st_size for name in set(VISUALS.values()))
    print(f"asr_twodof page: {size / 1e6:.2f} MB ({dae_bytes / 1e6:.1f} MB of distinct DAE files), "
          f"built in {elapsed:.2f} s")
    assert dae_bytes > 15e6  # the files this page replaces
    assert 0.9e6 < size < 10e6
    commands = vis.html_commands(text)
    instances = vis.html_instances(text)
    drawn = {c["path"][len(NODE):]: c for c in commands
             if c["type"] == "set_object" and c["path"].startswith(NODE)}
    # Four distinct files: four embedded meshes, each once; the other three visuals are instances.
    assert sorted(drawn) == ["Link1_0", "ground_0", "ground_1", "ground_2"]
    digests = [_mesh_digest(c["object"]) for c in drawn.values()]
    assert len(set(digests)) == 4
    sources = {i["path"][len(NODE):]: i["source"][len(NODE):] for i in instances}
    assert sources == {"Link1_1": "ground_2", "Link2_0": "Link1_0", "Link2_1": "ground_2"}
    assert all(VISUALS[dst] == VISUALS[src] for dst, src in sources.items())
    # The geometries are binary three.js buffers, the decimated ones within the budget.
    for name, c in drawn.items():
        geometry = c["object"]["geometries"][0]
        assert geometry["type"] == "BufferGeometry"
        triangles = len(geometry["data"]["index"]["array"].data) // (3 * 2)  # uint16 indices
        assert geometry["data"]["index"]["type"] == "Uint16Array"
        assert triangles <= 17_653 if name == "ground_0" else triangles <= 1.05 * meshes.MAX_FACES
    assert not any(c["type"] == "set_object" and c["object"]["object"].get("type") ==
                   "_meshfile_object" for c in commands)  # no DAE text


def test_every_visual_is_animated(page, result):
    text = page[0]
    anim = [c for c in vis.html_commands(text) if c["type"] == "set_animation"]
    assert len(anim) == 1
    paths = {a["path"][len(NODE):] for a in anim[0]["animations"] if a["path"].startswith(NODE)}
    assert paths == set(VISUALS)
    n_frames = len(vis.frame_times(result["total_time"], FPS))
    for a in anim[0]["animations"]:
        assert all(len(t["keys"]) == n_frames for t in a["clip"]["tracks"])


def test_light_meshes_are_cached(page, result, cache, monkeypatch):
    files = sorted(cache.glob("*.npz"))
    assert len(files) == 4, files  # one per distinct file
    meshes._MEMO.clear()

    def refuse(*args, **kwargs):
        raise AssertionError("a cached mesh was built again")

    monkeypatch.setattr(meshes, "_build", refuse)
    start = time.perf_counter()
    again = vis.static_html(result, FPS)
    elapsed = time.perf_counter() - start
    print(f"second page from the cache: {elapsed:.2f} s (first animate: {page[1]:.2f} s)")
    first = {_mesh_digest(c["object"]) for c in vis.html_commands(page[0])
             if c["type"] == "set_object" and c["path"].startswith(NODE)}
    second = {_mesh_digest(c["object"]) for c in vis.html_commands(again)
              if c["type"] == "set_object" and c["path"].startswith(NODE)}
    assert first == second


# ---------------------------------------------------------------------------- the light mesh
def test_decimated_mesh_keeps_its_bounding_box_and_colours(cache):
    import coal

    light = meshes.load_light_mesh(C_FLANGE, cache=False)
    bvh = coal.MeshLoader().load(str(C_FLANGE), np.ones(3))  # assimp, not trimesh
    bvh.computeLocalAABB()
    lo, hi = np.array(bvh.aabb_local.min_), np.array(bvh.aabb_local.max_)
    extent = hi - lo
    assert bvh.num_tris == light.original_faces == 44_328
    assert light.decimated and len(light.faces) <= 1.05 * meshes.MAX_FACES
    assert len(light.faces) < light.original_faces / 3
    np.testing.assert_array_less(np.abs(light.bounds - [lo, hi]) / extent, 0.02)
    assert np.all(light.vertices >= lo - 0.01 * extent) and np.all(light.vertices <= hi + 0.01 * extent)
    # The flange's own blue (its COLLADA material), on every vertex.
    assert light.has_colors
    np.testing.assert_array_equal(np.unique(light.colors, axis=0), [[0, 107, 204, 255]])
    # The frame has no material: drawn in the URDF's colour.
    frame = meshes.load_light_mesh(FRAME, cache=False)
    assert not frame.has_colors and frame.original_faces == 24_651


# ------------------------------------------------------------------------------ missing meshes
def _broken_urdf(folder: Path, link: str, collision: str = "") -> Path:
    """A copy of TwoDofs.urdf with ``link``'s first mesh renamed (missing) and, optionally, a
    collision element added to that link."""
    text = ASR_URDF.read_text(encoding="utf-8")
    start = text.index(f'<link name="{link}">')
    head, tail = text[:start], text[start:]
    tail = tail.replace("qb_c_flange_m.dae", "qb_c_flange_missing.dae", 1)
    if collision:
        tail = tail.replace("</link>", collision + "\n    </link>", 1)
    path = folder / "TwoDofs_broken.urdf"
    path.write_text(head + tail, encoding="utf-8")
    return path


def test_missing_mesh_falls_back_to_the_collision_geometry(result, cache, tmp_path):
    """``robopath animate`` (a subprocess: the real stderr) exits 0 with one warning line."""
    box = ('<collision><origin xyz="0 0.05 0" rpy="0 0 0"/>'
           '<geometry><box size="0.03 0.1 0.04"/></geometry></collision>')
    urdf = _broken_urdf(tmp_path, "Link1", box)
    rjson = _write_result(result, tmp_path, urdf)
    out = tmp_path / "broken.html"
    run = subprocess.run([sys.executable, "-m", "robopath", "animate", str(rjson), "--html",
                          str(out), "--fps", "5"], capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == str(out)
    err = run.stderr
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert re.fullmatch(r"robopath: warning: link Link1: mesh package://example-robot-data/robots/"
                        r"asr_twodof_description/qb_meshes/dae/qb_c_flange_missing\.dae not found "
                        r"\(searched in: .*\); drawn with its collision geometry", lines[0]), lines[0]
    assert "Traceback" not in err
    commands = vis.html_commands(out.read_text(encoding="utf-8"))
    objects = {c["path"][len(NODE):]: c["object"] for c in commands
               if c["type"] == "set_object" and c["path"].startswith(NODE)}
    geometry = objects["Link1_0"]["geometries"][0]
    assert geometry["type"] == "BoxGeometry"
    assert [geometry["width"], geometry["height"], geometry["depth"]] == pytest.approx([0.03, 0.1, 0.04])
    # Link2 still draws the flange (now embedded for Link2_0, its first user).
    assert objects["Link2_0"]["geometries"][0]["type"] == "BufferGeometry"


def test_missing_mesh_without_collision_is_a_cylinder_to_the_child_joint(result, cache, tmp_path):
    import pinocchio as pin

    urdf = _broken_urdf(tmp_path, "Link1")
    data = dict(result, robot=dict(result["robot"], urdf=str(urdf)))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = vis.robot_from_result(data)
        geom = robot.visual_model(vis.package_dirs(robot))
    lines = [str(w.message) for w in caught if issubclass(w.category, RobopathWarning)]
    assert len(lines) == 1 and lines[0].startswith("link Link1: mesh ") and \
        lines[0].endswith("drawn with a cylinder to its child joint (no collision geometry)")
    cylinder = geom.geometryObjects[geom.getGeometryId("Link1_0")]
    assert cylinder.geometry.radius == pytest.approx(0.0089)          # 10 % of 0.089 m
    assert 2 * cylinder.geometry.halfLength == pytest.approx(0.089)   # to joint J2
    # From Link1's origin to J2's origin (0, 0.089, 0): centred half way, its axis along y.
    np.testing.assert_allclose(cylinder.placement.translation, [0, 0.0445, 0], atol=1e-9)
    np.testing.assert_allclose(cylinder.placement.rotation[:, 2], [0, 1, 0], atol=1e-9)
    assert isinstance(cylinder.placement, pin.SE3)


def test_full_size_meshes_are_the_scene_pinocchio_draws(result):
    """Without light meshes, the COLLADA files go as Pinocchio's MeshcatVisualizer sends them."""
    robot = vis.robot_from_result(result)
    assert_same_scene_as_pinocchio(robot, np.array([[0.4, -0.3]]))


def test_missing_mesh_stand_ins_are_the_scene_pinocchio_draws(result, tmp_path):
    robot = vis.robot_from_result(dict(result, robot=dict(result["robot"],
                                                          urdf=str(_broken_urdf(tmp_path, "Link1")))))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RobopathWarning)
        assert_same_scene_as_pinocchio(robot, np.array([[0.4, -0.3]]))


# --------------------------------------------------------------------------- without the extra
def test_without_the_extra_full_meshes_each_once_and_one_line(result, cache, tmp_path, capsys,
                                                              monkeypatch):
    monkeypatch.setattr(meshes, "missing_modules",
                        lambda suffix=".dae": ["fast-simplification", "pycollada", "trimesh"])
    rjson = _write_result(result, tmp_path)
    out = tmp_path / "full.html"
    capsys.readouterr()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["animate", str(rjson), "--html", str(out), "--fps", "5"]) == 0
    assert capsys.readouterr().err == ""
    lines = [warnings.formatwarning(w.message, w.category, w.filename, w.lineno) for w in caught]
    assert len(lines) == 1, lines
    assert lines[0].startswith("robopath: warning: 4 mesh file(s) (15.7 MB) are drawn at full "
                               "resolution (missing: fast-simplification, pycollada, trimesh)")
    assert lines[0].endswith("pip install 'robopath[meshes]' (trimesh, fast-simplification, "
                             "pycollada)\n") and lines[0].count("\n") == 1
    text = out.read_text(encoding="utf-8")
    commands = vis.html_commands(text)
    dae = [c for c in commands if c["type"] == "set_object"
           and c["object"]["object"].get("type") == "_meshfile_object"]
    assert len(dae) == 4 and len(vis.html_instances(text)) == 3  # each DAE text once
    print(f"without the extra: {out.stat().st_size / 1e6:.1f} MB")


def test_arm_without_mesh_files_gets_no_install_line(monkeypatch):
    from conftest import CONFIGS

    from robopath.config import load_config

    monkeypatch.setattr(meshes, "missing_modules", lambda suffix=".dae": ["trimesh"])
    scara = plan(build_problem(load_config(CONFIGS / "example1_bezier.toml")), method="slsqp")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        vis.static_html(scara.to_dict(), 5.0)
    assert [str(w.message) for w in caught if issubclass(w.category, RobopathWarning)] == []


# ------------------------------------------------------------------------------- live viewer
def test_live_viewer_frames_the_path(result, cache, tmp_path):
    expected = vis.build_scene(result, fps=FPS)
    view = [v for p in (expected.camera_target, expected.camera_position)
            for v in (p[0], p[2], -p[1])]
    seen: dict = {}

    def ready(server: vis.MeshcatServer) -> None:
        with urllib.request.urlopen(server.web_url, timeout=5) as reply:
            seen["page"] = reply.read().decode("utf-8")
        ws = "ws://" + server.web_url.split("//", 1)[1].split("/", 1)[0] + "/"
        seen["ws"] = asyncio.run(_websocket_scene(ws, quiet=3.0))  # the camera comes last
        # The page gets the scene over its websocket, outside Chromium's virtual time: a loaded
        # machine may dump the page before it has arrived, so try again (a fresh page each time,
        # with a longer budget: 1.5 s failed three times in a row once in a full suite run).
        for attempt in range(5):
            if CHROMIUM is None:
                break
            seen["dom"] = _run_browsers([_chromium_args(
                tmp_path / f"profile-{attempt}", f"--virtual-time-budget={1500 * (attempt + 1)}",
                "--dump-dom", server.web_url)])[0]
            if "data-robopath-view=" in seen["dom"]:
                break

    vis.serve_result(result, FPS, duration=0.1, ready=ready)
    assert vis.VIEW_PROPERTY in seen["page"] and "viewer.connect();" in seen["page"]
    props = [m for m in seen["ws"] if m["type"] == "set_property"
             and m["property"] == vis.VIEW_PROPERTY]
    assert len(props) == 1
    np.testing.assert_allclose(props[0]["value"], view, rtol=0, atol=1e-12)
    # The target is the path's centre, not the world origin.
    assert np.linalg.norm(expected.camera_target) > 0.1
    if CHROMIUM is None:
        pytest.skip("Chromium not installed: the page's camera is not checked")
    m = re.search(r'data-robopath-view="([^"]+)"', seen["dom"])
    assert m, "the viewer page did not apply robopath's view"
    np.testing.assert_allclose(json.loads(m.group(1)), view, rtol=0, atol=1e-6)


# ---------------------------------------------------------------------------------- browser
@needs_chromium
def test_asr_page_renders_in_headless_chromium(page, tmp_path):
    """One second of the animation in headless Chromium (software WebGL): the arm is drawn in
    its files' colours (the flanges' blue, the base profile's grey) and the frames' white."""
    from matplotlib.image import imread

    (tmp_path / "asr.html").write_text(page[0], encoding="utf-8")
    shot = tmp_path / "asr.png"
    start = time.perf_counter()
    _run_browsers([_chromium_args(tmp_path / "profile", "--virtual-time-budget=1000",
                                  f"--screenshot={shot}", (tmp_path / "asr.html").as_uri())])
    elapsed = time.perf_counter() - start
    print(f"asr_twodof page rendered in {elapsed:.1f} s")
    img = imread(shot)[..., :3]
    assert img.shape == (600, 800, 3)
    # The background is a blue gradient, never white, grey or this saturated blue.
    shaded = img / np.maximum(img.max(axis=-1, keepdims=True), 1e-6)
    blue = np.all(np.abs(shaded - np.array([0.0, 107 / 204, 1.0])) < 0.12, axis=-1)
    white = np.all(img > 0.75, axis=-1)   # the frames (no colour of their own: the URDF's 0.9 grey)
    assert blue.mean() > 0.02, f"no blue flange ({blue.mean():.4f})"
    assert white.mean() > 0.02, f"no white frame ({white.mean():.4f})"
