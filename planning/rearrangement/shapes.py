"""Oriented rectangles in the plane: corners and overlap tests (separating axis theorem)."""

import numpy as np


def corners(poses: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """(..., 4, 2) corners of rectangles with centre poses (..., 3) and side lengths (..., 2)."""
    poses, sizes = np.asarray(poses, dtype=float), np.asarray(sizes, dtype=float)
    signs = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=float)
    local = signs * (sizes[..., None, :] / 2.0)
    c, s = np.cos(poses[..., 2]), np.sin(poses[..., 2])
    x = c[..., None] * local[..., 0] - s[..., None] * local[..., 1]
    y = s[..., None] * local[..., 0] + c[..., None] * local[..., 1]
    return np.stack([x, y], axis=-1) + poses[..., None, :2]


def _axes(poses: np.ndarray) -> np.ndarray:
    """(..., 2, 2) unit edge normals of rectangles."""
    c, s = np.cos(poses[..., 2]), np.sin(poses[..., 2])
    return np.stack([np.stack([c, s], -1), np.stack([-s, c], -1)], axis=-2)


def overlaps(pose: np.ndarray, size: np.ndarray, poses: np.ndarray, sizes: np.ndarray,
             clearance: float = 0.0) -> np.ndarray:
    """(m,) whether rectangle (pose, size), grown by `clearance` on every side, overlaps each
    of m rectangles (poses, sizes)."""
    poses, sizes = np.atleast_2d(poses), np.atleast_2d(sizes)
    pose, size = np.asarray(pose, dtype=float), np.asarray(size, dtype=float) + 2 * clearance
    reach = np.hypot(*size) / 2 + np.hypot(sizes[:, 0], sizes[:, 1]) / 2
    near = np.hypot(poses[:, 0] - pose[0], poses[:, 1] - pose[1]) < reach
    result = np.zeros(len(poses), dtype=bool)
    if np.any(near):
        result[near] = _sat_overlaps(pose, size, poses[near], sizes[near])
    return result


def _sat_overlaps(pose: np.ndarray, size: np.ndarray, poses: np.ndarray, sizes: np.ndarray
                  ) -> np.ndarray:
    """Separating-axis test of one rectangle against each of several."""
    a = corners(pose, size)
    b = corners(poses, sizes)
    axes = np.concatenate([np.broadcast_to(_axes(np.asarray(pose)), (len(poses), 2, 2)),
                           _axes(poses)], axis=1)  # (m, 4, 2)
    pa = np.einsum("kj,mij->mik", a, axes)  # (m, 4 axes, 4 corners)
    pb = np.einsum("mkj,mij->mik", b, axes)
    separated = (pa.max(-1) < pb.min(-1)) | (pb.max(-1) < pa.min(-1))
    return ~np.any(separated, axis=1)


def separations(a: np.ndarray, b: np.ndarray, sizes_a: np.ndarray, sizes_b: np.ndarray
                ) -> np.ndarray:
    """Gaps between rectangles with centre poses a and b (..., 3) and side lengths sizes_a
    and sizes_b (..., 2), broadcast: the largest separation along the four edge normals
    (the separating axis theorem). Exact when a face meets a face, negative when they
    overlap, a lower bound on the distance otherwise."""
    ca, cb = corners(a, sizes_a), corners(b, sizes_b)  # (..., 4, 2)
    na, nb = np.broadcast_arrays(_axes(np.asarray(a, dtype=float)),
                                 _axes(np.asarray(b, dtype=float)))
    axes = np.concatenate([na, nb], axis=-2)  # (..., 4 axes, 2)
    pa = np.einsum("...kj,...ij->...ik", ca, axes)  # (..., 4 axes, 4 corners)
    pb = np.einsum("...kj,...ij->...ik", cb, axes)
    gap = np.maximum(pb.min(-1) - pa.max(-1), pa.min(-1) - pb.max(-1))
    return gap.max(-1)
