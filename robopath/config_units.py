"""The unit of a config key's value, in user units: ``robot.payload`` is in kg,
``limits.torque[1][1]`` in N m (N for a prismatic joint), ``path.points[2][0]`` in m (or the
joint's unit on a joint path). Sweep figures label their axes with it (``robot.payload [kg]``).
"""

from __future__ import annotations

import re
from typing import Sequence

from .constraints import families

__all__ = ["key_unit"]

_PART = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")
#: Keys of one fixed unit.
_FIXED = {("robot", "payload"): "kg", ("robot", "gravity"): "m/s^2",
          ("robot", "tip_offset"): "m", ("path", "max_deviation"): "m",
          ("path", "orientation"): "deg", ("optimizer", "initial"): "s",
          ("optimizer", "step"): "s", ("optimizer", "tolerance"): "s",
          ("optimizer", "goal"): "s", ("optimizer", "time_limit"): "s",
          ("optimizer", "feasibility_time_limit"): "s"}


def key_unit(key: str, joint_units: Sequence[str] | None = None,
             joints_curve: bool = False, unit_system: str = "deg") -> str | None:
    """The user unit of ``key``'s value, or None (a count, a name, a choice).

    Args:
        key: a config key with indices (``limits.velocity[0][1]``, ``obstacles[0].rpy[2]``).
        joint_units: the planned joints' ``"deg"`` or ``"m"``; None: revolute joints assumed.
        joints_curve: ``path.curve = "joints"`` (``path.points`` are joint values).
        unit_system: the config's ``"deg"`` or ``"si"`` (angles in rad, rad/s, ...).

    Returns:
        The unit (``"kg"``, ``"deg/s"``...), or None where the value has none.
    """
    unit = _unit(key, joint_units, joints_curve)
    if unit is None or unit_system != "si":
        return unit
    return "rad" + unit[3:] if unit.startswith("deg") else unit


def _unit(key: str, joint_units: Sequence[str] | None, joints_curve: bool) -> str | None:
    """:func:`key_unit` in the thesis's units."""
    head = [m.group(1) for m in _PART.finditer(key) if m.group(1)]
    index = [int(m.group(2)) for m in _PART.finditer(key) if m.group(2)]
    kinds = list(joint_units or [])

    def joint(i: int | None) -> str:
        return kinds[i] if i is not None and 0 <= i < len(kinds) else "deg"

    if not head:
        return None
    section, name = head[0], (head[1] if len(head) > 1 else None)
    if (section, name) in _FIXED:
        return _FIXED[(section, name)]
    if section == "path" and name == "points":
        return joint(index[1] if len(index) > 1 else None) if joints_curve else "m"
    if section == "obstacles" and len(head) > 1:
        return {"position": "m", "size": "m", "rpy": "deg"}.get(head[-1])
    if section == "limits" and name is not None:
        fam = next((f for f in families() if f.name == name), None)
        if fam is None:
            return None
        return fam.unit(joint(index[0] if index else None)) if fam.per_joint else fam.unit("deg")
    return None      # robot.locked.<joint>: its kind is the URDF's; counts, names, choices
