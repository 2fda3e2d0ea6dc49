"""The animation's self-contained HTML page, recorded without a MeshCat server.

:class:`SceneRecorder` is a stand-in for meshcat's ``ViewerWindow``: it keeps the scene tree
the server would keep, and ``meshcat.Visualizer(window=SceneRecorder()).static_html()`` asks it
for the page (:func:`scene_html`). Unlike meshcat's own page (one asynchronous ``fetch`` per
command) the commands are embedded as one JSON list and replayed synchronously, in order; each
distinct mesh is embedded once (the other visuals of it are instances: clones sharing its
geometry, :func:`html_instances`), and the camera's orbit target is moved to the workspace's
centre. :func:`html_commands` decodes a page's commands; :func:`external_urls` lists what a
browser could load from the network (nothing, for these pages).
"""

from __future__ import annotations

import base64
import html as html_lib
import re
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..exceptions import RobopathError

__all__ = ["SceneRecorder", "external_urls", "html_commands", "html_instances", "scene_html"]

# XML namespace names are identifiers, not resources: the browser never loads them.
_NAMESPACE_URLS = ("http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg",
                   "http://www.w3.org/1999/xlink", "http://www.w3.org/1998/Math/MathML",
                   "http://www.w3.org/XML/1998/namespace", "http://www.w3.org/2000/xmlns/")



class SceneRecorder:
    """A stand-in for ``meshcat.visualizer.ViewerWindow`` that needs no server.

    It keeps the scene tree as ``meshcat-server`` does (the same rules for objects, properties,
    transforms, animations and deletions), so ``meshcat.Visualizer(window=SceneRecorder()).static_html()`` builds the
    page the server would build, in a simpler form: the commands are decoded and run
    synchronously, in tree order, with the animation last (see :func:`scene_html`).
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
        return scene_html(self.commands(), self.title, self.label, self.camera)

    def request_web_url(self) -> None:
        return None

    def open(self) -> "SceneRecorder":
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


def scene_html(commands: Sequence[bytes], title: str, label: str,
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
