"""Compiled (numba) versions of the small linear-algebra helpers of `linalg` (section 4.5.1).

The contact-mode kernels (`jit_cone`, `jit_arrangement`, `jit_partial`) run whole enumerations
in one compiled call; these are their building blocks. `pivoted_qr` follows LAPACK's dgeqp3
(unblocked dlaqp2: the first column of largest remaining norm, downdated norms recomputed on
cancellation), so the pivots are those of `linalg.pivoted_qr` except at ties within rounding.
Every function is compiled once and cached on disk (``cache=True``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_TOL3Z = float(np.sqrt(np.finfo(np.float64).eps))
"""dlaqp2's threshold for recomputing a downdated column norm."""


@njit(cache=True)
def normalize_rows(a: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows scaled to unit length; rows shorter than ``tol`` become 0 (and are marked)."""
    m, d = a.shape
    out = np.zeros((m, d))
    zero = np.zeros(m, dtype=np.bool_)
    for i in range(m):
        s = 0.0
        for j in range(d):
            s += a[i, j] * a[i, j]
        norm = np.sqrt(s)
        if norm <= tol:
            zero[i] = True
        else:
            for j in range(d):
                out[i, j] = a[i, j] / norm
    return out, zero


@njit(cache=True)
def _column_norm(a: np.ndarray, j: int, start: int) -> float:
    s = 0.0
    for i in range(start, a.shape[0]):
        s += a[i, j] * a[i, j]
    return np.sqrt(s)


@njit(cache=True)
def _reflect(a: np.ndarray, i: int) -> float:
    """dlarfg on column i below row i: overwrite it with beta and the reflector's tail v
    (v_0 = 1 implicit); returns tau (0: no reflection)."""
    xnorm = _column_norm(a, i, i + 1)
    if xnorm == 0.0:
        return 0.0
    alpha = a[i, i]
    beta = -np.copysign(np.hypot(alpha, xnorm), alpha)
    scale = 1.0 / (alpha - beta)
    for r in range(i + 1, a.shape[0]):
        a[r, i] *= scale
    a[i, i] = beta
    return (beta - alpha) / beta


@njit(cache=True)
def _apply_left(a: np.ndarray, v: np.ndarray, tau: float, i: int, first: int,
                last: int) -> None:
    """a[i:, first:last] -= tau v (v^T a[i:, first:last]), v = column i of ``v`` below row i
    with v_i = 1."""
    d = a.shape[0]
    for j in range(first, last):
        s = a[i, j]
        for r in range(i + 1, d):
            s += v[r, i] * a[r, j]
        s *= tau
        a[i, j] -= s
        for r in range(i + 1, d):
            a[r, j] -= s * v[r, i]


@njit(cache=True)
def pivoted_qr(a: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Rank-revealing QR of the columns of ``a`` (d x m), as `linalg.pivoted_qr`: the indices of
    rank(a) independent columns (|R_jj| > ``tol``) and an orthonormal basis (d x rank) of
    their span."""
    d, m = a.shape
    kk = min(d, m)
    if kk == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((d, 0))
    w = a.copy()
    jpvt = np.arange(m)
    vn1 = np.empty(m)
    for j in range(m):
        vn1[j] = _column_norm(w, j, 0)
    vn2 = vn1.copy()
    tau = np.zeros(kk)
    for i in range(kk):
        pvt = i
        for j in range(i + 1, m):
            if vn1[j] > vn1[pvt]:
                pvt = j
        if pvt != i:
            for r in range(d):
                w[r, i], w[r, pvt] = w[r, pvt], w[r, i]
            jpvt[i], jpvt[pvt] = jpvt[pvt], jpvt[i]
            vn1[pvt], vn2[pvt] = vn1[i], vn2[i]
        tau[i] = _reflect(w, i) if i < d - 1 else 0.0
        if i < m - 1 and tau[i] != 0.0:
            _apply_left(w, w, tau[i], i, i + 1, m)
        for j in range(i + 1, m):
            if vn1[j] != 0.0:
                temp = max(1.0 - (abs(w[i, j]) / vn1[j]) ** 2, 0.0)
                if temp * (vn1[j] / vn2[j]) ** 2 <= _TOL3Z:
                    vn1[j] = _column_norm(w, j, i + 1) if i < d - 1 else 0.0
                    vn2[j] = vn1[j]
                else:
                    vn1[j] *= np.sqrt(temp)
    rk = 0
    for i in range(kk):
        if abs(w[i, i]) > tol:
            rk += 1
    q = np.zeros((d, rk))
    for j in range(rk):
        q[j, j] = 1.0
    for i in range(rk - 1, -1, -1):  # Q = H_0 ... H_{rk-1} [I; 0] (dorg2r)
        if tau[i] != 0.0:
            _apply_left(q, w, tau[i], i, i, rk)
    return jpvt[:rk].copy(), q


@njit(cache=True)
def solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with a x = b (a square, b (n, k)) by LU with partial pivoting, as LAPACK's dgesv
    (`linalg.solve`): the first row of largest |pivot| in each column. Raises LinAlgError when
    a pivot is exactly 0."""
    n = a.shape[0]
    lu = a.copy()
    x = b.copy()
    for j in range(n):
        p = j
        for i in range(j + 1, n):
            if abs(lu[i, j]) > abs(lu[p, j]):
                p = i
        if lu[p, j] == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        if p != j:
            for c in range(n):
                lu[j, c], lu[p, c] = lu[p, c], lu[j, c]
            for c in range(x.shape[1]):
                x[j, c], x[p, c] = x[p, c], x[j, c]
        for i in range(j + 1, n):
            f = lu[i, j] / lu[j, j]
            lu[i, j] = f
            for c in range(j + 1, n):
                lu[i, c] -= f * lu[j, c]
            for c in range(x.shape[1]):
                x[i, c] -= f * x[j, c]
    for j in range(n - 1, -1, -1):
        for c in range(x.shape[1]):
            s = x[j, c]
            for t in range(j + 1, n):
                s -= lu[j, t] * x[t, c]
            x[j, c] = s / lu[j, j]
    return x


@njit(cache=True)
def inverse(a: np.ndarray) -> np.ndarray:
    """The inverse of a square matrix by `solve` (raises LinAlgError when singular)."""
    return solve(a, np.eye(a.shape[0]))


@njit(cache=True)
def matmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b by loops (small matrices: no BLAS call, little code to compile)."""
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for t in range(a.shape[1]):
            x = a[i, t]
            for j in range(b.shape[1]):
                out[i, j] += x * b[t, j]
    return out


@njit(cache=True)
def matmul_bt(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a @ b.T by loops."""
    out = np.zeros((a.shape[0], b.shape[0]))
    for i in range(a.shape[0]):
        for j in range(b.shape[0]):
            s = 0.0
            for t in range(a.shape[1]):
                s += a[i, t] * b[j, t]
            out[i, j] = s
    return out


@njit(cache=True)
def matvec(a: np.ndarray, v: np.ndarray) -> np.ndarray:
    """a @ v by loops."""
    out = np.zeros(a.shape[0])
    for i in range(a.shape[0]):
        s = 0.0
        for t in range(a.shape[1]):
            s += a[i, t] * v[t]
        out[i] = s
    return out
