"""Face lattice of a polyhedral cone {x : A x >= 0} by the convex-hull method (Algorithm 4).

Pipeline of section 4.5.1: interior point (4.18), projection onto the null space of the rows
that are always tight, rank reduction, polar cross-section, affine projection, Qhull, face
lattice (Kaibel-Pfetsch). The faces of the cone are the contacting/separating modes (Thm 4.1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.geometry.hull import convex_hull_facets, polygon_facets
from planning.geometry.interior import cone_relative_interior
from planning.geometry.lattice import face_lattice
from planning.geometry.linalg import (
    DEFAULT_TOL,
    as_matrix,
    inverse,
    normalize_rows,
    null_space,
    pivoted_qr,
    row_space,
)
from planning.geometry.pointed_cone import MAX_ROWS, mask_bits, pointed_cone_faces
from planning.geometry.polar import cone_cross_section, facet_rays


@dataclass(frozen=True)
class ConeFaces:
    """Faces of {x : A x >= 0}: ``tight[j, i]`` when row i is zero on face j.

    ``dims[j]``: dimension of face j; ``samples[j]``: a point of its relative interior;
    ``covers``: (k, 2) (lower, upper) pairs of the Hasse diagram. Face 0 is the smallest face.
    """

    tight: np.ndarray
    dims: np.ndarray
    samples: np.ndarray
    covers: np.ndarray

    def __len__(self) -> int:
        return int(self.dims.shape[0])


def _single_face(n: int, d: int, k: int) -> ConeFaces:
    return ConeFaces(
        np.ones((1, n), dtype=bool), np.array([k]), np.zeros((1, d)), np.zeros((0, 2), np.int64)
    )


SIMPLICIAL_MAX = 16
"""Largest number of independent free rows enumerated as a simplicial cone (2^m faces)."""


def _simplicial_faces(c: np.ndarray, implicit: np.ndarray, free: np.ndarray,
                      lineality: int) -> ConeFaces:
    """Faces of a simplicial cone {z : C z >= 0}, C (m, m) invertible: every subset of rows.

    Face j has the rows whose bit is clear in j tight (face 0: all tight, the last: none);
    its sample solves C z = 1 on the other rows; covers drop one tight row.
    """
    m = free.size
    j = np.arange(1 << m)
    loose = ((j[:, None] >> np.arange(m)[None, :]) & 1).astype(bool)
    tight = np.tile(implicit, (j.size, 1))
    tight[:, free] = ~loose
    samples = loose.astype(np.float64) @ inverse(c).T
    lo, bit = np.nonzero(~loose)
    covers = np.column_stack([lo, lo | (1 << bit)]).astype(np.int64)
    return ConeFaces(tight, lineality + loose.sum(axis=1), samples, covers)


def _fast_faces(unit: np.ndarray, tol: float) -> ConeFaces | None:
    """`cone_faces` of unit rows with no zero rows, when the cone {x : A x >= 0} has an interior
    point: the simplicial enumeration or the bit-mask double description on the rows' row space
    (one pivoted QR: rank, frame and a basis of rows). None when the general path is needed."""
    n, d = unit.shape
    basis, q = pivoted_qr(unit.T, 1e3 * tol)  # the rank test of `row_span`
    r = basis.size
    c = unit @ q
    if n == r and n <= SIMPLICIAL_MAX:  # independent rows: an interior always exists
        faces = _simplicial_faces(c, np.zeros(n, dtype=bool), np.arange(n), d - r)
        return ConeFaces(faces.tight, faces.dims, faces.samples @ q.T, faces.covers)
    faces = pointed_cone_faces(c, tol, basis) if 0 < r and n <= MAX_ROWS else None
    if faces is None:  # implicit equalities, or rows beyond the bit masks
        return None
    return ConeFaces(mask_bits(faces.masks, n), faces.dims + (d - r), faces.samples @ q.T,
                     np.zeros((0, 2), np.int64))


def cone_faces(a: np.ndarray, tol: float = DEFAULT_TOL, covers: bool = True) -> ConeFaces:
    """All faces of the cone {x : A x >= 0} (Theorem 4.1; degenerate cones included).

    Zero rows and implicit equalities (rows zero on the whole cone) are tight on every face;
    the lineality space is factored out before the hull, so the cross-section is a polytope.
    ``covers=False`` allows the fast paths, which leave the Hasse diagram empty.
    """
    a = as_matrix(a, "A")
    n, d = a.shape
    unit, zero = normalize_rows(a, tol)
    if not covers and n and not zero.any():
        fast = _fast_faces(unit, tol)
        if fast is not None:
            return fast
    implicit = zero.copy()
    r_full, imp = cone_relative_interior(unit[~zero], tol)
    implicit[np.flatnonzero(~zero)[imp]] = True
    k_basis = null_space(unit[implicit], d, tol)
    free = np.flatnonzero(~implicit)
    if free.size == 0:
        return _single_face(n, d, k_basis.shape[1])
    b = unit[free] @ k_basis
    r_basis = row_space(b, b.shape[1], tol)
    q = k_basis @ r_basis
    c = b @ r_basis
    r = q.T @ r_full
    lineality = k_basis.shape[1] - r_basis.shape[1]
    if free.size == r_basis.shape[1] and free.size <= SIMPLICIAL_MAX:
        faces = _simplicial_faces(c, implicit, free, lineality)
        return ConeFaces(faces.tight, faces.dims, faces.samples @ q.T, faces.covers)
    coords, basis, _ = cone_cross_section(c, r, tol)
    hull = None
    if coords.shape[1] == 2:  # A polygon: no Qhull call (small-case fast path).
        hull = polygon_facets(coords, tol)
    elif coords.shape[1]:
        hull = convex_hull_facets(coords, tol)
    incidence = hull.incidence if hull else np.zeros((free.size, 0), dtype=bool)
    dim = hull.dimension if hull else 0
    lattice = face_lattice(incidence, dim)
    tight = np.tile(implicit, (len(lattice), 1))
    tight[:, free] = lattice.points
    dims = lineality + r_basis.shape[1] - 1 - lattice.dims
    on_facet = lattice.points.astype(np.float64) @ (~incidence) == 0
    samples = np.zeros((len(lattice), c.shape[1]))
    if hull is not None and incidence.shape[1]:
        rays = facet_rays(hull.ambient_equations(), basis, r)
        samples = on_facet.astype(np.float64) @ rays
    samples[-1] = r / np.linalg.norm(r)
    samples[0] = 0.0
    return ConeFaces(tight, dims, samples @ q.T, lattice.covers[:, ::-1].copy())
