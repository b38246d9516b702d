"""Normal and tangent velocity rows of contacts (thesis eqs. 4.1-4.4).

Generalized velocity x in R^d. Contact i has a normal row N_i (N_i x >= -gap_i, i.e. N_i x >= 0
when touching) and k tangent rows T_i1..T_ik. For one rigid body the twist is x = [v; w] at the
body origin (d = 6) or [vx, vy, w] (d = 3).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ContactRows:
    """Velocity constraint rows: ``normal`` (n, d), ``tangent`` (n, k, d), ``gap`` (n,) >= 0."""

    normal: np.ndarray
    tangent: np.ndarray
    gap: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        normal = np.asarray(self.normal, dtype=float)
        if normal.ndim != 2:
            raise ValueError(f"normal must have shape (n, d), got {normal.shape}")
        n, d = normal.shape
        tangent = np.asarray(self.tangent, dtype=float)
        if tangent.size == 0 and tangent.ndim < 3:
            tangent = np.zeros((n, 0, d))
        if tangent.ndim != 3 or tangent.shape[0] != n or tangent.shape[2] != d:
            raise ValueError(f"tangent must have shape ({n}, k, {d}), got {tangent.shape}")
        gap = np.zeros(n) if self.gap is None else np.asarray(self.gap, dtype=float)
        if gap.shape != (n,):
            raise ValueError(f"gap must have shape ({n},), got {gap.shape}")
        for name, arr in (("normal", normal), ("tangent", tangent), ("gap", gap)):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} contains NaN or infinite entries")
        if np.any(gap < 0):
            raise ValueError("gap must be >= 0 (penetrating contacts are not supported)")
        object.__setattr__(self, "normal", normal)
        object.__setattr__(self, "tangent", tangent)
        object.__setattr__(self, "gap", gap)

    @property
    def n_contacts(self) -> int:
        return int(self.normal.shape[0])

    @property
    def dimension(self) -> int:
        return int(self.normal.shape[1])

    @property
    def tangent_planes(self) -> int:
        return int(self.tangent.shape[1])

    def subset(self, contacts: np.ndarray) -> ContactRows:
        """The rows of the given contacts (indices or mask), in that order."""
        idx = np.asarray(contacts)
        return ContactRows(self.normal[idx], self.tangent[idx], self.gap[idx])

    def stack(self, other: ContactRows) -> ContactRows:
        """Contacts of ``self`` followed by those of ``other`` (same d and k)."""
        return ContactRows(
            np.vstack([self.normal, other.normal]),
            np.concatenate([self.tangent, other.tangent]),
            np.concatenate([self.gap, other.gap]),
        )


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError(f"{what} must be nonzero")
    return v / norm


def _tangent_x(normals: np.ndarray, tangents: np.ndarray | None) -> np.ndarray:
    """t_x: the given tangent, else the first frame axis x, y not parallel to n, projected."""
    if tangents is None:
        ex = np.array([1.0, 0.0, 0.0])
        ey = np.array([0.0, 1.0, 0.0])
        parallel = np.abs(normals @ ex) > 1.0 - 1e-9
        t = np.where(parallel[:, None], ey[None, :], ex[None, :])
    else:
        t = _finite(tangents, "tangents", normals.shape)
    t = t - np.sum(t * normals, axis=1, keepdims=True) * normals
    return _unit(t, "tangent projected on the contact plane")


def _finite(a, name: str, shape: tuple[int, ...]) -> np.ndarray:
    arr = np.asarray(a, dtype=float)
    if arr.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite entries")
    return arr


def _cross2(p: np.ndarray, v: np.ndarray) -> np.ndarray:
    return p[:, 0] * v[:, 1] - p[:, 1] * v[:, 0]


def tangent_directions(
    normals: np.ndarray, tangent_planes: int = 2, tangents: np.ndarray | None = None
) -> np.ndarray:
    """Unit tangent directions (n, k, 3): t_j = cos(j pi/k) t_x + sin(j pi/k) t_y (eq. 4.3).

    ``normals`` (n, 3) are unit; t_x is the given tangent projected on the contact plane, else the
    projection of the first frame axis x, y not parallel to n; t_y = n x t_x.
    """
    k = int(tangent_planes)
    if k < 0:
        raise ValueError(f"tangent_planes must be >= 0, got {tangent_planes}")
    tx = _tangent_x(normals, tangents)
    ty = np.cross(normals, tx)
    ang = np.arange(1, k + 1) * np.pi / max(k, 1)
    return np.cos(ang)[None, :, None] * tx[:, None, :] + np.sin(ang)[None, :, None] * ty[:, None, :]


def contact_rows_from_points(
    points: np.ndarray,
    normals: np.ndarray,
    tangents: np.ndarray | None = None,
    tangent_planes: int | None = None,
    dimension: int = 3,
    gaps: np.ndarray | None = None,
) -> ContactRows:
    """Rows of point contacts on one rigid body, normals pointing into the body (eq. 4.1, 4.3).

    3D: N_i = [n, p x n], tangent rows [t_j, p x t_j] with t_j = cos(j pi/k) t_x + sin(j pi/k) t_y,
    j = 1..k, t_y = n x t_x (default k = 2). 2D: k = 1, t = (-n_y, n_x), p x n = p_x n_y - p_y n_x.
    """
    if dimension not in (2, 3):
        raise ValueError(f"dimension must be 2 or 3, got {dimension}")
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != dimension:
        raise ValueError(f"points must have shape (n, {dimension}), got {pts.shape}")
    pts = _finite(pts, "points", pts.shape)
    nrm = _unit(_finite(normals, "normals", pts.shape), "normals")
    gap = None if gaps is None else _finite(gaps, "gaps", (pts.shape[0],))
    if dimension == 2:
        if tangent_planes not in (None, 1):
            raise ValueError("2D contacts have exactly one tangent plane")
        t = np.stack([-nrm[:, 1], nrm[:, 0]], axis=1)
        normal = np.column_stack([nrm, _cross2(pts, nrm)])
        tangent = np.column_stack([t, _cross2(pts, t)])[:, None, :]
        return ContactRows(normal, tangent, gap)
    k = 2 if tangent_planes is None else int(tangent_planes)
    tj = tangent_directions(nrm, k, tangents)
    normal = np.hstack([nrm, np.cross(pts, nrm)])
    tangent = np.concatenate([tj, np.cross(pts[:, None, :], tj)], axis=2)
    return ContactRows(normal, tangent.reshape(pts.shape[0], k, 6), gap)
