"""Files shipped with robopath: the SCARA URDF, the thesis's configs and typed tables.

They live inside the package (``robopath/data/urdf``, ``robopath/data/configs``) and are found
with :mod:`importlib.resources`, so an editable install, a wheel and a source checkout see the
same files. The repository's top-level ``configs/`` and ``urdf/`` are symbolic links to them.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["data_dir", "scara_urdf", "config_path", "thesis_tables_path"]


def data_dir(name: str) -> Path:
    """Return the folder of shipped data ``name`` (``"urdf"`` or ``"configs"``).

    Args:
        name: ``"urdf"`` or ``"configs"``.

    Returns:
        The folder's path.

    Raises:
        FileNotFoundError: the folder is not part of this installation.
    """
    folder = Path(str(resources.files(__name__) / name))
    if not folder.is_dir():
        raise FileNotFoundError(f"robopath's shipped folder {name!r} was not found at {folder}")
    return folder


def scara_urdf() -> Path:
    """Path of the thesis's SCARA (Table 1) URDF [file]."""
    return data_dir("urdf") / "scara.urdf"


def config_path(name: str) -> Path:
    """Path of a shipped config, e.g. ``config_path("example1_bezier.toml")``."""
    return data_dir("configs") / name


def thesis_tables_path() -> Path:
    """Path of the thesis's tables as typed (``thesis_tables.toml``)."""
    return Path(str(resources.files(__name__) / "thesis_tables.toml"))
