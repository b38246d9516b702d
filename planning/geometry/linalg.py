"""Linear-algebra helpers of thesis section 4.5.1: null-space and row-space projection, rank.

All tolerances are absolute on unit-normalised rows (the thesis' epsilon in Algorithm 6).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

DEFAULT_TOL = 1e-9


def as_matrix(a: np.ndarray, name: str, columns: int | None = None) -> np.ndarray:
    """Return ``a`` as a finite float 2-D array, raising ValueError naming ``name`` otherwise."""
    m = np.asarray(a, dtype=float)
    if m.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array, got shape {m.shape}")
    if columns is not None and m.shape[1] != columns:
        raise ValueError(f"{name} must have {columns} columns, got shape {m.shape}")
    if not np.isfinite(m).all():
        raise ValueError(f"{name} contains NaN or infinite entries")
    return m


def normalize_rows(a: np.ndarray, tol: float = DEFAULT_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Scale each row to unit length (matroid operation E2); rows shorter than ``tol`` become 0.

    Returns the scaled rows and a boolean mask of the rows that were zero.
    """
    norms = np.sqrt(np.einsum("ij,ij->i", a, a))
    zero = norms <= tol
    if zero.any():
        norms[zero] = np.inf  # a / inf = 0
    return a / norms[:, None], zero


def _svd_rank(s: np.ndarray, tol: float) -> int:
    if s.size == 0:
        return 0
    return int(np.count_nonzero(s > tol * max(1.0, float(s[0]))))


def rank(a: np.ndarray, tol: float = DEFAULT_TOL) -> int:
    """Numerical rank of ``a`` (singular values above ``tol`` times max(1, sigma_max))."""
    if a.size == 0:
        return 0
    return _svd_rank(np.linalg.svd(a, compute_uv=False), tol)


def null_space(a: np.ndarray, dim: int | None = None, tol: float = DEFAULT_TOL) -> np.ndarray:
    """Orthonormal basis (columns) of the null space of ``a`` (``NULL(A_c)`` in section 4.5.1).

    ``dim`` is the ambient dimension, needed when ``a`` has no rows.
    """
    d = a.shape[1] if dim is None else dim
    if a.shape[0] == 0:
        return np.eye(d)
    _, s, vt = np.linalg.svd(a, full_matrices=True)
    return vt[_svd_rank(s, tol):].T.copy()


def row_space(a: np.ndarray, dim: int | None = None, tol: float = DEFAULT_TOL) -> np.ndarray:
    """Orthonormal basis (columns) of the row space of ``a`` (the ``Row-Space`` of Algorithm 6)."""
    d = a.shape[1] if dim is None else dim
    if a.shape[0] == 0:
        return np.zeros((d, 0))
    _, s, vt = np.linalg.svd(a, full_matrices=False)
    return vt[:_svd_rank(s, tol)].T.copy()


def project_to_null_space(
    rows: np.ndarray, constraints: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray]:
    """Express ``rows`` on the null space of ``constraints``: returns (rows @ K, K).

    This is ``Project-To-NullSpace`` of Algorithm 4 and step 2 of Algorithm 6: a velocity
    x = K z keeps every constraint row at zero, and ``rows @ K`` acts on z.
    """
    k = null_space(constraints, rows.shape[1], tol)
    return rows @ k, k


def affine_hull_coordinates(
    points: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coordinates of ``points`` (rows) in their affine hull (``Project-To-Affine-Subspace``).

    Returns (coords, origin, basis) with points ~= origin + coords @ basis.T, where basis has
    orthonormal columns spanning aff(points) - origin.
    """
    origin = points.mean(axis=0)
    basis = row_space(points - origin, points.shape[1], tol)
    return (points - origin) @ basis, origin, basis


def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with a x = b for a square ``a`` (LAPACK dgesv called directly: a few microseconds on
    the small systems of the mode enumeration, where np.linalg.solve's wrapper costs ~10)."""
    lu, piv, x, info = scipy.linalg.lapack.dgesv(a, b)
    if info != 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return x


def inverse(a: np.ndarray) -> np.ndarray:
    """The inverse of a square matrix by `solve` (raises LinAlgError when singular)."""
    return solve(a, np.eye(a.shape[0]))


def pivoted_qr(a: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Rank-revealing QR of the columns of ``a`` (d x m) by LAPACK dgeqp3 (column pivoting).

    Returns (pivot, q): the indices of rank(a) independent columns, greedily taking the one
    farthest from the span of those before (|R_jj| > ``tol``, absolute), and an orthonormal
    basis q (d x rank) of their span.
    """
    d, m = a.shape
    if m == 0 or d == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((d, 0))
    qr, jpvt, tau, _, _ = scipy.linalg.lapack.dgeqp3(a)
    kk = min(d, m)
    rk = int(np.count_nonzero(np.abs(qr.diagonal()[:kk]) > tol))
    if rk == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((d, 0))
    q, _, _ = scipy.linalg.lapack.dorgqr(qr[:, :rk], tau[:rk])
    return jpvt[:rk].astype(np.int64) - 1, q
