"""Incremental (partial) central hyperplane arrangement: Edelsbrunner's algorithm, section 4.6.2.

Faces of a central arrangement restricted to a pointed cone are pointed cones, each the conic hull
of the arrangement's rays (1-faces) in its closure. A face is stored by its ray set; inserting a
hyperplane h colours the rays by the sign of h (dot products only, the robustness argument of
step 4 of Algorithm 6), splits the faces that have rays on both sides and creates one new ray per
split 2-face. A one-sided hyperplane (a separating normal constraint, h x >= 0) also deletes
everything on its negative side: this is the "partial" arrangement of Figure 4-9.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planning.geometry.linalg import DEFAULT_TOL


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


def initial_arrangement(basis: np.ndarray, one_sided: np.ndarray) -> Arrangement:
    """Arrangement of D linearly independent hyperplanes (rows of ``basis``), step 3 of Alg. 6.

    One-sided rows only take signs 0, +, so there are 2^{d_s} 3^{D - d_s} faces; each face is
    the open orthant cone spanned by the rays B^{-1}(+-e_j) of its nonzero coordinates.
    """
    d = basis.shape[0]
    inv = np.linalg.inv(basis)
    choices = [(0, 1) if s else (-1, 0, 1) for s in one_sided]
    pattern = np.array(list(itertools.product(*choices)), dtype=np.int8).reshape(-1, d)
    ray_list, cols = [], []
    for j in range(d):
        for sgn in (1, -1):
            if sgn == -1 and one_sided[j]:
                continue
            v = sgn * inv[:, j]
            ray_list.append(v / np.linalg.norm(v))
            cols.append(pattern[:, j] == sgn)
    rays = np.array(ray_list).reshape(-1, d)
    incidence = np.array(cols, dtype=np.float64).reshape(len(cols), -1).T
    dims = np.count_nonzero(pattern, axis=1)
    return Arrangement(rays, incidence, dims, pattern.copy())


def _new_rays(arr: Arrangement, split2: np.ndarray, v: np.ndarray) -> np.ndarray:
    inc = arr.incidence[split2] > 0.5
    pos = np.argmax(inc & (v > 0)[None, :], axis=1)
    neg = np.argmax(inc & (v < 0)[None, :], axis=1)
    new = -v[neg][:, None] * arr.rays[pos] + v[pos][:, None] * arr.rays[neg]
    return new / np.linalg.norm(new, axis=1, keepdims=True)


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
    v = arr.rays @ h
    v[np.abs(v) <= tol] = 0.0
    pos_r, neg_r = (v > 0).astype(np.float64), (v < 0).astype(np.float64)
    has_pos, has_neg = arr.incidence @ pos_r > 0.5, arr.incidence @ neg_r > 0.5
    split = has_pos & has_neg
    base = np.where(has_pos, 1, np.where(has_neg, -1, 0)).astype(np.int8)
    if region is not None:
        split &= region
        base[~region] = 0
    if not split.any():
        out = Arrangement(arr.rays, arr.incidence, arr.dims, np.column_stack([arr.signs, base]))
        return _restrict(out, base >= 0, v >= 0) if one_sided else out
    split2 = split & (arr.dims == 2)
    new_rays = _new_rays(arr, split2, v)
    contains = (arr.incidence @ arr.incidence[split2].T) > 1.5
    sidx = np.flatnonzero(split)
    s_inc, s_new = arr.incidence[sidx], contains[sidx]
    inc = np.hstack([arr.incidence, contains])
    inc[sidx, : v.shape[0]] = s_inc * (1.0 - neg_r)
    minus_part = np.hstack([s_inc * (1.0 - pos_r), s_new])
    zero_part = np.hstack([s_inc * (1.0 - pos_r - neg_r), s_new])
    base[sidx] = 1
    s_signs = arr.signs[sidx]
    sdims = arr.dims[sidx]
    out = Arrangement(
        np.vstack([arr.rays, new_rays]),
        np.vstack([inc, minus_part, zero_part]),
        np.concatenate([arr.dims, sdims, sdims - 1]),
        np.vstack([
            np.column_stack([arr.signs, base]),
            np.column_stack([s_signs, -np.ones(len(sidx), np.int8)]),
            np.column_stack([s_signs, np.zeros(len(sidx), np.int8)]),
        ]),
    )
    if not one_sided:
        return out
    keep_rays = np.concatenate([v >= 0, np.ones(new_rays.shape[0], dtype=bool)])
    return _restrict(out, out.signs[:, -1] >= 0, keep_rays)


def _restrict(arr: Arrangement, keep_faces, keep_rays: np.ndarray) -> Arrangement:
    inc = arr.incidence[keep_faces][:, keep_rays]
    return Arrangement(arr.rays[keep_rays], inc, arr.dims[keep_faces], arr.signs[keep_faces])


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
) -> Arrangement:
    """Faces of the arrangement of ``rows`` (full rank D), restricted to one-sided rows >= 0.

    Signs in the result are columns in the order of ``rows``. With no one-sided rows this is the
    full incremental arrangement of Edelsbrunner; with them it is the partial arrangement.
    ``scope[i] = j >= 0`` inserts row i only into the faces where one-sided row j is zero (a
    tangent row cuts only where its contact touches); rows in the initial basis cut everywhere.
    """
    one_sided = np.asarray(one_sided, dtype=bool)
    scope = np.full(rows.shape[0], -1) if scope is None else np.asarray(scope)
    basis = choose_basis(rows, one_sided, tol)
    if basis.shape[0] != rows.shape[1]:
        raise ValueError("rows of an arrangement must have full column rank")
    arr = initial_arrangement(rows[basis], one_sided[basis])
    rest = np.setdiff1d(np.arange(rows.shape[0]), basis)
    rest = np.concatenate([rest[one_sided[rest]], rest[~one_sided[rest]]])
    order = np.concatenate([basis, rest])
    column = np.empty(rows.shape[0], dtype=np.int64)
    column[order] = np.arange(rows.shape[0])
    for i in rest:
        region = None if scope[i] < 0 else arr.signs[:, column[scope[i]]] == 0
        arr = insert_hyperplane(arr, rows[i], bool(one_sided[i]), tol, region)
    return Arrangement(arr.rays, arr.incidence, arr.dims, arr.signs[:, column])
