"""All contact modes by the partial arrangement (section 4.6.2) in one compiled (numba) call.

The algorithm of `partial` step for step: the row span (two pivoted QRs: normals first), the
matroid components (shared fundamental circuits, section 4.3.3), one partial arrangement per
component (`jit_arrangement`), the pieces merged by sign code (the highest-dimensional piece of
each mode), the Cartesian product of the components, and the lattice order of the codes.
`partial_modes` returns what `enumerate_modes(method="partial")` needs: separating flags,
tangent signs, samples and dims, already shifted by the lineality and un-lifted.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planning.geometry.jit_arrangement import build_arrangement
from planning.geometry.jit_linalg import normalize_rows, pivoted_qr, solve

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
    rest = u2 - (u2 @ q1) @ q1.T
    piv2, q2 = pivoted_qr(rest.T.copy(), 1e3 * tol)
    basis = np.concatenate((idx1[piv1], idx2[piv2]))
    frame = np.concatenate((q1, q2), axis=1)
    m, r = rows.shape[0], basis.size
    support = np.zeros((r, m), dtype=np.bool_)
    if r:
        coords = unit @ frame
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
    out[:nc] = contacts
    for c in range(nc):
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
    where[nz] = np.arange(nz.size)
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
                key = key * 3 + (flat[g, j] + 1)
            keys[g, word] = key
    return keys


@njit(cache=True)
def lex_order(keys: np.ndarray, first: np.ndarray) -> np.ndarray:
    """Stable order by the key rows, ties by ``first`` (ascending), then by position."""
    order = np.argsort(first, kind="mergesort")
    for w in range(keys.shape[1] - 1, -1, -1):
        order = order[np.argsort(keys[order, w], kind="mergesort")]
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
        order = np.argsort(packed)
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
def component_modes(unit: np.ndarray, zero: np.ndarray, basis: np.ndarray,
                    contacts: np.ndarray, n: int, k: int, homog: bool, frame: np.ndarray,
                    tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(codes (M, nc, k + 1), samples (M, d), dims (M,)) of one matroid component from one
    partial arrangement (`partial.component_modes`); ``homog``: the component holds the
    lifting row (its last contact), whose faces must have t > 0."""
    d, nc = unit.shape[1], contacts.size
    idx, nz, scope, local_basis = _local_rows(zero, basis, contacts, n, k)
    if local_basis.size == 0:
        return (np.zeros((1, nc, k + 1), dtype=np.int8), np.zeros((1, d)),
                np.zeros(1, dtype=np.int64))
    reduced, _ = normalize_rows(unit[nz] @ frame, tol)
    rays, inc, dims, signs = build_arrangement(reduced, nz < n, tol, scope, local_basis)
    code = _codes(signs, idx, nz, nc, k)
    faces = np.arange(code.shape[0])
    if homog:
        faces = np.nonzero(code[:, nc - 1, 0] > 0)[0]
    pick = faces[merge_pieces(code[faces], dims[faces])]
    inner = np.zeros((pick.size, rays.shape[0]))
    for t in range(pick.size):
        for r in range(rays.shape[0]):
            inner[t, r] = (inc[pick[t], r >> 6] >> (r & 63)) & 1
    samples = (inner @ rays) @ frame.T
    return code[pick], samples, dims[pick]


@njit(cache=True)
def _all_components(unit, zero, basis, frame, labels, contact_of, n, k, homog, tol):
    """Each component's contacts and modes (lists in label order)."""
    # Typed empty lists (comprehensions over no items fix the element types).
    groups = [np.zeros(0, dtype=np.int64) for _ in range(0)]
    codes = [np.zeros((0, 0, 0), dtype=np.int8) for _ in range(0)]
    samples = [np.zeros((0, 0)) for _ in range(0)]
    dims = [np.zeros(0, dtype=np.int64) for _ in range(0)]
    n_groups = labels.max() + 1
    for c in range(n_groups):
        g = np.nonzero(labels == c)[0]
        sub = frame
        if n_groups > 1:
            inside = np.zeros(basis.size, dtype=np.bool_)
            for b in range(basis.size):
                inside[b] = labels[contact_of[basis[b]]] == c
            sub = pivoted_qr(unit[basis[inside]].T.copy(), 0.0)[1]
        code, x, dm = component_modes(unit, zero, basis, g, n, k, homog and g[-1] == n - 1,
                                      sub, tol)
        groups.append(g)
        codes.append(code)
        samples.append(x)
        dims.append(dm)
    return groups, codes, samples, dims


@njit(cache=True)
def _join(parts) -> np.ndarray:
    """The int64 arrays of a list, end to end (np.concatenate takes no list here)."""
    total = 0
    for p in parts:
        total += p.size
    out = np.empty(total, dtype=np.int64)
    start = 0
    for p in parts:
        out[start : start + p.size] = p
        start += p.size
    return out


@njit(cache=True)
def product_modes(groups, codes, samples, dims, unit: np.ndarray, frame: np.ndarray, n: int,
                  k: int):
    """Cartesian product of the components' modes, in the flat C order of `partial.
    product_modes` and then sorted by code; the sample of a combined mode solves every
    component's rows at once: x = pinv(A) [A_1 x_1; ...; A_C x_C], with pinv(A) =
    F ((A F)^T A F)^{-1} (A F)^T for the orthonormal frame F of the row space."""
    if len(codes) == 1:
        return codes[0], samples[0], dims[0]
    d, parts = unit.shape[1], len(codes)
    blocks = [component_rows(g, n, k) for g in groups]
    af = unit[_join(blocks)] @ frame
    pinv = frame @ solve(af.T @ af, af.T.copy())
    lifted = [np.zeros((0, 0)) for _ in range(0)]
    start, total = 0, 1
    for c in range(parts):
        size = blocks[c].size
        lift = unit[blocks[c]].T @ pinv[:, start : start + size].T.copy()
        lifted.append(samples[c] @ lift)
        start += size
        total *= codes[c].shape[0]
    code = np.empty((total, n, k + 1), dtype=np.int8)
    x = np.zeros((total, d))
    dm = np.zeros(total, dtype=np.int64)
    index = np.empty(parts, dtype=np.int64)
    for t in range(total):
        rem = t
        for c in range(parts - 1, -1, -1):
            index[c] = rem % codes[c].shape[0]
            rem //= codes[c].shape[0]
        width = 0
        for c in range(parts):
            nc = groups[c].size
            code[t, width : width + nc] = codes[c][index[c]]
            x[t] += lifted[c][index[c]]
            dm[t] += dims[c][index[c]]
            width += nc
    contacts = _join(groups)
    if (contacts == np.arange(n)).all():
        return code, x, dm
    code = code[:, np.argsort(contacts)].copy()
    order = lex_order(sort_keys(code.reshape(total, -1)), np.zeros(total, dtype=np.int64))
    return code[order], x[order], dm[order]


@njit(cache=True)
def partial_modes(normal: np.ndarray, tangent: np.ndarray, homog: bool, n_out: int,
                  tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(separating (M, n_out), tangent signs (M, n_out, k), samples (M, d'), dims) of all modes
    of the rows (normals (n, d), tangents (n, k, d), n >= 1), in lattice order, as
    `enumerate_modes(method="partial")` returns them. ``homog``: the rows are lifted (section
    4.7; the last contact is the t row): samples are divided by t and dims lose one."""
    n, k, d = tangent.shape
    m = n * (k + 1)
    rows = np.concatenate((normal, tangent.reshape(n * k, d)))
    contact_of = np.empty(m, dtype=np.int64)
    contact_of[:n] = np.arange(n)
    for i in range(n * k):
        contact_of[n + i] = i // k
    unit, zero, basis, frame, support = row_span(rows, np.arange(m) < n, tol)
    labels = components(support, contact_of, n)
    groups, codes, samples, dims = _all_components(unit, zero, basis, frame, labels,
                                                   contact_of, n, k, homog, tol)
    code, x, dm = product_modes(groups, codes, samples, dims, unit, frame, n, k)
    dm = dm + (d - basis.size - (1 if homog else 0))
    sep = code[:, :n_out, 0] > 0
    tan = code[:, :n_out, 1:].copy()
    if homog:
        x = x[:, :-1] / x[:, -1:]
    return sep, tan, x, dm
