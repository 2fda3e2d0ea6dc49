"""A result's files: its JSON, its sampled CSV, its figures, its fixed-rate export.

Every file is written atomically (:mod:`robopath.output.atomic`, whose names this module
re-exports for its importers): to a temporary file in the same folder, then renamed over the
target, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Collection, Iterator

from ..results import PlanResult
from . import plots as _plots  # plot_result looked up at call time (tests replace it)
from ..exceptions import OutputError
from .atomic import check_targets, clear_inputs, protect_inputs, writable_target, write_atomic
from .exports import result_files
from .exports.result_json import portable_json
from .plots import plot_files

if TYPE_CHECKING:  # pragma: no cover
    from ..sampling import SampledTrajectory

__all__ = ["write_atomic", "write_result_files", "protect_inputs", "clear_inputs",
           "writable_target", "check_targets", "result_file_names", "RESULT_FILES",
           "SAMPLED_FILES", "write_sampled_files", "portable_json", "staged_folder",
           "remove_stale_stages"]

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


@contextmanager
def staged_folder(folder: str | Path) -> Iterator[Path]:
    """Write a run's files complete or not at all: ``with staged_folder(out) as tmp:`` the
    files go into ``tmp`` (``out/.robopath-*.partial``) and move into ``out`` when the block
    ends without an exception, ``result.json`` last (Ctrl-C and SIGTERM wait for the moves,
    which are renames); on an exception (Ctrl-C, SIGTERM, an error) ``tmp`` is removed, and
    ``out`` with it if this run created it: ``out`` is as it was.

    A name in ``out`` that is a symlink is written through (its target replaced, the link kept;
    a stream link in place); a replaced file keeps its permission mode.

    Raises:
        OutputError: ``out`` cannot be created, or a file cannot be moved into it.
    """
    folder = Path(folder)
    created = not folder.exists()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".robopath-", suffix=".partial", dir=folder))
    except OSError as err:
        raise OutputError(f"cannot write {folder}: {err.strerror or err}", str(folder)) from None
    try:
        yield tmp
        _move_in(tmp, folder)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if created:
            with contextlib.suppress(OSError):
                folder.rmdir()              # only if empty: nothing of this run is left


def remove_stale_stages(folder: str | Path) -> None:
    """Remove the staging folders (``.robopath-*.partial``) that processes killed while writing
    left in ``folder`` and its sub-folders (one level: reproduce's case folders)."""
    folder = Path(folder)
    for pattern in (".robopath-*.partial", "*/.robopath-*.partial"):
        for stale in folder.glob(pattern):
            shutil.rmtree(stale, ignore_errors=True)


def _move_in(tmp: Path, folder: Path) -> None:
    """Move every file of ``tmp`` into ``folder``, ``result.json`` last (a folder holding a
    result of this run is complete). Ctrl-C and SIGTERM are recorded meanwhile by handlers of
    their own (Python runs signal handlers in the main thread, whichever thread the signal
    reached) and acted on when the files are in place; a second one acts at once (a write
    through a symlink to a stream with no reader would otherwise wait for ever)."""
    pending: list[int] = []
    previous: dict[int, object] = {}

    def restore() -> None:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        previous.clear()

    def record(signum, frame) -> None:  # noqa: ARG001
        pending.append(signum)
        if len(pending) > 1:            # insisted: now
            handlers, now = dict(previous), list(pending)
            pending.clear()
            restore()
            _deliver(now, handlers, complete=False)

    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            handler = signal.getsignal(sig)
            if handler is not None:     # None: installed from C, not ours to replace
                previous[sig] = handler
                signal.signal(sig, record)
    handlers = dict(previous)
    try:
        for src in sorted(tmp.iterdir(), key=lambda p: (p.name == "result.json", p.name)):
            target = folder / src.name
            if target.is_symlink():     # written through, the link kept
                write_atomic(target, src.read_bytes())
                continue
            writable_target(target)     # never over an input, a folder or a device
            try:
                os.chmod(src, os.stat(target).st_mode & 0o7777)
            except FileNotFoundError:
                pass
            os.replace(src, target)
    except OSError as err:
        raise OutputError(f"cannot write to {folder}: {err.strerror or err}", str(folder)) from None
    finally:
        restore()
        if pending:
            _deliver(pending, handlers, complete=True)


def _deliver(pending: list[int], handlers: dict, complete: bool) -> None:
    """Act on the signals held during the moves as their handlers would have (SIGTERM first:
    Ctrl-C's KeyboardInterrupt, the command line's Terminated, or the default action);
    ``complete``: the outputs are in place (said on the exception)."""
    for signum in sorted(set(pending), key=lambda s: s != signal.SIGTERM):
        handler = handlers.get(signum, signal.SIG_DFL)
        if handler == signal.SIG_IGN:
            continue
        if callable(handler):
            try:
                handler(signum, None)
            except KeyboardInterrupt as err:
                err.robopath_outputs_complete = complete
                raise
        else:
            os.kill(os.getpid(), signum)      # the default action


def write_result_files(result: PlanResult, folder: Path | None = None, robot=None,
                       json_file: Path | None = None, plots: bool = True,
                       figures: Collection[str] | None = None,
                       sampled: "SampledTrajectory | None" = None) -> list[Path]:
    """Write a result's files: every file of :mod:`robopath.output.exports` (``result.json``,
    ``trajectory.csv``, ...), the PNG figures and (``sampled``) the fixed-rate export into
    ``folder``, complete or not at all (:func:`staged_folder`), then the result JSON to
    ``json_file`` (last, so a failure before it leaves no result file claiming success).
    Every file is written atomically.

    Args:
        result: the result.
        folder: the output folder (None: none).
        robot: the robot model, for the CSV's torques and tip columns and the figures.
        json_file: a separate result JSON (None: none).
        plots: write the figures into ``folder``.
        figures: which figures (keys of :func:`robopath.output.plots.plot_files`; None:
            all).
        sampled: a fixed-rate sampling (``plan --dt``), written as :func:`write_sampled_files`
            does.

    Returns:
        The paths written.
    """
    written: list[Path] = []
    if folder is not None:
        folder = Path(folder)
        with staged_folder(folder) as tmp:
            for file in result_files():
                target = folder / file.name      # the CSV names its robot's files from here
                write_atomic(tmp / file.name, file.write(result, target, robot))
            if plots:
                _plots.plot_result(result.to_dict(), tmp, robot=robot, figures=figures)
            if sampled is not None:
                write_sampled_files(sampled, tmp)
            names = sorted(p.name for p in tmp.iterdir())
        written += [folder / name for name in names]
    if json_file is not None:
        try:
            if str(json_file) == "-":
                import sys

                sys.stdout.write(result.to_json())
                sys.stdout.flush()
            else:
                written.append(write_atomic(json_file, portable_json(result, Path(json_file))))
        except KeyboardInterrupt as err:
            if folder is not None:
                err.robopath_outputs_complete = True     # the folder was written
            raise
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
