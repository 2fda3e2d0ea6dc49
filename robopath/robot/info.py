"""``robopath info``: an arm described as plain data (:meth:`Description.describe`) and as text.

:class:`Description` gives :class:`~robopath.robot.model.RobotModel` its ``describe()`` (the
JSON of ``robopath info --json``, and the robot entry of a result); :func:`describe_text` the
readable lines.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..units import to_user, unit

__all__ = ["Description", "describe_text", "info_text"]


class Description:
    """The arm as plain data (a mixin of :class:`~robopath.robot.model.RobotModel`).

    It uses the model's names, joints, locked joints, mimics, payload, gravity, plane
    (``geometry``, ``planar_error``) and the URDF's raw limits (``_raw_limits``).
    """

    def describe(self) -> dict[str, Any]:
        """The arm as plain data: joints, kinds, locked joints, mimics, plane, reach, limits."""
        g = self.geometry
        out: dict[str, Any] = {
            "name": self.name, "urdf": str(self.urdf_path), "movable": list(self.movable),
            "joints": list(self.joint_names), "joint_kinds": list(self.joint_kinds),
            "joint_units": list(self.joint_units), "tip": self.tip_name,
            "tip_offset": self.tip_offset, "payload": self.payload,
            "locked": self.locked_user, "locked_mimics": list(self.locked_mimics),
            "locked_units": self.locked_units,
            "mimics": {m.joint: {"follows": m.directing, "multiplier": m.multiplier,
                                 "offset": m.offset} for m in self.mimics.values()},
            "gravity": self.gravity.tolist(), "planar": g is not None,
            "branches": [f.as_dict() for f in getattr(self, "forks", [])],
            "tip_problem": getattr(self, "tip_problem", None),
        }
        from . import memory

        source = memory.source_of(str(self.urdf_path))
        if source is not None:       # a model from memory built from (and changed from) a file
            out["model_source"] = source
        if g is None:
            out["not_planar"] = self.planar_error
        else:
            out["plane"] = "".join(g.labels)
            out["plane_axes"] = [g.e1.tolist(), g.e2.tolist()]
            out["plane_labels"] = list(g.labels)
            out["base"] = g.to_plane(np.zeros(3)).tolist()
            out["joint1"] = g.origin.tolist()
            out["reach"] = g.reach
            if g.two_link is not None:
                out["link_lengths"] = [g.two_link.l1, g.two_link.l2]
        limits = {}
        for name, u in zip(self.joint_names, self.joint_units):
            raw = self._raw_limits.get(name, {})
            if raw:  # user units: deg, deg/s (m, m/s for prismatic joints), N m (N)
                limits[name] = {k: (float(to_user(v, "position" if k in ("lower", "upper") else
                                                  "velocity", u)) if k != "effort" else v)
                                for k, v in raw.items()}
        out["urdf_limits"] = limits
        return out


def _limit_text(raw: dict[str, float], joint_unit: str) -> str:
    """URDF limits already in user units (:meth:`Description.describe`)."""
    parts = []
    if "lower" in raw or "upper" in raw:
        lo, up = raw.get("lower"), raw.get("upper")
        parts.append("position [" + ", ".join("-" if v is None else f"{v:.6g}" for v in (lo, up))
                     + f"] {unit('position', joint_unit)}")
    if "velocity" in raw:
        parts.append(f"velocity {raw['velocity']:.6g} {unit('velocity', joint_unit)}")
    if "effort" in raw:
        parts.append(f"effort {raw['effort']:.6g} {unit('torque', joint_unit)}")
    return ", ".join(parts) or "none"


def describe_text(desc: dict[str, Any]) -> str:
    """Readable lines for a :meth:`Description.describe` dict."""
    lines = [f"robot {desc['name']!r} ({desc['urdf']})"]
    planned = desc["joints"]
    kinds = dict(zip(planned, desc["joint_kinds"]))
    units = dict(zip(planned, desc["joint_units"]))
    lines.append("movable joints (root to tip):")
    for name in desc["movable"]:
        if name in planned:
            state = f"planned ({kinds[name]}, {units[name]})"
        else:
            unit = desc.get("locked_units", {}).get(name, "deg")
            state = f"locked at {desc['locked'].get(name, 0.0):g} {unit}"
        lines.append(f"  {name}: {state}")
    for name, m in desc.get("mimics", {}).items():
        state = "locked with it" if name in desc.get("locked_mimics", []) else "moves with it"
        lines.append(f"  {name}: mimic of {m['follows']} (x{m['multiplier']:g} "
                     f"{m['offset']:+g}), {state}")
    offset = desc.get("tip_offset")
    at = f" + [{', '.join(f'{v:g}' for v in offset)}] m in it" if offset else ""
    lines.append(f"tip frame: {desc['tip']}{at}; payload {desc['payload']:g} kg; gravity "
                 f"{desc['gravity']} m/s^2")
    for fork in desc.get("branches", []):
        ends = "; ".join(f"branch {i}: {', '.join(b['ends'])} (joints {', '.join(b['joints'])})"
                         for i, b in enumerate(fork["branches"], 1))
        lines.append(f"tree branches at link {fork['link']}: {ends}")
    if desc.get("tip_problem"):
        lines.append(f"tip: a guess ({desc['tip']}): {desc['tip_problem']}")
    if desc.get("planar"):
        a, b = desc["plane_labels"]
        lines.append(f"plane: ({a}, {b}) — give path points as ({a}, {b}) [m]; "
                     f"e1 = {desc['plane_axes'][0]}, e2 = {desc['plane_axes'][1]}")
        lines.append(f"world origin in the plane: ({desc['base'][0]:.4f}, {desc['base'][1]:.4f}) m; "
                     f"joint 1 at ({desc['joint1'][0]:.4f}, {desc['joint1'][1]:.4f}) m; reach "
                     f"{desc['reach']:.4f} m")
        if "link_lengths" in desc:
            l1, l2 = desc["link_lengths"]
            lines.append(f"2R link lengths: l1 = {l1:.4f} m, l2 = {l2:.4f} m (reachable annulus "
                         f"[{abs(l1 - l2):.4f}, {l1 + l2:.4f}] m from joint 1)")
    else:
        lines.append(f"not planar: {desc.get('not_planar')}")
    lines.append("URDF limits of the planned joints:")
    for name in planned:
        lines.append(f"  {name}: {_limit_text(desc['urdf_limits'].get(name, {}), units[name])}")
    return "\n".join(lines)


def info_text(urdf: str, joints: str | None, plane: str | None, tip: str | None,
              tip_offset: list[float] | None, as_json: bool) -> str:
    """``robopath info``'s output for its options (each checked, named in its message).

    Args:
        urdf: a URDF file, or ``"erd:NAME"`` (``"erd:"``: the names).
        joints: ``"J1,J2,..."`` (default: the first two movable joints).
        plane: the arm's plane (``"xz"``; default: automatic).
        tip: the tip frame; tip_offset: its offset in the frame [m] (None: none).
        as_json: JSON instead of text.
    """
    import json
    from pathlib import Path

    from ..exceptions import ConfigError, JointNameError, RobopathError
    from . import build_robot, erd

    if urdf == erd.PREFIX:  # the names of example-robot-data's robots
        return erd.listing(as_json=as_json)
    names = [j.strip() for j in joints.split(",") if j.strip()] if joints else None
    if plane:
        from .plane import parse_plane

        try:
            parse_plane(plane)
        except ValueError as err:
            raise ConfigError(f"--plane: {err}", plane, field="--plane") from None
    path = erd.resolve(urdf, "URDF") if erd.is_erd(urdf) else Path(urdf)
    where = {"tip": tip, "require_planar": False, "plane": plane, "strict_tip": False,
             "tip_offset": tip_offset}
    try:
        try:
            robot, _ = build_robot(path, joints=names, **where)
        except JointNameError:
            if names is not None:
                raise
            # Fewer than two movable joints: show them all.
            robot, _ = build_robot(path, all_joints=True, **where)
    except RobopathError as err:  # name the options, not the config fields
        raise type(err)(err.message.replace("robot.joints", "--joints")
                        .replace("robot.plane", "--plane").replace("robot.tip_offset",
                                                                   "--tip-offset")
                        .replace("robot.tip", "--tip"), err.value) from None
    desc = robot.describe()
    return json.dumps(desc, indent=2) if as_json else describe_text(desc)
