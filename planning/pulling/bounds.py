"""Exact angular-velocity bounds of a pulled object (thesis section 2.5.1-2.5.2, Algorithm 1).

For a centre of pressure c and a convex class K of normalised discrete pressures (the exact class
C, or (2.26) with the bound U), omega is feasible iff some p in K has zero moment (Definition 2.1,
2.14, 2.25). With Mmax(omega) = max_p sum p g(omega) and Mmin the min over the same set, both are
non-increasing in omega (each g is, see `moments.py`), so the feasible set is the interval
[omega_lo, omega_hi] with Mmin(omega_lo) = 0 and Mmax(omega_hi) = 0 (Theorem 2.4, Corollary 2.5).

Each end is found from one side like Dinkelbach's method: the maximiser p* at a feasible omega_k
rotates with omega_{k+1} = omega(p*) >= omega_k (zero moment of p*), itself feasible; the sequence
stops on a vertex of K in a few steps. A probe at omega_k + tol/2 then certifies the end to the
bisection tolerance of Algorithm 1; if a probe is feasible (the indeterminate points below can stall
the steps), the search goes on by bracketing, as Algorithm 1's bisection does. Every Mmax / Mmin is
one warm-started LP (`simplex.py`); `reference.py` has the literal Algorithm 1 on Drake + Clp.

Indeterminate rotation centre (the authors' protocol): when the rotation centre [x_r, 0] lies
inside the object, two extra points (x_r, 0, +x_r) and (x_r, 0, -x_r) join the moment surface,
with the same pressure bound as every other point. They move with omega, so the class is no longer
fixed and the feasible set can be a union of intervals (a sparse support: [7.43, 7.76] and
[10.45, 11.59] rad/m; Table 2.1's 31 quick cases, 61 angles: 25 of 7,564 bounds lay on a further
interval, up to 10 % beyond). Any further interval lies where the extra points are on, so after
each end the search tests the rotation centres x_r of a grid along the axis's segments inside
the object (the support points' spacing apart), beyond that end; from the outermost feasible one
it finds that interval's end, and repeats. The bounds are then the hull of the feasible set, up
to intervals whose rotation centres fall between two grid points. A grid point costs an LP only
when the last LP's multipliers cannot already certify it infeasible (weak duality,
`MomentSimplex.upper_bounds`), which on Table 2.1 is almost never.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence

import numpy as np

from planning.pulling.moments import secant_or_middle, unit_moments, zero_moment_omega
from planning.pulling.simplex import InfeasibleError, MomentSimplex

Segments = Sequence[tuple[float, float]]


def _rotation(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


class PullingBoundSolver:
    """Angular-velocity bounds for one support set, centre of pressure and pressure class.

    `points` and `cop` are in a frame with the contact point at the origin; `bounds(rotation)`
    rotates them by `rotation` about the contact into the contact frame (pull along +y). The LP
    feasible set does not depend on the rotation, so one solver serves a whole orientation sweep.
    """

    def __init__(
        self, points: np.ndarray, cop: np.ndarray, pressure_max: float | None = None
    ) -> None:
        pts = np.asarray(points, dtype=float)
        c = np.asarray(cop, dtype=float).reshape(2)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0:
            raise ValueError("points must be a non-empty (n, 2) array")
        if pressure_max is not None and not pressure_max > 0:
            raise ValueError("pressure_max must be positive")
        n = len(pts)
        self.points, self.cop, self.n = pts, c, n
        self.cap = math.inf if pressure_max is None else float(pressure_max)
        if self.cap * n < 1.0 - 1e-12:
            raise ValueError(f"pressure_max={pressure_max} cannot sum to 1 over {n} points")
        ub = np.concatenate([np.full(n, self.cap), [0.0, 0.0]])
        x = np.concatenate([pts[:, 0], [0.0, 0.0]])
        y = np.concatenate([pts[:, 1], [0.0, 0.0]])
        try:
            lp = MomentSimplex(x, y, ub, c)
        except InfeasibleError as err:
            what = "the convex hull of the points" if pressure_max is None else (
                f"the reach of pressures bounded by U={pressure_max}"
            )
            raise ValueError(f"centre of pressure {c.tolist()} is outside {what}") from err
        self.p0 = lp.primal()[:n].copy()
        # one LP per objective sense: each warm-starts from its own last optimum, which at the
        # neighbouring omega or orientation is a few pivots away (the other sense's is not)
        self.lps = {1.0: lp, -1.0: copy.deepcopy(lp)}
        self.ub = ub[:n]
        self.spacing = _median_spacing(pts)

    # ------------------------------------------------------------------ evaluation of Mmax / Mmin
    def _set_frame(self, rotation: float, segments: Segments | None) -> None:
        rot = _rotation(rotation)
        self.rot = rot
        self.frame_points = self.points @ rot.T
        self.x0 = float((rot @ self.cop)[0])
        self.segments = segments

    def _rc_inside(self, xr: float) -> bool:
        if self.segments is not None:
            return any(a <= xr <= b for a, b in self.segments)
        d2 = (self.frame_points[:, 0] - xr) ** 2 + self.frame_points[:, 1] ** 2
        return bool(d2.min() <= self.spacing**2)

    def _virtual(self, omega: np.ndarray) -> tuple[np.ndarray, ...]:
        """(x, y, ub, moment) of the indeterminate points at [x_r, 0] for each omega, in the
        solver's fixed frame; on (ub = the class's cap) only when x_r lies inside the object."""
        with np.errstate(divide="ignore"):
            xr = np.where(omega != 0.0, -1.0 / omega, np.inf)
        inside = np.array([math.isfinite(v) and self._rc_inside(float(v)) for v in xr])
        xr_on = np.where(inside, xr, 0.0)
        vx, vy = xr_on * self.rot[0, 0], xr_on * self.rot[0, 1]  # rot.T @ [x_r, 0]
        return vx, vy, np.where(inside, self.cap, 0.0), np.abs(xr_on)

    def _columns(self, omega: np.ndarray) -> tuple[np.ndarray, ...]:
        """Rows (x, y, ub, objective of Mmax) of all LP columns, one row per omega."""
        vx, vy, cap, vm = (v[:, None] for v in self._virtual(omega))
        k, n = len(omega), self.n
        g = unit_moments(self.frame_points, omega[:, None])
        x = np.hstack([np.broadcast_to(self.points[:, 0], (k, n)), vx, vx])
        y = np.hstack([np.broadcast_to(self.points[:, 1], (k, n)), vy, vy])
        ub = np.hstack([np.broadcast_to(self.ub, (k, n)), cap, cap])
        return x, y, ub, np.hstack([g, vm, -vm])

    def _moment_extreme(self, omega: float, sense: float) -> tuple[float, float | None]:
        """sense=+1: (Mmax, omega(p*)); sense=-1: (Mmin, omega(p*)); None when p* is virtual."""
        vx, vy, cap, vm = self._virtual(np.array([omega]))
        n = self.n
        lp = self.lps[sense]
        lp.update_columns([n, n + 1], np.append(vx, vx), np.append(vy, vy), np.append(cap, cap))
        g = unit_moments(self.frame_points, omega)
        value = sense * lp.maximise(sense * np.concatenate([g, vm, -vm]))
        p = lp.primal()
        if p[n] > 1e-12 or p[n + 1] > 1e-12:
            return value, None
        return value, zero_moment_omega(self.frame_points, p[:n], omega)

    # ------------------------------------------------------------------ search of one end
    def _end(self, sense: float, start: float, tol: float, probe: float | None = None) -> float:
        """sup{omega: Mmax >= 0} (sense +1) or inf{omega: Mmin <= 0} (sense -1).

        Works in t = sense * omega, where F(t) = sense * M(sense * t) is non-increasing; `start`
        is a feasible omega, `probe` an optional first omega to try (a neighbour's answer).
        """
        def evaluate(t: float) -> tuple[float, float | None]:
            v, guess = self._moment_extreme(sense * t, sense)
            return sense * v, (None if guess is None else sense * guess)

        # omega = 0 is infeasible on the side of the pull line away from the centre of pressure
        t_inf = 0.0 if sense * self.x0 > 0 else None
        t_feas, f_feas, f_inf = sense * start, None, None
        mode, progressed, step = "dinkelbach", True, max(abs(start), 1e-3)
        for _ in range(400):
            if t_inf is not None and t_inf - t_feas <= tol:
                break
            if probe is not None and sense * probe > t_feas:
                cand, probe = sense * probe, None
            elif mode == "dinkelbach" and progressed:
                cand = t_feas
            elif mode == "dinkelbach":
                cand, mode = t_feas + 0.5 * tol, "probe"
            elif t_inf is None:
                cand, step = t_feas + step, 2.0 * step
            else:
                cand = secant_or_middle(t_feas, f_feas, t_inf, f_inf, 0.05)
            f, guess = evaluate(cand)
            if f >= 0:
                t_feas, f_feas = max(t_feas, cand), f
            else:
                t_inf, f_inf = cand, f
            progressed = guess is not None and guess > t_feas + 0.5 * tol and (
                t_inf is None or guess < t_inf
            )
            if progressed:
                t_feas, f_feas, mode = guess, None, "dinkelbach"
            elif mode == "probe":
                mode = "bracket"
        if t_inf is None or t_inf - t_feas > tol:
            raise RuntimeError("angular-velocity bound search did not converge")
        return sense * 0.5 * (t_feas + t_inf)

    def bounds(
        self,
        rotation: float = 0.0,
        axis_segments: Segments | None = None,
        tol: float = 1e-7,
        hint: tuple[float, float] | None = None,
        scan_step: float | None = None,
    ) -> tuple[float, float]:
        """(lower, upper) angular velocity in rad per metre pulled (Algorithm 1, 2.25-2.26).

        `axis_segments`: the intervals of the contact-frame x-axis inside the object (where the
        rotation centre is indeterminate); None estimates them from the points' spacing. `hint`:
        a previous (lower, upper), e.g. of the neighbouring orientation, to start from.
        `scan_step`: the grid of rotation centres searched for further feasible intervals, m
        (None: the points' median spacing).
        """
        self._set_frame(rotation, axis_segments)
        if abs(self.x0) <= 1e-15:
            return 0.0, 0.0  # Algorithm 1, line 2
        start = zero_moment_omega(self.frame_points, self.p0)
        grid = self._axis_grid(scan_step)
        ends = []
        for sense, k in ((-1.0, 0), (1.0, 1)):
            probe = hint[k] if hint is not None and hint[k] * self.x0 < 0 else None
            end = self._end(sense, start, tol, probe)
            # the indeterminate points make the feasible set a union of intervals: go on to
            # the outermost one whose rotation centre lies on the grid
            while (beyond := self._feasible_beyond(sense, end, grid, tol)) is not None:
                end = self._end(sense, beyond, tol)
            ends.append(end)
        return ends[0], ends[1]

    # ------------------------------------------------------------------ further intervals
    def _axis_grid(self, step: float | None) -> np.ndarray:
        """Rotation centres x_r inside the object, `step` apart (default: the points' spacing)."""
        step = step or (self.spacing if self.spacing > 0 else 1e-3)
        if self.segments is None:
            near = np.abs(self.frame_points[:, 1]) <= self.spacing
            xs = self.frame_points[near, 0]
            spans = [(float(xs.min()), float(xs.max()))] if len(xs) else []
        else:
            spans = [(float(a), float(b)) for a, b in self.segments if b >= a]
        grid = [np.append(np.arange(a, b, step), b) for a, b in spans]
        xr = np.concatenate(grid) if grid else np.empty(0)
        xr = xr[np.abs(xr) > 1e-9]
        return np.array([x for x in xr if self._rc_inside(float(x))])

    def _feasible_beyond(
        self, sense: float, end: float, grid: np.ndarray, tol: float
    ) -> float | None:
        """The outermost feasible omega = -1/x_r of the grid beyond `end` on side `sense`.

        Candidates are skipped without a pivot when the multipliers of the last LP (optimal near
        `end`, then at the last candidate solved) bound sense * M below zero: weak duality
        certifies Mmax < 0 (sense +1) or Mmin > 0 (sense -1), exactly what the LP would find.
        """
        omegas = -1.0 / grid
        cands = sense * np.sort(sense * omegas[sense * omegas > sense * end + tol])[::-1]
        lp = self.lps[sense]
        while len(cands):
            x, y, ub, objective = self._columns(cands)
            open_ = np.flatnonzero(lp.upper_bounds(sense * objective, lp.duals(), x, y, ub)
                                   >= -1e-12)
            if len(open_) == 0:
                return None
            cand, cands = float(cands[open_[0]]), cands[open_[0] + 1:]
            if sense * self._moment_extreme(cand, sense)[0] < 0:
                continue  # sense=+1: Mmax < 0; sense=-1: Mmin > 0; re-bound the rest
            if sense * self._moment_extreme(cand, -sense)[0] <= 0:
                return cand
        return None


def _median_spacing(points: np.ndarray) -> float:
    """Median nearest-neighbour distance of the support points (lattice step estimate)."""
    if len(points) < 2:
        return 0.0
    from scipy.spatial import cKDTree

    d, _ = cKDTree(points).query(points, k=2)
    return float(np.median(d[:, 1]))


def angular_velocity_bounds(
    points: np.ndarray,
    cop: np.ndarray,
    pressure_max: float | None = None,
    tol: float = 1e-7,
    *,
    axis_segments: Segments | None = None,
    scan_step: float | None = None,
) -> tuple[float, float]:
    """Exact (lower, upper) angular velocity of an object pulled at unit speed (Algorithm 1).

    points: (n, 2) equal-area support points in the contact frame (contact at the origin, pull
    along +y); cop: the centre of pressure; pressure_max: the U of (2.26) on the normalised
    discrete pressure (sum 1), None for all pressures with this centre (2.14). tol: the bisection
    tolerance in rad/m. axis_segments (keyword only, an addition): the intervals of the
    contact-frame x-axis inside the object, for the indeterminate rotation centre (None: estimated
    from the points' spacing); scan_step: see `PullingBoundSolver.bounds`. Raises ValueError when
    no pressure of the class has this centre.
    """
    solver = PullingBoundSolver(points, cop, pressure_max)
    return solver.bounds(0.0, axis_segments, tol, scan_step=scan_step)
