"""Models from memory by name: ``mem:NAME`` where a URDF path would be (as ``erd:NAME``).

``rp.plan(model=...)`` registers a ``pinocchio.Model`` (or a ``RobotWrapper``'s) here: its URDF
text (:func:`robopath.robot.from_model.urdf_from_model`) under ``mem:<model name>`` (``#2``,
``#3``... for another model of the same name), for this process only. Configs, results and
messages then name the robot ``mem:...``; a later command in another process (``robopath
animate`` on the result file) cannot find it and says so. NumPy-free until a model is
registered (config validation imports :func:`is_memory`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..exceptions import ConfigError, RobotModelError

__all__ = ["PREFIX", "is_memory", "register", "model_or_file", "source_of", "geometry",
           "urdf_text"]

#: The prefix of a model from memory.
PREFIX = "mem:"
_TEXTS: dict[str, str] = {}
#: The URDF file a registered model was built from (``urdf=`` beside ``model=``).
_SOURCES: dict[str, str] = {}
#: A registered model's geometry: ``{name: (model, {"collision": G, "visual": G})}``.
_GEOMETRY: dict[str, tuple[Any, dict[str, Any]]] = {}


def _geometries(obj: Any, geometry: Any) -> dict[str, Any]:
    """The collision and visual ``pinocchio.GeometryModel`` given (``geometry=``: one for both,
    or ``(collision, visual)``), else a ``RobotWrapper``'s own; empty ones left out.

    Raises:
        RobotModelError: ``geometry`` is neither (one line naming the accepted types).
    """
    import pinocchio as pin

    if geometry is None:
        pair = (getattr(obj, "collision_model", None), getattr(obj, "visual_model", None))
    elif isinstance(geometry, pin.GeometryModel):
        pair = (geometry, geometry)
    elif isinstance(geometry, (tuple, list)) and len(geometry) == 2 and all(
            g is None or isinstance(g, pin.GeometryModel) for g in geometry):
        pair = tuple(geometry)
    else:
        raise RobotModelError("geometry=: expected a pinocchio.GeometryModel (for clearance "
                              "and drawing) or a (collision, visual) pair of them, got "
                              f"{type(geometry).__name__}", type(geometry).__name__)
    out = {kind: g for kind, g in zip(("collision", "visual"), pair)
           if isinstance(g, pin.GeometryModel) and g.ngeoms > 0}
    model = obj if isinstance(obj, pin.Model) else getattr(obj, "model", None)
    for g in out.values():         # each object on a joint and a frame of the model
        for o in g.geometryObjects:
            bad = o.parentJoint >= model.njoints or (
                o.parentFrame < model.nframes and
                model.frames[o.parentFrame].parentJoint != o.parentJoint)
            if bad:
                raise RobotModelError(f"geometry=: object {o.name!r} hangs on joint "
                                      f"{o.parentJoint} (frame {o.parentFrame}), which is not "
                                      f"the model's (it has {model.njoints} joints): give the "
                                      "geometry built for this model", o.name)
    return out


def is_memory(value: Any) -> bool:
    """Whether ``value`` names a model from memory (``"mem:..."``)."""
    return isinstance(value, str) and value.startswith(PREFIX)


def register(model: Any, geometry: Any = None) -> str:
    """Register a model (a ``pinocchio.Model`` or a ``RobotWrapper``) and return its name.

    Args:
        model: the model.
        geometry: its ``pinocchio.GeometryModel`` (collision and drawing) or a ``(collision,
            visual)`` pair; None: a ``RobotWrapper``'s own models, else none (clearance then
            takes robopath's automatic capsules, and drawing needs the URDF file).

    Raises:
        RobotModelError: not such a model, or one URDF cannot express (one line).
    """
    from .from_model import model_of, urdf_from_model

    m = model_of(model)
    text = urdf_from_model(m)
    geoms = _geometries(model, geometry)
    if geoms:                      # a model with its geometry: a name of its own
        for name, (_, known) in _GEOMETRY.items():     # unless it is the same again
            if _TEXTS[name] == text and name not in _SOURCES and \
                    {k: id(g) for k, g in known.items()} == {k: id(g) for k, g in geoms.items()}:
                return name
        name = _new_name(m, text)
        _GEOMETRY[name] = (m, geoms)
        return name
    base = _base(m)
    for name, known in _TEXTS.items():      # the same model again: the same name
        if known == text and (name == base or name.startswith(base + "#")) and \
                name not in _GEOMETRY and name not in _SOURCES:
            return name
    return _new_name(m, text)


def _base(m: Any) -> str:
    # A name a path keeps as it is (robot.urdf is a Path: "a//b" would read back as "a/b").
    clean = "".join(c if c.isalnum() or c in "-_." else "_" for c in (m.name or "robot"))
    return f"{PREFIX}{clean}"


def _new_name(m: Any, text: str) -> str:
    """Register ``text`` under a new name for model ``m``."""
    base = _base(m)
    name, k = base, 1
    while name in _TEXTS:
        k += 1
        name = f"{base}#{k}"
    _TEXTS[name] = text
    return name


def model_or_file(model: Any, urdf: str, geometry: Any = None) -> str:
    """``urdf=`` beside ``model=``: the URDF (a path or ``erd:NAME``) where the model is that
    file's model (the same joints, frames, inertias and limits; later commands can rebuild it),
    else the model registered as ``mem:NAME`` with the file recorded as its source
    (:func:`source_of`: the result names it; a changed model, such as other inertias, is
    planned as given). A ``geometry`` given keeps the model in memory (the file's geometry is
    not the one given).

    Raises:
        RobotModelError: not such a model; URDFError: the file cannot be read.
    """
    import pinocchio as pin

    from . import erd
    from .from_model import model_of, urdf_from_model
    from ..exceptions import URDFError

    m = model_of(model)
    text = urdf_from_model(m)
    path = erd.resolve(urdf, "urdf") if erd.is_erd(urdf) else Path(str(urdf)).resolve()
    try:
        built = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError, OSError) as err:
        raise URDFError(f"urdf={urdf!s} beside model=: cannot read it ({err})", str(urdf),
                        file=str(path)) from None
    if list(built.names) != list(m.names):       # not the file the model came from
        raise RobotModelError(f"urdf={urdf!s} beside model=: its joints "
                              f"{list(built.names)[1:]} are not the model's "
                              f"{list(m.names)[1:]}; give the URDF the model was built from",
                              str(urdf))
    if urdf_from_model(built) == text and geometry is None:
        return str(urdf)
    # A name of its own (the same model given later without urdf= names no source), or the
    # one this model and file had before.
    geoms = _geometries(model, geometry)
    ids = {k: id(g) for k, g in geoms.items()}
    for name, source in _SOURCES.items():
        if source == str(path) and _TEXTS[name] == text and ids == {
                k: id(g) for k, g in _GEOMETRY.get(name, (None, {}))[1].items()}:
            return name
    name = _new_name(m, text)
    if geoms:
        _GEOMETRY[name] = (m, geoms)
    _SOURCES[name] = str(path)
    return name


def geometry(name: str, kind: str, full: Any) -> Any:
    """The ``kind`` (``"collision"`` or ``"visual"``) geometry given with the model ``name``,
    its objects moved onto ``full`` (the model robopath rebuilt from it: the same joint and
    link names, maybe other indices); None where none was given.

    Raises:
        RobotModelError: an object hangs on a joint or frame ``full`` does not have.
    """
    entry = _GEOMETRY.get(str(name))
    if entry is None or kind not in entry[1]:
        return None
    import pinocchio as pin

    src, geoms = entry[0], entry[1][kind]
    out = pin.GeometryModel()
    for obj in geoms.geometryObjects:
        joint = src.names[obj.parentJoint]
        # No frame given (GeometryObject(name, joint, placement, shape)): the joint's link.
        frame = src.frames[obj.parentFrame].name if obj.parentFrame < src.nframes else None
        if frame is None:
            frame = next((f.name for f in full.frames if f.type == pin.FrameType.BODY and
                          full.names[f.parentJoint] == joint), joint)
        if not full.existJointName(joint) or not full.existFrame(frame):
            raise RobotModelError(f"geometry=: object {obj.name!r} hangs on joint {joint!r}, "
                                  f"frame {frame!r}, which the model does not have", obj.name)
        moved = obj.copy()
        moved.parentJoint = full.getJointId(joint)
        moved.parentFrame = full.getFrameId(frame)
        out.addGeometryObject(moved)
    return out


def source_of(name: str) -> str | None:
    """The URDF file the model ``name`` was built from, where ``urdf=`` named it (else None)."""
    return _SOURCES.get(str(name))


def urdf_text(name: str, field: str = "robot.urdf") -> str:
    """The URDF text registered as ``name``.

    Raises:
        ConfigError: no model of that name in this process (naming ``field``).
    """
    try:
        return _TEXTS[str(name)]
    except KeyError:
        raise ConfigError(f"{field}: {name} is a model from memory (rp.plan(model=...)) that "
                          "this process does not hold; a later command needs the URDF file: "
                          "plan with urdf= (the file) instead (a file of that name: write "
                          f"./{name})", str(name), field=field) from None
