"""Joint limits and user units of a robot model.

:class:`JointLimits` gives :class:`~robopath.robot.model.RobotModel` the planned joints' URDF
limits in SI units (unusable ones reported as absent) and the conversions between SI (rad, m)
and the user units of configs and results (deg for revolute joints, m for prismatic ones).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..exceptions import RobopathWarning
from ..units import to_si, to_user

__all__ = ["JointLimits"]


class JointLimits:
    """Limits and units of a :class:`~robopath.robot.model.RobotModel` (a mixin).

    It uses the model's planned joints (``joint_names``, ``joint_kinds``, ``joint_units``), its
    locked joints (``locked``, ``_prismatic``), ``urdf_path`` and the URDF's raw limits
    (``_raw_limits``).
    """

    def urdf_limits(self) -> dict[str, list[tuple[float, float] | None]]:
        """Limits of the planned joints as written in the URDF, in SI units.

        A joint whose limits are all zero (lower = upper = 0, velocity = 0, effort = 0, as in
        example-robot-data's double pendulum) has no usable limits: they are reported as absent,
        with a :class:`RobopathWarning`, never as hard limits. Likewise a zero velocity or effort
        limit alone is treated as absent. Continuous joints have no position limits.

        Returns:
            ``{"position": [...], "velocity": [...], "torque": [...]}``, one ``(lower, upper)``
            pair or ``None`` per planned joint [rad or m, rad/s or m/s, N m or N].
        """
        out: dict[str, list[tuple[float, float] | None]] = {"position": [], "velocity": [],
                                                              "torque": []}
        for name, kind in zip(self.joint_names, self.joint_kinds):
            raw = self._raw_limits.get(name, {})
            lower, upper = raw.get("lower"), raw.get("upper")
            vel, eff = raw.get("velocity"), raw.get("effort")
            ignored = []
            if kind != "continuous" and lower is not None and upper is not None and upper > lower:
                out["position"].append((lower, upper))
            else:
                out["position"].append(None)
                if kind != "continuous" and (lower is not None or upper is not None):
                    ignored.append(f"position [{lower}, {upper}]")
            for key, value in (("velocity", vel), ("torque", eff)):
                if value is not None and value > 0:
                    out[key].append((-value, value))
                else:
                    out[key].append(None)
                    if value is not None:
                        ignored.append(f"{'effort' if key == 'torque' else key} {value}")
            if ignored:
                warnings.warn(f"{self.urdf_path}: joint {name!r} has unusable URDF limits "
                              f"({', '.join(ignored)}); treated as absent", RobopathWarning,
                              stacklevel=2)
        return out

    @property
    def locked_user(self) -> dict[str, float]:
        """The locked joints' positions in user units (deg for revolute joints, m prismatic)."""
        # 12 significant digits: the user's 30 deg comes back as 30, not 29.999999999999996.
        return {n: (v if n in self._prismatic else float(f"{np.degrees(v):.12g}"))
                for n, v in self.locked.items()}

    @property
    def locked_units(self) -> dict[str, str]:
        """The locked joints' user units: ``"m"`` for prismatic joints, ``"deg"`` otherwise."""
        return {n: ("m" if n in self._prismatic else "deg") for n in self.locked}

    def to_user(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., n) in SI to user units: degrees for revolute joints, m for prismatic."""
        return to_user(values, "position", self.joint_units)

    def from_user(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., n) in user units to SI (degrees to radians for revolute joints)."""
        return to_si(values, "position", self.joint_units)
