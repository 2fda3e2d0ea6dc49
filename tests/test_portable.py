"""Result files portable between machines: the URDF is found next to a copied result."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from robopath.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _planned(tmp_path: Path) -> Path:
    """A plan whose URDF sits in a project folder; returns the result JSON's path."""
    project = tmp_path / "project"
    (project / "urdf").mkdir(parents=True)
    shutil.copy(ROOT / "urdf" / "scara.urdf", project / "urdf" / "scara.urdf")
    cfg = (ROOT / "configs" / "example1_bezier.toml").read_text(encoding="utf-8")
    cfg = cfg.replace('method = "hooke-jeeves"', 'method = "slsqp"')
    (project / "config.toml").write_text(cfg.replace("../urdf/scara.urdf", "urdf/scara.urdf"),
                                         encoding="utf-8")
    (project / "out").mkdir()
    assert main(["plan", str(project / "config.toml"), "--json",
                 str(project / "out" / "result.json"), "--quiet"]) == 0
    return project / "out" / "result.json"


def test_a_copied_result_finds_its_urdf_beside_it(tmp_path, capsys):
    rjson = _planned(tmp_path)
    data = json.loads(rjson.read_text(encoding="utf-8"))
    assert data["robot"]["urdf_relative"] == "../urdf/scara.urdf"
    assert len(data["robot"]["urdf_sha256"]) == 64
    moved = tmp_path / "elsewhere"
    shutil.copytree(tmp_path / "project", moved)
    shutil.rmtree(tmp_path / "project")                 # the absolute path is gone
    capsys.readouterr()
    html = tmp_path / "anim.html"
    assert main(["animate", str(moved / "out" / "result.json"), "--html", str(html),
                 "--fps", "2"]) == 0, capsys.readouterr().err
    assert html.stat().st_size > 1000


def test_a_changed_urdf_is_named(tmp_path, capsys):
    rjson = _planned(tmp_path)
    urdf = tmp_path / "project" / "urdf" / "scara.urdf"
    urdf.write_text(urdf.read_text(encoding="utf-8") + "\n<!-- edited -->\n", encoding="utf-8")
    html = tmp_path / "anim.html"
    from robopath.exceptions import RobopathWarning

    with pytest.warns(RobopathWarning, match="not the file this result was planned with"):
        assert main(["animate", str(rjson), "--html", str(html), "--fps", "2"]) == 0


def test_without_the_urdf_anywhere_the_message_names_it(tmp_path, capsys):
    rjson = _planned(tmp_path)
    shutil.rmtree(tmp_path / "project" / "urdf")
    capsys.readouterr()
    assert main(["animate", str(rjson), "--html", str(tmp_path / "a.html")]) == 2
    err = capsys.readouterr().err
    assert "robot.urdf" in err and "Traceback" not in err, err
