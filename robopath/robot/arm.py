"""The :class:`Arm` protocol: what the planner, the constraints and the outputs need of a robot.

:class:`~robopath.robot.model.RobotModel` (any serial URDF arm on Pinocchio, with the
closed-form 2R and 3R fast paths where they apply) implements it; another arm model (a
closed-form one, a different dynamics library) only has to provide these members (the planner,
the constraints, the results and the outputs use nothing else; the IK choice of an ``elbow =
"auto"`` is read from ``elbow_used`` where the arm sets it). Everything is
SI: joint values in rad (revolute) or m (prismatic), torques in N m (forces in N).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol, Sequence, runtime_checkable

import numpy as np

from .plane import PlanarGeometry
from .visuals import VisualGeometry

__all__ = ["Arm"]


@runtime_checkable
class Arm(Protocol):
    """A serial arm with N planned joints.

    Attributes:
        n_joints: number of planned joints N.
        joint_names: their names, root to tip.
        joint_kinds: ``"revolute"``, ``"continuous"`` or ``"prismatic"`` per joint.
        joint_units: ``"deg"`` or ``"m"`` per joint (the user units).
        geometry: the plane of a planar arm (None for a non-planar arm).
        locked: the locked joints' positions [rad, m].
        clearance_model: the distances to the obstacles (None without obstacles).
        dynamics2r: the identified closed-form 2R dynamics, where the arm has it (else None).
        torque_derivative_method: how torque derivatives are taken (``"pinocchio"``, or
            ``"finite differences"`` where Pinocchio refuses: mimic joints).
        elbow_used: the IK branch the last knots were solved on (None before any).
    """

    name: str
    urdf_path: Path
    n_joints: int
    joint_names: list[str]
    joint_kinds: list[str]
    joint_units: list[str]
    geometry: PlanarGeometry | None
    tip_name: str
    tip_offset: list[float] | None
    payload: float
    gravity: np.ndarray
    locked: dict[str, float]
    locked_user: dict[str, float]
    locked_units: dict[str, str]
    mimics: dict[str, Any]
    locked_mimics: list[str]
    followers: dict[str, Any]
    clearance_model: Any
    dynamics2r: Any
    torque_derivative_method: str
    elbow_used: str | None

    def tip_world(self, theta: np.ndarray) -> np.ndarray:
        """The tip's world position, (k, 3) [m]."""

    def tip_height(self, theta: np.ndarray) -> float:
        """The tip's coordinate along the plane's normal [m] (planar arms)."""

    def orientation(self, theta: np.ndarray) -> np.ndarray:
        """The tip frame's angle in the plane, (k,) [rad] (planar arms)."""

    def joint_points(self, theta: np.ndarray) -> np.ndarray:
        """The planned joints' and the tip's positions, (k, N + 1, d) [m]."""

    def full_configurations(self, theta: np.ndarray) -> np.ndarray:
        """Configurations of the whole model (locked joints at their values) for drawing."""

    def visuals(self, package_dirs: Sequence[str]) -> list[VisualGeometry]:
        """The arm's visual geometry as plain data, for drawing (:mod:`robopath.robot.visuals`)."""

    def visual_placements(self, visuals: Sequence[VisualGeometry],
                          theta: np.ndarray) -> np.ndarray:
        """The visuals' world placements for planned joint values, (k, len(visuals), 4, 4) [m]."""

    def forward_kinematics(self, theta: np.ndarray) -> np.ndarray:
        """Tip position, (k, 2) plane or (k, 3) world coordinates [m]."""

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """d(tip)/d(joints), (k, d, N)."""

    def inverse_kinematics(self, points: np.ndarray, elbow: str = "positive",
                           previous: np.ndarray | None = None,
                           orientation: np.ndarray | None = None,
                           position_limits: Sequence | None = None) -> np.ndarray:
        """Joint knots (k, N) for Cartesian knots (k, 2) in the plane."""

    def torques(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                method: str = "pinocchio") -> np.ndarray:
        """Joint torques (k, N) [N m, N], gravity included."""

    def torque_derivatives(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                           method: str = "pinocchio"
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The torques' derivatives in the joint positions, velocities, accelerations, each
        (k, N, N)."""

    def tip_velocity(self, theta: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
        """The tip's linear velocity, (k, d) [m/s]."""

    def tip_acceleration_derivatives(self, theta: np.ndarray, dtheta: np.ndarray,
                                     ddtheta: np.ndarray
                                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The closed-form tip acceleration's derivatives, or None where there is none."""

    def tip_acceleration(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                         method: str = "pinocchio") -> np.ndarray:
        """The tip's linear acceleration (k, d) [m/s^2]."""

    def locked_torques(self, theta: np.ndarray, dtheta: np.ndarray,
                       ddtheta: np.ndarray) -> np.ndarray:
        """The locked joints' holding torques (k, L) [N m, N]."""

    def urdf_limits(self) -> dict[str, list[tuple[float, float] | None]]:
        """Position, velocity and torque limits per planned joint from the robot description."""

    def to_user(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., N) to user units."""

    def from_user(self, values: np.ndarray) -> np.ndarray:
        """Joint values (..., N) from user units."""

    def describe(self) -> dict[str, Any]:
        """The arm as plain data (``robopath info``)."""
