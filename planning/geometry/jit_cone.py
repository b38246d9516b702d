"""Compiled fast path of `cone.cone_faces(covers=False)`: the faces of {x : A x >= 0} for unit
rows with an interior point, as sorted cs-modes (Algorithm 4, Theorem 4.1).

One call does what `cone._fast_faces` and `pointed_cone.pointed_cone_faces` do with numpy:
the rank and frame by pivoted QR, then either every subset of rows (independent rows: a
simplicial cone) or the bit-mask double description (Fukuda and Prodon's adjacency test) and
the faces one dimension at a time (inclusion-maximal tight sets of a face joined with one ray).
Faces come out in the order of `enumerate_cs_modes`: separating patterns sorted
lexicographically. A status tells when the general numpy path is needed instead.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planning.geometry.jit_linalg import (
    inverse,
    matmul,
    matmul_bt,
    matvec,
    normalize_rows,
    pivoted_qr,
)
from planning.geometry.jit_sort import argsort_stable, unique

OK, NEEDS_GENERAL_PATH = 0, 1
"""`cs_faces` status: done, or the cone needs `cone.cone_faces`' general path (zero rows,
implicit equalities, rank 0, or more rows than the bit masks hold)."""

SIMPLICIAL_MAX = 16
MAX_ROWS = 62


@njit(cache=True)
def _simplicial(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Faces of {z : C z >= 0}, C invertible (m, m): face j has the rows of the set bits of j
    loose; returns (masks of tight rows, samples in z (solving C z = 1 on loose rows), dims)."""
    m = c.shape[0]
    inv = inverse(c)
    count = 1 << m
    full = count - 1
    masks = np.empty(count, dtype=np.int64)
    samples = np.zeros((count, m))
    dims = np.zeros(count, dtype=np.int64)
    for j in range(count):
        masks[j] = full & ~j
        for i in range(m):
            if (j >> i) & 1:
                dims[j] += 1
                for t in range(m):
                    samples[j, t] += inv[t, i]
    return masks, samples, dims


@njit(cache=True)
def _insert(rays: np.ndarray, masks: np.ndarray, h: np.ndarray, bit: np.int64,
            tol: float) -> tuple[np.ndarray, np.ndarray]:
    """One double-description step (as `pointed_cone._insert`): rays on h gain ``bit``; each
    adjacent (positive, negative) pair gives a new ray on h; negative rays go."""
    nr, r = rays.shape
    v = matvec(rays, h)
    for i in range(nr):
        if -tol <= v[i] <= tol:
            masks[i] |= bit
    n_new = 0
    pairs = np.empty((0, 2), dtype=np.int64)
    for p in range(nr):
        if v[p] > tol:
            for q in range(nr):
                if v[q] < -tol:
                    common = masks[p] & masks[q]
                    holders = 0
                    for s in range(nr):
                        if masks[s] & common == common:
                            holders += 1
                    if holders == 2:
                        if n_new == pairs.shape[0]:
                            grown = np.empty((max(8, 2 * n_new), 2), dtype=np.int64)
                            for t in range(n_new):
                                grown[t, 0], grown[t, 1] = pairs[t, 0], pairs[t, 1]
                            pairs = grown
                        pairs[n_new, 0], pairs[n_new, 1] = p, q
                        n_new += 1
    keep = 0
    for i in range(nr):
        keep += v[i] >= -tol
    if keep == nr:
        return rays, masks
    out = np.empty((keep + n_new, r))
    out_masks = np.empty(keep + n_new, dtype=np.int64)
    j = 0
    for i in range(nr):
        if v[i] >= -tol:
            for s in range(r):
                out[j, s] = rays[i, s]
            out_masks[j] = masks[i]
            j += 1
    for t in range(n_new):
        p, q = pairs[t, 0], pairs[t, 1]
        norm = 0.0
        for s in range(r):
            out[j + t, s] = v[p] * rays[q, s] - v[q] * rays[p, s]
            norm += out[j + t, s] ** 2
        for s in range(r):
            out[j + t, s] /= np.sqrt(norm)
        out_masks[j + t] = (masks[p] & masks[q]) | bit
    return out, out_masks


@njit(cache=True)
def _covers(level: np.ndarray, rays: np.ndarray) -> np.ndarray:
    """Tight sets (sorted, distinct) of the faces one dimension above ``level``: for each face,
    the inclusion-maximal proper tight sets face & ray (as `pointed_cone._covers`)."""
    nl, nr = level.shape[0], rays.shape[0]
    out = np.empty(nl * nr, dtype=np.int64)
    count = 0
    cand = np.empty(nr, dtype=np.int64)
    for f in range(nl):
        for r in range(nr):
            cand[r] = level[f] & rays[r]
        for a in range(nr):
            ca = cand[a]
            if ca == level[f]:
                continue
            maximal = True
            for b in range(nr):
                cb = cand[b]
                if cb != level[f] and cb != ca and (ca & cb) == ca:
                    maximal = False
                    break
            if maximal:
                out[count] = ca
                count += 1
    return unique(out[:count])


@njit(cache=True)
def _double_description(c: np.ndarray, basis: np.ndarray,
                        tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """(tight masks, samples in z, dims, ok) of the pointed cone {z : C z >= 0}, C (n, r) of
    rank r with independent rows ``basis``; ok is False when some row is tight on every ray."""
    n, r = c.shape
    inv = inverse(c[basis])
    rays = np.empty((r, r))
    masks = np.zeros(r, dtype=np.int64)
    all_basis = np.int64(0)
    for b in basis:
        all_basis |= np.int64(1) << b
    for j in range(r):
        norm = np.sqrt(np.sum(inv[:, j] ** 2))
        for s in range(r):
            rays[j, s] = inv[s, j] / norm
        masks[j] = all_basis & ~(np.int64(1) << basis[j])
    for i in range(n):
        if not (all_basis >> i) & 1:
            rays, masks = _insert(rays, masks, c[i], np.int64(1) << i, tol)
    common = np.int64(-1)
    for m in masks:
        common &= m
    if common != 0:
        return masks, rays, masks, False
    levels = [np.array([(np.int64(1) << n) - 1]), masks]
    for _ in range(r - 2):
        levels.append(_covers(levels[-1], masks))
    if r > 1:
        levels.append(np.zeros(1, dtype=np.int64))
    total = 0
    for lv in levels:
        total += lv.shape[0]
    faces = np.empty(total, dtype=np.int64)
    dims = np.empty(total, dtype=np.int64)
    samples = np.zeros((total, r))
    j = 0
    for dim, lv in enumerate(levels):
        for face in lv:
            faces[j], dims[j] = face, dim
            for s in range(rays.shape[0]):
                if masks[s] & face == face:
                    for t in range(r):
                        samples[j, t] += rays[s, t]
            j += 1
    return faces, samples, dims, True


@njit(cache=True)
def _sorted_modes(masks: np.ndarray, samples: np.ndarray, dims: np.ndarray, n: int,
                  lifted: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Separating patterns (bool (f, n)), samples and dims sorted as `signs.lexsort_rows`; with
    ``lifted``, only faces where the last row (t) separates, t divided out, dims less one."""
    f = masks.shape[0]
    keep = np.ones(f, dtype=np.bool_)
    if lifted:
        for j in range(f):
            keep[j] = (masks[j] >> n) & 1 == 0
    idx = np.nonzero(keep)[0]
    key = np.zeros(idx.size, dtype=np.int64)
    for t in range(idx.size):
        for i in range(n):
            if (masks[idx[t]] >> i) & 1 == 0:
                key[t] |= np.int64(1) << (n - 1 - i)
    order = idx[argsort_stable(key)]
    d = samples.shape[1] - (1 if lifted else 0)
    sep = np.empty((order.size, n), dtype=np.bool_)
    out = np.empty((order.size, d))
    out_dims = np.empty(order.size, dtype=np.int64)
    for t in range(order.size):
        j = order[t]
        for i in range(n):
            sep[t, i] = (masks[j] >> i) & 1 == 0
        scale = samples[j, d] if lifted else 1.0
        for s in range(d):
            out[t, s] = samples[j, s] / scale
        out_dims[t] = dims[j] - (1 if lifted else 0)
    return sep, out, out_dims


@njit(cache=True)
def cs_faces(a: np.ndarray, n_out: int, lifted: bool,
             tol: float) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """(status, separating (f, n_out), samples (f, d), dims) of {x : A x >= 0}, A (n, d), sorted
    as `enumerate_cs_modes` returns them; ``lifted``: the last row is the t >= 0 row of the
    homogenisation (section 4.7), kept separating and divided out. Status `NEEDS_GENERAL_PATH`
    (and empty arrays) when the general numpy path must run instead."""
    n, d = a.shape
    unit, zero = normalize_rows(a, tol)
    empty = (np.zeros((0, n_out), dtype=np.bool_), np.zeros((0, d - (1 if lifted else 0))),
             np.zeros(0, dtype=np.int64))
    if n == 0 or zero.any() or n > MAX_ROWS:
        return NEEDS_GENERAL_PATH, empty[0], empty[1], empty[2]
    basis, q = pivoted_qr(unit.T.copy(), 1e3 * tol)
    r = basis.size
    c = matmul(unit, q)
    if n == r and n <= SIMPLICIAL_MAX:
        masks, z, dims = _simplicial(c)
    elif r > 0:
        masks, z, dims, ok = _double_description(c, basis, tol)
        if not ok:
            return NEEDS_GENERAL_PATH, empty[0], empty[1], empty[2]
    else:
        return NEEDS_GENERAL_PATH, empty[0], empty[1], empty[2]
    sep, samples, dims = _sorted_modes(masks, matmul_bt(z, q), dims + (d - r), n_out, lifted)
    return OK, sep, samples, dims
