"""A plain (non-editable) install carries urdf/ and configs/ and works without the source tree."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    # Built from a copy without build/ and egg-info folders: a stale build/lib would otherwise
    # leak files that no longer exist into the wheel.
    src = tmp_path_factory.mktemp("src") / "robopath"
    shutil.copytree(ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "out", "*.egg-info", "__pycache__", ".pytest_cache"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "--quiet", "-w", str(out), str(src)], check=True, capture_output=True,
                   text=True, timeout=300)
    return next(out.glob("robopath-*.whl"))


def test_wheel_carries_the_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "robopath/data/urdf/scara.urdf" in names
    for name in ("example1_bezier.toml", "example2_parabolic_knots.toml", "SCARA.DAT"):
        assert f"robopath/data/configs/{name}" in names
    assert "robopath/data/thesis_tables.toml" in names
    for sub in ("robot", "constraints", "optimize", "output"):
        assert f"robopath/{sub}/__init__.py" in names
    # Nothing of the flat layout before the subpackages.
    assert not {"robopath/robot.py", "robopath/constraints.py", "robopath/plots.py",
                "robopath/urdf/scara.urdf"} & names


def test_installed_package_runs_from_any_folder(wheel, tmp_path):
    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--quiet",
                    "--target", str(target), str(wheel)], check=True, capture_output=True,
                   timeout=300)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    # The installed copy comes first on sys.path (ahead of the editable install's finder), and
    # the process runs in a folder with no source tree; the assertion proves which copy ran.
    code = (
        "import sys\n"
        "sys.path.insert(0, sys.argv[1])\n"
        "import robopath.data as d\n"
        "assert str(d.scara_urdf()).startswith(sys.argv[1]), d.scara_urdf()\n"
        "from robopath.cli import main\n"
        "cfg = d.config_path('example1_bezier.toml')\n"
        "sys.exit(main(['check', str(cfg), '--intervals', '2,2,2,2,2,2,2,2', '--quiet']))\n"
    )
    proc = subprocess.run([sys.executable, "-I", "-c", code, str(target)], cwd=elsewhere,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
