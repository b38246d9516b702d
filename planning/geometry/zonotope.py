"""Zonotope construction by iterated Minkowski sums (thesis section 4.6.1, Algorithm 5)."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from planning.geometry.hull import convex_hull_facets
from planning.geometry.lattice import face_lattice
from planning.geometry.linalg import DEFAULT_TOL, affine_hull_coordinates


def _extreme(points: np.ndarray, tol: float) -> np.ndarray:
    coords, _, _ = affine_hull_coordinates(points, tol)
    if coords.shape[1] == 0:
        return np.array([0])
    if coords.shape[1] == 1:
        return np.array([int(np.argmin(coords[:, 0])), int(np.argmax(coords[:, 0]))])
    return ConvexHull(coords).vertices


def zonotope_vertices(
    generators: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of Z(V) = sum_i [-v_i, v_i] (eq. 4.13) and their signs (Get-Zonotope-Vertices).

    ``generators`` are rows (no two parallel). Returns (vertices, signs) with
    vertex = signs @ generators and signs in {-1, +1}.
    """
    m, d = generators.shape
    verts, signs = np.zeros((1, d)), np.zeros((1, 0), dtype=np.int8)
    for i in range(m):
        h = generators[i]
        verts = np.vstack([verts + h, verts - h])
        col = np.repeat(np.array([1, -1], dtype=np.int8), signs.shape[0])[:, None]
        signs = np.hstack([np.vstack([signs, signs]), col])
        keep = _extreme(verts, tol)
        verts, signs = verts[keep], signs[keep]
    return verts, signs


def zonotope_faces(
    generators: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sign vectors, arrangement points and dimensions of all faces of A(V) via Z(V) (eq. 4.15).

    ``generators`` must span R^D. A face F of Z with sign vector s (eq. 4.14) corresponds to the
    arrangement face {c : sign(V c) = s}; its point is the sum of the outer normals of the facets
    containing F. Returns (signs (f, m), points (f, D), dims (f,)) of the arrangement faces.
    """
    verts, vsigns = zonotope_vertices(generators, tol)
    d = generators.shape[1]
    hull = convex_hull_facets(verts, tol)
    lattice = face_lattice(hull.incidence, hull.dimension)
    faces = lattice.points[:-1].astype(np.float64)
    size = faces.sum(axis=1)
    pos = faces @ (vsigns > 0)
    signs = np.where(pos == size[:, None], 1, np.where(pos == 0, -1, 0)).astype(np.int8)
    on_facet = faces @ (~hull.incidence) == 0
    normals = hull.equations[:, :-1]
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    points = (on_facet.astype(np.float64) @ normals) @ _coords_basis(verts, tol).T
    dims = d - lattice.dims[:-1]
    return signs, points.reshape(-1, d), dims


def _coords_basis(points: np.ndarray, tol: float) -> np.ndarray:
    return affine_hull_coordinates(points, tol)[2]
