"""Joint power: the signed mechanical power of each joint's drive, ``tau_j qdot_j``; sampled.

Motors and drives are rated in watts: ``[limits] power = [[lower, upper], ...]`` [W] bounds each
planned joint's power, ``tau qdot`` for a revolute joint (RNEA's torque [N m] times the joint
velocity [rad/s]) and ``f ddot`` for a prismatic one (force [N] times velocity [m/s]). It is
negative while the joint brakes (the drive absorbs energy), so a drive that cannot feed energy
back is given a lower limit near zero. Evaluated only where limited.

Its derivatives follow from the torque's (Pinocchio's ``computeRNEADerivatives``) by the
product rule: ``d(tau_j v_j) = v_j d tau_j + tau_j d v_j``.
"""

from __future__ import annotations

import numpy as np

from ..units import fixed
from .family import Panel, SampledFamily, register
from .torque import Torque

__all__ = ["Power"]


@register
class Power(SampledFamily):
    """Joint mechanical power ``tau_j qdot_j`` [W], a [lower, upper] pair per joint."""

    name = "power"

    magnitudes = {"deg": (1e-6, 1e9), "m": (1e-6, 1e9)}
    order = 55                      # after torque: a per-joint quantity of the drives
    dimension = fixed("W")
    #: Without gravity torque scales as 1/s^2 and velocity as 1/s under a stretch s.
    time_power = 3
    #: Power is zero at rest: a range that excludes zero forbids the motion's start.
    must_allow_zero = True
    #: Linear in the accelerations (torque is): no second derivative along them alone; the
    #: cross terms with the velocities come from differencing along q and v.
    second_order = ("q", "v")
    plot = Panel("joint_power.png", "power", 9, "joint power")
    #: Evaluated only where limited (it would cost every evaluation and mean nothing).
    reported_unlimited = False

    def columns(self, robot, q, v, a, tip_method):
        return robot.torques(q, v, a, method=tip_method) * np.asarray(v, dtype=float)

    def derivative_note(self, robot, tip_method):
        return Torque().derivative_note(robot, tip_method) + " (times q-dot: the product rule)"

    def derivatives(self, robot, q, v, a, tip_method):
        q, v, a = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, v, a))
        tau = robot.torques(q, v, a, method=tip_method)                      # (k, J)
        dq, dv, da = robot.torque_derivatives(q, v, a, method=tip_method)    # (k, J, J)
        scale = v[:, :, None]
        dv_power = scale * dv
        J = v.shape[1]
        dv_power[:, np.arange(J), np.arange(J)] += tau
        return scale * dq, dv_power, scale * da
