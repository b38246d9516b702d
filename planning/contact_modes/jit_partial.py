"""All contact modes by the partial arrangement (section 4.6.2) in a few compiled (numba) calls.

The algorithm of `partial` step for step: the row span (two pivoted QRs: normals first), the
matroid components (shared fundamental circuits, section 4.3.3), one partial arrangement per
component (`jit_arrangement`), the pieces merged by sign code (the highest-dimensional piece of
each mode), the Cartesian product of the components, and the lattice order of the codes.
`partial_modes` returns what `enumerate_modes(method="partial")` needs: separating flags,
tangent signs, samples and dims, already shifted by the lineality and un-lifted.

Kernels are called from Python (span, one per component, product) rather than from one another:
numba re-optimises the code a kernel links at every level, so a flat call graph compiles
faster; array slice assignments and numba's sorts are avoided for the same reason.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planning.geometry.jit_arrangement import build_arrangement
from planning.geometry.jit_linalg import matmul, matmul_bt, normalize_rows, pivoted_qr, solve
from planning.geometry.jit_sort import argsort_stable

_DIGITS = 39
"""Ternary digits per int64 sort key (3^39 < 2^63)."""


@njit(cache=True)
def row_span(rows: np.ndarray, preferred: np.ndarray, tol: float):
    """(unit rows, zero rows, basis, frame, support) as `matroid.row_span`: a basis taking as
    many preferred rows as possible, an orthonormal frame of the row space and the fundamental
    circuits (support[b, i]: basis row b is in the circuit of row i)."""
    unit, zero = normalize_rows(rows, tol)
    idx1 = np.nonzero(preferred & ~zero)[0]
    idx2 = np.nonzero(~preferred & ~zero)[0]
    piv1, q1 = pivoted_qr(unit[idx1].T.copy(), 1e3 * tol)
    u2 = unit[idx2]
    rest = u2 - matmul_bt(matmul(u2, q1), q1)
    piv2, q2 = pivoted_qr(rest.T.copy(), 1e3 * tol)
    r1, r2, d = piv1.size, piv2.size, rows.shape[1]
    basis = np.empty(r1 + r2, dtype=np.int64)
    frame = np.empty((d, r1 + r2))
    for b in range(r1 + r2):
        basis[b] = idx1[piv1[b]] if b < r1 else idx2[piv2[b - r1]]
        for i in range(d):
            frame[i, b] = q1[i, b] if b < r1 else q2[i, b - r1]
    m, r = rows.shape[0], basis.size
    support = np.zeros((r, m), dtype=np.bool_)
    if r:
        coords = matmul(unit, frame)
        coef = solve(coords[basis].T.copy(), coords.T.copy())
        support = np.abs(coef) > 1e3 * tol
    return unit, zero, basis, frame, support


@njit(cache=True)
def _find(parent: np.ndarray, g: int) -> int:
    while parent[g] != g:
        g = parent[g]
    return g


@njit(cache=True)
def components(support: np.ndarray, contact_of: np.ndarray, n: int) -> np.ndarray:
    """Component label (0, 1, ... by first contact) of each contact: contacts sharing a
    fundamental circuit are joined (`matroid.group_components`)."""
    parent = np.arange(n)
    for b in range(support.shape[0]):
        first = -1
        for i in range(support.shape[1]):
            if support[b, i]:
                g = _find(parent, contact_of[i])
                if first < 0:
                    first = g
                elif g != first:
                    parent[max(g, first)] = min(g, first)
                    first = min(g, first)
    labels = np.full(n, -1)
    root_label = np.full(n, -1)
    count = 0
    for g in range(n):
        root = _find(parent, g)
        if root_label[root] < 0:
            root_label[root] = count
            count += 1
        labels[g] = root_label[root]
    return labels


@njit(cache=True)
def component_rows(contacts: np.ndarray, n: int, k: int) -> np.ndarray:
    """Row indices of some contacts: their normals, then their tangents contact by contact."""
    nc = contacts.size
    out = np.empty(nc * (k + 1), dtype=np.int64)
    for c in range(nc):
        out[c] = contacts[c]
        for j in range(k):
            out[nc + c * k + j] = n + contacts[c] * k + j
    return out


@njit(cache=True)
def _local_rows(zero: np.ndarray, basis: np.ndarray, contacts: np.ndarray, n: int, k: int):
    """(the component's rows, its nonzero rows, their scopes, its basis rows), the last two as
    positions among the nonzero rows (`partial._local_rows`)."""
    m = zero.size
    idx = component_rows(contacts, n, k)
    nz = idx[~zero[idx]]
    where = np.full(m, -1)
    for p in range(nz.size):
        where[nz[p]] = p
    scope = np.full(nz.size, -1)
    for p in range(nz.size):
        if nz[p] >= n:
            scope[p] = where[(nz[p] - n) // k]
    inside = basis[where[basis] >= 0]
    return idx, nz, scope, where[inside]


@njit(cache=True)
def _codes(signs: np.ndarray, idx: np.ndarray, nz: np.ndarray, nc: int, k: int) -> np.ndarray:
    """Mode codes (f, nc, k + 1): per contact its normal's sign then its tangents' signs, zeroed
    when it separates; rows of ``idx`` missing from ``nz`` (zero rows) have sign 0."""
    f = signs.shape[0]
    col = np.full(idx.size, -1)
    p = 0
    for q in range(idx.size):
        if p < nz.size and nz[p] == idx[q]:
            col[q] = p
            p += 1
    code = np.zeros((f, nc, k + 1), dtype=np.int8)
    for g in range(f):
        for c in range(nc):
            code[g, c, 0] = signs[g, col[c]] if col[c] >= 0 else 0
            if code[g, c, 0] == 0:
                for j in range(k):
                    q = col[nc + c * k + j]
                    code[g, c, 1 + j] = signs[g, q] if q >= 0 else 0
    return code


@njit(cache=True)
def sort_keys(flat: np.ndarray) -> np.ndarray:
    """(f, w) int64 keys of sign rows (entries -1, 0, 1) that sort like the rows: 39 ternary
    digits a word, first entry most significant."""
    f, m = flat.shape
    w = max(1, -(-m // _DIGITS))
    keys = np.zeros((f, w), dtype=np.int64)
    for g in range(f):
        for word in range(w):
            key = np.int64(0)
            for j in range(word * _DIGITS, min(m, (word + 1) * _DIGITS)):
                key = key * 3 + np.int64(flat[g, j]) + 1
            keys[g, word] = key
    return keys


@njit(cache=True)
def lex_order(keys: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Stable order by the key rows, ties by ``first`` (ascending), then by position."""
    order = argsort_stable(first)
    for w in range(keys.shape[1] - 1, -1, -1):
        order = order[argsort_stable(keys[order, w])]
    return order


_PACK_LIMIT = 2**62
"""Largest packed sort key: (key * slots + tie) * count + position stays below it."""


@njit(cache=True)
def merge_pieces(code: np.ndarray, dims: np.ndarray) -> np.ndarray:
    """One piece per distinct code, sorted by code: the highest-dimensional (then first) one
    (`partial.merge_pieces`)."""
    f = code.shape[0]
    keys = sort_keys(code.reshape(f, -1))
    slots = dims.max() + 1 if f else 1
    if keys.shape[1] == 1 and 3.0 ** code[0].size * slots * max(f, 1) < _PACK_LIMIT:
        # One distinct int64 per piece: code, then higher dimension, then position.
        packed = (keys[:, 0] * slots + (slots - 1 - dims)) * f + np.arange(f)
        order = argsort_stable(packed)
    else:
        order = lex_order(keys, -dims)
    pick = np.ones(order.size, dtype=np.bool_)
    for t in range(1, order.size):
        same = True
        for w in range(keys.shape[1]):
            same &= keys[order[t], w] == keys[order[t - 1], w]
        pick[t] = not same
    return order[pick]


@njit(cache=True)
def _samples(inc: np.ndarray, rays: np.ndarray, pick: np.ndarray,
             frame: np.ndarray) -> np.ndarray:
    """The sum of the rays of each picked face, in the ambient coordinates (x = frame z)."""
    inner = np.zeros((pick.size, rays.shape[1]))
    for t in range(pick.size):
        for r in range(rays.shape[0]):
            if (inc[pick[t], r >> 6] >> (r & 63)) & 1:
                for s in range(rays.shape[1]):
                    inner[t, s] += rays[r, s]
    return matmul_bt(inner, frame)


@njit(cache=True)
def component_modes(unit: np.ndarray, zero: np.ndarray, basis: np.ndarray, frame: np.ndarray,
                    contact_of: np.ndarray, labels: np.ndarray, label: int, k: int,
                    homog: bool, tol: float):
    """(contacts, codes (M, nc, k + 1), samples (M, d), dims (M,)) of the matroid component
    ``label`` from one partial arrangement (`partial.component_modes`). With several
    components its frame is an orthonormal basis of its own basis rows; ``homog``: the rows
    are lifted, and the component holding the lifting row (the last contact) keeps t > 0."""
    n, d = labels.size, unit.shape[1]
    contacts = np.nonzero(labels == label)[0]
    nc = contacts.size
    if labels.max() > 0:
        inside = np.zeros(basis.size, dtype=np.bool_)
        for b in range(basis.size):
            inside[b] = labels[contact_of[basis[b]]] == label
        frame = pivoted_qr(unit[basis[inside]].T.copy(), 0.0)[1]
    idx, nz, scope, local_basis = _local_rows(zero, basis, contacts, n, k)
    if local_basis.size == 0:
        return (contacts, np.zeros((1, nc, k + 1), dtype=np.int8), np.zeros((1, d)),
                np.zeros(1, dtype=np.int64))
    reduced, _ = normalize_rows(matmul(unit[nz], frame), tol)
    rays, inc, dims, signs = build_arrangement(reduced, nz < n, tol, scope, local_basis)
    code = _codes(signs, idx, nz, nc, k)
    if homog and contacts[-1] == n - 1:
        faces = np.nonzero(code[:, nc - 1, 0] > 0)[0]
        pick = faces[merge_pieces(code[faces], dims[faces])]
    else:
        pick = merge_pieces(code, dims)
    return contacts, code[pick], _samples(inc, rays, pick, frame), dims[pick]


@njit(cache=True)
def span_components(normal: np.ndarray, tangent: np.ndarray, tol: float):
    """The row span of all rows (normals first) and the matroid component of each contact:
    (unit rows, zero rows, basis, frame, contact of each row, component labels)."""
    n, k, d = tangent.shape
    m = n * (k + 1)
    rows = np.empty((m, d))
    contact_of = np.empty(m, dtype=np.int64)
    for i in range(m):
        contact_of[i] = i if i < n else (i - n) // k
        for j in range(d):
            rows[i, j] = normal[i, j] if i < n else tangent[contact_of[i], (i - n) % k, j]
    unit, zero, basis, frame, support = row_span(rows, np.arange(m) < n, tol)
    return unit, zero, basis, frame, contact_of, components(support, contact_of, n)


@njit(cache=True)
def _product_lifts(contacts: np.ndarray, sizes: np.ndarray, counts: np.ndarray,
                   samples: np.ndarray, unit: np.ndarray, frame: np.ndarray,
                   k: int) -> np.ndarray:
    """Each component's samples mapped to their share of the combined sample:
    x_c A_c^T pinv(A)_c^T, pinv(A) = F ((A F)^T A F)^{-1} (A F)^T for the orthonormal frame F
    of the row space and A the rows component by component (`partial.product_modes`)."""
    n, parts = contacts.size, sizes.size
    blocks = np.empty(n * (k + 1), dtype=np.int64)  # each component's rows, end to end
    start, at = 0, 0
    for c in range(parts):
        rc = component_rows(contacts[start : start + sizes[c]], n, k)
        for i in range(rc.size):
            blocks[at + i] = rc[i]
        start, at = start + sizes[c], at + rc.size
    af = matmul(unit[blocks], frame)
    pinv = matmul(frame, solve(matmul(af.T.copy(), af), af.T.copy()))
    lifted = np.empty(samples.shape)
    start, at, m0 = 0, 0, 0
    for c in range(parts):
        size = sizes[c] * (k + 1)
        lift = matmul_bt(unit[blocks[at : at + size]].T.copy(), pinv[:, at : at + size])
        part = matmul(samples[m0 : m0 + counts[c]], lift)
        for i in range(counts[c]):
            for j in range(lifted.shape[1]):
                lifted[m0 + i, j] = part[i, j]
        at, m0 = at + size, m0 + counts[c]
    return lifted


@njit(cache=True)
def product_modes(contacts: np.ndarray, sizes: np.ndarray, counts: np.ndarray,
                  codes: np.ndarray, samples: np.ndarray, dims: np.ndarray, unit: np.ndarray,
                  frame: np.ndarray, k: int):
    """Cartesian product of the components' modes (given end to end: component c has
    sizes[c] contacts and counts[c] modes), in the flat C order of `partial.product_modes`,
    then sorted by code; the samples add up (`_product_lifts`)."""
    n, d, parts = contacts.size, unit.shape[1], sizes.size
    lifted = _product_lifts(contacts, sizes, counts, samples, unit, frame, k)
    total = 1
    for c in range(parts):
        total *= counts[c]
    code = np.empty((total, n, k + 1), dtype=np.int8)
    x = np.zeros((total, d))
    dm = np.zeros(total, dtype=np.int64)
    width, m0, code_start, inner = 0, 0, 0, total
    for c in range(parts):
        inner //= counts[c]
        for t in range(total):
            i = (t // inner) % counts[c]
            for a in range(sizes[c]):
                for b in range(k + 1):
                    code[t, width + a, b] = codes[code_start + (i * sizes[c] + a) * (k + 1) + b]
            for j in range(d):
                x[t, j] += lifted[m0 + i, j]
            dm[t] += dims[m0 + i]
        width, m0 = width + sizes[c], m0 + counts[c]
        code_start += counts[c] * sizes[c] * (k + 1)
    if (contacts == np.arange(n)).all():
        return code, x, dm
    code = code[:, argsort_stable(contacts)].copy()
    order = lex_order(sort_keys(code.reshape(total, -1)), np.zeros(total, dtype=np.int64))
    return code[order], x[order], dm[order]


@njit(cache=True)
def finish(code: np.ndarray, x: np.ndarray, dims: np.ndarray, n_out: int, shift: int,
           homog: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(separating, tangent signs, samples, dims) of the first ``n_out`` contacts from codes;
    dims shifted by ``shift``; with ``homog`` samples divided by the lifting coordinate t."""
    sep = code[:, :n_out, 0] > 0
    tan = code[:, :n_out, 1:].copy()
    if homog:
        x = x[:, :-1] / x[:, -1:]
    return sep, tan, x, dims + shift


def partial_modes(normal: np.ndarray, tangent: np.ndarray, homog: bool, n_out: int,
                  tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(separating (M, n_out), tangent signs (M, n_out, k), samples (M, d'), dims) of all modes
    of the rows (normals (n, d), tangents (n, k, d), n >= 1, C-contiguous), in lattice order,
    as `enumerate_modes(method="partial")` returns them. ``homog``: the rows are lifted
    (section 4.7; the last contact is the t row): samples are divided by t, dims lose one."""
    k, d = tangent.shape[1], tangent.shape[2]
    unit, zero, basis, frame, contact_of, labels = span_components(normal, tangent, tol)
    shift = d - basis.size - (1 if homog else 0)
    n_groups = int(labels.max()) + 1
    parts = [component_modes(unit, zero, basis, frame, contact_of, labels, c, k, homog, tol)
             for c in range(n_groups)]
    if n_groups == 1:
        return finish(parts[0][1], parts[0][2], parts[0][3], n_out, shift, homog)
    contacts = np.concatenate([p[0] for p in parts])
    sizes = np.array([p[0].size for p in parts], dtype=np.int64)
    counts = np.array([p[1].shape[0] for p in parts], dtype=np.int64)
    code, x, dm = product_modes(contacts, sizes, counts,
                                np.concatenate([p[1].ravel() for p in parts]),
                                np.concatenate([p[2] for p in parts]),
                                np.concatenate([p[3] for p in parts]), unit, frame, k)
    return finish(code, x, dm, n_out, shift, homog)
