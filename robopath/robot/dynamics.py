"""The dynamics of a robot model: joint torques, their derivatives, the tip's motion.

:class:`Dynamics` gives :class:`~robopath.robot.model.RobotModel` joint torques by Pinocchio's
RNEA (``rneaInParallel``, gravity included) or the identified 2R closed form
(:mod:`robopath.robot.dynamics2r`), their derivatives, the torques the locked joints must hold,
and the tip's linear (classical) acceleration and velocity, vectorised over many samples.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["Dynamics"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Dynamics:
    """Torques and tip motion of a :class:`~robopath.robot.model.RobotModel` (a mixin).

    It uses the model's planned joints (``n_joints``, ``joint_names``, ``locked``), its reduced
    Pinocchio model (``model``, ``data``, ``_pool``, ``_fid``, ``_q``, ``_qs``, ``_batch``,
    ``_continuous``), the full model with the payload (``_full_dyn``, ``_full_pool``,
    ``full_configurations``), its plane (``geometry``, ``tip_dim``, ``jacobian``) and
    ``dynamics2r``, ``torque_derivative_method``.
    """

    def torques(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                method: str = "pinocchio") -> np.ndarray:
        """Joint torques (forces for prismatic joints) by Pinocchio's RNEA, gravity included.

        Args:
            theta: joint values, (n,) or (k, n) [rad, m].
            dtheta: joint velocities, same shape [rad/s, m/s].
            ddtheta: joint accelerations, same shape [rad/s^2, m/s^2].
            method: ``"pinocchio"`` (RNEA, the reference) or ``"closed-form"``: the identified
                2R closed form where the arm has one (:attr:`dynamics2r`, verified against RNEA
                to 1e-10), RNEA otherwise.

        Returns:
            Torques of the planned joints, same shape [N m, N].
        """
        if method == "closed-form" and self.dynamics2r is not None:
            th, single = self._batch(theta)
            tau = self.dynamics2r.torques(th, np.asarray(dtheta, dtype=float).reshape(-1, 2),
                                          np.asarray(ddtheta, dtype=float).reshape(-1, 2))
            return tau[0] if single else tau
        th, single = self._batch(theta)
        v = np.asfortranarray(np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints).T)
        a = np.asfortranarray(np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints).T)
        tau = np.zeros((self.n_joints, len(th)), order="F")
        pin.rneaInParallel(1, self._pool, self._qs(th), v, a, tau)
        return tau[:, 0] if single else tau.T

    def torque_derivatives(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                           method: str = "pinocchio"
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Partial derivatives of :meth:`torques` with respect to the joint positions,
        velocities and accelerations.

        Pinocchio's ``computeRNEADerivatives`` (analytic) at each sample. Its derivatives refuse
        mimic joints: on a model with mimic joints they are central differences of
        :meth:`torques` instead (:attr:`torque_derivative_method` says which). With
        ``method = "closed-form"`` on a 2R arm, the identified closed form's analytic ones.

        Args:
            theta, dtheta, ddtheta: the planned joints' motion, (k, n) [rad, rad/s, rad/s^2].

        Returns:
            ``(dtau_dq, dtau_dv, dtau_da)``, each (k, n, n): entry ``[s, i, j]`` is the
            derivative of torque ``i`` with respect to joint ``j`` at sample ``s``
            [N m/rad, N m s/rad, N m s^2/rad; N/m... for prismatic joints].
        """
        th = np.atleast_2d(np.asarray(theta, dtype=float)).reshape(-1, self.n_joints)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        a = np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints)
        k, n = th.shape
        if method == "closed-form" and self.dynamics2r is not None:
            return self.dynamics2r.derivatives(th, v, a)
        if self.torque_derivative_method == "pinocchio":
            out = np.empty((3, k, n, n))
            model, data, rd = self.model, self.data, pin.computeRNEADerivatives
            qs = self._qs(th).T if any(self._continuous) else th
            try:
                for s in range(k):
                    out[0, s], out[1, s], out[2, s] = rd(model, data, qs[s], v[s], a[s])
                # The mass matrix is symmetric; Pinocchio fills at least its upper triangle.
                upper = np.triu(np.ones((n, n), dtype=bool))
                out[2] = np.where(upper, out[2], out[2].transpose(0, 2, 1))
                return out[0], out[1], out[2]
            except (RuntimeError, ValueError):  # mimic joints: not supported by Pinocchio
                self.torque_derivative_method = "finite differences"
        # Central differences, every direction in one batched RNEA call.
        eye = np.eye(n)
        step = 1e-6
        parts = []
        for which in range(3):
            base = [th, v, a]
            plus, minus = [], []
            for j in range(n):
                d = step * max(1.0, float(np.max(np.abs(base[which][:, j])))) * eye[j]
                up = [x.copy() for x in base]
                dn = [x.copy() for x in base]
                up[which] = up[which] + d
                dn[which] = dn[which] - d
                plus.append(up)
                minus.append(dn)
            stacked = [np.concatenate([p[i] for p in plus + minus]) for i in range(3)]
            tau = self.torques(*stacked).reshape(2, n, k, n)     # (+/-, direction, sample, torque)
            widths = np.array([2 * step * max(1.0, float(np.max(np.abs(base[which][:, j]))))
                               for j in range(n)])
            parts.append(((tau[0] - tau[1]) / widths[:, None, None]).transpose(1, 2, 0))
        return parts[0], parts[1], parts[2]

    def locked_torques(self, theta: np.ndarray, dtheta: np.ndarray,
                       ddtheta: np.ndarray) -> np.ndarray:
        """The torques the locked joints must hold, by RNEA on the full model.

        Args:
            theta, dtheta, ddtheta: the planned joints' motion, (k, n) [rad, rad/s, rad/s^2].

        Returns:
            (k, L) [N m, N], one column per :attr:`locked` joint, in its order.
        """
        names = list(self.locked)
        th = np.atleast_2d(np.asarray(theta, dtype=float))
        if not names:
            return np.zeros((len(th), 0))
        full = self._full_dyn
        q = self.full_configurations(th)
        v = np.zeros((len(th), full.nv))
        a = np.zeros((len(th), full.nv))
        for k, name in enumerate(self.joint_names):
            idx = full.joints[full.getJointId(name)].idx_v
            v[:, idx] = np.atleast_2d(dtheta)[:, k]
            a[:, idx] = np.atleast_2d(ddtheta)[:, k]
        tau = np.zeros((full.nv, len(th)), order="F")
        pin.rneaInParallel(1, self._full_pool, np.asfortranarray(q.T), np.asfortranarray(v.T),
                           np.asfortranarray(a.T), tau)
        cols = [full.joints[full.getJointId(n)].idx_v for n in names]
        return tau.T[:, cols]

    def tip_acceleration(self, theta: np.ndarray, dtheta: np.ndarray, ddtheta: np.ndarray,
                         method: str = "pinocchio") -> np.ndarray:
        """The tip's linear (classical) acceleration: in the plane, or in the world for a
        non-planar arm.

        Gravity is not included (it is the acceleration of the point, eq. 2.46 without its
        gravity row).

        Args:
            theta: joint values, (n,) or (k, n) [rad, m].
            dtheta: joint velocities, same shape.
            ddtheta: joint accelerations, same shape.
            method: ``"pinocchio"``: Pinocchio's frame classical acceleration, one call per
                sample (the reference); ``"closed-form"``: the 2R formula (eq. 2.46) on the
                geometry read from the model, vectorised (15-40 times faster; the optimisers
                use it, and the tests check it equals Pinocchio's to 1e-9). Arms other than
                two revolute joints always use Pinocchio.

        Returns:
            Acceleration vectors, (d,) or (k, d) [m/s^2], d = :attr:`tip_dim`.
        """
        if method not in ("pinocchio", "closed-form"):
            raise ValueError(f"method must be 'pinocchio' or 'closed-form', got {method!r}")
        th, single = self._batch(theta)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        a = np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints)
        g = self.geometry
        if method == "closed-form" and g is not None and g.two_link is not None:
            tl = g.two_link
            pa = tl.offset1 + tl.sign1 * th[:, 0]
            pb = pa + tl.sign2 * th[:, 1] + tl.offset2
            w1 = tl.sign1 * v[:, 0]
            w12 = w1 + tl.sign2 * v[:, 1]
            al1 = tl.sign1 * a[:, 0]
            al12 = al1 + tl.sign2 * a[:, 1]
            ca, sa, cb, sb = np.cos(pa), np.sin(pa), np.cos(pb), np.sin(pb)
            res = np.stack([
                -tl.l1 * (sa * al1 + ca * w1 ** 2) - tl.l2 * (sb * al12 + cb * w12 ** 2),
                tl.l1 * (ca * al1 - sa * w1 ** 2) + tl.l2 * (cb * al12 - sb * w12 ** 2)], axis=1)
            return res[0] if single else res
        out = np.empty((len(th), 3))
        model, data, fid = self.model, self.data, self._fid
        fk, acc = pin.forwardKinematics, pin.getFrameClassicalAcceleration
        Q = self._qs(th)                      # every configuration at once (nq, k)
        for i in range(len(th)):
            fk(model, data, Q[:, i], v[i], a[i])
            out[i] = acc(model, data, fid, _LWA).linear
        res = out if g is None else g.vectors_to_plane(out)
        return res[0] if single else res

    def tip_acceleration_derivatives(self, theta: np.ndarray, dtheta: np.ndarray,
                                     ddtheta: np.ndarray
                                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Derivatives of the closed-form 2R tip acceleration (eq. 2.46) with respect to the
        joint positions, velocities and accelerations, each (k, 2, 2) (``[s, axis, joint]``),
        or None for arms other than two revolute joints."""
        g = self.geometry
        if g is None or g.two_link is None:
            return None
        tl = g.two_link
        th, _ = self._batch(theta)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        a = np.asarray(ddtheta, dtype=float).reshape(-1, self.n_joints)
        s1, s2 = tl.sign1, tl.sign2
        pa = tl.offset1 + s1 * th[:, 0]
        pb = pa + s2 * th[:, 1] + tl.offset2
        w1 = s1 * v[:, 0]
        w12 = w1 + s2 * v[:, 1]
        al1 = s1 * a[:, 0]
        al12 = al1 + s2 * a[:, 1]
        ca, sa, cb, sb = np.cos(pa), np.sin(pa), np.cos(pb), np.sin(pb)
        l1, l2 = tl.l1, tl.l2
        k = len(th)
        # Partial derivatives in the in-plane variables (angle, rate, acceleration of each link).
        x_pa, x_pb = -l1 * (ca * al1 - sa * w1 ** 2), -l2 * (cb * al12 - sb * w12 ** 2)
        y_pa, y_pb = -l1 * (sa * al1 + ca * w1 ** 2), -l2 * (sb * al12 + cb * w12 ** 2)
        x_w1, x_w12 = -2 * l1 * ca * w1, -2 * l2 * cb * w12
        y_w1, y_w12 = -2 * l1 * sa * w1, -2 * l2 * sb * w12
        x_a1, x_a12 = -l1 * sa, -l2 * sb
        y_a1, y_a12 = l1 * ca, l2 * cb

        def chain(xa, xb, ya, yb):
            out = np.empty((k, 2, 2))
            out[:, 0, 0], out[:, 0, 1] = s1 * (xa + xb), s2 * xb
            out[:, 1, 0], out[:, 1, 1] = s1 * (ya + yb), s2 * yb
            return out

        return (chain(x_pa, x_pb, y_pa, y_pb), chain(x_w1, x_w12, y_w1, y_w12),
                chain(x_a1, x_a12, y_a1, y_a12))

    def tip_velocity(self, theta: np.ndarray, dtheta: np.ndarray) -> np.ndarray:
        """The tip's linear velocity, J(q) qdot: in the plane, or in the world for a non-planar
        arm, (k, d) [m/s] (closed form for two revolute joints, Pinocchio's Jacobian else)."""
        th, single = self._batch(theta)
        v = np.asarray(dtheta, dtype=float).reshape(-1, self.n_joints)
        g = self.geometry
        if g is not None and g.two_link is not None:
            tl = g.two_link
            pa = tl.offset1 + tl.sign1 * th[:, 0]
            pb = pa + tl.sign2 * th[:, 1] + tl.offset2
            w1 = tl.sign1 * v[:, 0]
            w12 = w1 + tl.sign2 * v[:, 1]
            res = np.stack([-tl.l1 * np.sin(pa) * w1 - tl.l2 * np.sin(pb) * w12,
                            tl.l1 * np.cos(pa) * w1 + tl.l2 * np.cos(pb) * w12], axis=1)
        else:
            jac = self.jacobian(th)
            res = np.einsum("kdn,kn->kd", jac.reshape(len(th), self.tip_dim, self.n_joints), v)
        return res[0] if single else res
