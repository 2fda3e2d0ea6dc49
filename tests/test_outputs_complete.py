"""Outputs complete or absent (issue #21): ``plan --out`` (with ``--dt``) stopped at any moment
leaves its folder complete, absent, or with a result that says ``"interrupted": true``; a
symlink to a stream is written in place."""

from __future__ import annotations

import contextlib
import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from conftest import CONFIGS, Running

EXAMPLE1 = CONFIGS / "example1_bezier.toml"
ARGV = ["plan", str(EXAMPLE1), "--optimizer", "hooke-jeeves", "--figures", "overview",
        "--dt", "0.01"]


def test_sigint_at_any_moment_leaves_the_folder_complete_absent_or_marked(tmp_path):
    """A run left to finish (the complete folder, and how long a run takes), then Ctrl-C at 4
    seeded moments spread over a run (start-up, the pattern search, the re-check, the
    figure, the CSV and NPZ files at --dt, the moves into place)."""
    rng = random.Random(21)
    names: set[str] = set()
    seconds = 0.0
    for k in range(5):
        delay = None if k == 0 else rng.uniform(0.0, 1.2 * seconds)
        out = tmp_path / f"out{k}"
        t0 = time.monotonic()
        run = Running([*ARGV, "--out", str(out)], cwd=tmp_path)
        if delay is not None:
            time.sleep(delay)
            with contextlib.suppress(ProcessLookupError):   # ended: a zombie till reaped
                run.signal(signal.SIGINT, group=True)
        code = run.finish(timeout=120.0)
        if k == 0:
            assert code == 0, run.stderr[-2000:]
            seconds = time.monotonic() - t0
            names = {p.name for p in out.iterdir()}
            assert {"result.json", "trajectory.csv", "trajectory_dt.csv", "trajectory_dt.npz",
                    "overview.png"} <= names
            continue
        assert code in (0, 130), (code, run.stderr[-2000:])
        leftovers = [str(p) for p in tmp_path.rglob("*.partial")]
        assert not leftovers, leftovers
        if not out.exists():
            continue
        present = {p.name for p in out.iterdir()}
        data = json.loads((out / "result.json").read_text())
        if data.get("interrupted"):
            # Stopped while optimising: the best point so far, marked, without figures.
            assert code == 130 and {"result.json", "trajectory.csv"} <= present
            assert data["optimizer"]["status"] == "interrupted"
        else:
            assert present == names, (delay, sorted(names - present), code)
        if code == 130 and "interrupted while writing the outputs" in run.stderr:
            assert not out.exists(), "a folder was written although its run said nothing was"


def test_an_interrupt_while_writing_leaves_the_folder_untouched(tmp_path, monkeypatch):
    """Ctrl-C raised while the figures are drawn (planted): nothing of the run is in the
    folder, an earlier run's files stay as they were, and the message says so."""
    from robopath.cli import main
    from robopath.output import plots

    out = tmp_path / "out"
    out.mkdir()
    (out / "result.json").write_text('{"old": true}')

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(plots, "plot_result", interrupted)
    code = main(["plan", str(EXAMPLE1), "--optimizer", "slsqp", "--out", str(out), "--quiet"])
    assert code == 130
    assert sorted(p.name for p in out.iterdir()) == ["result.json"]
    assert (out / "result.json").read_text() == '{"old": true}'
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".partial")]


def test_json_through_a_symlink_to_stdout_is_written_in_place(tmp_path):
    """``--json LINK`` with LINK -> /dev/stdout and stdout redirected to a file: the file keeps
    the JSON and the table printed after it (it was renamed over, losing the table)."""
    link = tmp_path / "link.json"
    link.symlink_to("/dev/stdout")
    target = tmp_path / "both.txt"
    with target.open("wb") as fh:
        code = subprocess.run([sys.executable, "-m", "robopath", "plan", str(EXAMPLE1),
                               "--optimizer", "slsqp", "--json", str(link)], stdout=fh,
                              stderr=subprocess.DEVNULL,
                              env=dict(os.environ, OPENBLAS_NUM_THREADS="1")).returncode
    assert code == 0
    assert link.is_symlink() and os.readlink(link) == "/dev/stdout"
    text = target.read_text()
    decoder = json.JSONDecoder()
    data, end = decoder.raw_decode(text)
    assert data["feasible"] is True and data["total_time"] > 5.8
    rest = text[end:]
    assert "Example 1, bezier: T = " in rest and "intervals [s]: " in rest


def test_ctrl_c_during_the_moves_waits_for_them(tmp_path, monkeypatch):
    """SIGINT arriving while the staged files move in (planted at the first move, from another
    thread, as a signal may reach any thread): every file is moved, result.json last, then the
    KeyboardInterrupt comes, marked as after complete outputs."""
    import threading

    from robopath.output import files

    out = tmp_path / "out"
    order = []
    real = os.replace

    def replace(src, dst):
        if not order:
            t = threading.Thread(target=os.kill, args=(os.getpid(), signal.SIGINT))
            t.start()
            t.join()
            time.sleep(0.05)            # the handler has run (in the main thread)
        order.append(os.path.basename(dst))
        real(src, dst)

    monkeypatch.setattr(files.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt) as info:
        with files.staged_folder(out) as tmp:
            for name in ("result.json", "a.csv", "z.png"):
                (tmp / name).write_text(name)
    assert info.value.robopath_outputs_complete is True
    assert order == ["a.csv", "z.png", "result.json"]
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "result.json", "z.png"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_second_ctrl_c_during_the_moves_acts_at_once(tmp_path, monkeypatch):
    """Insisting (a write through a stream link can block): the second Ctrl-C raises at once,
    not marked complete, and the handlers are Python's again."""
    from robopath.output import files

    calls = []
    real = os.replace

    def replace(src, dst):
        if not calls:
            calls.append(dst)
            os.kill(os.getpid(), signal.SIGINT)
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        real(src, dst)

    monkeypatch.setattr(files.os, "replace", replace)
    with pytest.raises(KeyboardInterrupt) as info:
        with files.staged_folder(tmp_path / "out") as tmp:
            for name in ("a.csv", "b.csv", "result.json"):
                (tmp / name).write_text(name)
    assert info.value.robopath_outputs_complete is False
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert not list((tmp_path / "out").glob(".robopath-*.partial")) if \
        (tmp_path / "out").exists() else True
