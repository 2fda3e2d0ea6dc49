"""Inverse kinematics of planar arms: closed forms, damped least squares, the branch choice.

:class:`InverseKinematics` gives :class:`~robopath.robot.model.RobotModel` its
:meth:`~InverseKinematics.inverse_kinematics`: closed form for two revolute joints (thesis eq.
2.27-2.36) and for three with a given tip orientation (the wrist point onto the 2R solution),
the numerical :func:`solve` elsewhere; the IK branch and the +-360 degree shift of each revolute
joint are chosen to fit the position limits (``elbow = "auto"``), and FK(IK) is checked to
:data:`IK_TOLERANCE`.

The numerical solve (where no closed form applies: prismatic joints, mimic joints, more joints
than the task has coordinates) is damped least squares with a null-space rule. The task is the
tip's plane position, plus its orientation when one is asked for. Every solve ends with undamped
Gauss-Newton steps, so a converged knot meets the task to machine precision; the caller checks
FK(IK) to 1e-9 m and 1e-9 rad and names a knot that fails.

Redundancy (``orientation = "free"`` on 3+ joints, or more joints than 3) is resolved by a
deterministic rule: among the joint vectors that put the tip on the knot, the one that
minimises

    1/2 |q - q_ref|^2 + 1/2 w sum_j ((q_j - mid_j) / half_range_j)^2

(``w`` = :data:`LIMIT_WEIGHT`, the sum over the joints with position limits), by gradient
projection onto the task's null space. ``q_ref`` is the middle of the joint ranges at the first
knot (0 where a joint has no limits) and the previous knot's solution after it: the least joint
motion from knot to knot, kept away from the joint limits.
"""

from __future__ import annotations

import warnings
from typing import Callable, Sequence

import numpy as np
import pinocchio as pin

from ..exceptions import (ElbowError, KinematicsError, RobopathWarning, SingularKnotError,
                          UnreachableKnotError)
from .plane import TwoLink, wrap

__all__ = ["InverseKinematics", "solve", "IK_TOLERANCE", "LIMIT_WEIGHT"]

#: Weight of the keep-away-from-limits term of the redundancy rule [-].
LIMIT_WEIGHT = 0.01
#: FK(IK) must meet every knot to this [m] and [rad].
IK_TOLERANCE = 1e-9

Residual = Callable[[np.ndarray], np.ndarray]
Jacobian = Callable[[np.ndarray], np.ndarray]


def solve(residual: Residual, jacobian: Jacobian, q0: np.ndarray, *, q_ref: np.ndarray | None,
          mid: np.ndarray, half_range: np.ndarray, max_iter: int = 200,
          tol: float = 1e-13) -> tuple[np.ndarray, float]:
    """Solve ``residual(q) = 0`` from ``q0``; with redundancy, minimise the module's cost.

    Args:
        residual: target minus task value, (m,) [m, rad].
        jacobian: d task / d q, (m, n).
        q0: the start, (n,) [rad or m].
        q_ref: the reference of the redundancy rule (None: no null-space motion).
        mid: middle of each joint's range (n,) (used where ``half_range`` is finite).
        half_range: half of each joint's range (n,), inf where unlimited.
        max_iter: iteration budget.
        tol: residual norm at which the solve stops.

    Returns:
        ``(q, |residual(q)|)``.
    """
    q = np.asarray(q0, dtype=float).copy()
    n = q.size
    weight = np.where(np.isfinite(half_range), LIMIT_WEIGHT / np.where(
        np.isfinite(half_range), half_range, 1.0) ** 2, 0.0)
    lam = 1e-2
    r = residual(q)
    err = float(np.linalg.norm(r))
    for _ in range(max_iter):
        J = jacobian(q)
        m = J.shape[0]
        JJt = J @ J.T
        dq = J.T @ np.linalg.solve(JJt + lam * lam * np.eye(m), r)
        if q_ref is not None and n > m:
            grad = (q - q_ref) + weight * (q - mid)
            pinv = np.linalg.pinv(J)
            dq -= (np.eye(n) - pinv @ J) @ grad
        step = float(np.linalg.norm(dq))
        if step > 0.5:
            dq *= 0.5 / step
        q_new = q + dq
        r_new = residual(q_new)
        err_new = float(np.linalg.norm(r_new))
        if err_new < err or err_new < 1e-10 or q_ref is not None:
            q, r = q_new, r_new
            moved = step
            err = err_new
            lam = max(lam * 0.3, 1e-9)
        else:
            lam = min(lam * 10.0, 1e3)
            moved = 0.0
        if err < tol and (q_ref is None or n <= m or moved < 1e-11):
            break
    # Polish: undamped minimum-norm Gauss-Newton steps.
    for _ in range(5):
        if err < tol:
            break
        q = q + np.linalg.lstsq(jacobian(q), r, rcond=None)[0]
        r = residual(q)
        err = float(np.linalg.norm(r))
    return q, err


class InverseKinematics:
    """The inverse kinematics of a :class:`~robopath.robot.model.RobotModel` (a mixin).

    It uses the model's planned joints (``n_joints``, ``joint_names``, ``joint_kinds``,
    ``followers``), its plane (``geometry``, ``require_planar``), its Pinocchio model and tip
    frame (``model``, ``data``, ``_fid``, ``_jids``, ``_q``, ``_world_jacobian``), its forward
    kinematics (``forward_kinematics``, ``orientation``, ``joint_points``) and
    ``singularity_tolerance``.

    Attributes:
        angle_unit: the unit its messages give angles in: ``"deg"`` (the default), or
            ``"rad"`` for a config with ``unit_system = "si"`` (the planner sets it).
    """

    angle_unit: str = "deg"

    def _angles(self, values: Sequence[float], fmt: str = "+.2f") -> str:
        """Angles [rad] as the messages give them: ``+12.30, -4.10 deg`` (or in rad)."""
        if self.angle_unit == "rad":
            return ", ".join(f"{float(v):{'+.4f' if fmt == '+.2f' else fmt}}"
                             for v in values) + " rad"
        return ", ".join(f"{np.degrees(float(v)):{fmt}}" for v in values) + " deg"

    # ------------------------------------------------------------------ limits in SI
    def _position_bounds(self, limits: Sequence | None) -> tuple[np.ndarray, np.ndarray]:
        lo = np.full(self.n_joints, -np.inf)
        up = np.full(self.n_joints, np.inf)
        for k, b in enumerate(limits or ()):
            if k < self.n_joints and b is not None:
                lo[k], up[k] = b
        return lo, up

    # ------------------------------------------------------------------ inverse kinematics
    def inverse_kinematics(self, points: np.ndarray, elbow: str = "positive",
                           previous: np.ndarray | None = None,
                           orientation: np.ndarray | None = None,
                           position_limits: Sequence | None = None) -> np.ndarray:
        """Joint values for a sequence of Cartesian knots (thesis eq. 2.27-2.36, KINMATIC).

        The first knot takes the branch whose second planned joint has the sign ``elbow``
        (``"auto"``: the branch whose whole path fits ``position_limits``, ``"positive"``
        where both fit); every later knot takes the solution nearest the previous knot's, and
        the revolute joints are unwrapped so they are continuous along the path. Each revolute
        joint's whole path is then shifted by the multiple of 360 degrees that fits its
        position limits, 0 where it already fits (or where none fits). A change of branch
        between knots (the elbow passing a fold) is warned about, naming the knots.

        Args:
            points: knots in the plane, (k, 2) [m].
            elbow: ``"positive"``, ``"negative"`` or ``"auto"``.
            previous: joint values (n,) the first knot should be nearest to (optional).
            orientation: the tip's angle in the plane per knot, (k,) [rad]; None: free (no
                orientation task; with 3+ joints the redundancy rule of
                :mod:`robopath.robot.ik`).
            position_limits: ``(lower, upper)`` or None per planned joint [rad, m].

        Returns:
            Joint values, (k, n) [rad, m].

        Raises:
            UnreachableKnotError: a knot is out of reach (names the knot).
            SingularKnotError: a 2R knot is on a singularity, det J = 0.
            ElbowError: no first-knot solution has the requested elbow sign.
            KinematicsError: the numerical IK did not meet a knot to 1e-9.
        """
        if elbow not in ("positive", "negative", "auto"):
            raise ValueError(f"elbow must be 'positive', 'negative' or 'auto', got {elbow!r}")
        self.require_planar()
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        orient = None if orientation is None else np.asarray(orientation, dtype=float).reshape(-1)
        lo, up = self._position_bounds(position_limits)
        if orient is not None and self.n_joints < 3:
            raise KinematicsError(f"path.orientation: a tip orientation needs 3 or more planned "
                                  f"joints; {self.joint_names} can only place the tip", None)
        branches = [elbow] if elbow != "auto" else ["positive", "negative"]
        first_error: Exception | None = None
        tried = []
        for branch in branches:
            try:
                q = self._ik_branch(pts, orient, branch, previous, lo, up)
            except ElbowError as err:
                first_error = first_error or err
                continue
            q = self._shift_to_limits(q, lo, up)
            fits = bool(np.all(q >= lo[None] - 1e-12) and np.all(q <= up[None] + 1e-12))
            tried.append((branch, q, fits))
            if fits:
                break
        if not tried:  # every branch asked for had no first-knot solution
            raise first_error  # type: ignore[misc]
        pick = next((t for t in tried if t[2]), tried[0])
        self.elbow_used = pick[0]
        q = pick[1]
        self._verify(pts, orient, q)
        self._warn_flips(q)
        return q

    def _ik_branch(self, pts: np.ndarray, orient: np.ndarray | None, branch: str,
                   previous: np.ndarray | None, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
        g = self.geometry
        assert g is not None
        if g.two_link is not None and orient is None:
            return self._ik_2r(pts, branch, previous)
        if orient is not None and self.n_joints == 3 and all(
                k != "prismatic" for k in self.joint_kinds) and not self.followers:
            return self._ik_3r(pts, orient, branch, previous)
        return self._ik_numeric(pts, orient, branch, previous, lo, up)

    def _where(self, i: int, p: np.ndarray) -> str:
        return f"knot {i + 1} at ({p[0]:.4f}, {p[1]:.4f}) m"

    def _pick_branch(self, candidates: list[np.ndarray], branch: str, i: int, p: np.ndarray,
                     joint: int = 1) -> np.ndarray:
        sign = 1.0 if branch == "positive" else -1.0
        pick = next((c for c in candidates if sign * wrap(c[joint]) > 0), None)
        if pick is None:  # possible when the tip is offset from link 2's line
            values = self._angles([wrap(c[joint]) for c in candidates])
            raise ElbowError(
                f"robot.elbow = {branch!r}: at {self._where(i, p)} no solution has joint "
                f"{self.joint_names[joint]!r} {branch} (the solutions: {values}); "
                "choose the other elbow", branch, index=i + 1)
        return np.array([float(wrap(v)) if self.joint_kinds[k] != "prismatic" else float(v)
                         for k, v in enumerate(pick)])

    def _nearest(self, candidates: list[np.ndarray], prev: np.ndarray) -> np.ndarray:
        unwrapped = [prev + wrap(c - prev) for c in candidates]
        return min(unwrapped, key=lambda c: float(np.sum((c - prev) ** 2)))

    def _two_link_candidates(self, tl: TwoLink, p: np.ndarray, i: int,
                             knot: np.ndarray | None = None) -> list[np.ndarray]:
        """The 2R solutions reaching ``p``; ``knot``: the knot when ``p`` is its wrist point."""
        c2, cands = tl.solutions(p)
        inner, outer = tl.annulus
        where = self._where(i, p if knot is None else knot)
        what = "it" if knot is None else (f"its wrist point (joint 3) at ({p[0]:.4f}, "
                                          f"{p[1]:.4f}) m, for the tip orientation asked for,")
        if abs(c2) > 1 + 1e-12:
            r = float(np.hypot(*(p - tl.origin)))
            g = self.geometry
            hint = ""
            if g is not None:
                hint = (f"; plane axes ({g.labels[0]}, {g.labels[1]}), joint 1 at "
                        f"({tl.origin[0]:.4f}, {tl.origin[1]:.4f}) m (robot.plane, robopath info)")
            reach = "the arm's annulus" if knot is None else "the annulus joints 1-2 reach"
            raise UnreachableKnotError(
                f"{where} is out of reach: {what} is {r:.4f} m from joint 1, outside {reach} "
                f"[{inner:.4f}, {outer:.4f}] m{hint}", tuple(p if knot is None else knot),
                index=i + 1)
        s2abs = np.sqrt(max(0.0, 1.0 - min(1.0, c2 * c2)))
        if s2abs < self.singularity_tolerance:
            raise SingularKnotError(
                f"{where} is singular{'' if knot is None else ' (at its wrist point)'}: "
                f"sin(theta2) = {s2abs:.3g}, det J = l1 l2 sin(theta2) = "
                f"{tl.l1 * tl.l2 * s2abs:.3g} m^2 (the arm is fully stretched or folded)",
                tuple(p if knot is None else knot), index=i + 1)
        return cands

    def _ik_2r(self, pts: np.ndarray, branch: str, previous: np.ndarray | None) -> np.ndarray:
        tl = self.geometry.two_link  # type: ignore[union-attr]
        out = np.empty((len(pts), 2))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        for i, p in enumerate(pts):
            cands = self._two_link_candidates(tl, p, i)
            pick = self._pick_branch(cands, branch, i, p) if prev is None else \
                self._nearest(cands, prev)
            out[i] = pick
            prev = pick
        return out

    def _three_link(self) -> tuple[TwoLink, np.ndarray, float, float]:
        """The 3R wrist geometry: 2R to joint 3's axis, joint 3 -> tip vector and tool angle."""
        g = self.geometry
        assert g is not None
        pin.framesForwardKinematics(self.model, self.data, self._q(np.zeros(3)))
        c = [g.to_plane(self.data.oMi[j].translation) for j in self._jids]
        tip = g.to_plane(self.data.oMf[self._fid].translation)
        x = self.data.oMf[self._fid].rotation[:, 0]
        if np.hypot(x @ g.e1, x @ g.e2) < 1e-9:
            raise KinematicsError("path.orientation: the tip frame's x axis is normal to the "
                                  "plane, so it has no angle in the plane", self.tip_name)
        psi0 = float(np.arctan2(x @ g.e2, x @ g.e1))
        tl = TwoLink.from_points(c[0], c[1], c[2], g.signs[0], g.signs[1])
        return tl, tip - c[2], psi0, g.signs[2]

    def _ik_3r(self, pts: np.ndarray, orient: np.ndarray, branch: str,
               previous: np.ndarray | None) -> np.ndarray:
        tl, r3, psi0, s3 = self._three_link()
        g = self.geometry
        assert g is not None
        out = np.empty((len(pts), 3))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        for i, (p, phi) in enumerate(zip(pts, orient)):
            rot = phi - psi0
            c, s = np.cos(rot), np.sin(rot)
            wrist = p - np.array([c * r3[0] - s * r3[1], s * r3[0] + c * r3[1]])
            cands = []
            for q12 in self._two_link_candidates(tl, wrist, i, knot=p):
                # phi - psi0 = s1 th1 + s2 th2 + s3 th3 (the in-plane angles add up).
                th3 = s3 * (rot - g.signs[0] * q12[0] - g.signs[1] * q12[1])
                cands.append(np.array([q12[0], q12[1], float(wrap(th3))]))
            pick = self._pick_branch(cands, branch, i, p) if prev is None else \
                self._nearest(cands, prev)
            out[i] = pick
            prev = pick
        return out

    def _task(self, p: np.ndarray, phi: float | None):
        g = self.geometry
        assert g is not None
        E = np.stack([g.e1, g.e2])

        def residual(q: np.ndarray) -> np.ndarray:
            pin.framesForwardKinematics(self.model, self.data, self._q(q))
            M = self.data.oMf[self._fid]
            r = p - E @ M.translation
            if phi is None:
                return r
            x = M.rotation[:, 0]
            return np.append(r, float(wrap(phi - np.arctan2(x @ g.e2, x @ g.e1))))

        def jacobian(q: np.ndarray) -> np.ndarray:
            jac = self._world_jacobian(self._q(q))
            rows = E @ jac[:3, :]
            if phi is None:
                return rows
            return np.vstack([rows, g.normal @ jac[3:, :]])

        return residual, jacobian

    def _ik_numeric(self, pts: np.ndarray, orient: np.ndarray | None, branch: str,
                    previous: np.ndarray | None, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
        n = self.n_joints
        finite = np.isfinite(lo) & np.isfinite(up)
        mid = np.zeros(n)
        mid[finite] = 0.5 * (lo[finite] + up[finite])
        half = np.full(n, np.inf)
        half[finite] = 0.5 * (up[finite] - lo[finite])
        task_dim = 2 + (orient is not None)
        redundant = n > task_dim
        out = np.empty((len(pts), n))
        prev = None if previous is None else np.asarray(previous, dtype=float)
        elbow_joint = 1 if self.joint_kinds[1] != "prismatic" else None
        for i, p in enumerate(pts):
            phi = None if orient is None else float(orient[i])
            residual, jacobian = self._task(p, phi)
            if prev is None:
                rng = np.random.default_rng(0)
                span = np.where(finite, half, np.where(np.array(self.joint_kinds) == "prismatic",
                                                       0.5, np.pi))
                seeds = [mid] + [mid + span * rng.uniform(-1, 1, n) for _ in range(24)]
                sols = []
                for s in seeds:
                    q, err = solve(residual, jacobian, s, q_ref=mid if redundant else None,
                                       mid=mid, half_range=half)
                    if err < IK_TOLERANCE:
                        q = np.array([float(wrap(v)) if self.joint_kinds[k] != "prismatic"
                                      else float(v) for k, v in enumerate(q)])
                        sols.append(q)
                if not sols:
                    raise UnreachableKnotError(
                        f"{self._where(i, p)}: no joint values put the tip there (numerical IK "
                        f"from {len(seeds)} starts did not converge); it is probably out of reach",
                        tuple(p), index=i + 1)
                if elbow_joint is not None:
                    sign = 1.0 if branch == "positive" else -1.0
                    on_branch = [q for q in sols if sign * q[elbow_joint] > 0]
                    if not on_branch:
                        values = self._angles([q[elbow_joint] for q in sols[:4]])
                        raise ElbowError(
                            f"robot.elbow = {branch!r}: at {self._where(i, p)} no solution has "
                            f"joint {self.joint_names[elbow_joint]!r} {branch} (found: "
                            f"{values}); choose the other elbow", branch, index=i + 1)
                    sols = on_branch
                cost = lambda q: float(np.sum((q - mid) ** 2))  # noqa: E731
                q = min(sols, key=cost)
            else:
                q, err = solve(residual, jacobian, prev, q_ref=prev if redundant else None,
                                   mid=mid, half_range=half)
                if err >= IK_TOLERANCE:
                    raise UnreachableKnotError(
                        f"{self._where(i, p)}: the numerical IK from knot {i}'s solution did not "
                        f"converge (residual {err:.3g}); the knot is probably out of reach or "
                        "on a singularity", tuple(p), index=i + 1)
                rev = np.array([k != "prismatic" for k in self.joint_kinds])
                q = np.where(rev, prev + wrap(q - prev), q)
            out[i] = q
            prev = q
        return out

    def _shift_to_limits(self, q: np.ndarray, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
        """Shift each revolute joint's path by the multiple of 2 pi that fits its limits."""
        q = q.copy()
        for k in range(self.n_joints):
            if self.joint_kinds[k] == "prismatic" or not (np.isfinite(lo[k]) or np.isfinite(up[k])):
                continue
            mn, mx = float(q[:, k].min()), float(q[:, k].max())
            if mn >= lo[k] - 1e-12 and mx <= up[k] + 1e-12:
                continue
            for m in sorted(range(-3, 4), key=abs):
                s = 2 * np.pi * m
                if mn + s >= lo[k] - 1e-12 and mx + s <= up[k] + 1e-12:
                    q[:, k] += s
                    break
        return q

    def _verify(self, pts: np.ndarray, orient: np.ndarray | None, q: np.ndarray) -> None:
        """FK(IK) must meet every knot to :data:`IK_TOLERANCE` (names the first that fails)."""
        got = self.forward_kinematics(q)
        err = np.linalg.norm(got - pts, axis=1)
        bad = np.flatnonzero(err > IK_TOLERANCE)
        if bad.size:
            i = int(bad[0])
            raise KinematicsError(f"{self._where(i, pts[i])}: the joint values found put the tip "
                                  f"{err[i]:.3g} m away from it", tuple(pts[i]), index=i + 1)
        if orient is not None:
            phi = self.orientation(q)
            d = np.abs(wrap(phi - orient))
            bad = np.flatnonzero(d > IK_TOLERANCE)
            if bad.size:
                i = int(bad[0])
                raise KinematicsError(f"{self._where(i, pts[i])}: the tip's orientation is "
                                      f"{self._angles([d[i]], '.3g')} off the requested one",
                                      tuple(pts[i]), index=i + 1)

    def _warn_flips(self, q: np.ndarray) -> None:
        """Warn where the elbow changes side between knots: the in-plane turn from link 1
        (joint 1 to joint 2) to link 2 (joint 2 to the next joint or the tip) changes sign."""
        if self.geometry is None or self.n_joints < 2 or self.joint_kinds[1] == "prismatic":
            return
        pts = self.joint_points(q)
        a, b = pts[:, 1] - pts[:, 0], pts[:, 2] - pts[:, 1]
        side = np.sign(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        flips = [i for i in range(len(side) - 1) if side[i] * side[i + 1] < 0]
        if flips:
            pairs = ", ".join(f"{i + 1}-{i + 2}" for i in flips)
            warnings.warn(f"the IK branch flips between knots {pairs}: the elbow (joint "
                          f"{self.joint_names[1]!r}) passes a stretched or folded pose",
                          RobopathWarning, stacklevel=3)
