"""Light meshes for the animation: URDF mesh files decimated, cached and sent as binary arrays.

A MeshCat scene that sends the mesh files as they are embeds each, once per visual that uses it: a
COLLADA (``.dae``) file as its XML text, which the browser then parses with three.js's
ColladaLoader. example-robot-data's ``asr_twodof`` draws seven visuals from four DAE files (15.7 MB,
107 000 triangles): its animation page was 37 MB, and its scene took 6-8 s to appear in headless
Chromium (2.5 MB and 2-3 s with light meshes; docs/animation.md).

With the ``meshes`` extra (trimesh, fast-simplification and pycollada:
``pip install 'robopath[meshes]'``) each mesh file is instead

* loaded once per scene with trimesh (``.dae``, ``.stl``, ``.obj``, ``.ply``...), its parts in the
  file's own frame (node transforms applied; COLLADA's ``<unit>`` and ``<up_axis>`` are ignored,
  as three.js's loader in MeshCat and Pinocchio's assimp loader do);
* welded and decimated per colour to at most :data:`MAX_FACES` triangles in all (quadric edge
  collapse, fast-simplification, at its most careful setting), then split along creases sharper
  than :data:`CREASE_ANGLE`
  so that the browser's smooth vertex normals keep the edges of CAD parts sharp;
* sent as a three.js ``BufferGeometry`` of binary arrays: float32 positions, uint16 (or uint32)
  indices and, when the file has colours of its own, uint8 vertex colours;
* cached on disk under :func:`cache_dir` (keyed by the file's SHA-256 and the settings), so a
  second animation of the same arm does not decimate again.

The HTML page then embeds each distinct mesh once (:mod:`robopath.output.html_page` gives the
other visuals of the same file a clone of it). Without trimesh the mesh files are embedded as
they are (full size) and :class:`MeshLibrary` says once how to install the extra;
with trimesh but without fast-simplification they are converted to binary at full resolution.

trimesh is imported inside the functions: importing this module is cheap.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..exceptions import RobopathWarning

__all__ = ["CREASE_ANGLE", "INSTALL_HINT", "MAX_FACES", "LightMesh", "MeshLibrary", "cache_dir",
           "load_light_mesh", "missing_modules"]

#: Triangles per mesh file after decimation (a file with fewer is kept as it is).
MAX_FACES = 12_000
#: Edges between faces whose normals differ by more than this are kept sharp [deg].
CREASE_ANGLE = 30.0
#: How to install what the light meshes need.
INSTALL_HINT = "pip install 'robopath[meshes]' (trimesh, fast-simplification, pycollada)"
#: Bumped whenever the cached arrays would change for the same file and settings.
_CACHE_FORMAT = 1
#: Smallest colour group that is decimated [triangles]; smaller ones are kept as they are.
_MIN_GROUP = 64
#: fast-simplification's ``agg`` (1-10; lower collapses more carefully), tried in turn until the
#: target is met: 1 keeps the small holes and screws of CAD parts that the default 7 tears at a
#: 4x reduction, but may stop short of the target (then 3, then 7).
_AGGRESSIVENESS = (1, 3, 7)

# ext codes of msgpack-lite's typed arrays (meshcat's viewer decodes them natively)
_EXT = {np.dtype(np.uint8): (0x12, "Uint8Array"), np.dtype(np.uint16): (0x14, "Uint16Array"),
        np.dtype(np.uint32): (0x16, "Uint32Array"), np.dtype(np.float32): (0x17, "Float32Array")}


@dataclass(frozen=True)
class LightMesh:
    """A mesh file's triangles, ready for the browser.

    Attributes:
        vertices: vertex positions in the file's frame, (n, 3) float32 [m] (before the URDF's
            ``scale``, which the visualizer applies).
        faces: vertex indices of the triangles, (m, 3) uint32.
        colors: RGBA per vertex, (n, 4) uint8; alpha 0 marks vertices of parts without a colour
            of their own (drawn in the URDF's colour).
        original_faces: triangles in the file.
        decimated: whether the triangles were reduced.
    """

    vertices: np.ndarray
    faces: np.ndarray
    colors: np.ndarray
    original_faces: int
    decimated: bool

    @property
    def has_colors(self) -> bool:
        """Whether some part of the file has a colour of its own."""
        return bool(len(self.colors)) and bool(np.any(self.colors[:, 3] > 0))

    @property
    def bounds(self) -> np.ndarray:
        """The axis-aligned bounding box, [[xmin, ymin, zmin], [xmax, ymax, zmax]] [m]."""
        return np.array([self.vertices.min(axis=0), self.vertices.max(axis=0)], dtype=float)


def missing_modules(suffix: str = ".dae") -> list[str]:
    """The Python distributions the light meshes of a file type need but cannot import.

    Args:
        suffix: the mesh file's extension (pycollada is needed for ``.dae`` only).

    Returns:
        Distribution names (``trimesh``, ``fast-simplification``, ``pycollada``); empty when
        everything is installed.
    """
    needed = [("trimesh", "trimesh"), ("fast_simplification", "fast-simplification")]
    if suffix.lower() == ".dae":
        needed.append(("collada", "pycollada"))
    return [dist for module, dist in needed if importlib.util.find_spec(module) is None]


def cache_dir() -> Path:
    """The folder of the cached light meshes.

    ``$ROBOPATH_CACHE_DIR/meshes`` if that variable is set, else
    ``$XDG_CACHE_HOME/robopath/meshes`` (``~/.cache/robopath/meshes`` by default). Nothing is
    cached when it cannot be written.
    """
    root = os.environ.get("ROBOPATH_CACHE_DIR")
    if root:
        return Path(root).expanduser() / "meshes"
    xdg = os.environ.get("XDG_CACHE_HOME") or str(Path("~/.cache").expanduser())
    return Path(xdg) / "robopath" / "meshes"


def _file_key(path: Path, max_faces: int, decimate: bool) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    settings = f"{_CACHE_FORMAT}-{max_faces if decimate else 0}-{CREASE_ANGLE:g}"
    return f"{digest.hexdigest()[:32]}-{settings}"


def _read_cache(file: Path) -> LightMesh | None:
    try:
        with np.load(file, allow_pickle=False) as z:
            return LightMesh(z["vertices"].astype(np.float32), z["faces"].astype(np.uint32),
                             z["colors"].astype(np.uint8), int(z["original_faces"]),
                             bool(z["decimated"]))
    except (OSError, ValueError, KeyError):
        return None


def _write_cache(file: Path, mesh: LightMesh) -> None:
    """Store a light mesh atomically; a cache that cannot be written is skipped silently."""
    try:
        file.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{file.stem}.", suffix=".npz", dir=file.parent)
    except OSError:
        return
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, vertices=mesh.vertices, faces=mesh.faces, colors=mesh.colors,
                     original_faces=mesh.original_faces, decimated=mesh.decimated)
        os.replace(tmp, file)
    except OSError:
        try:
            os.unlink(tmp)
        except OSError:
            pass


def _parts(path: Path) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """(vertices, faces, RGBA or None) of every part of a mesh file, in the file's frame."""
    import trimesh

    loaded = trimesh.load(str(path), force="scene", process=False)
    parts = []
    for node in loaded.graph.nodes_geometry:
        transform, name = loaded.graph[node]
        mesh = loaded.geometry.get(name)
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        vertices = np.asarray(mesh.vertices, dtype=float)
        transform = np.asarray(transform, dtype=float)
        if not np.allclose(transform, np.eye(4)):
            vertices = vertices @ transform[:3, :3].T + transform[:3, 3]
        parts.append((vertices, np.asarray(mesh.faces, dtype=np.int64), _part_color(mesh)))
    return parts


def _part_color(mesh: Any) -> np.ndarray | None:
    """The RGBA colour a mesh part carries in its file (material or uniform face colour)."""
    visual = getattr(mesh, "visual", None)
    material = getattr(visual, "material", None)
    if material is not None:
        color = getattr(material, "main_color", None)
        if color is not None:
            return np.asarray(color, dtype=np.uint8)[:4]
    if getattr(visual, "kind", None) == "face":
        colors = np.asarray(visual.face_colors, dtype=np.uint8)
        if len(colors):
            return colors[0]  # one colour per part (a per-face palette would cost more bytes)
    return None


def _weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge coincident vertices (a file's per-face copies) so that decimation sees one surface."""
    scale = max(float(np.ptp(vertices, axis=0).max()), 1e-12)
    keys = np.round(vertices / (scale * 1e-7)).astype(np.int64)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    welded = inverse.reshape(-1)[faces]
    keep = ((welded[:, 0] != welded[:, 1]) & (welded[:, 1] != welded[:, 2])
            & (welded[:, 0] != welded[:, 2]))
    return vertices[first], welded[keep]


def _simplify(vertices: np.ndarray, faces: np.ndarray,
              target: int) -> tuple[np.ndarray, np.ndarray]:
    """Quadric edge collapse down to about ``target`` triangles (fast-simplification)."""
    import fast_simplification

    if len(faces) <= target:
        return vertices, faces
    best = vertices, faces
    for agg in _AGGRESSIVENESS:
        v, f = fast_simplification.simplify(vertices.astype(np.float64), faces.astype(np.int32),
                                            target_reduction=1.0 - target / len(faces), agg=agg)
        if 0 < len(f) < len(best[1]):
            best = np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)
        if len(best[1]) <= 1.05 * target:
            break
    return best


def _crease_split(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split the vertices along creases sharper than :data:`CREASE_ANGLE`.

    The browser computes smooth normals per vertex (meshcat: ``computeVertexNormals``); a
    vertex shared across a sharp edge would round it off, so such edges get their own vertices.
    """
    import trimesh

    mesh = trimesh.Trimesh(vertices, faces, process=False, validate=False)
    try:
        split = trimesh.graph.smooth_shade(mesh, angle=np.radians(CREASE_ANGLE))
    except Exception:  # noqa: BLE001 - degenerate geometry: keep it as it is
        return vertices, faces
    return np.asarray(split.vertices, dtype=float), np.asarray(split.faces, dtype=np.int64)


def _build(path: Path, max_faces: int, decimate: bool) -> LightMesh:
    """Load, weld, decimate (per colour) and crease-split a mesh file."""
    parts = _parts(path)
    if not parts:
        raise ValueError("no triangles")
    groups: dict[tuple[int, ...], list[tuple[np.ndarray, np.ndarray]]] = {}
    for vertices, faces, color in parts:
        key = (0, 0, 0, 0) if color is None else tuple(int(c) for c in color)
        groups.setdefault(key, []).append((vertices, faces))
    total = sum(len(f) for _, f, _ in parts)
    out_v, out_f, out_c, offset, reduced = [], [], [], 0, False
    for color, members in groups.items():
        starts = np.cumsum([0] + [len(v) for v, _ in members])
        v = np.vstack([m[0] for m in members])
        f = np.vstack([m[1] + s for m, s in zip(members, starts[:-1])])
        v, f = _weld(v, f)
        if decimate and total > max_faces and len(f) > _MIN_GROUP:
            target = max(_MIN_GROUP, int(round(max_faces * len(f) / total)))
            n = len(f)
            v, f = _simplify(v, f, target)
            reduced = reduced or len(f) < n
        v, f = _crease_split(v, f)
        out_v.append(v)
        out_f.append(f + offset)
        out_c.append(np.tile(np.asarray(color, dtype=np.uint8), (len(v), 1)))
        offset += len(v)
    return LightMesh(np.vstack(out_v).astype(np.float32), np.vstack(out_f).astype(np.uint32),
                     np.vstack(out_c).astype(np.uint8), int(total), reduced)


_MEMO: dict[tuple[str, int, int, int, bool], LightMesh] = {}


def load_light_mesh(path: str | Path, max_faces: int = MAX_FACES, *, decimate: bool | None = None,
                    cache: bool = True) -> LightMesh:
    """A mesh file as a :class:`LightMesh`, decimated to at most ``max_faces`` triangles.

    Args:
        path: the mesh file (any format trimesh reads: ``.dae`` needs pycollada).
        max_faces: the triangle budget of the whole file; a file with fewer triangles is kept.
        decimate: reduce the triangles (default: when fast-simplification is installed).
        cache: read and write the disk cache (:func:`cache_dir`).

    Returns:
        The light mesh (also kept in memory for this process).

    Raises:
        ImportError: trimesh (or pycollada for a ``.dae`` file) is not installed.
        ValueError, OSError: the file cannot be read or has no triangles.
    """
    path = Path(path).resolve()
    if decimate is None:
        decimate = importlib.util.find_spec("fast_simplification") is not None
    stat = path.stat()
    memo_key = (str(path), stat.st_mtime_ns, stat.st_size, int(max_faces), bool(decimate))
    if memo_key in _MEMO:
        return _MEMO[memo_key]
    file = None
    if cache:
        file = cache_dir() / f"{_file_key(path, int(max_faces), decimate)}.npz"
        mesh = _read_cache(file) if file.is_file() else None
        if mesh is not None:
            _MEMO[memo_key] = mesh
            return mesh
    mesh = _build(path, int(max_faces), decimate)
    if file is not None:
        _write_cache(file, mesh)
    _MEMO[memo_key] = mesh
    return mesh


# ----------------------------------------------------------------------------- meshcat objects
def _pack(array: np.ndarray, normalized: bool = False) -> dict[str, Any]:
    """A three.js buffer attribute of a (k, n) array, as meshcat's viewer decodes it."""
    import umsgpack

    array = np.ascontiguousarray(array)
    code, name = _EXT[array.dtype]
    return {"itemSize": int(array.shape[1]) if array.ndim == 2 else 1, "type": name,
            "array": umsgpack.Ext(code, array.tobytes()), "normalized": bool(normalized)}


def _buffer_geometry(mesh: LightMesh, colors: np.ndarray | None):
    """A meshcat geometry (``BufferGeometry``) of binary arrays; uint16 indices when they fit."""
    import meshcat.geometry as mg

    class BufferMesh(mg.Geometry):
        def lower(self, object_data: Any) -> dict[str, Any]:
            faces = mesh.faces.astype(np.uint16 if len(mesh.vertices) < 65_536 else np.uint32)
            attributes = {"position": _pack(mesh.vertices.astype(np.float32))}
            if colors is not None:
                attributes["color"] = _pack(colors, normalized=True)
            return {"uuid": self.uuid, "type": "BufferGeometry",
                    "data": {"attributes": attributes, "index": _pack(faces.reshape(-1))}}

    return BufferMesh()


def _color_int(rgba: Sequence[float]) -> int:
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in list(rgba)[:3])
    return (r << 16) + (g << 8) + b


@dataclass
class MeshLibrary:
    """The light meshes of one scene, and what the hook of the robot's visualizer asks for.

    :meth:`meshcat_object` is what :class:`robopath.output.robot_scene.RobotDrawing` asks for
    each mesh file: it returns the geometry and material of a mesh file (loaded once per scene),
    or None to send the file itself (trimesh missing, or a file trimesh cannot read). :meth:`report` then warns, once, when meshes were
    sent at full size for want of the ``meshes`` extra.

    Args:
        max_faces: triangles per mesh file (:data:`MAX_FACES`).
        cache: use the disk cache.

    Attributes:
        files: every mesh file asked for, with its light mesh (None: the file is sent as it is).
        missing: distributions that would have made the meshes lighter.
    """

    max_faces: int = MAX_FACES
    cache: bool = True
    files: dict[str, LightMesh | None] = field(default_factory=dict)
    missing: set[str] = field(default_factory=set)
    errors: dict[str, str] = field(default_factory=dict)

    def light_mesh(self, path: str) -> LightMesh | None:
        """The light mesh of a file (None: the file itself should be sent)."""
        key = str(Path(path).resolve())
        if key in self.files:
            return self.files[key]
        missing = missing_modules(Path(path).suffix)
        self.missing.update(missing)
        mesh = None
        if "trimesh" not in missing and "pycollada" not in missing:
            try:
                mesh = load_light_mesh(path, self.max_faces, cache=self.cache,
                                       decimate="fast-simplification" not in missing)
            except Exception as err:  # noqa: BLE001 - any unreadable file: sent as it is
                self.errors[key] = f"{type(err).__name__}: {err}"
        self.files[key] = mesh
        return mesh

    def meshcat_object(self, path: str, rgba: Sequence[float], override: bool):
        """The meshcat geometry and material of one visual's mesh file.

        Args:
            path: the resolved mesh file.
            rgba: the visual's colour (the URDF's material, or Pinocchio's default grey).
            override: the URDF gives the visual a material: it colours the whole mesh; otherwise
                the file's own colours are kept and parts without one take ``rgba``.

        Returns:
            ``(geometry, material)`` for ``node.set_object``, or None.
        """
        import meshcat.geometry as mg

        mesh = self.light_mesh(path)
        if mesh is None:
            return None
        rgba = [float(c) for c in list(rgba)[:4]] + [1.0] * max(0, 4 - len(list(rgba)[:4]))
        opacity = min(max(rgba[3], 0.0), 1.0)
        if override or not mesh.has_colors:
            geometry = _buffer_geometry(mesh, None)
            material = mg.MeshPhongMaterial(color=_color_int(rgba), opacity=opacity,
                                            transparent=opacity < 1.0)
        else:
            colors = mesh.colors[:, :3].copy()
            own = mesh.colors[:, 3] > 0
            colors[~own] = [int(round(255 * min(max(c, 0.0), 1.0))) for c in rgba[:3]]
            geometry = _buffer_geometry(mesh, colors)
            material = mg.MeshPhongMaterial(color=0xFFFFFF, vertexColors=True, opacity=opacity,
                                            transparent=opacity < 1.0)
        return geometry, material

    def report(self) -> None:
        """Warn once (one line) when mesh files were sent at full size for want of the extra."""
        if not self.files or not self.missing:
            return
        full = [p for p, m in self.files.items() if m is None or not m.decimated]
        heavy = [p for p in full if (self.files[p] is None or
                                     self.files[p].original_faces > self.max_faces)]
        if not heavy:
            return
        size = sum(Path(p).stat().st_size for p in heavy if Path(p).is_file()) / 1e6
        warnings.warn(f"{len(heavy)} mesh file(s) ({size:.1f} MB) are drawn at full resolution "
                      f"(missing: {', '.join(sorted(self.missing))}); for lighter, faster "
                      f"animations: {INSTALL_HINT}", RobopathWarning, stacklevel=3)
