"""Shared fixtures: the repository's folders and problem builders."""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from robopath.config import config_from_dict
from robopath.planner import build_problem

from thesis_data import LIMITS

# The Ctrl-C tests send SIGINT to the robopath processes they start, as a terminal would. A
# suite started in the background of a non-interactive shell (`make test &` in a script, a
# job runner) inherits SIGINT *ignored*, and every child it starts keeps it ignored (Python
# then installs no KeyboardInterrupt handler: any program run so ignores Ctrl-C, by design of
# the shell). Ten SIGINT tests failed so in a suite run beside two CPU hogs. The suite
# restores the default for itself and its children, before its workers start.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "robopath" / "data" / "urdf" / "scara.urdf"
CONFIGS = ROOT / "robopath" / "data" / "configs"


def make_config(points, curve="knots", limits=None, samples=9, **robot):
    """A config dict for the SCARA on ``points`` (user units)."""
    lim = dict(LIMITS if limits is None else limits)
    data = {
        "robot": {"urdf": str(URDF), **robot},
        "path": {"curve": curve, "points": [list(p) for p in points]},
        "limits": {k: ([list(p) for p in v] if isinstance(v, list) else v)
                   for k, v in lim.items()},
    }
    if curve != "knots":
        data["path"]["samples"] = samples
    return data


def make_problem(points, curve="knots", limits=None, **robot):
    """A planner problem for the SCARA on ``points``."""
    return build_problem(config_from_dict(make_config(points, curve, limits, **robot)))


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


def run(capsys, *argv):
    """``robopath`` with these arguments, in this process: (exit code, stdout, stderr)."""
    from robopath.cli import main

    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_message(err: str) -> str:
    """Bad input gives one message line, no traceback: that line."""
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("robopath: error: ")
    return lines[0]


def rows_jacobian_fd(nlp, x, rows):
    """The sparse programme's Jacobian rows ``rows`` at ``x`` (dense) and their central
    differences (steps 1e-6 relative): ``(exact, differences)``."""
    import numpy as np

    exact = nlp.jacobian(x).toarray()[rows]
    fd = np.zeros_like(exact)
    for i in range(nlp.nx):
        step = 1e-6 * max(1.0, abs(x[i]))
        up, down = x.copy(), x.copy()
        up[i] += step
        down[i] -= step
        fd[:, i] = (nlp.evaluate(up)[0][rows] - nlp.evaluate(down)[0][rows]) / (2 * step)
    return exact, fd


# ----------------------------------------------------------------- robopath in a subprocess
#: The heartbeat interval the subprocess tests ask for [s]: a plan's progress line on a pipe
#: then says within a tenth of a second that the optimiser runs (robopath.progress).
TEST_HEARTBEAT = 0.1
#: A stopped command's CPU time after the signal [s] (the brief: stop within a second).
STOP_CPU_SECONDS = 1.0
#: Its wall time after the signal [s]: a hang's bound, not the speed's (that is the CPU
#: bound's). A loaded machine stretches the wall time of a second's work several times: two
#: test workers and two CPU-bound processes share 2 cores, and a test's own subprocesses add
#: to them (measured: 0.5 s of CPU took 0.57 s idle and over 3 s in such a run).
STOP_WALL_SECONDS = 10.0


def _cpu_of(pid: int) -> float:
    """User + system CPU time of a live process so far [s] (Linux /proc; 0 if gone)."""
    import os

    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class Running:
    """A ``robopath`` command in its own session, its stderr and stdout read as they come.

    The tests wait for the state they need (a progress line saying the optimiser runs, the
    robopath handlers installed) instead of a wall-clock delay, and time a stop by the CPU time
    the process used after the signal (``os.wait4``'s resource usage), which a loaded machine
    does not inflate, beside a generous wall-clock bound.
    """

    def __init__(self, argv, cwd=None, env=None, heartbeat: float | None = TEST_HEARTBEAT):
        import os
        import subprocess
        import sys
        import threading

        full = dict(os.environ, PYTHONUNBUFFERED="1", OPENBLAS_NUM_THREADS="1")
        if heartbeat is not None:
            full["ROBOPATH_PROGRESS_INTERVAL"] = str(heartbeat)
        full.update(env or {})
        self.argv = [str(a) for a in argv]
        self.proc = subprocess.Popen([sys.executable, "-m", "robopath", *self.argv], cwd=cwd,
                                     env=full, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     start_new_session=True)
        self.err_lines: list[str] = []
        self.out_chunks: list[bytes] = []
        self.code: int | None = None
        self.cpu_after_signal: float | None = None
        self.wall_after_signal: float | None = None
        self._cpu_at_signal = 0.0
        self._t_signal = 0.0
        self._readers = [threading.Thread(target=self._read_err, daemon=True),
                         threading.Thread(target=self._read_out, daemon=True)]
        for t in self._readers:
            t.start()

    def _read_err(self) -> None:
        for raw in iter(self.proc.stderr.readline, b""):
            self.err_lines.append(raw.decode("utf-8", "replace").rstrip("\n"))

    def _read_out(self) -> None:
        for chunk in iter(lambda: self.proc.stdout.read(65536), b""):
            self.out_chunks.append(chunk)

    @property
    def stderr(self) -> str:
        return "\n".join(self.err_lines)

    @property
    def stdout(self) -> str:
        return b"".join(self.out_chunks).decode("utf-8", "replace")

    def wait_for(self, pattern: str, timeout: float = 120.0) -> str:
        """The first stderr line matching the regular expression ``pattern``; fails if the
        process ends first or ``timeout`` passes."""
        import re
        import time

        import pytest

        rx = re.compile(pattern)
        deadline = time.monotonic() + timeout
        seen = 0
        while time.monotonic() < deadline:
            lines = list(self.err_lines)
            for line in lines[seen:]:
                if rx.search(line):
                    return line
            seen = len(lines)
            if self.proc.poll() is not None:
                time.sleep(0.1)           # the reader's last lines
                for line in self.err_lines[seen:]:
                    if rx.search(line):
                        return line
                pytest.fail(f"{self.argv} ended (exit {self.proc.returncode}) before a line "
                            f"matching {pattern!r}; stderr:\n{self.stderr[-3000:]}")
            time.sleep(0.02)
        self.kill()
        pytest.fail(f"{self.argv}: no line matching {pattern!r} in {timeout} s; stderr:\n"
                    f"{self.stderr[-3000:]}")

    def signal(self, sig, group: bool = False) -> None:
        """Send ``sig`` to the process (``group``: to its process group, as Ctrl-C does)."""
        import os
        import time

        self._cpu_at_signal = _cpu_of(self.proc.pid)
        self._t_signal = time.monotonic()
        if group:
            os.killpg(self.proc.pid, sig)
        else:
            self.proc.send_signal(sig)

    def finish(self, timeout: float = STOP_WALL_SECONDS) -> int:
        """Wait for the exit (at most ``timeout`` s: then kill and fail) and return the exit
        code as a shell reports it (128 + N after signal N's default action)."""
        import os
        import time

        import pytest

        deadline = time.monotonic() + timeout
        while True:
            # Ended, but not reaped (WNOWAIT): its own CPU time is still in /proc (a zombie's),
            # without its worker processes' (wait4's usage would add theirs).
            info = os.waitid(os.P_PID, self.proc.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
            if info is not None:
                break
            if time.monotonic() > deadline:
                self.kill()
                pytest.fail(f"{self.argv}: still running {timeout} s after the signal; "
                            f"stderr:\n{self.stderr[-3000:]}")
            time.sleep(0.005)
        now = time.monotonic()
        cpu = _cpu_of(self.proc.pid)
        code = self.proc.wait()
        self.code = 128 - code if code < 0 else code
        if self._t_signal:
            self.wall_after_signal = now - self._t_signal
            self.cpu_after_signal = cpu - self._cpu_at_signal
        for t in self._readers:
            t.join(timeout=2.0)
        return self.code

    def kill(self) -> None:
        import contextlib
        import os
        import signal

        with contextlib.suppress(OSError):
            os.killpg(self.proc.pid, signal.SIGKILL)

    def assert_stopped_in_time(self) -> None:
        """The stop took at most :data:`STOP_CPU_SECONDS` of the process's CPU after the
        signal, and at most :data:`STOP_WALL_SECONDS` of wall time (:meth:`finish`)."""
        assert self.cpu_after_signal is not None
        assert self.cpu_after_signal <= STOP_CPU_SECONDS, \
            (f"{self.argv}: {self.cpu_after_signal:.2f} s of CPU after the signal "
             f"({self.wall_after_signal:.2f} s wall)")
        assert self.wall_after_signal <= STOP_WALL_SECONDS

    def message_lines(self) -> list[str]:
        """stderr's lines other than the progress display's (``robopath: <command>: ...``)."""
        command = self.argv[0]
        return [ln for ln in self.err_lines if ln.strip() and
                not ln.startswith(f"robopath: {command}: ")]
