"""Incremental (partial) central hyperplane arrangement: Edelsbrunner's algorithm, section 4.6.2.

Faces of a central arrangement restricted to a pointed cone are pointed cones, each the conic hull
of the arrangement's rays (1-faces) in its closure. A face is stored by its ray set; inserting a
hyperplane h colours the rays by the sign of h (dot products only, the robustness argument of
step 4 of Algorithm 6), splits the faces that have rays on both sides and creates one new ray per
split 2-face. A one-sided hyperplane (a separating normal constraint, h x >= 0) also deletes
everything on its negative side: this is the "partial" arrangement of Figure 4-9.

The insertion loop only updates rays, incidences and dimensions; the sign vectors of all faces
are read off the final rays at the end (a face's sign for h is the sign of h on its rays), which
keeps the per-insertion work to a few vectorised operations.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from planning.geometry.linalg import DEFAULT_TOL, inverse


@dataclass
class Arrangement:
    """Faces of an arrangement in R^D (relatively open cones, including the origin face).

    ``rays``: (r, D) unit rays; ``incidence``: (f, r) float 0/1 ray-in-closure matrix;
    ``dims``: (f,) face dimensions; ``signs``: (f, m) int8 signs of the m inserted hyperplanes.
    """

    rays: np.ndarray
    incidence: np.ndarray
    dims: np.ndarray
    signs: np.ndarray

    def interior_points(self) -> np.ndarray:
        """One relative-interior point per face: the sum of its rays (0 for the origin face)."""
        return self.incidence @ self.rays


@dataclass
class _Faces:
    """The working state of an insertion: rays, ray incidence, dims and each face's parent."""

    rays: np.ndarray
    incidence: np.ndarray
    dims: np.ndarray
    parent: np.ndarray | None = None


def _orthant_pattern(one_sided: np.ndarray) -> np.ndarray:
    """All sign rows with entries in {0, +} (one-sided) or {-, 0, +}, in lexicographic order."""
    levels = tuple(np.where(one_sided, 2, 3).tolist())
    count = int(np.prod(levels)) if levels else 1
    digits = np.array(np.unravel_index(np.arange(count), levels), dtype=np.int8).reshape(
        len(levels), count)
    return digits.T - (~one_sided).astype(np.int8)


@functools.lru_cache(maxsize=64)
def _orthant_table(one_sided: tuple[bool, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                          np.ndarray]:
    """The combinatorics of the orthant arrangement of D coordinate hyperplanes (an input-
    independent table for each pattern of one-sided flags): sign rows, the indices of the
    two-sided coordinates, ray incidence (+e_j for every j, then -e_j for two-sided j) and dims.
    Read-only: shared by every call with the same flags."""
    flags = np.array(one_sided, dtype=bool)
    pattern = _orthant_pattern(flags)
    two = (~flags).nonzero()[0]
    cols = np.concatenate([np.arange(flags.shape[0]), two])
    side = np.concatenate([np.ones(flags.shape[0], np.int8), -np.ones(two.size, np.int8)])
    incidence = (pattern[:, cols] == side).astype(np.float64)
    dims = (incidence @ np.ones(cols.size)).astype(np.int64)
    for table in (pattern, two, incidence, dims):
        table.setflags(write=False)
    return pattern, two, incidence, dims


def initial_arrangement(basis: np.ndarray, one_sided: np.ndarray) -> Arrangement:
    """Arrangement of D linearly independent hyperplanes (rows of ``basis``), step 3 of Alg. 6.

    One-sided rows only take signs 0, +, so there are 2^{d_s} 3^{D - d_s} faces; each face is
    the open orthant cone spanned by the rays B^{-1}(+-e_j) of its nonzero coordinates.
    The sign and incidence tables are shared read-only arrays (`_orthant_table`).
    """
    pattern, two, incidence, dims = _orthant_table(tuple(np.asarray(one_sided, bool).tolist()))
    inv = inverse(basis)
    unit = inv / np.sqrt(np.einsum("ij,ij->j", inv, inv))
    # Rays: +column j for every j, then -column j for the two-sided j.
    rays = np.concatenate([unit.T, -unit[:, two].T])
    return Arrangement(rays, incidence, dims, pattern)


def _new_rays(incidence2: np.ndarray, rays: np.ndarray, v: np.ndarray, tol: float) -> np.ndarray:
    """One ray on h per split 2-face (rows of ``incidence2``): with rays a, b on either side,
    the positive combination a/|h a| + b/|h b|, on which h vanishes (the two rays of a split
    2-face both have |h r| > tol, so flooring |h r| at tol for the others changes nothing)."""
    new = incidence2 @ (rays / np.maximum(np.abs(v), tol)[:, None])
    return new / np.sqrt(np.einsum("ij,ij->i", new, new))[:, None]


def _split_faces(faces: _Faces, sidx: np.ndarray, pos: np.ndarray, neg: np.ndarray,
                 v: np.ndarray, tol: float) -> _Faces:
    """Two-sided cut: each split face becomes its + part (in place), its - part and its 0 part
    (appended), each with the new rays of the split 2-faces in its closure."""
    inc, (f, r) = faces.incidence, faces.incidence.shape
    sdims = faces.dims[sidx]
    two = inc[sidx[sdims == 2]]
    q, s = two.shape[0], sidx.shape[0]
    if q == 0:  # no split 2-face, no new ray: only the + / - / 0 parts of the split faces
        sub = inc[sidx]
        out = np.concatenate([inc, sub * ~pos, sub * ~(pos | neg)])
        out[sidx] *= ~neg
        return _Faces(faces.rays, out, np.concatenate([faces.dims, sdims, sdims - 1]),
                      np.concatenate([np.arange(f), sidx, sidx]))
    out = np.empty((f + 2 * s, r + q))
    out[:f, :r] = inc
    out[:f, r:] = (inc @ two.T) > 1.5
    sub = out[sidx]
    out[sidx, :r] *= ~neg
    np.multiply(sub[:, :r], ~pos, out=out[f : f + s, :r])
    np.multiply(sub[:, :r], ~(pos | neg), out=out[f + s :, :r])
    out[f : f + s, r:] = sub[:, r:]
    out[f + s :, r:] = sub[:, r:]
    return _Faces(np.concatenate([faces.rays, _new_rays(two, faces.rays, v, tol)]), out,
                  np.concatenate([faces.dims, sdims, sdims - 1]),
                  np.concatenate([np.arange(f), sidx, sidx]))


def _split_one_sided(faces: _Faces, sidx: np.ndarray, keep: np.ndarray, pos: np.ndarray,
                     neg: np.ndarray, v: np.ndarray, tol: float) -> _Faces:
    """One-sided cut: faces on the negative side and negative rays go; each split face keeps its
    + part (the face minus its negative rays) and gains its 0 part."""
    inc = faces.incidence
    two = inc[sidx[faces.dims[sidx] == 2]]
    live = ~neg
    base, rays = inc[:, live], faces.rays[live]
    if two.shape[0]:  # the new rays, in the closure of every face holding their 2-face
        base = np.concatenate([base, (inc @ two.T) > 1.5], axis=1)
        rays = np.concatenate([rays, _new_rays(two, faces.rays, v, tol)])
    zero = base[sidx]
    zero[:, : rays.shape[0] - two.shape[0]] *= ~pos[live]
    return _Faces(rays, np.concatenate([base[keep], zero]),
                  np.concatenate([faces.dims[keep], faces.dims[sidx] - 1]),
                  np.concatenate([keep, sidx]))


def _cut(
    faces: _Faces, h: np.ndarray, one_sided: bool, tol: float, region: np.ndarray | None
) -> _Faces:
    """Split the faces crossed by h x = 0; ``parent`` maps output faces to input faces."""
    v = faces.rays @ h
    pos, neg = v > tol, v < -tol
    inc = faces.incidence
    has_pos, has_neg = inc @ pos > 0.5, inc @ neg > 0.5
    split = has_pos & has_neg
    if region is not None:
        split &= region
    sidx = split.nonzero()[0]
    if not one_sided:
        if sidx.size == 0:
            return _Faces(faces.rays, inc, faces.dims, np.arange(inc.shape[0]))
        return _split_faces(faces, sidx, pos, neg, v, tol)
    keep = (~has_neg | split).nonzero()[0]
    if sidx.size == 0:
        return _Faces(faces.rays[~neg], inc[keep][:, ~neg], faces.dims[keep], keep)
    return _split_one_sided(faces, sidx, keep, pos, neg, v, tol)


def _two_sided_cuts(faces: _Faces, rows: np.ndarray, todo: np.ndarray, scope: np.ndarray,
                    tol: float) -> _Faces:
    """Insert the two-sided rows ``todo`` in order, each within its scope (the faces where its
    scope row is zero). Which rows cross a face is checked for all of them at once, and a row
    crossing none is dropped for good: faces only subdivide, each part keeping its parent's
    signs, so a row that crosses no face now crosses none later."""
    t = todo.size
    # Columns: the rows, then their scope rows (a zero column when unscoped: zero everywhere).
    cols = np.zeros((rows.shape[1], 2 * t))
    cols[:, :t] = rows[todo].T
    scoped = scope[todo] >= 0
    cols[:, t:][:, scoped] = rows[scope[todo[scoped]]].T
    while t:
        v = faces.rays @ cols
        side = np.concatenate([v > tol, v[:, :t] < -tol], axis=1)
        # (3t, f), rows contiguous: some ray +, the scope row +, some ray - on each face.
        seen = (side.T @ faces.incidence.T) > 0.5
        crossed = seen[:t] & seen[2 * t :] & ~seen[t : 2 * t]
        hit = crossed.any(axis=1)
        if not hit.any():
            break
        k = int(hit.argmax())
        vk = v[:, k]
        faces = _split_faces(faces, crossed[k].nonzero()[0], vk > tol, vk < -tol, vk, tol)
        later = hit[k + 1 :].nonzero()[0] + (k + 1)
        cols = cols[:, np.concatenate([later, later + t])]
        t = later.size
    return faces


def ray_signs(arr_rays: np.ndarray, incidence: np.ndarray, rows: np.ndarray,
              tol: float = DEFAULT_TOL) -> np.ndarray:
    """Signs (f, m) of ``rows`` on the faces: + if some ray of the face is positive, - if some is
    negative, 0 if both or none (a face uncut by a row lies on one side of it)."""
    v = arr_rays @ rows.T
    m = v.shape[1]
    seen = (incidence @ np.concatenate([v > tol, v < -tol], axis=1)) > 0.5
    return seen[:, :m].view(np.int8) - seen[:, m:].view(np.int8)


def insert_hyperplane(
    arr: Arrangement,
    h: np.ndarray,
    one_sided: bool = False,
    tol: float = DEFAULT_TOL,
    region: np.ndarray | None = None,
) -> Arrangement:
    """Insert the linear hyperplane h x = 0 (Increment-Arrangement of Algorithm 6).

    ``region`` (bool per face, a closed union of faces) limits the cut to those faces: faces
    outside keep their shape (and get sign 0 for h) but gain the new rays in their closure.
    """
    out = _cut(_Faces(arr.rays, arr.incidence, arr.dims), h, one_sided, tol, region)
    column = ray_signs(out.rays, out.incidence, h[None, :], tol)[:, 0]
    if region is not None:
        column[~region[out.parent]] = 0
    signs = np.column_stack([arr.signs[out.parent], column])
    return Arrangement(out.rays, out.incidence, out.dims, signs)


def choose_basis(rows: np.ndarray, one_sided: np.ndarray, tol: float = DEFAULT_TOL) -> np.ndarray:
    """Indices of rank(rows) independent rows, taking one-sided rows first (step 3, Alg. 6)."""
    order = np.concatenate([np.flatnonzero(one_sided), np.flatnonzero(~one_sided)])
    chosen: list[int] = []
    q = np.zeros((0, rows.shape[1]))
    for i in order:
        r = rows[i] - q.T @ (q @ rows[i])
        nr = np.linalg.norm(r)
        if nr > tol * 1e3:
            chosen.append(int(i))
            q = np.vstack([q, r / nr])
            if q.shape[0] == rows.shape[1]:
                break
    return np.array(chosen, dtype=np.int64)


def build_arrangement(
    rows: np.ndarray,
    one_sided: np.ndarray,
    tol: float = DEFAULT_TOL,
    scope: np.ndarray | None = None,
    basis: np.ndarray | None = None,
) -> Arrangement:
    """Faces of the arrangement of ``rows`` (full rank D), restricted to one-sided rows >= 0.

    Signs in the result are columns in the order of ``rows``. With no one-sided rows this is the
    full incremental arrangement of Edelsbrunner; with them it is the partial arrangement.
    ``scope[i] = j >= 0`` inserts row i only into the faces where one-sided row j is zero (a
    tangent row cuts only where its contact touches); rows in the initial basis cut everywhere.
    ``basis`` (optional) gives D independent rows to start from, one-sided rows first.
    """
    one_sided = np.asarray(one_sided, dtype=bool)
    m = rows.shape[0]
    scope = np.full(m, -1) if scope is None else np.asarray(scope)
    basis = choose_basis(rows, one_sided, tol) if basis is None else np.asarray(basis)
    if basis.shape[0] != rows.shape[1]:
        raise ValueError("rows of an arrangement must have full column rank")
    init = initial_arrangement(rows[basis], one_sided[basis])
    faces = _Faces(init.rays, init.incidence, init.dims)
    in_basis = np.zeros(m, dtype=bool)
    in_basis[basis] = True
    rest = (~in_basis).nonzero()[0]
    for i in rest[one_sided[rest]].tolist():
        j = scope[i]
        region = None if j < 0 else faces.incidence @ ((faces.rays @ rows[j]) > tol) < 0.5
        faces = _cut(faces, rows[i], True, tol, region)
    faces = _two_sided_cuts(faces, rows, rest[~one_sided[rest]], scope, tol)
    signs = ray_signs(faces.rays, faces.incidence, rows, tol)
    scoped = ((scope >= 0) & ~in_basis).nonzero()[0]
    if scoped.size:
        signs[:, scoped] *= signs[:, scope[scoped]] == 0
    return Arrangement(faces.rays, faces.incidence, faces.dims, signs)
