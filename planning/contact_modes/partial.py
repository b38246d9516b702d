"""All contact modes by the partial hyperplane arrangement (thesis section 4.6.2).

The row space of all normal and tangent rows is computed once (`row_span`): its basis (normals
first), an orthonormal frame and the fundamental circuits that split the contacts into matroid
components (a direct sum, section 4.3.3). Each component gets one partial arrangement: all its
normals are one-sided hyperplanes and each tangent row cuts only where its contact touches, so
every face is a piece of one mode; the pieces are merged by their sign code. The modes of the
scene are the Cartesian product of the components' modes.

A mode is coded per contact as ``[separating, tangent signs...]`` (int8, shape (n, k + 1));
sorting packed codes lexicographically gives the lattice order.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from planning.geometry.arrangement import build_arrangement
from planning.geometry.linalg import DEFAULT_TOL, normalize_rows, pivoted_qr
from planning.geometry.matroid import RowSpan, group_components, row_span
from planning.geometry.signs import key_weights, sign_keys


@dataclass(frozen=True)
class RawModes:
    """Modes as sign codes ``code`` (M, n, k + 1), velocities ``samples`` (M, d), face ``dims``
    (M,) within the row space, sorted by code."""

    code: np.ndarray
    samples: np.ndarray
    dims: np.ndarray


def _component_rows(contacts: np.ndarray, n: int, k: int) -> np.ndarray:
    """Row indices (normals first, then tangents contact by contact) of some contacts."""
    return np.concatenate([contacts, n + (contacts[:, None] * k + np.arange(k)).ravel()])


_DIM_SLOTS = 128.0
"""Face dimensions are below this (the row space of the enumeration is far smaller)."""
_EXACT_KEY = 2.0**53 / _DIM_SLOTS / 2
"""Largest |key| for which key * _DIM_SLOTS - dim is still an exact float64 integer."""


def merge_pieces(keys: np.ndarray, dims: np.ndarray) -> np.ndarray:
    """Indices of one piece per distinct key row, sorted by key, the highest-dimensional piece
    of each (its sample lies in the relative interior of the whole mode)."""
    if keys.shape[0] and keys.shape[1] == 1:
        key = keys[:, 0]
        if abs(key).max() < _EXACT_KEY and dims.max() < _DIM_SLOTS:
            # One exact float key: the code, then the dimension (higher first) to break ties.
            order = (key * _DIM_SLOTS - dims).argsort(kind="stable")
            ks = key[order]
            first = np.empty(ks.shape[0], dtype=bool)
            first[0] = True
            np.not_equal(ks[1:], ks[:-1], out=first[1:])
            return order[first]
    order = np.lexsort((-dims, *keys.T[::-1]))
    ks = keys[order]
    first = np.ones(order.shape[0], dtype=bool)
    first[1:] = (ks[1:] != ks[:-1]).any(axis=1)
    return order[first]


@functools.lru_cache(maxsize=256)
def _code_columns(nc: int, k: int) -> np.ndarray:
    """Columns of the sign matrix [normals, tangents contact by contact] in code order
    [normal_i, tangents_i]_i (an input-independent table for each size)."""
    cols = np.concatenate([np.arange(nc)[:, None], nc + np.arange(nc * k).reshape(nc, k)], axis=1)
    cols = cols.ravel()
    cols.setflags(write=False)
    return cols


def _local_rows(span: RowSpan, contacts: np.ndarray, n: int, k: int):
    """A component's rows: (all its row indices, the nonzero ones, their scope positions (the
    position of the row's contact normal among the nonzero rows, -1 for normals and for tangents
    whose normal is zero), the positions of its basis rows)."""
    m = span.unit.shape[0]
    normal_of = np.concatenate([np.full(n, -1), np.arange(n).repeat(k)])
    if contacts.shape[0] == n and not span.zero.any():
        return np.arange(m), np.arange(m), normal_of, span.basis
    idx = _component_rows(contacts, n, k)
    nz = idx[~span.zero[idx]]
    where = np.full(m + 1, -1)  # where[-1] = -1 keeps the scope of normal rows
    where[nz] = np.arange(nz.size)
    inside = where[span.basis] >= 0
    return idx, nz, where[normal_of[nz]], where[span.basis[inside]]


def component_modes(
    span: RowSpan, contacts: np.ndarray, n: int, k: int, homog: bool, frame: np.ndarray,
    tol: float = DEFAULT_TOL,
) -> RawModes:
    """Modes of one matroid component (its ``contacts``) from one partial arrangement.

    ``frame`` (d, r_c) is an orthonormal basis of the component's row space; ``homog``: the
    component holds the lifting row (the last contact), whose faces must have t > 0.
    """
    d, nc = span.unit.shape[1], contacts.shape[0]
    idx, nz, scope, basis = _local_rows(span, contacts, n, k)
    if basis.size == 0:
        return RawModes(np.zeros((1, nc, k + 1), np.int8), np.zeros((1, d)), np.zeros(1, np.int64))
    reduced, _ = normalize_rows(span.unit[nz] @ frame, tol)
    arr = build_arrangement(reduced, nz < n, tol, scope, basis)
    signs = arr.signs
    if nz.size < idx.size:
        signs = np.zeros((arr.signs.shape[0], idx.size), dtype=np.int8)
        signs[:, ~span.zero[idx]] = arr.signs
    # Normal signs are 0 or + (one-sided rows), so the code of contact i is its normal's sign
    # then its tangents' signs, zeroed when it separates.
    code = signs[:, _code_columns(nc, k)].reshape(signs.shape[0], nc, k + 1)
    code[:, :, 1:] *= code[:, :, :1] == 0
    keys, dims = code.reshape(code.shape[0], -1) @ key_weights(nc * (k + 1)), arr.dims
    if homog:
        lifted = (code[:, -1, 0] > 0).nonzero()[0]
        pick = lifted[merge_pieces(keys[lifted], dims[lifted])]
    else:
        pick = merge_pieces(keys, dims)
    code = code[pick]
    samples = (arr.incidence[pick] @ arr.rays) @ frame.T
    return RawModes(code, samples, dims[pick])


def product_modes(
    parts: list[RawModes], groups: list[np.ndarray], span: RowSpan, n: int, k: int
) -> RawModes:
    """Cartesian product of the components' modes, sorted by code. The sample of a combined
    mode solves every component's rows at once: x = pinv(A) [A_1 x_1; ...; A_C x_C]."""
    if len(parts) == 1:
        return parts[0]
    d = span.unit.shape[1]
    blocks = [_component_rows(g, n, k) for g in groups]
    pinv = np.linalg.pinv(span.unit[np.concatenate(blocks)])
    start, total, width = 0, 1, 0
    code = np.zeros((1, 0, k + 1), dtype=np.int8)
    samples, dims = np.zeros((1, d)), np.zeros(1, dtype=np.int64)
    for part, rows in zip(parts, blocks, strict=True):
        # Grow the flat (C-order) product one component at a time: one pass over each size.
        size, nc = part.code.shape[0], part.code.shape[1]
        grown = np.empty((total, size, width + nc, k + 1), dtype=np.int8)
        grown[:, :, :width] = code[:, None]
        grown[:, :, width:] = part.code[None]
        total, width = total * size, width + nc
        code = grown.reshape(total, width, k + 1)
        lift = span.unit[rows].T @ pinv[:, start : start + rows.size].T
        samples = (samples[:, None, :] + (part.samples @ lift)[None, :, :]).reshape(-1, d)
        dims = (dims[:, None] + part.dims[None, :]).ravel()
        start += rows.size
    contacts = np.concatenate(groups)
    if np.array_equal(contacts, np.arange(n)):
        return RawModes(code, samples, dims)
    code = code[:, np.argsort(contacts)]  # contacts back in their order, then codes sorted
    order = np.lexsort(sign_keys(code).T[::-1])
    return RawModes(code[order], samples[order], dims[order])


def partial_modes(
    normal: np.ndarray, tangent: np.ndarray, homog: bool, tol: float = DEFAULT_TOL
) -> tuple[RawModes, int]:
    """All modes of the rows (normals (n, d), tangents (n, k, d)) and the rank of the rows.

    ``homog``: the last contact is the lifting row of section 4.7 (kept separating).
    """
    n, k, d = tangent.shape
    rows = np.concatenate([normal, tangent.reshape(-1, d)])
    if n == 0:
        return RawModes(np.zeros((1, 0, k + 1), np.int8), np.zeros((1, d)),
                        np.zeros(1, np.int64)), 0
    span = row_span(rows, np.arange(rows.shape[0]) < n, tol)
    contact_of = np.concatenate([np.arange(n), np.arange(n).repeat(k)])
    labels = group_components(span, contact_of, n)
    groups = [(labels == c).nonzero()[0] for c in range(int(labels.max()) + 1)]
    parts = []
    for g in groups:
        if len(groups) == 1:
            frame = span.frame
        else:
            inside = np.isin(contact_of[span.basis], g)
            frame = pivoted_qr(span.unit[span.basis[inside]].T, 0.0)[1]
        parts.append(component_modes(span, g, n, k, homog and g[-1] == n - 1, frame, tol))
    return product_modes(parts, groups, span, n, k), span.rank
