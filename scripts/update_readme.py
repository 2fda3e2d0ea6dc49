"""Refresh the README's generated parts from fresh runs: the thesis comparison and the worked
example's output. Nothing in those parts is typed by hand.

Usage: .venv/bin/python scripts/update_readme.py [--only thesis|example]

- The thesis comparison: ``robopath reproduce --markdown`` writes docs/thesis_comparison.md,
  copied between the README's ``<!-- reproduce:begin -->`` and ``<!-- reproduce:end -->``.
- The worked example: the ```sh block between ``<!-- worked-example:begin -->`` and
  ``<!-- worked-example:end -->`` starts with one ``$ robopath ...`` line; that command runs in
  a temporary copy of configs/ and urdf/ (so nothing is written into the repository) and its
  stdout, then its stderr, replace the lines below it.

A part whose fresh text differs from the old only in timings (:func:`normalise`: "0.062 s"
after the evaluation count, "54 optimisations in 6.0 s") is left as it is, so a second run
leaves the README unchanged. tests/test_docs_blocks.py checks the worked example against a
fresh run with the same functions.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
TABLE = ROOT / "docs" / "thesis_comparison.md"

EXAMPLE = re.compile(r"(<!-- worked-example:begin -->\n```sh\n)(.*?)"
                     r"(```\n<!-- worked-example:end -->)", re.S)
THESIS = re.compile(r"<!-- reproduce:begin -->.*?<!-- reproduce:end -->", re.S)

#: The timings in generated text (each replaced by "<t> s" when comparing).
TIMINGS = (re.compile(r"(\d+ evaluations?, )\d+(?:\.\d+)? s"),
           re.compile(r"(optimisations in )\d+(?:\.\d+)? s"))


INTERVALS = re.compile(r"(?m)^(intervals \[s\]: )(\S+)$")


def normalise(text: str) -> str:
    """The text with its run times replaced by ``<t> s`` and the printed intervals cut to 6
    significant digits (their last digits depend on the machine's floating-point kernels;
    the README shows every digit of the run that wrote it)."""
    for pattern in TIMINGS:
        text = pattern.sub(r"\g<1><t> s", text)
    return INTERVALS.sub(lambda m: m.group(1) + ",".join(
        f"{float(x):.6g}" for x in m.group(2).split(",")), text)


def example_block(readme: str) -> tuple[str, str]:
    """The worked example's command (after ``$ ``) and its shown output.

    Raises:
        ValueError: the markers or the ``$ `` line are missing.
    """
    found = EXAMPLE.search(readme)
    if found is None:
        raise ValueError("README.md has no ```sh block between <!-- worked-example:begin --> "
                         "and <!-- worked-example:end -->")
    first, _, shown = found.group(2).partition("\n")
    if not first.startswith("$ robopath "):
        raise ValueError(f"the worked example's first line is not '$ robopath ...': {first!r}")
    return first[2:], shown


def copy_inputs(target: Path) -> Path:
    """Copy what the documented commands read (configs/, urdf/, notebooks/; links followed)
    into ``target`` and return it."""
    for name in ("configs", "urdf", "notebooks"):
        if (ROOT / name).exists():
            shutil.copytree(ROOT / name, target / name, symlinks=False)
    return target


def run_command(command: str, cwd: Path) -> tuple[int, str]:
    """Run a documented ``robopath ...`` command with this Python in ``cwd``.

    Returns:
        The exit code and the text shown: stdout, then stderr.
    """
    argv = shlex.split(command)
    if argv[0] != "robopath":
        raise ValueError(f"not a robopath command: {command!r}")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])]),
        OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, "-m", "robopath", *argv[1:]], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    return done.returncode, done.stdout + done.stderr


def with_example(readme: str, output: str) -> str:
    """``readme`` with the worked example's shown output replaced by ``output`` (unless they
    differ in timings only)."""
    command, shown = example_block(readme)
    output = output.rstrip("\n") + "\n"
    if normalise(output) == normalise(shown):
        return readme
    return EXAMPLE.sub(lambda m: f"{m.group(1)}$ {command}\n{output}{m.group(3)}", readme,
                       count=1)


def with_thesis(readme: str, table: str) -> str:
    """``readme`` with the comparison between the reproduce markers replaced by ``table``."""
    block = "<!-- reproduce:begin -->\n" + table + "<!-- reproduce:end -->"
    return THESIS.sub(lambda _: block, readme, count=1)


def refresh_thesis() -> int:
    """Run ``robopath reproduce --markdown`` and update docs/thesis_comparison.md (unless only
    its timing changed); return the exit code."""
    from robopath.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        fresh = Path(tmp) / "thesis_comparison.md"
        code = main(["reproduce", "--quiet", "--markdown", str(fresh)])
        text = fresh.read_text()
    old = TABLE.read_text() if TABLE.exists() else ""
    if normalise(text) != normalise(old):
        TABLE.write_text(text)
    return code


def main_(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", choices=["thesis", "example"], help="refresh one part only")
    args = parser.parse_args(argv)
    code = 0
    text = README.read_text()
    if args.only != "example":
        code = refresh_thesis()
        text = with_thesis(text, TABLE.read_text())
    if args.only != "thesis":
        command, _ = example_block(text)
        with tempfile.TemporaryDirectory() as tmp:
            status, output = run_command(command, copy_inputs(Path(tmp)))
        if status != 0:
            print(f"update_readme: {command!r} exited {status}:\n{output}", file=sys.stderr)
            return status
        text = with_example(text, output)
    if text != README.read_text():
        README.write_text(text)
    return code


if __name__ == "__main__":
    sys.exit(main_())
