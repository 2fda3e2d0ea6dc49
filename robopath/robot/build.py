"""One robot description to one :class:`~robopath.robot.model.RobotModel`.

A robot comes from a URDF or from the thesis's SCARA.DAT (:mod:`robopath.robot.scara_dat`);
the planner (a config's ``[robot]`` table), the outputs (a result JSON's ``robot`` entry) and
``robopath info`` (its command-line options) all build it with :func:`build_robot`, so the
three read a description the same way.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

from .model import RobotModel

__all__ = ["build_robot", "is_scara_dat"]


def is_scara_dat(source: str | Path) -> bool:
    """Whether a robot file is a SCARA.DAT data file (its suffix is ``.DAT``, any case)."""
    return Path(source).suffix.upper() == ".DAT"


def build_robot(source: str | Path, *, scara_dat: bool | None = None,
                joints: Sequence[str] | None = None, tip: str | None = None,
                locked: Mapping[str, float] | None = None, locked_units: str = "user",
                payload: float | None = None, tip_offset: Sequence[float] | None = None,
                plane: str | None = None, gravity: Sequence[float] | None = None,
                all_joints: bool = False, require_planar: bool = True,
                strict_tip: bool = True) -> tuple[RobotModel, dict[str, Any] | None]:
    """The robot model of a URDF or a SCARA.DAT file, and the SCARA.DAT's limits.

    A SCARA.DAT describes the thesis's two-joint SCARA completely: its URDF
    (:meth:`~robopath.robot.scara_dat.ScaraDat.urdf`) is planned with both joints and its last
    frame, so ``joints``, ``tip``, ``locked`` and ``all_joints`` do not apply to it and are
    ignored.

    Args:
        source: the URDF or the SCARA.DAT file.
        scara_dat: whether ``source`` is a SCARA.DAT file; None: by its suffix
            (:func:`is_scara_dat`).
        joints: the planned joints, root to tip (URDF only; :class:`RobotModel`).
        tip: the tip frame (URDF only).
        locked: positions of the other movable joints, in ``locked_units`` (URDF only).
        locked_units: ``"user"`` (deg for revolute joints, m for prismatic ones) or ``"si"``.
        payload: the point mass at the tip [kg]; None: the SCARA.DAT's m3, or 0 for a URDF.
            An explicit 0 stays 0.
        tip_offset: offset of the tip point in the tip frame [m].
        plane: the arm's plane by two world axes (``"xz"``...); None: automatic.
        gravity: gravity in the world frame [m/s^2]; None: ``(0, 0, -9.81)``.
        all_joints: with ``joints=None``, plan every movable joint (URDF only).
        require_planar: raise :class:`~robopath.exceptions.NotPlanarError` for a non-planar arm.
        strict_tip: raise :class:`~robopath.exceptions.FrameNameError` where the URDF's tree
            branches and the default tip would be a guess (False: ``robot.tip_problem`` says
            so; ``robopath info``).

    Returns:
        ``(robot, limits)``: the model, and for a SCARA.DAT its limits in user units
        (:meth:`~robopath.robot.scara_dat.ScaraDat.limits_dict`), None for a URDF.

    Raises:
        ConfigError: a SCARA.DAT file that cannot be read; URDFError, JointNameError,
            FrameNameError, NotPlanarError: as :class:`RobotModel`.
    """
    path = Path(source)
    if is_scara_dat(path) if scara_dat is None else scara_dat:
        from .scara_dat import read_scara_dat

        dat = read_scara_dat(path)
        robot = RobotModel(path, urdf_xml=dat.urdf(),
                           payload=dat.payload if payload is None else payload,
                           tip_offset=tip_offset, plane=plane, gravity=gravity,
                           require_planar=require_planar)
        return robot, dat.limits_dict()
    from . import memory

    xml = memory.urdf_text(str(source)) if memory.is_memory(str(source)) else None
    robot = RobotModel(path, urdf_xml=xml, joints=joints, tip=tip, locked=locked,
                       locked_units=locked_units,
                       payload=0.0 if payload is None else payload, tip_offset=tip_offset,
                       plane=plane, gravity=gravity, all_joints=all_joints,
                       require_planar=require_planar, strict_tip=strict_tip)
    return robot, None
