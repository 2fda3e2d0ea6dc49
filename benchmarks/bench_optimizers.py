"""Speed of the timing core: one constraint evaluation, Hooke-Jeeves and SLSQP, versus knots.

Run: .venv/bin/python benchmarks/bench_optimizers.py [--quick] [--full]
Prints wall times (best of several repeats for the evaluations) on the thesis's Example 1 Bezier
path with 9, 50 and 200 knots, and a cProfile summary of one 9-knot Hooke-Jeeves run.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import pstats
import time
import timeit

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does

import numpy as np  # noqa: E402

from robopath.config import load_config  # noqa: E402
from robopath.data import config_path  # noqa: E402
from robopath.planner import build_problem, plan  # noqa: E402


def problem(samples: int):
    cfg = load_config(config_path("example1_bezier.toml"))
    cfg.path.samples = samples
    return build_problem(cfg)


def best(func, number: int, repeat: int = 5) -> float:
    return min(timeit.repeat(func, number=number, repeat=repeat)) / number


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true", help="skip the 200-knot optimisations")
    parser.add_argument("--full", action="store_true",
                        help="also run SLSQP on 200 knots (ten trust-box rounds: about 11 min)")
    args = parser.parse_args()
    print(f"{'knots':>5}  {'evaluate':>10}  {'violation':>10}  {'margins':>10}  "
          f"{'HJ [s]':>8}  {'HJ T':>8}  {'HJ evals':>8}  {'SLSQP [s]':>9}  {'SLSQP T':>8}")
    for n in (9, 50, 200):
        pr = problem(n)
        ev = pr.evaluator()
        h = pr.intervals(7.0 * 8 / (n - 1))
        from robopath.optimize.scaling import scale_to_feasible

        h = scale_to_feasible(h, ev.violation)[0] * 1.2
        t_eval = best(lambda: ev.evaluate(h), 50)
        t_viol = best(lambda: ev.violation(h), 200)
        t_marg = best(lambda: ev.margin_vector(h), 50)
        hj_s = hj_t = hj_e = sq_s = sq_t = float("nan")
        if not (args.quick and n > 50):
            initial = 7.0 * 8 / (n - 1)
            t0 = time.perf_counter()
            r = plan(pr, method="hooke-jeeves", initial=initial, max_evaluations=20000)
            hj_s, hj_t, hj_e = time.perf_counter() - t0, r.total_time, r.optimizer.evaluations
            t0 = time.perf_counter()
            if n <= 50:
                r = plan(pr, method="slsqp", initial=initial)
                sq_t = r.total_time
            elif args.full:  # a capped run: ten trust-box rounds of SLSQP from the stretched start
                from robopath.optimize.slsqp import slsqp

                start = scale_to_feasible(pr.intervals(initial), ev.violation)[0]
                sq_t = slsqp(ev.margin_vector, start, pr.lower_bounds, rounds=10).fun
            sq_s = time.perf_counter() - t0 if (n <= 50 or args.full) else float("nan")
        print(f"{n:5d}  {t_eval * 1e6:8.0f}us  {t_viol * 1e6:8.0f}us  {t_marg * 1e6:8.0f}us  "
              f"{hj_s:8.3f}  {hj_t:8.4f}  {hj_e:8.0f}  {sq_s:9.3f}  {sq_t:8.4f}", flush=True)

    pr = problem(9)
    print("\nOne 9-knot case, median of 5 runs (s):")
    for method in ("hooke-jeeves", "slsqp", "hooke-jeeves+slsqp"):
        times = []
        for _ in range(5):
            r = plan(pr, method=method, initial=7.0)
            times.append(r.optimizer.seconds)
        print(f"  {method:20s} {np.median(times):.3f} s  T = {r.total_time:.4f} s  "
              f"evaluations {r.optimizer.evaluations}")

    prof = cProfile.Profile()
    prof.enable()
    plan(pr, method="hooke-jeeves", initial=7.0)
    prof.disable()
    buf = io.StringIO()
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(8)
    print("\nProfile of one 9-knot Hooke-Jeeves run (top 8 by own time):")
    print("\n".join(line for line in buf.getvalue().splitlines() if line.strip())[:3000])


if __name__ == "__main__":
    main()
