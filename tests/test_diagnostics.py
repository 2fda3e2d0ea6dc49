"""Arm diagnostics that tell the truth (issue #21, part 7): suggestions that are accepted values,
readable planes, ``info --tip/--tip-offset``, and robopath's one-line errors from the API."""

from __future__ import annotations

import re

import numpy as np
import pytest

import robopath as rp
from conftest import CONFIGS
from robopath.cli import main
from robopath.robot.plane import axis_label

EXAMPLE1 = CONFIGS / "example1_bezier.toml"
URDF = CONFIGS.parent / "urdf" / "scara.urdf"


def test_the_plane_a_message_suggests_is_accepted(tmp_path, capsys):
    cfg = tmp_path / "xz.toml"
    text = EXAMPLE1.read_text().replace('"../urdf/scara.urdf"', f'"{URDF}"')
    cfg.write_text(text.replace("[robot]", '[robot]\nplane = "xz"'))
    assert main(["plan", str(cfg), "--optimizer", "slsqp", "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "robot.plane = 'xz' is not the arm's plane: its joints turn about z [0.0, 0.0, 1.0]" \
        in err
    suggested = re.findall(r'robot\.plane = "([^"]+)" \(or a sign variant such as "([^"]+)"\)',
                           err)
    assert suggested == [("xy", "x-y")]
    for value in suggested[0]:          # both plan
        cfg.write_text(text.replace("[robot]", f'[robot]\nplane = "{value}"'))
        assert main(["plan", str(cfg), "--optimizer", "slsqp", "--quiet"]) == 0, value
        capsys.readouterr()


def test_tilted_directions_print_without_negative_zeros():
    v = np.array([-1e-17, 0.9553, 0.2955])
    assert axis_label(v) == "(0, 0.955, 0.295)"
    assert axis_label(np.array([0.0, 0.0, -1.0])) == "-z"


def test_info_takes_the_tip_and_its_offset(capsys):
    assert main(["info", "erd:ur5", "--tip", "tool0", "--tip-offset", "0,0,0.1"]) == 0
    assert "tip frame: tool0 + [0, 0, 0.1] m in it;" in capsys.readouterr().out
    assert main(["info", "erd:ur5", "--tip", "nosuch"]) == 2
    err = capsys.readouterr().err
    assert "--tip: no frame named 'nosuch'" in err and "robot.tip" not in err
    assert main(["info", "erd:ur5", "--tip-offset", "0,0"]) == 2
    assert capsys.readouterr().err.strip() == ("robopath: error: --tip-offset: expected X,Y,Z "
                                               "[m], got '0,0'")


@pytest.mark.parametrize("intervals, words", [
    ("1,2,3", "expected a number or a list of numbers [s], got '1,2,3'"),
    ([1, "a"], "expected a number or a list of numbers [s], got [1, 'a']"),
    ([[1, 2], [3, 4]], "expected a number or a flat list of numbers [s], got an array of "
                       "shape (2, 2)"),
    (True, "expected a number or a list of numbers [s], got True"),
])
def test_api_type_errors_are_robopaths_one_line_errors(intervals, words):
    r = rp.check(str(EXAMPLE1), 2.0)
    with pytest.raises(rp.RobopathError) as info:
        rp.check(r, intervals)
    assert str(info.value) == f"intervals: {words}"
    assert "\n" not in str(info.value)
