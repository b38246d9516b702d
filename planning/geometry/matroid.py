"""Matroid preprocessing of hyperplanes (thesis section 4.7, Algorithm 7) and direct sums.

Operations E1-E6 keep the vector matroid, hence the sign vectors of the arrangement: rank
reduction onto the row space, removal of zero rows, normalisation and removal of parallel rows.
``matroid_components`` splits the rows into connected components (a direct sum): the sign vectors
of a direct sum are the products of the components' sign vectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from planning.geometry.linalg import DEFAULT_TOL, as_matrix, normalize_rows, row_space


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
    unit, zero = normalize_rows(a, tol)
    src, dst = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)]
    nz = np.flatnonzero(~zero)
    if nz.size:
        _, r, piv = scipy.linalg.qr(unit[nz].T, mode="economic", pivoting=True)
        diag = np.abs(np.diag(r))
        rk = int(np.count_nonzero(diag > tol * 1e3 * max(1.0, float(diag[0]))))
        basis = piv[:rk]
        coef = np.linalg.lstsq(unit[nz][basis].T, unit[nz].T, rcond=None)[0]
        bi, ei = np.nonzero(np.abs(coef) > 1e3 * tol)
        src.append(nz[basis[bi]])
        dst.append(nz[ei])
    if groups is not None:
        g = np.asarray(groups).reshape(-1)
        if g.shape[0] != n:
            raise ValueError("groups must have one label per row")
        order = np.argsort(g, kind="stable")
        same = g[order[1:]] == g[order[:-1]]
        src.append(order[1:][same])
        dst.append(order[:-1][same])
    return _components(n, np.concatenate(src), np.concatenate(dst))


def _components(n: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Connected-component labels 0, 1, ... of an undirected graph (min-label propagation)."""
    label = np.arange(n)
    while True:
        new = label.copy()
        np.minimum.at(new, src, label[dst])
        np.minimum.at(new, dst, label[src])
        new = new[new]
        if np.array_equal(new, label):
            break
        label = new
    return np.unique(label, return_inverse=True)[1].ravel()
