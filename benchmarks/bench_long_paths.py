"""Long, precise paths: the sparse optimiser (IPOPT), ``auto``, SLSQP and TOPP-RA, in one run.

Run: .venv/bin/python benchmarks/bench_long_paths.py [--quick] [--slsqp-up-to N] [--thesis]

Prints, on the thesis's Example 1 Bezier path (limits of Table 4):

1. wall time and T of ``auto``, ``ipopt`` and ``slsqp`` at 9 ... 257 knots (SLSQP only up to
   ``--slsqp-up-to`` knots: it needs 22 s at 65 and minutes beyond), each a full ``plan`` with
   its independent re-check;
2. ``path.max_deviation = 1e-4`` (0.1 mm): knots chosen, T, the deviation, the time;
3. with the jerk and tip-acceleration limits removed (TOPP-RA has neither), our T at 65 knots
   against TOPP-RA's on a 1000-point grid of the designed curve's dense IK (velocity,
   acceleration and torque limits), both timed here, TOPP-RA's converged T (its two
   discretisation schemes bracket it; each extrapolated from 4000 and 8000 points), and
   TOPP-RA's peak jerk (its trajectory sampled at 1 kHz) against the jerk limit;
4. with ``--thesis``: ``ipopt`` and ``auto`` against ``slsqp`` on the 27 runs of the
   reproduction (T ratio).

This machine's two cores are shared: absolute times wander by tens of per cent; compare
within one run.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does

import numpy as np  # noqa: E402

from robopath.config import load_config  # noqa: E402
from robopath.data import config_path  # noqa: E402
from robopath.planner import build_problem, plan  # noqa: E402


def config(samples: int | None = None, **limits):
    cfg = load_config(config_path("example1_bezier.toml"))
    if samples is not None:
        cfg.path.samples = samples
    for key, value in limits.items():
        setattr(cfg.limits, key, value)
    return cfg


def timed(cfg, method: str, repeats: int = 1):
    """A whole plan (the problem built too): the median wall time of ``repeats`` runs [s] and
    the result."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        res = plan(build_problem(cfg), method=method)
        times.append(time.perf_counter() - t0)
    return float(np.median(times)), res


def toppra_time(problem, grid: int = 1000, scheme: int = 1):
    """TOPP-RA on the designed curve's dense IK with the problem's velocity, acceleration and
    torque limits: (T, seconds, peak jerk per joint [rad/s^3]). ``scheme``: TOPP-RA's
    discretisation, 1 interpolation (its default), 0 collocation."""
    curve, robot = problem.curve, problem.robot
    s0, s1 = curve.path_interval
    ss = np.linspace(s0, s1, grid + 1)
    qs = robot.inverse_kinematics(curve(ss), elbow=problem.config.robot.elbow)
    T, seconds, traj = toppra_run(problem, ss, qs, scheme)
    tt = np.linspace(0, traj.duration, int(traj.duration * 1000) + 1)
    acc = traj(tt, 2)
    jerk = np.abs(np.diff(acc, axis=0) / np.diff(tt)[:, None]).max(axis=0)
    return float(traj.duration), seconds, jerk


def toppra_run(problem, ss: np.ndarray, qs: np.ndarray, scheme: int = 1):
    """TOPP-RA on joint waypoints ``qs`` at path parameters ``ss`` with the problem's velocity,
    acceleration and (where limited) torque limits: (T [s], its time [s], its trajectory)."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    ta.setup_logging("WARNING")
    robot, lim = problem.robot, problem.limits

    def pairs(name):
        lo, up = lim.bounds_arrays(name, robot.n_joints)
        return np.stack([lo, up], axis=1)

    t0 = time.perf_counter()
    path = ta.SplineInterpolator(ss, qs)
    cons = [constraint.JointVelocityConstraint(pairs("velocity")),
            constraint.JointAccelerationConstraint(pairs("acceleration"),
                                                   discretization_scheme=scheme)]
    if np.any(np.isfinite(pairs("torque"))):
        cons.append(constraint.JointTorqueConstraint(
            lambda q, qd, qdd: robot.torques(q, qd, qdd), pairs("torque"),
            np.zeros(robot.n_joints), discretization_scheme=scheme))
    inst = algo.TOPPRA(cons, path, gridpoints=ss, parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0, 0)
    return float(traj.duration), time.perf_counter() - t0, traj


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="up to 65 knots")
    parser.add_argument("--slsqp-up-to", type=int, default=33,
                        help="largest knot count SLSQP is timed at (default 33)")
    parser.add_argument("--thesis", action="store_true", help="the 27 thesis runs too")
    args = parser.parse_args()
    counts = [9, 17, 33, 65] + ([] if args.quick else [129, 257])

    # One plan first: the imports and first calls (CasADi's, SciPy's) are not the plan's cost.
    timed(config(9), "auto")
    timed(config(17), "ipopt")
    print("1. Example 1 Bezier, Table 4 limits: wall time of a whole plan [s] (the median of 3; "
          "the process warmed up by one plan) and T [s]")
    print(f"{'knots':>6} {'auto':>18} {'ipopt':>18} {'slsqp':>18}")
    for n in counts:
        row = []
        for method in ("auto", "ipopt", "slsqp"):
            if method == "slsqp" and n > args.slsqp_up_to:
                row.append(f"{'-':>18}")
                continue
            dt, res = timed(config(n), method, repeats=3 if method != "slsqp" or n <= 17 else 1)
            ran = res.optimizer.method if method == "auto" else ""
            ok = "" if res.feasible else " INFEASIBLE"
            row.append(f"{dt:6.2f} s {res.total_time:8.5f}{ok}" + (f" {ran}" if ran else ""))
        print(f"{n:>6} " + " ".join(f"{c:>18}" for c in row), flush=True)

    print("\n2. path.max_deviation = 1e-4 m (0.1 mm), method auto")
    cfg = config()
    cfg.path.max_deviation = 1e-4
    dt, res = timed(cfg, "auto", repeats=3)
    print(f"   {len(res.intervals) + 1} knots, T = {res.total_time:.5f} s, deviation "
          f"{res.path_deviation.max * 1e3:.4f} mm (rms {res.path_deviation.rms * 1e3:.4f} mm), "
          f"{dt:.2f} s; feasible {res.feasible}")
    print(f"   {res.notes[-1]}")

    print("\n3. Jerk and tip-acceleration limits removed: ours (65 knots) against TOPP-RA")
    cfg = config(65, jerk=None, tip_acceleration=None)
    dt, res = timed(cfg, "auto", repeats=3)
    res_problem = build_problem(config(65))
    runs = [toppra_time(res_problem) for _ in range(3)]     # its median time, as for ours
    T_tp, jerk = runs[0][0], runs[0][2]
    dt_tp = float(np.median([r[1] for r in runs]))
    print(f"   robopath auto: T = {res.total_time:.5f} s in {dt:.2f} s ({res.optimizer.method})")
    print(f"   TOPP-RA (1000 grid points): T = {T_tp:.5f} s in {dt_tp:.3f} s")
    print(f"   T ratio {res.total_time / T_tp:.5f} ({(res.total_time / T_tp - 1) * 100:+.3f} %), "
          f"time ratio {dt / dt_tp:.1f}x")
    # TOPP-RA's converged T: its interpolation scheme converges from above as the grid is
    # refined, its collocation scheme from below; each extrapolated (Richardson, first order in
    # the grid step) from 4000 and 8000 points.
    limits = []
    for scheme, name in ((1, "interpolation"), (0, "collocation")):
        T4, _, _ = toppra_time(res_problem, 4000, scheme)
        T8, _, _ = toppra_time(res_problem, 8000, scheme)
        limits.append(2 * T8 - T4)
        print(f"   TOPP-RA {name}: 4000 points {T4:.5f} s, 8000 points {T8:.5f} s, "
              f"extrapolated {2 * T8 - T4:.5f} s")
    converged = float(np.mean(limits))
    print(f"   TOPP-RA converged T = {converged:.5f} s (the two schemes agree to "
          f"{abs(limits[0] - limits[1]) / converged * 100:.3f} %): ours "
          f"{(res.total_time / converged - 1) * 100:+.3f} %")
    jl = res_problem.limits.bounds_arrays("jerk", 2)[1]
    print(f"   TOPP-RA's peak jerk {np.degrees(jerk).round(0).tolist()} deg/s^3 against the "
          f"limit {np.degrees(jl).round(0).tolist()} ({(jerk / jl).round(0).tolist()} x)")

    if args.thesis:
        from robopath.reproduce import CASES, _problem

        print("\n4. The 27 thesis runs: T(method) / T(slsqp)")
        worst = {"ipopt": 0.0, "auto": 0.0}
        for case in CASES:
            if case.method != "slsqp":
                continue
            pb = _problem(case.example, case.curve)
            ref = plan(pb, method="slsqp", initial=list(case.initial))
            for m in worst:
                r = plan(pb, method=m, initial=list(case.initial))
                ratio = r.total_time / ref.total_time
                worst[m] = max(worst[m], ratio)
                print(f"   {case.key:45s} {m:6s} {ratio:.6f} feasible {r.feasible}")
        print(f"   worst ratio: ipopt {worst['ipopt']:.6f}, auto {worst['auto']:.6f}")


if __name__ == "__main__":
    main()
