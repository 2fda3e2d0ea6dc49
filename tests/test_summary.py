"""The result summary (robopath/output/tables.py) and the renderer registry that lets
``PlanResult.show()`` reach it without robopath/results.py importing the output layer:
the output package registers ``"show"`` on import, the API imports it, the core alone gets a
clear error; the text is the command line's table.
"""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

import robopath as rp
from robopath import results
from robopath.exceptions import RobopathError

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE1 = ROOT / "configs" / "example1_bezier.toml"


@pytest.fixture(scope="module")
def checked() -> rp.PlanResult:
    """Example 1 checked at 1 s intervals (no optimisation: quick)."""
    return rp.check(EXAMPLE1, 1.0)


def test_show_prints_the_registered_summary(checked):
    from robopath.output.tables import result_table, show_summary

    assert results._RENDERERS["show"] is show_summary
    buf = io.StringIO()
    checked.show(buf)
    assert buf.getvalue() == result_table(checked) + "\n"
    assert buf.getvalue().startswith("Example 1, bezier: T = 8.0000 s, ")
    assert buf.getvalue().splitlines()[2].startswith("constraint")


def test_show_goes_through_the_registry(checked, monkeypatch):
    calls = []
    monkeypatch.setitem(results._RENDERERS, "show", lambda r, file: calls.append((r, file)))
    checked.show("stream")
    assert calls == [(checked, "stream")]


def test_show_without_a_renderer_says_what_to_import(checked, monkeypatch):
    monkeypatch.delitem(results._RENDERERS, "show")
    with pytest.raises(RobopathError, match=r"no 'show' renderer .* import robopath\.output"):
        checked.show()


def test_the_core_registers_nothing_and_the_api_registers_show():
    code = ("import sys\n"
            "from robopath import results\n"
            "print(sorted(results._RENDERERS), any(m.startswith('robopath.output') "
            "for m in sys.modules))\n"
            "import robopath.api\n"
            "print(sorted(results._RENDERERS))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == ["[] False",
                                       "['figures', 'html', 'ros_yaml', 'rosbag', 'show']"]


def test_html_summary_has_the_text_rows(checked):
    from robopath.output.tables import result_table, summary_html, summary_rows

    html = summary_html(checked)
    lines, _, rows = summary_rows(checked)
    assert len(result_table(checked).splitlines()) == len(lines) + 2 + len(rows)
    assert html.count("<tr>") == 1 + len(rows)
    assert "binding: " in html and "T = 8.0000 s" in html


def test_a_result_renders_as_html_in_a_notebook_cell():
    r = rp.plan(EXAMPLE1, method="slsqp")
    html = r._repr_html_()
    assert html.startswith("<div class='robopath-summary'>")
    assert "acceleration joint2 [deg/s^2]" in html and "70.000" in html
    assert "acceleration joint2 upper" in html          # the binding limits, as show() gives


@pytest.mark.parametrize("config, golden", [
    (EXAMPLE1, "example1_check.txt"),
    (ROOT / "tests" / "data" / "example1_tip_speed.toml", "example1_tip_speed_check.txt")])
def test_check_prints_the_tables_of_before_the_restructuring(config, golden, capsys):
    """``robopath check`` on 1 s intervals, byte for byte as commit ac6ef45 printed it (the
    files under tests/data were written by that commit): the table's rows, units, digits and
    the violation lines come from the families now."""
    from robopath.cli import main

    assert main(["check", str(config), "--intervals", "1.0"]) == 3
    out, err = capsys.readouterr()
    expected = (ROOT / "tests" / "data" / golden).read_text()    # stdout and stderr, merged
    assert out and out in expected                                # the table, whole
    assert sorted((out + err).splitlines()) == sorted(expected.splitlines())
