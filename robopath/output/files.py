"""A result's files: its JSON, its sampled CSV, its figures, its fixed-rate export.

Every file is written atomically (:mod:`robopath.output.atomic`, whose names this module
re-exports for its importers): to a temporary file in the same folder, then renamed over the
target, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Collection

from ..results import PlanResult
from . import plots as _plots  # plot_result looked up at call time (tests replace it)
from .atomic import check_targets, clear_inputs, protect_inputs, writable_target, write_atomic
from .exports import result_files
from .exports.result_json import portable_json
from .plots import plot_files

if TYPE_CHECKING:  # pragma: no cover
    from ..sampling import SampledTrajectory

__all__ = ["write_atomic", "write_result_files", "protect_inputs", "clear_inputs",
           "writable_target", "check_targets", "result_file_names", "RESULT_FILES",
           "SAMPLED_FILES", "write_sampled_files", "portable_json"]

#: The files ``write_result_files`` writes into a folder besides the figures (the registry of
#: :mod:`robopath.output.exports`, as this module loaded).
RESULT_FILES = tuple(f.name for f in result_files())
#: The fixed-rate export of ``plan --dt`` (:func:`write_sampled_files`).
SAMPLED_FILES = ("trajectory_dt.csv", "trajectory_dt.npz")


def result_file_names(plots: bool = True, sampled: bool = False) -> list[str]:
    """Every file name :func:`write_result_files` may write into its folder (with
    ``sampled``, also those of :func:`write_sampled_files`)."""
    names = [f.name for f in result_files()] + (list(SAMPLED_FILES) if sampled else [])
    if plots:
        names += list(plot_files().values())
    return names


def write_result_files(result: PlanResult, folder: Path | None = None, robot=None,
                       json_file: Path | None = None, plots: bool = True,
                       figures: Collection[str] | None = None) -> list[Path]:
    """Write a result's files: every file of :mod:`robopath.output.exports` (``result.json``,
    ``trajectory.csv``, ...) and the PNG figures into ``folder``, then the result JSON to
    ``json_file`` (last, so a failure before it leaves no
    result file claiming success). Every file is written atomically.

    Args:
        result: the result.
        folder: the output folder (None: none).
        robot: the robot model, for the CSV's torques and tip columns and the figures.
        json_file: a separate result JSON (None: none).
        plots: write the figures into ``folder``.
        figures: which figures (keys of :func:`robopath.output.plots.plot_files`; None:
            all).

    Returns:
        The paths written.
    """
    written: list[Path] = []
    if folder is not None:
        folder = Path(folder)
        for file in result_files():
            target = folder / file.name
            written.append(write_atomic(target, file.write(result, target, robot)))
        if plots:
            written += _plots.plot_result(result.to_dict(), folder, robot=robot,
                                          figures=figures)
    if json_file is not None:
        if str(json_file) == "-":
            import sys

            sys.stdout.write(result.to_json())
            sys.stdout.flush()
        else:
            written.append(write_atomic(json_file, portable_json(result, Path(json_file))))
    return written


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
