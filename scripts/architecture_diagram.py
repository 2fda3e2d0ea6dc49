"""Draw docs/architecture.md's layer diagram from the real imports (Mermaid).

The layers and the import scan are the architecture test's (tests/test_layers.py): one node per
layer with its modules, one arrow per pair of layers that has imports between them, labelled
with how many imports (module to module, every import statement counted). Run it to refresh
the diagram::

    .venv/bin/python scripts/architecture_diagram.py --write

tests/test_layers.py checks that the diagram in docs/architecture.md is the one this draws.
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import test_layers as layers  # noqa: E402

DOC = ROOT / "docs" / "architecture.md"
BEGIN, END = "<!-- diagram:begin -->", "<!-- diagram:end -->"


def diagram() -> str:
    """The Mermaid block."""
    graph = layers.import_graph(layers.PKG)
    members: dict[int, list[str]] = {}
    for name in sorted(graph):
        members.setdefault(layers.layer(name), []).append(name)
    edges: Counter[tuple[int, int]] = Counter()
    inside: Counter[int] = Counter()
    for name, targets in graph.items():
        for t in targets:
            a, b = layers.layer(name), layers.layer(t)
            if a == b:
                inside[a] += 1
            else:
                edges[a, b] += 1
    lines = ["```mermaid", "flowchart TD"]
    for k in sorted(members, reverse=True):
        short = sorted({_short(m) for m in members[k]})
        text = ", ".join(short)
        lines.append(f'  L{k}["<b>{k} {layers.LAYER_NAMES[k]}</b><br/>{_wrap(text)}'
                     f'<br/><i>{inside[k]} import{"" if inside[k] == 1 else "s"} within</i>"]')
    for (a, b), n in sorted(edges.items(), key=lambda e: (-e[0][0], -e[0][1])):
        lines.append(f"  L{a} -->|{n}| L{b}")
    lines.append("```")
    return "\n".join(lines)


def _short(name: str) -> str:
    """``robopath.output.tables`` -> ``output/*`` for the packages, else the module's name."""
    parts = name.split(".")
    if len(parts) > 1 and parts[1] in ("output", "optimize", "constraints", "robot", "curves"):
        return f"{parts[1]}/*"
    return parts[-1] if len(parts) > 1 else "robopath"


def _wrap(text: str, width: int = 60) -> str:
    out, line = [], ""
    for word in text.split(" "):
        if line and len(line) + len(word) > width:
            out.append(line.rstrip())
            line = ""
        line += word + " "
    out.append(line.rstrip())
    return "<br/>".join(out)


def current() -> str:
    """The diagram now in docs/architecture.md."""
    text = DOC.read_text(encoding="utf-8")
    return text[text.index(BEGIN) + len(BEGIN):text.index(END)].strip()


def main() -> None:
    block = diagram()
    if "--write" in sys.argv:
        text = DOC.read_text(encoding="utf-8")
        head, tail = text[:text.index(BEGIN) + len(BEGIN)], text[text.index(END):]
        DOC.write_text(f"{head}\n{block}\n{tail}", encoding="utf-8")
    else:
        print(block)


if __name__ == "__main__":
    main()
