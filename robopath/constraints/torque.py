"""Joint torque (eq. 4.15): Pinocchio's RNEA on the robot model, gravity included; sampled."""

from __future__ import annotations

from ..units import effort
from .family import Panel, SampledFamily, register

__all__ = ["Torque"]


@register
class Torque(SampledFamily):
    """Joint torque [N m] (force [N] for a prismatic joint)."""

    name = "torque"

    magnitudes = {"deg": (1e-6, 1e7), "m": (1e-6, 1e8)}
    order = 50
    dimension = effort()
    time_power = 2
    scara_dat = True
    from_urdf = True
    toppra = "torque"
    plot = Panel("joint_torques.png", "torques", 5, "joint torque", linear_axis="joint force")

    derivative_method = "Pinocchio's computeRNEADerivatives"
    #: RNEA is linear in the accelerations: the Hessian needs differences along q and v only.
    second_order = ("q", "v")

    def columns(self, robot, q, v, a, tip_method):
        # The optimisers (tip_method "closed-form") use the identified 2R closed form where
        # the arm has one; the independent re-check ("pinocchio") always RNEA.
        return robot.torques(q, v, a, method=tip_method)

    def derivative_note(self, robot, tip_method):
        if tip_method == "closed-form" and robot.dynamics2r is not None:
            return "analytic (the identified 2R closed form, verified against RNEA)"
        if robot.torque_derivative_method != "pinocchio":
            return "central differences of RNEA (Pinocchio's derivatives refuse mimic joints)"
        return self.derivative_method

    def derivatives(self, robot, q, v, a, tip_method):
        # Analytic (computeRNEADerivatives); the model falls back to central differences where
        # Pinocchio refuses (mimic joints) and says so in ``torque_derivative_method``.
        return robot.torque_derivatives(q, v, a, method=tip_method)
