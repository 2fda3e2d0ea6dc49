"""Plain-text tables for the terminal: a result's summary (``plan``/``check``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from ..results import PlanResult

__all__ = ["result_table", "format_table"]


def format_table(header: list[str], rows: list[list[str]]) -> str:
    """Align columns: the first left, the others right (the core's one implementation)."""
    from ..results import _text_table

    return _text_table(header, rows)


def result_table(result: "PlanResult") -> str:
    """A summary: total time, intervals, and every constraint's extremes beside its limits
    (the same table as :meth:`PlanResult.show`, built once in :mod:`robopath.results`)."""
    from ..results import _summary, _text_table

    lines, header, rows = _summary(result)
    return "\n".join(lines + [_text_table(header, rows)])
