"""Units: the conversion between user units (the thesis's, SCARA.DAT's) and SI, per quantity.

Users read and write metres, degrees, seconds, newton-metres and kilograms; robopath computes in
radians and SI and converts only at the edges. This module is the mechanism, not the table: each
quantity declares its own :class:`Dimension` where it is defined (a constraint family on its
class, :mod:`robopath.constraints.family`; the path deviation in :mod:`robopath.deviation`) and
registers it here with :func:`register_quantity`. Only the joint position, the base of every
joint quantity, is declared in this module.

A joint's quantities depend on its kind: a revolute (or continuous) joint's are angular (deg,
deg/s, ...; torque in N m), a prismatic joint's linear (m, m/s, ...; force in N). The kind is
written ``"deg"`` or ``"m"`` (:func:`joint_unit`). A quantity of the tip (its acceleration, the
clearance) has one unit whatever the joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

__all__ = ["Dimension", "derivative", "effort", "fixed", "register_quantity",
           "unregister_quantity", "quantities",
           "unit", "csv_unit", "to_user", "to_si", "scale", "joint_unit", "DEGREES_PER_RADIAN",
           "POSITION", "UNIT_SYSTEMS", "array_unit", "angle_to_rad",
           "angles_in_degrees"]

#: The factor from radians to degrees.
DEGREES_PER_RADIAN = 180.0 / math.pi

#: The unit systems: ``user`` (the thesis's: deg, deg/s, ...) and ``si`` (rad, rad/s, ...).
#: A config's ``unit_system`` (:data:`UNIT_SYSTEMS`) names them ``"deg"`` and ``"si"``; every
#: function here takes either name (anything but ``"si"`` is the thesis's system).
SYSTEMS = ("user", "si")

#: The values of a config's top-level ``unit_system`` key: ``"deg"`` (the default, the
#: thesis's units: deg, deg/s, ...) and ``"si"`` (rad, rad/s, ...). Prismatic joints, lengths,
#: efforts and the tip's quantities read the same in both.
UNIT_SYSTEMS = ("deg", "si")

_POWERS = {0: "", 1: "/s", 2: "/s^2", 3: "/s^3", 4: "/s^4"}


@dataclass(frozen=True)
class Dimension:
    """A quantity's units per joint kind (``"deg"``: revolute, ``"m"``: prismatic) and system.

    Attributes:
        user: ``{joint kind: unit}`` in user units (one entry ``"*"`` for a tip quantity).
        si: the same in SI.
        angular: the user unit of a revolute joint's value is degrees where SI has radians
            (the factor :data:`DEGREES_PER_RADIAN`); else the two systems share the value.
    """

    user: dict[str, str]
    si: dict[str, str]
    angular: bool = False

    def unit(self, joint_units: str = "deg", system: str = "user") -> str:
        """The unit of a joint of kind ``joint_units`` (or of the tip) in ``system``."""
        table = self.si if system == "si" else self.user
        return table.get(joint_units, table.get("*", ""))

    def scale(self, joint_units: str = "deg", system: str = "user") -> float:
        """The factor from SI to ``system`` for a joint of kind ``joint_units``."""
        if system != "si" and self.angular and joint_units != "m":
            return DEGREES_PER_RADIAN
        return 1.0


def derivative(order: int) -> Dimension:
    """The ``order``-th time derivative of a joint position (0: the position itself)."""
    p = _POWERS[order]
    return Dimension({"deg": f"deg{p}", "m": f"m{p}"}, {"deg": f"rad{p}", "m": f"m{p}"},
                     angular=True)


def effort() -> Dimension:
    """A joint's effort: torque for a revolute joint [N m], force for a prismatic one [N]."""
    return Dimension({"deg": "N m", "m": "N"}, {"deg": "N m", "m": "N"})


def fixed(symbol: str) -> Dimension:
    """A quantity with one unit whatever the joint and the system (m/s^2 of the tip, W)."""
    return Dimension({"*": symbol}, {"*": symbol})


#: The joint position, the base of every joint quantity [deg | m; SI rad | m].
POSITION = derivative(0)

_QUANTITIES: dict[str, Dimension] = {"position": POSITION}


def register_quantity(name: str, dimension: Dimension) -> None:
    """Declare the units of quantity ``name`` (a constraint family does so when registered)."""
    _QUANTITIES[name] = dimension


def unregister_quantity(name: str) -> None:
    """Forget the units of quantity ``name`` (its family was removed)."""
    if name != "position":
        _QUANTITIES.pop(name, None)


def quantities() -> dict[str, Dimension]:
    """Every registered quantity's dimension (a copy)."""
    return dict(_QUANTITIES)


def _dimension(quantity: str) -> Dimension:
    try:
        return _QUANTITIES[quantity]
    except KeyError:
        raise KeyError(f"no units registered for {quantity!r} (known: "
                       f"{', '.join(sorted(_QUANTITIES))})") from None


def array_unit(joint_units: str) -> str:
    """The unit of a joint's position in robopath's arrays (always SI): ``"rad"`` or ``"m"``."""
    return "m" if joint_units == "m" else "rad"


def angle_to_rad(value: float, system: str = "user") -> float:
    """An angle that is not a joint's (an orientation, an obstacle's rpy) to radians: degrees
    in the thesis's system, radians already under ``unit_system = "si"``."""
    return float(value) if system == "si" else math.radians(float(value))


def angles_in_degrees(value: object, system: str = "user") -> object:
    """An angle setting (a number, a list of numbers; a word such as ``"tangent"`` passes) in
    degrees, from ``system``'s angle unit (the result JSON records angles in degrees; 12
    significant digits, as the limits: 60, not 59.99999999999999)."""
    if system != "si" or isinstance(value, (str, bool)) or value is None:
        return value
    if isinstance(value, (list, tuple)):
        return [angles_in_degrees(v, system) for v in value]
    return float(f"{math.degrees(float(value)):.12g}")


def joint_unit(kind: str) -> str:
    """``"m"`` for a prismatic joint, ``"deg"`` for a revolute or continuous one."""
    return "m" if kind == "prismatic" else "deg"


def unit(quantity: str, joint_units: str = "deg", system: str = "user") -> str:
    """The unit of ``quantity`` for a joint of unit ``"deg"`` or ``"m"`` (or a tip quantity)."""
    return _dimension(quantity).unit(joint_units, system)


def csv_unit(quantity: str, joint_units: str = "deg", system: str = "user") -> str:
    """The unit as written in a CSV column name: ``deg_s2``, ``Nm``, ``m_s``..."""
    return unit(quantity, joint_units, system).replace(" ", "").replace("/", "_").replace("^", "")


def scale(quantity: str, joint_units: str = "deg", system: str = "user") -> float:
    """The factor from SI to ``system`` (180/pi for angular joint quantities in user units)."""
    return _dimension(quantity).scale(joint_units, system)


def _factors(quantity: str, joint_units: Sequence[str] | str, system: str) -> float | np.ndarray:
    dim = _dimension(quantity)
    if isinstance(joint_units, str):
        return dim.scale(joint_units, system)
    return np.array([dim.scale(u, system) for u in joint_units])


def to_user(values: np.ndarray | float, quantity: str,
            joint_units: Sequence[str] | str = "deg", system: str = "user") -> np.ndarray:
    """SI values to ``system``; ``joint_units`` per column (last axis) or one for all."""
    return np.asarray(values, dtype=float) * _factors(quantity, joint_units, system)


def to_si(values: np.ndarray | float, quantity: str,
          joint_units: Sequence[str] | str = "deg", system: str = "user") -> np.ndarray:
    """Values in ``system`` to SI; ``joint_units`` per column (last axis) or one for all."""
    return np.asarray(values, dtype=float) / _factors(quantity, joint_units, system)
