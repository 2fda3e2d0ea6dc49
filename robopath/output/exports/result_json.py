"""``result.json``: the contract's result file, portable between machines."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
from pathlib import Path
from typing import Any

from ...results import PlanResult, finite_json
from ...robot import erd
from .registry import register

__all__ = ["portable_json"]


@register("result.json", rank=10)
def portable_json(result: PlanResult, target: Path, robot: Any = None) -> str:
    """The result JSON to be written at ``target``, portable between machines: beside the
    robot's absolute ``urdf`` path it records the path relative to the JSON's folder
    (``urdf_relative``) and the file's SHA-256 (``urdf_sha256``), so that ``plot``, ``animate``
    and ``check`` find the URDF next to a copied result (robopath.output.rebuild) and say when
    the file found is not the one planned with; for a robot of example-robot-data's
    (``urdf = "erd:NAME"``) also the package's version (``example_robot_data_version``) and
    the robot's name (``example_robot_data_name``)."""
    data = result.to_dict()
    desc = data.get("robot")
    if isinstance(desc, dict) and isinstance(desc.get("urdf"), str):
        urdf = Path(desc["urdf"])
        with contextlib.suppress(OSError, ValueError):
            desc["urdf_relative"] = Path(os.path.relpath(urdf.resolve(),
                                                         Path(target).resolve().parent)
                                         ).as_posix()
        with contextlib.suppress(OSError):
            desc["urdf_sha256"] = hashlib.sha256(urdf.read_bytes()).hexdigest()
        desc.update(erd.provenance(urdf))  # a robot of example-robot-data's: its version
    return json.dumps(finite_json(data), indent=2, allow_nan=False) + "\n"
