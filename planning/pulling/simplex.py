"""A small bounded-variable primal simplex for the moment LPs (thesis 2.14, 2.25-2.26).

    maximise  c . p   subject to   sum_i p_i = 1,  sum_i p_i x_i = c_x,  sum_i p_i y_i = c_y,
                                   0 <= p_i <= ub_i   (ub_i = inf for the exact class, U for 2.26).

Only three equality rows, so a basis is three columns and each pivot costs one O(n) pricing pass.
Why this instead of one LP solve per test: the constraints do not depend on omega nor on the
deviation angle (a rigid rotation of points and centre of pressure leaves them unchanged), only the
objective does; so one feasible basis, found once, warm-starts every later solve, which then takes
a few pivots. Bound flips (the U class moves hundreds of points between 0 and U) leave the duals
unchanged, so one pricing pass applies a whole batch of them (the fractional-knapsack structure).
Columns may change (the indeterminate-rotation-centre points move with omega): a moved column
that carries pressure first hands it to an artificial copy, which a phase-1 pass drives out.
"""

from __future__ import annotations

import math

import numpy as np

_FEAS_TOL = 1e-11
_OPT_TOL = 1e-11
_PIV_TOL = 1e-12
_LOWER, _UPPER, _BASIC = 0, 1, 2


class InfeasibleError(ValueError):
    """The equality constraints and bounds admit no pressure distribution."""


class MomentSimplex:
    """Warm-started LP over the moment envelope; columns [1, x_i, y_i], bounds [0, ub_i].

    Slots m..m+2 hold phase-1 artificials, m+3 and m+4 hand-over copies (see update_columns).
    The 3 x 3 basis algebra runs on Python floats; only pricing is vectorised.
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, ub: np.ndarray, target: np.ndarray) -> None:
        m = len(x)
        self.m = m
        spread = 10.0 * (float(np.ptp(x)) + float(np.ptp(y)) + 1.0)
        ang = np.array([0.5, 7.0 / 6.0, 11.0 / 6.0]) * math.pi
        ax, ay = target[0] + spread * np.cos(ang), target[1] + spread * np.sin(ang)
        self.x = np.concatenate([np.asarray(x, float), ax, [0.0, 0.0]])
        self.y = np.concatenate([np.asarray(y, float), ay, [0.0, 0.0]])
        self.ub = np.concatenate([np.asarray(ub, float), [math.inf] * 3, [0.0, 0.0]])
        self.b = (1.0, float(target[0]), float(target[1]))
        self.status = np.zeros(m + 5, dtype=np.int8)
        self.sign = np.where(self.ub > 0, 1.0, 0.0)
        self.basis = [m, m + 1, m + 2]
        self._cost = np.zeros(m + 5)  # the last objective maximised (see duals)
        for j in self.basis:
            self._set_status(j, _BASIC)
        self._refactor()
        cost = np.zeros(m + 5)
        cost[m : m + 3] = -1.0
        if self._iterate(cost) < -1e-9:
            raise InfeasibleError("no pressure distribution of this class has this centre")
        self._retire(range(m, m + 3))

    # ----------------------------------------------------------------------------- bookkeeping
    def _set_status(self, j: int, s: int) -> None:
        self.status[j] = s
        if s == _BASIC:
            self.sign[j] = 0.0
        elif s == _UPPER:
            self.sign[j] = -1.0
        else:
            self.sign[j] = 1.0 if self.ub[j] > 0 else 0.0

    def _retire(self, slots: range | list[int]) -> None:
        """Fix artificial slots at zero; one left basic (at ~0) is swapped for a real column."""
        for j in slots:
            self.ub[j] = 0.0
            if self.status[j] == _BASIC:
                self._evict(j)
            else:
                self._set_status(j, _LOWER)

    def _evict(self, slot: int) -> None:
        """Degenerate pivot: replace a basic artificial at ~0 by the best-conditioned column."""
        i = self.basis.index(slot)
        r0, r1, r2 = self.binv[3 * i : 3 * i + 3]
        alpha = np.abs(r0 + r1 * self.x + r2 * self.y)
        alpha[self.m :] = 0.0
        alpha[self.basis] = 0.0
        j = int(np.argmax(alpha))
        if alpha[j] <= 1e-9:
            return  # rank-deficient points (e.g. one point): the slot stays basic at zero
        self._set_status(slot, _LOWER)
        self.basis[i] = j
        self._set_status(j, _BASIC)
        self._refactor()

    def _refactor(self) -> None:
        """Recompute the basis inverse, the sum over upper-bounded columns and basic values."""
        mask = self.status == _UPPER
        w = self.ub[mask]
        self.upper_sum = [float(w.sum()), float(w @ self.x[mask]), float(w @ self.y[mask])]
        self.binv = _inverse3([(1.0, float(self.x[j]), float(self.y[j])) for j in self.basis])
        rhs = [self.b[k] - self.upper_sum[k] for k in range(3)]
        self.xb = _matvec(self.binv, rhs)

    def primal(self) -> np.ndarray:
        """The current pressure p over the m caller columns."""
        p = np.where(self.status == _UPPER, self.ub, 0.0)
        p[self.basis] = self.xb
        return p[: self.m]

    def value(self, cost: np.ndarray) -> float:
        p = np.where(self.status == _UPPER, self.ub, 0.0)
        p[self.basis] = self.xb
        return float(cost @ p)

    # ----------------------------------------------------------------------------- pivoting
    def _ratio(self, j: int, sigma: float) -> tuple[float, int, int, list[float]]:
        """Largest step t for column j moving in direction sigma; (t, leaving slot, bound, rate)."""
        w = _matvec(self.binv, (1.0, float(self.x[j]), float(self.y[j])))
        rate = [-sigma * w[0], -sigma * w[1], -sigma * w[2]]
        t_max, leave, to = float(self.ub[j]), -1, _LOWER
        for i in range(3):
            r = rate[i]
            if r < -_PIV_TOL:
                t, bound = max(self.xb[i], 0.0) / -r, _LOWER
            elif r > _PIV_TOL and self.ub[self.basis[i]] < math.inf:
                t, bound = max(float(self.ub[self.basis[i]]) - self.xb[i], 0.0) / r, _UPPER
            else:
                continue
            if t < t_max:
                t_max, leave, to = t, i, bound
        return t_max, leave, to, rate

    def _shift(self, j: int, scale: float) -> None:
        u = scale * float(self.ub[j])
        self.upper_sum = [self.upper_sum[0] + u, self.upper_sum[1] + u * float(self.x[j]),
                          self.upper_sum[2] + u * float(self.y[j])]

    def _flip(self, j: int, t: float, rate: list[float]) -> None:
        self.xb = [self.xb[i] + t * rate[i] for i in range(3)]
        if self.status[j] == _LOWER:
            self._shift(j, 1.0)
            self._set_status(j, _UPPER)
        else:
            self._shift(j, -1.0)
            self._set_status(j, _LOWER)

    def _pivot(self, j: int, t: float, leave: int, to: int, rate: list[float]) -> None:
        self.xb = [self.xb[i] + t * rate[i] for i in range(3)]
        if self.status[j] == _UPPER:
            self._shift(j, -1.0)
            value = float(self.ub[j]) - t
        else:
            value = t
        k = self.basis[leave]
        self._set_status(k, to)
        if to == _UPPER:
            self._shift(k, 1.0)
        self._set_status(j, _BASIC)
        self.basis[leave] = j
        self.xb[leave] = value
        self.binv = _inverse3([(1.0, float(self.x[i]), float(self.y[i])) for i in self.basis])

    def _multipliers(self, cost: np.ndarray) -> list[float]:
        """[pi_1, pi_x, pi_y] of the current basis for `cost` (c_B B^-1)."""
        cb = [float(cost[j]) for j in self.basis]
        bi = self.binv
        return [cb[0] * bi[c] + cb[1] * bi[3 + c] + cb[2] * bi[6 + c] for c in range(3)]

    def _score(self, cost: np.ndarray) -> np.ndarray:
        pi = self._multipliers(cost)
        return self.sign * (cost - pi[1] * self.x - pi[2] * self.y - pi[0])

    def _iterate(self, cost: np.ndarray, max_pivots: int = 200000) -> float:
        """Primal simplex from the current feasible basis; returns the optimal value.

        Dantzig pricing; when the best candidate is a bound flip (duals unchanged), further
        candidates in decreasing reduced cost are flipped in the same pass while they stay flips.
        """
        degenerate, bland = 0, False
        for it in range(max_pivots):
            score = self._score(cost)
            if bland:
                cand = np.flatnonzero(score > _OPT_TOL)[:1]
                if len(cand) == 0:
                    return self.value(cost)
                j = int(cand[0])
            else:
                j = int(np.argmax(score))
                if score[j] <= _OPT_TOL:
                    return self.value(cost)
            sigma = 1.0 if self.status[j] == _LOWER else -1.0
            t, leave, to, rate = self._ratio(j, sigma)
            if leave >= 0:
                self._pivot(j, t, leave, to, rate)
                degenerate = degenerate + 1 if t <= 1e-15 else 0
                bland = bland or degenerate > 50
            else:
                if math.isinf(t):
                    raise RuntimeError("unbounded moment LP")
                self._flip(j, t, rate)
                self._flip_batch(score, j)
            if it % 64 == 63:
                self._refactor()
        raise RuntimeError("moment LP did not converge")

    def _flip_batch(self, score: np.ndarray, done: int, size: int = 64) -> None:
        """Flip further priced candidates (each once) until one would need a basis change."""
        cand = np.flatnonzero(score > _OPT_TOL)
        if len(cand) > size:
            cand = cand[np.argpartition(-score[cand], size)[:size]]
        for j in map(int, cand[np.argsort(-score[cand])]):
            if j == done:
                continue
            sigma = 1.0 if self.status[j] == _LOWER else -1.0
            t, leave, _, rate = self._ratio(j, sigma)
            if leave >= 0:
                return
            self._flip(j, t, rate)

    # ----------------------------------------------------------------------------- public
    def maximise(self, objective: np.ndarray) -> float:
        """max objective . p over the feasible set, warm-started from the current basis."""
        cost = np.zeros(self.m + 5)
        cost[: self.m] = objective
        self._cost = cost
        return self._iterate(cost)

    def duals(self) -> np.ndarray:
        """Multipliers [pi_1, pi_x, pi_y] of the three rows for the last objective maximised
        (optimal for it at its solution; any vector is a valid input of `upper_bounds`)."""
        return np.array(self._multipliers(self._cost))

    def upper_bounds(self, objective: np.ndarray, pi: np.ndarray, x: np.ndarray,
                     y: np.ndarray, ub: np.ndarray) -> np.ndarray:
        """Upper bounds on max objective_k . p, one per row k of (objective, x, y, ub): the m
        caller columns changed to row k's (weak LP duality with the multipliers pi).

        For fixed pi_x, pi_y the dual min over pi_1 of pi . b + sum_i ub_i (d_i - pi_1)_+,
        d_i = objective_i - pi_x x_i - pi_y y_i, is a weighted quantile (the fractional knapsack):
        pi_1 is the largest d at which the capacity above it reaches 1, and no lower than the d of
        any unbounded column. No pivots; one sort per row.
        """
        d = np.asarray(objective, float) - pi[1] * x - pi[2] * y
        d = np.where(ub > 0, d, -np.inf)  # columns fixed at zero do not count
        unbounded = np.isinf(ub)
        order = np.argsort(-d, axis=1)
        ds = np.take_along_axis(d, order, axis=1)
        cap = np.take_along_axis(np.where(unbounded, 1.0, ub), order, axis=1)
        reach = np.minimum(np.argmax(np.cumsum(cap, axis=1) >= 1.0, axis=1), d.shape[1] - 1)
        s = ds[np.arange(len(d)), reach]
        s = np.maximum(s, np.max(np.where(unbounded, d, -np.inf), axis=1))
        weight = np.where(unbounded | ~np.isfinite(d), 0.0, ub)
        excess = weight * np.maximum(np.where(weight > 0, d, 0.0) - s[:, None], 0.0)
        return pi[1] * self.b[1] + pi[2] * self.b[2] + s + excess.sum(axis=1)

    def update_columns(self, idx: list[int], x: np.ndarray, y: np.ndarray, ub: np.ndarray) -> None:
        """Change columns idx (positions and bounds), keeping a feasible basis.

        A changed column that carries pressure hands it to an artificial copy of its old self,
        which a phase-1 pass then drives to zero.
        """
        arts: list[int] = []
        for k, j in enumerate(idx):
            moved = x[k] != self.x[j] or y[k] != self.y[j] or ub[k] != self.ub[j]
            if not moved:
                continue
            if self.status[j] != _LOWER:
                a = self.m + 3 + len(arts)
                arts.append(a)
                self.x[a], self.y[a] = self.x[j], self.y[j]
                if self.status[j] == _BASIC:
                    self.ub[a] = math.inf
                    self.basis[self.basis.index(j)] = a
                else:
                    self.ub[a] = self.ub[j]
                self._set_status(a, int(self.status[j]))
                self._set_status(j, _LOWER)
            self.x[j], self.y[j], self.ub[j] = x[k], y[k], ub[k]
            self._set_status(j, _LOWER)
        if not arts:
            return
        self._refactor()
        cost = np.zeros(len(self.x))
        cost[arts] = -1.0
        if self._iterate(cost) < -1e-9:
            raise InfeasibleError("columns changed to an infeasible moment LP")
        self._retire(arts)


def _inverse3(cols: list[tuple[float, float, float]]) -> list[float]:
    """Row-major inverse of the 3 x 3 matrix with the given columns (cofactors)."""
    (a, d, g), (b, e, h), (c, f, i) = cols
    co = [e * i - f * h, c * h - b * i, b * f - c * e,
          f * g - d * i, a * i - c * g, c * d - a * f,
          d * h - e * g, b * g - a * h, a * e - b * d]
    det = a * co[0] + b * co[3] + c * co[6]
    if abs(det) < 1e-300:
        raise np.linalg.LinAlgError("singular basis")
    return [v / det for v in co]


def _matvec(m: list[float], v) -> list[float]:
    return [m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
            m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2]]
