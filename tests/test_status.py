"""No silent optimiser failure (issue #21): every result's ``optimizer.status``, one warning line
for any status but converged, no method silently replaced, no start point called an optimum,
and ``optimizer.time_limit``."""

from __future__ import annotations

import io
import json
import time

import numpy as np
import pytest

import robopath as rp
from conftest import CONFIGS
from robopath.cli import main
from robopath.config import load_config
import importlib
from robopath.optimize.registry import STATUSES
from robopath.planner import build_problem, plan

ipopt_module = importlib.import_module("robopath.optimize.ipopt")
slsqp_module = importlib.import_module("robopath.optimize.slsqp")

EXAMPLE1 = CONFIGS / "example1_bezier.toml"


def problem(samples: int | None = None):
    cfg = load_config(EXAMPLE1)
    if samples is not None:
        cfg.path.samples = samples
    return build_problem(cfg)


@pytest.fixture(scope="module")
def optimum() -> float:
    """Example 1's optimum T [s] (SLSQP from the config's start)."""
    return plan(problem(), method="slsqp").total_time


def failing_solve(nlp, x0, max_iterations=None, best_h=None, options=None, whole=None):
    """IPOPT failing at iteration 0, as it did under a 1 GiB address-space limit."""
    return {"x": np.asarray(x0, dtype=float), "status": "Error_In_Step_Computation",
            "iterations": 0, "best": None, "stopped": False}


@pytest.mark.parametrize("method", ["slsqp", "ipopt", "hooke-jeeves", "hooke-jeeves+slsqp",
                                    "auto"])
def test_every_method_records_converged_and_warns_of_nothing(method, optimum):
    r = plan(problem(), method=method, max_evaluations=3000 if "hooke" in method else None)
    d = r.to_dict()["optimizer"]
    assert d["status"] in STATUSES
    if method == "hooke-jeeves":
        # 3000 evaluations stop the pattern search before it converges (it takes ~8000).
        assert d["status"] == "budget", d
        assert "max_evaluations = 3000" in d["message"]
        assert r.optimizer.warning().startswith("the optimiser (hooke-jeeves) ran out of its "
                                                "budget: stopped: max_evaluations = 3000")
        assert r.total_time > optimum
    else:
        assert d["status"] == "converged", d
        assert r.optimizer.warning() is None
        assert r.total_time == pytest.approx(optimum, rel=1e-5)
    if method == "hooke-jeeves+slsqp":
        # The answer is SLSQP's; the pattern search before it is listed with its own status.
        (hj,) = d["runs"]
        assert hj["method"] == "hooke-jeeves" and hj["status"] == "budget"
        assert hj["total_time"] > r.total_time


def test_a_planted_ipopt_failure_is_failed_never_the_optimum(monkeypatch, capsys, tmp_path,
                                                             optimum):
    monkeypatch.setattr(ipopt_module, "solve", failing_solve)
    out = tmp_path / "r.json"
    code = main(["plan", str(EXAMPLE1), "--optimizer", "ipopt", "--json", str(out)])
    err = capsys.readouterr()
    d = json.loads(out.read_text())
    assert code == 0 and d["feasible"]          # feasible: the start scaled to the boundary
    opt = d["optimizer"]
    assert opt["status"] == "failed" and opt["method"] == "ipopt"
    assert "Error_In_Step_Computation, 0 iterations" in opt["message"]
    assert "the result is the scaled start, not an optimum" in opt["message"]
    assert d["total_time"] > 1.05 * optimum      # not the optimum, and not said to be
    warnings = [line for line in err.err.splitlines() if line.startswith("robopath: warning:")]
    assert len(warnings) == 1, err.err
    assert warnings[0].startswith("robopath: warning: the optimiser (ipopt) failed: IPOPT from "
                                  "the scaled start x3: Error_In_Step_Computation")
    assert warnings[0].endswith("the result is not a proven optimum")
    assert "warning" not in err.out           # stderr only on the command line ...
    assert "ipopt, 39 evaluations" not in err.out
    assert ", failed" in err.out.splitlines()[1]   # ... and the status in the summary line


def test_show_prints_the_warning_line(monkeypatch):
    monkeypatch.setattr(ipopt_module, "solve", failing_solve)
    r = plan(problem(), method="ipopt")
    buf = io.StringIO()
    r.show(file=buf)
    lines = buf.getvalue().splitlines()
    assert lines[1].endswith(", failed")
    assert lines[2].startswith("warning: the optimiser (ipopt) failed: ")


def test_auto_falls_back_after_an_ipopt_failure_and_says_so(monkeypatch, optimum):
    """auto runs IPOPT from 13 intervals; where it fails, SLSQP from IPOPT's best (the start)
    gives the answer: status SLSQP's, IPOPT's failure listed, the method says both."""
    monkeypatch.setattr(ipopt_module, "solve", failing_solve)
    p = problem(samples=17)
    r = plan(p, method="auto")
    d = r.to_dict()["optimizer"]
    assert d["method"] == "ipopt+slsqp" and d["requested"] == "auto"
    assert d["status"] == "converged"
    assert "auto then ran SLSQP from the best" in d["message"]
    (first,) = d["runs"]
    assert first["method"] == "ipopt" and first["status"] == "failed"
    assert first["total_time"] > r.total_time
    # The same IPOPT failure asked for by name is reported, not replaced.
    named = plan(p, method="ipopt").to_dict()["optimizer"]
    assert named["method"] == "ipopt" and named["status"] == "failed"
    assert "SLSQP" not in named["message"]


def test_an_explicit_slsqp_is_never_replaced_by_the_pattern_search(monkeypatch, capsys,
                                                                   tmp_path):
    """No uniform time scale makes the start feasible (planted): SLSQP asked for by name
    reports that it needs a feasible start and runs no pattern search (the result is the start,
    7 s per interval, feasible here: exit 0 with the warning); auto runs the pattern search for
    a start and says so."""
    monkeypatch.setattr(slsqp_module, "scale_evaluated", lambda ev, h: None)
    out = tmp_path / "r.json"
    code = main(["plan", str(EXAMPLE1), "--optimizer", "slsqp", "--json", str(out)])
    err = capsys.readouterr().err
    d = json.loads(out.read_text())
    assert code == 0 and d["feasible"]
    opt = d["optimizer"]
    assert opt["method"] == "slsqp" and opt["status"] == "failed"
    assert opt["evaluations"] == 0 and opt["cycles"] == 0     # no pattern search ran
    assert "slsqp needs a feasible start" in opt["message"]
    assert d["intervals"] == [7.0] * 8            # the start, reported as the start
    assert "robopath: warning: the optimiser (slsqp) failed: no uniform time scale" in err

    r = plan(problem(), method="auto")
    d = r.to_dict()["optimizer"]
    assert d["method"] == "hooke-jeeves+slsqp" and d["status"] == "converged"
    assert "auto started from the pattern search's result" in d["message"]
    assert [run["method"] for run in d["runs"]] == ["hooke-jeeves"]
    assert r.feasible


def test_time_limit_stops_the_pattern_search_with_its_best_point(optimum):
    """0.3 s of a pattern search that takes seconds: status budget, the best feasible base
    point by then (re-checked), well short of the optimum and far from the 7 s start."""
    t0 = time.perf_counter()
    r = rp.plan(str(EXAMPLE1), method="hooke-jeeves", time_limit=0.3)
    wall = time.perf_counter() - t0
    d = r.to_dict()["optimizer"]
    assert d["status"] == "budget"
    assert d["message"] == ("stopped: optimizer.time_limit = 0.3 s reached; the best feasible "
                            "point found by then (not a proven optimum)")
    assert r.feasible
    assert optimum < r.total_time < 8 * 7.0
    assert d["seconds"] < 0.3 + 2.0 and wall < 10.0        # loaded machines: generous
    assert "ran out of its budget" in r.optimizer.warning()


def test_time_limit_bounds_ipopt_and_the_config_key(tmp_path, optimum):
    """A 2049-knot IPOPT plan (2 s; 513 knots now plan in about 0.3 s) under a 0.3 s limit
    from the config file: stopped at its first iterations with the best feasible iterate (or
    its scaled start, found in tens of milliseconds)."""
    text = EXAMPLE1.read_text().replace('method = "hooke-jeeves"',
                                        'method = "ipopt"\ntime_limit = 0.3')
    text = text.replace('"../urdf/scara.urdf"', repr(str(EXAMPLE1.parent.parent / "urdf" /
                                                         "scara.urdf")).replace("'", '"'))
    text = text.replace("samples = 9", "samples = 2049")
    cfg = tmp_path / "long.toml"
    cfg.write_text(text)
    r = rp.plan(str(cfg))
    d = r.to_dict()["optimizer"]
    assert d["status"] == "budget" and "optimizer.time_limit = 0.3 s" in d["message"]
    # Far from the optimum (9 knots: 5.855 s; 2049 knots lie on the same curve, within 1 %).
    assert r.feasible and r.total_time > 1.05 * optimum
    assert d["seconds"] < 0.3 + 3.0


def vertical_config(tmp_path, method: str, extra: str = ""):
    """Example 1's SCARA turned into a vertical plane (gravity along -y), clamped ends: no
    uniform time scale holds joint 1 under its 20 N m against gravity, and the knots alone do
    not prove that no timing can (the ends may accelerate)."""
    text = EXAMPLE1.read_text().replace('method = "hooke-jeeves"', f'method = "{method}"' + extra)
    text = text.replace('"../urdf/scara.urdf"', repr(str(EXAMPLE1.parent.parent / "urdf" /
                                                         "scara.urdf")).replace("'", '"'))
    text = text.replace("[robot]", "[robot]\ngravity = [0, -9.81, 0]")
    cfg = tmp_path / "vertical.toml"
    cfg.write_text(text)
    return cfg


@pytest.mark.parametrize("method", ["auto", "hooke-jeeves"])
def test_a_search_that_finds_no_feasible_point_stops_at_its_stated_time(tmp_path, capsys,
                                                                        method):
    """optimizer.feasibility_time_limit (0.5 s here; 60 s by default): exit 3 within it (plus
    the re-check), the warning naming the limit, the violated torque listed."""
    cfg = vertical_config(tmp_path, method, "\nfeasibility_time_limit = 0.5")
    t0 = time.perf_counter()
    code = main(["plan", str(cfg), "--quiet", "--json", str(tmp_path / "r.json")])
    wall = time.perf_counter() - t0
    err = capsys.readouterr().err
    assert code == 3, err
    # The run the limit stopped: auto's pattern search after its scaled start failed (or, on
    # a loaded machine, the scaling itself); hooke-jeeves asked for by name.
    warning = [ln for ln in err.splitlines() if ln.startswith("robopath: warning:")]
    assert len(warning) == 1, err
    assert warning[0].startswith("robopath: warning: the optimiser (") and \
        "ran out of its budget: " in warning[0], warning
    assert warning[0].endswith("stopped: optimizer.feasibility_time_limit = 0.5 s reached "
                               "before a feasible point was found; the result is "
                               "infeasible"), warning
    if method == "hooke-jeeves":
        assert warning[0].startswith("robopath: warning: the optimiser (hooke-jeeves) ran")
    assert "  - torque of joint1: max" in err and "> upper limit 20 N m" in err, err
    d = json.loads((tmp_path / "r.json").read_text())
    assert d["feasible"] is False and d["optimizer"]["status"] == "budget"
    assert d["optimizer"]["evaluations"] > 0
    assert 0.5 <= d["optimizer"]["seconds"] < 0.5 + 1.0, d["optimizer"]
    assert wall < 10.0        # start-up, building, the re-check: loaded machines, generous


def test_the_feasibility_time_limit_is_off_once_a_feasible_point_is_found():
    """A pattern search from Example 1's feasible start (reported at its first evaluation),
    0.4 s or more of evaluations: a 0.2 s feasibility_time_limit does not stop it (same T and
    evaluations as without)."""
    free = rp.plan(str(EXAMPLE1), method="hooke-jeeves", max_evaluations=1500)
    bounded = rp.plan(str(EXAMPLE1), method="hooke-jeeves", max_evaluations=1500,
                      feasibility_time_limit=0.2)
    assert bounded.optimizer.seconds > 0.2
    assert bounded.total_time == free.total_time and bounded.feasible
    assert bounded.optimizer.evaluations == free.optimizer.evaluations
    assert bounded.optimizer.status == free.optimizer.status == "budget"
    assert "feasibility_time_limit" not in bounded.optimizer.message
    with pytest.raises(rp.RobopathError,
                       match=r"optimizer.feasibility_time_limit: must be > 0, got 0"):
        rp.plan(str(EXAMPLE1), feasibility_time_limit=0)


def test_time_limit_is_validated_like_the_other_options(tmp_path):
    with pytest.raises(rp.RobopathError, match=r"optimizer.time_limit: must be > 0, got 0"):
        rp.plan(str(EXAMPLE1), time_limit=0)
    text = EXAMPLE1.read_text().replace('method = "hooke-jeeves"',
                                        'method = "slsqp"\ntime_limit = -1')
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    assert main(["plan", str(cfg)]) == 2


def test_multi_start_and_knot_rounds_list_their_other_runs():
    r = rp.plan(str(EXAMPLE1), method="slsqp", starts=3, seed=1)
    d = r.to_dict()["optimizer"]
    assert d["status"] == "converged"
    assert sorted(run["start"] for run in d["runs"]) == [i for i in (1, 2, 3)
                                                          if f"best from start {i}" not in
                                                          d["message"]]
    assert all(run["status"] == "converged" for run in d["runs"])
    r = rp.plan(str(EXAMPLE1), method="auto", max_deviation=1e-4)
    d = r.to_dict()["optimizer"]
    assert d["status"] == "converged"
    rounds = [run for run in d["runs"] if "round" in run]
    assert [run["round"] for run in rounds] == list(range(1, len(rounds) + 1))
    assert rounds and rounds[0]["knots"] == 9 and len(r.joint_knots) > 9


def test_an_interrupted_result_says_so_and_results_load_back(tmp_path):
    from robopath.output.rebuild import load_result
    from robopath.planner import interrupted_result

    p = problem()
    r = interrupted_result(p, np.full(8, 1.0))
    assert r.to_dict()["optimizer"]["status"] == "interrupted"
    assert "was interrupted" in r.optimizer.warning()
    f = tmp_path / "r.json"
    f.write_text(json.dumps(r.to_dict()))
    assert load_result(f)["optimizer"]["status"] == "interrupted"
    d = r.to_dict()
    d["optimizer"]["status"] = "optimal"
    f.write_text(json.dumps(d))
    with pytest.raises(rp.RobopathError, match=r"optimizer.status: 'optimal' is not one of "
                                               r"converged, budget, failed, interrupted"):
        load_result(f)


def test_ipopt_that_cannot_fit_the_address_space_limit_is_exit_2_before_it_starts(tmp_path):
    """Example 1 with 5000 knots under a 1 GiB address-space limit (``prlimit --as``): IPOPT
    failed at iteration 0 three times and robopath said "feasible"; now the estimate (1 KiB per
    non-zero of the Jacobian and Hessian) against what RLIMIT_AS leaves is exit 2 first."""
    import os
    import resource
    import subprocess
    import sys

    text = EXAMPLE1.read_text().replace("samples = 9", "samples = 5000").replace(
        '"../urdf/scara.urdf"', '"' + str(EXAMPLE1.parent.parent / "urdf" / "scara.urdf") + '"')
    cfg = tmp_path / "k5000.toml"
    cfg.write_text(text)

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (2 ** 30, 2 ** 30))

    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "robopath", "plan", str(cfg), "--optimizer",
                          "ipopt", "--quiet", "--json", str(tmp_path / "r.json")],
                         capture_output=True, text=True, preexec_fn=limit, timeout=300,
                         env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert out.returncode == 2, out.stderr[-2000:]
    (line,) = out.stderr.strip().splitlines()
    assert line.startswith("robopath: error: path.samples: IPOPT on 4999 intervals (994815 "
                           "non-zeros in its Jacobian and Hessian) needs about 971 MiB, but "
                           "only ")
    assert "MiB can be allocated (the address-space limit (RLIMIT_AS, 1.00 GiB) less this " \
           "process's size); plan fewer knots" in line
    assert not (tmp_path / "r.json").exists()
    assert time.perf_counter() - t0 < 120


def test_available_memory_is_the_least_of_its_bounds():
    """Without a limit: the machine's MemAvailable; under RLIMIT_AS (a child process): the
    limit less the process's own size, read from /proc/self/statm."""
    import os
    import resource
    import subprocess
    import sys

    from robopath.optimize import size

    avail, what = size.available_memory()
    with open("/proc/meminfo") as fh:
        mem = next(int(line.split()[1]) * 1024 for line in fh if line.startswith("MemAvailable"))
    assert what == "machine's available memory" or "cgroup" in what, what
    assert 0 < avail <= mem * 1.05 + 2 ** 26

    code = ("import os; from robopath.optimize import size; a, w = size.available_memory(); "
            "vm = int(open('/proc/self/statm').read().split()[0]) * os.sysconf('SC_PAGE_SIZE');"
            " print(a, vm, w)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, preexec_fn=lambda: resource.setrlimit(
                             resource.RLIMIT_AS, (3 * 2 ** 29, 3 * 2 ** 29)),
                         env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    a, vm, w = out.stdout.split(maxsplit=2)
    assert w.strip() == ("address-space limit (RLIMIT_AS, 1.50 GiB) less this process's size")
    assert abs(int(a) - (3 * 2 ** 29 - int(vm))) < 2 ** 24     # within 16 MiB of the sum
