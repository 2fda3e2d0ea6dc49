"""Files shipped with robopath (the SCARA URDF, the thesis's configs), found with or without the source tree."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def data_dir(name: str) -> Path:
    """Return the folder of shipped data ``name`` (``"urdf"`` or ``"configs"``).

    In an installed wheel the folders live inside the package (``robopath/urdf``); in a source
    checkout or an editable install they are the top-level ``urdf/`` and ``configs/``.

    Args:
        name: ``"urdf"`` or ``"configs"``.

    Returns:
        The folder's path.
    """
    candidates = []
    try:
        candidates.append(Path(str(resources.files("robopath") / name)))
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - robopath is importable here
        pass
    candidates.append(Path(__file__).resolve().parent.parent / name)
    for folder in candidates:
        if folder.is_dir():
            return folder
    raise FileNotFoundError(f"robopath's shipped folder {name!r} was not found in {candidates}")


def scara_urdf() -> Path:
    """Path of the thesis's SCARA (Table 1) URDF [file]."""
    return data_dir("urdf") / "scara.urdf"


def config_path(name: str) -> Path:
    """Path of a shipped config, e.g. ``config_path("example1_bezier.toml")``."""
    return data_dir("configs") / name
