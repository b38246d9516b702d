"""Interior points of polyhedra by linear programming (thesis eq. 4.18)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from planning.geometry.linalg import DEFAULT_TOL, as_matrix


def interior_point(a: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, float]:
    """Solve LP (4.18) for H(A, z) = {x : A x <= z}: max c s.t. A r + c <= z, c >= 0, |r|_inf <= 1.

    Returns (r, c); c > 0 means r is strictly inside every halfspace. c = 0 means some
    constraints hold with equality on the whole polyhedron (use `cone_relative_interior`).
    Raises ValueError if the polyhedron is empty.
    """
    a = as_matrix(a, "A")
    z = np.asarray(z, dtype=float).reshape(-1)
    if z.shape[0] != a.shape[0] or not np.all(np.isfinite(z)):
        raise ValueError("z must be a finite vector with one entry per row of A")
    n, d = a.shape
    cost = np.zeros(d + 1)
    cost[-1] = -1.0
    a_ub = np.hstack([a, np.ones((n, 1))])
    bounds = [(-1.0, 1.0)] * d + [(0.0, None)]
    res = linprog(cost, A_ub=a_ub, b_ub=z, bounds=bounds, method="highs")
    if res.status == 3:  # unbounded c: A r + c <= z with no rows
        return np.zeros(d), np.inf
    if res.status != 0:
        raise ValueError(f"polyhedron H(A, z) is empty ({res.message})")
    return res.x[:d], float(res.x[-1])


def cone_relative_interior(
    a: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray]:
    """A point r in the relative interior of the cone {x : A x >= 0} and its implicit equalities.

    Variant of (4.18) with one slack per row (max sum c_i, A r >= c, 0 <= c <= 1), so that rows
    which are zero on the whole cone (a box between two walls) are found in one LP: they are
    exactly the rows with c_i = 0. Rows of ``a`` should be unit length. A least-squares guess
    is tried first, which avoids the LP whenever the cone has a full-dimensional interior.
    Returns (r, implicit) with A r >= 1 on the rows that are not ``implicit``.
    """
    n, d = a.shape
    if n == 0:
        return np.zeros(d), np.zeros(0, dtype=bool)
    guess = np.linalg.lstsq(a, np.ones(n), rcond=None)[0]
    values = a @ guess
    if np.all(values > 1e3 * tol * max(1.0, float(np.abs(guess).max()))):
        return guess / values.min(), np.zeros(n, dtype=bool)
    cost = np.concatenate([np.zeros(d), -np.ones(n)])
    a_ub = np.hstack([-a, np.eye(n)])
    bounds = [(None, None)] * d + [(0.0, 1.0)] * n
    res = linprog(cost, A_ub=a_ub, b_ub=np.zeros(n), bounds=bounds, method="highs")
    if res.status != 0:
        raise ValueError(f"relative-interior LP failed: {res.message}")
    r = res.x[:d]
    implicit = res.x[d:] < 0.5
    values = a @ r
    if np.any(~implicit):
        r = r / values[~implicit].min()
    return r, implicit
