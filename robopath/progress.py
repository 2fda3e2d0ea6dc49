"""Progress of long work on stderr: a live display on a terminal, plain lines in a log.

On a terminal (the stream is a TTY), rich draws a bar with the count, the elapsed time and an
ETA (work counted in cases: ``reproduce``, ``sweep``), or a status line (one plan: its stage,
optimiser, knots, evaluations and best T so far). On a pipe or in a log file, plain lines
that stay: one per finished case (count, elapsed, ETA), a heartbeat whenever nothing was
printed for :func:`heartbeat_interval` seconds (10 s; the environment variable
``ROBOPATH_PROGRESS_INTERVAL`` sets it), and a final summary line. Each line starts with
``robopath: <label>:``, so a log's reader can tell them from a table.

A plan's display starts only after :data:`PLAN_DELAY` seconds (on a pipe, after the first
heartbeat interval): a plan of a second prints nothing but its table.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from typing import Any, Callable, TextIO

from .exceptions import ConfigError

__all__ = ["Progress", "heartbeat_interval", "duration_text", "ENV", "DEFAULT_INTERVAL",
           "PLAN_DELAY"]

#: The environment variable of the heartbeat interval [s].
ENV = "ROBOPATH_PROGRESS_INTERVAL"
#: The heartbeat interval without it [s].
DEFAULT_INTERVAL = 10.0
#: How long a plan runs before its live status line appears on a terminal [s].
PLAN_DELAY = 1.0


def heartbeat_interval() -> float:
    """The heartbeat interval of a progress display that starts now.

    Returns:
        ``ROBOPATH_PROGRESS_INTERVAL`` if set, else 10 [s].

    Raises:
        ConfigError: the variable is set but is not a number in [0.05, 3600] (names it).
    """
    text = os.environ.get(ENV)
    if text is None or not text.strip():
        return DEFAULT_INTERVAL
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (0.05 <= value <= 3600.0):
        raise ConfigError(f"environment variable {ENV}: {text!r} is not a heartbeat interval "
                          "(a number of seconds in [0.05, 3600])", text, field=ENV)
    return value


def duration_text(seconds: float) -> str:
    """A duration as a person says it.

    Args:
        seconds: the duration [s] (NaN: unknown).

    Returns:
        ``12.3 s``, ``4 min 05 s``, ``2 h 03 min`` or ``?``.
    """
    if not math.isfinite(seconds):
        return "?"
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, sec = divmod(int(round(seconds)), 60)
    if minutes < 60:
        return f"{minutes} min {sec:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


class Progress:
    """The progress of one command's long work (a context manager; see the module docstring).

    Args:
        label: what runs, e.g. ``"reproduce"`` (each plain line starts ``robopath: label:``).
        total: the number of cases (None: one piece of work described by ``status``).
        status: what the work is doing now, on one line (a plan's
            :meth:`robopath.interrupt.StopToken.status`); polled.
        stream: where to write (default: ``sys.stderr``).
        live: draw rich's live display (default: when ``stream`` is a terminal).
        interval: the heartbeat interval [s] (default: :func:`heartbeat_interval`).
        delay: show nothing before this many seconds [s] (default: 0 with a total, else
            :data:`PLAN_DELAY` on a terminal and one heartbeat interval on a pipe).
        clock: the clock [s] (tests give their own).
    """

    def __init__(self, label: str, total: int | None = None, *,
                 status: Callable[[], str] | None = None, stream: TextIO | None = None,
                 live: bool | None = None, interval: float | None = None,
                 delay: float | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.label = label
        self.total = total
        self.status = status
        self.stream = stream if stream is not None else sys.stderr
        if live is None:
            try:
                live = bool(self.stream.isatty())
            except (AttributeError, ValueError, OSError):
                live = False
        self.live = live
        self.interval = heartbeat_interval() if interval is None else float(interval)
        if delay is None:
            delay = 0.0 if total is not None else (PLAN_DELAY if live else self.interval)
        self.delay = float(delay)
        self.clock = clock
        self.done = 0
        self.last_name = ""
        self.started = clock()
        self._last_line = self.started
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._rich: Any = None
        self._task: Any = None

    # --------------------------------------------------------------------- life cycle
    def __enter__(self) -> "Progress":
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def start(self) -> None:
        """Start the display (a daemon thread: it never keeps the process alive)."""
        self.started = self._last_line = self.clock()
        self._thread = threading.Thread(target=self._run, name="robopath-progress",
                                        daemon=True)
        self._thread.start()

    def stop(self, summary: str | None = None) -> None:
        """Stop the display; ``summary`` (if given) is printed as the last line, which stays."""
        self._stop.set()
        try:
            if self._thread is not None and self._thread is not threading.current_thread():
                self._thread.join(timeout=1.0)
        finally:      # a second Ctrl-C in the join: the live display still ends
            with self._lock:
                if self._rich is not None:
                    rich, self._rich = self._rich, None
                    try:
                        rich.stop()
                    except Exception:  # noqa: BLE001 - a display must never fail the work
                        pass
                    finally:
                        rich.console.show_cursor(True)
                if summary:
                    self._write(f"robopath: {self.label}: {summary}")

    # --------------------------------------------------------------------- the work's calls
    def advance(self, name: str = "") -> None:
        """One case finished (``name``: which)."""
        with self._lock:
            self.done += 1
            self.last_name = name
            if self._rich is not None:
                self._rich.update(self._task, completed=self.done,
                                  description=self._description())
            elif not self.live:
                self._plain(f"{self.done}/{self.total} done" + (f" ({name})" if name else ""))

    def eta(self) -> float:
        """The estimated time to finish [s] (NaN before the first case finished)."""
        if not self.total or not self.done:
            return math.nan
        elapsed = self.clock() - self.started
        return elapsed / self.done * (self.total - self.done)

    # --------------------------------------------------------------------- internals
    def _description(self) -> str:
        if self.status is not None:
            text = self.status() or "starting"
            return f"{self.label}: {text}"
        return self.label + (f" ({self.last_name})" if self.last_name else "")

    def _plain(self, what: str) -> None:
        """A plain line (the lock is held)."""
        now = self.clock()
        text = f"robopath: {self.label}: {what}, {duration_text(now - self.started)} elapsed"
        if self.total:
            text += f", ETA {duration_text(self.eta())}" if self.done else ", ETA ?"
        self._write(text)
        self._last_line = now

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text + "\n")
            self.stream.flush()
        except (OSError, ValueError):  # a closed log: the work goes on
            pass

    def _start_rich(self) -> None:
        from rich.console import Console
        from rich.progress import (BarColumn, Progress as RichProgress, SpinnerColumn,
                                   TextColumn, TimeElapsedColumn, TimeRemainingColumn)

        console = Console(file=self.stream, stderr=self.stream is sys.stderr)
        if self.total is None:
            columns = [SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn()]
        else:
            columns = [TextColumn("{task.description}"), BarColumn(),
                       TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                       TextColumn("ETA"), TimeRemainingColumn()]
        # A plan's status line goes (its table follows); a count's bar stays. Lines written
        # to stderr meanwhile (warnings) are printed above the live line, not into it.
        rich = RichProgress(*columns, console=console, transient=self.total is None,
                            redirect_stdout=False, redirect_stderr=True)
        self._task = rich.add_task(self._description(), total=self.total,
                                   completed=self.done)
        rich.start()
        self._rich = rich

    def _run(self) -> None:
        while not self._stop.wait(0.1 if self.live else min(0.25, self.interval / 4)):
            now = self.clock()
            if now - self.started < self.delay:
                continue
            with self._lock:
                if self._stop.is_set():
                    return
                if self.live:
                    try:
                        if self._rich is None:
                            self._start_rich()
                        elif self.status is not None:
                            self._rich.update(self._task, description=self._description())
                    except Exception:  # noqa: BLE001 - no display rather than a failed run
                        self.live = False
                    continue
                if now - self._last_line >= self.interval:
                    if self.status is not None:
                        self._plain(self.status() or "starting")
                    else:
                        self._plain(f"{self.done}/{self.total} done, running")
