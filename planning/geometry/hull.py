"""Convex hull with vertex-facet incidence via Qhull (scipy.spatial.ConvexHull), any dimension."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from planning.geometry.linalg import DEFAULT_TOL, affine_hull_coordinates, as_matrix


@dataclass(frozen=True)
class HullFacets:
    """Facets of conv(points): ``incidence[i, f]`` is True when point i lies on facet f.

    ``equations[f] = [e, o]`` with e . u + o <= 0 for all points, in the coordinates ``coords``
    of the points in their affine hull (``dimension`` columns). Non-vertex and duplicated points
    get their incidences too, so a non-simplicial facet is one column.
    """

    incidence: np.ndarray
    equations: np.ndarray
    coords: np.ndarray
    dimension: int
    origin: np.ndarray
    basis: np.ndarray

    def ambient_equations(self) -> np.ndarray:
        """Facet equations [e, o] in the input coordinates (e . p + o <= 0 on the points)."""
        e = self.equations[:, :-1] @ self.basis.T
        o = self.equations[:, -1] - e @ self.origin
        return np.column_stack([e, o])


def _hull_1d(u: np.ndarray, htol: float) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = float(u.min()), float(u.max())
    incidence = np.stack([np.abs(u - lo) <= htol, np.abs(u - hi) <= htol], axis=1)
    equations = np.array([[-1.0, lo], [1.0, -hi]])
    return incidence, equations


def _qhull(u: np.ndarray, htol: float) -> tuple[np.ndarray, np.ndarray]:
    try:
        eq = ConvexHull(u).equations
    except QhullError:
        eq = ConvexHull(u, qhull_options="QJ").equations
    incidence = np.abs(u @ eq[:, :-1].T + eq[:, -1]) <= htol
    incidence, first = np.unique(incidence, axis=1, return_index=True)
    eq = eq[first]
    # A triangle of a merged (non-simplicial) facet can miss no point within tolerance, but keep
    # only inclusion-maximal point sets in case Qhull split a near-flat facet inconsistently.
    counts = incidence.sum(axis=0)
    overlap = incidence.T.astype(np.int32) @ incidence.astype(np.int32)
    dominated = np.any((overlap == counts[:, None]) & (counts[None, :] > counts[:, None]), axis=1)
    return incidence[:, ~dominated], eq[~dominated]


def convex_hull_facets(points: np.ndarray, tol: float = DEFAULT_TOL) -> HullFacets:
    """Facets of the convex hull of ``points`` (rows), after projecting onto their affine hull.

    Lower-dimensional point sets are handled: the hull is computed in aff(points) (the thesis'
    affine projection); dimension 0 (one distinct point) has no facets, dimension 1 is an interval.
    """
    pts = as_matrix(points, "points")
    if pts.shape[0] == 0:
        raise ValueError("points must contain at least one point")
    coords, origin, basis = affine_hull_coordinates(pts, tol)
    dim = coords.shape[1]
    scale = max(1.0, float(np.abs(coords).max(initial=0.0)))
    htol = 100.0 * tol * scale
    if dim == 0:
        incidence, equations = np.zeros((pts.shape[0], 0), dtype=bool), np.zeros((0, 1))
    elif dim == 1:
        incidence, equations = _hull_1d(coords[:, 0], htol)
    else:
        incidence, equations = _qhull(coords, htol)
    return HullFacets(incidence, equations, coords, dim, origin, basis)


def polygon_facets(coords: np.ndarray, tol: float = DEFAULT_TOL) -> HullFacets:
    """`convex_hull_facets` of points already in 2D coordinates (full-dimensional), without
    Qhull: Andrew's monotone chain on the distinct points, edges as facets (fast for few points).
    """
    scale = max(1.0, float(np.abs(coords).max(initial=0.0)))
    htol = 100.0 * tol * scale
    pts = sorted({(float(x), float(y)) for x, y in coords})
    hull: list[tuple[float, float]] = []
    for sweep in (pts, pts[::-1]):
        start = len(hull)
        for p in sweep:
            while len(hull) >= start + 2 and _turn(hull[-2], hull[-1], p) <= htol * scale:
                hull.pop()
            hull.append(p)
        hull.pop()
    v = np.array(hull)
    v = v[np.linalg.norm(v - np.roll(v, 1, axis=0), axis=1) > htol]  # near-duplicate vertices
    edge = np.roll(v, -1, axis=0) - v
    normal = np.column_stack([edge[:, 1], -edge[:, 0]])  # outward for a counter-clockwise chain
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    equations = np.column_stack([normal, -np.sum(normal * v, axis=1)])
    incidence = np.abs(coords @ equations[:, :2].T + equations[:, 2]) <= htol
    return HullFacets(incidence, equations, coords, 2, np.zeros(2), np.eye(2))


def _turn(a: tuple, b: tuple, c: tuple) -> float:
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
