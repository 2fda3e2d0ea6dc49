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
