"""Planners' paths at peer speed (#23): long paths, a 6-joint arm, TOPP-RA beside, the reference.

Run: .venv/bin/python benchmarks/bench_scale.py [--quick] [--reference]

Prints, in one run, each a whole plan (``build_problem`` + ``plan``, its independent re-check
included) after one warm-up plan:

1. Example 1 (the thesis's Bezier path, Table 4 limits: jerk, torque and tip acceleration) at
   65 ... 2049 knots with IPOPT: wall time, IPOPT iterations (of each solve), T, the last
   solve's programme (variables, rows kept of all, Jacobian + Hessian nonzeros: the KKT
   system's) and its time per iteration; TOPP-RA on the designed curve's
   dense IK at as many grid points, without the jerk and tip limits (it has neither), its time
   and T, and the ratios;
2. ur5 (example-robot-data) on a 1000-waypoint closed curve in joint space written here, with
   the URDF's velocity and torque limits and stated acceleration and jerk limits, read from a
   CSV by ``path.points_file``; TOPP-RA on the same waypoints without the jerk limit;
3. with ``--reference``: ``robopath reference`` on Example 1 (4 significant digits), its T and
   error beside the plans' T.

This machine's two cores are shared: absolute times wander by tens of per cent; compare
within one run.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does

import numpy as np  # noqa: E402

from robopath.config import load_config  # noqa: E402
from robopath.data import config_path  # noqa: E402
from robopath.optimize import ipopt  # noqa: E402
from robopath.planner import build_problem, plan  # noqa: E402

UR5_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
              "wrist_2_joint", "wrist_3_joint"]


class SolveLog:
    """Records each IPOPT solve's programme size, iterations and time."""

    def __init__(self) -> None:
        self.solves: list[dict] = []
        self._solve = ipopt.solve

    def __enter__(self):
        def solve(nlp, x0, *args, **kwargs):
            t0 = time.perf_counter()
            res = self._solve(nlp, x0, *args, **kwargs)
            self.solves.append(dict(nx=nlp.nx, ng=nlp.ng, nnz=nlp.nnz + nlp.hess_nnz,
                                    iterations=res["iterations"],
                                    seconds=time.perf_counter() - t0,
                                    screened=getattr(nlp, "screened_out", 0)))
            return res

        ipopt.solve = solve
        return self

    def __exit__(self, *exc) -> None:
        ipopt.solve = self._solve


def timed_plan(cfg):
    with SolveLog() as log:
        t0 = time.perf_counter()
        problem = build_problem(cfg)
        result = plan(problem, method="ipopt")
        seconds = time.perf_counter() - t0
    return seconds, result, problem, log.solves


def toppra_on(qs: np.ndarray, ss: np.ndarray, problem):
    """TOPP-RA on joint waypoints ``qs`` at parameters ``ss`` with the problem's velocity,
    acceleration (and torque) limits: (T, seconds)."""
    from bench_long_paths import toppra_run   # this folder is the script's

    T, seconds, _ = toppra_run(problem, ss, qs)
    return T, seconds


def example1(n: int):
    cfg = load_config(config_path("example1_bezier.toml"))
    cfg.path.samples = n
    return cfg


def ur5_files(folder: Path, n: int = 1000) -> Path:
    """A smooth closed curve in joint space (each joint a sum of two harmonics about a
    posture), its waypoints in a CSV, and the config that reads it."""
    t = np.linspace(0.0, 2 * np.pi, n)
    base = np.array([0.0, -90.0, 90.0, -90.0, -90.0, 0.0])
    amp = np.array([40.0, 20.0, 30.0, 25.0, 20.0, 45.0])
    q = base + amp * np.stack([np.sin(t + k) * np.sin(t / 2) for k in range(6)], axis=1) \
        + 0.3 * amp * np.stack([np.sin(2 * t + k) * np.sin(t / 2) for k in range(6)], axis=1)
    csv = folder / "ur5_waypoints.csv"
    csv.write_text(",".join(UR5_JOINTS) + "\n" +
                   "\n".join(",".join(f"{v:.10g}" for v in row) for row in q) + "\n")
    joints = ", ".join(f'"{j}"' for j in UR5_JOINTS)
    cfg = folder / "ur5.toml"
    cfg.write_text(f"""title = "ur5, {n} waypoints"
[robot]
urdf = "erd:ur5"
joints = [{joints}]
[path]
curve = "joints"
points_file = "{csv.name}"
[limits]
from_urdf = true
acceleration = {[[-400, 400]] * 6}
jerk = {[[-4000, 4000]] * 6}
""")
    return cfg


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="up to 513 knots")
    parser.add_argument("--reference", action="store_true", help="robopath reference too")
    args = parser.parse_args()
    counts = [65, 129, 257, 513] + ([] if args.quick else [1025, 2049])
    timed_plan(example1(9))
    print("1. Example 1 Bezier, Table 4 limits, IPOPT: whole plan; the last solve's programme; "
          "TOPP-RA without jerk/tip limits on the curve's dense IK at as many grid points")
    print(f"{'knots':>6} {'plan [s]':>9} {'iters':>9} {'T [s]':>9} {'vars':>6} {'rows kept':>13} "
          f"{'KKT nnz':>8} {'ms/iter':>8} | {'TOPP-RA [s]':>11} {'T [s]':>8} "
          f"{'time x':>7} {'T x':>6}")
    for n in counts:
        seconds, res, problem, solves = timed_plan(example1(n))
        last = solves[-1]
        its = "+".join(str(s["iterations"]) for s in solves)
        s0, s1 = problem.curve.path_interval
        ss = np.linspace(s0, s1, n)
        qs = problem.robot.inverse_kinematics(problem.curve(ss), elbow=problem.config.robot.elbow)
        T_tp, dt_tp = toppra_on(qs, ss, problem)
        kept = f"{last['ng']}/{last['ng'] + last['screened']}"
        print(f"{n:>6} {seconds:9.3f} {its:>9} {res.total_time:9.5f} {last['nx']:>6} "
              f"{kept:>13} {last['nnz']:>8} "
              f"{1e3 * last['seconds'] / max(last['iterations'], 1):8.2f} | {dt_tp:11.3f} "
              f"{T_tp:8.5f} {seconds / dt_tp:7.1f} {res.total_time / T_tp:6.3f}"
              + ("" if res.feasible else " INFEASIBLE"), flush=True)

    print("\n2. ur5, 1000 waypoints of a closed joint-space curve (path.points_file), URDF "
          "velocity and torque limits, acceleration 400 deg/s^2, jerk 4000 deg/s^3")
    with tempfile.TemporaryDirectory() as tmp:
        cfg = load_config(ur5_files(Path(tmp)))
        seconds, res, problem, solves = timed_plan(cfg)
        its = "+".join(str(s["iterations"]) for s in solves)
        ss = np.linspace(0.0, 1.0, len(problem.joint_knots))
        T_tp, dt_tp = toppra_on(problem.joint_knots, ss, problem)
    print(f"   robopath (jerk + torque): {seconds:.2f} s, T = {res.total_time:.4f} s, "
          f"IPOPT iterations {its}, feasible {res.feasible}")
    print(f"   TOPP-RA (no jerk), same waypoints: {dt_tp:.3f} s, T = {T_tp:.4f} s")
    print(f"   time ratio {seconds / dt_tp:.1f}x, T ratio {res.total_time / T_tp:.3f}")

    if args.reference:
        from robopath.reference import reference, reference_text

        print("\n3. robopath reference on Example 1 (4 significant digits)")
        ref = reference(example1(9))
        print("   " + reference_text(ref).replace("\n", "\n   "))
    return None


if __name__ == "__main__":
    sys.exit(main())
