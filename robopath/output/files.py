"""A result's files: its JSON, its sampled CSV, its figures, its fixed-rate export.

Every file is written atomically (:mod:`robopath.output.atomic`, whose names this module
re-exports for its importers): to a temporary file in the same folder, then renamed over the
target, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import TYPE_CHECKING

from ..results import PlanResult
from . import plots as _plots  # plot_result looked up at call time (tests replace it)
from .atomic import check_targets, clear_inputs, protect_inputs, writable_target, write_atomic
from .plots import plot_files

if TYPE_CHECKING:  # pragma: no cover
    from ..sampling import SampledTrajectory

__all__ = ["write_atomic", "write_result_files", "protect_inputs", "clear_inputs",
           "writable_target", "check_targets", "result_file_names", "RESULT_FILES",
           "SAMPLED_FILES", "write_sampled_files"]

#: The files ``write_result_files`` writes into a folder besides the figures.
RESULT_FILES = ("result.json", "trajectory.csv")
#: The fixed-rate export of ``plan --dt`` (:func:`write_sampled_files`).
SAMPLED_FILES = ("trajectory_dt.csv", "trajectory_dt.npz")


def result_file_names(plots: bool = True, sampled: bool = False) -> list[str]:
    """Every file name :func:`write_result_files` may write into its folder (with
    ``sampled``, also those of :func:`write_sampled_files`)."""
    names = list(RESULT_FILES) + (list(SAMPLED_FILES) if sampled else [])
    if plots:
        names += list(plot_files().values())
    return names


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
        written.append(write_atomic(folder / "result.json",
                                    portable_json(result, folder / "result.json")))
        written.append(write_atomic(folder / "trajectory.csv", result.to_csv(robot)))
        if plots:
            written += _plots.plot_result(result.to_dict(), folder, robot=robot)
    if json_file is not None:
        if str(json_file) == "-":
            import sys

            sys.stdout.write(result.to_json())
            sys.stdout.flush()
        else:
            written.append(write_atomic(json_file, portable_json(result, Path(json_file))))
    return written


def portable_json(result: PlanResult, target: Path) -> str:
    """The result JSON to be written at ``target``, portable between machines: beside the
    robot's absolute ``urdf`` path it records the path relative to the JSON's folder
    (``urdf_relative``) and the file's SHA-256 (``urdf_sha256``), so that ``plot``, ``animate``
    and ``check`` find the URDF next to a copied result (robopath.output.rebuild) and say when
    the file found is not the one planned with."""
    import hashlib
    import json
    import os

    from ..results import finite_json

    data = result.to_dict()
    robot = data.get("robot")
    if isinstance(robot, dict) and isinstance(robot.get("urdf"), str):
        urdf = Path(robot["urdf"])
        with contextlib.suppress(OSError, ValueError):
            robot["urdf_relative"] = Path(os.path.relpath(urdf.resolve(),
                                                          Path(target).resolve().parent)
                                          ).as_posix()
        with contextlib.suppress(OSError):
            robot["urdf_sha256"] = hashlib.sha256(urdf.read_bytes()).hexdigest()
    return json.dumps(finite_json(data), indent=2, allow_nan=False) + "\n"


def write_sampled_files(sampled: "SampledTrajectory", folder: str | Path) -> list[Path]:
    """Write a fixed-rate sampling (:class:`robopath.sampling.SampledTrajectory`) into
    ``folder`` as ``trajectory_dt.csv`` and ``trajectory_dt.npz``, each atomically.

    Args:
        sampled: the samples (``to_csv()`` and ``to_npz_bytes()``).
        folder: the output folder (created if missing).

    Returns:
        The paths written.
    """
    folder = Path(folder)
    return [write_atomic(folder / "trajectory_dt.csv", sampled.to_csv()),
            write_atomic(folder / "trajectory_dt.npz", sampled.to_npz_bytes())]
