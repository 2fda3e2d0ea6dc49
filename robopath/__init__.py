"""robopath: minimum-time trajectories for planar robot arms along Cartesian paths.

A rebuild of ROBOPATH (Y. Yildirim, *Optimization of Polynomial Trajectories for Robotic
Manipulators*, Oregon State University, 1989) on Pinocchio, NumPy and SciPy.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .exceptions import (  # noqa: F401
    ConfigError,
    CurveError,
    ElbowError,
    FrameNameError,
    InputError,
    JointNameError,
    KinematicsError,
    NotPlanarError,
    OptimizerError,
    OutputError,
    RobopathError,
    RobopathWarning,
    RobotModelError,
    SingularKnotError,
    UnreachableKnotError,
    URDFError,
)
