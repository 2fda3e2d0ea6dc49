"""The ``robopath`` command line (see ../shared/contract.md and the README).

The parser is built apart from :func:`main` so that tests (and users) can call
``main(["plan", "configs/example1_bezier.toml"])`` and get the exit code back:
0 success, 2 bad input (one message naming the file, field or knot; no traceback unless
``--debug``), 3 infeasible (the violated constraints are listed).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import signal
import sys
import traceback
from pathlib import Path
from typing import Iterator, Sequence

from . import __version__
from .config import CURVES, METHODS
from .config_reader import PLAIN_NUMBER as _NUMBER
from .exceptions import ConfigError, InputError, OutputError, RobopathError
from .interrupt import (EXIT_INTERRUPTED, EXIT_TERMINATED, exit_code, leave, stop_line,
                        terminate_as_interrupt)

__all__ = ["build_parser", "main"]

EXIT_OK, EXIT_INPUT, EXIT_INFEASIBLE = 0, 2, 3
#: A sweep finished but some cases failed with an error (infeasible cases are rows).
EXIT_SOME_FAILED = 4


#: Most intervals a command line may give.
MAX_INTERVALS = 100000


def _floats(text: str, option: str) -> float | list[float]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) > MAX_INTERVALS:
        raise ConfigError(f"{option}: {len(parts)} values (at most {MAX_INTERVALS})", len(parts),
                          field=option)
    values = []
    for p in parts:
        try:
            if not _NUMBER.fullmatch(p):  # plain decimals only: no "1_0", "nan", "inf", "true"
                raise ValueError(p)
            value = float(p)
        except ValueError:
            raise ConfigError(f"{option}: {p!r} is not a number (give H or H1,H2,... in seconds)",
                              text, field=option) from None
        if not math.isfinite(value) or value <= 0:
            raise ConfigError(f"{option}: every interval must be a finite number > 0 s, got {p}",
                              text, field=option)
        values.append(value)
    return values[0] if len(values) == 1 else values


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every ``robopath`` command."""
    parser = argparse.ArgumentParser(
        prog="robopath",
        description="Minimum-time trajectories for planar robot arms along Cartesian paths "
                    "(a rebuild of ROBOPATH, Yildirim 1989).")
    parser.add_argument("--version", action="version", version=f"robopath {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("--curve", choices=list(CURVES), help="override [path] curve")
        p.add_argument("--scara-dat", metavar="FILE",
                       help="the thesis's SCARA.DAT (arm parameters and limits) in place of the "
                            "config's robot and limits")
        p.add_argument("--json", metavar="FILE", help="write the result JSON here")
        p.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    p = sub.add_parser("plan", help="minimise the total time of a config's path",
                       description="Minimise T = sum of the knot intervals subject to every "
                                   "constraint. Exit 0: feasible; 2: bad input; 3: infeasible.")
    p.add_argument("config", metavar="CONFIG", help="TOML config file")
    common(p)
    p.add_argument("--optimizer", choices=list(METHODS),
                   help="override [optimizer] method")
    p.add_argument("--initial", metavar="H[,H2,...]",
                   help="initial interval(s) [s]: one for all, or one per interval")
    p.add_argument("--out", metavar="DIR",
                   help="write result.json, trajectory.csv and PNG plots to this folder")
    p.add_argument("--figures", choices=("none", "overview", "all"), default="all",
                   help="with --out: all nine PNG figures (default), the overview, or none")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--reference", action="store_true", help="also estimate the least time "
                   "along the designed curve (robopath reference) and put T beside it")
    p.add_argument("--dt", metavar="SECONDS",
                   help="also write the trajectory sampled every SECONDS (and at T) into the "
                        "--out folder: trajectory_dt.csv and trajectory_dt.npz")
    p.add_argument("--ros", metavar="DIR", help="also write a ROS 2 bag (a new folder) with "
                   "the trajectory as one trajectory_msgs/msg/JointTrajectory, SI")
    p.add_argument("--ros-yaml", metavar="FILE", help="the JointTrajectory as the YAML that "
                   "'ros2 topic pub' takes")
    p.add_argument("--ros-rate", metavar="HZ", help="the ROS points' rate besides the knots "
                   "(default 100)")

    c = sub.add_parser("check", help="evaluate every constraint for given intervals",
                       description="Check given knot intervals against every constraint. "
                                   "Exit 0: every constraint holds; 3: one is violated.")
    c.add_argument("config", metavar="CONFIG", help="TOML config file")
    given = c.add_mutually_exclusive_group(required=True)
    given.add_argument("--intervals", metavar="H1,H2,...",
                       help="the knot intervals [s] (as plan prints them: every digit)")
    given.add_argument("--intervals-from", metavar="RESULT.json",
                       help="the intervals of a result JSON (plan's or check's) on this "
                            "config's knots")
    common(c)
    c.add_argument("--quiet", action="store_true", help="print nothing but errors")

    r = sub.add_parser("reproduce", help="the thesis's Examples 1 and 2 beside its tables",
                       description="Run the thesis's Example 1 (3 curves x 3 initial guesses) "
                                   "and Example 2 (3 curves x 6 initial sets) with Hooke-Jeeves "
                                   "and SLSQP, and print them beside the thesis's tables.")
    r.add_argument("--out", metavar="DIR",
                   help="write every result JSON and CSV, the figures and a browsable "
                        "index.html here")
    r.add_argument("--figures", choices=("none", "overview", "all"), default="overview",
                   help="with --out: each case's overview figure (default), all nine, or none")
    r.add_argument("--json", metavar="FILE", help="write one summary JSON here")
    r.add_argument("--quiet", action="store_true", help="no progress display, no tables")
    r.add_argument("--jobs", type=int, default=0, metavar="N",
                   help="worker processes (default: one per core)")
    r.add_argument("--markdown", metavar="FILE",
                   help="write the comparison as a Markdown table (for the README)")
    r.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    pl = sub.add_parser("plot", help="PNG figures of a result (outputs 1-7, Figs 6.1-6.23)")
    pl.add_argument("result", metavar="RESULT.json")
    pl.add_argument("--out", metavar="DIR", help="folder for the PNGs (default: beside the JSON)")
    pl.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    an = sub.add_parser("animate", help="play a result in meshcat (browser)")
    an.add_argument("result", metavar="RESULT.json")
    an.add_argument("--html", metavar="FILE",
                    help="write a self-contained HTML file instead of serving live")
    an.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    an.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    sw = sub.add_parser("sweep", help="plan many variants of a config (a design study)",
                        description="Plan every case of a sweep file (axes of config keys, as "
                                    "a grid or zipped) on a local process pool or a Dask "
                                    "cluster; one row per case in DIR/sweep.csv, with figures. "
                                    "A re-run skips finished cases. Exit 0 when every case "
                                    "ran (infeasible cases are rows); 2 on a bad sweep file.")
    sw.add_argument("sweep", metavar="SWEEP.toml")
    sw.add_argument("--out", metavar="DIR",
                    help="output folder (default: <sweep file's folder>/<its name>_sweep)")
    sw.add_argument("--engine", choices=["local", "dask"], default="local",
                    help="local process pool (default) or a Dask cluster")
    sw.add_argument("--address", metavar="tcp://HOST:PORT",
                    help="a running Dask scheduler (default with dask: a local cluster)")
    sw.add_argument("--jobs", type=int, default=None, metavar="N",
                    help="worker processes (default: one per core)")
    sw.add_argument("--retry-failed", action="store_true",
                    help="run again the cases that failed before")
    sw.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    sw.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    cm = sub.add_parser("compare", help="robopath beside TOPP-RA on the same path",
                        description="Plan a config's path with robopath (every limit) and with "
                                    "TOPP-RA (velocity, acceleration and torque limits: it has "
                                    "no jerk or tip-acceleration limit) on the designed curve's "
                                    "dense IK; print both T, the ratio and both peak jerks "
                                    "against the jerk limit. Needs the 'compare' extra "
                                    "(toppra). Exit 0: compared; 2: bad input or toppra "
                                    "missing; 3: robopath found no feasible trajectory.")
    cm.add_argument("config", metavar="CONFIG", help="TOML config file")
    cm.add_argument("--curve", choices=list(CURVES), help="override [path] curve")
    cm.add_argument("--optimizer", choices=list(METHODS), help="override [optimizer] method")
    cm.add_argument("--out", metavar="DIR",
                    help="write compare.png (velocity and acceleration overlay) and "
                         "compare.json to this folder")
    cm.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    rf = sub.add_parser("reference", help="the least time along the designed curve itself",
                        description="Estimate the least time in which a motion that follows "
                                    "the config's designed curve exactly can run it under its "
                                    "limits (jerk included) and boundary: direct collocation on "
                                    "grids refined until Richardson's extrapolation converges, "
                                    "with an error estimate (a local optimum, not a certified "
                                    "bound). Exit 0: estimated; 2: bad input (a joint path, or "
                                    "a curve whose curvature jumps).")
    rf.add_argument("config", metavar="CONFIG", help="TOML config file")
    rf.add_argument("--rel-tol", metavar="R", help="stop when the error estimate is below R "
                    "times T (default 5e-5: 4 significant digits)")
    rf.add_argument("--json", metavar="FILE", help="write the estimate as JSON here")
    rf.add_argument("--quiet", action="store_true", help="print nothing but errors")
    rf.add_argument("--debug", action="store_true", help="show tracebacks of errors")

    inf = sub.add_parser("info", help="a URDF's joints, plane, reach and limits",
                         description="Print a URDF's movable joints, which would be planned and "
                                     "which locked, the arm's plane and its axes, the base's and "
                                     "joint 1's positions in the plane, the reach and the URDF's "
                                     "limits (user units).")
    inf.add_argument("urdf", metavar="URDF", help='a URDF file, or an example-robot-data robot '
                     'by name, "erd:NAME" ("erd:" lists the names)')
    inf.add_argument("--joints", metavar="J1,J2,...", help="the joints to plan (default: the "
                     "first two movable joints)")
    inf.add_argument("--plane", metavar="AXES", help="the arm's plane, e.g. xz (default: automatic)")
    inf.add_argument("--tip", metavar="FRAME", help="the tip frame (default: the last frame)")
    inf.add_argument("--tip-offset", metavar="X,Y,Z", help="the tip's offset in its frame [m]")
    inf.add_argument("--json", action="store_true", help="print JSON instead of text")
    inf.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    return parser


def _problem(args: argparse.Namespace):
    from .config import load_config
    from .planner import build_problem

    from .output.files import protect_inputs

    protect_inputs(args.config, getattr(args, "scara_dat", None))
    config = load_config(args.config)
    protect_inputs(config.robot.urdf, config.robot.scara_dat)
    overrides = {}
    if args.curve:
        overrides["curve"] = args.curve
    if getattr(args, "optimizer", None):
        overrides["method"] = args.optimizer
    if getattr(args, "initial", None):
        overrides["initial"] = _floats(args.initial, "--initial")
    if overrides:
        config = config.with_overrides(**overrides)
    if getattr(args, "scara_dat", None):
        # SCARA.DAT replaces the config's robot (arm and payload m3) and limits; the path and
        # the elbow choice stay.
        from dataclasses import replace

        from .config import LimitsConfig, RobotConfig

        config = replace(config, robot=RobotConfig(scara_dat=Path(args.scara_dat).resolve(),
                                                   elbow=config.robot.elbow),
                         limits=LimitsConfig())
    return build_problem(config)


def _check_writable(folder: Path | None, file: Path | None, names=()) -> None:
    """Fail before any work if an output location cannot be written, creating nothing
    (:func:`robopath.output.atomic.check_writable`)."""
    from .output.atomic import check_writable

    check_writable(folder, file, names)


def _print_notes(problem, quiet: bool, result=None) -> None:
    """The problem's notes on implicit choices (locked joints, mimics, elbow), then the
    result's own (the knots path.max_deviation chose), on stderr."""
    if quiet:
        return
    notes = list(problem.notes)
    if result is not None:
        notes += [n for n in result.notes if n not in notes]
    for note in notes:
        print(f"robopath: note: {safe_text(note)}", file=sys.stderr)


def _summary(result, to_stderr: bool = False) -> None:
    """A short human summary of a plan/check result (on stderr when stdout carries JSON; the
    optimiser's warning is :func:`_warn_status`'s)."""
    from .output.tables import result_table

    print(safe_text(result_table(result, warning=False)),
          file=sys.stderr if to_stderr else sys.stdout)


def _warn_status(result) -> None:
    """The optimiser's one warning line on stderr, for a status other than converged (also
    with --quiet: the result is not what it would be)."""
    warning = (result.optimizer.warning(result.feasible) if result.optimizer is not None
               else None)
    if warning:
        print(f"robopath: warning: {one_line(warning)}", file=sys.stderr)


def one_line(text: str) -> str:
    """An error message on one line (a library's multi-line message joined by "; "), escaped."""
    return safe_text(re.sub(r"\s*\n\s*", "; ", str(text).strip()))


def safe_text(text: str) -> str:
    """Control characters (escape sequences, carriage returns...) shown escaped, not obeyed."""
    return "".join(c if c in "\n\t" or (c.isprintable() and c not in "\x1b\x7f") else
                   f"\\x{ord(c):02x}" if ord(c) < 256 else f"\\u{ord(c):04x}" for c in text)


def _cmd_plan(args: argparse.Namespace) -> int:
    from .output.files import result_file_names, write_result_files
    from .planner import plan
    from .sampling import sample_period

    out = Path(args.out) if args.out else None
    json_file = Path(args.json) if args.json else None
    dt = sample_period(args.dt, out is not None) if args.dt is not None else None
    names = result_file_names(sampled=dt is not None)
    _check_writable(out, json_file, names)
    from .output.ros import check_targets, write_outputs

    ros_rate = check_targets(args.ros, args.ros_yaml, args.ros_rate)
    if out is not None and args.figures != "none":
        from .output.canvas import figure_processes

        figure_processes()      # ROBOPATH_FIGURE_PROCESSES refused before the work, not after
    problem = _problem(args)
    _check_writable(out, json_file, names)  # again: the config named its URDF, an input too
    if args.initial:  # name the option, not the config field, in a length error
        problem.intervals(_floats(args.initial, "--initial"), field="--initial")
    from .interrupt import StopToken, run_interruptible

    if args.reference:      # first: a curve it cannot follow is exit 2 before any plan
        from .reference import attach, reference

        estimate = run_interruptible(lambda: reference(problem.config))
    token = StopToken()      # what the plan is doing, for the progress display
    try:
        with _progress(args.quiet, token):
            result = run_interruptible(lambda: plan(problem), token=token)
    except KeyboardInterrupt as err:
        _write_interrupted(err, problem, out, json_file)
        raise
    if args.reference:
        attach(result, estimate)
    sampled = None
    if dt is not None:  # before any file is written: too many rows is bad input (exit 2)
        from .sampling import sample_every

        sampled = sample_every(result, dt, field="--dt")
    try:   # --out complete or untouched (output.files.staged_folder); --json last
        write_result_files(result, out, problem.robot, json_file, plots=args.figures != "none",
                           figures={"overview"} if args.figures == "overview" else None,
                           sampled=sampled)
    except KeyboardInterrupt as err:
        complete = getattr(err, "robopath_outputs_complete", False)
        err.robopath_note = ((f"the outputs in {out} are complete" + (
            f"; {json_file} was not written" if json_file is not None else ""))
            if complete else
                             f"interrupted while writing the outputs: nothing of this run "
                             f"was written to {out}" if out is not None else
                             "interrupted while writing the result")
        raise
    _print_notes(problem, args.quiet, result)
    _warn_status(result)
    if not args.quiet:
        _summary(result, to_stderr=str(args.json) == "-")
    for line in write_outputs(result, args.ros, args.ros_yaml, ros_rate, args.quiet):
        print(line, file=sys.stderr if line[:9] == "robopath:" or args.json == "-" else sys.stdout)
    return _infeasible_exit(result)


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import compare, require_toppra
    from .output.compare_plots import COMPARE_FILES

    out = Path(args.out) if args.out else None
    _check_writable(out, None, COMPARE_FILES)
    require_toppra()  # before any work: the install command, exit 2
    problem = _problem(args)
    _check_writable(out, None, COMPARE_FILES)  # again: the config named its URDF, an input too
    from .interrupt import run_interruptible

    comparison = run_interruptible(lambda: compare(problem))
    written = []
    if out is not None:
        from .output.compare_plots import write_comparison

        written = write_comparison(comparison, out)
    _print_notes(problem, False)
    print(safe_text(comparison.summary()))
    for path in written:
        print(f"wrote {path}")
    result = comparison.ours
    return _infeasible_exit(result)


def _infeasible_exit(result) -> int:
    """Exit 3 listing the violated constraints when ``result`` is infeasible, else 0."""
    if result.feasible:
        return EXIT_OK
    print("robopath: no feasible trajectory found; violated constraints:", file=sys.stderr)
    for line in result.violations or [result.optimizer.message if result.optimizer else ""]:
        print(f"  - {safe_text(line)}", file=sys.stderr)
    return EXIT_INFEASIBLE


def _write_interrupted(err: KeyboardInterrupt, problem, out: Path | None,
                       json_file: Path | None) -> None:
    """After Ctrl-C or SIGTERM during a plan: the best feasible point the optimiser reported,
    re-checked and written with ``"interrupted": true`` where --json/--out was given (no
    figures); the exit message says so (``err.robopath_note``)."""
    best = getattr(err, "robopath_best", None)
    if best is None or (out is None and json_file is None):
        return
    from .output.files import write_result_files
    from .planner import interrupted_result

    problem = getattr(err, "robopath_problem", None) or problem   # a knot-selection round's
    result = interrupted_result(problem, best, getattr(err, "robopath_method", None))
    written = write_result_files(result, out, problem.robot, json_file, plots=False)
    where = ", ".join(str(p) for p in written) or "standard output"
    state = "feasible" if result.feasible else "not feasible by the re-check"
    err.robopath_note = (f"the best point so far (T = {result.total_time:.6g} s, {state}) "
                         f"written to {where} with \"interrupted\": true")


def _progress(quiet: bool, token, command: str = "plan") -> contextlib.AbstractContextManager:
    """A long plan's (or estimate's) progress on stderr (:mod:`robopath.progress`), unless
    ``quiet``."""
    if quiet:
        return contextlib.nullcontext()
    from .progress import Progress

    return Progress(command, status=token.status)


def _cmd_check(args: argparse.Namespace) -> int:
    from .output.files import write_result_files
    from .planner import check

    json_file = Path(args.json) if args.json else None
    _check_writable(None, json_file)
    intervals = _floats(args.intervals, "--intervals") if args.intervals is not None else None
    problem = _problem(args)
    if problem.config is not None and problem.config.path.max_deviation is not None:
        raise ConfigError(f"{problem.config.source or 'config'}: path.max_deviation: the knots "
                          "are chosen while planning, so this config has no fixed knots to check "
                          "intervals on; plan it (its result holds the chosen knots), or give "
                          "path.samples", problem.config.path.max_deviation,
                          field="path.max_deviation")
    if intervals is None:     # after the refusal above: a max_deviation result's knots differ
        from .output.files import protect_inputs
        from .output.rebuild import result_intervals

        protect_inputs(args.intervals_from)
        intervals = result_intervals(args.intervals_from, problem.cartesian_knots)
    _check_writable(None, json_file)
    result = check(problem, intervals)
    write_result_files(result, None, problem.robot, json_file, plots=False)
    _print_notes(problem, args.quiet)
    if not args.quiet:
        _summary(result, to_stderr=str(args.json) == "-")
    if not result.feasible:
        print("robopath: constraints violated:", file=sys.stderr)
        for line in result.violations:
            print(f"  - {safe_text(line)}", file=sys.stderr)
        return EXIT_INFEASIBLE
    return EXIT_OK


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .output.files import check_targets, result_file_names, write_atomic
    from .reproduce import CASES, reproduce

    out = Path(args.out) if args.out else None
    json_file = Path(args.json) if args.json else None
    md = Path(args.markdown) if args.markdown else None
    _check_writable(out, json_file, ("summary.json", "tables.txt", "INTERRUPTED.txt",
                                     "index.html"))
    if out is not None:
        names = result_file_names()
        for case in CASES:
            check_targets(out / case.key, names)
    if md:
        _check_writable(None, md)
    to_stdout = "-" in (str(json_file), str(md))  # the tables then go to stderr
    report = reproduce(out=out, quiet=args.quiet, jobs=args.jobs or None, figures=args.figures,
                       print_fn=(lambda text: print(text, file=sys.stderr)) if to_stdout
                       else print)
    for target, text in ((json_file, report.to_json), (md, report.markdown)):
        if target is None:
            continue
        if str(target) == "-":
            sys.stdout.write(text())
            sys.stdout.flush()
        else:
            write_atomic(target, text())
    return EXIT_OK if report.all_feasible else EXIT_INFEASIBLE


def _protect_result_inputs(data: dict) -> None:
    """The files a result JSON names (its URDF or SCARA.DAT) are inputs of the run too."""
    from .output.files import protect_inputs

    urdf = (data.get("robot") or {}).get("urdf")
    if isinstance(urdf, str) and urdf:
        protect_inputs(urdf)


@contextlib.contextmanager
def _naming_result(result: str | Path) -> Iterator[None]:
    """Bad input met while drawing a result (its robot, its URDF) names the result file."""
    try:
        yield
    except InputError as err:
        if not isinstance(err, OutputError) and str(result) not in err.message:
            err.message = f"{result}: {err.message}"
            err.args = (err.message,)
        raise


def _cmd_plot(args: argparse.Namespace) -> int:
    from .output.plots import plot_result
    from .output.rebuild import load_result

    from .output.files import protect_inputs

    protect_inputs(args.result)
    data = load_result(args.result)
    _protect_result_inputs(data)
    out = Path(args.out) if args.out else Path(args.result).resolve().parent
    from .output.plots import plot_files

    _check_writable(out, None, list(plot_files().values()))
    with _naming_result(args.result):
        written = plot_result(data, out)
    for path in written:
        print(path)
    return EXIT_OK


def _cmd_animate(args: argparse.Namespace) -> int:
    from .output.animation import animate_result
    from .output.rebuild import load_result

    from .output.files import protect_inputs

    protect_inputs(args.result)
    data = load_result(args.result)
    _protect_result_inputs(data)
    if args.html:
        _check_writable(None, Path(args.html))
    from .output.frame_rate import check_frame_rate

    check_frame_rate(args.fps, data["intervals"], "--fps")
    with _naming_result(args.result):
        written = animate_result(data, html=Path(args.html) if args.html else None,
                                 fps=args.fps)
    if written is not None:
        print(written)
    return EXIT_OK


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep import load_sweep, run_sweep

    path = Path(args.sweep)
    out = Path(args.out) if args.out else path.resolve().parent / f"{path.stem}_sweep"
    if args.address is not None and args.engine == "dask":
        from .executor import check_address

        check_address(args.address)       # its shape, before the sweep file is read
    from .output.files import protect_inputs

    protect_inputs(path)
    names = ("sweep.csv", "sweep.parquet", "sweep.png", "sweep_workspace.png")
    _check_writable(out, None, names)
    sweep = load_sweep(path)
    protect_inputs(sweep.base, *{c.data.get("robot", {}).get(key) for c in sweep.cases
                                 for key in ("urdf", "scara_dat")})
    _check_writable(out, None, names)  # again: the base config and its URDFs are inputs too
    report = run_sweep(sweep, out, engine=args.engine, address=args.address, jobs=args.jobs,
                       retry_failed=args.retry_failed, quiet=args.quiet)
    rows = [r for r in report.rows if r is not None]
    if not args.quiet:
        feasible = sum(1 for r in rows if r.get("feasible"))
        failed = sum(1 for r in rows if r.get("error"))
        print(f"{safe_text(sweep.title)}: {len(rows)}/{len(sweep.cases)} cases ({report.ran} ran now, "
              f"{len(rows) - report.ran} finished before) in {report.seconds:.1f} s: "
              f"{feasible} feasible, {len(rows) - feasible - failed} infeasible, {failed} failed")
        for f in report.files:
            print(f)
    if report.interrupted:
        why = report.lost or ("terminated (SIGTERM)" if report.terminated else "interrupted")
        print(f"robopath: {why}: {len(rows)} of {len(sweep.cases)} cases finished; "
              "run the same command again to finish the rest", file=sys.stderr)
        return EXIT_SOME_FAILED if report.lost else (EXIT_TERMINATED if report.terminated
                                                     else EXIT_INTERRUPTED)
    failed = report.failed_lines(sweep)
    if failed:      # every row is written; the cases that failed with an error listed (exit 4)
        print("\n".join(safe_text(line) for line in failed), file=sys.stderr)
        return EXIT_SOME_FAILED
    return EXIT_OK


def _cmd_info(args: argparse.Namespace) -> int:
    from .robot.info import info_text

    offset = None if args.tip_offset is None else [p.strip() for p in args.tip_offset.split(",")]
    if offset is not None and (len(offset) != 3 or not all(map(_NUMBER.fullmatch, offset))
                               or not all(math.isfinite(float(p)) for p in offset)):
        raise ConfigError(f"--tip-offset: expected X,Y,Z [m], got {args.tip_offset!r}",
                          args.tip_offset, field="--tip-offset")
    print(info_text(args.urdf, args.joints, args.plane, args.tip,
                    offset and [float(p) for p in offset], args.json))
    return EXIT_OK


def _cmd_reference(args: argparse.Namespace) -> int:
    import json

    from .output.atomic import write_atomic
    from .reference import command, reference_text

    from .interrupt import StopToken

    json_file = Path(args.json) if args.json else None
    _check_writable(None, json_file)
    token = StopToken()
    with _progress(args.quiet, token, "reference"):
        ref = command(args.config, args.rel_tol, token)
    if json_file is not None:
        write_atomic(json_file, json.dumps(ref.to_dict(), indent=2, allow_nan=False) + "\n")
    if not args.quiet:
        print(reference_text(ref))
    return EXIT_OK


_COMMANDS = {"plan": _cmd_plan, "check": _cmd_check, "reproduce": _cmd_reproduce,
             "plot": _cmd_plot, "animate": _cmd_animate, "info": _cmd_info,
             "sweep": _cmd_sweep, "compare": _cmd_compare, "reference": _cmd_reference}


def _single_threaded_blas() -> None:
    """Ask BLAS for one thread unless the user chose otherwise.

    robopath's linear algebra is tiny (8-variable SLSQP, tridiagonal solves): BLAS threads only
    add overhead (SLSQP on Example 1: 0.07 s with one thread, 0.19-0.5 s with the default).
    Effective only before NumPy is first imported, which the command line ensures.
    """
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``robopath`` with ``argv`` (default: ``sys.argv[1:]``) and return the exit code."""
    _single_threaded_blas()
    import warnings

    # Warnings as one line each, like the errors (no source line).
    warnings.formatwarning = lambda message, category, *args, **kwargs: \
        f"robopath: warning: {message}\n"
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help/--version (0) or a usage error (2)
        return int(exc.code or 0)
    if not args.command:
        parser.print_help()
        return EXIT_OK
    debug = getattr(args, "debug", False)
    previous = terminate_as_interrupt()
    from . import planner
    from .output.files import clear_inputs

    clear_inputs()
    jobs = getattr(args, "jobs", None)  # reproduce's default 0 is "one per core"
    if jobs is not None and jobs < 1 and not (args.command == "reproduce" and jobs == 0):
        print(f"robopath: error: --jobs: must be >= 1, got {jobs}", file=sys.stderr)
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        return EXIT_INPUT
    parallel_before = planner.PARALLEL_STARTS
    planner.PARALLEL_STARTS = True  # robopath's own main module is safe to re-import
    try:
        return _COMMANDS[args.command](args)
    except RobopathError as err:  # bad input (InputError) and every other robopath error
        if debug:
            traceback.print_exc()
        print(f"robopath: error: {one_line(err.message)}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt as err:   # Ctrl-C, or SIGTERM (Terminated): 130 or 143
        note = getattr(err, "robopath_note", None)
        print(stop_line(err) + (f"; {note}" if note else ""), file=sys.stderr)
        return leave(exit_code(err), argv is None)
    finally:
        planner.PARALLEL_STARTS = parallel_before   # main(argv) from Python leaves it as it was
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
