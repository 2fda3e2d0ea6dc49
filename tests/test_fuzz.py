"""Fuzzing the ``robopath`` command line against its exit-code and output contract.

Every command, on any input, must:

* exit with 0 (success), 2 (bad input: exactly one ``robopath: error: ...`` line on stderr,
  naming the file, field, option or knot, no traceback) or 3 (infeasible: the violated
  constraints listed, at least one ``"  - "`` line); never a Python traceback, never another
  exit code (in process: ``main()`` returns one of these codes and raises nothing);
* never leave an output half-written: no ``.*.tmp`` file in any folder it wrote to, and an output
  file that exists afterwards is complete and valid (JSON, CSV, PNG, HTML);
* never write ``NaN``/``Infinity`` literals into a JSON output (result files, ``info --json``);
* leave no child process behind (descendants of the test process before and after, zombies and
  multiprocessing's ``resource_tracker`` ignored).

What is fuzzed (Hypothesis, ``derandomize=True``, no example database, so every run generates the
same cases), from the shipped files (``example1_bezier.toml`` with an absolute URDF,
``scara.urdf``, ``SCARA.DAT``, a result JSON planned once with SLSQP, a two-case payload sweep):

====================================================  ========  ==================================
group                                                  cases     command
====================================================  ========  ==================================
config values (types, NaN/inf, huge ints, deleted,     700       ``check CFG --intervals ...``
unknown and swapped keys, points, samples, limits,
curves, orientation, obstacles, robot fields)
config bytes (insertions, deletions, BOM, NUL, bad     350       ``check``
UTF-8, long lines, arrays nested 2000 deep)
URDF XML (dropped elements, bad attributes, joint      300       ``check`` / ``info [--json]``
types, unknown mimics, duplicate names, broken tags)
SCARA.DAT (value counts, non-numbers, swapped limits,  250       ``check --scara-dat`` / ``info``
empty and extra lines)
``--intervals`` strings                                350       ``check``
result JSON (types, NaN-like values, dropped keys,     40 + 8    ``animate --html`` / ``plot``
lengths, deep nesting, NaN literals, broken text)
sweep files (keys, empty axes, types, indices, zip)    25        ``sweep --jobs 1``
optimizer sections with tiny budgets                   15        ``plan``
====================================================  ========  ==================================

2038 generated cases in all, plus parametrised cases: regression inputs of the classes that
longer randomised runs of the same generators found (``test_regressions``), targeted result-JSON
edits, ``--intervals``, ``--fps`` and ``--jobs`` values, ``--json`` at a folder, a private null
device and ``/dev/null``, ``-``, the config itself, the URDF, a symlink; ``plan --out`` where an
output is a folder; and subprocess tests that send SIGINT (to the process group, as Ctrl-C
does, and to the pid alone) and SIGTERM to ``robopath reproduce --quiet`` after 3 s and to a
400-knot SLSQP ``plan`` after 1.5 s: the process must exit within 1.5 s with 130 / 143, one line
on stderr, no traceback, no child left.

Most cases run in process (``robopath.cli.main(argv)`` with stdout/stderr redirected) in a
forked copy of the test process (about 20 ms; a segfault in native code then fails one case
instead of killing the run), each in a fresh folder, under a watchdog (SIGALRM) so that a hang
fails the case too. Every command runs once in the test process first (``warm_imports``), so
that the forks start with robopath's lazily imported modules loaded: a case then costs its own
work (a typical check about 25 ms, 1-90 ms in all) instead of 0.3-0.5 s of imports each time.

Cost, measured on this 2-core machine: all 2038 generated cases (``ROBOPATH_FUZZ_SCALE=1``) and
the parametrised ones, 81 tests, in 115-122 s idle, 237 s beside other work. The suite's
default, ``ROBOPATH_FUZZ_SCALE=0.5``, runs half of every group's generated cases (the same
first half on every run: derandomized), which keeps the whole suite within its 10 minutes;
``ROBOPATH_FUZZ_SCALE=1`` runs the table's counts, ``ROBOPATH_FUZZ_SCALE=5`` five times as many.
A failing assertion shows the argv and the mutated input (as a diff against the shipped file).
"""

from __future__ import annotations

import contextlib
import copy
import csv
import difflib
import io
import json
import math
import os
import pickle
import re
import select
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
import tomllib
import traceback
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import psutil
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from robopath.cli import main

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "robopath" / "data"
URDF = DATA / "urdf" / "scara.urdf"
CONFIGS = DATA / "configs"
SCARA_DAT = CONFIGS / "SCARA.DAT"

_RAW_CONFIG = (CONFIGS / "example1_bezier.toml").read_text(encoding="utf-8")
assert 'urdf = "../urdf/scara.urdf"' in _RAW_CONFIG
CONFIG_TEXT = _RAW_CONFIG.replace('urdf = "../urdf/scara.urdf"', f'urdf = "{URDF.as_posix()}"')
CONFIG_DOC = tomllib.loads(CONFIG_TEXT)
URDF_TEXT = URDF.read_text(encoding="utf-8")
DAT_TEXT = SCARA_DAT.read_text(encoding="utf-8")
SWEEP_TEXT = 'base = "base.toml"\n\n[[axis]]\nkey = "robot.payload"\nvalues = [0, 1]\n'

TRACEBACK = "Traceback (most recent call last)"
ERROR_LINE = re.compile(r"^robopath(?: [a-z-]+)?: error: ")
TMP_NAME = re.compile(r"^\..*\.tmp$")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PNG_END = b"IEND\xaeB`\x82"
WATCHDOG_S = 30.0    # one in-process command longer than this is a hang


#: The share of the generated cases run: 1 runs all 2038 (about 95 s of the file's 115-122 s
#: on this machine's 2 cores), 0.25 (the default) a quarter, 5 five times as many.
FUZZ_SCALE = float(os.environ.get("ROBOPATH_FUZZ_SCALE", "0.25"))


def _settings(n: int, slow: bool = False):
    """Reproducible settings; slow cases are not shrunk (one shrink step can cost seconds)."""
    n = max(1, int(round(n * FUZZ_SCALE)))
    phases = (Phase.explicit, Phase.generate) if slow else \
        (Phase.explicit, Phase.generate, Phase.shrink)
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    phases=phases, print_blob=False,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


# ===================================================================================== running
class _Hang(BaseException):
    """Raised by the watchdog inside a command that runs too long."""


@dataclass
class Run:
    argv: list[str]
    code: int | None
    out: str
    err: str
    exc: str | None = None          # the traceback main() raised, if any
    seconds: float = 0.0
    children: list[str] = field(default_factory=list)   # processes left behind


def _descendants() -> dict[int, str]:
    """Live descendants of this process (zombies and the resource tracker ignored)."""
    found = {}
    for p in psutil.Process().children(recursive=True):
        try:
            if p.status() == psutil.STATUS_ZOMBIE:
                continue
            cmd = " ".join(p.cmdline())
            if "resource_tracker" in cmd:
                continue
            found[p.pid] = f"pid {p.pid}: {cmd[:200]}"
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
    return found


def _show_warning(message, category, filename, lineno, file=None, line=None):
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _run_here(argv: list[str], timeout: float = WATCHDOG_S) -> Run:
    """``main(argv)`` in this process: exit code, stdout, stderr, any exception it raised."""
    argv = [str(a) for a in argv]
    before = _descendants()
    out, err = io.StringIO(), io.StringIO()
    code: int | None = None
    exc = None

    def alarm(signum, frame):  # noqa: ARG001
        raise _Hang(f"no exit after {timeout:g} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
                warnings.catch_warnings():
            # as in the real process: warnings printed on stderr, not recorded by pytest
            warnings.simplefilter("default")
            warnings.filterwarnings("ignore", category=DeprecationWarning)
            warnings.showwarning = _show_warning
            code = main(argv)
    except SystemExit as e:  # what the process would exit with
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        if not isinstance(e.code, (int, type(None))):
            err.write(f"{e.code}\n")
    except _Hang as e:
        exc = f"HANG: {e}\n" + "".join(traceback.format_exception(e))[-3000:]
    except KeyboardInterrupt:
        raise
    except BaseException as e:  # noqa: BLE001 - anything escaping main() is a traceback
        exc = "".join(traceback.format_exception(e))[-4000:]
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    seconds = time.perf_counter() - t0
    left = {}
    deadline = time.monotonic() + 1.0      # grace for children that are exiting
    while True:
        left = {pid: d for pid, d in _descendants().items() if pid not in before}
        if not left or time.monotonic() > deadline:
            break
        time.sleep(0.05)
    return Run(argv, code, out.getvalue(), err.getvalue(), exc, seconds, list(left.values()))


def run_cli(argv: list[str], timeout: float = WATCHDOG_S) -> Run:
    """``main(argv)`` in a forked copy of this process (about 4 ms): a crash of the native code
    (Pinocchio, urdfdom) fails the case instead of killing the test run."""
    argv = [str(a) for a in argv]
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: run, send the Run back, never return into pytest
        try:
            os.close(r)
            try:
                payload = pickle.dumps(_run_here(argv, timeout))
            except BaseException as e:  # noqa: BLE001
                payload = pickle.dumps(Run(argv, None, "", "", f"test harness: {e!r}"))
            with os.fdopen(w, "wb") as fh:
                fh.write(payload)
        finally:
            os._exit(0)
    os.close(w)
    chunks = []
    deadline = time.monotonic() + timeout + 15
    with os.fdopen(r, "rb") as fh:
        while True:
            ready, _, _ = select.select([fh], [], [], max(deadline - time.monotonic(), 0))
            if not ready:
                os.kill(pid, signal.SIGKILL)      # our own forked child, hung in native code
                break
            chunk = os.read(fh.fileno(), 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
    _, status = os.waitpid(pid, 0)
    data = b"".join(chunks)
    if data:
        return pickle.loads(data)
    if os.WIFSIGNALED(status):
        sig = signal.Signals(os.WTERMSIG(status))
        return Run(argv, 128 + sig, "", "", f"CRASH: the process died of {sig.name} (the shell "
                   f"reports exit {128 + sig}); no output was recoverable")
    return Run(argv, None, "", "", f"HANG: no result after {timeout + 15:g} s (killed)")


def _fail_parse_constant(where: str):
    def parse_constant(c: str):
        pytest.fail(f"{where}: JSON contains the non-standard literal {c}", pytrace=False)
    return parse_constant


def check_json_text(text: str, where: str):
    """Valid JSON with no NaN / Infinity literal."""
    try:
        return json.loads(text, parse_constant=_fail_parse_constant(where))
    except json.JSONDecodeError as e:
        raise AssertionError(f"{where}: not complete valid JSON ({e}); starts "
                             f"{text[:200]!r}, ends {text[-200:]!r}") from None


def check_file(path: Path) -> None:
    """An output file is complete and valid for its kind."""
    data = path.read_bytes()
    where = f"output file {path}"
    suffix = path.suffix.lower()
    if suffix == ".json":
        check_json_text(data.decode("utf-8"), where)
    elif suffix == ".csv":
        rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
        assert rows and rows[0], f"{where}: empty CSV"
        widths = {len(r) for r in rows if r}
        assert len(widths) == 1, f"{where}: rows of different widths {sorted(widths)}"
    elif suffix == ".png":
        assert data.startswith(PNG_MAGIC) and data.endswith(PNG_END), \
            f"{where}: not a complete PNG ({len(data)} bytes)"
    elif suffix in (".html", ".htm"):
        text = data.decode("utf-8")
        assert text.rstrip().lower().endswith("</html>"), f"{where}: incomplete HTML"


def scan_folder(folder: Path, inputs=()) -> list[str]:
    """Problems in an output folder: leftover temporary files, invalid outputs (the run's
    ``inputs`` are not outputs)."""
    skip = {Path(p).absolute() for p in inputs}
    problems = []
    if not folder.exists():
        return problems
    for p in sorted(folder.rglob("*")):
        if TMP_NAME.match(p.name):
            problems.append(f"leftover temporary file {p}")
        elif p.absolute() not in skip and p.is_file() and not p.is_symlink() and \
                p.suffix.lower() in (
                ".json", ".csv", ".png", ".html"):
            try:
                check_file(p)
            except (AssertionError, UnicodeDecodeError) as e:
                problems.append(str(e))
    return problems


def describe(run: Run, context: str) -> str:
    return (f"\n--- argv: {run.argv}\n--- exit code: {run.code} ({run.seconds:.2f} s)\n"
            f"--- stderr:\n{run.err[-3000:]}\n--- stdout (end):\n{run.out[-800:]}\n"
            f"--- input:\n{context}")


def names_something(line: str, argv: list[str]) -> bool:
    """The error line names a file, a field, an option or a knot."""
    if re.search(r"(?i)knot|--[a-z]|\b(title|base|mode|axis|robot|path|limits|optimizer|"
                 r"evaluation|obstacles|schema|intervals|joint_knots_deg|cartesian_knots|"
                 r"constraints|joint_names|joint_units|clearance|urdf|SCARA\.DAT)\b", line):
        return True
    if re.search(r"[\w.-]+\.(toml|urdf|json|dat|csv|png|html?|xml)\b|(^|\s)/\S+", line, re.I):
        return True     # a file named in the message
    return any(Path(a).name and Path(a).name in line for a in argv if not a.startswith("-"))


def assert_contract(run: Run, context: str = "", *, folders=(), files=(), required=(),
                    codes=(0, 2, 3), stdout_json: bool = False, inputs=()) -> None:
    """Every clause of the CLI contract on one run."""
    info = describe(run, context)
    if run.exc and run.exc.startswith(("CRASH", "HANG")):
        raise AssertionError(f"{run.exc}{info}")
    assert run.exc is None, f"main() raised (the CLI prints a traceback):\n{run.exc}{info}"
    assert TRACEBACK not in run.err and TRACEBACK not in run.out, f"traceback printed{info}"
    assert run.code in (0, 2, 3), f"exit code {run.code} is not 0, 2 or 3{info}"
    assert run.code in codes, f"exit code {run.code}, expected one of {codes}{info}"
    lines = [ln for ln in run.err.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ERROR_LINE.match(ln)]
    if run.code == 2:
        assert len(errors) == 1, f"exit 2 needs exactly one 'robopath: error:' line, got " \
                                 f"{len(errors)}{info}"
        usage = any(ln.startswith("usage:") for ln in lines)
        for ln in lines:
            ok = ln in errors or ln.startswith(("robopath: warning:", "robopath: note:")) or \
                (usage and (ln.startswith("usage:") or ln.startswith(" ")))
            assert ok, f"exit 2: stderr line {ln!r} is neither the one error line nor a " \
                       f"warning/note (a multi-line message?){info}"
        assert names_something(errors[0], run.argv), \
            f"exit 2: the message names no file, field, option or knot{info}"
    else:
        assert not errors, f"exit {run.code} with an error line on stderr{info}"
    if run.code == 3:
        assert any(ln.startswith("  - ") for ln in run.err.splitlines()), \
            f"exit 3 without any '  - ' line listing a violated constraint{info}"
    assert not run.children, f"child processes left: {run.children}{info}"
    for f in files:
        f = Path(f)
        if f.is_file():
            try:
                check_file(f)
            except (AssertionError, UnicodeDecodeError) as e:
                raise AssertionError(f"{e}{info}") from None
    for f in required:
        assert Path(f).is_file(), f"exit {run.code} but the output {f} was not written{info}"
    for folder in folders:
        problems = scan_folder(Path(folder), inputs)
        assert not problems, "\n".join(problems) + info
    if stdout_json and run.code in (0, 3):
        check_json_text(run.out, f"stdout of {run.argv}")


def diff(base: str, new: str, name: str) -> str:
    if len(new) > 20000 or len(base) > 20000:
        return f"{name}: {len(new)} characters, starts {new[:300]!r} ... ends {new[-300:]!r}"
    lines = list(difflib.unified_diff(base.splitlines(), new.splitlines(), "shipped", name,
                                      lineterm="", n=1))
    text = "\n".join(lines) if lines else f"{name}: identical to the shipped file"
    return text if len(text) < 6000 else text[:6000] + " ..."


@pytest.fixture(scope="module")
def work_root(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@pytest.fixture(scope="module", autouse=True)
def warm_imports(tmp_path_factory) -> None:
    """Every command once in this process, before any case forks from it.

    robopath imports its modules (the planner, Pinocchio's model, the figures, matplotlib's
    fonts, the sweep) when a command first needs them; a forked case that starts cold pays
    that again every time (0.3-0.5 s: most of a case), a warm one only its own work (about
    25 ms for a check).
    """
    d = tmp_path_factory.mktemp("warm")
    cfg = d / "config.toml"
    cfg.write_text(CONFIG_TEXT.replace('method = "hooke-jeeves"', 'method = "slsqp"'),
                   encoding="utf-8")
    result = d / "r.json"
    sweep = _write_sweep(d, SWEEP_TEXT.replace("values = [0, 1]", "values = [0]"))
    for argv in (["plan", cfg, "--json", result, "--quiet"],
                 ["check", cfg, "--intervals", "1.0", "--scara-dat", SCARA_DAT, "--quiet"],
                 ["info", URDF, "--json"], ["info", SCARA_DAT],
                 ["animate", result, "--html", d / "a.html", "--fps", "2"],
                 ["plot", result, "--out", d / "png"],
                 ["sweep", sweep, "--out", d / "sweep", "--jobs", "1", "--quiet"]):
        run = _run_here(argv)
        assert run.exc is None and run.code in (0, 3), describe(run, "warm-up")


@contextlib.contextmanager
def case_dir(root: Path):
    """A fresh folder per generated case (removed when the case passes)."""
    d = Path(tempfile.mkdtemp(dir=root))
    yield d
    shutil.rmtree(d, ignore_errors=True)


class Case(tuple):
    """A generated input and what was done to it (Hypothesis shows only the latter)."""

    def __new__(cls, content, ops):
        return super().__new__(cls, (content, ops))

    def __repr__(self) -> str:
        size = len(self[0])
        return f"<{size} {'bytes' if isinstance(self[0], bytes) else 'chars'}, ops {self[1]!r}>"


# ================================================================================ TOML writing
def toml_str(s: str) -> str:
    out = ['"']
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif o < 0x20 or o == 0x7F:
            out.append(f"\\u{o:04x}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def toml_key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else toml_str(k)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return toml_str(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{toml_key(k)} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(v)


def toml_dump(doc: dict) -> str:
    lines = []
    def is_aot(v):
        return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)
    for k, v in doc.items():
        if not isinstance(v, dict) and not is_aot(v):
            lines.append(f"{toml_key(k)} = {toml_value(v)}")
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"\n[{toml_key(k)}]")
            lines += [f"{toml_key(a)} = {toml_value(b)}" for a, b in v.items()]
        elif is_aot(v):
            for item in v:
                lines.append(f"\n[[{toml_key(k)}]]")
                lines += [f"{toml_key(a)} = {toml_value(b)}" for a, b in item.items()]
    return "\n".join(lines) + "\n"


def _paths(node, prefix=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


def _get(node, path):
    for p in path:
        node = node[p]
    return node


def _set_path(doc, path, value):
    _get(doc, path[:-1])[path[-1]] = value


def _del_path(doc, path):
    del _get(doc, path[:-1])[path[-1]]


# ==================================================================================== values
NASTY_NUMBERS = [0, -1, 1, 2, 2**63 - 1, -2**63, 10**7, -5, 0.0, -0.0, 1e-320, 1e-300, 1e308,
                 -1e308, math.nan, math.inf, -math.inf, 0.5, -0.5, 1e-9, 5001, 10**12]
NASTY_STRINGS = ["", " ", "nan", "inf", "1.0", "true", "joint1", "joint3", "joint9", "tool",
                 "base_link", "bezier", "knots", "joints", "auto", "positive", "free", "xy",
                 "x-z", "../urdf/scara.urdf", "/dev/null", "/", ".", "x" * 5000, "\x00", "é",
                 "\u202e", "a\nb", "%s%d{0}", "slsqp"]
scalars = st.one_of(
    st.sampled_from(NASTY_NUMBERS), st.sampled_from(NASTY_STRINGS), st.booleans(),
    st.integers(-10**6, 10**6), st.floats(), st.text(max_size=8))
KEYS = st.sampled_from(["a", "x", "joint1", "joint2", "joint3", "shape", "size", "1", "",
                        "position", "low", "high"])
weird = st.one_of(
    scalars,
    st.recursive(scalars, lambda c: st.lists(c, max_size=4) | st.dictionaries(KEYS, c, max_size=3),
                 max_leaves=8),
    st.sampled_from([[], [[]], [[[1.0]]], [[[[0.1, 0.2]]]], {}, [{}], [[1, 2], [3]],
                     [[-0.8, 0.5]] * 3]))
coord = st.one_of(st.floats(-2, 2), st.sampled_from([0.0, 1.0, -1.0, 1e-12, 1e308, math.nan,
                                                      math.inf, 0.7071, 1.0000001]))
point = st.one_of(st.lists(coord, min_size=2, max_size=2),
                  st.lists(coord, min_size=0, max_size=4))
points = st.one_of(
    st.lists(st.lists(st.floats(-1, 1), min_size=2, max_size=2), min_size=0, max_size=9),
    st.lists(point, min_size=0, max_size=7),
    st.builds(lambda p, n: [p] * n, st.lists(st.floats(-1, 1), min_size=2, max_size=2),
              st.integers(1, 6)),
    st.just([[0.0, 0.0], [0.0, 0.0]]),                    # on the base (singular)
    st.just([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]),       # on the outer boundary
    st.just([[-0.8, 0.5], [0.8, 0.55]]))
samples_values = st.one_of(st.integers(-5, 40),
                           st.sampled_from([10**7, 10**6, 5001, 5000 * 1000, 2**63 - 1, -2**63,
                                            1.5, 9.0, "9", True, None]))
LIMIT_KEYS = ["position", "velocity", "acceleration", "jerk", "torque"]


@st.composite
def limit_pair(draw):
    a = draw(st.sampled_from([0, 1, 5, 60, 90, 240, 1e-9, 1e308, 2**63 - 1]))
    return draw(st.sampled_from([
        [-a, a], [a, -a], [a, a], [0, 0], [0, a], [-a, 0], [math.nan, a], [-a, math.inf],
        [-math.inf, math.inf], [], [a], [-a, a, 0], "x", {}, [True, False], [[-a, a]]]))


@st.composite
def obstacle(draw):
    ob = {"shape": draw(st.sampled_from(["box", "sphere", "cylinder", "capsule", "cone", "", 3])),
          "size": draw(st.one_of(st.lists(st.sampled_from([0.1, 0.0, -0.1, math.nan, math.inf,
                                                           1e308, 1e-300, "a"]), max_size=4),
                                 weird)),
          "position": draw(st.one_of(st.lists(coord, min_size=3, max_size=3), weird))}
    if draw(st.booleans()):
        ob["rpy"] = draw(st.one_of(st.lists(coord, min_size=3, max_size=3), weird))
    if draw(st.booleans()):
        ob["name"] = draw(st.one_of(st.sampled_from(["a", "", " ", "a"]), weird))
    if draw(st.integers(0, 5)) == 0:
        del ob[draw(st.sampled_from(["shape", "size", "position"]))]
    if draw(st.integers(0, 5)) == 0:
        ob[draw(st.sampled_from(["colour", "radius", "pos"]))] = 1.0
    return ob


JOINT_SETS = [["joint1", "joint2"], ["joint1", "joint2", "joint3"], ["joint1", "joint2", "joint4"],
              ["joint1", "joint2", "joint3", "joint4"], ["joint2", "joint1"], ["joint1"],
              ["joint1", "joint1"], ["joint3", "joint4"], ["tool_joint", "joint1"], ["nope"],
              ["joint2", "joint4"], ["joint1", "joint4"]]


@st.composite
def config_mutation(draw):
    """The shipped config with 1-3 structural mutations; returns (text, what was done)."""
    doc = copy.deepcopy(CONFIG_DOC)
    doc["optimizer"]["method"] = "slsqp"
    done = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from([
            "replace", "replace", "delete", "unknown", "swap", "points", "samples",
            "limit", "tip_acceleration", "payload", "curve", "orientation", "obstacles",
            "robot", "evaluation", "optimizer"]))
        paths = list(_paths(doc))
        if op == "replace" and paths:
            p = draw(st.sampled_from(paths))
            _set_path(doc, p, draw(weird))
        elif op == "delete" and paths:
            p = draw(st.sampled_from(paths))
            _del_path(doc, p)
        elif op == "unknown":
            tables = [""] + [k for k, v in doc.items() if isinstance(v, dict)]
            t = draw(st.sampled_from(tables))
            key = draw(st.sampled_from(["urdff", "sample", "point", "extra", "Robot", "limits2",
                                        "tip_accel", "x", "orientations"]))
            (doc if t == "" else doc[t])[key] = draw(weird)
        elif op == "swap":
            names = list(doc)
            a, b = draw(st.sampled_from(names)), draw(st.sampled_from(names))
            doc[a], doc[b] = doc[b], doc[a]
        elif op == "points":
            doc.setdefault("path", {})
            if isinstance(doc["path"], dict):
                doc["path"]["points"] = draw(points)
        elif op == "samples":
            if isinstance(doc.get("path"), dict):
                v = draw(samples_values)
                if v is None:
                    doc["path"].pop("samples", None)
                else:
                    doc["path"]["samples"] = v
        elif op == "limit":
            if isinstance(doc.get("limits"), dict):
                key = draw(st.sampled_from(LIMIT_KEYS))
                pairs = doc["limits"].get(key)
                if not isinstance(pairs, list) or not pairs:
                    pairs = [[-1, 1], [-1, 1]]
                pairs = list(pairs)
                j = draw(st.integers(0, len(pairs)))
                pair = draw(limit_pair())
                if j == len(pairs):
                    pairs.append(pair)
                else:
                    pairs[j] = pair
                doc["limits"][key] = pairs
        elif op in ("tip_acceleration", "payload"):
            section = "limits" if op == "tip_acceleration" else "robot"
            if isinstance(doc.get(section), dict):
                doc[section][op] = draw(st.sampled_from([0, 0.0, -1, -1.0, 1e-300, 1e308,
                                                         math.nan, math.inf, 2**63 - 1]))
        elif op == "curve":
            if isinstance(doc.get("path"), dict):
                doc["path"]["curve"] = draw(st.sampled_from(
                    ["bezier", "bspline", "parabolic", "knots", "joints", "Bezier", "b-spline",
                     "", "spline", 1]))
                if draw(st.booleans()):
                    doc["path"]["order"] = draw(st.sampled_from([0, 1, 2, 3, 4, 5, 6, 9, 100,
                                                                 -1, 2**63 - 1, 4.0]))
        elif op == "orientation":
            if isinstance(doc.get("path"), dict) and isinstance(doc.get("robot"), dict):
                if draw(st.booleans()):
                    doc["robot"]["joints"] = draw(st.sampled_from(JOINT_SETS))
                n = len(doc["path"].get("points", [])) if isinstance(
                    doc["path"].get("points"), list) else 5
                doc["path"]["orientation"] = draw(st.one_of(
                    st.sampled_from(["free", "tangent", "Tangent", "", 0, 90.0, -720, 1e308,
                                     math.nan, math.inf, True, []]),
                    st.lists(st.floats(-400, 400), min_size=max(n - 1, 0), max_size=n + 1),
                    st.lists(weird, min_size=n, max_size=n)))
        elif op == "obstacles":
            doc["obstacles"] = draw(st.lists(obstacle(), min_size=1, max_size=3))
            if isinstance(doc.get("limits"), dict) and draw(st.booleans()):
                doc["limits"]["clearance"] = draw(st.sampled_from(
                    [0, 0.01, -0.01, 10.0, math.nan, math.inf, "0.01"]))
        elif op == "robot":
            if isinstance(doc.get("robot"), dict):
                key = draw(st.sampled_from(["joints", "tip", "locked", "plane", "gravity",
                                            "elbow", "tip_offset", "urdf", "scara_dat"]))
                doc["robot"][key] = draw(st.one_of(
                    {"joints": st.sampled_from(JOINT_SETS),
                     "tip": st.sampled_from(["tool", "gripper", "link1", "base_link", "joint2",
                                             "nope", ""]),
                     "locked": st.dictionaries(st.sampled_from(["joint1", "joint3", "joint4",
                                                                "nope"]),
                                               st.sampled_from([0, 0.1, -0.3, 1e308, math.nan,
                                                                "0", 720]), max_size=3),
                     "plane": st.sampled_from(["xy", "yx", "xz", "x-y", "-x-y", "zz", "xyz",
                                               "", "ab", "+x+y"]),
                     "gravity": st.sampled_from([[0, 0, -9.81], [0, -9.81, 0], [0, 0, 1e308],
                                                 [math.nan, 0, 0], [0, 0], [0, 0, 0, 0]]),
                     "elbow": st.sampled_from(["positive", "negative", "auto", "up", ""]),
                     "tip_offset": st.sampled_from([[0, 0, 0.2], [1e308, 0, 0], [0, 0],
                                                    [math.nan, 0, 0], [0.5, 0, 0]]),
                     "urdf": st.sampled_from(["", "/", "/dev/null", "missing.urdf",
                                              str(URDF.parent), str(SCARA_DAT), str(URDF)]),
                     "scara_dat": st.sampled_from([str(SCARA_DAT), "/dev/null", "/",
                                                   str(URDF), "missing.DAT"])}[key],
                    weird if draw(st.integers(0, 4)) == 0 else st.nothing()))
        elif op == "evaluation":
            doc["evaluation"] = {draw(st.sampled_from(["samples_per_span",
                                                       "recheck_samples_per_span"])):
                                 draw(st.sampled_from([0, 2, 3, 4, 17, 10**12, 2**63 - 1, -1,
                                                       3.5, "16"]))}
        elif op == "optimizer":
            if isinstance(doc.get("optimizer"), dict):
                doc["optimizer"][draw(st.sampled_from(
                    ["initial", "step", "tolerance", "acceleration", "escape", "goal",
                     "max_evaluations", "method"]))] = draw(weird)
        done.append(op)
        doc = copy.deepcopy(doc)    # drawn constants must never be mutated by a later op
    return Case(toml_dump(doc), done)


_SLSQP_DOC = copy.deepcopy(CONFIG_DOC)
_SLSQP_DOC["optimizer"]["method"] = "slsqp"
BASE_DUMP = toml_dump(_SLSQP_DOC)     # what the mutations start from, as toml_dump writes it


def doc_case(ops: str, **sections) -> Case:
    """An explicit config case: the SLSQP base with ``sections`` merged in (regressions)."""
    doc = copy.deepcopy(_SLSQP_DOC)
    for name, table in sections.items():
        doc.setdefault(name, {}).update(table)
    return Case(toml_dump(doc), [ops])

INTERVALS = ["1.0", "1.0", "1.0", "3", "0.5,1,1,1,1,1,1,2", "1e-300", "nan", "1,2"]


@given(config_mutation(), st.sampled_from(INTERVALS), st.booleans(),
       st.sampled_from([None, "bezier", "bspline", "parabolic", "knots", "joints"]))
@_settings(700)
def test_config_values(work_root, mutation, intervals, quiet, curve):
    """check on configs with mutated keys and values: exit 0/2/3 and the output contract."""
    text, ops = mutation
    with case_dir(work_root) as d:
        cfg = d / "config.toml"
        cfg.write_text(text, encoding="utf-8")
        out = d / "out" / "result.json"
        argv = ["check", cfg, "--intervals", intervals, "--json", out]
        if quiet:
            argv.append("--quiet")
        if curve:
            argv += ["--curve", curve]
        run = run_cli(argv)
        assert_contract(run, f"mutations {ops}\n" + diff(BASE_DUMP, text, "config.toml"),
                        folders=[d], files=[out], required=[out] if run.code in (0, 3) else [])


# ============================================================================== TOML as bytes
@st.composite
def byte_mutation(draw):
    raw = CONFIG_TEXT.encode("utf-8")
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["insert", "delete", "replace", "bom", "nul", "long_line",
                                   "long_value", "deep", "deep_value", "truncate", "bad_utf8",
                                   "crlf", "dup_table", "dup_key"]))
        n = len(raw)
        i = draw(st.integers(0, n))
        if op == "insert":
            raw = raw[:i] + draw(st.one_of(
                st.binary(min_size=1, max_size=8),
                st.sampled_from([b"[", b"]", b"=", b'"', b"'", b"\n", b"#", b",", b"{", b"}",
                                 b"[[", b"\\", b"\t", b"\r", b'"""', b"\xc3"]))) + raw[i:]
        elif op == "delete":
            raw = raw[:i] + raw[i + draw(st.integers(1, 40)):]
        elif op == "replace" and n:
            i = min(i, n - 1)
            raw = raw[:i] + bytes([draw(st.integers(0, 255))]) + raw[i + 1:]
        elif op == "bom":
            raw = b"\xef\xbb\xbf" + raw
        elif op == "nul":
            raw = raw[:i] + b"\x00" + raw[i:]
        elif op == "long_line":
            raw = raw[:i] + b"\n# " + b"x" * draw(st.sampled_from([10**5, 10**6])) + b"\n" + raw[i:]
        elif op == "long_value":
            raw = raw.replace(b'title = "Example 1, bezier"',
                              b'title = "' + b"T" * draw(st.sampled_from([10**5, 10**6])) + b'"')
        elif op == "deep":
            depth = draw(st.sampled_from([2000, 50, 999, 1000, 5000]))
            raw = b"x = " + b"[" * depth + b"]" * depth + b"\n" + raw
        elif op == "deep_value":
            depth = draw(st.sampled_from([2000, 3, 100]))
            raw = re.sub(rb"points = \[.*\]", b"points = " + b"[" * depth + b"0.1" +
                         b"]" * depth, raw, count=1)
        elif op == "truncate":
            raw = raw[:i]
        elif op == "bad_utf8":
            raw = raw[:i] + b"\xff\xfe" + raw[i:]
        elif op == "crlf":
            raw = raw.replace(b"\n", b"\r\n")
        elif op == "dup_table":
            raw = raw + b"\n[robot]\npayload = 1.0\n"
        elif op == "dup_key":
            raw = raw.replace(b"samples = 9", b"samples = 9\nsamples = 10")
        ops.append(op)
    return Case(raw, ops)


def _bytes_context(raw: bytes, ops) -> str:
    base = CONFIG_TEXT.encode("utf-8")
    sm = difflib.SequenceMatcher(None, base, raw, autojunk=False) if len(raw) < 20000 else None
    parts = [f"byte mutations {ops}, {len(raw)} bytes"]
    if sm is not None:
        for tag, i1, i2, j1, j2 in sm.get_opcodes():
            if tag != "equal":
                parts.append(f"{tag} at byte {i1}: {base[i1:i2][:80]!r} -> {raw[j1:j2][:80]!r}")
    else:
        parts.append(f"starts {raw[:200]!r} ends {raw[-200:]!r}")
    return "\n".join(parts[:20])


@given(byte_mutation())
@_settings(350)
def test_config_bytes(work_root, mutation):
    """check on byte-level mutations of the TOML text."""
    raw, ops = mutation
    with case_dir(work_root) as d:
        cfg = d / "config.toml"
        cfg.write_bytes(raw)
        out = d / "out" / "r.json"
        run = run_cli(["check", cfg, "--intervals", "1.0", "--json", out, "--quiet"])
        assert_contract(run, _bytes_context(raw, ops), folders=[d], files=[out],
                        required=[out] if run.code in (0, 3) else [])
        assert cfg.read_bytes() == raw, "the config was modified"


# ======================================================================================= URDF
URDF_VALUES = ["", "garbage", "-1", "0", "-0", "nan", "NaN", "inf", "-inf", "1e308", "-1e308",
               "1e-320", "1 2", "0 0 0", "nan nan nan", "1 1 1 1", "0 0 1e308", "0x10", "1,5",
               "١", "3.38.1", " 0.5 0 0 ", "1e", "1 0 0", "0 1 0", "-3.38"]
URDF_ET_TEXT = ET.tostring(ET.fromstring(URDF_TEXT), encoding="unicode")
JOINT_TYPES = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar",
               "spherical", "garbage", ""]


def _parents(root):
    return {c: p for p in root.iter() for c in p}


@st.composite
def urdf_mutation(draw):
    root = ET.fromstring(URDF_TEXT)
    ops = []
    text_ops = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["drop", "attr", "attr", "type", "mimic", "dup_name",
                                   "dangling", "cycle", "extra", "text_close", "text_truncate",
                                   "text_junk"]))
        elements = [e for e in root.iter() if e is not root]
        joints = root.findall("joint")
        links = root.findall("link")
        if op == "drop" and elements:
            e = draw(st.sampled_from(elements))
            _parents(root)[e].remove(e)
            ops.append(f"drop <{e.tag} {e.attrib}>")
        elif op == "attr":
            with_attrs = [e for e in root.iter() if e.attrib]
            e = draw(st.sampled_from(with_attrs))
            k = draw(st.sampled_from(sorted(e.attrib)))
            v = draw(st.one_of(st.sampled_from(URDF_VALUES), st.text(max_size=6)))
            v = "".join(ch for ch in v if ch in "\t\n\r" or ord(ch) >= 0x20)
            v = "".join(ch for ch in v if not 0xD800 <= ord(ch) <= 0xDFFF and ord(ch) not in
                        (0xFFFE, 0xFFFF))
            e.set(k, v)
            ops.append(f"<{e.tag}> {k}={v!r}")
        elif op == "type" and joints:
            j = draw(st.sampled_from(joints))
            t = draw(st.sampled_from(JOINT_TYPES))
            j.set("type", t)
            ops.append(f"joint {j.get('name')} type={t!r}")
        elif op == "mimic" and joints:
            j = draw(st.sampled_from(joints))
            target = draw(st.sampled_from(["nojoint", "joint1", "joint2", "joint3", "joint4",
                                           "tool_joint", j.get("name") or "", ""]))
            m = ET.SubElement(j, "mimic", {"joint": target})
            if draw(st.booleans()):
                m.set("multiplier", draw(st.sampled_from(["1", "-1", "0", "nan", "x", "1e308"])))
            if draw(st.booleans()):
                m.set("offset", draw(st.sampled_from(["0", "0.5", "inf", "y"])))
            ops.append(f"mimic on {j.get('name')} -> {target!r} {m.attrib}")
        elif op == "dup_name":
            group = draw(st.sampled_from([links, joints]))
            if len(group) >= 2:
                a, b = draw(st.sampled_from(group)), draw(st.sampled_from(group))
                a.set("name", b.get("name", ""))
                ops.append(f"duplicate name {b.get('name')!r}")
        elif op == "dangling" and joints:
            j = draw(st.sampled_from(joints))
            which = draw(st.sampled_from(["parent", "child"]))
            el = j.find(which)
            if el is not None:
                el.set("link", draw(st.sampled_from(["nolink", "", "base_link", "tool"])))
                ops.append(f"joint {j.get('name')} {which}={el.get('link')!r}")
        elif op == "cycle":
            j = ET.SubElement(root, "joint", {"name": "loop", "type": "fixed"})
            ET.SubElement(j, "parent", {"link": "tool"})
            ET.SubElement(j, "child", {"link": draw(st.sampled_from(["base_link", "link1",
                                                                     "tool"]))})
            ops.append("joint closing a loop")
        elif op == "extra":
            parent = draw(st.sampled_from([root] + joints + links))
            tag = draw(st.sampled_from(["joint", "link", "limit", "mimic", "robot", "axis",
                                        "transmission", "gazebo", "inertial"]))
            ET.SubElement(parent, tag)
            ops.append(f"empty <{tag}> in <{parent.tag} {parent.get('name')}>")
        else:
            text_ops.append(op)
    text = ET.tostring(root, encoding="unicode")
    for op in text_ops:
        if op == "text_close":
            closers = [m.start() for m in re.finditer(r"</[a-z]+>|/>", text)]
            if closers:
                pos = draw(st.sampled_from(closers))
                end = text.index(">", pos) + 1
                ops.append(f"removed {text[pos:end]!r} at {pos}")
                text = text[:pos] + (">" if text[pos] == "/" and text[pos + 1] == ">" else "") + \
                    text[end:]
        elif op == "text_truncate":
            k = draw(st.integers(0, len(text)))
            ops.append(f"truncated at {k}")
            text = text[:k]
        elif op == "text_junk":
            k = draw(st.integers(0, len(text)))
            junk = draw(st.sampled_from(["<", "&", "&bogus;", "<!DOCTYPE x [<!ENTITY a 'b'>]>",
                                         "\x00", "]]>", "<?xml?>", "<robot>"]))
            ops.append(f"inserted {junk!r} at {k}")
            text = text[:k] + junk + text[k:]
    return Case(text, ops)


@given(urdf_mutation(), st.sampled_from(["check", "check", "info", "info-json"]))
@_settings(300)
def test_urdf(work_root, mutation, command):
    """check (a config pointing at the URDF) and info on mutated URDFs."""
    text, ops = mutation
    with case_dir(work_root) as d:
        urdf = d / "arm.urdf"
        urdf.write_text(text, encoding="utf-8")
        out = d / "out" / "r.json"
        if command == "check":
            cfg = d / "config.toml"
            cfg.write_text(CONFIG_TEXT.replace(URDF.as_posix(), urdf.as_posix()),
                           encoding="utf-8")
            run = run_cli(["check", cfg, "--intervals", "1.0", "--json", out, "--quiet"])
        else:
            run = run_cli(["info", urdf] + (["--json"] if command == "info-json" else []))
        assert_contract(run, f"URDF mutations {ops}\n" + diff(URDF_ET_TEXT, text, "arm.urdf"),
            folders=[d], files=[out], codes=(0, 2, 3) if command == "check" else (0, 2),
            required=[out] if command == "check" and run.code in (0, 3) else [],
            stdout_json=command == "info-json")


# ================================================================================== SCARA.DAT
DAT_JUNK = ["x", "", "nan", "inf", "-inf", "1e308", "-1e308", "0", "-0.5", "1,", "1 2", "1;2",
            "0x1", "1_0", "٣", "--1", "+5", "1e-320", "NaN", "1.2.3", "true"]


@st.composite
def dat_mutation(draw):
    lines = DAT_TEXT.splitlines()
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["value", "value", "add", "remove", "swap", "delete_line",
                                   "dup_line", "extra", "empty", "blank", "sep", "junk_text"]))
        i = draw(st.integers(0, max(len(lines) - 1, 0)))
        row = [v.strip() for v in lines[i].split(",")] if lines else []
        if op == "value" and row:
            j = draw(st.integers(0, len(row) - 1))
            row[j] = draw(st.one_of(st.sampled_from(DAT_JUNK),
                                    st.floats().map(repr), st.integers(-10**20, 10**20).map(str)))
            lines[i] = ", ".join(row)
        elif op == "add" and lines:
            row.append(draw(st.sampled_from(["1", "0", "x", "99"])))
            lines[i] = ", ".join(row)
        elif op == "remove" and row:
            row.pop(draw(st.integers(0, len(row) - 1)))
            lines[i] = ", ".join(row)
        elif op == "swap" and len(lines) > 7:
            i = draw(st.integers(3, 7))
            r = [v.strip() for v in lines[i].split(",")]
            if len(r) >= 4:
                r = [r[1], r[0], r[3], r[2]] if draw(st.booleans()) else [r[0], r[0], r[2], r[2]]
                lines[i] = ", ".join(r)
        elif op == "delete_line" and lines:
            del lines[i]
        elif op == "dup_line" and lines:
            lines.insert(i, lines[i])
        elif op == "extra":
            lines.append(draw(st.sampled_from(["0.0039, 0.0039", "0.1", "1, 2, 3", "junk",
                                               "0, -1", "nan, nan", "# comment", "! note"])))
        elif op == "empty":
            lines = []
        elif op == "blank":
            lines.insert(i, draw(st.sampled_from(["", "   ", "# c", "! c", "\t"])))
        elif op == "sep" and lines:
            lines[i] = lines[i].replace(",", draw(st.sampled_from([" ", ";", "\t", ",,", ""])))
        elif op == "junk_text":
            lines.insert(i, draw(st.text(max_size=20)).replace("\r", "").replace("\n", ""))
        ops.append(op)
    return Case("\n".join(lines) + ("\n" if lines else ""), ops)


@given(dat_mutation(), st.sampled_from(["check", "check", "check", "info"]))
@_settings(250)
def test_scara_dat(work_root, mutation, command):
    """check --scara-dat and info on mutated SCARA.DAT files."""
    text, ops = mutation
    with case_dir(work_root) as d:
        dat = d / "SCARA.DAT"
        dat.write_text(text, encoding="utf-8")
        out = d / "out" / "r.json"
        if command == "check":
            cfg = d / "config.toml"
            cfg.write_text(CONFIG_TEXT, encoding="utf-8")
            run = run_cli(["check", cfg, "--intervals", "1.0", "--scara-dat", dat,
                           "--json", out, "--quiet"])
        else:
            run = run_cli(["info", dat])
        assert_contract(run, f"SCARA.DAT mutations {ops}\n" + diff(DAT_TEXT, text, "SCARA.DAT"),
                        folders=[d], files=[out],
                        required=[out] if command == "check" and run.code in (0, 3) else [],
                        codes=(0, 2, 3) if command == "check" else (0, 2))


# ========================================================================== command-line args
interval_text = st.one_of(
    st.sampled_from(["1_0", "true", "1e-300", "nan", "-1", "0", "1,,2", " ", "", ",", "1,",
                     ",1", "inf", "-inf", "1e309", "0x1", "١", "1.0 ", " 1.0", "1;1", "1 1",
                     "+1", "1e-7", "1e6", "1e7", "1,1,1,1,1,1,1,1", "1,1,1,1,1,1,1",
                     "1,1,1,1,1,1,1,1,1", "nan,1,1,1,1,1,1,1", "1,1,1,1,1,1,1,-0",
                     "--intervals", "-", "1e-6", "1.5e+2", "\x00", "1\n2", "３"]),
    st.text(alphabet="0123456789.,-+eE_ naifINFtrue\t", max_size=24),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=9).map(
        lambda v: ",".join(repr(x) for x in v)),
    st.lists(st.floats(0.01, 20), min_size=8, max_size=8).map(lambda v: ",".join(map(str, v))),
    st.sampled_from([7, 8, 9, 1000, 100000]).map(lambda n: ",".join(["1"] * n)))


def _expected_interval_codes(text: str):
    """Codes the contract allows for ``--intervals text`` on the 8-interval config."""
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        return (2,)
    if len(values) not in (1, 8) or not all(math.isfinite(v) and v > 0 for v in values):
        return (2,)
    odd = "_" in text or not text.isascii()      # Python's float() is lenient here
    return (0, 2, 3) if odd or any(v < 1e-3 or v > 1e5 for v in values) else (0, 3)


@given(interval_text)
@_settings(350)
def test_intervals_argument(work_root, text):
    """check --intervals with fuzzed strings: 2 for nonsense, 0/3 for valid intervals."""
    with case_dir(work_root) as d:
        cfg = d / "config.toml"
        cfg.write_text(CONFIG_TEXT, encoding="utf-8")
        out = d / "r.json"
        run = run_cli(["check", cfg, f"--intervals={text}", "--json", out, "--quiet"])
        assert_contract(run, f"--intervals {text[:300]!r}", folders=[d], files=[out],
                        codes=_expected_interval_codes(text),
                        required=[out] if run.code in (0, 3) else [])


@pytest.mark.parametrize("text", ["1_0", "true", "1e-300", "nan", "-1", "0", "1,,2", " ",
                                  ",".join(["1"] * 20000), "inf", "1,2", "-0"])
def test_intervals_named_values(tmp_path, text):
    """The brief's named --intervals values: every one is bad input (2), none a traceback."""
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    run = run_cli(["check", cfg, f"--intervals={text}", "--quiet"])
    codes = (0, 2, 3) if text in ("1_0", "1e-300") else (2,)
    assert_contract(run, f"--intervals {text[:80]!r}", folders=[tmp_path], codes=codes)


@pytest.fixture(scope="module")
def result_json(tmp_path_factory) -> Path:
    """A result JSON planned once with SLSQP."""
    d = tmp_path_factory.mktemp("result")
    cfg = d / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    path = d / "result.json"
    run = run_cli(["plan", cfg, "--optimizer", "slsqp", "--json", path, "--quiet"])
    assert_contract(run, "the shipped Example 1 with SLSQP", folders=[d], required=[path],
                    codes=(0,))
    return path


@pytest.mark.parametrize("fps", ["0", "-1", "1e7", "nan", "inf", "-inf", "abc", "", "1e-300",
                                 "0.5", "1"])
def test_fps(tmp_path, result_json, fps):
    """animate --html --fps: nonsense is 2; a usable rate writes a complete page."""
    html = tmp_path / "anim" / "a.html"
    run = run_cli(["animate", result_json, "--html", html, f"--fps={fps}"])
    codes = (0,) if fps in ("0.5", "1") else (2,) if fps in ("0", "-1", "nan", "inf", "-inf",
                                                             "abc", "") else (0, 2)
    assert_contract(run, f"--fps {fps}", folders=[tmp_path], files=[html], codes=codes,
                    required=[html] if run.code == 0 else [])
    if run.code == 2:
        assert not html.exists(), "exit 2 but the HTML was written"


def _write_sweep(folder: Path, text: str = SWEEP_TEXT) -> Path:
    (folder / "base.toml").write_text(CONFIG_TEXT.replace('method = "hooke-jeeves"',
                                                          'method = "slsqp"'), encoding="utf-8")
    path = folder / "sweep.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("argv", [["sweep", "{sweep}", "--jobs", "-1"],
                                  ["sweep", "{sweep}", "--jobs", "0"],
                                  ["reproduce", "--jobs", "-1", "--quiet"],
                                  ["reproduce", "--jobs", "-5", "--quiet", "--json",
                                   "{tmp}/r.json"]])
def test_jobs(tmp_path, argv):
    """--jobs below 1 is bad input (2) before any work is done."""
    sweep = _write_sweep(tmp_path)
    argv = [a.format(sweep=sweep, tmp=tmp_path) for a in argv]
    out = tmp_path / "out"
    if argv[0] == "sweep":
        argv += ["--out", str(out), "--quiet"]
    run = run_cli(argv)
    assert_contract(run, f"argv {argv}", folders=[tmp_path], codes=(2,))
    assert not out.exists() and not (tmp_path / "r.json").exists(), "outputs written on exit 2"


# ------------------------------------------------------------------------------ --json targets
def _check_argv(cfg: Path, target) -> list[str]:
    return ["check", str(cfg), "--intervals", "1.0", "--json", str(target), "--quiet"]


def test_json_at_folder(tmp_path):
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    folder = tmp_path / "outdir"
    folder.mkdir()
    run = run_cli(_check_argv(cfg, folder))
    assert_contract(run, "--json at a folder", folders=[tmp_path], codes=(2,))
    assert folder.is_dir() and not list(folder.iterdir()), "the folder was changed"


def test_json_at_null_device(tmp_path):
    """--json at a character device: written into it or refused, never replaced by a file.

    A private null device (mknod 1:3) is tried first, so a regression cannot replace the
    system's /dev/null; then /dev/null itself.
    """
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    private = tmp_path / "null"
    try:
        os.mknod(private, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except (PermissionError, OSError):
        private = None
    targets = ([private] if private else []) + [Path("/dev/null")]
    for target in targets:
        assert stat.S_ISCHR(os.stat(target).st_mode)
        run = run_cli(_check_argv(cfg, target))
        assert stat.S_ISCHR(os.lstat(target).st_mode), \
            f"{target} is no longer a character device after --json {target}" + \
            describe(run, "--json at a device")
        assert_contract(run, f"--json {target}", folders=[tmp_path])
    leftovers = [p for p in Path("/dev").iterdir() if TMP_NAME.match(p.name)]
    assert not leftovers, f"leftover temporary files in /dev: {leftovers}"


def test_json_at_stdout(tmp_path, monkeypatch):
    """--json - : the result JSON on stdout (no file named '-')."""
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    run = run_cli(_check_argv(cfg, "-"))
    assert_contract(run, "--json -", folders=[tmp_path], codes=(0, 2, 3),
                    stdout_json=True)
    assert not (tmp_path / "-").exists(), "a file named '-' was written"


@pytest.mark.parametrize("command", ["check", "plan"])
def test_json_at_input_config(tmp_path, command):
    """--json at the config itself: refused, the config untouched."""
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT.replace('method = "hooke-jeeves"', 'method = "slsqp"'),
                   encoding="utf-8")
    before = cfg.read_bytes()
    argv = _check_argv(cfg, cfg) if command == "check" else \
        ["plan", cfg, "--json", cfg, "--quiet"]
    run = run_cli(argv)
    assert cfg.read_bytes() == before, "the input config was overwritten" + describe(run, "")
    assert_contract(run, "--json CONFIG", folders=[tmp_path], codes=(2,))


def test_json_at_input_urdf(tmp_path):
    """--json at the URDF the config reads: refused, the URDF untouched."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(URDF_TEXT, encoding="utf-8")
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT.replace(URDF.as_posix(), urdf.as_posix()), encoding="utf-8")
    run = run_cli(_check_argv(cfg, urdf))
    assert urdf.read_text(encoding="utf-8") == URDF_TEXT, "the input URDF was overwritten"
    assert_contract(run, "--json URDF", folders=[tmp_path], codes=(2,))


def test_json_at_symlink(tmp_path):
    """--json at a symlink to a file: the link stays a link, its target gets the JSON."""
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "target.json"
    target.write_text("old\n", encoding="utf-8")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    run = run_cli(_check_argv(cfg, link))
    assert_contract(run, "--json at a symlink", folders=[tmp_path], codes=(0, 3))
    assert link.is_symlink(), "the symlink was replaced by a file" + describe(run, "")
    assert os.readlink(link) == str(target)
    data = check_json_text(target.read_text(encoding="utf-8"), str(target))
    assert data["intervals"] == [1.0] * 8


@pytest.mark.parametrize("blocker", ["trajectory.csv", "result.json", "joint_positions.png"])
def test_plan_out_with_a_folder_in_the_way(tmp_path, blocker):
    """plan --out DIR where one output name is a folder: 2 before the plan, nothing written."""
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT.replace('method = "hooke-jeeves"', 'method = "slsqp"'),
                   encoding="utf-8")
    out = tmp_path / "out"
    (out / blocker).mkdir(parents=True)
    run = run_cli(["plan", cfg, "--out", out, "--quiet"], timeout=60)
    assert_contract(run, f"--out with {blocker} a folder", folders=[tmp_path], codes=(2,))
    assert sorted(p.name for p in out.iterdir()) == [blocker], "files written before exit 2"


# ================================================================================ result JSONs
JSON_WEIRD = st.one_of(
    st.sampled_from([None, True, False, "", "NaN", "nan", "Infinity", "-Infinity", "1.0",
                     "x" * 1000, 0, -1, 1e308, -1e308, 1e-320, 2**63, [], {}, [[]], [None],
                     [[1.0, "a"]], [[1e308, 1e308]], {"min": None}, ["deg"], ["rad", "m"]]),
    st.floats(allow_nan=False, allow_infinity=False),
    st.lists(st.floats(-10, 10), max_size=12),
    st.lists(st.lists(st.floats(-10, 10), min_size=1, max_size=3), max_size=12))
NAN_LITERALS = st.sampled_from([math.nan, math.inf, -math.inf])


@st.composite
def result_mutation(draw, base: dict):
    doc = copy.deepcopy(base)
    ops = []
    raw_ops = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["replace", "replace", "drop", "length", "length",
                                   "nan_literal", "deep", "raw"]))
        paths = list(_paths(doc))
        if op == "replace" and paths:
            p = draw(st.sampled_from(paths))
            _set_path(doc, p, draw(JSON_WEIRD))
            ops.append(f"{'/'.join(map(str, p))} = {_get(doc, p)!r:.120}")
        elif op == "drop" and paths:
            p = draw(st.sampled_from([q for q in paths if len(q) <= 3]))
            _del_path(doc, p)
            ops.append(f"drop {'/'.join(map(str, p))}")
        elif op == "length":
            lists = [p for p in paths if isinstance(_get(doc, p), list)]
            if lists:
                p = draw(st.sampled_from(lists))
                lst = _get(doc, p)
                k = draw(st.sampled_from([0, 1, len(lst) - 1, len(lst) + 1, len(lst) * 3]))
                new = (lst * (k // max(len(lst), 1) + 1))[:k] if lst else [0.0] * k
                _set_path(doc, p, new)
                ops.append(f"{'/'.join(map(str, p))}: length {len(lst)} -> {len(new)}")
        elif op == "nan_literal" and paths:
            nums = [p for p in paths if isinstance(_get(doc, p), float)]
            if nums:
                p = draw(st.sampled_from(nums))
                _set_path(doc, p, draw(NAN_LITERALS))
                ops.append(f"{'/'.join(map(str, p))} = {_get(doc, p)} (literal)")
        elif op == "deep":
            key = draw(st.sampled_from(["intervals", "joint_knots_deg", "cartesian_knots",
                                        "constraints", "robot", "title"]))
            depth = draw(st.sampled_from([100, 2000, 100000]))
            doc[key] = f"@@DEEP{depth}@@"
            ops.append(f"{key} nested {depth} deep")
        elif op == "raw":
            raw_ops.append(draw(st.sampled_from(["truncate", "bad_utf8", "empty", "bom",
                                                 "array"])))
        doc = copy.deepcopy(doc)    # drawn constants must never be mutated by a later op
    text = json.dumps(doc, indent=1)
    text = re.sub(r'"@@DEEP(\d+)@@"', lambda m: "[" * int(m.group(1)) + "1" +
                  "]" * int(m.group(1)), text)
    raw = text.encode("utf-8")
    for op in raw_ops:
        if op == "truncate":
            raw = raw[:draw(st.integers(0, len(raw)))]
        elif op == "bad_utf8":
            raw = raw[:10] + b"\xff" + raw[10:]
        elif op == "empty":
            raw = b""
        elif op == "bom":
            raw = b"\xef\xbb\xbf" + raw
        elif op == "array":
            raw = b"[" + raw + b"]"
        ops.append(op)
    return Case(raw, ops)


def _result_base(result_json: Path) -> dict:
    return json.loads(result_json.read_text(encoding="utf-8"))


@given(st.data())
@_settings(40, slow=True)
def test_result_json_animate(work_root, result_json, data):
    """animate --html on mutated result JSONs."""
    base = _result_base(result_json)
    raw, ops = data.draw(result_mutation(base))
    with case_dir(work_root) as d:
        src = d / "result.json"
        src.write_bytes(raw)
        html = d / "html" / "anim.html"
        run = run_cli(["animate", src, "--html", html, "--fps", "2"])
        assert_contract(run, f"result mutations {ops}\n" + diff(
            json.dumps(base, indent=1), raw.decode("utf-8", "replace"), "result.json"),
            folders=[d], files=[html], codes=(0, 2), inputs=[src],
            required=[html] if run.code == 0 else [])


@given(st.data())
@_settings(8, slow=True)
def test_result_json_plot(work_root, result_json, data):
    """plot --out on mutated result JSONs."""
    base = _result_base(result_json)
    raw, ops = data.draw(result_mutation(base))
    with case_dir(work_root) as d:
        src = d / "result.json"
        src.write_bytes(raw)
        out = d / "plots"
        run = run_cli(["plot", src, "--out", out], timeout=60)
        assert_contract(run, f"result mutations {ops}\n" + diff(
            json.dumps(base, indent=1), raw.decode("utf-8", "replace"), "result.json"),
            folders=[d], codes=(0, 2), inputs=[src])
        if run.code == 0:
            pngs = list(out.glob("*.png"))
            assert pngs, "plot exit 0 without any PNG" + describe(run, str(ops))


RESULT_EDITS = {  # name: (the edit, the key the exit-2 message must name)
    "control_points row of one number": (
        lambda d: d["control_points"].__setitem__(1, [-0.45]), "control_points"),
    "control_points row empty": (lambda d: d["control_points"].__setitem__(3, []),
                                 "control_points"),
    "control_points a string": (lambda d: d.__setitem__("control_points", "x"),
                                "control_points"),
    "control_points 100000 rows": (
        lambda d: d.__setitem__("control_points", [[0.1, 0.2]] * 100000), "control_points"),
    "control_points 1e308": (lambda d: d["control_points"].__setitem__(2, [1e308, 0.0]),
                             "control_points"),
    "curve unknown": (lambda d: d.__setitem__("curve", "spline"), "curve"),
    "curve a number": (lambda d: d.__setitem__("curve", 3), "curve"),
    "path a string": (lambda d: d.__setitem__("path", "x"), "path"),
    "path.samples 0": (lambda d: d["path"].__setitem__("samples", 0), "path.samples"),
    "path.samples 10**12": (lambda d: d["path"].__setitem__("samples", 10**12),
                            "path.samples"),
    "path.order a string": (lambda d: d["path"].__setitem__("order", "x"), "path.order"),
    "knot_times short": (lambda d: d.__setitem__("knot_times", d["knot_times"][:2]),
                         "knot_times"),
    "knot_times shifted": (lambda d: d.__setitem__("knot_times",
                                                   [t + 1.0 for t in d["knot_times"]]),
                           "knot_times"),
    "total_time a string": (lambda d: d.__setitem__("total_time", "6"), "total_time"),
    "title of 2 MB": (lambda d: d.__setitem__("title", "T" * 2_000_000), "title"),
    # urdf_relative dropped too: with it a result finds its URDF beside itself, by design.
    "robot.urdf missing file": (lambda d: (d["robot"].__setitem__("urdf", "/nonexistent.urdf"),
                                           d["robot"].pop("urdf_relative", None)),
                                "robot.urdf"),
    "robot.plane_labels a number": (lambda d: d["robot"].__setitem__("plane_labels", 1),
                                    "robot.plane_labels"),
    "intervals 1e300": (lambda d: d.__setitem__("intervals", [1e300] * len(d["intervals"])),
                        "intervals"),
    "joint_knots_deg 1e308": (lambda d: d["joint_knots_deg"].__setitem__(2, [1e308, 1e308]),
                              "joint_knots_deg"),
}


@pytest.mark.parametrize("edit", sorted(RESULT_EDITS))
def test_result_json_edits(tmp_path, result_json, edit):
    """animate --html on result JSONs with one targeted edit (classes the fuzzing found): exit 2
    naming the result file and the key, nothing written."""
    data = _result_base(result_json)
    change, key = RESULT_EDITS[edit]
    change(data)
    src = tmp_path / "result.json"
    src.write_text(json.dumps(data), encoding="utf-8")
    html = tmp_path / "html" / "anim.html"
    run = run_cli(["animate", src, "--html", html, "--fps", "2"])
    assert_contract(run, f"result.json with {edit}", folders=[tmp_path], files=[html],
                    codes=(2,), inputs=[src])
    message = run.err.strip().splitlines()[-1]
    assert f"{src}: {key}" in message or (f"{src}: " in message and f"{key}:" in message), \
        f"the message does not name {src} and {key}: {message!r}"
    assert not html.exists(), "exit 2 but the HTML was written"


# ====================================================================================== sweeps
SWEEP_KEYS = ["robot.payload", "robot.nope", "nope.x", "path.points[99][0]",
              "path.points[0][5]", "limits.torque[1][1]", "limits.torque[5][1]",
              "path.points[-1]", "", ".", "robot..payload", "robot.payload[0]", "path.samples",
              "title", "robot.urdf", "path.curve", "limits.tip_acceleration", "optimizer",
              "path", "path.points[0]", "limits.jerk[0][0]", "optimizer.method", "obstacles"]
SWEEP_VALUES = st.one_of(
    st.sampled_from([[0, 1], [], ["a"], [True], [math.nan], [[1]], "notalist", [-1], [1e308],
                     [0.5, 0.5], [2, 3], ["bezier", "knots"], ["missing.urdf"], [{}],
                     [2**63 - 1], [{"a": 1}], 5]),
    st.lists(st.sampled_from([0, 0.5, 1, -1, "x", math.inf]), min_size=1, max_size=3))


@st.composite
def sweep_mutation(draw):
    doc = {"base": "base.toml", "axis": [{"key": "robot.payload", "values": [0, 1]}]}
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        op = draw(st.sampled_from(["key", "values", "axis2", "empty", "mode", "range",
                                   "random", "unknown", "base", "drop"]))
        axes = doc.get("axis") if isinstance(doc.get("axis"), list) else []
        ax = axes[draw(st.integers(0, len(axes) - 1))] if axes and all(
            isinstance(a, dict) for a in axes) else None
        if op == "key" and ax is not None:
            ax["key"] = draw(st.one_of(st.sampled_from(SWEEP_KEYS), st.sampled_from([1, True,
                                                                                    []])))
        elif op == "values" and ax is not None:
            ax["values"] = draw(SWEEP_VALUES)
        elif op == "axis2":
            doc["axis"] = axes + [{"key": draw(st.sampled_from(SWEEP_KEYS[:8])),
                                   "values": draw(SWEEP_VALUES)}]
        elif op == "empty":
            doc["axis"] = draw(st.sampled_from([[], [{}], {}, "x", [[]]]))
        elif op == "mode":
            doc["mode"] = draw(st.sampled_from(["grid", "zip", "zip", "Zip", "", 1]))
        elif op == "range" and ax is not None:
            ax.pop("values", None)
            ax["range"] = draw(st.sampled_from([[0, 1, 1], [0, 1, 0], [1, 0, 1], [0, 1e6, 1],
                                                [0, 1, -1], [0, math.nan, 1], [0, 1], "x",
                                                [0, 1e308, 1e-308]]))
        elif op == "random" and ax is not None:
            ax.pop("values", None)
            ax["random"] = draw(st.sampled_from([
                {"low": 0, "high": 1, "count": 2, "seed": 1}, {"low": 1, "high": 0, "count": 2},
                {"low": 0, "high": 1, "count": 0}, {"low": 0, "high": 1, "count": 10**9},
                {"low": 0, "high": 1, "count": "2"}, {"low": 0, "high": 1},
                {"low": 0, "high": 1, "count": 2, "seed": -1},
                {"low": 0, "high": 1, "count": 2, "seed": 2**70}]))
        elif op == "unknown":
            doc[draw(st.sampled_from(["bases", "axes", "jobs"]))] = 1
        elif op == "base":
            doc["base"] = draw(st.sampled_from(["missing.toml", ".", "sweep.toml", "/dev/null",
                                                "", 3, "/"]))
        elif op == "drop":
            doc.pop(draw(st.sampled_from(["base", "axis"])), None)
        ops.append(op)
        doc = copy.deepcopy(doc)    # drawn constants must never be mutated by a later op
    return Case(toml_dump(doc), ops)


@given(sweep_mutation())
@_settings(25, slow=True)
def test_sweep_files(work_root, mutation):
    """sweep --jobs 1 on mutated sweep files."""
    text, ops = mutation
    with case_dir(work_root) as d:
        sweep = _write_sweep(d, text)
        out = d / "out"
        run = run_cli(["sweep", sweep, "--out", out, "--jobs", "1", "--quiet"], timeout=60)
        assert_contract(run, f"sweep mutations {ops}\n" + diff(SWEEP_TEXT, text, "sweep.toml"),
                        folders=[d], codes=(0, 2))
        if run.code == 0:
            assert (out / "sweep.csv").is_file(), "sweep exit 0 without sweep.csv" + \
                describe(run, str(ops))


# ====================================================================================== plan
@st.composite
def plan_mutation(draw):
    doc = copy.deepcopy(CONFIG_DOC)
    opt = {"method": draw(st.sampled_from(["slsqp", "hooke-jeeves", "hooke-jeeves+slsqp"])),
           "max_evaluations": 50}
    ops = []
    for _ in range(draw(st.integers(1, 3))):
        key = draw(st.sampled_from(["initial", "step", "tolerance", "acceleration", "escape",
                                    "goal", "max_evaluations", "method"]))
        opt[key] = draw(st.one_of(
            st.sampled_from({"initial": [7.0, 0.0, -1, 1e-300, 1e308, math.nan, [1.0] * 8,
                                         [1.0] * 7, [], [1.0] * 7 + [0.0], "7", 1e-6, 1e6],
                             "step": [0.7, 0.0, -1, 1e308, 1e-300, math.inf],
                             "tolerance": [1e-3, 0.0, 1e-300, 10.0, -1, math.nan],
                             "acceleration": [1.0, 0.5, 1e308, math.inf, 2],
                             "escape": [True, False, 1, "yes"],
                             "goal": [6.0, 0.0, -1, 1e308, 1e-300, math.nan],
                             "max_evaluations": [1, 2, 50, 0, -1, 2**63, 1.5],
                             "method": ["auto", "nelder-mead", "", "SLSQP", "slsqp"]}[key]),
            weird if draw(st.integers(0, 5)) == 0 else st.nothing()))
        ops.append(f"optimizer.{key} = {opt[key]!r}")
    budget = opt.get("max_evaluations")
    if isinstance(budget, int) and not isinstance(budget, bool) and budget > 200:
        opt["max_evaluations"] = 50     # keep every plan within a tiny budget
    doc["optimizer"] = opt
    return Case(toml_dump(doc), ops)


@given(plan_mutation())
@_settings(15, slow=True)
def test_plan_tiny_budgets(work_root, mutation):
    """plan with mutated [optimizer] sections and tiny budgets."""
    text, ops = mutation
    with case_dir(work_root) as d:
        cfg = d / "config.toml"
        cfg.write_text(text, encoding="utf-8")
        out = d / "out" / "r.json"
        run = run_cli(["plan", cfg, "--json", out, "--quiet"], timeout=60)
        assert_contract(run, f"{ops}\n" + diff(BASE_DUMP, text, "config.toml"),
                        folders=[d], files=[out], required=[out] if run.code in (0, 3) else [])




# ============================================================================ regression inputs
_SELF_LOOP = ('<joint name="loop" type="fixed"><parent link="tool"/><child link="tool"/>'
              '</joint></robot>')
REGRESSIONS = {  # name: (test whose body runs it, its arguments after work_root)
    "config-tip_offset-1e308": ("test_config_values", (
        doc_case("robot.tip_offset = [1e308, 0, 0]", robot={"tip_offset": [1e308, 0.0, 0.0]}),
        "1.0", True, None)),
    "config-points-on-the-base": ("test_config_values", (
        doc_case("path.points on the base", path={"points": [[0.0, 0.0], [0.0, 0.0]]}),
        "1.0", True, "knots")),
    "config-orientation-1e308": ("test_config_values", (
        doc_case("3 joints, an orientation of 1e308 deg",
                 robot={"joints": ["joint1", "joint2", "joint4"]},
                 path={"orientation": [0.0, 10.0, 20.0, 30.0, 1e308]}), "1.0", False, None)),
    "bytes-nested-2000-deep": ("test_config_bytes", (
        Case(b"x = " + b"[" * 2000 + b"]" * 2000 + b"\n" + CONFIG_TEXT.encode(), ["deep"]),)),
    "bytes-bom": ("test_config_bytes", (Case(b"\xef\xbb\xbf" + CONFIG_TEXT.encode(), ["bom"]),)),
    "bytes-nul": ("test_config_bytes", (
        Case(CONFIG_TEXT.encode().replace(b"title", b"\x00title"), ["nul"]),)),
    "urdf-self-loop-joint": ("test_urdf", (
        Case(URDF_TEXT.replace("</robot>", _SELF_LOOP), ["joint from tool to tool"]), "info")),
    "urdf-rgba-garbage": ("test_urdf", (
        Case(URDF_TEXT.replace('rgba="0.35 0.35 0.38 1"', 'rgba="x"'), ["rgba='x'"]), "check")),
    "urdf-empty-geometry": ("test_urdf", (
        Case(URDF_TEXT.replace('<geometry><box size="0.06 0.02 0.02"/></geometry>', "<geometry/>",
                               1), ["<geometry/>"]), "check")),
    "sweep-random-seed-minus-1": ("test_sweep_files", (
        Case(SWEEP_TEXT.replace("values = [0, 1]",
                                "random = { low = 0, high = 1, count = 2, seed = -1 }"),
             ["random seed -1"]),)),
    "sweep-zip-2-vs-3": ("test_sweep_files", (
        Case(SWEEP_TEXT.replace('base = "base.toml"', 'base = "base.toml"\nmode = "zip"') +
             '\n[[axis]]\nkey = "limits.torque[1][1]"\nvalues = [5, 6, 7]\n', ["zip 2 vs 3"]),)),
}


@pytest.mark.parametrize("name", list(REGRESSIONS))
def test_regressions(work_root, name):
    """Inputs of failure classes found by longer randomised runs of the generators above, run
    through the generated cases' own test bodies on every run."""
    test, args = REGRESSIONS[name]
    globals()[test].hypothesis.inner_test(work_root, *args)


# =================================================================================== signals
def _kill_tree(proc: subprocess.Popen, children: list[psutil.Process]) -> None:
    """Clean-up of a test's own subprocess and its recorded children (by pid)."""
    for c in children:
        with contextlib.suppress(psutil.Error):
            c.kill()
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(5)


@pytest.mark.parametrize("case", [
    ("reproduce", signal.SIGINT, "group"), ("reproduce", signal.SIGINT, "pid"),
    ("reproduce", signal.SIGTERM, "pid"), ("plan", signal.SIGINT, "group"),
    ("plan", signal.SIGTERM, "pid")], ids=lambda c: f"{c[0]}-{c[1].name}-{c[2]}")
def test_signals(tmp_path, case):
    """SIGINT / SIGTERM mid-run: exit 130 / 143 within a second of CPU (conftest.Running),
    one line besides the progress lines, no traceback, no child left, no half-written file.

    The signal is sent once the work is seen running (a progress line on the pipe: the
    handlers are installed and the optimiser or the workers run), not after a fixed delay
    (on a loaded machine the start-up alone took longer than the old 1.5 s)."""
    from conftest import Running

    command, sig, target = case
    out = tmp_path / "out"
    if command == "reproduce":
        argv = ["reproduce"]
        # a second into the work: the worker processes have started
        running = r"^robopath: reproduce: .*, [1-9][0-9]*\.[0-9] s elapsed"
    else:
        cfg = tmp_path / "config.toml"
        # SLSQP's most intervals (80): a plan of several seconds whose QP calls are short.
        cfg.write_text(CONFIG_TEXT.replace("samples = 9", "samples = 81")
                       .replace('method = "hooke-jeeves"', 'method = "slsqp"'), encoding="utf-8")
        argv = ["plan", str(cfg), "--json", str(out / "r.json")]
        running = r"^robopath: plan: slsqp, 81 knots"
    run = Running(argv, cwd=tmp_path)
    children: list[psutil.Process] = []
    try:
        run.wait_for(running)
        with contextlib.suppress(psutil.Error):
            children = psutil.Process(run.proc.pid).children(recursive=True)
        run.signal(sig, group=target == "group")
        run.finish()
        left = []
        deadline = time.monotonic() + 0.5
        while True:
            left = []
            for c in children:
                with contextlib.suppress(psutil.Error):
                    if c.is_running() and c.status() != psutil.STATUS_ZOMBIE:
                        left.append(f"{c.pid}: {' '.join(c.cmdline())[:120]}")
            if not left or time.monotonic() > deadline:
                break
            time.sleep(0.05)
        err = run.stderr
        info = (f"\n--- argv {argv}, {sig.name} to the {target}, exit {run.code} after "
                f"{run.wall_after_signal:.2f} s ({run.cpu_after_signal:.2f} s CPU)\n"
                f"--- stderr:\n{err[-3000:]}")
        assert TRACEBACK not in err and TRACEBACK not in run.stdout, f"traceback printed{info}"
        expected = 130 if sig == signal.SIGINT else 143
        assert run.code == expected, f"exit code {run.code}, expected {expected}{info}"
        lines = run.message_lines()
        assert len(lines) == 1, f"expected a one-line message on stderr, got {len(lines)}{info}"
        assert lines[0].startswith("robopath: interrupted" if sig == signal.SIGINT else
                                   "robopath: terminated (SIGTERM)"), info
        run.assert_stopped_in_time()
        assert not left, f"child processes left after exit: {left}{info}"
        problems = scan_folder(tmp_path)
        assert not problems, "\n".join(problems) + info
        result = out / "r.json"
        if result.exists():
            data = check_json_text(result.read_text(encoding="utf-8"), str(result))
            assert data.get("interrupted") is True, \
                f"a result written after {sig.name} lacks interrupted: true{info}"
    finally:
        _kill_tree(run.proc, children)


def test_sigterm_from_the_first_instant_to_the_plan_never_exits_130(tmp_path):
    """SIGTERM at delays from 0 to the optimiser's start: either the signal's default action
    ends the process (before robopath's handler exists: exit 143 as a shell reports -15) or
    robopath exits 143 with its one line; never 130, never a traceback."""
    from conftest import Running

    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT.replace("samples = 9", "samples = 81")
                   .replace('method = "hooke-jeeves"', 'method = "slsqp"'), encoding="utf-8")
    argv = ["plan", str(cfg), "--json", str(tmp_path / "r.json")]
    # How long the start-up takes here (to the optimiser's first progress line), then
    # delays spread over it.
    probe = Running(argv, cwd=tmp_path)
    t0 = time.monotonic()
    try:
        probe.wait_for(r"^robopath: plan: slsqp")
        startup = time.monotonic() - t0
    finally:
        probe.kill()
        probe.proc.wait()
    codes = {}
    for fraction in (0.0, 0.05, 0.15, 0.3, 0.45, 0.6, 0.75, 0.9, 1.05):
        run = Running(argv, cwd=tmp_path)
        try:
            time.sleep(fraction * startup)
            run.signal(signal.SIGTERM)
            code = run.finish(timeout=10.0)
        finally:
            run.kill()
        codes[round(fraction * startup, 2)] = code
        assert TRACEBACK not in run.stderr, f"traceback at {fraction * startup:.2f} s:\n" \
                                            f"{run.stderr[-3000:]}"
        assert code == 143, f"exit {code} at {fraction * startup:.2f} s:\n{run.stderr[-2000:]}"
        lines = run.message_lines()
        assert lines in ([], ["robopath: terminated (SIGTERM)"]) or \
            (len(lines) == 1 and lines[0].startswith("robopath: terminated (SIGTERM)")), lines
    print(f"SIGTERM delays [s] -> exit codes: {codes} (start-up {startup:.2f} s)")


@pytest.mark.parametrize("argv", [["info", str(URDF), "--json"],
                                  ["plan", "CFG", "--optimizer", "slsqp"]],
                         ids=["info-json", "plan-table"])
def test_a_closed_pipe_ends_quietly(tmp_path, argv):
    """``robopath ... | head -1``: the reader closes the pipe after one line; the command ends
    with 141 (128 + SIGPIPE) or 0 and writes nothing on stderr (no BrokenPipeError)."""
    cfg = tmp_path / "config.toml"
    cfg.write_text(CONFIG_TEXT, encoding="utf-8")
    argv = [str(cfg) if a == "CFG" else a for a in argv]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    for unbuffered in (True, False):
        # Unbuffered, the reader goes after one line (head -1); buffered, the whole output
        # waits for the exit's flush and the reader has gone before it (| true).
        proc = subprocess.Popen([sys.executable, "-m", "robopath", *argv], cwd=tmp_path,
                                stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE,
                                env=dict(env, PYTHONUNBUFFERED="1") if unbuffered else env)
        first = proc.stdout.readline() if unbuffered else b"-"
        proc.stdout.close()                      # as head does after its line
        try:
            err = proc.stderr.read().decode("utf-8", "replace")
            code = proc.wait(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
        assert first.strip(), "the command printed nothing"
        assert code in (0, 141), (unbuffered, code, err)
        lines = [ln for ln in err.splitlines() if ln.strip() and "robopath: note:" not in ln]
        assert lines == [], (unbuffered, err)
