"""Shared fixtures: the repository's folders and problem builders."""

from __future__ import annotations

from pathlib import Path

import pytest

from robopath.config import config_from_dict
from robopath.planner import build_problem

from thesis_data import LIMITS

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "robopath" / "data" / "urdf" / "scara.urdf"
CONFIGS = ROOT / "robopath" / "data" / "configs"


def make_config(points, curve="knots", limits=None, samples=9, **robot):
    """A config dict for the SCARA on ``points`` (user units)."""
    lim = dict(LIMITS if limits is None else limits)
    data = {
        "robot": {"urdf": str(URDF), **robot},
        "path": {"curve": curve, "points": [list(p) for p in points]},
        "limits": {k: ([list(p) for p in v] if isinstance(v, list) else v)
                   for k, v in lim.items()},
    }
    if curve != "knots":
        data["path"]["samples"] = samples
    return data


def make_problem(points, curve="knots", limits=None, **robot):
    """A planner problem for the SCARA on ``points``."""
    return build_problem(config_from_dict(make_config(points, curve, limits, **robot)))


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


def run(capsys, *argv):
    """``robopath`` with these arguments, in this process: (exit code, stdout, stderr)."""
    from robopath.cli import main

    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def one_message(err: str) -> str:
    """Bad input gives one message line, no traceback: that line."""
    assert "Traceback" not in err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("robopath: error: ")
    return lines[0]


def rows_jacobian_fd(nlp, x, rows):
    """The sparse programme's Jacobian rows ``rows`` at ``x`` (dense) and their central
    differences (steps 1e-6 relative): ``(exact, differences)``."""
    import numpy as np

    exact = nlp.jacobian(x).toarray()[rows]
    fd = np.zeros_like(exact)
    for i in range(nlp.nx):
        step = 1e-6 * max(1.0, abs(x[i]))
        up, down = x.copy(), x.copy()
        up[i] += step
        down[i] -= step
        fd[:, i] = (nlp.evaluate(up)[0][rows] - nlp.evaluate(down)[0][rows]) / (2 * step)
    return exact, fd
