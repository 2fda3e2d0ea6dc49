"""The robopath exception tree.

Every error robopath raises on purpose derives from :class:`RobopathError` and carries the offending
value in ``.value``. Errors caused by bad input (a config, a URDF, a knot, an argument) derive from
:class:`InputError`; the command line turns those into one message and exit code 2.
"""

from __future__ import annotations

from typing import Any


class RobopathError(Exception):
    """Base class of every robopath error.

    Args:
        message: what went wrong, naming the file, field or knot concerned.
        value: the offending value (a number, a name, a point, a path...).
    """

    def __init__(self, message: str, value: Any = None) -> None:
        super().__init__(message)
        self.message = message
        self.value = value


class InputError(RobopathError):
    """Bad input: the command line reports it and exits with code 2."""


class ConfigError(InputError):
    """A config file, a config field or a command-line argument is invalid.

    Args:
        message: the explanation.
        value: the offending value.
        field: dotted name of the field (``limits.velocity``), if any.
        file: the config file, if any.
    """

    def __init__(self, message: str, value: Any = None, *, field: str | None = None,
                 file: str | None = None) -> None:
        super().__init__(message, value)
        self.field = field
        self.file = file


class CurveError(InputError):
    """Invalid curve input: too few control points, a bad order, non-finite coordinates...

    Args:
        message: the explanation.
        value: the offending value.
        field: the field concerned (``points``, ``order``, ``samples``).
    """

    def __init__(self, message: str, value: Any = None, *, field: str | None = None) -> None:
        super().__init__(message, value)
        self.field = field


class RobotModelError(InputError):
    """A robot description cannot be used.

    Args:
        message: the explanation.
        value: the offending value.
        file: the URDF (or SCARA.DAT) file concerned.
    """

    def __init__(self, message: str, value: Any = None, *, file: str | None = None) -> None:
        super().__init__(message, value)
        self.file = file


class URDFError(RobotModelError):
    """The URDF file is missing or is not valid URDF XML."""


class JointNameError(RobotModelError):
    """A joint name does not exist in the URDF, or names a joint that cannot be planned."""


class FrameNameError(RobotModelError):
    """A frame (tip) name does not exist in the URDF."""


class NotPlanarError(RobotModelError):
    """The planned joints are not revolute joints with parallel axes."""


class KinematicsError(InputError):
    """A Cartesian knot cannot be turned into joint angles.

    Args:
        message: the explanation.
        value: the knot's coordinates [m].
        index: the knot's index (1-based, as in the thesis's tables).
    """

    def __init__(self, message: str, value: Any = None, *, index: int | None = None) -> None:
        super().__init__(message, value)
        self.index = index


class UnreachableKnotError(KinematicsError):
    """A knot lies outside the arm's reachable annulus."""


class SingularKnotError(KinematicsError):
    """A knot lies on a singularity (det J = l1 l2 sin(theta2) = 0)."""


class ElbowError(KinematicsError):
    """No inverse-kinematics solution at the first knot has the configured elbow sign."""


class OutputError(InputError):
    """An output file or folder cannot be written."""


class OptimizerError(RobopathError):
    """An optimiser was asked for something it cannot do (unknown method, bad settings)."""


class WorkerLostError(RobopathError):
    """The processes running a batch of plans are gone: a local pool's worker died, or a Dask
    cluster has had no worker (or no scheduler) for :data:`robopath.executor.WORKER_WAIT`
    seconds. The results yielded before it are the caller's to keep; ``value`` is the address
    or the pool's error."""


class RobopathWarning(UserWarning):
    """A questionable but usable input (for example URDF limits that are all zero)."""
