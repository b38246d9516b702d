"""Brute-force contact-mode enumeration: one LP per (partial) sign vector. For tests only.

Independent of the geometry package: a sign vector is feasible when some velocity x with
|x|_inf <= bound has N_i x = -phi_i t for contacting, N_i x + phi_i t >= margin for separating
contacts, t >= margin, and the requested tangent signs with the same margin (homogeneous scaling
makes any margin equivalent; the bound makes rows closer than margin/bound indistinguishable).
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import linprog

from planning.contact_modes.enumerate import CsModes, lift
from planning.contact_modes.lattice import ModeLattice
from planning.contact_modes.rows import ContactRows


def _unit(a: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(a, axis=-1, keepdims=True)
    return np.where(norm > 1e-12, a / np.where(norm > 1e-12, norm, 1.0), 0.0)


def _feasible(zero, pos, neg, d, bound):
    """A point with zero @ x = 0, pos @ x >= 1, neg @ x <= -1, |x| <= bound, or None."""
    a_ub = np.vstack([-pos, neg]) if len(pos) + len(neg) else None
    b_ub = -np.ones(len(pos) + len(neg)) if a_ub is not None else None
    a_eq = zero if len(zero) else None
    b_eq = np.zeros(len(zero)) if len(zero) else None
    res = linprog(np.zeros(d), A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq,
                  bounds=[(-bound, bound)] * d, method="highs")
    return res.x if res.status == 0 else None


def _lifted_unit(rows: ContactRows):
    normal, tangent, lifted = lift(rows)
    return _unit(normal), _unit(tangent), lifted


def brute_force_cs_modes(rows: ContactRows, bound: float = 1e6) -> CsModes:
    """All contacting/separating patterns by one LP each (2^n LPs)."""
    normal, _, lifted = _lifted_unit(rows)
    n, d = rows.n_contacts, normal.shape[1]
    extra = normal[n:]
    seps, xs, dims = [], [], []
    for pattern in itertools.product((False, True), repeat=n):
        sep = np.array(pattern, dtype=bool)
        x = _feasible(normal[:n][~sep], np.vstack([normal[:n][sep], extra]), np.zeros((0, d)),
                      d, bound)
        if x is not None:
            seps.append(sep)
            xs.append(x[:-1] / x[-1] if lifted else x)
            dims.append(d - np.linalg.matrix_rank(normal[:n][~sep]) - lifted
                        if (~sep).any() else d - lifted)
    return CsModes(np.array(seps).reshape(-1, n), np.array(xs), np.array(dims))


def brute_force_modes(rows: ContactRows, bound: float = 1e6) -> ModeLattice:
    """All contact modes: cs patterns by LP, then a depth-first search over the tangent signs
    of the contacting contacts, one LP per feasible partial sign vector."""
    normal, tangent, lifted = _lifted_unit(rows)
    n, k, d = rows.n_contacts, tangent.shape[1], normal.shape[1]
    cs = brute_force_cs_modes(rows, bound)
    out_sep, out_tan, out_x, out_dim = [], [], [], []
    for sep in cs.separating:
        zero0 = normal[:n][~sep]
        pos0 = np.vstack([normal[:n][sep], normal[n:]])
        trows = tangent[:n][~sep].reshape(-1, d)
        for signs, x in _dfs(zero0, pos0, trows, d, bound):
            tan = np.zeros((n, k), dtype=np.int8)
            tan[~sep] = np.array(signs, dtype=np.int8).reshape(int(np.sum(~sep)), k)
            zrows = np.vstack([zero0, trows[np.array(signs, dtype=int) == 0]])
            rk = np.linalg.matrix_rank(zrows) if len(zrows) else 0
            out_sep.append(sep)
            out_tan.append(tan)
            out_x.append(x[:-1] / x[-1] if lifted else x)
            out_dim.append(d - rk - lifted)
    count = len(out_sep)  # explicit sizes: k may be 0 (no tangent planes)
    return ModeLattice(np.array(out_sep).reshape(count, n), np.array(out_tan).reshape(count, n, k),
                       np.array(out_x).reshape(-1, d - lifted), np.array(out_dim))


def _dfs(zero, pos, trows, d, bound):
    """Yield (signs, x) for every feasible sign vector of ``trows`` given the fixed rows."""
    x0 = _feasible(zero, pos, np.zeros((0, d)), d, bound)
    stack = [((), x0)]
    while stack:
        signs, x = stack.pop()
        j = len(signs)
        if j == len(trows):
            yield signs, x
            continue
        for s in (1, 0, -1):
            new = signs + (s,)
            v = trows[j] @ x
            if (s == 1 and v >= 1) or (s == -1 and v <= -1) or (s == 0 and abs(v) < 1e-9):
                stack.append((new, x))
                continue
            arr = np.array(new)
            z = np.vstack([zero, trows[: j + 1][arr == 0]])
            p = np.vstack([pos, trows[: j + 1][arr == 1]])
            ng = trows[: j + 1][arr == -1]
            xn = _feasible(z, p, ng, d, bound)
            if xn is not None:
                stack.append((new, xn))
