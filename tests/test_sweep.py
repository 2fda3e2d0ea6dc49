"""``robopath sweep``: design studies over variants of one config, locally and on Dask.

Every sweep row is checked against an independent ``plan`` of the same config, built here by
setting the keys by hand on the parsed base TOML.
"""

from __future__ import annotations

import copy
import csv
import itertools
import json
import math
import os
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

from robopath.cli import main
from robopath.exceptions import ConfigError as ConfigErrorType, RobopathWarning
from robopath.config import config_from_dict
from robopath.planner import build_problem, plan
from robopath.sweep import load_sweep, run_sweep

from conftest import CONFIGS, URDF

PAYLOADS = [0.0, 10.0, 20.0]
TORQUES = [3.0, 6.0, 10.0]          # limits.torque[1][1]: joint 2's upper torque [N m]
GRID = [(p, t) for p in PAYLOADS for t in TORQUES]   # grid order: the first axis slowest
AXIS_KEYS = ["robot.payload", "limits.torque[1][1]"]
CSV_COLUMNS = AXIS_KEYS + ["total_time", "feasible", "binding", "path_deviation", "clearance",
                           "seconds", "result", "error"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"

GRID_SWEEP = """\
base = "base.toml"
mode = "grid"

[[axis]]
key = "robot.payload"
values = [0.0, 10.0, 20.0]

[[axis]]
key = "limits.torque[1][1]"
values = [3.0, 6.0, 10.0]
"""


# ------------------------------------------------------------------------------ helpers
def write_base(folder: Path) -> Path:
    """Example 1 (Bezier) with an absolute URDF and SLSQP, as ``folder/base.toml``."""
    text = (CONFIGS / "example1_bezier.toml").read_text()
    assert 'urdf = "../urdf/scara.urdf"' in text and 'method = "hooke-jeeves"' in text
    text = text.replace('urdf = "../urdf/scara.urdf"', f'urdf = "{URDF.as_posix()}"')
    text = text.replace('method = "hooke-jeeves"', 'method = "slsqp"')
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "base.toml"
    path.write_text(text)
    return path


def write_sweep(folder: Path, text: str, name: str = "sweep.toml") -> Path:
    if not (folder / "base.toml").exists():
        write_base(folder)
    path = folder / name
    path.write_text(text)
    return path


def plan_by_hand(base: Path, payload: float, torque: float):
    """The independent reference: set the two keys on the parsed base and plan."""
    with open(base, "rb") as fh:
        data = tomllib.load(fh)
    data = copy.deepcopy(data)
    data["robot"]["payload"] = payload
    data["limits"]["torque"][1][1] = torque
    result = plan(build_problem(config_from_dict(data, base)))
    return {"total_time": result.total_time, "feasible": bool(result.feasible),
            "binding": "; ".join(result.binding())}


def read_csv(path: Path) -> tuple[list[str], list[dict[str, str]]]:
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = [dict(zip(header, r)) for r in reader]
    return header, rows


def case_rows(out: Path) -> dict[str, dict]:
    """Every case folder's row.json, by case id."""
    return {p.parent.name: json.loads(p.read_text()) for p in (out / "cases").glob("*/row.json")}


def error_line(err: str) -> str:
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("robopath: error:")]
    assert len(errors) == 1, err
    return errors[0]


def assert_row_matches(row: dict, ref: dict, where: str) -> None:
    assert row["total_time"] is not None, where
    assert abs(row["total_time"] - ref["total_time"]) <= 1e-9, (where, row, ref)
    assert row["feasible"] is ref["feasible"], (where, row, ref)
    assert row["binding"] == ref["binding"], (where, row, ref)
    assert not row.get("error"), (where, row)


def new_children(before: set[int]) -> list[tuple[int, str]]:
    """Our live descendant processes not in ``before`` (multiprocessing's resource tracker
    aside, which lives as long as the interpreter by design)."""
    psutil = pytest.importorskip("psutil")
    out = []
    for p in psutil.Process().children(recursive=True):
        if p.pid in before:
            continue
        try:
            if p.status() == psutil.STATUS_ZOMBIE:
                continue
            cmd = " ".join(p.cmdline())
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            continue
        if "resource_tracker" in cmd:
            continue
        out.append((p.pid, cmd))
    return out


def wait_no_new_children(before: set[int], timeout: float = 15.0) -> list[tuple[int, str]]:
    deadline = time.monotonic() + timeout
    left = new_children(before)
    while left and time.monotonic() < deadline:
        time.sleep(0.2)
        left = new_children(before)
    return left


def child_pids() -> set[int]:
    psutil = pytest.importorskip("psutil")
    return {p.pid for p in psutil.Process().children(recursive=True)}


# ------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """The 3 x 3 grid sweep file and the by-hand reference of each of its cases."""
    folder = tmp_path_factory.mktemp("study")
    base = write_base(folder)
    sweep_file = write_sweep(folder, GRID_SWEEP)
    refs = {(p, t): plan_by_hand(base, p, t) for p, t in GRID}
    return {"folder": folder, "base": base, "file": sweep_file, "refs": refs}


@pytest.fixture(scope="module")
def local_run(study):
    """The grid sweep through the command line on a local pool of two processes."""
    out = study["folder"] / "local"
    before = child_pids()
    code = main(["sweep", str(study["file"]), "--out", str(out), "--jobs", "2", "--quiet"])
    leftover = wait_no_new_children(before)
    return {"code": code, "out": out, "leftover": leftover}


# ------------------------------------------------------------------------------ 1. grid, local
def test_reference_cases_differ(study):
    """The sweep is not trivial: some case binds torque or is infeasible, and T varies."""
    refs = study["refs"]
    assert any((not r["feasible"]) or "torque" in r["binding"] for r in refs.values()), refs
    assert len({round(r["total_time"], 9) for r in refs.values()}) > 1, refs
    # A case binding torque is slower than the same payload with a free motor.
    torque_bound = [k for k, r in refs.items() if "torque" in r["binding"]]
    for p, t in torque_bound:
        assert refs[(p, t)]["total_time"] > refs[(p, 10.0)]["total_time"] - 1e-9


def test_grid_rows_equal_individual_plans(study, local_run):
    assert local_run["code"] == 0
    out = local_run["out"]
    sweep = load_sweep(study["file"])
    assert [tuple(c.values) for c in sweep.cases] == GRID
    rows = case_rows(out)
    assert len(rows) == 9
    for case in sweep.cases:
        row = rows[case.id]
        assert tuple(row["values"]) == tuple(case.values)
        assert_row_matches(row, study["refs"][tuple(case.values)], f"case {case.values}")
        result = out / "cases" / case.id / "result.json"
        assert result.is_file()
        saved = json.loads(result.read_text())
        assert abs(saved["total_time"] - study["refs"][tuple(case.values)]["total_time"]) <= 1e-9
        # Like a plan's result: the URDF's SHA-256 and its path relative to the file.
        import hashlib

        urdf = Path(saved["robot"]["urdf"])
        assert saved["robot"]["urdf_sha256"] == hashlib.sha256(urdf.read_bytes()).hexdigest()
        assert (result.parent / saved["robot"]["urdf_relative"]).resolve() == urdf.resolve()


def test_grid_csv_order_and_columns(study, local_run):
    out = local_run["out"]
    header, rows = read_csv(out / "sweep.csv")
    assert header == CSV_COLUMNS
    assert len(rows) == 9
    for (p, t), r in zip(GRID, rows):
        assert float(r["robot.payload"]) == p
        assert float(r["limits.torque[1][1]"]) == t
        ref = study["refs"][(p, t)]
        assert math.isclose(float(r["total_time"]), ref["total_time"], rel_tol=1e-8)
        assert r["feasible"] == str(ref["feasible"])
        assert r["binding"] == ref["binding"]
        assert r["error"] == ""
        assert (out / r["result"]).is_file()
        assert float(r["seconds"]) > 0


def test_grid_figure_is_png(local_run):
    png = local_run["out"] / "sweep.png"
    assert png.is_file()
    assert png.read_bytes()[:8] == PNG_MAGIC
    # No control-point axis: no workspace map.
    assert not (local_run["out"] / "sweep_workspace.png").exists()


def test_local_pool_leaves_no_process(local_run):
    assert local_run["leftover"] == []


# ------------------------------------------------------------------------------ 2. Dask
def test_dask_cluster_same_rows(study, local_run, tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    before = child_pids()
    out = tmp_path / "dask"
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        code = main(["sweep", str(study["file"]), "--engine", "dask", "--address",
                     cluster.scheduler_address, "--out", str(out), "--quiet"])
        assert code == 0, capsys.readouterr().err
        # The check below can see the workers: two of them are alive now.
        assert len(new_children(before)) >= 2
    assert wait_no_new_children(before) == []
    local, remote = case_rows(local_run["out"]), case_rows(out)
    assert set(remote) == set(local) and len(remote) == 9
    for cid, row in remote.items():
        ref = local[cid]
        assert row["values"] == ref["values"]
        assert abs(row["total_time"] - ref["total_time"]) <= 1e-9, (row, ref)
        assert row["feasible"] is ref["feasible"]
        assert row["binding"] == ref["binding"]
        assert_row_matches(row, study["refs"][tuple(row["values"])], f"dask {row['values']}")
    header, rows = read_csv(out / "sweep.csv")
    assert header == CSV_COLUMNS
    assert [(float(r["robot.payload"]), float(r["limits.torque[1][1]"])) for r in rows] == GRID


def test_dask_local_cluster_made_by_robopath(study, tmp_path, capsys):
    pytest.importorskip("distributed")
    sweep_file = write_sweep(tmp_path, """\
base = "base.toml"
mode = "zip"
[[axis]]
key = "robot.payload"
values = [0.0, 20.0]
[[axis]]
key = "limits.torque[1][1]"
values = [6.0, 3.0]
""")
    out = tmp_path / "out"
    before = child_pids()
    code = main(["sweep", str(sweep_file), "--engine", "dask", "--jobs", "2", "--out", str(out),
                 "--quiet"])
    assert code == 0, capsys.readouterr().err
    assert wait_no_new_children(before) == []
    _, rows = read_csv(out / "sweep.csv")
    assert len(rows) == 2
    rows_json = case_rows(out)
    assert len(rows_json) == 2
    for row in rows_json.values():
        assert_row_matches(row, study["refs"][tuple(row["values"])], f"dask local {row}")
    assert sorted(tuple(r["values"]) for r in rows_json.values()) == [(0.0, 6.0), (20.0, 3.0)]


# ------------------------------------------------------------------------------ 3. resume
def test_interrupted_sweep_resumes(study, tmp_path):
    sweep = load_sweep(study["file"])
    out = tmp_path / "resume"
    first: list[int] = []

    def stop_after_three(i, row):
        first.append(i)
        if len(first) == 3:
            raise KeyboardInterrupt

    report = run_sweep(sweep, out, jobs=1, quiet=True, on_row=stop_after_three)
    assert report.interrupted is True
    assert sum(r is not None for r in report.rows) == 3
    done = sorted((out / "cases").glob("*/row.json"))
    assert len(done) == 3
    _, partial = read_csv(out / "sweep.csv")
    assert len(partial) == 3
    kept = {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in done}

    second: list[int] = []
    report = run_sweep(sweep, out, jobs=1, quiet=True, on_row=lambda i, row: second.append(i))
    assert report.interrupted is False
    assert report.ran == 6
    assert sorted(second) == sorted(set(range(9)) - set(first))
    for p, (mtime, content) in kept.items():
        assert p.stat().st_mtime_ns == mtime and p.read_bytes() == content, p
    assert len(list((out / "cases").glob("*/row.json"))) == 9
    _, rows = read_csv(out / "sweep.csv")
    assert len(rows) == 9
    assert [(float(r["robot.payload"]), float(r["limits.torque[1][1]"])) for r in rows] == GRID
    for case, row in zip(sweep.cases, report.rows):
        assert_row_matches(row, study["refs"][tuple(case.values)], f"resumed {case.values}")

    # Everything finished: a third run plans nothing.
    report = run_sweep(sweep, out, jobs=1, quiet=True)
    assert report.ran == 0 and not report.interrupted


def test_ctrl_c_exit_130(study, tmp_path, monkeypatch, capsys):
    import robopath.sweep as sweep_module

    real = sweep_module.run_case
    calls = []

    def run_then_interrupt(data, source, target=None):
        calls.append(1)
        if len(calls) > 1:
            raise KeyboardInterrupt
        return real(data, source, target)

    monkeypatch.setattr(sweep_module, "run_case", run_then_interrupt)
    sweep_file = write_sweep(tmp_path, GRID_SWEEP)
    out = tmp_path / "out"
    code = main(["sweep", str(sweep_file), "--out", str(out), "--jobs", "1", "--quiet"])
    assert code == 130
    assert len(list((out / "cases").glob("*/row.json"))) == 1
    _, rows = read_csv(out / "sweep.csv")
    assert len(rows) == 1
    assert float(rows[0]["total_time"]) == pytest.approx(study["refs"][GRID[0]]["total_time"],
                                                         rel=1e-8)
    assert "interrupted" in capsys.readouterr().err


def test_retry_failed_out_of_reach(study, tmp_path, capsys):
    sweep_file = write_sweep(tmp_path, """\
base = "base.toml"
[[axis]]
key = "path.points[2][1]"
values = [0.8, 5.0]
""")
    out = tmp_path / "out"
    argv = ["sweep", str(sweep_file), "--out", str(out), "--jobs", "1", "--quiet"]
    # Finished, one case failed with an error: every row written, exit 4, the case listed.
    assert main(argv) == 4
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "robopath: 1 of 2 cases failed with an error:"
    assert err[1].startswith("  - path.points[2][1] = 5.0: ") and "out of reach" in err[1]
    sweep = load_sweep(sweep_file)
    good, bad = (out / "cases" / c.id / "row.json" for c in sweep.cases)
    good_row, bad_row = json.loads(good.read_text()), json.loads(bad.read_text())
    # 0.8 is the base's own value: the base plan, i.e. the (payload 0, torque 10) reference.
    assert_row_matches(good_row, study["refs"][(0.0, 10.0)], "P2 y = 0.8")
    assert bad_row["feasible"] is False
    assert bad_row["total_time"] is None
    assert "knot" in bad_row["error"] and "out of reach" in bad_row["error"]
    _, rows = read_csv(out / "sweep.csv")
    assert [r["feasible"] for r in rows] == ["True", "False"]
    assert "knot" in rows[1]["error"] and rows[1]["total_time"] == ""
    ws = out / "sweep_workspace.png"
    assert ws.is_file() and ws.read_bytes()[:8] == PNG_MAGIC
    stamps = {p: p.stat().st_mtime_ns for p in (good, bad)}

    time.sleep(0.02)
    assert main(argv) == 4                      # no retry: nothing runs again
    assert {p: p.stat().st_mtime_ns for p in (good, bad)} == stamps

    time.sleep(0.02)
    assert main(argv + ["--retry-failed"]) == 4   # the failed case runs again, only it
    assert good.stat().st_mtime_ns == stamps[good]
    assert bad.stat().st_mtime_ns != stamps[bad]
    again = json.loads(bad.read_text())
    assert again["feasible"] is False and "knot" in again["error"]


def test_retry_failed_and_fixing_the_cause(study, tmp_path):
    """A case fails on a broken URDF: a re-run keeps the failed row, --retry-failed plans it
    again; once the file is fixed in place its case is a new one (the id hashes the URDF's
    contents), planned by a plain re-run."""
    write_base(tmp_path)
    (tmp_path / "arm.urdf").write_text("this is not xml")
    sweep_file = write_sweep(tmp_path, f"""\
base = "base.toml"
[[axis]]
key = "robot.urdf"
values = ["{URDF.as_posix()}", "arm.urdf"]
""")
    out = tmp_path / "out"
    argv = ["sweep", str(sweep_file), "--out", str(out), "--jobs", "1", "--quiet"]
    assert main(argv) == 4          # finished, one case failed with an error
    _, rows = read_csv(out / "sweep.csv")
    assert rows[0]["feasible"] == "True" and rows[1]["feasible"] == "False"
    assert "arm.urdf" in rows[1]["error"]
    # The URDF axis is relative to the sweep file.
    assert rows[1]["robot.urdf"] == str((tmp_path / "arm.urdf").resolve())

    report = run_sweep(load_sweep(sweep_file), out, jobs=1, quiet=True)
    assert report.ran == 0 and report.rows[1]["error"]                 # skipped: still failed
    report = run_sweep(load_sweep(sweep_file), out, jobs=1, quiet=True, retry_failed=True)
    assert report.ran == 1 and "arm.urdf" in report.rows[1]["error"]   # tried again

    shutil.copyfile(URDF, tmp_path / "arm.urdf")
    assert main(argv) == 0
    _, rows = read_csv(out / "sweep.csv")
    ref = study["refs"][(0.0, 10.0)]
    for r in rows:
        assert r["error"] == "" and r["feasible"] == "True"
        assert math.isclose(float(r["total_time"]), ref["total_time"], rel_tol=1e-8)
        assert r["binding"] == ref["binding"]


# ------------------------------------------------------------------------------ 4. bad files
# The bad axis is the second one; messages name an axis as Axis.label does: "axis 2 (key)".
GOOD_AXIS = '[[axis]]\nkey = "robot.payload"\nvalues = [0.0, 1.0]\n'
BAD_SWEEPS = {
    "unknown key": ('base = "base.toml"\n' + GOOD_AXIS +
                    '[[axis]]\nkey = "robot.nosuch"\nvalues = [1.0]\n',
                    ["axis 2 (robot.nosuch)"]),
    "unknown section": ('base = "base.toml"\n' + GOOD_AXIS +
                        '[[axis]]\nkey = "nosuch.payload"\nvalues = [1.0]\n',
                        ["axis 2 (nosuch.payload)"]),
    "empty axis": ('base = "base.toml"\n' + GOOD_AXIS +
                   '[[axis]]\nkey = "limits.tip_acceleration"\nvalues = []\n',
                   ["axis 2 (limits.tip_acceleration)"]),
    "wrong type": ('base = "base.toml"\n[[axis]]\nkey = "path.samples"\nvalues = [9]\n'
                   '[[axis]]\nkey = "robot.payload"\nvalues = [0.0, "heavy"]\n',
                   ["axis 2 (robot.payload)", "heavy"]),
    "index out of range": ('base = "base.toml"\n' + GOOD_AXIS +
                           '[[axis]]\nkey = "path.points[9][0]"\nvalues = [0.1]\n',
                           ["axis 2 (path.points[9][0])"]),
    "zip unequal": ('base = "base.toml"\nmode = "zip"\n' + GOOD_AXIS +
                    '[[axis]]\nkey = "limits.torque[1][1]"\nvalues = [3.0, 6.0, 10.0]\n',
                    ["zip", "robot.payload", "limits.torque[1][1]"]),
    "missing base": (GOOD_AXIS, ["base"]),
    "base not found": ('base = "nosuch_base.toml"\n' + GOOD_AXIS, ["nosuch_base.toml"]),
}


@pytest.mark.parametrize("name", list(BAD_SWEEPS))
def test_bad_sweep_file_exit_2(name, tmp_path, capsys):
    text, named = BAD_SWEEPS[name]
    sweep_file = write_sweep(tmp_path, text)
    out = tmp_path / "out"
    code = main(["sweep", str(sweep_file), "--out", str(out), "--quiet"])
    _, err = capsys.readouterr()
    assert code == 2, err
    line = error_line(err)
    for word in named:
        assert word in line, (name, line)
    assert not (out / "cases").exists()        # validated before anything ran


def test_bad_sweep_error_names_the_right_axis(tmp_path):
    """With two axes, the message about the bad one does not blame the good one by label."""
    from robopath.exceptions import ConfigError

    sweep_file = write_sweep(tmp_path, 'base = "base.toml"\n' + GOOD_AXIS +
                             '[[axis]]\nkey = "path.points[9][0]"\nvalues = [0.1]\n')
    with pytest.raises(ConfigError) as info:
        load_sweep(sweep_file)
    assert "path.points[9][0]" in info.value.message
    assert "(robot.payload)" not in info.value.message


# ------------------------------------------------------------------------------ 5. range, random
def _payloads(tmp_path: Path, spec: str, name: str) -> list[float]:
    sweep_file = write_sweep(tmp_path, f'base = "base.toml"\n[[axis]]\nkey = "robot.payload"\n'
                             f"{spec}\n", name=name)
    sweep = load_sweep(sweep_file)
    values = list(sweep.axes[0].values)
    # The cases carry the values into the configs.
    assert [c.data["robot"]["payload"] for c in sweep.cases] == values
    assert [tuple(c.values) for c in sweep.cases] == [(v,) for v in values]
    return values


def test_random_axis_is_deterministic(tmp_path):
    spec = "random = {low = 2.0, high = 5.0, count = 6, seed = 7}"
    a = _payloads(tmp_path, spec, "a.toml")
    b = _payloads(tmp_path, spec, "b.toml")
    assert a == b
    assert len(a) == 6 and len(set(a)) == 6
    assert all(2.0 <= v <= 5.0 for v in a)
    c = _payloads(tmp_path, spec.replace("seed = 7", "seed = 8"), "c.toml")
    assert len(c) == 6 and c != a
    # The case ids follow the values: same seed, same ids.
    ids = lambda f: [c.id for c in load_sweep(tmp_path / f).cases]  # noqa: E731
    assert ids("a.toml") == ids("b.toml") != ids("c.toml")


@pytest.mark.parametrize("spec, expected", [
    ("[0.0, 20.0, 10.0]", [0.0, 10.0, 20.0]),          # stop on the step: included
    ("[0.0, 0.3, 0.1]", [0.0, 0.1, 0.2, 0.3]),         # ... even in floating point
    ("[1.0, 2.0, 0.25]", [1.0, 1.25, 1.5, 1.75, 2.0]),
    ("[0.0, 25.0, 10.0]", [0.0, 10.0, 20.0]),          # stop off the step: not included
    ("[5.0, 5.0, 1.0]", [5.0]),
])
def test_range_axis(spec, expected, tmp_path):
    values = _payloads(tmp_path, f"range = {spec}", "r.toml")
    assert len(values) == len(expected)
    for v, e in zip(values, expected):
        assert abs(v - e) <= 1e-12, (values, expected)


def test_grid_and_zip_case_counts(tmp_path):
    axes = ('[[axis]]\nkey = "robot.payload"\nrange = [0.0, 2.0, 1.0]\n'
            '[[axis]]\nkey = "limits.torque[1][1]"\nvalues = [4.0, 5.0, 6.0]\n')
    grid = load_sweep(write_sweep(tmp_path, 'base = "base.toml"\n' + axes, "g.toml"))
    assert [tuple(c.values) for c in grid.cases] == list(itertools.product([0.0, 1.0, 2.0],
                                                                           [4.0, 5.0, 6.0]))
    for c in grid.cases:
        assert c.data["limits"]["torque"][1][1] == c.values[1]
        assert c.data["limits"]["torque"][1][0] == -10      # the rest of the pair untouched
    assert len({c.id for c in grid.cases}) == 9
    zipped = load_sweep(write_sweep(tmp_path, 'base = "base.toml"\nmode = "zip"\n' + axes,
                                    "z.toml"))
    assert [tuple(c.values) for c in zipped.cases] == [(0.0, 4.0), (1.0, 5.0), (2.0, 6.0)]


def test_case_ids_follow_the_urdf_and_scara_dat_contents(tmp_path):
    """Editing the URDF (or SCARA.DAT) in place gives new case ids, so a re-run plans the cases
    again; the same contents keep the ids (and the finished cases)."""
    urdf = tmp_path / "arm.urdf"
    text = URDF.read_text()
    urdf.write_text(text)
    base = write_base(tmp_path)
    base.write_text(base.read_text().replace(URDF.as_posix(), urdf.as_posix()))
    sweep_file = write_sweep(tmp_path, 'base = "base.toml"\n[[axis]]\nkey = "robot.payload"\n'
                             "values = [0.0, 1.0]\n")
    first = load_sweep(sweep_file)
    assert [c.data["robot"]["urdf"] for c in first.cases] == [str(urdf)] * 2
    out = tmp_path / "out"
    report = run_sweep(first, out, jobs=1, quiet=True)
    assert report.ran == 2 and not report.interrupted
    # Rewritten with the same bytes: same ids, nothing to run.
    urdf.write_text(text)
    same = load_sweep(sweep_file)
    assert [c.id for c in same.cases] == [c.id for c in first.cases]
    assert run_sweep(same, out, jobs=1, quiet=True).ran == 0
    # Link 1 twice as heavy: new ids, both cases planned again, with larger torques.
    heavier = text.replace('<mass value="3.38"/>', '<mass value="6.76"/>', 1)
    assert heavier != text
    urdf.write_text(heavier)
    edited = load_sweep(sweep_file)
    assert not {c.id for c in edited.cases} & {c.id for c in first.cases}
    again = run_sweep(edited, out, jobs=1, quiet=True)
    assert again.ran == 2
    torque = lambda c: json.loads((out / "cases" / c.id / "result.json").read_text())[  # noqa
        "constraints"]["torque"]["max"]
    assert torque(edited.cases[0]) != torque(first.cases[0])

    # A SCARA.DAT named by the base config: its contents are in the id too.
    dat = tmp_path / "SCARA.DAT"
    dat_text = (CONFIGS / "SCARA.DAT").read_text()
    dat.write_text(dat_text)
    base.write_text(base.read_text().replace(f'urdf = "{urdf.as_posix()}"',
                                             f'scara_dat = "{dat.as_posix()}"'))
    a = [c.id for c in load_sweep(sweep_file).cases]
    dat.write_text(dat_text + "\n")
    b = [c.id for c in load_sweep(sweep_file).cases]
    assert len(set(a)) == 2 and not set(a) & set(b)


def test_worker_warnings_come_back_to_the_parent_and_are_not_printed_raw(tmp_path, capfd):
    """A warning raised in a spawned worker (a URDF velocity limit of 0, ignored) is raised again
    in robopath's process, where the command line shows it as one 'robopath: warning:' line;
    the workers print nothing themselves."""
    from robopath.exceptions import RobopathWarning

    urdf = tmp_path / "arm.urdf"
    text = URDF.read_text()
    assert text.count('velocity="3.49065850"') == 1
    urdf.write_text(text.replace('velocity="3.49065850"', 'velocity="0"'))
    base = write_base(tmp_path)
    base.write_text(base.read_text().replace(URDF.as_posix(), urdf.as_posix())
                    .replace("[limits]", "[limits]\nfrom_urdf = true"))
    sweep_file = write_sweep(tmp_path, 'base = "base.toml"\n[[axis]]\nkey = "robot.payload"\n'
                             "values = [0.0, 1.0]\n")
    capfd.readouterr()
    with pytest.warns(RobopathWarning) as record:
        code = main(["sweep", str(sweep_file), "--out", str(tmp_path / "out"), "--jobs", "2",
                     "--quiet"])
    out, err = capfd.readouterr()
    assert code == 0, err
    messages = [str(w.message) for w in record if "unusable URDF limits" in str(w.message)]
    assert messages and all(m == f"{urdf}: joint 'joint1' has unusable URDF limits "
                            "(velocity 0.0); treated as absent" for m in messages), messages
    assert "unusable" not in err and "Warning" not in err, err   # nothing printed by a worker


@pytest.mark.parametrize("sig", ["SIGINT"])   # SIGTERM to the pid: measured 0.5-0.65 s too
def test_dask_sweep_stops_within_a_second_quietly(tmp_path, sig):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) once the local Dask
    cluster runs: exit 130 within 1 s (it took 1.8 s, with tracebacks from every worker), the
    one line, no traceback from the workers, no process left, the finished rows kept."""
    import signal

    psutil = pytest.importorskip("psutil")
    pytest.importorskip("distributed")
    write_base(tmp_path)
    sweep_file = write_sweep(tmp_path, 'base = "base.toml"\n[[axis]]\nkey = "robot.payload"\n'
                             "range = [0.0, 50.0, 0.5]\n")
    out = tmp_path / "out"
    from conftest import Running

    run = Running(["sweep", sweep_file, "--engine", "dask", "--jobs", "2", "--out", out,
                   "--quiet"])
    children = []
    try:
        deadline = time.monotonic() + 60
        while not list(out.glob("cases/*/row.json")):   # the cluster is up and planning
            assert run.proc.poll() is None, run.stderr
            assert time.monotonic() < deadline, "no row after 60 s"
            time.sleep(0.05)
        children = psutil.Process(run.proc.pid).children(recursive=True)
        assert len(children) >= 2          # the two workers (and the fork server)
        run.signal(signal.SIGINT if sig == "SIGINT" else signal.SIGTERM,
                   group=sig == "SIGINT")
        code = run.finish()
        err = run.stderr
        assert code == (130 if sig == "SIGINT" else 143), err
        # Within a second of robopath's CPU, and of wall time on an idle machine (measured
        # 0.5-0.65 s; a loaded one stretches the wall time: conftest.STOP_WALL_SECONDS).
        run.assert_stopped_in_time()
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("robopath: "), err
        assert "of 101 cases finished; run the same command again" in lines[0]
        time.sleep(0.3)
        left = [c.pid for c in children if c.is_running() and
                c.status() != psutil.STATUS_ZOMBIE]
        assert not left, f"processes left: {left}"
        finished = len(list(out.glob("cases/*/row.json")))
        assert finished >= 1 and f"{finished} of 101 cases finished" in lines[0]
    finally:
        for c in children:
            if c.is_running():
                c.kill()
        run.kill()


def test_a_robot_key_the_base_robot_lacks_is_a_bad_sweep_file(tmp_path, capsys):
    """robot.locked.joint9 on the SCARA (joints 1-4): exit 2 naming the axis, before any case
    runs (was a sweep of failed cases, exit 0)."""
    sweep_file = write_sweep(tmp_path, """\
base = "base.toml"
[[axis]]
key = "robot.locked.joint9"
values = [0, 10]
""")
    out = tmp_path / "out"
    assert main(["sweep", str(sweep_file), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"robopath: error: {sweep_file}: axis 1 (robot.locked.joint9): the "
                          "case robot.locked.joint9 = 0 does not fit its robot: ")
    assert err.endswith("robot.locked: no movable joint named 'joint9' (movable joints: "
                        "joint1, joint2, joint3, joint4)")
    assert "\n" not in err and not out.exists()


def _closed_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address", ["notanaddress", "udp://127.0.0.1:8786", "tcp://:8786",
                                     "tcp://127.0.0.1", "tcp://127.0.0.1:0",
                                     "tcp://127.0.0.1:70000", "tcp://127.0.0.1:87x"])
def test_a_malformed_address_is_exit_2_at_once(address, study, tmp_path, capsys):
    t0 = time.perf_counter()
    code = main(["sweep", str(study["file"]), "--engine", "dask", "--address", address,
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and time.perf_counter() - t0 < 2.0
    assert err == (f"robopath: error: --address: {address!r}: expected tcp://HOST:PORT (or "
                   "tls://HOST:PORT), e.g. tcp://127.0.0.1:8786")


def test_an_unreachable_or_foreign_address_is_exit_2_within_the_timeout(study, tmp_path):
    """A closed port on 127.0.0.1, and a local server that answers but is no scheduler (it
    sends HTTP): one line each, exit 2, within the connect timeout (10 s; 3 s here, by
    ROBOPATH_CONNECT_TIMEOUT) and a margin."""
    import socket
    import threading

    CONNECT_TIMEOUT = 3.0

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    server.settimeout(0.2)
    stop = threading.Event()
    held = []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            conn.sendall(b"HTTP/1.0 200 OK\r\nContent-Length: 5\r\n\r\nhello" * 4)
            held.append(conn)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        for address, words in ((f"tcp://127.0.0.1:{_closed_port()}", "cannot reach the Dask "
                                "scheduler at"),
                               (f"tcp://127.0.0.1:{server.getsockname()[1]}", "is not a Dask "
                                "scheduler")):
            t0 = time.perf_counter()
            out = subprocess.run([sys.executable, "-m", "robopath", "sweep", str(study["file"]),
                                  "--engine", "dask", "--address", address, "--quiet",
                                  "--out", str(tmp_path / "out")],
                                 capture_output=True, text=True, timeout=120,
                                 env=dict(os.environ, ROBOPATH_CONNECT_TIMEOUT="3"))
            wall = time.perf_counter() - t0
            lines = out.stderr.strip().splitlines()
            assert out.returncode == 2, out.stderr
            assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
            assert lines[0].startswith("robopath: error: --address: ") and words in lines[0]
            assert address in lines[0]
            assert wall < CONNECT_TIMEOUT + 20.0, wall
    finally:
        stop.set()
        thread.join(2)
        server.close()
        for conn in held:
            conn.close()


RACE = '''
import _thread, sys, threading, time
from robopath.executor import open_executor, run_all

def slow(x):
    time.sleep(5)
    return x

if __name__ == "__main__":
    for _ in range(5):
        try:
            with open_executor("local", 2) as ex:
                threading.Timer(0.5, _thread.interrupt_main).start()
                for _ in run_all(slow, [(i,) for i in range(20)], ex):
                    pass
        except KeyboardInterrupt:
            pass
    print("stopped 5 times", file=sys.stderr)
'''


def test_a_stopped_local_pool_prints_no_traceback(tmp_path):
    """Ctrl-C with cases pending: Python 3.11's pool manager raised InvalidStateError on the
    cancelled futures (a traceback on stderr in 2 of 6 stops, measured); it is dropped."""
    script = tmp_path / "race.py"
    script.write_text(RACE)
    out = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                         timeout=300, env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    assert out.stderr.strip().splitlines()[-1] == "stopped 5 times", out.stderr[-2000:]
    assert "Traceback" not in out.stderr and "InvalidStateError" not in out.stderr, out.stderr


def test_the_connect_timeout_variable_is_validated(study, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("ROBOPATH_CONNECT_TIMEOUT", "0.1")
    code = main(["sweep", str(study["file"]), "--engine", "dask", "--address",
                 "tcp://127.0.0.1:8786", "--out", str(tmp_path / "out"), "--quiet"])
    assert code == 2
    assert capsys.readouterr().err.strip() == ("robopath: error: ROBOPATH_CONNECT_TIMEOUT: "
                                               "expected seconds from 0.5 to 600, got '0.1'")


def _start_worker(address: str, folder: Path) -> subprocess.Popen:
    """One Dask worker process, no nanny (so that kill -9 loses it for good), on 127.0.0.1."""
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                             "--no-nanny", "--nthreads", "1", "--host", "127.0.0.1",
                             "--no-dashboard", "--local-directory", str(folder)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))


def test_lost_dask_workers_are_told_and_the_finished_rows_kept(tmp_path, capsys,
                                                               monkeypatch):
    """An external worker killed with -9: one warning, its cases run on the other; the last
    one killed too: the sweep stops ROBOPATH_WORKER_WAIT (1 s) later, exit 4, the rows kept."""
    distributed = pytest.importorskip("distributed")
    import threading

    monkeypatch.setenv("ROBOPATH_WORKER_WAIT", "1")
    out = tmp_path / "out"
    # 30 cases (0.2-0.4 s each): some are left when the second worker goes.
    sweep_file = write_sweep(tmp_path, 'base = "base.toml"\n[[axis]]\nkey = "robot.payload"\n'
                             "range = [0.0, 29.0, 1.0]\n")
    with distributed.LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster:
        workers = [_start_worker(cluster.scheduler_address, tmp_path) for _ in range(2)]
        try:
            with distributed.Client(cluster.scheduler_address) as client:
                client.wait_for_workers(2, timeout=60)
            killed: dict[str, float] = {}

            def killer() -> None:   # worker 1 after the first row, worker 2 after the third
                while len(killed) < 2 and time.monotonic() < deadline:    # and 2 s later
                    rows = len(list((out / "cases").glob("*/row.json"))) \
                        if (out / "cases").is_dir() else 0
                    if rows >= 1 and "first" not in killed:
                        workers[0].kill()
                        killed["first"] = time.monotonic()
                    elif rows >= 3 and "first" in killed and \
                            time.monotonic() - killed["first"] > 2.0:   # the watch saw one go
                        workers[1].kill()
                        killed["second"] = time.monotonic()
                    time.sleep(0.01)

            deadline = time.monotonic() + 120
            thread = threading.Thread(target=killer, daemon=True)
            thread.start()
            with pytest.warns(RobopathWarning) as caught:
                code = main(["sweep", str(sweep_file), "--engine", "dask", "--address",
                             cluster.scheduler_address, "--out", str(out), "--quiet"])
            stopped = time.monotonic()
            thread.join(5)
        finally:
            for w in workers:
                w.kill()
                w.wait(10)
    err = capsys.readouterr().err
    assert set(killed) == {"first", "second"}, err
    assert code == 4, err
    left = [str(w.message) for w in caught if "left the cluster" in str(w.message)]
    assert len(left) >= 1 and left[0].endswith(f"left the cluster at "
                                               f"{cluster.scheduler_address}; its cases run "
                                               "again on the 1 other"), left
    last = err.strip().splitlines()[-1]
    finished = len(case_rows(out))
    assert 3 <= finished < 30, err
    assert last == (f"robopath: the Dask cluster at {cluster.scheduler_address} has had no "
                    f"worker for 1 s (ROBOPATH_WORKER_WAIT): {finished} of 30 cases finished; "
                    "run the same command again to finish the rest"), err
    # Noticed within the stated time: the wait, plus the watch's interval, plus slack.
    assert stopped - killed["second"] < 1 + 1 + 4, stopped - killed["second"]
    _, rows = read_csv(out / "sweep.csv")
    assert len(rows) == finished


def test_a_case_that_kills_its_worker_is_a_row_not_a_hang(tmp_path):
    """Dask's KilledWorker (the case died with its worker as often as Dask allows: here once)
    becomes that case's result through ``on_lost``; without ``on_lost`` a WorkerLostError.
    Two external workers without nannies (none restarted while the cluster closes)."""
    distributed = pytest.importorskip("distributed")
    import dask

    from robopath.exceptions import WorkerLostError
    from robopath.executor import open_executor, run_all

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            distributed.LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address=None,
                                     processes=True) as cluster:
        workers = [_start_worker(cluster.scheduler_address, tmp_path) for _ in range(2)]
        try:
            with distributed.Client(cluster.scheduler_address) as client:
                client.wait_for_workers(2, timeout=60)
            with open_executor("dask", address=cluster.scheduler_address) as executor:
                got = list(run_all(os._exit, [(3,)], executor,
                                   on_lost=lambda i, why: (i, why)))
                assert got == [(0, (0, "its worker process died each time it ran (a crash or "
                                       "out of memory in this case; Dask's "
                                       "distributed.scheduler.allowed-failures)"))]
                with pytest.raises(WorkerLostError, match="its worker process died"):
                    list(run_all(os._exit, [(4,)], executor))
        finally:
            for w in workers:
                w.kill()
                w.wait(10)

def test_a_large_sweep_checks_each_axis_value_and_leaves_combinations_to_their_case(
        tmp_path, monkeypatch):
    """Above CHECK_EVERY_CASE (lowered to 3 here) each axis value is validated once, with the
    other axes at their first values; a combination that only fails jointly (a lower torque
    above the upper one) loads, and its case's row is the config's error."""
    from robopath import sweep as sweep_module
    from robopath.sweep import run_case

    monkeypatch.setattr(sweep_module, "CHECK_EVERY_CASE", 3)
    text = ('base = "base.toml"\n[[axis]]\nkey = "limits.torque[1][0]"\nvalues = [-10.0, 5.0]\n'
            '[[axis]]\nkey = "limits.torque[1][1]"\nvalues = [10.0, 3.0]\n')
    sweep = load_sweep(write_sweep(tmp_path, text))
    assert [c.values for c in sweep.cases] == [(-10.0, 10.0), (-10.0, 3.0), (5.0, 10.0),
                                               (5.0, 3.0)]
    assert sweep.cases[3].data["limits"]["torque"][1] == [5.0, 3.0]
    assert sweep.cases[0].data["limits"]["torque"][1] == [-10.0, 10.0]   # no shared lists
    # The same file with every case checked: the joint failure is a bad sweep file.
    monkeypatch.setattr(sweep_module, "CHECK_EVERY_CASE", 1000)
    with pytest.raises(ConfigErrorType, match=r"the case limits.torque\[1\]\[0\] = 5.0, "
                                              r"limits.torque\[1\]\[1\] = 3.0 is not a valid"):
        load_sweep(tmp_path / "sweep.toml")
    row = run_case(sweep.cases[3].data, str(sweep.base))
    assert row["feasible"] is False and "lower 5 must be below upper 3" in row["error"], row
    # A single bad value is still a bad sweep file before any case runs.
    monkeypatch.setattr(sweep_module, "CHECK_EVERY_CASE", 3)
    (tmp_path / "sweep.toml").write_text(text.replace("[10.0, 3.0]", "[10.0, 3.0, \"x\"]"))
    with pytest.raises(ConfigErrorType, match=r"axis 2 \(limits.torque\[1\]\[1\]\)"):
        load_sweep(tmp_path / "sweep.toml")


def test_a_lost_dask_scheduler_is_told_and_the_finished_rows_kept(study, tmp_path, capsys):
    """An external scheduler killed with -9 after the first row: exit 4 with one line, the
    finished rows kept (Dask's client cancels the pending futures; no traceback, no log)."""
    pytest.importorskip("distributed")
    import socket
    import threading

    with socket.socket() as s:           # a free port on loopback for the scheduler
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                                  "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = None
    out = tmp_path / "out"
    try:
        import distributed

        with distributed.Client(address, timeout=60) as client:
            worker = _start_worker(address, tmp_path)
            client.wait_for_workers(1, timeout=60)
        killed: list[float] = []

        def killer() -> None:
            deadline = time.monotonic() + 120
            while not killed and time.monotonic() < deadline:
                if (out / "cases").is_dir() and any((out / "cases").glob("*/row.json")):
                    scheduler.kill()
                    killed.append(time.monotonic())
                time.sleep(0.01)

        thread = threading.Thread(target=killer, daemon=True)
        thread.start()
        code = main(["sweep", str(study["file"]), "--engine", "dask", "--address", address,
                     "--out", str(out), "--quiet"])
        stopped = time.monotonic()
        thread.join(5)
    finally:
        for proc in (scheduler, worker):
            if proc is not None:
                proc.kill()
                proc.wait(10)
    err = capsys.readouterr().err
    assert killed, err
    assert code == 4, err
    finished = len(case_rows(out))
    assert 1 <= finished < 9, err
    assert "Traceback" not in err and "distributed" not in err.replace(address, ""), err
    assert err.strip().splitlines()[-1] == (
        f"robopath: the Dask scheduler at {address} was lost (the client cancelled the cases "
        f"still to run): {finished} of 9 cases finished; run the same command again to finish "
        "the rest"), err
    assert stopped - killed[0] < 10.0
    _, rows = read_csv(out / "sweep.csv")
    assert len(rows) == finished


def test_axes_carry_their_units_in_the_plots(study, local_run, monkeypatch, tmp_path):
    """The heatmap's axes: robot.payload [kg], limits.torque[1][1] [N m]; a velocity limit of
    a prismatic joint reads m/s, a control point m or (joint paths) the joint's unit."""
    from robopath.output import sweep_plots
    from robopath.sweep import Axis

    sweep = load_sweep(study["file"])
    rows_by_id = case_rows(local_run["out"])
    rows = [rows_by_id[c.id] for c in sweep.cases]
    seen = []
    monkeypatch.setattr(sweep_plots, "save_png", lambda fig, path, dpi: seen.append(
        (path.name, fig.axes[0].get_xlabel(), fig.axes[0].get_ylabel())) or path)
    sweep_plots.plot_sweep(sweep, rows, local_run["out"])
    assert ("sweep.png", "robot.payload [kg]", "limits.torque[1][1] [N m]") in seen, seen
    assert Axis("limits.velocity[1][0]", (1.0,), 0).axis_label(["deg", "m"]) == \
        "limits.velocity[1][0] [m/s]"
    assert Axis("limits.jerk[0][1]", (1.0,), 0).axis_label(["deg", "m"]) == \
        "limits.jerk[0][1] [deg/s^3]"
    assert Axis("path.points[2][1]", (1.0,), 0).axis_label() == "path.points[2][1] [m]"
    assert Axis("path.points[2][1]", (1.0,), 0).axis_label(["deg", "m"], True) == \
        "path.points[2][1] [m]"
    assert Axis("path.points[2][0]", (1.0,), 0).axis_label(["deg", "m"], True) == \
        "path.points[2][0] [deg]"
    assert Axis("path.samples", (9,), 0).axis_label() == "path.samples"
    assert Axis("obstacles[0].rpy[2]", (1.0,), 0).axis_label() == "obstacles[0].rpy[2] [deg]"
    assert Axis("limits.tip_acceleration", (1.0,), 0).axis_label() == \
        "limits.tip_acceleration [m/s^2]"
