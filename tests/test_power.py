"""The joint power family (``limits.power`` [W], tau . qdot per joint), end to end.

The proof of issue #19's "a new family is one module": ``robopath/constraints/power.py`` is the
only source file its commit added. Every check computes the power itself, from Pinocchio's RNEA
on the URDF (loaded here, independently of robopath's model) and the sampled trajectory.
"""

from __future__ import annotations

import csv
import io
import json

import numpy as np
import pinocchio as pin
import pytest

from conftest import CONFIGS, URDF, rows_jacobian_fd, run
import robopath.output  # noqa: F401  (registers the result summary renderer)
from robopath.config import load_config
from robopath.constraints import family
from robopath.optimize.programme import SparseTiming
from robopath.planner import build_problem, plan

#: The unlimited SLSQP optimum of Example 1 (Bezier), README and docs/thesis_comparison.md.
FREE_T = 5.8549


def rnea_power(spline, n: int = 20001) -> tuple[np.ndarray, np.ndarray]:
    """tau_j * qdot_j of joints 1 and 2 on a dense time grid, by Pinocchio's RNEA on the full
    SCARA model (joints 3 and 4 locked at 0, as the config leaves them)."""
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    t = np.linspace(0.0, spline.duration, n)
    q, v, a = spline(t), spline(t, 1), spline(t, 2)
    out = np.empty((n, 2))
    for k in range(n):
        qf, vf, af = (np.concatenate([x[k], np.zeros(model.nq - 2)]) for x in (q, v, a))
        tau = pin.rnea(model, data, qf, vf, af)
        out[k] = tau[:2] * v[k]
    return t, out


@pytest.fixture(scope="module")
def free():
    cfg = load_config(CONFIGS / "example1_bezier.toml")
    result = plan(build_problem(cfg), method="slsqp")
    _, power = rnea_power(result.spline)
    return result, np.abs(power).max(axis=0)


@pytest.fixture(scope="module")
def limited(free):
    _, peak = free
    cfg = load_config(CONFIGS / "example1_bezier.toml")
    cfg.limits.power = [(-p / 2, p / 2) for p in peak]
    return cfg, peak / 2


@pytest.mark.parametrize("method", ["slsqp", "ipopt"])
def test_power_limit_binds_and_holds(limited, free, method):
    cfg, limit = limited
    assert free[0].total_time == pytest.approx(FREE_T, abs=1e-4)
    result = plan(build_problem(cfg), method=method)
    assert result.feasible                                   # the independent re-check
    assert result.total_time > FREE_T + 0.5                  # 6.716 s: the limit costs time
    _, power = rnea_power(result.spline)
    peak = np.abs(power).max(axis=0)
    assert np.all(peak <= limit * (1 + 1e-6))                 # held, densely, by RNEA
    assert peak.max() / limit[np.argmax(peak / limit)] >= 0.99   # and it binds
    assert any(b.startswith("power ") for b in result.binding(tolerance=5e-3))
    # The result's own extremes agree with the independent computation.
    v = result.evaluation.values["power"]
    np.testing.assert_allclose(np.maximum(v.max, -v.min), peak, rtol=1e-4)


def test_slsqp_and_ipopt_reach_the_same_optimum(limited):
    cfg, _ = limited
    t_slsqp = plan(build_problem(cfg), method="slsqp").total_time
    t_ipopt = plan(build_problem(cfg), method="ipopt").total_time
    assert t_ipopt == pytest.approx(t_slsqp, rel=1e-6)


def test_power_in_json_csv_table_and_units(limited, tmp_path):
    cfg, limit = limited
    result = plan(build_problem(cfg), method="slsqp")
    d = json.loads(result.to_json())
    entry = d["constraints"]["power"]
    np.testing.assert_allclose(entry["upper"], limit, rtol=1e-9)
    np.testing.assert_allclose(entry["lower"], -limit, rtol=1e-9)
    assert d["units"]["power"] == "W"
    problem = build_problem(cfg)
    rows = list(csv.DictReader(io.StringIO(result.to_csv(robot=problem.robot))))
    t = np.array([float(r["time_s"]) for r in rows])
    sp = result.spline
    tau = problem.robot.torques(sp(t), sp(t, 1), sp(t, 2))
    expected = tau * sp(t, 1)
    for j, name in enumerate(("joint1", "joint2")):
        col = np.array([float(r[f"{name}_power_W"]) for r in rows])
        np.testing.assert_allclose(col, expected[:, j], rtol=1e-6, atol=1e-8)   # 9 digits
    text = io.StringIO()
    result.show(file=text)
    lines = [ln for ln in text.getvalue().splitlines() if ln.startswith("power joint")]
    assert [ln.split()[:3] for ln in lines] == [["power", "joint1", "[W]"],
                                                ["power", "joint2", "[W]"]]
    assert float(lines[0].split()[-1]) == pytest.approx(limit[0], abs=1e-3)


def test_power_rows_have_exact_derivatives(limited):
    """The programme's power rows against central differences of the rows themselves."""
    cfg, _ = limited
    problem = build_problem(cfg)
    nlp = SparseTiming(problem.evaluator())
    x = nlp.point(np.full(problem.n_intervals, 0.8))
    rows = np.concatenate([b["rows"] for b in nlp.blocks
                           if b.get("family") is not None and b["family"].name == "power"])
    assert len(rows) > 0
    J, fd = rows_jacobian_fd(nlp, x, rows)
    assert np.max(np.abs(J - fd)) < 1e-5 * max(1.0, np.abs(fd).max())
    # SCARA: the identified 2R closed form (verified against RNEA), times q-dot.
    assert nlp.derivative_notes["power"].endswith("(times q-dot: the product rule)")
    # The Lagrangian's Hessian on the power rows: differences of the exact Jacobian.
    lam = np.zeros(nlp.ng)
    lam[rows] = np.random.default_rng(1).normal(size=len(rows))
    vals = nlp.hessian(x, lam)
    from scipy import sparse

    upper = sparse.csc_matrix((vals, (nlp.hess_rows, nlp.hess_cols)),
                              shape=(nlp.nx, nlp.nx)).toarray()
    H = upper + np.triu(upper, 1).T
    Hfd = np.zeros((nlp.nx, nlp.nx))
    for i in range(nlp.nx):
        step = 1e-5 * max(1.0, abs(x[i]))
        up, down = x.copy(), x.copy()
        up[i] += step
        down[i] -= step
        Hfd[:, i] = (nlp.jacobian(up).T @ lam - nlp.jacobian(down).T @ lam) / (2 * step)
    assert np.max(np.abs(H - Hfd)) < 1e-3 * max(1.0, np.abs(Hfd).max())


def test_power_figure_and_check_command(limited, tmp_path, capsys):
    cfg, _ = limited
    text = (CONFIGS / "example1_bezier.toml").read_text()
    limit = [list(p) for p in cfg.limits.power]
    text = text.replace('urdf = "../urdf/scara.urdf"', f'urdf = "{URDF.as_posix()}"')
    text = text.replace("[limits]", f"[limits]\npower = {json.dumps(limit)}")
    text = text.replace('method = "hooke-jeeves"', 'method = "slsqp"')
    config = tmp_path / "power.toml"
    config.write_text(text)
    code, out, err = run(capsys, "plan", str(config), "--out", str(tmp_path / "out"))
    assert code == 0, err
    assert "power joint1 [W]" in out
    assert (tmp_path / "out" / "joint_power.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((tmp_path / "out" / "result.json").read_text())
    # check: the same intervals hold; 5 % shorter ones break the power limit (exit 3).
    intervals = ",".join(repr(h) for h in data["intervals"])
    assert run(capsys, "check", str(config), "--intervals", intervals)[0] == 0
    short = ",".join(repr(0.95 * h) for h in data["intervals"])
    code, out, err = run(capsys, "check", str(config), "--intervals", short)
    assert code == 3 and "power of joint" in out + err


@pytest.mark.parametrize("value, message", [
    ([[0.1, 0.5], [-1, 1]], "must allow zero"),
    ([[-1, 1]], "2 joints are planned"),
    ([[1, -1], [-1, 1]], "lower 1 must be below upper -1"),
])
def test_bad_power_limits_are_refused(tmp_path, capsys, value, message):
    text = (CONFIGS / "example1_bezier.toml").read_text()
    text = text.replace('urdf = "../urdf/scara.urdf"', f'urdf = "{URDF.as_posix()}"')
    text = text.replace("[limits]", f"[limits]\npower = {json.dumps(value)}")
    config = tmp_path / "bad.toml"
    config.write_text(text)
    code, out, err = run(capsys, "plan", str(config))
    assert code == 2 and message in err and "limits.power" in err


def test_power_is_a_declared_family():
    fam = family("power")
    assert fam.unit("deg") == fam.unit("m") == "W"
    assert fam.sampled and fam.per_joint and fam.toppra is None and fam.time_power == 3


def test_power_sweep(tmp_path, limited):
    from robopath.sweep import load_sweep, run_sweep

    cfg, limit = limited
    text = (CONFIGS / "example1_bezier.toml").read_text()
    text = text.replace('urdf = "../urdf/scara.urdf"', f'urdf = "{URDF.as_posix()}"')
    text = text.replace("[limits]", "[limits]\npower = "
                        f"{json.dumps([[-float(x), float(x)] for x in limit])}")
    text = text.replace('method = "hooke-jeeves"', 'method = "slsqp"')
    (tmp_path / "base.toml").write_text(text)
    (tmp_path / "sweep.toml").write_text(
        'base = "base.toml"\n\n[[axis]]\nkey = "limits.power[0][1]"\n'
        f"values = [{float(limit[0])!r}, {float(2 * limit[0])!r}]\n")
    report = run_sweep(load_sweep(tmp_path / "sweep.toml"), tmp_path / "out", jobs=1, quiet=True)
    rows = report.rows
    assert [r["feasible"] for r in rows] == [True, True]
    assert rows[1]["total_time"] < rows[0]["total_time"]      # a looser upper limit: faster
