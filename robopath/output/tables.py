"""The result summary: its text table (``plan``/``check``, :meth:`PlanResult.show`), its HTML
table and its display in a Jupyter notebook.

The summary is T [s] and feasibility, the optimiser, the intervals [s], then one row per
constraint (and joint) with its extremes beside its limits in the result's unit system (deg,
deg/s, ..., N m, m/s^2; rad, rad/s, ... under ``unit_system = "si"``), the path deviation [mm]
and the locked joints' holding torques.

Importing this module registers :func:`show_summary` as the result's ``"show"`` renderer
(:func:`robopath.results.register_renderer`): :meth:`PlanResult.show` calls it.
"""

from __future__ import annotations

import math
import sys
from html import escape
from typing import TYPE_CHECKING, TextIO

from ..results import register_renderer
from ..constraints import family

if TYPE_CHECKING:  # pragma: no cover
    from ..results import PlanResult

__all__ = ["result_table", "format_table", "summary_rows", "summary_html", "show_summary",
           "in_jupyter_kernel", "SummaryDisplay"]

#: The summary table's columns.
HEADER = ["constraint", "min", "max", "lower", "upper"]


def _cell(x: float | None, digits: int = 3) -> str:
    """A table cell: ``x`` with ``digits`` decimals, "-" for none or a non-finite number."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{digits}f}"


def summary_rows(result: "PlanResult", warning: bool = True
                 ) -> tuple[list[str], list[str], list[list[str]]]:
    """The summary's heading lines, the table's header and its rows (text cells, user units).

    Args:
        result: the result.
        warning: include the optimiser's warning line (a status other than converged; the
            command line prints it on stderr instead).

    Returns:
        ``(lines, header, rows)``.
    """
    lines = [f"{result.title}: T = {result.total_time:.4f} s, "
             f"{'feasible' if result.feasible else 'INFEASIBLE'}"]
    opt = result.optimizer
    if opt is not None:
        extra = f", {opt.cycles} cycles" if opt.cycles else ""
        lines.append(f"optimizer: {opt.method}{extra}, {opt.evaluations or 0} evaluations, "
                     f"{opt.seconds:.3f} s, {opt.status}")
        said = opt.warning(result.feasible) if warning else None
        if said:
            lines.append(f"warning: {said}")
    # Every digit (the shortest text that reads back as the same float), comma-separated
    # without spaces: the line's value pastes into ``robopath check --intervals`` as one word
    # and checks the very trajectory planned (rounded intervals may exceed a limit they hold).
    lines.append("intervals [s]: " + ",".join(repr(float(h)) for h in result.intervals))
    if result.reference is not None:
        ref = result.reference
        lines.append(f"reference along the designed curve: T = {ref['T']:.5f} s "
                     f"(+- {ref['error']:.1g} s{'' if ref['converged'] else ', not converged'}); "
                     f"this plan's T is {ref['ratio']:.5f} times it")
    rows = []
    for name, entry in result.constraint_table(result.system).items():
        fam = family(name)                     # each family's own rows (label, digits)
        for label, low, high, lower, upper, digits in fam.table_rows(
                entry, result.evaluation.values.get(name), result.joint_names,
                result.joint_units, result.system):
            rows.append([label] + [_cell(x, digits) for x in (low, high, lower, upper)])
    dev = result.path_deviation
    if dev is not None:
        rows.append([f"path deviation [mm] (max at t = {dev.time:.3f} s, span {dev.span + 1})",
                     "-", _cell(1e3 * dev.max, 4), "-", "-"])
    for name, lj in result.locked_joints.items():
        what, u = ("force", "N") if lj.get("unit") == "m" else ("torque", "N m")
        rows.append([f"holding {what} {name} [{u}] (locked)", _cell(lj["torque"]["min"]),
                     _cell(lj["torque"]["max"]), "-", "-"])
    return lines, list(HEADER), rows


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """Align columns: the first left, the others right (the project's one implementation)."""
    widths = [max(len(str(r[i])) for r in [header] + rows) for i in range(len(header))]

    def line(cells: list[str]) -> str:
        return "  ".join(str(c).ljust(w) if i == 0 else str(c).rjust(w)
                         for i, (c, w) in enumerate(zip(cells, widths)))

    return "\n".join([line(header), "  ".join("-" * w for w in widths)] +
                     [line(r) for r in rows])


def result_table(result: "PlanResult", warning: bool = True) -> str:
    """The summary as text: what ``robopath plan`` prints and :meth:`PlanResult.show` shows
    (``warning``: see :func:`summary_rows`)."""
    lines, header, rows = summary_rows(result, warning)
    return "\n".join(lines + [format_table(header, rows)])


def summary_html(result: "PlanResult") -> str:
    """The summary as HTML: the heading lines, the binding limits, then the table."""
    lines, header, rows = summary_rows(result)
    binding = result.binding()

    def cells(row: list[str], tag: str) -> str:
        return "".join(f"<{tag} style='text-align:{'left' if i == 0 else 'right'}'>"
                       f"{escape(c)}</{tag}>" for i, c in enumerate(row))

    text = "<br>".join(escape(line) for line in lines + [
        "binding: " + (", ".join(binding) if binding else "none")])
    body = "".join(f"<tr>{cells(r, 'td')}</tr>" for r in rows)
    return (f"<div class='robopath-summary'><p style='font-family:monospace'>{text}</p>"
            f"<table><thead><tr>{cells(header, 'th')}</tr></thead><tbody>{body}</tbody>"
            "</table></div>")


class SummaryDisplay:
    """What :meth:`PlanResult.show` displays in Jupyter: HTML, and the text as its plain form.

    Args:
        text: the text summary (:func:`result_table`).
        html: the HTML summary (:func:`summary_html`).
    """

    def __init__(self, text: str, html: str) -> None:
        self.text, self.html = text, html

    def __repr__(self) -> str:
        return self.text

    def _repr_html_(self) -> str:
        return self.html


def in_jupyter_kernel() -> bool:
    """Whether this runs in a Jupyter kernel (ipykernel), where HTML can be displayed."""
    if "ipykernel" not in sys.modules or "IPython" not in sys.modules:
        return False
    from IPython import get_ipython

    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


def show_summary(result: "PlanResult", file: TextIO | None = None) -> None:
    """Print the summary to ``file`` (default: standard output), or in a Jupyter kernel (and
    no ``file``) display it as HTML with the text as its plain form (the ``"show"`` renderer).

    Args:
        result: the result.
        file: a text stream to print to.
    """
    text = result_table(result)
    if file is None and in_jupyter_kernel():
        from IPython.display import display

        display(SummaryDisplay(text, summary_html(result)))
        return
    print(text, file=file)


register_renderer("show", show_summary)
register_renderer("html", summary_html)
