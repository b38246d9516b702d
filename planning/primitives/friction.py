"""Polyhedral friction in generator form (thesis eqs. 5.10, 5.36).

Contact i with unit normal n_i (into the object) and k tangent rows t_ij (`tangent_directions`,
eq. 4.3) has n_d = 2k unit directions d_il on the 2k rays of the lines {u ⊥ n : t_ij·u = 0}
in the contact plane: d = ±(n × t_j), for j = 1..k (k = 2: ±t_x, ±t_y). Generator l of
contact i is the force n_i + mu_i d_il; lambda_il >= 0 is its magnitude, so the normal force is
sum_l lambda_il and the friction force mu_i sum_l lambda_il d_il.
"""

from __future__ import annotations

import numpy as np

SIGN_TOL = 1e-9  # sign of t_j · d_l (exact zeros up to rounding)


def friction_directions(normals: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """(n, 2k, 3) unit d_il = ±(n_i × t_ij), ordered (+t_1 ray, -t_1 ray, +t_2 ray, ...) (5.10).

    ``normals`` (n, 3) unit, ``tangents`` (n, k, 3) unit and orthogonal to the normals.
    """
    rays = np.cross(normals[:, None, :], tangents)
    rays /= np.linalg.norm(rays, axis=2, keepdims=True)
    return np.stack([rays, -rays], axis=2).reshape(normals.shape[0], -1, 3)


def generator_forces(normals: np.ndarray, directions: np.ndarray, mu: np.ndarray) -> np.ndarray:
    """(n, 2k, 3) generator forces n_i + mu_i d_il (world frame)."""
    return normals[:, None, :] + np.asarray(mu, float)[:, None, None] * directions


def token_signs(token: str) -> tuple[bool, np.ndarray]:
    """(separating, tangent signs) of a mode token such as '+', '000' or '0+-'."""
    if token == "+":
        return True, np.zeros(0, dtype=np.int8)
    inv = {"+": 1, "0": 0, "-": -1}
    return False, np.array([inv[c] for c in token[1:]], dtype=np.int8)


def active_generators(token: str, tangents: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Mask (2k,) of the generators active in a contact's mode token (eq. 5.36).

    Separating: none. Sticking (all signs 0): all. Sliding with signs s: l is active iff for
    every j, sign(t_j·d_l) is in {0, -s_j} when s_j != 0 and is 0 when s_j = 0 (the generators
    opposite the sliding direction: 2 in a sector, 1 on a ray).
    """
    separating, signs = token_signs(token)
    n_d = directions.shape[0]
    if separating:
        return np.zeros(n_d, dtype=bool)
    if not np.any(signs):
        return np.ones(n_d, dtype=bool)
    dots = tangents @ directions.T  # (k, 2k): t_j · d_l
    sd = np.where(np.abs(dots) <= SIGN_TOL, 0, np.sign(dots)).astype(int)
    s = signs[:, None].astype(int)
    ok = np.where(s == 0, sd == 0, (sd == 0) | (sd == -s))
    return np.all(ok, axis=0)


def in_friction_cone(force: np.ndarray, normal: np.ndarray, mu: float, tol: float = 1e-7,
                     directions: np.ndarray | None = None) -> bool:
    """True when ``force`` lies in the Coulomb cone (5.1) or, given ``directions`` (2k, 3), in
    the polyhedral cone (5.10) with generators n + mu d_l."""
    fn = float(force @ normal)
    ft = force - fn * normal
    if fn < -tol:
        return False
    if directions is None:
        return bool(np.linalg.norm(ft) <= mu * fn + tol)
    # Polyhedral cone: friction inside the polygon mu fn conv{d_l}: every facet normal of the
    # polygon (bisectors of neighbouring directions, ordered by angle) bounds the friction.
    return bool(np.all(_polygon_support(ft, directions) <= mu * fn + tol))


def _polygon_support(ft: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Values a_e·ft / (a_e·d_e) of the edges e of the polygon conv{d_l} (its facet tests)."""
    ref, other = directions[0], None
    for d in directions[1:]:
        if np.linalg.norm(np.cross(ref, d)) > 1e-9:
            other = d
            break
    ax = ref
    ay = other - (other @ ax) * ax
    ay /= np.linalg.norm(ay)
    ang = np.arctan2(directions @ ay, directions @ ax)
    pts = np.column_stack([directions @ ax, directions @ ay])[np.argsort(ang)]
    f2 = np.array([ft @ ax, ft @ ay])
    out = []
    for a, b in zip(pts, np.roll(pts, -1, axis=0), strict=True):
        edge_normal = np.array([b[1] - a[1], a[0] - b[0]])
        out.append(edge_normal @ f2 / (edge_normal @ a))
    return np.array(out)
