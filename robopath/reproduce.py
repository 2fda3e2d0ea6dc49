"""``robopath reproduce``: the thesis's Examples 1 and 2, side by side with its tables.

Runs Example 1 (Bezier, B-spline k = 4 and parabolic blending x initial guesses 3, 5, 7 s) and
Example 2 (the same curves x the six initial sets of Tables 10-12), each with the modified
Hooke-Jeeves pattern search and with SLSQP, on the shipped configs, in parallel worker processes.
The parabolic rows run on the thesis's printed knots (``configs/example*_parabolic_knots.toml``):
its printed interior blend knots do not follow from eq. 3.1-3.10 (docs/curves.md).

Prints Tables 2/3 and 8/9 (knots and joint angles), Table 5, Table 6, row 4 of Table 7 and
Tables 10-12: the thesis's number, ours, the difference.
"""

from __future__ import annotations

import json
import math
import os
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .data import config_path, thesis_tables_path
from .output.tables import format_table

__all__ = ["Case", "Report", "reproduce", "thesis_tables", "CASES", "FIGURES"]

CURVES = ("bezier", "bspline", "parabolic")
CURVE_NAMES = {"bezier": "Bezier", "bspline": "B-spline (k=4)", "parabolic": "Parabolic"}
METHODS = ("hooke-jeeves", "slsqp")


def thesis_tables() -> dict[str, Any]:
    """The thesis's tables, as typed into ``robopath/data/thesis_tables.toml``."""
    path = thesis_tables_path()
    with path.open("rb") as fh:
        return tomllib.load(fh)


def config_name(example: int, curve: str) -> str:
    """The shipped config of an example's curve (parabolic: the printed knots)."""
    suffix = "_knots" if curve == "parabolic" else ""
    return f"example{example}_{curve}{suffix}.toml"


@dataclass(frozen=True)
class Case:
    """One optimisation of the reproduction.

    Attributes:
        example: 1 or 2.
        curve: bezier | bspline | parabolic.
        start: the initial guess's label (``"7 s"`` or ``"set 3"``).
        initial: the initial intervals [s].
        thesis_total: the thesis's total time for this start [s].
        method: hooke-jeeves | slsqp.
    """

    example: int
    curve: str
    start: str
    initial: tuple[float, ...]
    thesis_total: float
    method: str

    @property
    def key(self) -> str:
        """A file-name-safe identifier."""
        return f"example{self.example}_{self.curve}_{self.start.replace(' ', '')}_{self.method}"


def _cases() -> list[Case]:
    t = thesis_tables()
    out = []
    for curve in CURVES:
        for h0, total in zip(t["example1"]["initial_sets"], t["example1"]["totals"][curve]):
            for m in METHODS:
                out.append(Case(1, curve, f"{h0:g} s", (float(h0),) * 8, total, m))
    for curve in CURVES:
        for k, (h0, total) in enumerate(zip(t["example2"]["initial_sets"],
                                            t["example2"]["totals"][curve]), start=1):
            for m in METHODS:
                out.append(Case(2, curve, f"set {k}", tuple(float(v) for v in h0), total, m))
    return out


CASES = _cases()
_PROBLEMS: dict[str, Any] = {}


def _problem(example: int, curve: str):
    from .config import load_config
    from .planner import build_problem

    name = config_name(example, curve)
    if name not in _PROBLEMS:
        _PROBLEMS[name] = build_problem(load_config(config_path(name)))
    return _PROBLEMS[name]


#: ``figures`` of :func:`reproduce`: none, each case's overview, or all nine.
FIGURES = ("none", "overview", "all")


def _run(case: Case, out: str | None, figures: str) -> dict[str, Any]:
    """Worker: plan one case; write its files; return its result dict."""
    from .planner import plan

    problem = _problem(case.example, case.curve)
    result = plan(problem, method=case.method, initial=list(case.initial))
    if out:
        from .output.files import write_result_files

        write_result_files(result, Path(out) / case.key, problem.robot,
                           plots=figures != "none",
                           figures={"overview"} if figures == "overview" else None)
    return result.to_dict()


def _written_since(path: Path, since: float) -> bool:
    """Whether ``path`` exists and was written at or after ``since`` (``time.time()`` [s])."""
    try:
        return path.stat().st_mtime >= since
    except OSError:
        return False


@dataclass
class Report:
    """Everything ``reproduce`` computed.

    Attributes:
        results: case key -> result JSON dict.
        cases: the cases, in order.
        seconds: wall time [s].
        knots: per example and curve: our Cartesian knots and joint angles.
        written: the names of the files this run wrote into each case's folder (with ``out``).
    """

    results: dict[str, dict[str, Any]]
    cases: list[Case]
    seconds: float
    knots: dict[str, dict[str, Any]] = field(default_factory=dict)
    written: frozenset[str] = frozenset()

    @property
    def all_feasible(self) -> bool:
        """Every result passed the independent re-check."""
        return all(r["feasible"] for r in self.results.values())

    def total(self, case: Case) -> float:
        """Our total time of a case [s]."""
        return float(self.results[case.key]["total_time"])

    def find(self, example: int, curve: str, start: str, method: str) -> Case:
        """The case with these attributes."""
        return next(c for c in self.cases if (c.example, c.curve, c.start, c.method) ==
                    (example, curve, start, method))

    # ------------------------------------------------------------------ tables
    def table_totals(self, example: int) -> tuple[list[str], list[list[str]]]:
        """Table 5 (example 1) or Tables 10-12 (example 2): totals beside the thesis's."""
        header = ["curve", "start", "thesis T [s]", "HJ T [s]", "HJ - thesis", "SLSQP T [s]",
                  "SLSQP - thesis", "HJ cycles", "HJ evals"]
        rows = []
        for c in self.cases:
            if c.example != example or c.method != "hooke-jeeves":
                continue
            hj = self.results[c.key]
            sq = self.results[self.find(c.example, c.curve, c.start, "slsqp").key]
            flag = "" if hj["feasible"] and sq["feasible"] else " (infeasible!)"
            rows.append([CURVE_NAMES[c.curve] + flag, c.start, f"{c.thesis_total:.3f}",
                         f"{hj['total_time']:.3f}", f"{hj['total_time'] - c.thesis_total:+.3f}",
                         f"{sq['total_time']:.3f}", f"{sq['total_time'] - c.thesis_total:+.3f}",
                         str(hj["optimizer"]["cycles"]), str(hj["optimizer"]["evaluations"])])
        return header, rows

    def table6(self) -> tuple[list[str], list[list[str]]]:
        """Table 6: optimum intervals from 7 s, thesis beside ours (HJ and SLSQP)."""
        t = thesis_tables()["example1"]["optimum"]
        header = ["interval"]
        cols = []
        for curve in CURVES:
            hj = self.results[self.find(1, curve, "7 s", "hooke-jeeves").key]["intervals"]
            sq = self.results[self.find(1, curve, "7 s", "slsqp").key]["intervals"]
            header += [f"{CURVE_NAMES[curve]} thesis", "HJ", "SLSQP"]
            cols.append((t[curve], hj, sq))
        rows = []
        for i in range(8):
            row = [f"h{i + 1}"]
            for th, hj, sq in cols:
                row += [f"{th[i]:.3f}", f"{hj[i]:.3f}", f"{sq[i]:.3f}"]
            rows.append(row)
        row = ["total"]
        for th, hj, sq in cols:
            row += [f"{sum(th):.3f}", f"{sum(hj):.3f}", f"{sum(sq):.3f}"]
        rows.append(row)
        return header, rows

    def table7(self) -> tuple[list[str], list[list[str]]]:
        """Row 4 of Table 7: totals normalised by the Bezier curve's (from 7 s)."""
        t = thesis_tables()["example1"]["table7"]
        header = ["", "Bezier", "B-spline (k=4)", "Parabolic"]
        rows = [["thesis T [s]"] + [f"{x:.3f}" for x in t["totals"]],
                ["thesis normalised"] + [f"{x:.3f}" for x in t["normalised"]]]
        for m, label in (("hooke-jeeves", "HJ"), ("slsqp", "SLSQP")):
            tot = [self.total(self.find(1, c, "7 s", m)) for c in CURVES]
            rows.append([f"{label} T [s]"] + [f"{x:.3f}" for x in tot])
            rows.append([f"{label} normalised"] + [f"{x / tot[0]:.3f}" for x in tot])
        return header, rows

    def table_knots(self, example: int) -> tuple[list[str], list[list[str]]]:
        """Tables 2/3 (example 1) or 8/9 (example 2): knots and joint angles vs the thesis."""
        t = thesis_tables()[f"example{example}"]
        header = ["curve", "knot", "thesis x, y [m]", "ours x, y [m]", "|d| [mm]",
                  "thesis th1, th2 [deg]", "ours th1, th2 [deg]", "max |d| [deg]"]
        rows = []
        for curve in CURVES:
            ours = self.knots[f"example{example}"][curve]
            for i in range(9):
                tx, ty = t["knots"][curve][i]
                ox, oy = ours["cartesian"][i]
                tj = t["joints"][curve][i]
                oj = ours["joints_deg"][i]
                rows.append([CURVE_NAMES[curve] if i == 0 else "", str(i + 1),
                             f"{tx:.3f}, {ty:.3f}", f"{ox:.3f}, {oy:.3f}",
                             f"{1000 * math.hypot(ox - tx, oy - ty):.1f}",
                             f"{tj[0]:.2f}, {tj[1]:.2f}", f"{oj[0]:.2f}, {oj[1]:.2f}",
                             f"{max(abs(oj[0] - tj[0]), abs(oj[1] - tj[1])):.2f}"])
        return header, rows

    def tables(self) -> list[tuple[str, list[str], list[list[str]]]]:
        """Every table: (title, header, rows), in the thesis's order."""
        parts = [
            ("Tables 2 and 3 (Example 1): Cartesian knots and joint angles. Parabolic: our "
             "eq. 3.1-3.10 knots; knots 4 and 6 differ from the printed ones (docs/curves.md), "
             "so the parabolic optimisations run on the printed knots.",
             self.table_knots(1)),
            ("Tables 8 and 9 (Example 2): Cartesian knots and joint angles.", self.table_knots(2)),
            ("Table 5 (Example 1): total traveling time [s]; parabolic on the printed knots.",
             self.table_totals(1)),
            ("Table 6 (Example 1, initial 7 s): optimum intervals [s].", self.table6()),
            ("Table 7, row 4 (the only path the thesis gives): totals normalised by Bezier.",
             self.table7()),
            ("Tables 10-12 (Example 2): total traveling time [s] for the six initial sets.",
             self.table_totals(2)),
        ]
        return [(title, header, rows) for title, (header, rows) in parts]

    def verdict(self) -> str:
        """The last line: how many optimisations, how long, whether all are feasible."""
        feas = "every result feasible (independent re-check)" if self.all_feasible else \
            "SOME RESULTS INFEASIBLE"
        return f"{len(self.results)} optimisations in {self.seconds:.1f} s; {feas}."

    def text(self) -> str:
        """Every table as plain text."""
        out = []
        for title, header, rows in self.tables():
            out += [title, format_table(header, rows), ""]
        out.append(self.verdict())
        return "\n".join(out)

    def index_html(self, folder: Path) -> str:
        """The browsable report of ``reproduce --out`` (``index.html`` in ``folder``): the
        tables beside the thesis's, and per case its T beside the thesis's, its overview
        figure and links to its files (those present in ``folder``)."""
        from .output.report_page import CaseEntry, report_page

        entries = []
        for c in self.cases:
            r = self.results.get(c.key)
            if r is None:
                continue
            # this run's files only (an earlier run's --figures all may have left others)
            files = sorted(p.name for p in (folder / c.key).iterdir()
                           if p.name in self.written) if (folder / c.key).is_dir() else []
            entries.append(CaseEntry(
                key=c.key, title=f"Example {c.example}, {CURVE_NAMES[c.curve]}, {c.start}, "
                f"{c.method}", total=float(r["total_time"]), reference=c.thesis_total,
                feasible=bool(r["feasible"]), files=files))
        return report_page("robopath reproduce: the thesis's Examples 1 and 2",
                           "Y. Yildirim (1989), Optimization of Polynomial Trajectories for "
                           "Robotic Manipulators: our results beside the thesis's tables.",
                           self.tables(), entries, self.verdict())

    def markdown(self) -> str:
        """The totals comparison as Markdown tables (generated for the README)."""
        out = []
        for example, title in ((1, "Example 1 (Table 5)"), (2, "Example 2 (Tables 10-12)")):
            header, rows = self.table_totals(example)
            out.append(f"**{title}**\n")
            out.append("| " + " | ".join(header) + " |")
            out.append("|" + "---|" * len(header))
            out += ["| " + " | ".join(r) + " |" for r in rows]
            out.append("")
        header, rows = self.table7()
        out.append("**Table 7, row 4** (normalised by the Bezier curve's total)\n")
        out.append("| " + " | ".join(header) + " |")
        out.append("|" + "---|" * len(header))
        out += ["| " + " | ".join(r) + " |" for r in rows]
        out.append("")
        out.append(f"_{len(self.results)} optimisations in {self.seconds:.1f} s, generated by "
                   "`robopath reproduce --markdown FILE`._")
        return "\n".join(out) + "\n"

    def to_json(self) -> str:
        """One summary JSON: per case the thesis's total, ours, the difference, feasibility."""
        rows = []
        for c in self.cases:
            r = self.results[c.key]
            rows.append({"example": c.example, "curve": c.curve, "start": c.start,
                         "method": c.method, "initial": list(c.initial),
                         "thesis_total": c.thesis_total, "total_time": r["total_time"],
                         "difference": r["total_time"] - c.thesis_total,
                         "feasible": r["feasible"], "intervals": r["intervals"],
                         "optimizer": r.get("optimizer")})
        return json.dumps({"seconds": self.seconds, "all_feasible": self.all_feasible,
                           "cases": rows, "knots": self.knots}, indent=2) + "\n"


def _knots() -> dict[str, dict[str, Any]]:
    """Our knots: Bezier/B-spline from the curves, parabolic from eq. 3.1-3.10 (not printed)."""
    from .config import load_config
    from .planner import build_problem

    out: dict[str, dict[str, Any]] = {}
    for example in (1, 2):
        out[f"example{example}"] = {}
        for curve in CURVES:
            problem = build_problem(load_config(config_path(f"example{example}_{curve}.toml")))
            out[f"example{example}"][curve] = {
                "cartesian": problem.cartesian_knots.tolist(),
                "joints_deg": np.degrees(problem.joint_knots).tolist()}
    return out


def reproduce(out: Path | None = None, quiet: bool = False, jobs: int | None = None,
              figures: str = "overview", print_fn=print) -> Report:
    """Run the reproduction.

    Args:
        out: folder for every result JSON and CSV (one sub-folder per case), the figures,
            ``summary.json``, ``tables.txt`` and the browsable ``index.html``.
        quiet: no progress display and no tables.
        jobs: worker processes (default: one per core).
        figures: with ``out``: ``"overview"`` (each case's overview figure, the default),
            ``"all"`` (its nine figures) or ``"none"``.
        print_fn: where the tables go.

    Returns:
        The report.

    Raises:
        ConfigError: ``figures`` is not one of :data:`FIGURES`.
    """
    if figures not in FIGURES:
        from .exceptions import ConfigError

        raise ConfigError(f"figures: {figures!r} is not one of {', '.join(FIGURES)}",
                          figures, field="figures")
    t0 = time.perf_counter()
    cases = list(CASES)
    jobs = jobs or os.cpu_count() or 1  # the same machinery as robopath sweep
    results: dict[str, dict[str, Any]] = {}

    progress = None
    if not quiet:   # on stderr: stdout may carry the summary JSON (--json -)
        from .progress import Progress

        progress = Progress("reproduce", total=len(cases))
        progress.start()
    from .executor import open_executor, run_all

    # The slow pattern searches first, so the workers finish together.
    ordered = sorted(cases, key=lambda c: c.method != "hooke-jeeves") if jobs > 1 else cases
    payloads = [(c, str(out) if out else None, figures) for c in ordered]
    try:
        with open_executor("local", jobs) as executor:
            for i, res in run_all(_run, payloads, executor):
                c = ordered[i]
                results[c.key] = res
                if progress:
                    progress.advance(c.key)
    except KeyboardInterrupt:
        if out is not None:  # what a reader (and a re-run) sees: the summary is missing
            from .output.files import write_atomic

            # Each case folder is written complete or not at all (output.files.staged_folder,
            # result.json last): the finished ones are those with this run's result.json,
            # reported back or not; workers killed while writing left stages, removed here.
            from .output.files import remove_stale_stages

            remove_stale_stages(out)
            started = time.time() - (time.perf_counter() - t0) - 1.0
            done = sorted(set(results) | {c.key for c in cases if _written_since(
                Path(out) / c.key / "result.json", started)})
            write_atomic(Path(out) / "INTERRUPTED.txt",
                         f"robopath reproduce was interrupted after {len(done)} of "
                         f"{len(cases)} cases; this run wrote no summary.json, tables.txt "
                         f"or index.html (any there are an earlier run's). Each case folder "
                         f"is complete or not written by this run (one from an earlier run "
                         f"may remain); the {len(done)} this run finished:\n"
                         + "".join(f"{k}\n" for k in done))
        raise
    finally:
        if progress:
            done = len(results)
            progress.stop(f"{done} of {len(cases)} cases in "
                          f"{time.perf_counter() - t0:.1f} s" if done < len(cases) else
                          f"{done} cases in {time.perf_counter() - t0:.1f} s")
    written: frozenset[str] = frozenset()
    if out is not None:
        from .output.files import result_file_names
        from .output.plots import plot_files

        figures_written = {"none": [], "overview": [plot_files()["overview"]],
                           "all": list(plot_files().values())}[figures]
        written = frozenset(result_file_names(plots=False)) | frozenset(figures_written)
    report = Report(results, cases, time.perf_counter() - t0, _knots(), written)
    if out is not None:
        from .output.files import write_atomic

        (Path(out) / "INTERRUPTED.txt").unlink(missing_ok=True)
        write_atomic(Path(out) / "summary.json", report.to_json())
        write_atomic(Path(out) / "tables.txt", report.text() + "\n")
        write_atomic(Path(out) / "index.html", report.index_html(Path(out)))
    if not quiet:
        print_fn(report.text())
        if out is not None:
            print_fn(f"report: {Path(out) / 'index.html'}")
    return report
