"""Stopping a running optimisation from another thread, within a fraction of a second.

A long optimisation (SLSQP on thousands of knots spends seconds inside Fortran, where Python's
Ctrl-C handler cannot run) is run in a worker thread by :func:`run_interruptible`; the main
thread waits, gets the KeyboardInterrupt at once, sets the run's stop token and returns. The
constraint evaluations call :func:`check` and raise :class:`Stopped` at the next one, so the
worker thread ends soon after instead of burning the CPU.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Callable

__all__ = ["Stopped", "check", "run_interruptible", "report_best", "begin", "StopToken"]

_local = threading.local()

#: Whether :func:`run_interruptible` has run in this process (the command line then ends an
#: interrupted process without the interpreter's shutdown: see ``robopath.cli._leave``).
STARTED = False


class Stopped(Exception):
    """The run was asked to stop (Ctrl-C or SIGTERM in the thread that started it)."""


class StopToken(threading.Event):
    """A run's stop request, and the best feasible intervals its optimiser has reported.

    Attributes:
        best: the intervals of least total time reported by :func:`report_best` [s], or None.
        problem: the problem those intervals belong to (set by :func:`begin`; None: the
            caller's own).
        method: the optimiser that reported them.
    """

    def __init__(self) -> None:
        super().__init__()
        self.best = None
        self.problem = None
        self.method = None


def begin(problem, method: str | None = None) -> None:
    """A new optimisation of ``problem`` starts in this run (a round of knot selection, say):
    intervals reported from now on belong to it, and the earlier ones are dropped (they do not
    fit its knots)."""
    token = getattr(_local, "token", None)
    if token is not None:
        token.best, token.problem, token.method = None, problem, method


def report_best(h, method: str | None = None) -> None:
    """An optimiser's feasible point of lower T than the last one reported (kept for an
    interrupted run's result; ignored outside :func:`run_interruptible`).

    Args:
        h: the intervals [s].
        method: the optimiser reporting them (recorded with an interrupted result).
    """
    token = getattr(_local, "token", None)
    if token is not None:
        import numpy as np

        h = np.array(h, dtype=float)
        if token.best is not None and len(token.best) != len(h):
            return              # another problem's intervals (begin() was not called)
        if token.best is None or float(np.sum(h)) <= float(np.sum(token.best)):
            token.best = h
            if method is not None:
                token.method = method


def check() -> None:
    """Raise :class:`Stopped` if this thread's run has been asked to stop (cheap)."""
    token = getattr(_local, "token", None)
    if token is not None and token.is_set():
        raise Stopped()


def run_interruptible(fn: Callable[[], Any], grace: float = 0.25) -> Any:
    """Run ``fn()`` in a worker thread; a KeyboardInterrupt here stops it and propagates.

    An interrupt propagates with the attribute ``robopath_best``: the best feasible intervals
    the optimiser reported (:func:`report_best`), or None.

    Args:
        fn: the work (its exceptions propagate here).
        grace: how long to wait for the worker to stop after an interrupt [s].
    """
    global STARTED
    STARTED = True
    token = StopToken()
    box: dict[str, Any] = {}

    # The worker says it is done with a plain flag, not an Event: Event.wait interrupted by
    # KeyboardInterrupt can leave its lock held (Python 3.11), and the next wait, and the
    # worker's set(), then block forever (measured: a process hung after Ctrl-C).
    box["done"] = False

    def target() -> None:
        _local.token = token
        try:
            box["result"] = fn()
        except BaseException as err:  # noqa: BLE001 - handed to the caller's thread
            box["error"] = err
        finally:
            box["done"] = True

    worker = threading.Thread(target=target, name="robopath-plan", daemon=True)
    worker.start()
    try:
        while not box["done"]:
            time.sleep(0.02)        # interrupted cleanly by Ctrl-C (no lock is held here)
    except BaseException as err:
        token.set()
        # A polled flag, not Thread.join (an interrupted join marks the running thread as
        # stopped, Python 3.11) nor Event.wait (see above).
        deadline = time.monotonic() + grace
        while not box["done"] and time.monotonic() < deadline:
            time.sleep(0.01)
        # The best feasible point reported so far, for the caller's interrupted result, with
        # the problem it belongs to (None: the caller's) and the method that found it.
        err.robopath_best = token.best
        err.robopath_problem = token.problem
        err.robopath_method = token.method
        raise
    if "error" in box:
        raise box["error"]
    return box["result"]
