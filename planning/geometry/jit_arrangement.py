"""Compiled (numba) partial hyperplane arrangement: `arrangement.build_arrangement` in one call.

The same algorithm as `arrangement` (Edelsbrunner's incremental arrangement restricted by the
one-sided rows, section 4.6.2), step for step and face for face in the same order, with the
ray incidence of each face held as bits (int64 words, 64 rays a word, as many words as the
rays need) instead of a float 0/1 matrix. Faces and rays come out in the order of the numpy
version, so results agree with it face by face (`tests` compare them).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planning.geometry.jit_linalg import inverse, matvec


@njit(cache=True)
def words(r: int) -> int:
    """int64 words holding ``r`` ray bits."""
    return (r + 63) >> 6


@njit(cache=True)
def side_bits(v: np.ndarray, tol: float, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Bits of the rays with v > tol and with v < -tol (``w`` words)."""
    pos = np.zeros(w, dtype=np.int64)
    neg = np.zeros(w, dtype=np.int64)
    for r in range(v.size):
        if v[r] > tol:
            pos[r >> 6] |= np.int64(1) << (r & 63)
        elif v[r] < -tol:
            neg[r >> 6] |= np.int64(1) << (r & 63)
    return pos, neg


@njit(cache=True)
def meets(row: np.ndarray, bits: np.ndarray) -> bool:
    """Whether the face (its incidence words ``row``) holds a ray of ``bits``."""
    for w in range(bits.size):
        if row[w] & bits[w]:
            return True
    return False


@njit(cache=True)
def _shares_two(a: np.ndarray, b: np.ndarray) -> bool:
    """At least two rays in common (a face holding both rays of a 2-face)."""
    count = 0
    for w in range(b.size):
        x = a[w] & b[w]
        while x:
            x &= x - 1
            count += 1
            if count >= 2:
                return True
    return False


@njit(cache=True)
def initial(basis_rows: np.ndarray,
            one_sided: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rays, incidence, dims) of the orthant arrangement of D independent rows (step 3 of
    Algorithm 6, `arrangement.initial_arrangement`): faces in lexicographic sign order over
    {0, +} (one-sided) or {-, 0, +}; rays +B^{-1} e_j for every j, then -B^{-1} e_j."""
    d = basis_rows.shape[0]
    inv = inverse(basis_rows)
    where_two = np.full(d, -1)
    n_rays = d
    for j in range(d):
        if not one_sided[j]:
            where_two[j] = n_rays - d
            n_rays += 1
    rays = np.empty((n_rays, d))
    for j in range(d):
        norm = np.sqrt(np.sum(inv[:, j] * inv[:, j]))
        for s in range(d):
            rays[j, s] = inv[s, j] / norm
            if where_two[j] >= 0:
                rays[d + where_two[j], s] = -inv[s, j] / norm
    count = 1
    for j in range(d):
        count *= 2 if one_sided[j] else 3
    inc = np.zeros((count, words(n_rays)), dtype=np.int64)
    dims = np.zeros(count, dtype=np.int64)
    low = np.where(one_sided, 0, -1)
    sign = low.copy()  # an odometer over the sign rows, the last coordinate fastest
    for c in range(count):
        for j in range(d):
            if sign[j] != 0:
                r = j if sign[j] > 0 else d + where_two[j]
                inc[c, r >> 6] |= np.int64(1) << (r & 63)
                dims[c] += 1
        j = d - 1
        while j >= 0 and sign[j] == 1:
            sign[j] = low[j]
            j -= 1
        if j >= 0:
            sign[j] += 1
    return rays, inc, dims


@njit(cache=True)
def _new_rays(rays: np.ndarray, inc: np.ndarray, two: np.ndarray, v: np.ndarray,
              tol: float) -> np.ndarray:
    """One ray on h per split 2-face ``two``: the sum of its rays r / max(|h r|, tol),
    normalised (`arrangement._new_rays`)."""
    d = rays.shape[1]
    out = np.zeros((two.size, d))
    for q in range(two.size):
        for r in range(rays.shape[0]):
            if (inc[two[q], r >> 6] >> (r & 63)) & 1:
                scale = max(abs(v[r]), tol)
                for s in range(d):
                    out[q, s] += rays[r, s] / scale
        norm = np.sqrt(np.sum(out[q] * out[q]))
        for s in range(d):
            out[q, s] /= norm
    return out


@njit(cache=True)
def _with_new_bits(inc: np.ndarray, faces: np.ndarray, two: np.ndarray, first: int,
                   w_out: int) -> np.ndarray:
    """Rows of ``faces`` widened to ``w_out`` words, with bit first + q set when the face
    holds split 2-face two[q] (hence its new ray)."""
    out = np.zeros((faces.size, w_out), dtype=np.int64)
    for i in range(faces.size):
        g = faces[i]
        for w in range(inc.shape[1]):
            out[i, w] = inc[g, w]
        for q in range(two.size):
            if _shares_two(inc[g], inc[two[q]]):
                r = first + q
                out[i, r >> 6] |= np.int64(1) << (r & 63)
    return out


@njit(cache=True)
def _stack_dims(dims: np.ndarray, pick: np.ndarray, more: np.ndarray,
                last: np.ndarray) -> np.ndarray:
    """[dims[pick], more, last] (a loop: numba's array slice assignment is costly to compile)."""
    out = np.empty(pick.size + more.size + last.size, dtype=np.int64)
    for i in range(pick.size):
        out[i] = dims[pick[i]]
    for i in range(more.size):
        out[pick.size + i] = more[i]
    for i in range(last.size):
        out[pick.size + more.size + i] = last[i]
    return out


@njit(cache=True)
def _stack(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rows of a, then those of b (float rays or int64 bit words: one kernel per dtype)."""
    out = np.empty((a.shape[0] + b.shape[0], a.shape[1]), dtype=a.dtype)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i, j] = a[i, j]
    for i in range(b.shape[0]):
        for j in range(a.shape[1]):
            out[a.shape[0] + i, j] = b[i, j]
    return out


@njit(cache=True)
def split_faces(rays: np.ndarray, inc: np.ndarray, dims: np.ndarray, sidx: np.ndarray,
                pos: np.ndarray, neg: np.ndarray, v: np.ndarray,
                tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two-sided cut (`arrangement._split_faces`): each split face becomes its + part (in
    place), its - part and its 0 part (appended); every face gains the new rays it holds."""
    f, r, s = inc.shape[0], rays.shape[0], sidx.size
    two = sidx[dims[sidx] == 2]
    w_out = words(r + two.size)
    every = np.arange(f)  # rows: every face, then the - and 0 parts of the split ones
    out = _with_new_bits(inc, _stack_dims(every, every, sidx, sidx), two, r, w_out)
    for i in range(s):
        g = sidx[i]
        for w in range(w_out):
            row = out[g, w]
            pw = pos[w] if w < pos.size else 0
            nw = neg[w] if w < neg.size else 0
            out[f + i, w] = row & ~pw
            out[f + s + i, w] = row & ~(pw | nw)
            out[g, w] = row & ~nw
    new_dims = _stack_dims(dims, np.arange(f), dims[sidx], dims[sidx] - 1)
    if two.size == 0:
        return rays, out, new_dims
    return _stack(rays, _new_rays(rays, inc, two, v, tol)), out, new_dims


@njit(cache=True)
def _compact(rows: np.ndarray, live: np.ndarray, n_bits: int, w_out: int) -> np.ndarray:
    """Incidence rows (``n_bits`` ray bits: the old rays, then the new ones) with the bits of
    the dead old rays removed and the others renumbered in order."""
    n_old = live.size
    new_index = np.cumsum(live) - 1
    dead = n_old - (new_index[-1] + 1 if n_old else 0)
    out = np.zeros((rows.shape[0], w_out), dtype=np.int64)
    for i in range(rows.shape[0]):
        for b in range(n_bits):
            if (rows[i, b >> 6] >> (b & 63)) & 1:
                t = b - dead if b >= n_old else (new_index[b] if live[b] else -1)
                if t >= 0:
                    out[i, t >> 6] |= np.int64(1) << (t & 63)
    return out


@njit(cache=True)
def split_one_sided(rays: np.ndarray, inc: np.ndarray, dims: np.ndarray, sidx: np.ndarray,
                    keep: np.ndarray, pos: np.ndarray, neg: np.ndarray, v: np.ndarray,
                    tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One-sided cut (`arrangement._split_one_sided`): negative rays and faces go; each split
    face keeps its + part and gains its 0 part (appended)."""
    r = rays.shape[0]
    two = sidx[dims[sidx] == 2]
    live = np.ones(r, dtype=np.bool_)
    for j in range(r):
        live[j] = ((neg[j >> 6] >> (j & 63)) & 1) == 0
    n_live = np.count_nonzero(live)
    w_wide = words(r + two.size)
    w_out = words(n_live + two.size)
    n_bits = r + two.size
    kept = _compact(_with_new_bits(inc, keep, two, r, w_wide), live, n_bits, w_out)
    zero = _with_new_bits(inc, sidx, two, r, w_wide)
    for i in range(sidx.size):
        for w in range(pos.size):
            zero[i, w] &= ~pos[w]
    out = _stack(kept, _compact(zero, live, n_bits, w_out))
    new_dims = _stack_dims(dims, keep, dims[sidx] - 1, dims[:0])
    new_rays = rays[live]
    if two.size:
        new_rays = _stack(new_rays, _new_rays(rays, inc, two, v, tol))
    return new_rays, out, new_dims


@njit(cache=True)
def _face_sides(rays: np.ndarray, inc: np.ndarray, h: np.ndarray, tol: float):
    """v = rays h, its side bits, and per face whether it holds a + ray and a - ray."""
    v = matvec(rays, h)
    pos, neg = side_bits(v, tol, inc.shape[1])
    f = inc.shape[0]
    has_pos = np.zeros(f, dtype=np.bool_)
    has_neg = np.zeros(f, dtype=np.bool_)
    for g in range(f):
        has_pos[g] = meets(inc[g], pos)
        has_neg[g] = meets(inc[g], neg)
    return v, pos, neg, has_pos, has_neg


@njit(cache=True)
def cut_one_sided(rays: np.ndarray, inc: np.ndarray, dims: np.ndarray, h: np.ndarray,
                  tol: float, region: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`arrangement._cut` of a one-sided row h x >= 0, splitting only faces of ``region``."""
    v, pos, neg, has_pos, has_neg = _face_sides(rays, inc, h, tol)
    split = has_pos & has_neg & region
    sidx = np.nonzero(split)[0]
    keep = np.nonzero(~has_neg | split)[0]
    return split_one_sided(rays, inc, dims, sidx, keep, pos, neg, v, tol)


@njit(cache=True)
def _scope_region(rays: np.ndarray, inc: np.ndarray, row: np.ndarray, tol: float) -> np.ndarray:
    """Faces where no ray is positive on ``row`` (where a one-sided scope row is zero)."""
    pos, _ = side_bits(matvec(rays, row), tol, inc.shape[1])
    region = np.empty(inc.shape[0], dtype=np.bool_)
    for g in range(inc.shape[0]):
        region[g] = not meets(inc[g], pos)
    return region


@njit(cache=True)
def _row_bits(rays: np.ndarray, rows: np.ndarray, todo: np.ndarray, scope: np.ndarray,
              tol: float, w: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per row of ``todo``: the bits of the rays on its + side, on its - side, and on the +
    side of its scope row (none when unscoped)."""
    t, d = todo.size, rays.shape[1]
    pos = np.zeros((t, w), dtype=np.int64)
    neg = np.zeros((t, w), dtype=np.int64)
    scope_pos = np.zeros((t, w), dtype=np.int64)
    for p in range(t):
        i, j = todo[p], scope[todo[p]]
        for r in range(rays.shape[0]):
            bit = np.int64(1) << (r & 63)
            v = 0.0
            for s in range(d):
                v += rays[r, s] * rows[i, s]
            if v > tol:
                pos[p, r >> 6] |= bit
            elif v < -tol:
                neg[p, r >> 6] |= bit
            if j >= 0:
                v = 0.0
                for s in range(d):
                    v += rays[r, s] * rows[j, s]
                if v > tol:
                    scope_pos[p, r >> 6] |= bit
    return pos, neg, scope_pos


@njit(cache=True)
def two_sided_cuts(rays: np.ndarray, inc: np.ndarray, dims: np.ndarray, rows: np.ndarray,
                   todo: np.ndarray, scope: np.ndarray,
                   tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`arrangement._two_sided_cuts`: insert the rows ``todo`` in order, each in its scope
    (faces with no ray on the + side of the scope row); which rows cross a face is checked for
    all at once, and a row crossing none is dropped."""
    while todo.size:
        t, f, w = todo.size, inc.shape[0], inc.shape[1]
        pos, neg, scope_pos = _row_bits(rays, rows, todo, scope, tol, w)
        crossed = np.zeros((t, f), dtype=np.bool_)
        hit = np.zeros(t, dtype=np.bool_)
        for p in range(t):
            for g in range(f):
                has_pos = has_neg = in_scope = False
                for x in range(w):
                    has_pos |= (inc[g, x] & pos[p, x]) != 0
                    has_neg |= (inc[g, x] & neg[p, x]) != 0
                    in_scope |= (inc[g, x] & scope_pos[p, x]) != 0
                crossed[p, g] = has_pos and has_neg and not in_scope
                hit[p] |= crossed[p, g]
        if not hit.any():
            break
        k = np.argmax(hit)
        v = matvec(rays, rows[todo[k]])
        rays, inc, dims = split_faces(rays, inc, dims, np.nonzero(crossed[k])[0], pos[k],
                                      neg[k], v, tol)
        todo = todo[np.nonzero(hit[k + 1 :])[0] + (k + 1)]
    return rays, inc, dims


@njit(cache=True)
def ray_signs(rays: np.ndarray, inc: np.ndarray, rows: np.ndarray, tol: float) -> np.ndarray:
    """Signs (f, m) of ``rows`` on the faces (`arrangement.ray_signs`): + when some ray of the
    face is positive, - when some is negative, 0 when both or none."""
    f, m, w = inc.shape[0], rows.shape[0], inc.shape[1]
    pos, neg, _ = _row_bits(rays, rows, np.arange(m), np.full(m, -1), tol, w)
    signs = np.zeros((f, m), dtype=np.int8)
    for g in range(f):
        for i in range(m):
            has_pos = has_neg = False
            for x in range(w):
                has_pos |= (inc[g, x] & pos[i, x]) != 0
                has_neg |= (inc[g, x] & neg[i, x]) != 0
            signs[g, i] = np.int8(has_pos) - np.int8(has_neg)
    return signs


@njit(cache=True)
def build_arrangement(rows: np.ndarray, one_sided: np.ndarray, tol: float, scope: np.ndarray,
                      basis: np.ndarray):
    """(rays, incidence words, dims, signs) of the partial arrangement of ``rows`` (full column
    rank D) from the D independent rows ``basis`` (one-sided first), as
    `arrangement.build_arrangement`: one-sided rows cut first (each within its scope), then
    the two-sided rows; signs are read off the final rays, zero outside each row's scope."""
    m, d = rows.shape
    if basis.size != d:
        raise ValueError("rows of an arrangement must have full column rank")
    rays, inc, dims = initial(rows[basis], one_sided[basis])
    in_basis = np.zeros(m, dtype=np.bool_)
    for b in basis:
        in_basis[b] = True
    rest = np.nonzero(~in_basis)[0]
    for i in rest[one_sided[rest]]:
        if scope[i] >= 0:
            region = _scope_region(rays, inc, rows[scope[i]], tol)
        else:
            region = np.ones(inc.shape[0], dtype=np.bool_)
        rays, inc, dims = cut_one_sided(rays, inc, dims, rows[i], tol, region)
    rays, inc, dims = two_sided_cuts(rays, inc, dims, rows, rest[~one_sided[rest]], scope, tol)
    signs = ray_signs(rays, inc, rows, tol)
    raw = signs.copy()
    for i in range(m):
        if scope[i] >= 0 and not in_basis[i]:
            for g in range(signs.shape[0]):
                if raw[g, scope[i]] != 0:
                    signs[g, i] = 0
    return rays, inc, dims, signs


def incidence_matrix(inc: np.ndarray, n_rays: int) -> np.ndarray:
    """The float 0/1 incidence (f, r) of `arrangement.Arrangement` from incidence words."""
    bits = (inc[:, np.arange(n_rays) >> 6] >> (np.arange(n_rays) & 63)) & 1
    return bits.astype(np.float64)
