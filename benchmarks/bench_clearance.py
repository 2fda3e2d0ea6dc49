"""Cost of the clearance check: one certified minimum over a timed trajectory, at 9 and 65 knots.

Run: .venv/bin/python benchmarks/bench_clearance.py
Example 1's Bezier path on the thesis's SCARA (6 collision geometries) with one box obstacle
next to the path; the trajectory is the SLSQP optimum without obstacles. Prints the median wall
time of ``certified_min`` (the re-check's certified clearance) and of one sampled distance query
on the optimisers' grid (16 points per span), beside one full constraint evaluation without
obstacles timed in the same run, and the number of configurations the certificate queried.
"""

from __future__ import annotations

import math
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from robopath.config import load_config  # noqa: E402
from robopath.constraints.clearance import certified_min  # noqa: E402
from robopath.data import config_path  # noqa: E402
from robopath.planner import build_problem, plan  # noqa: E402
from robopath.robot.collision import attach_obstacles  # noqa: E402

CP = np.array([-0.75121496, 0.45299198])
NORMAL = np.array([-0.62526426, -0.7804131])
BOX = {"shape": "box", "size": [0.04, 0.06, 0.1],
       "position": [*(CP + NORMAL * 0.06).tolist(), -0.07],
       "rpy": [0.0, 0.0, math.degrees(math.atan2(NORMAL[1], NORMAL[0]))], "name": "fixture"}


def median(func, repeat: int = 5) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    print(f"{'knots':>5s} {'certified [ms]':>14s} {'queries':>8s} {'grid query [ms]':>15s} "
          f"{'evaluate, no obstacles [ms]':>27s} {'min [m]':>9s}")
    for samples in (9, 65):
        cfg = load_config(config_path("example1_bezier.toml"))
        cfg.path.samples = samples
        problem = build_problem(cfg)
        result = plan(problem, method="slsqp")
        sp = result.spline
        t_eval, _ = median(lambda: problem.evaluator().evaluate(result.intervals))
        model = attach_obstacles(problem.robot, [BOX])
        t_cert, cert = median(lambda: certified_min(model, sp))
        grid = sp(sp.sample_times(16))
        t_grid, _ = median(lambda: model.distances(grid))
        print(f"{samples:5d} {1e3 * t_cert:14.1f} {cert.evaluations:8d} {1e3 * t_grid:15.2f} "
              f"{1e3 * t_eval:27.2f} {cert.min:9.5f}")


if __name__ == "__main__":
    main()
