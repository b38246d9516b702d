"""Matroid preprocessing of hyperplanes (thesis section 4.7, Algorithm 7) and direct sums.

Operations E1-E6 keep the vector matroid, hence the sign vectors of the arrangement: rank
reduction onto the row space, removal of zero rows, normalisation and removal of parallel rows.
``matroid_components`` splits the rows into connected components (a direct sum): the sign vectors
of a direct sum are the products of the components' sign vectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.geometry.linalg import (
    DEFAULT_TOL,
    as_matrix,
    normalize_rows,
    pivoted_qr,
    row_space,
    solve,
)


@dataclass(frozen=True)
class Preprocessed:
    """Result of `preprocess`: ``rows @ basis`` reduced to the unique unit rows ``reduced``.

    Input row i equals ``orientation[i] * reduced[representative[i]]`` up to a positive factor
    (after projection on ``basis``), or is zero when ``representative[i] == -1``.
    """

    reduced: np.ndarray
    representative: np.ndarray
    orientation: np.ndarray
    basis: np.ndarray

    def expand_signs(self, signs: np.ndarray) -> np.ndarray:
        """Map sign columns of ``reduced`` back to the input rows (zero rows get sign 0)."""
        out = np.zeros((signs.shape[0], self.representative.shape[0]), dtype=np.int8)
        ok = self.representative >= 0
        out[:, ok] = signs[:, self.representative[ok]] * self.orientation[ok]
        return out


def parallel_classes(unit: np.ndarray, tol: float = DEFAULT_TOL) -> tuple[np.ndarray, np.ndarray]:
    """For unit rows, the first row parallel (or anti-parallel) to each row and the orientation."""
    gram = unit @ unit.T
    par = np.abs(gram) >= 1.0 - tol
    first = np.argmax(par, axis=1)
    orient = np.sign(gram[np.arange(unit.shape[0]), first]).astype(np.int8)
    return first, orient


def preprocess(rows: np.ndarray, tol: float = DEFAULT_TOL) -> Preprocessed:
    """Algorithm 7: project on the row space, drop zero rows, normalise, drop parallel rows."""
    a = as_matrix(rows, "rows")
    basis = row_space(a, a.shape[1], tol)
    unit, zero = normalize_rows(a @ basis, tol)
    n = a.shape[0]
    rep = np.full(n, -1, dtype=np.int64)
    orient = np.zeros(n, dtype=np.int8)
    nz = np.flatnonzero(~zero)
    if nz.size:
        first, o = parallel_classes(unit[nz], tol)
        uniq, inverse = np.unique(first, return_inverse=True)
        rep[nz] = inverse
        orient[nz] = o
        return Preprocessed(unit[nz][uniq], rep, orient, basis)
    return Preprocessed(np.zeros((0, basis.shape[1])), rep, orient, basis)


@dataclass(frozen=True)
class RowSpan:
    """Row-space data of a set of rows, computed once (section 4.7, rank reduction).

    ``unit``: the rows scaled to unit length (zero rows stay 0, ``zero`` marks them);
    ``basis``: indices of rank-many independent rows, preferred rows first; ``frame``: (d, r)
    orthonormal basis of the row space; ``support``: (r, m) bool, ``support[b, i]`` when basis
    row ``basis[b]`` is in the fundamental circuit of row i (the basis rows' own columns are the
    identity). Two rows are in one matroid component iff a chain of circuits joins them.
    """

    unit: np.ndarray
    zero: np.ndarray
    basis: np.ndarray
    frame: np.ndarray
    support: np.ndarray

    @property
    def rank(self) -> int:
        return int(self.basis.shape[0])


def row_span(
    rows: np.ndarray, preferred: np.ndarray | None = None, tol: float = DEFAULT_TOL
) -> RowSpan:
    """`RowSpan` of ``rows`` from two pivoted QRs: the ``preferred`` rows (bool mask), then the
    others projected off their span, so the basis takes as many preferred rows as possible.
    Independence is judged on unit rows with the absolute threshold ``1e3 * tol``."""
    a = as_matrix(rows, "rows")
    m, d = a.shape
    unit, zero = normalize_rows(a, tol)
    first = np.zeros(m, dtype=bool) if preferred is None else np.asarray(preferred, dtype=bool)
    idx1, idx2 = (first & ~zero).nonzero()[0], (~first & ~zero).nonzero()[0]
    piv1, q1 = pivoted_qr(unit[idx1].T, 1e3 * tol)
    rest = unit[idx2] - (unit[idx2] @ q1) @ q1.T
    piv2, q2 = pivoted_qr(rest.T, 1e3 * tol)
    basis = np.concatenate([idx1[piv1], idx2[piv2]])
    frame = np.concatenate([q1, q2], axis=1)
    coords = unit @ frame
    coef = solve(coords[basis].T, coords.T) if basis.size else np.zeros((0, m))
    return RowSpan(unit, zero, basis, frame, np.abs(coef) > 1e3 * tol)


def group_components(span: RowSpan, groups: np.ndarray, n_groups: int) -> np.ndarray:
    """Component label (0, 1, ... by first member) of each group of rows, where groups sharing
    a fundamental circuit are merged (rows of one contact stay together)."""
    member = np.zeros((span.unit.shape[0], n_groups))
    member[np.arange(groups.shape[0]), groups] = 1.0
    touch = (span.support @ member) > 0.5
    reach = ((touch.T.astype(np.float64) @ touch) > 0.5) | np.eye(n_groups, dtype=bool)
    if reach.all():
        return np.zeros(n_groups, dtype=np.int64)
    while True:
        nxt = (reach.astype(np.float64) @ reach) > 0.5
        if np.array_equal(nxt, reach):
            break
        reach = nxt
    root = np.argmax(reach, axis=1)  # the first group of each component
    return (np.cumsum(root == np.arange(n_groups)) - 1)[root]


def matroid_components(
    rows: np.ndarray, groups: np.ndarray | None = None, tol: float = DEFAULT_TOL
) -> np.ndarray:
    """Connected components of the vector matroid of ``rows``, merged so that rows with the same
    ``groups`` label stay together. Returns a component label per row (0, 1, ...).

    Uses the fundamental circuits of one basis (from QR with pivoting): two elements are in the
    same component iff they are joined by a chain of fundamental circuits. Zero rows are loops.
    """
    a = as_matrix(rows, "rows")
    n = a.shape[0]
    if groups is None:
        g = np.arange(n)
    else:
        g = np.unique(np.asarray(groups).reshape(-1), return_inverse=True)[1].ravel()
        if g.shape[0] != n:
            raise ValueError("groups must have one label per row")
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    labels = group_components(row_span(a, None, tol), g, int(g.max()) + 1)
    return labels[g]
