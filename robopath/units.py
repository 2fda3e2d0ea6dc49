"""The one unit table: user units (the thesis's, SCARA.DAT's) against SI, per quantity and joint kind.

Users read and write metres, degrees, seconds, newton-metres and kilograms; robopath computes in
radians and SI and converts only at the edges, with this table. A revolute joint's quantities are
angular (deg, deg/s, deg/s^2, deg/s^3; torque in N m), a prismatic joint's linear (m, m/s, m/s^2,
m/s^3; force in N).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = ["JOINT_QUANTITIES", "unit", "csv_unit", "to_user", "to_si", "scale", "joint_unit",
           "TIP_UNITS"]

#: The per-joint quantities, in the order of tables and CSV columns.
JOINT_QUANTITIES = ("position", "velocity", "acceleration", "jerk", "torque")

_UNITS = {
    "deg": {"position": "deg", "velocity": "deg/s", "acceleration": "deg/s^2",
            "jerk": "deg/s^3", "torque": "N m"},
    "m": {"position": "m", "velocity": "m/s", "acceleration": "m/s^2", "jerk": "m/s^3",
          "torque": "N"},
}

#: Units of the tip's quantities.
TIP_UNITS = {"tip_acceleration": "m/s^2", "tip_speed": "m/s", "clearance": "m",
             "path_deviation": "m"}


def joint_unit(kind: str) -> str:
    """``"m"`` for a prismatic joint, ``"deg"`` for a revolute or continuous one."""
    return "m" if kind == "prismatic" else "deg"


def unit(quantity: str, joint_units: str = "deg") -> str:
    """The user unit of ``quantity`` for a joint of unit ``"deg"`` or ``"m"`` (or a tip quantity)."""
    if quantity in TIP_UNITS:
        return TIP_UNITS[quantity]
    return _UNITS[joint_units][quantity]


def csv_unit(quantity: str, joint_units: str = "deg") -> str:
    """The unit as written in a CSV column name: ``deg_s2``, ``Nm``, ``m_s``..."""
    return unit(quantity, joint_units).replace(" ", "").replace("/", "_").replace("^", "")


def scale(quantity: str, joint_units: str = "deg") -> float:
    """The factor from SI to user units (180/pi for angular joint quantities, else 1)."""
    if quantity in TIP_UNITS or quantity == "torque" or joint_units == "m":
        return 1.0
    return 180.0 / math.pi


def to_user(values: np.ndarray | float, quantity: str,
            joint_units: Sequence[str] | str = "deg") -> np.ndarray:
    """SI values to user units; ``joint_units`` per column (last axis) or one for all."""
    if isinstance(joint_units, str):
        return np.asarray(values, dtype=float) * scale(quantity, joint_units)
    factors = np.array([scale(quantity, u) for u in joint_units])
    return np.asarray(values, dtype=float) * factors


def to_si(values: np.ndarray | float, quantity: str,
          joint_units: Sequence[str] | str = "deg") -> np.ndarray:
    """User values to SI; ``joint_units`` per column (last axis) or one for all."""
    if isinstance(joint_units, str):
        return np.asarray(values, dtype=float) / scale(quantity, joint_units)
    factors = np.array([scale(quantity, u) for u in joint_units])
    return np.asarray(values, dtype=float) / factors
