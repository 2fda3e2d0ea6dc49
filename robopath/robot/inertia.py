"""Physical inertias: each Pinocchio body's mass and inertia checked before any torque is
computed with them, and the planned joints that move no mass.

Judged per body of the Pinocchio model, after the URDF parser has merged the links on fixed
joints into their parent's body (the ur5's ``ee_link``, ``base`` and ``tool0``, with no
inertia of their own, are part of ``wrist_3_link``'s body; the SCARA's ``link3`` and
``gripper`` are bodies of the locked joints 3 and 4, massless and harmless). A body is
physical when its mass is >= 0 and its rotational inertia about its centre of mass is
symmetric positive semi-definite with principal moments that satisfy the triangle inequality
(each at most the sum of the other two): a negative ``izz`` is refused, naming the link.
"""

from __future__ import annotations

import numpy as np

__all__ = ["inertia_problem", "massless_joints"]

#: Relative tolerance of the checks (URDFs print inertias to a few digits).
TOLERANCE = 1e-9


def _body_link(model, j: int) -> str:
    """The URDF link of joint ``j``'s body (the first body frame on it)."""
    import pinocchio as pin

    for frame in model.frames:
        if frame.parentJoint == j and frame.type == pin.FrameType.BODY:
            return frame.name
    return model.names[j]


def inertia_problem(model, bodies=None) -> str | None:
    """What makes a body's inertia unphysical (the first such body), or None.

    Args:
        model: a Pinocchio model (the URDF's, with every movable joint).
        bodies: the joint ids whose bodies to check (default: every one).

    Returns:
        ``link NAME (the body of joint J): ...`` with the offending values [kg, kg m^2].
    """
    for j in (range(1, model.njoints) if bodies is None else sorted(bodies)):
        inertia = model.inertias[j]
        mass = float(inertia.mass)
        inner = np.asarray(inertia.inertia, dtype=float)
        where = f"link {_body_link(model, j)!r} (the body of joint {model.names[j]!r})"
        if not np.isfinite(mass) or not np.all(np.isfinite(inner)):
            return f"{where}: its mass or inertia is not finite"
        if mass < 0:
            return f"{where}: mass {mass:g} kg is negative"
        # Relative to the body's own size, with a floor: a point mass's printed zeros
        # (icub's hips: -5e-20 kg m^2) are rounding, not a negative moment.
        scale = max(float(np.max(np.abs(inner))), 1e-6 * mass, 1e-9)
        if np.max(np.abs(inner - inner.T)) > TOLERANCE * scale:
            return f"{where}: its inertia matrix is not symmetric"
        moments = np.linalg.eigvalsh(inner)
        if moments[0] < -TOLERANCE * scale:
            return (f"{where}: its inertia is not positive semi-definite (principal moments "
                    f"{', '.join(f'{m:.6g}' for m in moments)} kg m^2; a negative ixx, iyy "
                    "or izz?)")
        a, b, c = moments
        if c > a + b + TOLERANCE * scale:
            return (f"{where}: its principal moments {a:.6g}, {b:.6g}, {c:.6g} kg m^2 break the "
                    "triangle inequality (each at most the sum of the other two): no body has "
                    "them")
    return None


def massless_joints(model, joint_ids: list[int], extra_mass: float = 0.0) -> dict[int, str]:
    """The planned joints that move no mass: ``"whole"`` where no body of the joint's subtree
    has mass (its torque is 0 whatever the motion; gravity and the payload included), ``"part"``
    where its own body has none but a body further out does.

    Args:
        model: the planned (reduced) Pinocchio model.
        joint_ids: the planned joints' ids in it.
        extra_mass: a payload on the tip [kg] (it gives every joint up to the tip a mass).

    Returns:
        ``{position in joint_ids: "whole" | "part"}``.
    """
    out: dict[int, str] = {}
    for k, j in enumerate(joint_ids):
        subtree = list(model.subtrees[j])
        masses = [float(model.inertias[i].mass) for i in subtree]
        moments = [float(np.max(np.abs(np.asarray(model.inertias[i].inertia)))) for i in subtree]
        if sum(masses) + sum(moments) + extra_mass <= 0.0:
            out[k] = "whole"
        elif masses[0] <= 0.0 and moments[0] <= 0.0:
            out[k] = "part"
    return out
