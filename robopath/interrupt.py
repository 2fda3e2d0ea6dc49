"""Stopping a running optimisation from another thread, within a fraction of a second, and
what it is doing meanwhile.

A long optimisation (SLSQP on thousands of knots spends seconds inside Fortran, where Python's
Ctrl-C handler cannot run) is run in a worker thread by :func:`run_interruptible`; the main
thread waits, gets the KeyboardInterrupt at once, sets the run's stop token and returns. The
constraint evaluations call :func:`check` and raise :class:`Stopped` at the next one, so the
worker thread ends soon after instead of burning the CPU.
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any, Callable

__all__ = ["Stopped", "TimeLimitReached", "time_limit", "remaining_time", "Terminated", "check",
           "run_interruptible", "report_best", "begin", "doing", "StopToken",
           "EXIT_INTERRUPTED", "EXIT_TERMINATED", "exit_code", "stop_line",
           "terminate_as_interrupt", "leave"]

_local = threading.local()

#: Whether :func:`run_interruptible` has run in this process (the command line then ends an
#: interrupted process without the interpreter's shutdown: see :func:`leave`).
STARTED = False


#: The exit code after Ctrl-C (128 + SIGINT).
EXIT_INTERRUPTED = 130
#: The exit code after SIGTERM (128 + SIGTERM).
EXIT_TERMINATED = 143


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so the same clean-up runs (workers stopped, files intact).

    The command line's SIGTERM handler raises it; every ``except KeyboardInterrupt`` that
    stops work cleanly therefore stops it on SIGTERM too, and :func:`exit_code` tells the two
    apart when the process exits (143, not Ctrl-C's 130).
    """


def exit_code(err: BaseException) -> int:
    """The exit code of a process stopped by ``err``: 143 after SIGTERM, else 130."""
    return EXIT_TERMINATED if isinstance(err, Terminated) else EXIT_INTERRUPTED


def stop_line(err: BaseException) -> str:
    """robopath's one line on stderr for a stopped command (without the note)."""
    return "robopath: terminated (SIGTERM)" if isinstance(err, Terminated) else \
        "robopath: interrupted"


class Stopped(Exception):
    """The run was asked to stop (Ctrl-C or SIGTERM in the thread that started it)."""


class TimeLimitReached(Stopped):
    """``optimizer.time_limit`` ran out (raised by :func:`check` past the deadline of the
    innermost :func:`time_limit`; the optimiser registry turns it into a result with status
    ``"budget"``)."""


class TimeLimit:
    """An optimisation's time budget and the best feasible point reported within it.

    Attributes:
        seconds: the budget [s].
        label: what set it, for messages (``"optimizer.time_limit = 5 s"``).
        until_feasible: the budget lasts until a first feasible point is reported (the search
            for one is what it bounds: ``optimizer.feasibility_time_limit``), then it is off.
        found: a feasible point has been reported within it.
        best: the intervals of least total time reported (:func:`report_best`) [s], or None.
        method: the optimiser that reported them.
        evaluations: constraint evaluations counted by :func:`check` directly under it.
    """

    def __init__(self, seconds: float, outer: "TimeLimit | None", enforce: bool = True,
                 label: str | None = None, until_feasible: bool = False) -> None:
        self.seconds = float(seconds)
        self.enforce = enforce
        self.label = label or f"optimizer.time_limit = {self.seconds:g} s"
        self.until_feasible = until_feasible
        self.found = False
        self._end = time.monotonic() + self.seconds
        self.outer = outer
        self.best = None
        self.method: str | None = None
        self.evaluations = 0

    @property
    def own_deadline(self) -> float:
        """When this budget itself runs out (``time.monotonic()`` [s]; inf once a feasible
        point is found under an ``until_feasible`` one)."""
        return math.inf if (self.until_feasible and self.found) else self._end

    @property
    def deadline(self) -> float:
        """When it runs out, never after an enclosing one [s]."""
        own = self.own_deadline
        return own if self.outer is None else min(own, self.outer.deadline)

    def reached(self) -> bool:
        return time.monotonic() > self.deadline

    def reached_by(self) -> "TimeLimit":
        """The budget of this chain that has run out (the innermost; this one if none)."""
        now = time.monotonic()
        limit: TimeLimit | None = self
        while limit is not None:
            if now > limit.own_deadline:
                return limit
            limit = limit.outer
        return self


class time_limit:  # noqa: N801 - used as a context manager, like contextlib's
    """``with time_limit(seconds) as limit:`` a budget for this thread's work: :func:`check`
    raises :class:`TimeLimitReached` once it has run out. Nested budgets end at the earliest
    deadline. ``seconds`` None: no budget of its own (``limit`` is the enclosing one, or None;
    ``math.inf``: an enforced one that ends with the enclosing ones).
    ``enforce`` False: a deadline for the budgets nested in it only (a plan's: its optimiser
    runs stop by it, its re-checks and results do not). ``label`` and ``until_feasible``: see
    :class:`TimeLimit`.
    """

    def __init__(self, seconds: float | None, enforce: bool = True, label: str | None = None,
                 until_feasible: bool = False) -> None:
        self.seconds = seconds
        self.enforce = enforce
        self.label = label
        self.until_feasible = until_feasible
        self.limit: TimeLimit | None = None

    def __enter__(self) -> "TimeLimit | None":
        outer = getattr(_local, "limit", None)
        if self.seconds is None:
            return outer
        self.limit = TimeLimit(self.seconds, outer, self.enforce, self.label,
                               self.until_feasible)
        _local.limit = self.limit
        return self.limit

    def __exit__(self, *exc: Any) -> None:
        if self.limit is not None:
            _local.limit = self.limit.outer


def remaining_time() -> float | None:
    """Seconds left of this thread's innermost time budget (None: no budget)."""
    limit = getattr(_local, "limit", None)
    return None if limit is None else max(limit.deadline - time.monotonic(), 0.0)


class StopToken(threading.Event):
    """A run's stop request, the best feasible intervals its optimiser has reported, and what
    it is doing (read by the command line's progress display from the main thread).

    Attributes:
        best: the intervals of least total time reported by :func:`report_best` [s], or None.
        problem: the problem those intervals belong to (set by :func:`begin`; None: the
            caller's own).
        method: the optimiser that reported them.
        stage: what the run is doing, e.g. ``"knot selection round 2"`` (:func:`doing`).
        running: the optimiser running now (:func:`doing`).
        knots: the knots of the problem being optimised (:func:`doing`).
        evaluations: constraint evaluations so far (counted by :func:`check`).
    """

    def __init__(self) -> None:
        super().__init__()
        self.best = None
        self.problem = None
        self.method = None
        self.stage: str | None = None
        self.running: str | None = None
        self.knots: int | None = None
        self.evaluations = 0

    def status(self) -> str:
        """What the run is doing, on one line (empty before it reported anything)."""
        parts = [p for p in (self.stage, self.running) if p]
        if self.knots:
            parts.append(f"{self.knots} knots")
        if self.evaluations:
            parts.append(f"{self.evaluations} evaluations")
        best = self.best               # one read: the optimiser's thread may replace it
        if best is not None:
            parts.append(f"best T = {float(best.sum()):.4f} s")
        return ", ".join(parts)


def doing(stage: str | None = None, method: str | None = None,
          knots: int | None = None, evaluations: int | None = None) -> None:
    """Say what this thread's run is doing now (for the progress display; ignored outside
    :func:`run_interruptible`). Only the fields given change.

    Args:
        stage: the stage, e.g. ``"knot selection round 2"``.
        method: the optimiser starting now.
        knots: the knots of the problem it optimises (0: none).
        evaluations: the count of evaluations from now (0: a new count).
    """
    token = getattr(_local, "token", None)
    if token is not None:
        if stage is not None:
            token.stage = stage
        if method is not None:
            token.running = method
        if knots is not None:
            token.knots = int(knots)
        if evaluations is not None:
            token.evaluations = int(evaluations)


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
    limit = getattr(_local, "limit", None)
    if token is None and limit is None:
        return
    import numpy as np

    h = np.array(h, dtype=float)
    keepers = [token] if token is not None else []
    while limit is not None:
        keepers.append(limit)
        limit = limit.outer
    for keeper in keepers:
        if isinstance(keeper, TimeLimit):
            keeper.found = True     # an until_feasible budget is off from now on
        if keeper.best is not None and len(keeper.best) != len(h):
            continue            # another problem's intervals (begin() was not called)
        if keeper.best is None or float(np.sum(h)) <= float(np.sum(keeper.best)):
            keeper.best = h
            if method is not None:
                keeper.method = method


def check(evaluations: int = 0) -> None:
    """Raise :class:`Stopped` if this thread's run has been asked to stop (cheap).

    Args:
        evaluations: constraint evaluations the caller is about to make (counted for the
            progress display).
    """
    token = getattr(_local, "token", None)
    if token is not None:
        token.evaluations += evaluations
        if token.is_set():
            raise Stopped()
    limit = getattr(_local, "limit", None)
    if limit is not None:
        limit.evaluations += evaluations
        if limit.enforce and limit.reached():
            raise TimeLimitReached()


def run_interruptible(fn: Callable[[], Any], grace: float = 0.25,
                      token: StopToken | None = None) -> Any:
    """Run ``fn()`` in a worker thread; a KeyboardInterrupt here stops it and propagates.

    An interrupt propagates with the attribute ``robopath_best``: the best feasible intervals
    the optimiser reported (:func:`report_best`), or None.

    Args:
        fn: the work (its exceptions propagate here).
        grace: how long to wait for the worker to stop after an interrupt [s].
        token: the run's token (default: a new one); a progress display given it reads
            :meth:`StopToken.status` while the work runs.
    """
    global STARTED
    STARTED = True
    token = StopToken() if token is None else token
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
            if TERMINATING:         # a SIGTERM whose exception was swallowed on the way
                raise Terminated()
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


def terminate_as_interrupt() -> Any:
    """Turn SIGTERM into :class:`Terminated` (main thread only); returns the previous handler
    (None off the main thread, where no handler can be installed)."""
    import signal

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):  # noqa: ARG001
        global TERMINATING
        # Remembered too: an exception raised where Python ignores it (a weakref callback of
        # the import system: "Exception ignored in ... _get_module_lock") must still stop
        # the run, at the next wait of run_interruptible.
        TERMINATING = True
        raise Terminated()

    return signal.signal(signal.SIGTERM, handler)


#: SIGTERM has arrived (set by :func:`terminate_as_interrupt`'s handler).
TERMINATING = False


def leave(code: int, process: bool) -> int:
    """The exit code of an interrupted command; run as the ``robopath`` process (``process``)
    after an in-process optimisation, the process ends here, without the interpreter's
    shutdown.

    Every output is complete (written atomically) and every worker process stopped by now. The
    shutdown would destroy what an interrupted optimiser left behind in native code in no
    particular order: a plan's worker thread still inside IPOPT or Fortran, or CasADi's
    callbacks into Python, whose destruction then aborts the process (SIGABRT, "exception not
    rethrown") instead of exiting with ``code``.
    """
    import os
    import sys

    # Only after an in-process optimisation: a command whose work ran in worker processes
    # (reproduce, sweep) shuts down normally, so multiprocessing cleans up after itself.
    if process and STARTED:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):   # a reader gone (a closed pipe): the code stands
                pass
        os._exit(code)
    return code
