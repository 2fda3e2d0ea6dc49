"""A browsable HTML report of many results (``reproduce --out DIR`` writes ``DIR/index.html``).

One static page, no script and no network: the comparison tables, then one row per case with
its total time beside the reference (the thesis's), its feasibility, its overview figure (a
thumbnail linking to the full image) and links to its files, all by paths relative to the page,
so the folder can be moved or served as it is.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from urllib.parse import quote

__all__ = ["CaseEntry", "report_page"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 72em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: right; }
th { background: #f2f2f2; }
td.left, th.left { text-align: left; }
.bad { color: #b00; font-weight: bold; }
img { border: 1px solid #ddd; }
"""


@dataclass(frozen=True)
class CaseEntry:
    """One case of the report.

    Attributes:
        key: its folder's name beside the page.
        title: what it is, for a reader.
        total: its total time T [s].
        reference: the reference's T (the thesis's) [s], or None.
        feasible: whether it passed the independent re-check.
        files: the names of the files in its folder.
    """

    key: str
    title: str
    total: float
    reference: float | None = None
    feasible: bool = True
    files: list[str] = field(default_factory=list)


def _table(header: list[str], rows: list[list[str]]) -> str:
    head = "".join(f'<th class="left">{html.escape(h)}</th>' if i == 0 else
                   f"<th>{html.escape(h)}</th>" for i, h in enumerate(header))
    body = "".join("<tr>" + "".join(f'<td class="left">{html.escape(c)}</td>' if i == 0 else
                                    f"<td>{html.escape(c)}</td>" for i, c in enumerate(r))
                   + "</tr>\n" for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>\n{body}</tbody></table>\n"


def _case_row(c: CaseEntry) -> str:
    folder = quote(c.key)
    links = " ".join(f'<a href="{folder}/{quote(name)}">{html.escape(name)}</a>'
                     for name in c.files)
    figure = ""
    if "overview.png" in c.files:
        figure = (f'<a href="{folder}/overview.png"><img src="{folder}/overview.png" '
                  f'width="320" loading="lazy" alt="overview of {html.escape(c.key)}"></a>')
    ref = f"{c.reference:.3f}" if c.reference is not None else "-"
    diff = f"{c.total - c.reference:+.3f}" if c.reference is not None else "-"
    verdict = "feasible" if c.feasible else '<span class="bad">INFEASIBLE</span>'
    return (f'<tr><td class="left"><b>{html.escape(c.key)}</b><br>{html.escape(c.title)}'
            f"<br>{links}</td><td>{ref}</td><td>{c.total:.3f}</td><td>{diff}</td>"
            f"<td>{verdict}</td><td>{figure}</td></tr>\n")


def report_page(title: str, intro: str, tables: list[tuple[str, list[str], list[list[str]]]],
                cases: list[CaseEntry], verdict: str) -> str:
    """The report's HTML.

    Args:
        title: the page's title.
        intro: one paragraph under it.
        tables: (title, header, rows) of each comparison table (text cells).
        cases: the cases, in order.
        verdict: the closing line (how many, how long, all feasible or not).

    Returns:
        The page (UTF-8 text).
    """
    parts = ["<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">",
             f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>",
             f"<h1>{html.escape(title)}</h1>", f"<p>{html.escape(intro)}</p>",
             f"<p><b>{html.escape(verdict)}</b></p>", "<h2>Tables</h2>"]
    for name, header, rows in tables:
        parts += [f"<h3>{html.escape(name)}</h3>", _table(header, rows)]
    parts += ["<h2>Cases</h2>", "<table><thead><tr><th class=\"left\">case and files</th>"
              "<th>reference T [s]</th><th>T [s]</th><th>T - reference [s]</th>"
              "<th>re-check</th><th>overview</th></tr></thead><tbody>"]
    parts += [_case_row(c) for c in cases]
    parts += ["</tbody></table>", "</body></html>\n"]
    return "\n".join(parts)
