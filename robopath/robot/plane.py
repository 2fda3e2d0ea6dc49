"""The arm's plane (thesis ch. 2): its axes, named by world axes, and the closed-form 2R geometry.

A planar arm's planned revolute joints turn about parallel axes (``normal``) and its prismatic
joints slide perpendicular to them. Plane coordinates of a world point ``p`` are
``(p . e1, p . e2)``. By default, when ``normal`` is a world axis the plane takes the other two
world axes in their natural order and with positive signs (normal z: "xy"; y: "xz"; x: "yz"),
so points are given as the user reads them off the drawing; otherwise ``e1`` is the first world
axis not parallel to ``normal``, projected on the plane, and ``e2 = normal x e1``.
``[robot] plane`` names the axes explicitly ("xz", "x-z", "-yx", ...).

Angles in the plane are measured from ``e1`` towards ``e2``. A revolute joint whose axis points
along ``e1 x e2`` turns counter-clockwise in these coordinates (sign +1), one whose axis points
the other way clockwise (sign -1).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

__all__ = ["PlanarGeometry", "TwoLink", "parse_plane", "default_plane", "axis_label"]

_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]),
         "z": np.array([0.0, 0.0, 1.0])}


def parse_plane(text: str) -> tuple[np.ndarray, np.ndarray, tuple[str, str]]:
    """Parse a plane name such as ``"xz"``, ``"x-z"`` or ``"-y+x"``.

    Args:
        text: two world axes, each with an optional sign.

    Returns:
        ``(e1, e2, labels)``: unit vectors in the world frame and their names (``"x"``, ``"-z"``).

    Raises:
        ValueError: not two distinct signed world axes.
    """
    parts = re.fullmatch(r"\s*([+-]?)([xyz])\s*([+-]?)([xyz])\s*", str(text).lower())
    if parts is None or parts.group(2) == parts.group(4):
        raise ValueError(f"expected two different world axes such as \"xy\", \"xz\", \"yz\" or "
                         f"\"x-z\" (a sign per axis allowed), got {text!r}")
    s1, a1, s2, a2 = parts.groups()
    e1 = (-1.0 if s1 == "-" else 1.0) * _AXES[a1]
    e2 = (-1.0 if s2 == "-" else 1.0) * _AXES[a2]
    return e1, e2, (("-" if s1 == "-" else "") + a1, ("-" if s2 == "-" else "") + a2)


def axis_label(v: np.ndarray) -> str:
    """A world direction's name: ``"x"``, ``"-z"``, or its rounded components."""
    for name, axis in _AXES.items():
        if abs(float(v @ axis) - 1.0) < 1e-9:
            return name
        if abs(float(v @ axis) + 1.0) < 1e-9:
            return "-" + name
    return "(" + ", ".join(f"{round(float(c), 3) + 0.0:.3g}" for c in v) + ")"   # no "-0"


def plane_value(normal: np.ndarray) -> str | None:
    """The ``robot.plane`` value of the plane of joints turning about ``normal`` (``"xy"``),
    or None where no pair of world axes spans it (a tilted plane)."""
    normal = np.asarray(normal, dtype=float)
    for name, pair in (("z", "xy"), ("y", "xz"), ("x", "yz")):
        if abs(abs(float(normal @ _AXES[name])) - 1.0) < 1e-9:
            return pair
    return None


def default_plane(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[str, str]]:
    """The default in-plane axes for joints turning about ``normal`` (module docstring)."""
    normal = np.asarray(normal, dtype=float)
    for name, pair in (("z", "xy"), ("y", "xz"), ("x", "yz")):
        if abs(abs(float(normal @ _AXES[name])) - 1.0) < 1e-9:
            return parse_plane(pair)
    for axis in np.eye(3):
        e1 = axis - (axis @ normal) * normal
        if np.linalg.norm(e1) > 1e-6:
            e1 = e1 / np.linalg.norm(e1)
            e2 = np.cross(normal, e1)
            return e1, e2, (axis_label(e1), axis_label(e2))
    raise AssertionError("unreachable")  # pragma: no cover


@dataclass(frozen=True)
class TwoLink:
    """Closed-form geometry of two revolute joints and a point they move (eq. 2.27-2.36).

    Attributes:
        origin: the first joint's axis in plane coordinates [m].
        l1: in-plane distance from the first joint's axis to the second's [m].
        l2: in-plane distance from the second joint's axis to the point [m].
        offset1: angle of link 1 in the plane at the zero configuration [rad].
        offset2: angle of link 2 relative to link 1 at the zero configuration [rad].
        sign1: +1 when the first joint turns counter-clockwise in the plane, else -1.
        sign2: the same for the second joint; the in-plane angles are
            ``a1 = offset1 + sign1 theta1`` and ``a2 = a1 + offset2 + sign2 theta2``.
    """

    origin: np.ndarray
    l1: float
    l2: float
    offset1: float
    offset2: float
    sign1: float = 1.0
    sign2: float = 1.0

    @classmethod
    def from_points(cls, c1: np.ndarray, c2: np.ndarray, point: np.ndarray, sign1: float,
                    sign2: float) -> "TwoLink":
        """The geometry from the joints' and the point's plane positions at zero configuration."""
        d1, d2 = np.asarray(c2) - np.asarray(c1), np.asarray(point) - np.asarray(c2)
        a1 = float(np.arctan2(d1[1], d1[0]))
        a2 = float(np.arctan2(d2[1], d2[0])) - a1
        return cls(np.asarray(c1, dtype=float), float(np.hypot(*d1)), float(np.hypot(*d2)), a1,
                   a2, float(sign1), float(sign2))

    def solutions(self, p: np.ndarray) -> tuple[float, list[np.ndarray]]:
        """Both joint solutions reaching plane point ``p``.

        Returns:
            ``(cos of the in-plane elbow angle, [solution with sin > 0, solution with sin < 0])``,
            each ``(theta1, theta2)`` [rad] (not wrapped). The caller checks reach.
        """
        dx, dy = np.asarray(p, dtype=float) - self.origin
        try:
            c2 = (dx * dx + dy * dy - self.l1 ** 2 - self.l2 ** 2) / (2 * self.l1 * self.l2)  # 2.29
        except OverflowError:  # links beyond 1e154 m (a tip offset of 1e308 m): the caller's
            c2 = -math.inf     # reach check names the knot and the annulus
        cc = min(1.0, max(-1.0, c2))
        s2abs = np.sqrt(1.0 - cc * cc)                                                  # 2.30
        out = []
        for s2 in (s2abs, -s2abs):
            th2 = np.arctan2(s2, cc)                                                    # 2.31
            k1, k2 = self.l1 + self.l2 * cc, self.l2 * s2                               # 2.33a
            th1 = np.arctan2(k1 * dy - k2 * dx, k1 * dx + k2 * dy)                      # 2.34-36
            out.append(np.array([self.sign1 * (th1 - self.offset1),
                                 self.sign2 * (th2 - self.offset2)]))
        return float(c2), out

    def point(self, theta: np.ndarray) -> np.ndarray:
        """The point's plane coordinates at joint values ``theta`` (k, 2) [rad]: (k, 2) [m]."""
        theta = np.asarray(theta, dtype=float).reshape(-1, 2)
        a1 = self.offset1 + self.sign1 * theta[:, 0]
        a2 = a1 + self.offset2 + self.sign2 * theta[:, 1]
        return self.origin + np.stack([self.l1 * np.cos(a1) + self.l2 * np.cos(a2),
                                       self.l1 * np.sin(a1) + self.l2 * np.sin(a2)], axis=1)

    @property
    def annulus(self) -> tuple[float, float]:
        """Inner and outer radius of the reachable annulus [m]."""
        return abs(self.l1 - self.l2), self.l1 + self.l2


@dataclass(frozen=True)
class PlanarGeometry:
    """The plane of a planar arm and, for two revolute joints, its closed-form geometry.

    Attributes:
        normal: ``e1 x e2`` (unit vector, world frame).
        e1: first in-plane axis in the world frame (unit vector).
        e2: second in-plane axis (unit vector).
        origin: the first planned joint's position in plane coordinates [m].
        labels: the axes' names, e.g. ``("x", "z")``.
        signs: per planned joint, +1 / -1 for a revolute joint turning counter- / clockwise in
            the plane, 0 for a prismatic joint.
        reach: the longest distance from ``origin`` to the tip at any configuration the
            revolute links allow, plus the prismatic strokes where finite [m] (for views).
        two_link: the closed-form 2R geometry when exactly two revolute joints are planned.
    """

    normal: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    origin: np.ndarray
    labels: tuple[str, str] = ("x", "y")
    signs: tuple[float, ...] = (1.0, 1.0)
    reach: float = 1.0
    two_link: TwoLink | None = None

    # The 2R fields of earlier versions, kept for the closed-form fast path and its users.
    @property
    def l1(self) -> float:
        """Link 1's in-plane length [m] (two revolute joints only)."""
        return self._tl().l1

    @property
    def l2(self) -> float:
        """Link 2's in-plane length [m] (two revolute joints only)."""
        return self._tl().l2

    @property
    def offset1(self) -> float:
        """Link 1's in-plane angle at zero configuration [rad] (two revolute joints only)."""
        return self._tl().offset1

    @property
    def offset2(self) -> float:
        """Link 2's relative angle at zero configuration [rad] (two revolute joints only)."""
        return self._tl().offset2

    @property
    def sign2(self) -> float:
        """Joint 2's turning sense relative to joint 1's (two revolute joints only)."""
        tl = self._tl()
        return tl.sign1 * tl.sign2

    def _tl(self) -> TwoLink:
        if self.two_link is None:
            raise AttributeError("the 2R geometry exists only for two planned revolute joints")
        return self.two_link

    def to_plane(self, p: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` [m] to plane coordinates ``(..., 2)`` [m]."""
        p = np.asarray(p, dtype=float)
        return np.stack([p @ self.e1, p @ self.e2], axis=-1)

    def vectors_to_plane(self, v: np.ndarray) -> np.ndarray:
        """World vectors ``(..., 3)`` to their in-plane components ``(..., 2)``."""
        return self.to_plane(v)

    def to_world(self, plane: np.ndarray, height: float) -> np.ndarray:
        """Plane coordinates ``(..., 2)`` at ``height`` along ``normal`` to world points [m]."""
        plane = np.asarray(plane, dtype=float)
        return plane[..., :1] * self.e1 + plane[..., 1:2] * self.e2 + height * self.normal


def wrap(angle: np.ndarray | float) -> np.ndarray | float:
    """Wrap angles to (-pi, pi] [rad]."""
    return -((-np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi)
