"""example-robot-data's robots by name: ``urdf = "erd:ur5"`` (the contract's ``erd:NAME``).

The installed ``example-robot-data`` distribution (a dependency) puts its robots under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots/<folder>/{urdf,robots}/*.urdf``;
they are found with :mod:`importlib.metadata` (no import of the package, no Pinocchio). A
robot's name is its URDF file's stem (``panda``, ``ur5_robot``, ``double_pendulum``,
``TwoDofs``); a stem that two folders share is named ``<folder>/<stem>`` with the folder's
``_description`` or ``_data`` suffix dropped (``anymal_b_simple/anymal``). :data:`ALIASES`
adds the usual short names whose stems differ (``ur5`` is ``ur5_robot``).
``robopath info erd:`` lists every name.

A result records the resolved path, its SHA-256 and, for a file of the package,
``example_robot_data_version`` (:func:`provenance`).
"""

from __future__ import annotations

import difflib
import json
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..exceptions import ConfigError

__all__ = ["PREFIX", "ALIASES", "is_erd", "robots_dir", "robots", "names", "listing", "resolve",
           "version", "provenance"]

#: The prefix that names an example-robot-data robot instead of a file.
PREFIX = "erd:"

#: Short names of robots whose URDF stem differs: alias -> stem.
ALIASES = {"ur5": "ur5_robot", "ur10": "ur10_robot"}

_DISTRIBUTION = "example-robot-data"
_SUFFIXES = ("_description", "_data")


def is_erd(value: Any) -> bool:
    """Whether a URDF value names an example-robot-data robot (``"erd:NAME"``)."""
    return isinstance(value, str) and value.startswith(PREFIX)


def robots_dir() -> Path | None:
    """The installed package's ``robots`` folder, or None when it is not installed."""
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        dist = distribution(_DISTRIBUTION)
    except PackageNotFoundError:
        return None
    folder = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    return folder if folder.is_dir() else None


def version() -> str | None:
    """The installed example-robot-data's version, or None when it is not installed."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version(_DISTRIBUTION)
    except PackageNotFoundError:
        return None


def _folder_name(folder: str) -> str:
    for suffix in _SUFFIXES:
        if folder.endswith(suffix):
            return folder[:-len(suffix)]
    return folder


@lru_cache(maxsize=4)
def _scan(folder: Path) -> dict[str, Path]:
    files = sorted(p for sub in ("urdf", "robots") for p in folder.glob(f"*/{sub}/*.urdf"))
    stems: dict[str, list[Path]] = {}
    for p in files:
        stems.setdefault(p.stem, []).append(p)
    out: dict[str, Path] = {}
    for stem, paths in stems.items():
        if len(paths) == 1:
            out[stem] = paths[0]
        else:
            for p in paths:
                out[f"{_folder_name(p.relative_to(folder).parts[0])}/{stem}"] = p
    for alias, stem in ALIASES.items():
        if stem in out and alias not in out:
            out[alias] = out[stem]
    return dict(sorted(out.items(), key=lambda kv: kv[0].lower()))


def robots() -> dict[str, Path]:
    """Every robot by name -> its URDF file (absolute), sorted by name; {} without the package."""
    folder = robots_dir()
    return {} if folder is None else dict(_scan(folder.resolve()))


def names() -> list[str]:
    """Every robot's name (aliases included), sorted case-insensitively."""
    return list(robots())


def listing(as_json: bool = False) -> str:
    """``robopath info erd:``: one robot a line (its name and its URDF under the robots
    folder), or with ``as_json`` a JSON list of the names.

    Raises:
        ConfigError: example-robot-data is not installed.
    """
    found = robots()
    if not found:
        resolve(PREFIX, "URDF")  # raises: the package is not installed
    if as_json:
        return json.dumps(list(found), indent=2)
    folder = robots_dir().resolve()
    return "\n".join(f"{name}  {path.relative_to(folder).as_posix()}"
                     for name, path in found.items())


def resolve(value: str, field: str = "robot.urdf", file: str | Path | None = None) -> Path:
    """The URDF file of ``"erd:NAME"``.

    Args:
        value: ``"erd:NAME"`` (or the bare name).
        field: the field named in an error (``robot.urdf``, ``URDF``).
        file: the config file named in an error, if any.

    Returns:
        The robot's URDF file (absolute).

    Raises:
        ConfigError: an unknown or empty name (with close names), or example-robot-data not
            installed; one line naming ``file``, ``field`` and ``value``.
    """
    name = value[len(PREFIX):] if is_erd(value) else value
    where = f"{file}: " if file is not None else ""
    found = robots()

    def fail(reason: str) -> ConfigError:
        return ConfigError(f"{where}{field}: {value!r}: {reason}", value, field=field,
                           file=None if file is None else str(file))

    if not found:
        raise fail(f"the {_DISTRIBUTION} package is not installed (pip install "
                   f"{_DISTRIBUTION}), so no robot can be named")
    if name in found:
        return found[name]
    lower = {k.lower(): k for k in found}
    if name.lower() in lower:
        return found[lower[name.lower()]]
    hint = "`robopath info erd:` lists them"
    if not name:
        raise fail(f"no robot named; give erd:NAME, e.g. erd:ur5 ({len(found)} robots: {hint})")
    close = difflib.get_close_matches(name, list(found), n=4, cutoff=0.5) or \
        [k for k in found if name.lower() in k.lower()][:4]
    did = f"did you mean {', '.join(close)}? " if close else ""
    raise fail(f"no such example-robot-data robot ({did}{len(found)} robots: {hint})")


def provenance(path: str | Path) -> dict[str, Any]:
    """What a result records about a URDF of example-robot-data's (empty for another file).

    Args:
        path: the URDF file a robot was built from.

    Returns:
        ``{"example_robot_data_version": ..., "example_robot_data_name": ...}`` when ``path``
        lies in the installed package's robots folder, else ``{}``.
    """
    folder = robots_dir()
    if folder is None:
        return {}
    try:
        resolved = Path(path).resolve()
        resolved.relative_to(folder.resolve())
    except (OSError, ValueError):
        return {}
    out: dict[str, Any] = {"example_robot_data_version": version()}
    named = [k for k, p in robots().items() if p == resolved]
    if named:  # the file's own name before an alias
        out["example_robot_data_name"] = next((k for k in named if k not in ALIASES), named[0])
    return out
