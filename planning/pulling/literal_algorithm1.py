"""Reference implementation: Algorithm 1 literally, one LP per feasibility test (Drake + Clp).

Slow (an LP per bisection step); it is the independent oracle the fast solver is tested against.
The LP is (2.25) with the class (2.26): minimise |sum g p| over 0 <= p <= U, sum p = 1 and
sum p x = c, written with an epigraph variable; omega is feasible when the optimum is ~0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from pydrake.solvers import ClpSolver, MathematicalProgram

from planning.pulling.moments import unit_moments, zero_moment_omega


def _surface(points: np.ndarray, omega: float, segments: Sequence[tuple[float, float]] | None):
    """Points and unit moments, with the two indeterminate points when [x_r, 0] is inside."""
    g = unit_moments(points, omega)
    if omega != 0.0 and segments is not None:
        xr = -1.0 / omega
        if any(a <= xr <= b for a, b in segments):
            points = np.vstack([points, [[xr, 0.0], [xr, 0.0]]])
            g = np.concatenate([g, [abs(xr), -abs(xr)]])
    return points, g


def _program(points: np.ndarray, cop: np.ndarray, cap: float):
    n = len(points)
    prog = MathematicalProgram()
    p = prog.NewContinuousVariables(n, "p")
    a = np.vstack([np.ones(n), points.T])
    prog.AddLinearEqualityConstraint(a, np.array([1.0, cop[0], cop[1]]), p)
    prog.AddBoundingBoxConstraint(0.0, min(cap, 1.0), p)
    return prog, p


def feasible_pressure(
    points: np.ndarray, cop: np.ndarray, pressure_max: float | None = None
) -> np.ndarray | None:
    """A pressure of the class with this centre (Algorithm 1, line 3), or None."""
    prog, p = _program(np.asarray(points, float), np.asarray(cop, float), _cap(pressure_max))
    result = ClpSolver().Solve(prog)
    return result.GetSolution(p) if result.is_success() else None


def moment_extreme_lp(
    points: np.ndarray, cop: np.ndarray, omega: float, sense: float,
    pressure_max: float | None = None, segments: Sequence[tuple[float, float]] | None = None,
) -> float:
    """max (sense=+1) or min (sense=-1) of sum g p over the class, by Clp (2.14, 2.26)."""
    pts, g = _surface(np.asarray(points, float), omega, segments)
    prog, p = _program(pts, np.asarray(cop, float), _cap(pressure_max))
    prog.AddLinearCost(-sense * g, 0.0, p)
    result = ClpSolver().Solve(prog)
    if not result.is_success():
        raise ValueError("infeasible class")
    return float(g @ result.GetSolution(p))


def is_feasible_lp(
    points: np.ndarray, cop: np.ndarray, omega: float, pressure_max: float | None = None,
    segments: Sequence[tuple[float, float]] | None = None, tol: float = 1e-9,
) -> bool:
    """LP (2.25): is min |sum g p| over the class zero? (epigraph form)."""
    pts, g = _surface(np.asarray(points, float), omega, segments)
    prog, p = _program(pts, np.asarray(cop, float), _cap(pressure_max))
    t = prog.NewContinuousVariables(1, "t")[0]
    prog.AddLinearConstraint(np.concatenate([g, [-1.0]]), -np.inf, 0.0, np.append(p, t))
    prog.AddLinearConstraint(np.concatenate([g, [1.0]]), 0.0, np.inf, np.append(p, t))
    prog.AddLinearCost(np.array([1.0]), 0.0, [t])
    result = ClpSolver().Solve(prog)
    return bool(result.is_success() and result.get_optimal_cost() <= tol)


def _cap(pressure_max: float | None) -> float:
    return math.inf if pressure_max is None else float(pressure_max)


def _bisect(test, alpha: float, beta: float, tol: float) -> float:
    """Algorithm 1's Bisection Search: beta feasible, alpha not."""
    while tol < abs(alpha - beta):
        omega = 0.5 * (alpha + beta)
        if test(omega):
            beta = omega
        else:
            alpha = omega
    return 0.5 * (alpha + beta)


def algorithm1_bounds(
    points: np.ndarray, cop: np.ndarray, pressure_max: float | None = None, tol: float = 1e-7,
    segments: Sequence[tuple[float, float]] | None = None,
) -> tuple[float, float]:
    """Find Extrema of Algorithm 1 with the LP feasibility test (2.25-2.26)."""
    points, cop = np.asarray(points, float), np.asarray(cop, float)
    pressure = feasible_pressure(points, cop, pressure_max)
    if pressure is None:
        raise ValueError("centre of pressure not reachable by the class")
    if cop[0] == 0.0:
        return 0.0, 0.0
    omega = zero_moment_omega(points, pressure)

    def test(w: float) -> bool:
        return is_feasible_lp(points, cop, w, pressure_max, segments)

    w1 = _bisect(test, 0.0, omega, tol)
    u = omega
    while True:
        u = 2.0 * u
        if not test(u):
            break
    w2 = _bisect(test, u, omega, tol)
    return min(w1, w2), max(w1, w2)
