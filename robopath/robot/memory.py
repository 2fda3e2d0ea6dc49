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

from ..exceptions import ConfigError

__all__ = ["PREFIX", "is_memory", "register", "model_or_file", "source_of", "urdf_text"]

#: The prefix of a model from memory.
PREFIX = "mem:"
_TEXTS: dict[str, str] = {}
#: The URDF file a registered model was built from (``urdf=`` beside ``model=``).
_SOURCES: dict[str, str] = {}


def is_memory(value: Any) -> bool:
    """Whether ``value`` names a model from memory (``"mem:..."``)."""
    return isinstance(value, str) and value.startswith(PREFIX)


def register(model: Any) -> str:
    """Register a model (a ``pinocchio.Model`` or a ``RobotWrapper``) and return its name.

    Raises:
        RobotModelError: not such a model, or one URDF cannot express (one line).
    """
    from .from_model import model_of, urdf_from_model

    m = model_of(model)
    text = urdf_from_model(m)
    # A name a path keeps as it is (robot.urdf is a Path: "a//b" would read back as "a/b").
    clean = "".join(c if c.isalnum() or c in "-_." else "_" for c in (m.name or "robot"))
    base = f"{PREFIX}{clean}"
    for name, known in _TEXTS.items():      # the same model again: the same name
        if known == text and (name == base or name.startswith(base + "#")):
            return name
    name, k = base, 1
    while name in _TEXTS:
        k += 1
        name = f"{base}#{k}"
    _TEXTS[name] = text
    return name


def model_or_file(model: Any, urdf: str) -> str:
    """``urdf=`` beside ``model=``: the URDF (a path or ``erd:NAME``) where the model is that
    file's model (the same joints, frames, inertias and limits; later commands can rebuild it),
    else the model registered as ``mem:NAME`` with the file recorded as its source
    (:func:`source_of`: the result names it; a changed model, such as other inertias, is
    planned as given).

    Raises:
        RobotModelError: not such a model; URDFError: the file cannot be read.
    """
    import pinocchio as pin

    from . import erd
    from .from_model import model_of, urdf_from_model
    from ..exceptions import URDFError

    text = urdf_from_model(model_of(model))
    path = erd.resolve(urdf, "urdf") if erd.is_erd(urdf) else Path(str(urdf)).resolve()
    try:
        file_text = urdf_from_model(pin.buildModelFromUrdf(str(path)))
    except (RuntimeError, ValueError, OSError) as err:
        raise URDFError(f"urdf={urdf!s} beside model=: cannot read it ({err})", str(urdf),
                        file=str(path)) from None
    if file_text == text:
        return str(urdf)
    name = register(model)
    _SOURCES[name] = str(path)
    return name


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
