"""The timing problem as a sparse nonlinear programme with exact first derivatives.

The optimisers that search the intervals alone (Hooke-Jeeves, SLSQP) see every constraint as a
function of ``h`` through the spline system of eq. 3.26, whose solution couples every knot to
every interval: their constraint Jacobians are dense. Here the knot positions ``P`` and knot
accelerations ``W`` are variables too, ``x = (h, P, W)``, and eq. 3.26 becomes a set of sparse
equality constraints. Every other constraint then depends on one span only, through
``(h_i, P_i, P_i+1, W_i, W_i+1)``, and the whole Jacobian is banded:

* **spline equations** (eq. 3.26), one row per knot and joint: bilinear in ``h`` and ``W``;
* **acceleration** (eq. 4.13): linear in time on a span, so its extremes are the knot values
  ``W`` themselves, bounds on variables;
* **jerk** (eq. 4.14): ``(W_i+1 - W_i) / h_i``, one row per span and joint;
* **position, velocity** (eq. 4.3, 4.11): per span and joint, the largest and the smallest value
  over the span, found exactly among the span's candidates (its ends, the roots of the
  velocity, the zero of the acceleration); the two position rows follow the smaller and the
  larger root (in ``s``), so that neither jumps to the other root as the span's acceleration
  changes sign;
* **sampled families** (torque, tip acceleration, tip speed, clearance): one row per column and
  sample of a grid (the ends of spans shared), at fixed fractions of the spans. The grid is as
  dense in time as the evaluator's on a path of :data:`GRID_REFERENCE_SPANS` spans (its
  ``samples_per_span`` there; at least :data:`MIN_GRID_SAMPLES` per span on long paths, whose
  spans are short), and the evaluator's own on paths of at most that many spans and wherever
  the clearance is constrained. On Example 1 at 65 knots, 4 samples per span instead of 16
  gave the same T to 1e-7 in half the time. The evaluator's full grid and its refinement
  between the samples are not rows: the result is made feasible for the evaluator, and the
  IPOPT method tightens the rows of a quantity whose refined extreme breaks its limit
  (:func:`robopath.optimize.ipopt.tighten`).

Each row is the value of the quantity at the point ``s*`` (a fraction of the span) where its
extreme lies, and its derivative is the partial derivative at fixed ``s*``. That is exact: at an
interior extreme the quantity's derivative along ``s`` vanishes (the envelope theorem), and at a
span's end ``s*`` is fixed. The chain rule through the spline's closed form (below) is exact;
torques use Pinocchio's ``computeRNEADerivatives`` (central differences on models with mimic
joints, which it refuses), the other sampled families central differences of the model in the
joint state (:meth:`~robopath.constraints.family.SampledFamily.derivatives`).

The spline on one span is evaluated from the span's own variables by :mod:`robopath.span`.
Each exact family declares its rows (:meth:`~robopath.constraints.family.ExactFamily.sparse_rows`:
position, velocity, jerk) or that its limits bound the knot accelerations (acceleration); each
sampled family its columns and their derivatives in the joint state. The programme places and
scales them; it names no family.

``boundary = "rest"`` adds the two virtual knots as free positions and fixes ``W`` at both ends
to zero. Every row is divided by its limit's scale (as :meth:`ConstraintEvaluator.margin_vector`
does), so that feasibility tolerances are relative.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.linalg import splu

from .. import interrupt as _interrupt
from ..constraints import limit_scale
from ..exceptions import OptimizerError
from ..span import SpanState, local_state, span_state
from ..spline import JointSpline

__all__ = ["SparseTiming", "SpanState", "local_state", "span_state", "grid_samples"]

#: The programme samples the sampled families as densely in time as the evaluator does on a
#: path of this many spans (the thesis's 9 clamped knots; at rest the virtual knots add two
#: spans), and at least :data:`MIN_GRID_SAMPLES` times per span (module docstring).
GRID_REFERENCE_SPANS = 8
MIN_GRID_SAMPLES = 4


def grid_samples(samples_per_span: int, spans: int, dense: bool = False) -> int:
    """Samples per span (ends included) of the programme's sampled rows.

    Args:
        samples_per_span: the evaluator's.
        spans: the spans of the path.
        dense: keep the evaluator's (a family whose dips between samples can be deep: the
            clearance).
    """
    if dense:
        return samples_per_span
    return max(min(MIN_GRID_SAMPLES, samples_per_span),
               min(samples_per_span, -(-samples_per_span * GRID_REFERENCE_SPANS // spans)))


class SparseTiming:
    """The constraints of a :class:`~robopath.constraints.ConstraintEvaluator` in the sparse
    variables ``x = (h, P, W)`` (module docstring): values, bounds and the sparse Jacobian.

    Args:
        ev: the optimisers' evaluator (its knots, limits, robot, sampling and boundary).

    Attributes:
        m: spans (intervals); N = m + 1 knots (virtual ones included); J joints.
        nx: variables; ng: constraint rows (the first ``n_eq`` are the spline equations).
        lbx, ubx: variable bounds; lbg, ubg: row bounds (scaled).
        rows, cols: the Jacobian's structure (COO, fixed).
        derivative_notes: how each sampled family is differentiated.
    """

    #: :meth:`hessian` gives IPOPT the Lagrangian's exact Hessian.
    exact_hessian = True

    def __init__(self, ev) -> None:
        self.ev = ev
        self.rest = ev.boundary == "rest"
        K = ev.knots
        n, J = K.shape
        N = n + 2 if self.rest else n
        m = N - 1
        self.N, self.m, self.J = N, m, J
        self.samples = grid_samples(ev.samples_per_span, m, dense=any(
            f.refine_within > 0 for f in ev.sampled))
        self.ih = np.arange(m)
        self.iP = m + np.arange(N * J).reshape(N, J)
        self.iW = m + N * J + np.arange(N * J).reshape(N, J)
        self.nx = m + 2 * N * J
        inf = np.inf
        # Fixed knot positions (lb = ub; the virtual ones free), knot accelerations bounded by
        # the acceleration limits (zero at both ends at rest).
        P = np.zeros((N, J))
        free = np.zeros(N, dtype=bool)
        if self.rest:
            P[0], P[-1], P[2:-2] = K[0], K[-1], K[1:-1]
            free[[1, N - 2]] = True
        else:
            P[:] = K
        self.P_fixed, self.P_free = P, free
        lbx = np.empty(self.nx)
        ubx = np.empty(self.nx)
        lbx[:m], ubx[:m] = 0.0, inf
        lbx[self.iP], ubx[self.iP] = P, P
        lbx[self.iP[free]], ubx[self.iP[free]] = -inf, inf
        lbx[self.iW], ubx[self.iW] = -inf, inf
        for fam in ev.exact:        # acceleration: its extremes are the knot values W
            if fam.knot_bounds:
                lo, up = ev.bounds[fam.name]
                lbx[self.iW] = np.maximum(lbx[self.iW], np.broadcast_to(lo, (N, J)))
                ubx[self.iW] = np.minimum(ubx[self.iW], np.broadcast_to(up, (N, J)))
        if self.rest:
            lbx[self.iW[[0, -1]]] = 0.0
            ubx[self.iW[[0, -1]]] = 0.0
        self.lbx, self.ubx = lbx, ubx
        # ---- rows (numbered by _finalise, in the order of the blocks)
        self.blocks: list[dict] = []

        def add_block(kind: str, span: np.ndarray, col: np.ndarray, local_cols: np.ndarray,
                      lower: np.ndarray, upper: np.ndarray, **extra) -> None:
            self.blocks.append(dict(kind=kind, span=span, col=col, width=local_cols.shape[1],
                                    local=local_cols, lower=np.asarray(lower, dtype=float),
                                    upper=np.asarray(upper, dtype=float), **extra))

        # Spline equations, knot k joint j: h_{k-1}, h_k, P_{k-1..k+1}, W_{k-1..k+1}.
        kk, jj = np.meshgrid(np.arange(N), np.arange(J), indexing="ij")
        kk, jj = kk.reshape(-1), jj.reshape(-1)
        km, kp = np.clip(kk - 1, 0, m - 1), np.clip(kk, 0, m - 1)
        kl, kr = np.clip(kk - 1, 0, N - 1), np.clip(kk + 1, 0, N - 1)
        # (At the ends a clipped neighbour repeats a column with a zero coefficient; repeated
        # entries are summed into one, see ``self.inverse``.)
        local = np.stack([km, kp, self.iP[kl, jj], self.iP[kk, jj], self.iP[kr, jj],
                          self.iW[kl, jj], self.iW[kk, jj], self.iW[kr, jj]], axis=1)
        add_block("spline", kk, jj, local, np.zeros(len(kk)), np.zeros(len(kk)))
        self.n_eq = len(kk)
        # The exact families' rows, each on one span: h_i, P_i, P_i+1, W_i, W_i+1 of joint j
        # (their fraction of the span fixed, or moving smoothly with the variables).
        # One block per kind of row, every limited joint in it (per-row scales).
        spans = np.arange(m)
        for fam in ev.exact:
            lo, up = ev.bounds[fam.name]
            scale = limit_scale(lo, up)
            joints = np.array([j for j in range(J) if np.isfinite(lo[j]) or np.isfinite(up[j])],
                              dtype=int)
            kinds = fam.sparse_rows()
            if len(joints) and not kinds and not fam.knot_bounds:
                raise OptimizerError(f"limits.{fam.name}: the {fam.label} family declares no "
                                     "rows for the sparse programme (SpanRows), so SLSQP and "
                                     "IPOPT cannot hold it; use hooke-jeeves", fam.name)
            for kind in kinds:
                sp_idx = spans[kind.first:]
                if len(sp_idx) == 0 or len(joints) == 0:
                    continue
                span = np.tile(sp_idx, len(joints))
                col = np.repeat(joints, len(sp_idx))
                local = np.stack([span, self.iP[span, col], self.iP[span + 1, col],
                                  self.iW[span, col], self.iW[span + 1, col]], axis=1)
                add_block("exact", span, col, local, lo[col] / scale[col], up[col] / scale[col],
                          scale=scale[col], rows_of=kind, family=fam)
        if self.rest:   # the virtual knots' positions are variables: bounded like positions
            for fam in ev.exact:
                if fam.derivative_order == 0:       # the position's limits
                    lo, up = ev.bounds[fam.name]
                    for k in (1, N - 2):
                        lbx[self.iP[k]] = np.maximum(lbx[self.iP[k]], lo)
                        ubx[self.iP[k]] = np.minimum(ubx[self.iP[k]], up)
        # Sampled families on the programme's grid (grid_samples per span, ends shared):
        # h_i and every joint's P_i, P_i+1, W_i, W_i+1.
        S = self.samples
        frac = np.linspace(0.0, 1.0, S)[:-1]
        g_span = np.concatenate([np.repeat(spans, S - 1), [m - 1]])
        g_s = np.concatenate([np.tile(frac, m), [1.0]])
        self.grid_span, self.grid_s = g_span, g_s
        # Only the families with a finite limit have rows (an unconstrained tip acceleration is
        # reported by the evaluator, never differentiated here).
        self.sampled = [f for f in ev.sampled
                        if np.any(np.isfinite(ev.bounds[f.name][0]))
                        or np.any(np.isfinite(ev.bounds[f.name][1]))]
        self.derivative_notes = {}
        local_all = np.concatenate([g_span[:, None], self.iP[g_span], self.iP[g_span + 1],
                                    self.iW[g_span], self.iW[g_span + 1]], axis=1)
        self._grid_local = local_all
        offset = 0
        r = len(g_span)
        for fam in self.sampled:
            lo, up = ev.bounds[fam.name]
            width = fam.width(J)
            scale = np.maximum(limit_scale(lo, up), fam.margin_scale)
            note = fam.derivative_note(ev.robot, ev.tip_method)
            self.derivative_notes[fam.name] = note
            for c in range(width):
                if not (np.isfinite(lo[c]) or np.isfinite(up[c])):
                    continue
                add_block("sampled", g_span, np.full(r, c), local_all,
                          np.full(r, lo[c] / scale[c]), np.full(r, up[c] / scale[c]),
                          scale=scale[c], family=fam, column=offset + c, grid=np.arange(r))
            offset += width
        self.screened_out = 0
        self.evaluations = 0
        self._finalise()

    def _finalise(self) -> None:
        """Number the blocks' rows and build the Jacobian's and the Hessian's structure."""
        count = 0
        for b in self.blocks:
            b["rows"] = count + np.arange(len(b["span"]))
            count += len(b["span"])
        self.ng = count
        blocks = self.blocks
        raw_rows = np.concatenate([np.repeat(b["rows"], b["width"]) for b in blocks])
        raw_cols = np.concatenate([b["local"].reshape(-1) for b in blocks]).astype(np.int64)
        self.lbg = np.concatenate([b["lower"] for b in blocks])
        self.ubg = np.concatenate([b["upper"] for b in blocks])
        # The structure without repeats, in compressed-column (CSC) order; ``inverse`` maps
        # each computed entry to its place (repeats are summed).
        keys, self.inverse = np.unique(raw_cols * self.ng + raw_rows, return_inverse=True)
        self.rows, self.cols = keys % self.ng, keys // self.ng
        self.nnz = len(keys)
        self.colptr = np.searchsorted(self.cols, np.arange(self.nx + 1))
        # The sampled rows' grid points (all of them, or those screened in), and each sampled
        # block's rows among them.
        sampled = [b for b in blocks if b["kind"] == "sampled"]
        self._sampled_columns = sorted({b["column"] for b in sampled})
        self.grid_used = np.unique(np.concatenate([b["grid"] for b in sampled])) if sampled \
            else np.zeros(0, dtype=int)
        for b in sampled:
            b["grid_pos"] = np.searchsorted(self.grid_used, b["grid"])
        # The Hessian of the Lagrangian: upper triangle (row <= column), CSC order. Each row
        # contributes its local k x k Hessian; the ordered local pairs (a, b) whose global
        # columns satisfy col[a] <= col[b] land on entry (col[a], col[b]).
        # Every sampled row of a grid point shares that point's local variables: one local
        # Hessian per used grid point carries the weighted sum of all of them
        # (:meth:`_sampled_hessians`); the sampled blocks have no entries of their own.
        hkeys = []
        carriers = [self._grid_local[self.grid_used]] if sampled else []
        self._hess_keep = []
        for L in carriers + [b["local"] for b in blocks if b["kind"] != "sampled"]:
            k = L.shape[1]
            ga = np.repeat(L, k, axis=1)                 # (r, k*k): a major
            gb = np.tile(L, (1, k))
            keep = (ga <= gb).reshape(-1)
            self._hess_keep.append(np.flatnonzero(keep))
            hkeys.append(gb.reshape(-1)[keep] * self.nx + ga.reshape(-1)[keep])
        hk, self.hess_inverse = np.unique(np.concatenate(hkeys), return_inverse=True)
        self.hess_rows, self.hess_cols = hk % self.nx, hk // self.nx
        self.hess_nnz = len(hk)
        self.hess_colptr = np.searchsorted(self.hess_cols, np.arange(self.nx + 1))
        self._cache_key: bytes | None = None
        self._cache: tuple[np.ndarray, np.ndarray] | None = None
        self._ycols: np.ndarray | None = None      # reduced(): the spline's free variables

    def screened(self, keep: np.ndarray) -> "SparseTiming":
        """The programme with only the rows ``keep`` (a mask over :attr:`ng`; the spline
        equations always stay), their bounds as they are now, the same variables and bounds.

        Every row depends on one span's variables, so dropping rows leaves the rest as they
        are: the optimiser solves the smaller programme and checks the whole one at its result
        (:func:`robopath.optimize.ipopt.solve_screened`).
        """
        keep = np.asarray(keep, dtype=bool).copy()
        keep[:self.n_eq] = True
        out = object.__new__(SparseTiming)
        out.__dict__.update(self.__dict__)
        out.lbx, out.ubx = self.lbx.copy(), self.ubx.copy()
        out.blocks = []
        for b in self.blocks:
            sel = np.flatnonzero(keep[b["rows"]])
            if len(sel) == 0 and b["kind"] != "spline":
                continue
            nb = dict(b)
            for name in ("span", "col", "local", "grid"):
                if name in b:
                    nb[name] = b[name][sel]
            nb["lower"], nb["upper"] = self.lbg[b["rows"]][sel], self.ubg[b["rows"]][sel]
            if isinstance(b.get("scale"), np.ndarray):
                nb["scale"] = b["scale"][sel]
            out.blocks.append(nb)
        out.screened_out = int(self.ng - keep.sum())
        out.evaluations = 0
        out._finalise()
        return out

    def near(self, g: np.ndarray, margin: float) -> np.ndarray:
        """The rows within ``margin`` (scaled: a fraction of the limit) of a bound, or beyond
        it, at row values ``g``; the spline equations and the rows of every family that is
        not :attr:`~robopath.constraints.family.Family.screened` always."""
        with np.errstate(invalid="ignore"):
            out = (g > self.ubg - margin) | (g < self.lbg + margin)
        out[:self.n_eq] = True
        for b in self.blocks:
            if b["kind"] != "spline" and not b["family"].screened:
                out[b["rows"]] = True
        return out

    # ------------------------------------------------------------------ variables
    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``x`` to ``(h (m,), P (N, J), W (N, J))``."""
        x = np.asarray(x, dtype=float)
        return x[:self.m], x[self.iP], x[self.iW]

    def point(self, h: np.ndarray) -> np.ndarray:
        """The variables of the spline through the knots with intervals ``h`` (P, W fitted)."""
        h = np.asarray(h, dtype=float)
        sp = JointSpline.fit_rest(self.ev.knots, h) if self.rest else \
            JointSpline.fit(self.ev.knots, h)
        x = np.empty(self.nx)
        x[:self.m] = h
        x[self.iP] = sp.knots
        x[self.iW] = sp.acc
        if self.rest:       # exactly the fixed zeros (the fit leaves ~1e-17)
            x[self.iW[[0, -1]]] = 0.0
        return x

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, x: np.ndarray, check: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Row values (ng,) and the Jacobian's values (nnz,), in the CSC order of :attr:`rows`,
        :attr:`cols`."""
        key = np.asarray(x, dtype=float).tobytes()
        if key == self._cache_key and self._cache is not None:
            return self._cache
        if check:
            _interrupt.check(1)
        self.evaluations += 1
        h, P, W = self.unpack(x)
        g = np.empty(self.ng)
        jac: list[np.ndarray] = []
        dyn = None
        for b in self.blocks:
            kind = b["kind"]
            if kind == "spline":
                val, d = self._spline_rows(h, P, W)
            elif kind == "exact":
                val, d = b["rows_of"].local(*self._span_variables(h, P, W, b))
                val, d = val / b["scale"], d / b["scale"][:, None]
            else:
                if dyn is None:
                    dyn = self._sampled_rows(h, P, W)
                val, d = dyn[b["column"]]
                pos = b["grid_pos"]
                val, d = val[pos] / b["scale"], d[pos] / b["scale"]
            g[b["rows"]] = val
            jac.append(d.reshape(-1))
        raw = np.concatenate(jac) if jac else np.zeros(0)
        out = (g, np.bincount(self.inverse, weights=raw, minlength=self.nnz))
        self._cache_key, self._cache = key, out
        return out

    def _spline_rows(self, h, P, W):
        """Eq. 3.26 at every knot and joint, and its derivatives (columns as built)."""
        N, m = self.N, self.m
        k = np.repeat(np.arange(N), self.J)
        j = np.tile(np.arange(self.J), N)
        hl = np.where(k > 0, h[np.clip(k - 1, 0, m - 1)], 0.0)     # span before knot k
        hr = np.where(k < m, h[np.clip(k, 0, m - 1)], 0.0)         # span after
        kl, kr = np.clip(k - 1, 0, N - 1), np.clip(k + 1, 0, N - 1)
        pl, pc, pr = P[kl, j], P[k, j], P[kr, j]
        wl, wc, wr = W[kl, j], W[k, j], W[kr, j]
        has_l, has_r = k > 0, k < m
        with np.errstate(divide="ignore", invalid="ignore"):
            sl = np.where(has_l, (pc - pl) / np.where(has_l, hl, 1.0), 0.0)
            sr = np.where(has_r, (pr - pc) / np.where(has_r, hr, 1.0), 0.0)
        val = hl * wl * has_l + 2 * (hl + hr) * wc + hr * wr * has_r - 6 * sr + 6 * sl
        # Derivatives in the local column order: h_l, h_r, P_l, P_c, P_r, W_l, W_c, W_r.
        safe_l, safe_r = np.where(has_l, hl, 1.0), np.where(has_r, hr, 1.0)
        d = np.zeros((len(k), 8))
        d[:, 0] = np.where(has_l, wl + 2 * wc - 6 * sl / safe_l, 0.0)
        d[:, 1] = np.where(has_r, 2 * wc + wr + 6 * sr / safe_r, 0.0)
        d[:, 2] = np.where(has_l, -6 / safe_l, 0.0)
        d[:, 3] = np.where(has_l, 6 / safe_l, 0.0) + np.where(has_r, 6 / safe_r, 0.0)
        d[:, 4] = np.where(has_r, -6 / safe_r, 0.0)
        d[:, 5] = np.where(has_l, hl, 0.0)
        d[:, 6] = 2 * (hl + hr)
        d[:, 7] = np.where(has_r, hr, 0.0)
        return val, d

    def _span_variables(self, h, P, W, b) -> tuple[np.ndarray, ...]:
        """Each row's span variables ``(h_i, P_i, P_i+1, W_i, W_i+1)`` of its joint (r,)."""
        i, j = b["span"], b["col"]
        return h[i], P[i, j], P[i + 1, j], W[i, j], W[i + 1, j]

    def _sampled_rows(self, h, P, W) -> dict:
        """Every sampled column on the used grid points (:attr:`grid_used`), with its
        derivatives in each point's span variables (h_i, P_i[J], P_i+1[J], W_i[J], W_i+1[J]):
        {column: (values, derivatives)}."""
        sp = self.grid_span[self.grid_used]
        return self._sampled_local(h[sp], P[sp], P[sp + 1], W[sp], W[sp + 1],
                                   self.grid_s[self.grid_used])

    def _sampled_local(self, hi, p0, p1, w0, w1, s) -> dict:
        """:meth:`_sampled_rows` from each grid point's own span variables and fraction."""
        J = self.J
        st = local_state(hi, p0, p1, w0, w1, s)
        cvals = self._columns(st.q, st.v, st.a)                          # (r, C)
        dq, dv, da = self._column_derivatives(st.q, st.v, st.a)          # (r, C, J) each
        out = {}
        for c in self._sampled_columns:
            tot = dq[:, c, :, None] * st.dq + dv[:, c, :, None] * st.dv + \
                da[:, c, :, None] * st.da                                  # (r, J, 5)
            d = np.empty((len(cvals), 1 + 4 * J))
            d[:, 0] = tot[:, :, 0].sum(axis=1)
            for t in range(4):
                d[:, 1 + t * J:1 + (t + 1) * J] = tot[:, :, 1 + t]
            out[c] = (cvals[:, c], d)
        return out

    def _sampled_hessians(self, h, P, W, weights: dict) -> np.ndarray:
        """The weighted sum of every sampled column's local Hessian on the grid, (r, k, k).

        ``weights[c]`` (r,) multiplies column ``c`` on the used grid points (its rows'
        multipliers over its scale, zero where it has no row). By
        the chain rule through the spline, ``H = Js^T H_state Js + sum_j (dc/dq_j d2q_j +
        dc/dv_j d2v_j)``: ``Js`` is the joint state's exact Jacobian in the span's variables
        and the second term the spline's own curvature (exact; the acceleration is linear in
        the variables). ``H_state``, the weighted quantities' Hessian in the joint state, is
        forward differences of their weighted exact derivatives along the state directions each
        family names in ``second_order`` (torque: positions and velocities, since it is linear
        in the accelerations), for every grid point at once.
        """
        sp = self.grid_span[self.grid_used]
        grid_s = self.grid_s[self.grid_used]
        J = self.J
        k = 1 + 4 * J
        hi, p0, p1, w0, w1 = h[sp], P[sp], P[sp + 1], W[sp], W[sp + 1]
        st = local_state(hi, p0, p1, w0, w1, grid_s)
        r = len(sp)
        # The joint state's Jacobian in the local variables: (r, 3J, k).
        Js = np.zeros((r, 3 * J, k))
        for blk, dstate in enumerate((st.dq, st.dv, st.da)):
            for j in range(J):
                Js[:, blk * J + j, 0] = dstate[:, j, 0]
                for t in range(4):
                    Js[:, blk * J + j, 1 + t * J + j] = dstate[:, j, 1 + t]
        state = [st.q, st.v, st.a]
        names = ("q", "v", "a")
        Hs = np.zeros((r, 3 * J, 3 * J))
        gw = np.zeros((r, 3 * J))                 # the weighted gradient in the state
        col0 = 0
        for fam in self.sampled:
            width = fam.width(J)
            cols = [c for c in self._sampled_columns if col0 <= c < col0 + width]
            if not cols:
                col0 += width
                continue
            wf = np.zeros((r, width))
            for c in cols:
                wf[:, c - col0] = weights.get(c, 0.0)

            order = fam.second_order
            done = np.repeat(np.array([n in order for n in names]), J)
            dirs = np.flatnonzero(done)                    # the differenced state directions
            # The state, then one moved copy per direction, in one call.
            moved = [np.tile(z, (1 + len(dirs), 1)) for z in state]
            steps = []
            for k, d in enumerate(dirs):
                blk, j = divmod(int(d), J)
                x = state[blk][:, j]
                step = 1e-6 * np.maximum(np.abs(x), 1.0)
                moved[blk][(k + 1) * r:(k + 2) * r, j] = x + step
                steps.append(step)
            g_all = np.concatenate(fam.derivatives(self.ev.robot, *moved, self.ev.tip_method),
                                   axis=2).reshape(1 + len(dirs), r, width, 3 * J)
            g_all = np.einsum("rc,krcd->krd", wf, g_all)                        # weighted
            base = g_all[0]
            gw += base
            Hf = np.zeros((r, 3 * J, 3 * J))
            for k, d in enumerate(dirs):
                col = (g_all[k + 1] - base) / steps[k][:, None]                   # (r, 3J)
                Hf[:, :, d] += col
                Hf[:, d, :] += col
                Hf[:, d, d] -= col[:, d]
            # Entries along two differenced directions were added twice: halve them.
            off = (done[:, None] & done[None, :]) & ~np.eye(3 * J, dtype=bool)
            Hf[:, off] *= 0.5
            Hs += Hf
            col0 += width
        H = Js.transpose(0, 2, 1) @ (Hs @ Js)
        # The spline's curvature per joint: only (h, h) and (h, other) entries.
        s_ = grid_s[:, None]
        u = 1.0 - s_
        hh = hi[:, None]
        c0, c1 = (u ** 3 - u) / 6.0, (s_ ** 3 - s_) / 6.0
        d0, d1 = (1.0 - 3.0 * u ** 2) / 6.0, (3.0 * s_ ** 2 - 1.0) / 6.0
        q2 = {"hh": 2 * (w0 * c0 + w1 * c1), 2: 2 * hh * c0 + 0 * w0, 3: 2 * hh * c1 + 0 * w0}
        v2 = {"hh": 2 * (p1 - p0) / hh ** 3, 0: 1 / hh ** 2 + 0 * p0, 1: -1 / hh ** 2 + 0 * p0,
              2: d0 + 0 * p0, 3: d1 + 0 * p0}
        gq, gv = gw[:, :J], gw[:, J:2 * J]
        H[:, 0, 0] += (gq * q2["hh"] + gv * v2["hh"]).sum(axis=1)
        for t in range(4):
            val = gv * v2[t] + (gq * q2[t] if t in q2 else 0.0)
            H[:, 0, 1 + t * J:1 + (t + 1) * J] += val
            H[:, 1 + t * J:1 + (t + 1) * J, 0] += val
        return H

    def hessian(self, x: np.ndarray, lam: np.ndarray, check: bool = True) -> np.ndarray:
        """The Hessian of ``lam^T g`` (the objective is linear), upper triangle, values in the
        CSC order of (:attr:`hess_rows`, :attr:`hess_cols`).

        Exact second derivatives for the spline equations and the joint rows (with the
        envelope's term where a row's fraction moves), forward differences of the exact
        gradients for the sampled rows.
        """
        if check:
            _interrupt.check()
        h, P, W = self.unpack(x)
        lam = np.asarray(lam, dtype=float).reshape(-1)
        parts = []
        keep = iter(self._hess_keep)
        if len(self.grid_used):    # one carrier for every sampled row (_finalise)
            weights: dict = {}
            for b in self.blocks:
                if b["kind"] == "sampled":
                    w = weights.setdefault(b["column"], np.zeros(len(self.grid_used)))
                    w[b["grid_pos"]] += lam[b["rows"]] / b["scale"]
            sampled = self._sampled_hessians(h, P, W, weights)
            parts.append(sampled.reshape(-1)[next(keep)])
        for b in self.blocks:
            kind = b["kind"]
            if kind == "sampled":
                continue
            if kind == "spline":
                Hl = self._spline_hessians(h, P, W)
            else:       # an exact family's rows
                Hl = b["rows_of"].hessians(*self._span_variables(h, P, W, b))
                Hl = Hl / b["scale"][:, None, None]
            Hl = Hl * lam[b["rows"]][:, None, None]
            parts.append(Hl.reshape(-1)[next(keep)])
        return np.bincount(self.hess_inverse, weights=np.concatenate(parts),
                           minlength=self.hess_nnz)

    def _spline_hessians(self, h, P, W) -> np.ndarray:
        """Local Hessians (r, 8, 8) of eq. 3.26 in (h_l, h_r, P_l, P_c, P_r, W_l, W_c, W_r)."""
        N, m = self.N, self.m
        k = np.repeat(np.arange(N), self.J)
        j = np.tile(np.arange(self.J), N)
        has_l, has_r = k > 0, k < m
        hl = np.where(has_l, h[np.clip(k - 1, 0, m - 1)], 1.0)
        hr = np.where(has_r, h[np.clip(k, 0, m - 1)], 1.0)
        kl, kr = np.clip(k - 1, 0, N - 1), np.clip(k + 1, 0, N - 1)
        pl, pc, pr = P[kl, j], P[k, j], P[kr, j]
        H = np.zeros((len(k), 8, 8))
        L, R = has_l.astype(float), has_r.astype(float)

        def put(a: int, b: int, v: np.ndarray) -> None:
            H[:, a, b] = v
            H[:, b, a] = v

        put(0, 0, L * 12 * (pc - pl) / hl ** 3)
        put(0, 2, L * 6 / hl ** 2)
        put(0, 3, -L * 6 / hl ** 2)
        put(0, 5, L)
        put(0, 6, 2 * L)
        put(1, 1, -R * 12 * (pr - pc) / hr ** 3)
        put(1, 4, R * 6 / hr ** 2)
        put(1, 3, -R * 6 / hr ** 2)
        put(1, 6, 2 * R)
        put(1, 7, R)
        return H

    def _columns(self, q, v, a) -> np.ndarray:
        ev = self.ev
        return np.column_stack([f.columns(ev.robot, q, v, a, ev.tip_method)
                                for f in self.sampled])

    def _column_derivatives(self, q, v, a):
        ev = self.ev
        parts = [f.derivatives(ev.robot, q, v, a, ev.tip_method) for f in self.sampled]
        return tuple(np.concatenate([p[i] for p in parts], axis=1) for i in range(3))

    # ------------------------------------------------------------------ helpers
    def jacobian(self, x: np.ndarray) -> sparse.csr_matrix:
        """The Jacobian as a sparse matrix (ng, nx)."""
        _, vals = self.evaluate(x)
        return sparse.csr_matrix((vals, (self.rows, self.cols)), shape=(self.ng, self.nx))

    def violation(self, g: np.ndarray) -> float:
        """The largest scaled violation of the row bounds (0 when every row holds)."""
        return float(max(0.0, np.max(self.lbg - g, initial=0.0), np.max(g - self.ubg, initial=0.0)))

    def holds(self, x: np.ndarray, tol: float = 1e-7, check: bool = True) -> bool:
        """Whether every row holds at ``x`` to ``tol`` (scaled; ``check``: as :meth:`evaluate`)."""
        return self.violation(self.evaluate(x, check=check)[0]) <= tol

    def reduced(self, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The inequality rows as functions of the intervals alone, and their exact derivative.

        The spline equations define the free positions and accelerations ``y(h)``; implicit
        differentiation gives ``dy/dh = -E_y^-1 E_h``, and the rows' total derivative is
        ``G_h + G_y dy/dh`` (the acceleration bounds on ``W`` are appended as rows). Dense
        algebra for the sizes SLSQP takes (the Jacobian below 4e6 entries), sparse above.

        Returns:
            ``(values (r,), jacobian (r, m))`` of the inequality rows, then the accelerations.
        """
        x = self.point(h)
        g, vals = self.evaluate(x)
        if self._ycols is None:
            free = np.ones(self.nx, dtype=bool)
            free[:self.m] = False
            free &= ~(self.lbx == self.ubx)
            self._ycols = np.flatnonzero(free)
            pos = np.full(self.nx, -1)
            pos[self._ycols] = np.arange(len(self._ycols))
            self._wpos = pos[self.iW.reshape(-1)]
        ycols, m, ne = self._ycols, self.m, self.n_eq
        if self.ng * self.nx <= 4_000_000:
            D = np.zeros((self.ng, self.nx))
            D[self.rows, self.cols] = vals
            dy = -np.linalg.solve(D[:ne, ycols], D[:ne, :m])                   # (ny, m)
            total = D[ne:, :m] + D[ne:, ycols] @ dy
        else:
            Jm = sparse.csc_matrix((vals, self.rows, self.colptr), shape=(self.ng, self.nx))
            E, G = Jm[:ne], Jm[ne:]
            dy = -splu(E[:, ycols].tocsc()).solve(E[:, :m].toarray())
            total = G[:, :m].toarray() + G[:, ycols] @ dy
        dW = np.zeros((len(self._wpos), m))
        has = self._wpos >= 0
        dW[has] = dy[self._wpos[has]]
        return np.concatenate([g[ne:], x[self.iW.reshape(-1)]]), np.vstack([total, dW])
