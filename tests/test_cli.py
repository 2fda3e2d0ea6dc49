"""The command line through ``main(argv)``: exit codes, messages, files (../shared/contract.md)."""

from __future__ import annotations

import json
import shutil
import os
import stat
from pathlib import Path

import numpy as np
import pytest


from conftest import CONFIGS, URDF, make_config, one_message, run
from thesis_data import EX1_POINTS, T6

BEZIER = str(CONFIGS / "example1_bezier.toml")
T6_BEZIER = ",".join(str(h) for h in T6["bezier"])


def write_toml(tmp_path: Path, text: str, name: str = "c.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def toml_from_dict(data: dict) -> str:
    """A tiny TOML writer for the tests' configs (tables of scalars and nested lists)."""
    def val(v):
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f"{k} = {val(x)}" for k, x in v.items()) + " }"
        return repr(float(v)) if isinstance(v, float) else str(v)

    lines = []
    for section, table in data.items():
        lines.append(f"[{section}]")
        lines += [f"{k} = {val(v)}" for k, v in table.items()]
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- success paths
def test_version_and_help(capsys):
    code, out, _ = run(capsys, "--version")
    assert code == 0 and out.startswith("robopath ")
    code, out, _ = run(capsys, "--help")
    assert code == 0
    for command in ("plan", "check", "reproduce", "plot", "animate"):
        assert command in out


def test_plan_writes_json_csv_and_plots(capsys, tmp_path):
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, "plan", BEZIER, "--optimizer", "slsqp", "--out", out_dir,
                         "--json", tmp_path / "r.json")
    assert code == 0, err
    assert "feasible" in out
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["feasible"] is True and data["optimizer"]["method"] == "slsqp"
    assert data["total_time"] < 6.105  # the thesis's Table 5 from 7 s
    assert json.loads((out_dir / "result.json").read_text())["intervals"] == data["intervals"]
    csv = (out_dir / "trajectory.csv").read_text().splitlines()
    assert csv[0].startswith("time_s,joint1_position_deg,joint2_position_deg")
    assert "tip_acceleration_m_s2" in csv[0]
    assert len(csv) == 1 + 8 * 49 + 1  # 50 samples per interval, knots not repeated
    assert (out_dir / "joint_accelerations.png").stat().st_size > 1000
    assert not list(out_dir.glob(".*.tmp"))  # no half-written files left


def test_plan_overrides_initial_and_curve(capsys, tmp_path):
    code, _, err = run(capsys, "plan", BEZIER, "--curve", "bspline", "--optimizer", "slsqp",
                       "--initial", "3", "--json", tmp_path / "r.json", "--quiet")
    assert code == 0, err
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["curve"] == "bspline"
    assert data["optimizer"]["initial"] == [3.0] * 8


def test_check_thesis_optimum_and_violations(capsys, tmp_path):
    # Table 6's Bezier optimum holds every limit on the exact knots, with joint 2's acceleration
    # on its limit (70 deg/s^2): the thesis's active constraint.
    code, out, err = run(capsys, "check", BEZIER, "--intervals", T6_BEZIER,
                         "--json", tmp_path / "c.json")
    assert code == 0, err
    data = json.loads((tmp_path / "c.json").read_text())
    assert "optimizer" not in data and data["feasible"] is True
    acc = data["constraints"]["acceleration"]
    assert max(acc["max"][1], -acc["min"][1]) == pytest.approx(70.0, rel=0.01)
    faster = ",".join(str(h * 0.97) for h in T6["bezier"])
    code, out, err = run(capsys, "check", BEZIER, "--intervals", faster)
    assert code == 3
    assert "acceleration of joint2" in err and "upper limit 70" in err


def test_scara_dat_gives_the_same_result_as_the_toml(capsys, tmp_path):
    code, _, err = run(capsys, "check", BEZIER, "--intervals", "2,2,2,2,2,2,2,2",
                       "--json", tmp_path / "toml.json")
    assert code == 0, err
    code, _, err = run(capsys, "check", BEZIER, "--intervals", "2,2,2,2,2,2,2,2",
                       "--scara-dat", CONFIGS / "SCARA.DAT", "--json", tmp_path / "dat.json")
    assert code == 0, err
    a = json.loads((tmp_path / "toml.json").read_text())
    b = json.loads((tmp_path / "dat.json").read_text())
    np.testing.assert_allclose(a["joint_knots_deg"], b["joint_knots_deg"], atol=1e-12)
    for name, c in a["constraints"].items():
        for key, values in c.items():
            assert b["constraints"][name][key] == pytest.approx(values, abs=1e-9), (name, key)


# ----------------------------------------------------------------------------- bad input
def test_missing_config(capsys, tmp_path):
    code, _, err = run(capsys, "plan", tmp_path / "nope.toml")
    assert code == 2
    assert "config file not found" in one_message(err) and "nope.toml" in err


def test_toml_syntax_error_names_line(capsys, tmp_path):
    path = write_toml(tmp_path, "[robot]\nurdf = \"x.urdf\"\n[path\ncurve = 1\n")
    code, _, err = run(capsys, "plan", path)
    assert code == 2
    msg = one_message(err)
    assert "TOML syntax error" in msg and "line 3" in msg and str(path) in msg


def test_unknown_key_suggests_nearest(capsys, tmp_path):
    data = make_config(EX1_POINTS, curve="bezier")
    data["limits"]["acceleraton"] = data["limits"].pop("acceleration")
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2
    msg = one_message(err)
    assert "limits.acceleraton" in msg and "did you mean 'acceleration'" in msg


@pytest.mark.parametrize("field,value,expected", [
    ("velocity", [[-200, 200]], "limits.velocity"),                       # one joint only
    ("velocity", [[200, -200], [-150, 150]], "lower 200 must be below upper -200"),
    ("jerk", [[0, 60], [-60, 60]], "a jerk limit must allow zero (lower < 0 < upper)"),
    ("velocity", [[-200, 0], [-150, 150]], "velocity limit must allow zero"),
    ("acceleration", [[-90, 90], [-70, "fast"]], "expected a number"),
    ("torque", [[-20, 20, 5], [-10, 10]], "expected [lower, upper] for joint 1"),
    ("tip_acceleration", -1.0, "must be > 0"),
])
def test_bad_limits(capsys, tmp_path, field, value, expected):
    data = make_config(EX1_POINTS, curve="bezier")
    data["limits"][field] = value
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2
    msg = one_message(err)
    assert f"limits.{field}" in msg and expected in msg


def test_non_finite_value(capsys, tmp_path):
    text = toml_from_dict(make_config(EX1_POINTS, curve="bezier")).replace(
        "tip_acceleration = 19.62", "tip_acceleration = nan")
    code, _, err = run(capsys, "plan", write_toml(tmp_path, text))
    assert code == 2 and "must be finite" in one_message(err)


@pytest.mark.parametrize("initial,expected", [
    ("1,2,3", "3 intervals given, but the path has 9 knots, so 8 intervals are needed"),
    ("1,1,1,1,-1,1,1,1", "every interval must be a finite number > 0"),
    ("abc", "'abc' is not a number"),
])
def test_bad_initial_intervals(capsys, initial, expected):
    code, _, err = run(capsys, "plan", BEZIER, "--initial", initial)
    assert code == 2
    msg = one_message(err)
    assert "--initial" in msg and expected in msg


def test_bad_initial_in_config(capsys, tmp_path):
    data = make_config(EX1_POINTS, curve="bezier")
    data["optimizer"] = {"initial": [1.0, 2.0]}
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2 and "optimizer.initial: 2 intervals given" in one_message(err)


def test_unreachable_knot_names_the_knot(capsys, tmp_path):
    data = make_config([(-0.8, 0.5), (0.3, 0.4), (1.2, 0.3), (0.8, 0.55)], curve="knots")
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2
    msg = one_message(err)
    assert "knot 3 at (1.2000, 0.3000) m is out of reach" in msg


def test_singular_knot(capsys, tmp_path):
    data = make_config([(-0.8, 0.5), (1.0, 0.0), (0.8, 0.55)], curve="knots")
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2
    assert "knot 2" in one_message(err) and "singular" in err


def test_missing_urdf_and_unknown_joint(capsys, tmp_path):
    data = make_config(EX1_POINTS, curve="bezier")
    data["robot"]["urdf"] = str(tmp_path / "missing.urdf")
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2 and "URDF file not found" in one_message(err) and "missing.urdf" in err
    data = make_config(EX1_POINTS, curve="bezier", joints=["joint1", "elbow"])
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2
    msg = one_message(err)
    assert "no joint named 'elbow'" in msg and str(URDF) in msg


def test_bad_curve_fields(capsys, tmp_path):
    data = make_config(EX1_POINTS, curve="bspline")
    data["path"]["order"] = 9
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2 and "path.order" in one_message(err) and "9" in err
    data = make_config(EX1_POINTS, curve="spiral")
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2 and "path.curve" in one_message(err) and "spiral" in err
    data = make_config(EX1_POINTS, curve="bezier", samples=1)
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)))
    assert code == 2 and "path.samples" in one_message(err)


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_unwritable_output_folder(capsys, tmp_path):  # pragma: no cover - CI runs as root
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    code, _, err = run(capsys, "plan", BEZIER, "--out", locked / "x")
    assert code == 2 and "cannot write" in one_message(err)


def test_output_folder_that_is_a_file(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    code, _, err = run(capsys, "plan", BEZIER, "--out", blocker / "sub")
    assert code == 2
    assert "cannot write" in one_message(err) and str(blocker) in err


def test_infeasible_plan_exits_3_and_lists_violations(capsys, tmp_path):
    # The SCARA in a vertical plane: holding it at knot 1 takes 23.6 N m of joint 1, beyond
    # its 20 N m (clamped ends: not provable from the knots, so the plan runs). SLSQP asked
    # for by name finds no feasible start (no uniform time scale helps against gravity).
    data = make_config(EX1_POINTS, curve="bezier")
    data["robot"]["gravity"] = [0, -9.81, 0]
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)),
                       "--optimizer", "slsqp", "--json", tmp_path / "r.json")
    assert code == 3
    assert "torque of joint1" in err and "upper limit 20 N m" in err
    assert json.loads((tmp_path / "r.json").read_text())["feasible"] is False


def test_knots_outside_the_position_limits_are_exit_2_before_any_plan(capsys, tmp_path):
    data = make_config(EX1_POINTS, curve="bezier")
    data["limits"]["position"] = [[-240, 100], [-270, 270]]
    code, _, err = run(capsys, "plan", write_toml(tmp_path, toml_from_dict(data)),
                       "--optimizer", "slsqp", "--json", tmp_path / "r.json")
    assert code == 2
    assert ": knot 1: joint joint1 at 128.6" in err and "position limit [-240, 100] deg" in err
    assert not (tmp_path / "r.json").exists()


def test_debug_shows_traceback(capsys, tmp_path):
    code, _, err = run(capsys, "plan", tmp_path / "nope.toml", "--debug")
    assert code == 2 and "Traceback" in err


def test_plot_and_animate_reject_bad_result_files(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    code, _, err = run(capsys, "plot", bad)
    assert code == 2 and "not a readable result JSON" in one_message(err)
    other = tmp_path / "other.json"
    other.write_text('{"a": 1}')
    code, _, err = run(capsys, "animate", other)
    assert code == 2 and "key 'intervals' is missing" in one_message(err)


def test_usage_error_exit_code(capsys):
    code, _, err = run(capsys, "check", BEZIER)  # --intervals is required
    assert code == 2 and "--intervals" in err


@pytest.mark.parametrize("edit,message", [
    (lambda d: d.update(intervals="abc"), "intervals: expected a list of knot intervals"),
    (lambda d: d.update(intervals=[1, 2]), "joint_knots_deg: 9 knots for 2 intervals"),
    (lambda d: d.update(joint_knots_deg=[[1, 2]]), "joint_knots_deg: 1 knots for 8 intervals"),
    (lambda d: d.update(intervals=[1, 1, 1, 1, -1, 1, 1, 1]), "every one > 0 s"),
    (lambda d: d.update(cartesian_knots=[[0, "x"]] * 9), "cartesian_knots: expected"),
])
def test_plot_and_animate_reject_edited_results(capsys, tmp_path, edit, message):
    code, _, err = run(capsys, "check", BEZIER, "--intervals", "2,2,2,2,2,2,2,2",
                       "--json", tmp_path / "r.json")
    assert code == 0, err
    data = json.loads((tmp_path / "r.json").read_text())
    edit(data)
    (tmp_path / "r.json").write_text(json.dumps(data))
    for command in ("plot", "animate"):
        code, _, err = run(capsys, command, tmp_path / "r.json", *(
            ["--out", tmp_path / "p"] if command == "plot" else ["--html", tmp_path / "a.html"]))
        assert code == 2
        assert message in one_message(err)
    assert not (tmp_path / "p").exists() and not (tmp_path / "a.html").exists()


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_output_folder_that_cannot_be_created_even_by_root(capsys, tmp_path):
    """/proc refuses new folders to every user, root included (CI runs as root)."""
    code, _, err = run(capsys, "plan", BEZIER, "--optimizer", "slsqp", "--out",
                       "/proc/robopath-test-out", "--json", tmp_path / "r.json")
    assert code == 2
    msg = one_message(err)
    assert "cannot write /proc/robopath-test-out" in msg
    assert not (tmp_path / "r.json").exists()


def test_result_of_a_scara_dat_with_any_name_can_be_plotted(capsys, tmp_path):
    params = tmp_path / "scara_params.txt"
    params.write_text((CONFIGS / "SCARA.DAT").read_text())
    code, _, err = run(capsys, "check", BEZIER, "--intervals", "2,2,2,2,2,2,2,2",
                       "--scara-dat", params, "--json", tmp_path / "r.json")
    assert code == 0, err
    assert json.loads((tmp_path / "r.json").read_text())["robot"]["scara_dat"] is True
    code, out, err = run(capsys, "plot", tmp_path / "r.json", "--out", tmp_path / "png")
    assert code == 0, err
    assert (tmp_path / "png" / "joint_torques.png").is_file()


# ------------------------------------------------------------------------------ file writing
def _local_config(tmp_path: Path) -> tuple[Path, Path]:
    """Example 1 (SLSQP) in tmp_path with its own copy of the SCARA URDF: (config, URDF)."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(URDF.read_text())
    text = (CONFIGS / "example1_bezier.toml").read_text()
    text = text.replace('urdf = "../urdf/scara.urdf"', f'urdf = "{urdf.as_posix()}"')
    text = text.replace('method = "hooke-jeeves"', 'method = "slsqp"')
    assert str(urdf) in text and 'method = "slsqp"' in text
    return write_toml(tmp_path, text), urdf


def test_animate_refuses_to_overwrite_the_urdf_its_result_names(capsys, tmp_path):
    cfg, urdf = _local_config(tmp_path)
    code, _, err = run(capsys, "check", cfg, "--intervals", "2", "--json", tmp_path / "r.json")
    assert code == 0, err
    assert json.loads((tmp_path / "r.json").read_text())["robot"]["urdf"] == str(urdf)
    before = urdf.read_bytes()
    code, _, err = run(capsys, "animate", tmp_path / "r.json", "--html", urdf)
    assert code == 2
    msg = one_message(err)
    assert f"cannot write {urdf}: it is an input of this run" in msg
    assert urdf.read_bytes() == before


@pytest.mark.parametrize("blocker,kind", [("result.json", "folder"), ("trajectory.csv", "fifo"),
                                          ("overview.png", "folder"), ("path.png", "fifo")])
def test_plan_out_checks_every_file_before_writing_any(capsys, tmp_path, blocker, kind):
    """A folder or FIFO at any output name in --out: exit 2 before the plan, nothing written
    (overview.png is written last; result.json first)."""
    out = tmp_path / "out"
    out.mkdir()
    target = out / blocker
    if kind == "folder":
        target.mkdir()
    else:
        os.mkfifo(target)
    code, _, err = run(capsys, "plan", BEZIER, "--optimizer", "slsqp", "--out", out,
                       "--json", tmp_path / "r.json")
    assert code == 2
    msg = one_message(err)
    assert f"cannot write {target}: it is " + ("a folder" if kind == "folder" else
                                                "not a regular file") in msg
    assert [p.name for p in out.iterdir()] == [blocker]
    assert not (tmp_path / "r.json").exists()


def test_plot_out_checks_every_figure_before_writing_any(capsys, tmp_path):
    code, _, err = run(capsys, "check", BEZIER, "--intervals", "2", "--json", tmp_path / "r.json")
    assert code == 0, err
    out = tmp_path / "png"
    (out / "overview.png").mkdir(parents=True)
    code, _, err = run(capsys, "plot", tmp_path / "r.json", "--out", out)
    assert code == 2
    assert f"cannot write {out / 'overview.png'}: it is a folder" in one_message(err)
    assert [p.name for p in out.iterdir()] == ["overview.png"]


@pytest.mark.parametrize("which", ["config", "urdf"])
def test_a_hard_link_to_an_input_is_refused_like_the_input(capsys, tmp_path, which):
    cfg, urdf = _local_config(tmp_path)
    source = cfg if which == "config" else urdf
    link = tmp_path / "link.json"
    os.link(source, link)
    before = source.read_bytes()
    code, _, err = run(capsys, "check", cfg, "--intervals", "2", "--json", link)
    assert code == 2
    msg = one_message(err)
    assert f"cannot write {link}: it is an input of this run" in msg
    assert f"the same file as {source}" in msg
    assert source.read_bytes() == before and link.read_bytes() == before


def test_a_replaced_file_keeps_its_permissions_and_a_new_one_gets_the_umask(capsys, tmp_path):
    old = tmp_path / "old.json"
    old.write_text("{}")
    os.chmod(old, 0o600)
    new = tmp_path / "new.json"
    umask = os.umask(0o022)
    try:
        for target in (old, new):
            code, _, err = run(capsys, "check", BEZIER, "--intervals", "2", "--json", target)
            assert code == 0, err
    finally:
        os.umask(umask)
    assert json.loads(old.read_text())["intervals"] == [2.0] * 8
    assert stat.S_IMODE(os.stat(old).st_mode) == 0o600
    assert stat.S_IMODE(os.stat(new).st_mode) == 0o644  # 0666 less the umask 022


def test_reproduce_json_dash_writes_the_summary_to_stdout(capsys, tmp_path, monkeypatch):
    """reproduce --json - : the summary JSON on stdout (the tables on stderr), no file '-'."""
    import robopath.reproduce as rep

    cases = [c for c in rep.CASES if c.example == 1 and c.curve == "bezier" and
             c.method == "slsqp"][:2]
    assert len(cases) == 2
    monkeypatch.setattr(rep, "CASES", cases)
    monkeypatch.setattr(rep.Report, "text", lambda self: "TABLES")
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "reproduce", "--json", "-", "--jobs", "1")
    assert code == 0, err
    data = json.loads(out)
    assert [c["method"] for c in data["cases"]] == ["slsqp", "slsqp"]
    assert [c["start"] for c in data["cases"]] == [c.start for c in cases]
    assert all(c["feasible"] for c in data["cases"])
    assert "TABLES" in err and "TABLES" not in out
    assert not (tmp_path / "-").exists()


BUNDLED = sorted(p.name for p in (Path(__file__).resolve().parent.parent / "configs")
                 .glob("*.toml") if p.name != "study.toml")     # study.toml: a sweep file


@pytest.mark.parametrize("method", ["hooke-jeeves", "slsqp"])
@pytest.mark.parametrize("name", BUNDLED)
def test_printed_intervals_paste_back_into_check(capsys, tmp_path, name, method):
    """The intervals plan prints, pasted into ``check --intervals``, check the very trajectory
    planned: feasible (exit 0) for every bundled config and both optimisers; so does
    ``check --intervals-from`` the plan's result JSON."""
    root = Path(__file__).resolve().parent.parent
    text = (root / "configs" / name).read_text(encoding="utf-8")
    if method == "hooke-jeeves":
        # A pattern search of 2000 evaluations (its full runs take 3-6 s each): its printed
        # best point is what is pasted back, however long it searched.
        assert "\n[optimizer]\n" in text
        text = text.replace("\n[optimizer]\n", "\n[optimizer]\nmax_evaluations = 2000\n")
    (tmp_path / "configs").mkdir()
    shutil.copytree(root / "urdf", tmp_path / "urdf")
    if (root / "configs" / "SCARA.DAT").exists():
        shutil.copy(root / "configs" / "SCARA.DAT", tmp_path / "configs")
    cfg = tmp_path / "configs" / name
    cfg.write_text(text, encoding="utf-8")
    result = tmp_path / "r.json"
    code, out, err = run(capsys, "plan", cfg, "--optimizer", method, "--json", result)
    assert code == 0, err
    line = next(ln for ln in out.splitlines() if ln.startswith("intervals [s]: "))
    printed = line.split(": ", 1)[1]
    assert " " not in printed                              # one shell word
    planned = json.loads(result.read_text())["intervals"]
    assert [float(x) for x in printed.split(",")] == planned   # every digit
    code, out, err = run(capsys, "check", cfg, "--intervals", printed, "--quiet")
    assert code == 0, err
    code, out, err = run(capsys, "check", cfg, "--intervals-from", result)
    assert code == 0, err
    assert "feasible" in out.splitlines()[0] and "INFEASIBLE" not in out


def test_intervals_from_refuses_another_configs_result(capsys, tmp_path):
    root = Path(__file__).resolve().parent.parent / "configs"
    result = tmp_path / "r.json"
    assert run(capsys, "check", root / "example1_bezier.toml", "--intervals", "1",
               "--json", result, "--quiet")[0] == 3
    code, out, err = run(capsys, "check", root / "example2_bezier.toml", "--intervals-from",
                         result)
    assert code == 2
    line = one_message(err)
    assert "--intervals-from" in line and "other knots" in line and str(result) in line
    code, out, err = run(capsys, "check", root / "example1_bezier.toml", "--intervals-from",
                         tmp_path / "missing.json")
    assert code == 2 and "missing.json" in one_message(err)
    code, out, err = run(capsys, "check", root / "example1_bezier.toml", "--intervals", "1",
                         "--intervals-from", result)
    assert code == 2 and "not allowed with" in err
    # A config whose knots are chosen while planning: the refusal says so (not "other knots")
    text = (root / "example1_bezier.toml").read_text().replace(
        'urdf = "../urdf/scara.urdf"', f'urdf = "{URDF.as_posix()}"').replace(
        "[path]", "[path]\nmax_deviation = 0.001")
    chosen = tmp_path / "chosen.toml"
    chosen.write_text(text)
    code, out, err = run(capsys, "check", chosen, "--intervals-from", result)
    line = one_message(err)
    assert code == 2 and "path.max_deviation" in line and "other knots" not in line


def test_reproduce_out_writes_a_browsable_report(capsys, tmp_path, monkeypatch):
    """reproduce --out: every case's JSON, CSV and overview figure (not the nine: --figures
    all asks for them), summary.json, tables.txt and index.html, whose tables and case rows
    hold the run's numbers and link every case's files; the path is printed."""
    import robopath.reproduce as rep

    cases = [c for c in rep.CASES if c.example == 1 and c.curve == "bezier" and
             c.method == "slsqp"][:2]
    monkeypatch.setattr(rep, "CASES", cases)
    # the thesis's tables need every case: one small table stands in for them here
    monkeypatch.setattr(rep.Report, "tables", lambda self: [
        ("Totals", ["case", "T [s]"], [[k, f"{r['total_time']:.3f}"]
                                       for k, r in self.results.items()])])
    out = tmp_path / "rep"
    code, stdout, err = run(capsys, "reproduce", "--out", out, "--jobs", "1")
    assert code == 0, err
    assert f"report: {out / 'index.html'}" in stdout
    page = (out / "index.html").read_text(encoding="utf-8")
    for c in cases:
        folder = out / c.key
        names = sorted(p.name for p in folder.iterdir())
        assert names == ["overview.png", "result.json", "trajectory.csv"], names
        total = json.loads((folder / "result.json").read_text())["total_time"]
        assert f"<td>{total:.3f}</td>" in page                       # table and case row
        assert f"<td>{c.thesis_total:.3f}</td>" in page
        assert f"<td>{total - c.thesis_total:+.3f}</td>" in page
        for name in names:
            assert f'href="{c.key}/{name}"' in page
        assert f'<img src="{c.key}/overview.png"' in page
        assert (folder / "overview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert {p.name for p in out.iterdir()} == {c.key for c in cases} | {
        "summary.json", "tables.txt", "index.html"}
    # --figures all: the nine; none: no figure
    code, stdout, err = run(capsys, "reproduce", "--out", tmp_path / "all", "--jobs", "1",
                            "--figures", "all", "--quiet")
    assert code == 0, err
    assert len(list((tmp_path / "all" / cases[0].key).glob("*.png"))) == 9
    code, stdout, err = run(capsys, "reproduce", "--out", tmp_path / "none", "--jobs", "1",
                            "--figures", "none", "--quiet")
    assert code == 0 and not list((tmp_path / "none").glob("*/*.png"))
