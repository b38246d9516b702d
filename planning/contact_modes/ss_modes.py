"""Sliding/sticking modes of one contacting/separating mode (thesis section 4.6).

Given the cs-mode, x lives in the null space of the contacting normals N_c; the modes are the
faces of the arrangement of the contacting tangent rows T_c inside the relative interior of the
cs face, where the separating normals N_s are > 0 (Theorem 4.2, eq. 4.22).
"""

from __future__ import annotations

import numpy as np

from planning.geometry.arrangement import build_arrangement
from planning.geometry.linalg import DEFAULT_TOL, null_space
from planning.geometry.matroid import preprocess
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
    return full.reshape(full.shape[0], int(contacting.sum()), k), samples, dims
