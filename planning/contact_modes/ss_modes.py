"""Sliding/sticking modes of one contacting/separating mode (thesis section 4.6).

Given the cs-mode, x lives in the null space of the contacting normals N_c; the modes are the
faces of the arrangement of the contacting tangent rows T_c inside the relative interior of the
cs face, where the separating normals N_s are > 0 (Theorem 4.2, eq. 4.22).
"""

from __future__ import annotations

import numpy as np

from planning.geometry.arrangement import build_arrangement
from planning.geometry.linalg import DEFAULT_TOL, normalize_rows, null_space, row_space
from planning.geometry.matroid import preprocess
from planning.geometry.signs import unique_rows
from planning.geometry.zonotope import zonotope_faces


def ss_modes(
    normal: np.ndarray,
    tangent: np.ndarray,
    contacting: np.ndarray,
    method: str = "partial",
    tol: float = DEFAULT_TOL,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tangent sign vectors of the contacting contacts for one cs-mode (Algorithms 5 and 6).

    ``normal`` (n, D) and ``tangent`` (n, k, D) rows, ``contacting`` (n,) bool of the cs-mode.
    Returns (signs (M, n_c, k) int8, samples (M, D), dims (M,)): one entry per mode, a velocity
    realising it, and the dimension of the mode's set of velocities.
    """
    n, k, d = tangent.shape
    nc_rows = normal[contacting]
    ns_rows = normal[~contacting]
    tc_rows = tangent[contacting].reshape(-1, d)
    kernel = null_space(nc_rows, d, tol)
    rows = np.vstack([ns_rows, tc_rows]) @ kernel
    pre = preprocess(rows, tol)
    n_s = ns_rows.shape[0]
    one_sided = np.zeros(pre.reduced.shape[0], dtype=bool)
    one_sided[pre.representative[:n_s][pre.representative[:n_s] >= 0]] = True
    dm = pre.basis.shape[1]
    if dm == 0:
        signs = np.zeros((1, pre.reduced.shape[0]), dtype=np.int8)
        points, fdims = np.zeros((1, 0)), np.zeros(1, dtype=np.int64)
    elif method == "partial":
        arr = build_arrangement(pre.reduced, one_sided, tol)
        signs, points, fdims = arr.signs, arr.interior_points(), arr.dims
    elif method == "zonotope":
        signs, points, fdims = zonotope_faces(pre.reduced, tol)
    else:
        raise ValueError(f"method must be 'partial' or 'zonotope', got {method!r}")
    valid = np.all(signs[:, one_sided] > 0, axis=1)
    full = pre.expand_signs(signs[valid])[:, n_s:]
    samples = points[valid] @ (kernel @ pre.basis).T
    dims = fdims[valid] + kernel.shape[1] - dm
    return full.reshape(-1, int(contacting.sum()), k), samples, dims


def all_modes_partial(
    normal: np.ndarray, tangent: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every mode at once from one partial arrangement over the cone {N x >= 0} (section 4.6.2).

    Instead of one arrangement per cs-mode, all normals are inserted as one-sided hyperplanes and
    each tangent row T_ij cuts only the faces where contact i touches (N_i x = 0), so every face
    of the final structure is a piece of one mode. Returns (separating (F, n), tangent signs
    (F, n, k), samples (F, D), dims (F,), mode id (F,)): pieces of the same mode share an id.
    """
    n, k, d = tangent.shape
    rows = np.vstack([normal, tangent.reshape(-1, d)])
    unit, zero = normalize_rows(rows, tol)
    nz = np.flatnonzero(~zero)
    basis = row_space(unit[nz], d, tol)
    if nz.size == 0 or basis.shape[1] == 0:
        sep = np.zeros((1, n), dtype=bool)
        z = np.zeros(1, np.int64)
        return sep, np.zeros((1, n, k), np.int8), np.zeros((1, d)), z, z
    reduced, _ = normalize_rows(unit[nz] @ basis, tol)
    position = np.full(rows.shape[0], -1)
    position[nz] = np.arange(nz.size)
    contact_of = np.concatenate([np.arange(n), np.repeat(np.arange(n), k)])
    scope = np.where(np.arange(rows.shape[0]) < n, -1, position[contact_of])[nz]
    arr = build_arrangement(reduced, nz < n, tol, scope)
    signs = np.zeros((arr.signs.shape[0], rows.shape[0]), dtype=np.int8)
    signs[:, nz] = arr.signs
    sep = signs[:, :n] > 0
    tan = signs[:, n:].reshape(-1, n, k) * (~sep)[:, :, None]
    code = np.concatenate([sep[:, :, None].astype(np.int8), tan], axis=2).reshape(len(sep), -1)
    _, mode_id = unique_rows(code)
    samples = arr.interior_points() @ basis.T
    return sep, tan.astype(np.int8), samples, arr.dims + d - basis.shape[1], mode_id.ravel()


def merge_pieces(sep, tan, samples, dims, mode_id, keep: np.ndarray):
    """One entry per mode among the kept pieces: the highest-dimensional piece represents it."""
    idx = np.flatnonzero(keep)
    idx = idx[np.argsort(-dims[idx], kind="stable")]
    _, first = np.unique(np.asarray(mode_id)[idx], return_index=True)
    pick = idx[first]
    return sep[pick], tan[pick], samples[pick], dims[pick]
