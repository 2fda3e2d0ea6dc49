"""The planned motion as an object: ``r.trajectory`` (Ruckig's ``at_time``, toppra's ``traj(t)``).

Always SI, whatever the config's units: positions [rad] (revolute joints) or [m] (prismatic),
velocities [rad/s, m/s], accelerations [rad/s^2, m/s^2] and jerks [rad/s^3, m/s^3]. Times
outside ``[0, T]`` are a :class:`ValueError` naming T (an extrapolated cubic goes anywhere: a
5.85 s trajectory at t = 10 s read -16 rad), unless ``clamp=True`` asks for the end states::

    traj = r.trajectory
    s = traj.at_time(1.5)           # s.position, s.velocity, s.acceleration, s.jerk: (J,)
    s = traj.at_time(np.linspace(0, traj.duration, 100))     # each (100, J)
    table = traj.sample(0.004)      # 250 Hz: robopath.sampling.SampledTrajectory
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sampling import SampledTrajectory, sample_times
from .spline import JointSpline

__all__ = ["State", "Trajectory", "SI_UNITS"]

#: The SI unit of each quantity, by joint kind.
SI_UNITS = {"revolute": ("rad", "rad/s", "rad/s^2", "rad/s^3"),
            "prismatic": ("m", "m/s", "m/s^2", "m/s^3")}


@dataclass(frozen=True)
class State:
    """The joints' state at one time, (J,), or at k times, (k, J) [SI].

    Attributes:
        time: the time(s) [s].
        position: [rad or m].
        velocity: [rad/s or m/s].
        acceleration: [rad/s^2 or m/s^2].
        jerk: [rad/s^3 or m/s^3] (piecewise constant: at a knot, the following span's; at T,
            the last span's).
    """

    time: float | np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray


class Trajectory:
    """A planned trajectory of the planned joints, in SI.

    Args:
        spline: the joint spline [rad, m] in time [s].
        joint_names: the planned joints' URDF names.
        joint_kinds: ``"revolute"`` or ``"prismatic"`` per joint.
        unit_system: the result's (``"deg"`` or ``"si"``): the units of the files that
            :meth:`sample`'s table writes; the arrays here are SI whatever it is.
    """

    def __init__(self, spline: JointSpline, joint_names: list[str],
                 joint_kinds: list[str], unit_system: str = "deg") -> None:
        self._spline = spline
        self.unit_system = unit_system
        self.joint_names = list(joint_names)
        self.joint_kinds = ["prismatic" if k == "prismatic" else "revolute" for k in joint_kinds]

    @property
    def duration(self) -> float:
        """T [s]."""
        return self._spline.duration

    @property
    def units(self) -> dict[str, list[str]]:
        """Per quantity, each joint's SI unit (``{"position": ["rad", "rad"], ...}``)."""
        return {q: [SI_UNITS[k][i] for k in self.joint_kinds]
                for i, q in enumerate(("position", "velocity", "acceleration", "jerk"))}

    def __repr__(self) -> str:
        return (f"Trajectory(duration={self.duration:.6g} s, joints={self.joint_names}, SI "
                "units)")

    def at_time(self, t: float | np.ndarray, *, clamp: bool = False) -> State:
        """Position, velocity, acceleration and jerk at ``t``.

        Args:
            t: a time or an array of times [s], within ``[0, T]``.
            clamp: take times outside ``[0, T]`` as the nearest end (at rest there) instead
                of refusing them.

        Returns:
            The :class:`State`: each (J,) for a scalar ``t``, else (len(t), J) [SI].

        Raises:
            ValueError: a time outside ``[0, T]`` (without ``clamp``) or not finite.
        """
        tt = np.asarray(t, dtype=float)
        if tt.ndim > 1:
            raise ValueError(f"at_time: give a time or a 1-D array of times, got shape "
                             f"{tt.shape}")
        if not np.all(np.isfinite(tt)):
            raise ValueError(f"at_time: times must be finite numbers [s], got {t!r}")
        T = self.duration
        if clamp:
            tt = np.clip(tt, 0.0, T)
        elif tt.size and (float(np.min(tt)) < 0.0 or float(np.max(tt)) > T):
            bad = float(np.min(tt)) if float(np.min(tt)) < 0.0 else float(np.max(tt))
            raise ValueError(f"at_time: t = {bad:.9g} s is outside the trajectory's [0, T] = "
                             f"[0, {T:.9g}] s (clamp=True takes the end states)")
        sp = self._spline
        scalar = tt.ndim == 0
        flat = np.atleast_1d(tt).reshape(-1)
        q, v, a = sp.state(flat)
        j = np.atleast_2d(sp(flat, order=3))
        if scalar:
            return State(float(tt), q[0], v[0], a[0], j[0])
        return State(tt, q, v, a, j)

    def sample(self, dt: float) -> SampledTrajectory:
        """The trajectory at ``0, dt, 2 dt, ...`` and ``T`` (as ``robopath plan --dt``).

        Args:
            dt: the sample period [s], > 0.

        Returns:
            The samples (SI arrays; its CSV and NPZ files in the result's unit system:
            degrees for revolute joints, or radians under SI; m for prismatic ones, as
            ``plan --dt`` writes them).

        Raises:
            ConfigError: a bad ``dt``, or more than ``sampling.MAX_ROWS`` rows.
        """
        t = sample_times(self.duration, dt)
        q, v, a = self._spline.state(t)
        return SampledTrajectory(t, q, v, a, float(dt), list(self.joint_names),
                                 list(self.joint_kinds), self.unit_system)
