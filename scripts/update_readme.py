"""Refresh the README's thesis comparison from a fresh `robopath reproduce` run.

Usage: .venv/bin/python scripts/update_readme.py
It writes docs/thesis_comparison.md (robopath reproduce --markdown) and copies it between the
README's `<!-- reproduce:begin -->` and `<!-- reproduce:end -->` markers.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from robopath.cli import main

ROOT = Path(__file__).resolve().parent.parent


def main_() -> int:
    table = ROOT / "docs" / "thesis_comparison.md"
    code = main(["reproduce", "--quiet", "--markdown", str(table)])
    readme = ROOT / "README.md"
    text = readme.read_text()
    block = "<!-- reproduce:begin -->\n" + table.read_text() + "<!-- reproduce:end -->"
    text = re.sub(r"<!-- reproduce:begin -->.*?<!-- reproduce:end -->", lambda _: block, text,
                  flags=re.S)
    readme.write_text(text)
    return code


if __name__ == "__main__":
    sys.exit(main_())
