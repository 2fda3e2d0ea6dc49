"""Stopping a running optimisation from another thread, within a fraction of a second.

A long optimisation (SLSQP on thousands of knots spends seconds inside Fortran, where Python's
Ctrl-C handler cannot run) is run in a worker thread by :func:`run_interruptible`; the main
thread waits, gets the KeyboardInterrupt at once, sets the run's stop token and returns. The
constraint evaluations call :func:`check` and raise :class:`Stopped` at the next one, so the
worker thread ends soon after instead of burning the CPU.
"""

from __future__ import annotations

import threading
from typing import Any, Callable

__all__ = ["Stopped", "check", "run_interruptible"]

_local = threading.local()


class Stopped(Exception):
    """The run was asked to stop (Ctrl-C or SIGTERM in the thread that started it)."""


def check() -> None:
    """Raise :class:`Stopped` if this thread's run has been asked to stop (cheap)."""
    token = getattr(_local, "token", None)
    if token is not None and token.is_set():
        raise Stopped()


def run_interruptible(fn: Callable[[], Any], grace: float = 0.5) -> Any:
    """Run ``fn()`` in a worker thread; a KeyboardInterrupt here stops it and propagates.

    Args:
        fn: the work (its exceptions propagate here).
        grace: how long to wait for the worker to stop after an interrupt [s].
    """
    token = threading.Event()
    box: dict[str, Any] = {}

    def target() -> None:
        _local.token = token
        try:
            box["result"] = fn()
        except BaseException as err:  # noqa: BLE001 - handed to the caller's thread
            box["error"] = err

    worker = threading.Thread(target=target, name="robopath-plan", daemon=True)
    worker.start()
    try:
        while worker.is_alive():
            worker.join(0.05)
    except BaseException:
        token.set()
        worker.join(grace)
        raise
    if "error" in box:
        raise box["error"]
    return box["result"]
