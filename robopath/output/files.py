"""Writing files: atomic writes and a result's files (JSON, CSV, figures).

Every file is written atomically: to a temporary file in the same folder, then renamed over the
target, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..exceptions import OutputError
from ..results import PlanResult

__all__ = ["write_atomic", "write_result_files"]


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write a file atomically (temporary file in the same folder, then rename).

    Args:
        path: the target file; its folder is created if missing.
        data: text or bytes.

    Returns:
        The path written.

    Raises:
        OutputError: the folder cannot be created or written.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:
        raise OutputError(f"cannot write {path}: {err.strerror or err}", str(path)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp makes the file 0600: give it the permissions a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException as err:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(err, OSError):
            raise OutputError(f"cannot write {path}: {err.strerror or err}", str(path)) from None
        raise
    return path


def write_result_files(result: PlanResult, folder: Path | None = None, robot=None,
                       json_file: Path | None = None, plots: bool = True) -> list[Path]:
    """Write a result's files: ``result.json``, ``trajectory.csv`` and the PNG figures into
    ``folder``, then the result JSON to ``json_file`` (last, so a failure before it leaves no
    result file claiming success). Every file is written atomically.

    Args:
        result: the result.
        folder: the output folder (None: none).
        robot: the robot model, for the CSV's torques and tip columns and the figures.
        json_file: a separate result JSON (None: none).
        plots: write the figures into ``folder``.

    Returns:
        The paths written.
    """
    written: list[Path] = []
    if folder is not None:
        folder = Path(folder)
        written.append(write_atomic(folder / "result.json", result.to_json()))
        written.append(write_atomic(folder / "trajectory.csv", result.to_csv(robot)))
        if plots:
            from .plots import plot_result

            written += plot_result(result.to_dict(), folder, robot=robot)
    if json_file is not None:
        written.append(write_atomic(json_file, result.to_json()))
    return written
