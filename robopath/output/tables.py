"""Plain-text tables for the terminal: a result's summary (``plan``/``check``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from ..results import PlanResult

__all__ = ["result_table", "format_table"]

from ..units import unit


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """Align columns: the first left, the others right."""
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]

    def line(cells: list[str]) -> str:
        return "  ".join(str(c).ljust(w) if i == 0 else str(c).rjust(w)
                         for i, (c, w) in enumerate(zip(cells, widths)))

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(header), rule] + [line(r) for r in rows])


def _fmt(x: float | None, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"


def result_table(result: "PlanResult") -> str:
    """A summary: total time, intervals, and every constraint's extremes beside its limits."""
    lines = [f"{result.title}: T = {result.total_time:.4f} s, "
             f"{'feasible' if result.feasible else 'INFEASIBLE'}"]
    opt = result.optimizer
    if opt is not None:
        extra = f", {opt.cycles} cycles" if opt.cycles else ""
        lines.append(f"optimizer: {opt.method}{extra}, {opt.evaluations or 0} evaluations, "
                     f"{opt.seconds:.3f} s")
    lines.append("intervals [s]: " + ", ".join(f"{h:.3f}" for h in result.intervals))
    rows = []
    for name, c in result.constraint_table().items():
        if name in ("tip_acceleration", "tip_speed"):
            rows.append([f"{name.replace('_', ' ')} [{unit(name)}]", "-", _fmt(c["max"]), "-",
                         _fmt(c["upper"])])
            continue
        if name == "clearance":
            info = result.evaluation.values["clearance"].info
            where = f" ({info['link']} / {info['obstacle_label']})" if info else ""
            rows.append([f"clearance [m]{where}", _fmt(c["min"], 4), "-", _fmt(c["lower"], 4), "-"])
            continue
        for j in range(len(c["max"])):
            rows.append([f"{name} {result.joint_names[j]} [{unit(name, result.joint_units[j])}]",
                         _fmt(c["min"][j]), _fmt(c["max"][j]), _fmt(c["lower"][j]),
                         _fmt(c["upper"][j])])
    dev = result.path_deviation
    if dev is not None:
        rows.append([f"path deviation [mm] (max at t = {dev.time:.3f} s, span {dev.span + 1})",
                     "-", _fmt(1e3 * dev.max, 4), "-", "-"])
    for name, lj in result.locked_joints.items():
        what, u = ("force", "N") if lj.get("unit") == "m" else ("torque", "N m")
        rows.append([f"holding {what} {name} [{u}] (locked)", _fmt(lj["torque"]["min"]),
                     _fmt(lj["torque"]["max"]), "-", "-"])
    lines.append(format_table(["constraint", "min", "max", "lower", "upper"], rows))
    return "\n".join(lines)
