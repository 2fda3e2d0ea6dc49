"""How far from the limit: the time-optimal motion along the designed curve itself.

A plan's trajectory is a spline through knots on the curve: between the knots it leaves the
curve a little (``path_deviation``), and its T depends on the knots. :func:`reference`
estimates the least time in which *any* motion that follows the designed curve exactly can
run it under the plan's own limits (jerk included) and boundary, so that a plan's T can be put
beside it (``robopath reference``, ``plan --reference``).

The motion is ``u(t)``, the curve's parameter in time, a triple integrator: the state
``(u, u', u'')`` at ``N + 1`` nodes equally spaced in time over the free duration ``T``, and a
constant third derivative on each of the ``N`` intervals (direct collocation, exact for the
triple integrator). The joints follow the curve through its inverse kinematics ``q(u)``: the
planner's own IK at :data:`DENSE_KNOTS` parameters (the same branch, orientation and joint
limits as a plan's), interpolated by a quintic spline per joint whose first four derivatives
give, by the chain rule, the joint velocities ``q' u'``, accelerations ``q'' u'^2 + q' u''``
and jerks ``q''' u'^3 + 3 q'' u' u'' + q' u'''`` at the nodes, and the joint state every
sampled family (torque, tip acceleration, ...) takes. Every limit is a row at every node (the
jerk on both sides of it); IPOPT minimises ``T`` with exact first derivatives and a
limited-memory Hessian.

Limits hold at the nodes only, so ``T_N`` converges as the grid is refined (``N`` doubled from
:data:`FIRST_NODES`, each grid started from the last one's optimum split in two, which meets
the dynamics exactly), and the limit is estimated by Richardson extrapolation from the last
three grids: ``T_N = T + C N^-p`` with ``p`` estimated from them (at least
:data:`MIN_ORDER`; else no extrapolation). The error estimate is the change of the
extrapolated value between the last two refinements (or, before two extrapolations, the larger
of the last change of ``T_N`` and the extrapolation's step). Fewer than two converged grids
give no estimate (an error). It stops when the estimate
is below ``rel_tol`` of ``T`` (4 significant digits by default) or the finest grid has
:data:`MAX_NODES` intervals.

This is a local optimum of a non-convex problem, started from a plan's timing: a reference for
what a method that follows the curve can reach, not a certified bound (a plan's spline may cut
a corner and come out slightly below it). A certified lower bound without jerk limits is
TOPP-RA's converged T on the same curve (``robopath compare``).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from . import interrupt as _interrupt
from .constraints import limit_scale
from .exceptions import ConfigError, OptimizerError
from .optimize.programme import SparseTiming

__all__ = ["reference", "attach", "command", "reference_text", "Reference", "ReferenceLevel",
           "JointPath", "CollocationProgramme",
           "DENSE_KNOTS", "FIRST_NODES", "MAX_NODES"]

#: The parameters at which the planner's IK is solved for ``q(u)`` (a quintic spline through
#: them: its fourth derivative is within 1e-6 of the exact one on Example 1's Bezier path).
DENSE_KNOTS = 4097
#: The first grid's intervals, and the finest grid's at most.
FIRST_NODES = 64
MAX_NODES = 2048
#: IPOPT's options for the collocation (tolerances on the rows scaled by their limits).
COLLOCATION_OPTIONS = {"hessian_approximation": "limited-memory", "tol": 1e-10,
                       "acceptable_tol": 1e-8, "constr_viol_tol": 1e-10,
                       "limited_memory_max_history": 20}


def _refuse(config, message: str, value) -> ConfigError:
    where = config.source or "config"
    return ConfigError(f"{where}: path.curve: {message}", value, field="path.curve")


class JointPath:
    """``q(u)`` along the designed curve and its first four derivatives in ``u``.

    Args:
        config: the plan's config (its curve, robot, IK settings and limits).

    Attributes:
        problem: the planner's problem on :data:`DENSE_KNOTS` knots (its robot and limits).
        s0, s1: the curve's parameter interval.
    """

    def __init__(self, config) -> None:
        from scipy.interpolate import make_interp_spline

        from .curves import make_curve
        from .planner import build_problem

        pc = config.path
        if pc.curve == "joints":
            raise _refuse(config, "a joint path has no designed curve to follow (robopath "
                          "reference needs a Cartesian curve)", pc.curve)
        dense = dataclasses.replace(config, path=dataclasses.replace(pc, max_deviation=None,
                                                                     samples=DENSE_KNOTS))
        curve = make_curve(pc.curve, pc.points, order=pc.order)
        if curve.continuity < 2:
            raise _refuse(config, f"a {pc.curve} curve is continuous in {curve.continuity} "
                          "derivative(s) only; following it exactly under a jerk limit means "
                          "stopping where its curvature jumps (the reference needs 2: a "
                          "Bezier curve, or a B-spline of order 4 or more)", pc.curve)
        s0, s1 = curve.path_interval
        params = np.linspace(s0, s1, DENSE_KNOTS)
        self.problem = build_problem(dense, knot_params=params)
        self.s0, self.s1 = float(s0), float(s1)
        spline = make_interp_spline(params, self.problem.joint_knots, k=5)
        self._derivatives = [spline.derivative(d) if d else spline for d in range(5)]

    def __call__(self, u: np.ndarray, order: int = 0) -> np.ndarray:
        """``d^order q / du^order`` at ``u`` (k,): (k, J) [rad, m per unit of u^order];
        beyond the interval (IPOPT may step 1e-8 outside its bounds) the end polynomials
        continue, so that the derivatives stay those of the values."""
        return self._derivatives[order](u)


class CollocationProgramme:
    """The direct collocation on ``N`` intervals (module docstring), in the sparse interface
    :func:`robopath.optimize.ipopt.solve` takes.

    Variables ``x = (T, u_0..N, w_0..N, a_0..N, j_0..N-1)``: the duration [s], the parameter,
    its first and second time derivatives at the nodes, its third on each interval.
    """

    exact_hessian = False
    m = 1                       # the objective is x[0] = T

    def __init__(self, path: JointPath, nodes: int) -> None:
        problem = path.problem
        self.path, self.N = path, int(nodes)
        self.ev = ev = problem.evaluator()
        N, J = self.N, problem.robot.n_joints
        self.J = J
        self.iu = 1 + np.arange(N + 1)
        self.iw = self.iu + N + 1
        self.ia = self.iw + N + 1
        self.ij = 1 + 3 * (N + 1) + np.arange(N)
        self.nx = 1 + 4 * N + 3
        inf = np.inf
        lbx, ubx = np.full(self.nx, -inf), np.full(self.nx, inf)
        lbx[0] = 1e-6
        lbx[self.iu], ubx[self.iu] = path.s0, path.s1
        lbx[self.iu[0]] = ubx[self.iu[0]] = path.s0
        lbx[self.iu[-1]] = ubx[self.iu[-1]] = path.s1
        lbx[self.iw] = 0.0
        ubx[self.iw[[0, -1]]] = 0.0
        if problem.boundary == "rest":
            lbx[self.ia[[0, -1]]] = ubx[self.ia[[0, -1]]] = 0.0
        self.lbx, self.ubx = lbx, ubx
        # Rows: the dynamics (3 per interval), then each limited quantity at every node.
        self.blocks: list[tuple] = []
        lbg, ubg = [np.zeros(3 * N)], [np.zeros(3 * N)]
        k = np.arange(N + 1)
        for fam in ev.exact:
            lo, up = ev.bounds[fam.name]
            order = fam.derivative_order
            for jnt in range(J):
                if not (np.isfinite(lo[jnt]) or np.isfinite(up[jnt])):
                    continue
                scale = float(limit_scale(lo, up)[jnt])
                sides = [(k[1:], k[:-1]), (k[:-1], k[:-1])] if order == 3 else [(k, None)]
                for nodes_, jerks in sides:
                    self.blocks.append(("joint", order, jnt, nodes_, jerks, scale))
                    lbg.append(np.full(len(nodes_), lo[jnt] / scale))
                    ubg.append(np.full(len(nodes_), up[jnt] / scale))
        if any(f.derivative_order > 3 for f in ev.exact if f.limited(ev.limits)):
            raise OptimizerError("the reference handles joint quantities up to the jerk",
                                 "reference")
        offset = 0
        for fam in ev.sampled:
            lo, up = ev.bounds[fam.name]
            width = fam.width(J)
            scale = np.maximum(limit_scale(lo, up), fam.margin_scale)
            for c in range(width):
                if np.isfinite(lo[c]) or np.isfinite(up[c]):
                    self.blocks.append(("sampled", fam, c, offset + c, k, float(scale[c])))
                    lbg.append(np.full(N + 1, lo[c] / scale[c]))
                    ubg.append(np.full(N + 1, up[c] / scale[c]))
            offset += width
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        self.ng = len(self.lbg)
        _, rows, cols = self._rows(self.start(1.0), structure=True)
        keys, self.inverse = np.unique(cols * self.ng + rows, return_inverse=True)
        self.rows, self.cols = keys % self.ng, keys // self.ng
        self.nnz = len(keys)
        self.colptr = np.searchsorted(self.cols, np.arange(self.nx + 1))
        self.evaluations = 0
        self._cache_key: bytes | None = None
        self._cache = None

    # ------------------------------------------------------------------ variables
    def start(self, T: float, timing=None) -> np.ndarray:
        """Variables from a duration [s] and ``timing(t) -> (u, u', u'', u''')`` at the nodes'
        times (default: a quintic rest-to-rest blend from s0 to s1)."""
        N = self.N
        t = np.linspace(0.0, T, N + 1)
        if timing is None:
            tau = t / T
            d = self.path.s1 - self.path.s0
            u = self.path.s0 + d * (10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5)
            w = d * (30 * tau ** 2 - 60 * tau ** 3 + 30 * tau ** 4) / T
            a = d * (60 * tau - 180 * tau ** 2 + 120 * tau ** 3) / T ** 2
            j = np.diff(a) / (T / N)
        else:
            u, w, a, jn = timing(t)
            j = 0.5 * (jn[:-1] + jn[1:])
        x = np.empty(self.nx)
        x[0] = T
        x[self.iu], x[self.iw], x[self.ia], x[self.ij] = u, w, a, j
        return np.clip(x, self.lbx, self.ubx)

    def refined(self, x: np.ndarray) -> np.ndarray:
        """This grid's point on a grid of twice the intervals: every interval split in two at
        its middle, the states there from the exact constant-jerk motion (the dynamics hold
        exactly)."""
        T, u, w, a, j = self.unpack(x)
        h = T / self.N / 2
        um = u[:-1] + w[:-1] * h + a[:-1] * h ** 2 / 2 + j * h ** 3 / 6
        wm = w[:-1] + a[:-1] * h + j * h ** 2 / 2
        am = a[:-1] + j * h

        def interleave(ends, mids):
            out = np.empty(2 * len(mids) + 1)
            out[0::2], out[1::2] = ends, mids
            return out

        return np.concatenate([[T], interleave(u, um), interleave(w, wm), interleave(a, am),
                               np.repeat(j, 2)])

    def unpack(self, x: np.ndarray):
        x = np.asarray(x, dtype=float)
        return x[0], x[self.iu], x[self.iw], x[self.ia], x[self.ij]

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, x: np.ndarray, check: bool = True):
        """Row values (ng,) and the Jacobian's values (nnz,) in the CSC order of (rows, cols)."""
        key = np.asarray(x, dtype=float).tobytes()
        if key == self._cache_key:
            return self._cache
        if check:
            _interrupt.check(1)
        self.evaluations += 1
        g, rows, cols, vals = self._rows(x)
        out = (g, np.bincount(self.inverse, weights=vals, minlength=self.nnz))
        self._cache_key, self._cache = key, out
        return out

    def _rows(self, x: np.ndarray, structure: bool = False):
        N = self.N
        T, u, w, a, j = self.unpack(x)
        D = T / N
        g: list[np.ndarray] = []
        R: list[np.ndarray] = []
        C: list[np.ndarray] = []
        V: list[np.ndarray] = []
        count = 0

        def put(values, cols_, derivs):
            nonlocal count
            r = count + np.arange(len(values))
            count += len(values)
            g.append(values)
            for c_, d_ in zip(cols_, derivs):
                R.append(r)
                C.append(np.broadcast_to(c_, r.shape))
                V.append(np.broadcast_to(d_, r.shape).astype(float))

        i = np.arange(N)
        u0, w0, a0, u1, w1, a1 = u[:-1], w[:-1], a[:-1], u[1:], w[1:], a[1:]
        put(u0 + w0 * D + a0 * D ** 2 / 2 + j * D ** 3 / 6 - u1,
            [0, self.iu[i], self.iw[i], self.ia[i], self.ij, self.iu[i + 1]],
            [(w0 + a0 * D + j * D ** 2 / 2) / N, 1.0, D, D ** 2 / 2, D ** 3 / 6, -1.0])
        put(w0 + a0 * D + j * D ** 2 / 2 - w1,
            [0, self.iw[i], self.ia[i], self.ij, self.iw[i + 1]],
            [(a0 + j * D) / N, 1.0, D, D ** 2 / 2, -1.0])
        put(a0 + j * D - a1, [0, self.ia[i], self.ij, self.ia[i + 1]],
            [j / N, 1.0, D, -1.0])
        qs = [self.path(u, d) for d in range(5)]
        state = (qs[0], qs[1] * w[:, None], qs[2] * w[:, None] ** 2 + qs[1] * a[:, None])
        dyn = None
        for blk in self.blocks:
            if blk[0] == "joint":
                _, order, jn, nodes, jerks, scale = blk
                q0, q1, q2, q3, q4 = (q[nodes, jn] for q in qs)
                ww, aa = w[nodes], a[nodes]
                if order == 0:
                    val, du, dw, da = q0, q1, 0 * ww, 0 * ww
                elif order == 1:
                    val, du, dw, da = q1 * ww, q2 * ww, q1, 0 * ww
                elif order == 2:
                    val, du, dw, da = q2 * ww ** 2 + q1 * aa, q3 * ww ** 2 + q2 * aa, \
                        2 * q2 * ww, q1
                else:
                    jj = j[jerks]
                    val = q3 * ww ** 3 + 3 * q2 * ww * aa + q1 * jj
                    du = q4 * ww ** 3 + 3 * q3 * ww * aa + q2 * jj
                    dw, da = 3 * q3 * ww ** 2 + 3 * q2 * aa, 3 * q2 * ww
                cols_ = [self.iu[nodes], self.iw[nodes], self.ia[nodes]]
                derivs = [du / scale, dw / scale, da / scale]
                if order == 3:
                    cols_.append(self.ij[jerks])
                    derivs.append(q1 / scale)
                put(val / scale, cols_, derivs)
            else:
                _, fam, c, col, nodes, scale = blk
                if dyn is None:
                    dyn = self._sampled(state, qs, w, a)
                vals_, du, dw, da = dyn[col]
                put(vals_ / scale, [self.iu, self.iw, self.ia],
                    [du / scale, dw / scale, da / scale])
        rows = np.concatenate(R)
        cols = np.concatenate(C).astype(np.int64)
        if structure:
            return None, rows, cols
        return np.concatenate(g), rows, cols, np.concatenate(V)

    def _sampled(self, state, qs, w, a) -> dict:
        """Every sampled family's columns at the nodes, with their derivatives in (u, w, a)."""
        ev = self.ev
        q, v, acc = state
        vals = np.column_stack([f.columns(ev.robot, q, v, acc, ev.tip_method)
                                for f in ev.sampled])
        parts = [f.derivatives(ev.robot, q, v, acc, ev.tip_method) for f in ev.sampled]
        dq, dv, da = (np.concatenate([p[i] for p in parts], axis=1) for i in range(3))
        W = w[:, None]
        dq_du, dv_du = qs[1], qs[2] * W
        da_du = qs[3] * W ** 2 + qs[2] * a[:, None]
        dv_dw, da_dw, da_da = qs[1], 2 * qs[2] * W, qs[1]
        out = {}
        for c in range(vals.shape[1]):
            du = (np.einsum("rj,rj->r", dq[:, c], dq_du) + np.einsum("rj,rj->r", dv[:, c], dv_du)
                  + np.einsum("rj,rj->r", da[:, c], da_du))
            dw = np.einsum("rj,rj->r", dv[:, c], dv_dw) + np.einsum("rj,rj->r", da[:, c], da_dw)
            out[c] = (vals[:, c], du, dw, np.einsum("rj,rj->r", da[:, c], da_da))
        return out

    #: The same Jacobian matrix and row violation as the sparse optimiser's programme.
    jacobian = SparseTiming.jacobian
    violation = SparseTiming.violation


@dataclass
class ReferenceLevel:
    """One grid: its intervals, its optimal T [s], IPOPT's status and iterations, and the
    time it took [s]."""

    nodes: int
    T: float
    status: str
    iterations: int
    seconds: float


@dataclass
class Reference:
    """The estimated least time along the designed curve (module docstring).

    Attributes:
        T: the extrapolated time [s].
        error: its estimated error [s].
        order: the convergence order ``p`` estimated from the last three grids (None before
            three, or where the differences do not shrink).
        converged: the error is within ``rel_tol`` of T.
        levels: every grid solved.
        seconds: the whole estimate's time [s].
    """

    T: float
    error: float
    order: float | None
    converged: bool
    levels: list[ReferenceLevel] = field(default_factory=list)
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {"T": self.T, "error": self.error, "order": self.order,
                "converged": self.converged, "seconds": self.seconds,
                "levels": [dataclasses.asdict(lv) for lv in self.levels]}


#: The least convergence order Richardson's extrapolation is trusted with (a ratio of
#: successive differences near 1 would divide by nearly zero).
MIN_ORDER = 0.5


def extrapolate(Ts: list[float]) -> tuple[float, float | None]:
    """Richardson's extrapolation of the last three values of ``T_N`` on grids doubled in
    turn: ``(T, p)``; with fewer values, or differences that do not shrink as ``N^-p`` with
    ``p >=`` :data:`MIN_ORDER`, the last value and None."""
    if len(Ts) < 3:
        return Ts[-1], None
    d1, d2 = Ts[-3] - Ts[-2], Ts[-2] - Ts[-1]
    if d1 == 0 or d2 == 0 or d2 / d1 <= 0:
        return Ts[-1], None
    p = float(np.log2(d1 / d2))
    if p < MIN_ORDER:
        return Ts[-1], None
    return Ts[-1] - d2 / (2 ** p - 1), p


def reference(config, rel_tol: float = 5e-5, first_nodes: int = FIRST_NODES,
              max_nodes: int = MAX_NODES) -> Reference:
    """The least time along ``config``'s designed curve under its limits (module docstring).

    Args:
        config: a :class:`~robopath.config.Config` (or its file) with a Cartesian curve of
            continuity 2 or more.
        rel_tol: stop when the error estimate is below this fraction of T.
        first_nodes: the first grid's intervals (doubled in turn).
        max_nodes: the finest grid's intervals, at most.

    Raises:
        ConfigError: a joint path, or a curve whose curvature jumps (exit 2).
        OptimizerError: IPOPT finds no feasible motion on the first grid.
    """
    from .config import Config, load_config
    from .optimize.ipopt import solve

    t0 = time.perf_counter()
    if not isinstance(config, Config):
        config = load_config(config)
    _interrupt.doing(stage="the curve's IK at 4097 parameters")
    path = JointPath(config)
    _interrupt.doing(stage="the start, a plan on 65 knots")
    timing, T0 = _plan_timing(config)
    _interrupt.begin(None)      # the start plan's best T, knots and count are not the estimate's
    _interrupt.doing(knots=0, evaluations=0)
    levels: list[ReferenceLevel] = []
    nodes, x, prev = int(first_nodes), None, None
    Ts: list[float] = []
    history: list[float] = []       # the extrapolations made
    error, p = np.inf, None
    while True:
        _interrupt.doing(stage=f"grid {len(levels) + 1}, {nodes} intervals" + (
            f", T_N = {levels[-1].T:.5f} s so far" if levels else ""), method="ipopt")
        prog = CollocationProgramme(path, nodes)
        x0 = prog.start(T0, timing) if x is None else prev.refined(x)
        t1 = time.perf_counter()
        res = solve(prog, x0, max_iterations=3000, options=COLLOCATION_OPTIONS)
        _interrupt.check()
        ok = res["status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        if not ok and x is None:
            raise OptimizerError(f"reference: IPOPT found no motion along the curve on "
                                 f"{nodes} intervals ({res['status']})", res["status"])
        if ok:
            x = res["x"]
            levels.append(ReferenceLevel(nodes, float(x[0]), res["status"], res["iterations"],
                                         time.perf_counter() - t1))
            Ts.append(float(x[0]))
            est, p = extrapolate(Ts)
            history = history + [est] if p is not None else []
            # The change of the extrapolation between the last two grids, where both are
            # extrapolations; else the larger of the last change of T_N and the
            # extrapolation's own step from the finest T_N.
            error = abs(history[-1] - history[-2]) if len(history) >= 2 else \
                max(abs(Ts[-1] - Ts[-2]), abs(est - Ts[-1])) if len(Ts) >= 2 else np.inf
            prev = prog
        if (ok and error <= rel_tol * Ts[-1]) or nodes * 2 > max_nodes or not ok:
            break
        nodes *= 2
    if len(Ts) < 2:
        raise OptimizerError(f"reference: IPOPT converged on one grid only ({nodes} "
                             "intervals at most): no error estimate", len(Ts))
    T, p = extrapolate(Ts)
    return Reference(T, float(error), p, bool(error <= rel_tol * T), levels,
                     time.perf_counter() - t0)


def _plan_timing(config):
    """The first grid's start: the timing of a plan on 65 knots (its knots' parameters at
    the knots' times, a monotone cubic), and its T."""
    from scipy.interpolate import PchipInterpolator

    from .planner import build_problem, plan

    short = dataclasses.replace(config, path=dataclasses.replace(
        config.path, max_deviation=None, samples=65))
    problem = build_problem(short)
    start = plan(problem, method="ipopt")
    params = problem.knot_params
    t = np.concatenate([[0.0], np.cumsum(start.intervals)])
    if config.path.boundary == "rest":
        t = np.concatenate([[t[0]], t[2:-2], [t[-1]]])
    f = PchipInterpolator(t, params)
    derivs = [f.derivative(d) for d in (1, 2, 3)]

    def timing(times):
        return (f(times),) + tuple(d(times) for d in derivs)

    return timing, float(t[-1])


def reference_text(ref: Reference) -> str:
    """The estimate as lines: T with its error, then each grid."""
    order = f", order {ref.order:.2f}" if ref.order is not None else ""
    lines = [f"reference along the designed curve: T = {ref.T:.5f} s +- {ref.error:.1g} s "
             f"({'converged' if ref.converged else 'NOT converged'}: Richardson's "
             f"extrapolation of {len(ref.levels)} grids{order}; {ref.seconds:.1f} s)"]
    for lv in ref.levels:
        lines.append(f"  {lv.nodes:5d} intervals: T = {lv.T:.6f} s ({lv.iterations} "
                     f"iterations, {lv.seconds:.2f} s)")
    return "\n".join(lines)


def attach(result, ref: Reference) -> None:
    """``plan --reference``: the estimate put beside ``result``'s T
    (:attr:`~robopath.results.PlanResult.reference`)."""
    result.reference = {"T": ref.T, "error": ref.error, "converged": ref.converged,
                        "ratio": result.total_time / ref.T}


def command(config_file: str, rel_tol: str | None, token=None) -> Reference:
    """``robopath reference``'s estimate: ``--rel-tol`` checked (exit 2 naming it), the config
    read, the estimate made (Ctrl-C and SIGTERM stop it; ``token``: a
    :class:`~robopath.interrupt.StopToken` for the progress display)."""
    import math

    from .config import load_config
    from .interrupt import run_interruptible

    tol = 5e-5
    if rel_tol is not None:
        try:
            tol = float(rel_tol)
        except ValueError:
            tol = math.nan
        if not 0 < tol < 0.1:
            raise ConfigError(f"--rel-tol: expected a number in (0, 0.1), got {rel_tol!r}",
                              rel_tol, field="--rel-tol")
    config = load_config(config_file)
    return run_interruptible(lambda: reference(config, rel_tol=tol), token=token)
