"""``robopath reference``: the least time along the designed curve (#23 item 4).

Independent references, computed here:

1. the collocation's Jacobian against central differences of its own rows;
2. ``q(u)`` and its derivatives against the planner's exact IK at other parameters (values)
   and central differences of that IK (first and second derivatives);
3. a coarse estimate's motion rebuilt here from its nodes (the constant-jerk polynomial in
   time, the exact IK along it, time derivatives by differences on a fine grid): it follows
   the curve, starts and ends at rest, and holds every limit at the nodes;
4. the estimate against TOPP-RA's jerk-free T on the same curve (below it: fewer limits) and
   robopath's plans on 65 ... 1025 knots (above it and falling towards it, within 0.5 % at
   1025; the plans' spline cuts no corner here);
5. the command line: the estimate, its JSON, ``plan --reference`` and the refusals (exit 2).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import CONFIGS, URDF, one_message, rows_jacobian_fd, run
from robopath.config import load_config
from robopath.planner import build_problem, plan
from robopath.reference import CollocationProgramme, JointPath, extrapolate, reference

EXAMPLE1 = CONFIGS / "example1_bezier.toml"


def example1_text() -> str:
    """Example 1's config with its URDF's absolute path (to be written elsewhere)."""
    return EXAMPLE1.read_text().replace('urdf = "../urdf/scara.urdf"', f'urdf = "{URDF}"')


@pytest.fixture(scope="module")
def path():
    return JointPath(load_config(EXAMPLE1))


@pytest.fixture(scope="module")
def coarse():
    """Three grids (32, 64, 128 intervals): seconds, not the 4 digits of the benchmark."""
    return reference(load_config(EXAMPLE1), rel_tol=1e-9, first_nodes=32, max_nodes=128)


def test_collocation_jacobian_is_its_rows_derivative(path):
    prog = CollocationProgramme(path, 12)
    rng = np.random.default_rng(2)
    x = prog.start(7.0) + 0.01 * rng.standard_normal(prog.nx)
    x[prog.iu] = np.clip(x[prog.iu], path.s0, path.s1)
    jac, fd = rows_jacobian_fd(prog, x, np.arange(prog.ng))
    assert np.count_nonzero(jac) > 10 * prog.nx           # every row kind is in it
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6)


def test_joint_path_is_the_planners_ik(path):
    problem = path.problem
    curve = build_problem(load_config(EXAMPLE1)).curve
    u = np.linspace(path.s0 + 0.013, path.s1 - 0.017, 37)
    exact = problem.robot.inverse_kinematics(curve(u), elbow=problem.config.robot.elbow)
    np.testing.assert_allclose(path(u), exact, atol=1e-10)
    h = 1e-4
    ik = [problem.robot.inverse_kinematics(curve(u + d), elbow=problem.config.robot.elbow)
          for d in (-h, 0.0, h)]
    np.testing.assert_allclose(path(u, 1), (ik[2] - ik[0]) / (2 * h), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(path(u, 2), (ik[2] - 2 * ik[1] + ik[0]) / h ** 2, rtol=1e-4,
                               atol=1e-4)


def test_the_estimates_motion_follows_the_curve_within_the_limits(path, coarse):
    assert [lv.nodes for lv in coarse.levels] == [32, 64, 128]
    Ts = [lv.T for lv in coarse.levels]
    assert Ts[0] > Ts[1] > Ts[2]                       # finer grids, more freedom
    T_ext, p = extrapolate(Ts)
    assert coarse.T == T_ext < Ts[-1] and 0.5 < p < 2
    # Rebuild the finest grid's motion from scratch.
    prog = CollocationProgramme(path, 128)
    from robopath.optimize.ipopt import solve
    from robopath.reference import COLLOCATION_OPTIONS

    x0 = CollocationProgramme(path, 64)
    res = solve(prog, x0.refined(_solution(path, 64)), max_iterations=3000,
                options=COLLOCATION_OPTIONS)
    T, u, w, a, j = prog.unpack(res["x"])
    assert T == pytest.approx(Ts[-1], rel=1e-7)
    assert u[0] == path.s0 and u[-1] == path.s1 and w[0] == 0 and w[-1] == 0
    # The constant-jerk polynomial between the nodes, sampled 20 times per interval.
    dt = T / 128
    tau = np.linspace(0, dt, 21)[:-1]
    uu = (u[:-1, None] + w[:-1, None] * tau + a[:-1, None] * tau ** 2 / 2
          + j[:, None] * tau ** 3 / 6).reshape(-1)
    uu = np.concatenate([uu, [u[-1]]])
    problem = path.problem
    curve = build_problem(load_config(EXAMPLE1)).curve
    q = problem.robot.inverse_kinematics(curve(np.clip(uu, path.s0, path.s1)),
                                         elbow=problem.config.robot.elbow)
    step = dt / 20
    qd = np.gradient(q, step, axis=0)
    qdd = np.gradient(qd, step, axis=0)
    lim = problem.limits
    nodes = np.arange(0, len(uu), 20)
    for name, value in (("velocity", qd), ("acceleration", qdd)):
        lo, up = lim.bounds_arrays(name, 2)
        inner = nodes[1:-1]
        assert np.all(value[inner] <= up * (1 + 2e-3)) and np.all(value[inner] >= lo * (1 + 2e-3))
    # The joint positions follow the designed curve: FK of the motion is on it.
    tip = problem.robot.forward_kinematics(q)
    np.testing.assert_allclose(tip, curve(np.clip(uu, path.s0, path.s1)), atol=1e-9)


def _solution(path, nodes):
    """IPOPT's optimum on ``nodes`` intervals from the rest-to-rest blend (cached)."""
    from robopath.optimize.ipopt import solve
    from robopath.reference import COLLOCATION_OPTIONS

    prog = CollocationProgramme(path, nodes)
    res = solve(prog, prog.start(6.0), max_iterations=3000, options=COLLOCATION_OPTIONS)
    assert res["status"] == "Solve_Succeeded"
    return res["x"]


def test_toppra_without_jerk_is_below_and_plans_approach_from_above(coarse):
    toppra = pytest.importorskip("toppra")
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    toppra.setup_logging("WARNING")
    problem = build_problem(load_config(EXAMPLE1))
    s0, s1 = problem.curve.path_interval
    ss = np.linspace(s0, s1, 2001)
    qs = problem.robot.inverse_kinematics(problem.curve(ss), elbow=problem.config.robot.elbow)
    lim = problem.limits

    def pairs(name):
        lo, up = lim.bounds_arrays(name, 2)
        return np.stack([lo, up], axis=1)

    cons = [constraint.JointVelocityConstraint(pairs("velocity")),
            constraint.JointAccelerationConstraint(pairs("acceleration"))]
    instance = algo.TOPPRA(cons, toppra.SplineInterpolator(ss, qs), parametrizer="ParametrizeConstAccel")
    traj = instance.compute_trajectory(0, 0)
    assert traj is not None
    assert traj.duration < coarse.T
    # robopath's plans: above the estimate, falling towards it, within 0.5 % at 1025 knots.
    times = []
    for n in (65, 257, 1025):
        cfg = load_config(EXAMPLE1)
        cfg.path.samples = n
        times.append(plan(build_problem(cfg), method="ipopt").total_time)
    assert times[0] > times[1] > times[2] > coarse.T - coarse.error
    assert times[2] < 1.005 * coarse.T


def test_cli_reference_and_its_json(tmp_path, capsys):
    out = tmp_path / "ref.json"
    code, text, err = run(capsys, "reference", EXAMPLE1, "--rel-tol", "0.02", "--json", out)
    assert code == 0, err
    data = json.loads(out.read_text())
    assert data["converged"] is True and data["error"] <= 0.02 * data["T"]
    assert [lv["nodes"] for lv in data["levels"]] == [64, 128]
    assert f"T = {data['T']:.5f} s" in text and "converged" in text
    assert data["T"] == data["levels"][-1]["T"]      # two grids: no extrapolation yet


def test_plan_with_reference(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text(example1_text())
    out = tmp_path / "r.json"
    from robopath import reference as module

    original = module.reference
    module.reference = lambda config, rel_tol=5e-5: original(config, rel_tol=0.02)
    try:
        code, text, err = run(capsys, "plan", cfg, "--reference", "--json", out)
    finally:
        module.reference = original
    assert code == 0, err
    data = json.loads(out.read_text())
    ref = data["reference"]
    assert ref["ratio"] == pytest.approx(data["total_time"] / ref["T"], rel=1e-12)
    assert "reference along the designed curve: T = " in text
    from robopath.output.rebuild import load_result

    assert load_result(out)["reference"] == ref
    data["reference"]["ratio"] = 2.0
    out.write_text(json.dumps(data))
    code, _, err = run(capsys, "plot", out, "--out", tmp_path / "figs")
    assert code == 2 and "reference" in one_message(err)


def test_extrapolation_of_a_known_series():
    """T_N = 5 + 3 N^-1.3 on N = 64, 128, 256: the limit and the order come back."""
    Ts = [5 + 3 * n ** -1.3 for n in (64, 128, 256)]
    T, p = extrapolate(Ts)
    assert T == pytest.approx(5.0, abs=1e-12) and p == pytest.approx(1.3, abs=1e-12)
    assert extrapolate(Ts[:2]) == (Ts[1], None)
    # Differences that grow, change sign or barely shrink (p < 0.5): no extrapolation.
    assert extrapolate([5.0, 5.1, 5.3]) == (5.3, None)
    assert extrapolate([5.0, 4.9, 5.0]) == (5.0, None)
    assert extrapolate([5.0, 4.9, 4.81]) == (4.81, None)


@pytest.mark.parametrize("curve, extra, needle", [
    ("parabolic", "", "a parabolic curve is continuous in 1 derivative(s) only"),
    ("knots", "", "a knots curve is continuous in 0 derivative(s) only"),
    ("bspline", "order = 3\n", "a bspline curve is continuous in 1 derivative(s) only"),
])
def test_reference_refuses_curves_it_cannot_follow(tmp_path, capsys, curve, extra, needle):
    cfg = tmp_path / "c.toml"
    text = example1_text().replace('curve = "bezier"', f'curve = "{curve}"\n{extra}')
    if curve == "knots":
        text = "\n".join(line for line in text.splitlines() if not line.startswith("samples"))
    cfg.write_text(text)
    code, _, err = run(capsys, "reference", cfg)
    assert code == 2
    assert needle in one_message(err)


def test_reference_refuses_a_joint_path(tmp_path, capsys):
    cfg = tmp_path / "j.toml"
    cfg.write_text('[robot]\nurdf = "erd:ur5"\n[path]\ncurve = "joints"\n'
                   'points = [[0, -90, 90, 0, 90, 0], [20, -80, 80, 10, 80, 10]]\n'
                   '[limits]\nfrom_urdf = true\n')
    assert build_problem(load_config(cfg)).n_intervals == 1      # a valid config
    code, _, err = run(capsys, "reference", cfg)
    assert code == 2
    line = one_message(err)
    assert "path.curve: a joint path has no designed curve to follow" in line


def test_one_grid_is_no_estimate():
    with pytest.raises(Exception) as info:
        reference(load_config(EXAMPLE1), first_nodes=32, max_nodes=32)
    assert "converged on one grid only" in str(info.value)


def test_plan_reference_refuses_before_planning(tmp_path, capsys, monkeypatch):
    cfg = tmp_path / "c.toml"
    cfg.write_text(example1_text().replace('curve = "bezier"', 'curve = "parabolic"'))
    import robopath.planner as planner

    def no_plan(*args, **kwargs):
        raise AssertionError("planned before the reference refused")

    monkeypatch.setattr(planner, "plan", no_plan)
    out = tmp_path / "r.json"
    code, _, err = run(capsys, "plan", cfg, "--reference", "--json", out)
    assert code == 2 and "continuous in 1 derivative(s) only" in one_message(err)
    assert not out.exists()


@pytest.mark.parametrize("sig, code", [("SIGINT", 130), ("SIGTERM", 143)])
def test_reference_shows_its_grids_and_stops_at_a_signal(tmp_path, sig, code):
    """On a pipe the estimate says which grid it solves; a signal during a grid ends it with
    the signal's exit code within a second of CPU, one line besides the progress lines, no
    JSON written."""
    import signal as signals

    from conftest import Running

    out = tmp_path / "ref.json"
    run = Running(["reference", EXAMPLE1, "--json", out], cwd=tmp_path)
    try:
        line = run.wait_for(r"robopath: reference: grid 2, 128 intervals, T_N = 5\.8259")
        run.signal(getattr(signals, sig), group=sig == "SIGINT")
        assert run.finish() == code
    finally:
        run.kill()
    run.assert_stopped_in_time()
    assert "ipopt" in line
    others = [ln for ln in run.err_lines if not ln.startswith("robopath: reference: ")]
    assert len(others) == 1 and "Traceback" not in run.stderr, run.stderr
    assert not out.exists()
