"""Progress on stderr (robopath.progress): plain lines on a pipe, a heartbeat whose interval a
test lowers, one line per finished case with its ETA, a final line that stays, and a long
plan that says what it is doing; ``--quiet`` silences it."""

from __future__ import annotations

import io
import re
import signal
import time
from pathlib import Path

import pytest

from conftest import Running, make_config, one_message, run

from robopath.progress import ENV, Progress, duration_text, heartbeat_interval

ROOT = Path(__file__).resolve().parent.parent


class Clock:
    """A clock the test moves."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_line_per_case_with_its_eta_and_a_final_line():
    clock = Clock()
    stream = io.StringIO()
    p = Progress("reproduce", total=4, stream=stream, live=False, interval=3600, clock=clock)
    p.start()
    clock.now += 6.0
    p.advance("case-a")            # 1 of 4 in 6 s: 3 more at 6 s each
    assert p.eta() == pytest.approx(18.0)
    clock.now += 2.0
    p.advance("case-b")            # 2 of 4 in 8 s: 2 more at 4 s each
    assert p.eta() == pytest.approx(8.0)
    p.stop("4 cases in 12.0 s")
    lines = stream.getvalue().splitlines()
    assert lines == ["robopath: reproduce: 1/4 done (case-a), 6.0 s elapsed, ETA 18.0 s",
                     "robopath: reproduce: 2/4 done (case-b), 8.0 s elapsed, ETA 8.0 s",
                     "robopath: reproduce: 4 cases in 12.0 s"]


def test_the_heartbeat_repeats_the_status_while_nothing_else_is_printed():
    stream = io.StringIO()
    calls = []

    def status() -> str:
        calls.append(1)
        return f"hooke-jeeves, 9 knots, {len(calls) * 10} evaluations"

    with Progress("plan", status=status, stream=stream, live=False, interval=0.1):
        time.sleep(0.75)
    lines = stream.getvalue().splitlines()
    assert len(lines) >= 3, lines
    assert all(re.fullmatch(r"robopath: plan: hooke-jeeves, 9 knots, \d+ evaluations, "
                            r"\d+\.\d s elapsed", ln) for ln in lines), lines
    counts = [int(re.search(r"(\d+) evaluations", ln).group(1)) for ln in lines]
    assert counts == sorted(counts) and len(set(counts)) == len(counts)
    # the first line comes one interval after the start, not at once
    assert float(re.search(r"(\d+\.\d) s elapsed", lines[0]).group(1)) >= 0.1


def test_durations_read_as_a_person_would_say_them():
    assert duration_text(9.94) == "9.9 s"
    assert duration_text(65) == "1 min 05 s"
    assert duration_text(7322) == "2 h 02 min"
    assert duration_text(float("nan")) == "?"


@pytest.mark.parametrize("value", ["0", "-1", "abc", "nan", "1e9"])
def test_a_bad_heartbeat_interval_is_refused_naming_the_variable(monkeypatch, capsys,
                                                                 tmp_path, value):
    from robopath.exceptions import ConfigError

    monkeypatch.setenv(ENV, value)
    with pytest.raises(ConfigError) as info:
        heartbeat_interval()
    assert ENV in str(info.value) and value in str(info.value)
    cfg = tmp_path / "c.toml"
    import tomli_w

    cfg.write_bytes(tomli_w.dumps(make_config([[0.6, 0.1], [0.5, 0.3], [0.3, 0.5]])).encode())
    code, out, err = run(capsys, "plan", cfg)
    assert code == 2
    assert ENV in one_message(err)
    monkeypatch.setenv(ENV, "0.5")
    assert heartbeat_interval() == 0.5


def _long_config(tmp_path: Path, samples: int = 65, method: str = "hooke-jeeves") -> Path:
    text = (ROOT / "configs" / "example1_bezier.toml").read_text(encoding="utf-8")
    text = re.sub(r"(?m)^samples = .*$", f"samples = {samples}", text)
    text = re.sub(r'(?m)^method = .*$', f'method = "{method}"', text)
    text = text.replace('"../urdf/scara.urdf"', f'"{(ROOT / "urdf" / "scara.urdf").as_posix()}"')
    cfg = tmp_path / "long.toml"
    cfg.write_text(text, encoding="utf-8")
    return cfg


def test_a_long_plan_says_what_it_does_on_a_pipe(tmp_path):
    """The 65-knot pattern search (tens of seconds): heartbeat lines on the stderr pipe name
    the method and the knots, with the evaluations rising and the best T falling."""
    cfg = _long_config(tmp_path)
    job = Running(["plan", str(cfg), "--json", str(tmp_path / "r.json")], heartbeat=0.2)
    try:
        pattern = (r"^robopath: plan: hooke-jeeves, 65 knots, (\d+) evaluations, "
                   r"best T = (\d+\.\d+) s, (\d+\.\d) s elapsed$")   # within its first minute
        job.wait_for(pattern)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            found = [re.match(pattern, ln) for ln in job.err_lines]
            found = [m for m in found if m]
            if len(found) >= 4:
                break
            time.sleep(0.05)
        job.signal(signal.SIGINT, group=True)
        assert job.finish() == 130
    finally:
        job.kill()
    assert len(found) >= 4, job.stderr
    evaluations = [int(m.group(1)) for m in found]
    best = [float(m.group(2)) for m in found]
    elapsed = [float(m.group(3)) for m in found]
    assert evaluations == sorted(evaluations) and evaluations[-1] > evaluations[0]
    assert best == sorted(best, reverse=True)
    gaps = [b - a for a, b in zip(elapsed, elapsed[1:])]
    # about every 0.2 s (a loaded machine may delay a line, never bring one early)
    assert all(0.15 <= g <= 5.0 for g in gaps), gaps
    assert sorted(gaps)[len(gaps) // 2] <= 1.0, gaps
    assert job.message_lines()[-1].startswith("robopath: interrupted")


def test_quiet_silences_the_progress(tmp_path):
    cfg = _long_config(tmp_path, samples=41, method="slsqp")
    lines = {}
    for quiet in (False, True):      # the same plan without --quiet shows its progress
        job = Running(["plan", str(cfg), *(["--quiet"] if quiet else [])], heartbeat=0.05)
        try:
            code = job.finish(timeout=120)
        finally:
            job.kill()
        assert code == 0, job.stderr
        lines[quiet] = [ln for ln in job.err_lines if ln.startswith("robopath: plan:")]
    assert lines[False], "no progress line without --quiet: the test shows nothing"
    assert lines[True] == []


def test_a_sweep_prints_a_line_per_case_and_a_summary_on_a_pipe(tmp_path):
    import tomli_w

    base = tmp_path / "base.toml"
    base.write_bytes(tomli_w.dumps(make_config([[0.6, 0.1], [0.5, 0.3], [0.3, 0.5]])).encode())
    study = tmp_path / "study.toml"
    study.write_text('base = "base.toml"\nmode = "grid"\n[[axis]]\nkey = "robot.payload"\n'
                     'values = [0.0, 0.5, 1.0]\n', encoding="utf-8")
    job = Running(["sweep", str(study), "--jobs", "1", "--out", str(tmp_path / "s")],
                  heartbeat=0.2)
    try:
        code = job.finish(timeout=180)
    finally:
        job.kill()
    assert code == 0, job.stderr
    lines = [ln for ln in job.err_lines if ln.startswith("robopath: sweep: ")]
    done = [ln for ln in lines if re.match(r"robopath: sweep: \d/3 done \(", ln)]
    assert [ln.split()[2] for ln in done] == ["1/3", "2/3", "3/3"], lines
    assert all("elapsed, ETA" in ln for ln in done)
    assert re.match(r"robopath: sweep: 3 of 3 cases in \d+\.\d s$", lines[-1]), lines
