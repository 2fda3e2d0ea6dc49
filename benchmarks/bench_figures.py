"""Drawing a result's figures: ``plot_result``'s PNG files at 9 and 1025 knots and the overview
alone, beside two references timed in the same run.

Run: .venv/bin/python benchmarks/bench_figures.py [--repeats 3] [--knots 1025] [--dpi 120]

Example 1's Bezier path (limits of Table 4). The 9-knot result is the SLSQP plan; the long one is
``robopath.planner.check`` of the same curve with ``--knots`` knots at uniform intervals
summing to the 9-knot plan's T (a valid result, with the robot model: torques and the tip
acceleration are drawn too). Prints the median wall and CPU time [s] of ``--repeats`` runs of:

1. the SLSQP plan of the 9-knot problem (reference: what the figures cost beside a plan);
2. one empty figure saved as a PNG file (reference: matplotlib's floor on this machine);
3. the nine figures of the 9-knot result, as ``--out`` writes them;
4. its overview alone (``figures={"overview"}``, the fast report);
5. the nine figures of the long result;

with each time as a multiple of the plan's, and the draws per file written (counted on
``Figure.draw`` with the set drawn in this process alone; 1 is the fewest). Where the
figures are split with a forked copy (``robopath.output.canvas.draw_files``; Linux, two CPUs)
the wall times are those of the split; ``ROBOPATH_FIGURE_PROCESSES=1`` times one process.
Runs on the code found first on the path: with
``PYTHONPATH`` at an older checkout it times that code (without the ``figures`` keyword the
overview alone is skipped).

This machine's two cores are shared: absolute times wander by tens of per cent; compare
within one run.
"""

from __future__ import annotations

import argparse
import inspect
import io
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np  # noqa: E402

from robopath.config import load_config  # noqa: E402
from robopath.data import config_path  # noqa: E402
from robopath.output.plots import plot_result  # noqa: E402
from robopath.planner import build_problem, check, plan  # noqa: E402


def problem(knots: int):
    cfg = load_config(config_path("example1_bezier.toml"))
    cfg.path.samples = knots
    return build_problem(cfg)


def timed(run, repeats: int) -> tuple[float, float]:
    """The median wall and CPU time of ``repeats`` calls of ``run`` [s]."""
    wall, cpu = [], []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        run()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def empty_figure() -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10.0, 6.0))
    FigureCanvasAgg(fig)
    fig.savefig(io.BytesIO(), format="png", dpi=120)


def draws_per_file(run) -> tuple[float, int]:
    """Figure draws per file written by one call of ``run`` (which returns the paths), and the
    files written; in this process only (the draws of a forked copy are not seen here)."""
    from matplotlib.figure import Figure

    count = [0]
    original = Figure.draw

    def counting(self, renderer):
        count[0] += 1
        return original(self, renderer)

    canvas = processes()[1]
    if canvas is not None:
        one, canvas.PROCESSES = canvas.PROCESSES, 1
    Figure.draw = counting
    try:
        paths = run()
    finally:
        Figure.draw = original
        if canvas is not None:
            canvas.PROCESSES = one
    return count[0] / max(len(paths), 1), len(paths)


def processes():
    """How many processes draw a figure set here, and the module that decides (None before
    figures were drawn in two)."""
    try:
        from robopath.output import canvas
    except ImportError:
        return 1, None
    if not hasattr(canvas, "can_fork"):
        return 1, None
    return (2 if canvas.can_fork() else 1), canvas


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--knots", type=int, default=1025, help="the long result's knots")
    parser.add_argument("--dpi", type=int, default=120)
    args = parser.parse_args()
    short = problem(9)
    result = plan(short, method="slsqp")
    short_data = result.to_dict()
    long_problem = problem(args.knots)
    h = np.full(args.knots - 1, result.total_time / (args.knots - 1))
    long_data = check(long_problem, h).to_dict()
    overview = "figures" in inspect.signature(plot_result).parameters

    with tempfile.TemporaryDirectory() as tmp:
        def figures(data, robot, name, **kw):
            def run():
                return plot_result(data, Path(tmp) / name, robot=robot, dpi=args.dpi, **kw)
            return run

        cases = [
            ("reference: plan, 9 knots (SLSQP)", lambda: [plan(short, method="slsqp")
                                                           for _ in range(5)], None),
            ("reference: an empty figure's PNG", empty_figure, None),
            ("nine figures, 9 knots", figures(short_data, short.robot, "short"), True),
            ("overview alone, 9 knots",
             figures(short_data, short.robot, "overview", figures={"overview"})
             if overview else None, True),
            (f"nine figures, {args.knots} knots",
             figures(long_data, long_problem.robot, "long"), True),
        ]
        figures(short_data, short.robot, "warm")()  # imports, fonts and caches: not timed
        rows = []
        for name, run, counted in cases:
            if run is None:
                rows.append((name, None, None, None, None))
                continue
            draws, files = draws_per_file(run) if counted else (None, None)
            wall, cpu = timed(run, args.repeats)
            rows.append((name, wall, cpu, files, draws))
    rows[0] = (rows[0][0], rows[0][1] / 5, rows[0][2] / 5, None, None)  # one plan of five
    reference = rows[0][1]
    print(f"Example 1 Bezier: {args.dpi} dpi, the median of {args.repeats} runs; figure sets "
          f"drawn in {processes()[0]} process(es), draws counted in one")
    print(f"{'case':36s} {'wall [s]':>9s} {'CPU [s]':>8s} {'x plan':>7s} {'files':>6s} "
          f"{'draws/file':>10s}")
    for name, wall, cpu, files, draws in rows:
        if wall is None:
            print(f"{name:36s} {'n/a (no figures keyword)':>36s}")
            continue
        print(f"{name:36s} {wall:9.3f} {cpu:8.3f} {wall / reference:7.1f} "
              f"{'' if files is None else files:>6} "
              f"{'' if draws is None else f'{draws:.1f}':>10s}")


if __name__ == "__main__":
    main()
