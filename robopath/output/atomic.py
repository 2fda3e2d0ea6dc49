"""Atomic writes, and the inputs of the current run that no write may replace.

Every file is written atomically: to a temporary file in the same folder, then renamed over the
target, so an interrupted run never leaves a half-written file.
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
from pathlib import Path
from typing import Iterable

from ..exceptions import OutputError

__all__ = ["write_atomic", "protect_inputs", "clear_inputs", "writable_target", "check_targets",
           "is_stream_link", "check_writable"]

#: Files that are inputs of the current run: never written (config, URDF, SCARA.DAT, sweep
#: file, result JSON read by plot/animate, the URDF that result names).
_INPUTS: set[Path] = set()
#: The same inputs by (device, inode): a hard link to an input is the input.
_INPUT_IDS: dict[tuple[int, int], Path] = {}


def protect_inputs(*paths: str | Path | None) -> None:
    """Declare input files of this run: :func:`write_atomic` refuses to replace them, under
    any name (a symlink or a hard link to one included)."""
    for p in paths:
        if p is not None and str(p) != "-":
            try:
                resolved = Path(p).resolve()
            except (OSError, RuntimeError):  # a symlink loop: cannot be an input we read
                continue
            _INPUTS.add(resolved)
            try:
                st = os.stat(resolved)
            except OSError:  # not there (yet): its path is protected
                continue
            _INPUT_IDS[(st.st_dev, st.st_ino)] = resolved


def clear_inputs() -> None:
    """Forget the inputs of a previous run (the command line calls it per command)."""
    _INPUTS.clear()
    _INPUT_IDS.clear()


_STREAM = re.compile(r"^/(proc/[^/]+/fd/\d+|dev/fd/\d+|dev/std(in|out|err))$")


def is_stream_link(path: str | Path) -> bool:
    """Whether ``path`` is a symlink to a stream, written in place, never renamed over: a link
    whose chain passes through a file descriptor's name (``/dev/stdout``, ``/dev/fd/N``,
    ``/proc/self/fd/N``), or that ends at a character device or a FIFO. (A link to a regular
    file is written through atomically; one to a block device is refused.)"""
    path = Path(path)
    if _STREAM.match(os.path.normpath(str(path.absolute()))):
        return True                   # /dev/fd/1 or /proc/self/fd/1 given directly
    if not path.is_symlink():
        return False
    hop = path
    for _ in range(40):
        if not hop.is_symlink():
            break
        try:
            nxt = Path(os.readlink(hop))
        except OSError:
            return False
        hop = nxt if nxt.is_absolute() else hop.parent / nxt
        if _STREAM.match(os.path.normpath(str(hop))):
            return True
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)


def _write_in_place(path: Path, data: bytes) -> Path:
    """A stream link's write: to standard output itself where the link leads to it (so what
    is printed after it follows it), else appended to what the link opens."""
    import sys

    try:
        same = os.path.samestat(os.stat(path), os.fstat(1))
    except OSError:
        same = False
    try:
        if same:
            sys.stdout.flush()
            sys.stdout.buffer.write(data)
            sys.stdout.flush()
        else:
            with open(path, "ab") as fh:
                fh.write(data)
    except OSError as err:
        raise OutputError(f"cannot write {path}: {err.strerror or err}", str(path)) from None
    return path


def writable_target(path: str | Path) -> Path:
    """The file a write to ``path`` replaces: a symlink's target, never a special file (a
    symlink to a stream, :func:`is_stream_link`, is written in place).

    Raises:
        OutputError: ``path`` (or its target) is a folder, a device, a FIFO or a socket, an
            input of this run, or a symlink loop.
    """
    path = Path(path)
    if is_stream_link(path):
        return path
    try:
        target = path.resolve() if path.is_symlink() else path
    except (OSError, RuntimeError) as err:
        raise OutputError(f"cannot write {path}: {err}", str(path)) from None
    if target.exists():
        if target.is_dir():
            raise OutputError(f"cannot write {path}: it is a folder", str(path))
        if not target.is_file():
            raise OutputError(f"cannot write {path}: it is not a regular file (a device, FIFO "
                              "or socket); give a file path, or - for standard output",
                              str(path))
    try:
        resolved = target.resolve()
    except (OSError, RuntimeError) as err:
        raise OutputError(f"cannot write {path}: {err}", str(path)) from None
    same = resolved if resolved in _INPUTS else None
    if same is None and _INPUT_IDS:
        try:
            st = os.stat(resolved)
            same = _INPUT_IDS.get((st.st_dev, st.st_ino))
        except OSError:  # not there yet: a new file is no input
            pass
    if same is not None:
        how = "" if same == resolved else f", the same file as {same}"
        raise OutputError(f"cannot write {path}: it is an input of this run ({resolved}{how}); "
                          "choose another output file", str(path))
    return target


def check_targets(folder: str | Path, names: Iterable[str]) -> None:
    """Refuse, before any work is done, a folder whose outputs could not all be written.

    Args:
        folder: the output folder (need not exist yet).
        names: the file names that will be written inside it.

    Raises:
        OutputError: ``folder`` is not a folder, or one of ``folder/name`` is refused by
            :func:`writable_target` (a folder, a special file, an input of this run).
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"cannot write to {folder}: it is not a folder", str(folder))
    if not folder.exists():
        return  # nothing inside it yet
    for name in names:
        writable_target(folder / name)


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write a file atomically (temporary file in the same folder, then rename).

    A symlink is written through (its target is replaced, the link stays); a symlink to a
    stream (``/dev/stdout``: :func:`is_stream_link`) is written in place, never renamed over;
    a special file (device, FIFO, socket) or an input of this run is refused. A replaced file keeps its
    permission mode; a new one gets the mode ``open()`` would give it (0666 less the umask).

    Args:
        path: the target file; its folder is created if missing.
        data: text or bytes.

    Returns:
        The path written.

    Raises:
        OutputError: the folder cannot be created or written, or the target is refused.
    """
    path = Path(path)
    target = writable_target(path)
    if is_stream_link(path):
        return _write_in_place(path, data.encode("utf-8") if isinstance(data, str) else data)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as err:
        raise OutputError(f"cannot write {path}: {err.strerror or err}", str(path)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp makes the file 0600: keep the replaced file's permissions, else give it
        # those a plain open() would.
        try:
            mode = stat.S_IMODE(os.stat(target).st_mode)
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        os.replace(tmp, target)
    except BaseException as err:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(err, OSError):
            raise OutputError(f"cannot write {path}: {err.strerror or err}", str(path)) from None
        raise
    return path


def check_writable(folder: str | Path | None, file: str | Path | None,
                   names: Iterable[str] = ()) -> None:
    """Fail before any work if an output location cannot be written, creating nothing.

    The nearest existing ancestor of each target folder must be a writable folder (the
    folders themselves are made only when the outputs are written, after the work succeeded),
    and each of the files ``names`` inside ``folder`` must be writable (not a folder, a special
    file or an input of this run).
    """
    if file is not None and str(file) == "-":
        file = None  # standard output
    file = None if file is None else Path(file)
    if file is not None:
        writable_target(file)  # a folder, a special file or an input of this run: refused
    for target in ([folder] if folder else []) + ([file.parent] if file else []):
        target = Path(target).absolute()
        probe = target
        while not probe.exists():
            probe = probe.parent
        if not probe.is_dir():
            raise OutputError(f"cannot write to {target}: {probe} is a file, not a folder",
                              str(target))
        if not os.access(probe, os.W_OK | os.X_OK):
            raise OutputError(f"cannot write to {target}: {probe} is not writable", str(target))
        if file is not None and target == file.parent.absolute() and file.is_dir():
            raise OutputError(f"cannot write {file}: it is a folder", str(file))
    if folder is not None:
        check_targets(folder, names)
