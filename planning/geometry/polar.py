"""Polar duality of thesis eqs. 4.8-4.12 and the polar cross-section of a cone (Algorithm 4)."""

from __future__ import annotations

import numpy as np

from planning.geometry.linalg import DEFAULT_TOL, as_matrix, null_space


def polar_dual(a: np.ndarray, z: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Vertices of the polar of H(A, z) = {x : A x <= z} about the interior point r (eq. 4.10).

    Translating the origin to r gives H(A, z - A r); scaling each row to right-hand side 1 gives
    H(A_int, 1), whose polar is V(A_int^T): the returned rows are the points of that V-polytope.
    """
    a = as_matrix(a, "A")
    slack = np.asarray(z, dtype=float) - a @ np.asarray(r, dtype=float)
    if np.any(slack <= 0):
        raise ValueError("r is not strictly inside H(A, z)")
    return a / slack[:, None]


def cone_cross_section(
    a: np.ndarray, r: np.ndarray, tol: float = DEFAULT_TOL
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Polar cross-section of the cone {x : A x >= 0} through the interior ray r (A r > 0).

    The polar points p_i = a_i / (a_i . r) all lie on the affine plane {p : p . r = 1}; the
    thesis projects them onto that affine subspace before the hull (Algorithm 4). Returns
    (coords, basis, r_hat) with p_i = r_hat + basis @ coords_i, ``basis`` orthonormal on r-perp.
    Face F of conv(p) with point set S corresponds to the face {A_S x = 0} of the cone (4.19).
    """
    a = as_matrix(a, "A")
    s = a @ r
    if np.any(s <= 0):
        raise ValueError("r must satisfy A r > 0")
    points = a / s[:, None]
    basis = null_space(r[None, :], a.shape[1], tol)
    r_hat = r / float(r @ r)
    return (points - r_hat) @ basis, basis, r_hat


def facet_rays(
    equations: np.ndarray, basis: np.ndarray, r: np.ndarray
) -> np.ndarray:
    """Extreme rays of the cone {A x >= 0} from the facets of its polar cross-section.

    A facet e . u + o <= 0 of the cross-section (coordinates of `cone_cross_section`) is the
    linear functional w = basis e + o r on the polar points; x = -w is the cone's extreme ray
    on which exactly the facet's rows are tight (vertex-facet bijection 4.12). Unit rows.
    """
    w = equations[:, :-1] @ basis.T + equations[:, -1:] * r[None, :]
    rays = -w
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)
