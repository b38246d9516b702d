"""The planar pose of a tagged body from one detection (numpy only: it runs in the detector
process).

Frames: W world (z up), C camera (OpenCV: x right, y down, z forward), T tag (AprilTag:
x right, y down, z into the tag), B body. A tag under a block faces down at a camera below
the table, so z_T = z_W and X_WT is a yaw about z plus a translation. Two estimates:

- "plane" (default): the tag lies in the known plane z = z_tag (the blocks slide on the
  table), so each corner's ray from the camera is intersected with that plane and the yaw
  and position fitted to the four points (2-D Procrustes). The depth error of a small
  tag's pose, and with it the tilt/translation ambiguity, never enters.
- "pnp": AprilTag's own pose (pose_R, pose_t), X_WT = X_WC X_CT, then made planar.

Either way X_WB = X_WT X_TB, made planar (x, y, yaw) at the body's known height.
"""

from __future__ import annotations

import math

import numpy as np

from hardware.apriltag.tags import corner_points


def rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def transform(R: np.ndarray, p) -> np.ndarray:
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = R, p
    return X


def normalized_points(corners: np.ndarray, intrinsics: tuple[float, float, float, float],
                      distortion: np.ndarray | None = None) -> np.ndarray:
    """(n, 2) normalized image coordinates of AprilTag pixel coordinates `corners`.
    AprilTag's pixel centres are half a pixel off OpenCV's (whose convention `intrinsics`
    (fx, fy, cx, cy) and `distortion` follow)."""
    fx, fy, cx, cy = intrinsics
    points = np.asarray(corners, dtype=float) - 0.5
    if distortion is not None and len(distortion) and np.any(distortion):
        import cv2

        K = np.array([[fx, 0, cx], [0, fy, cy], [0, 0, 1]])
        return cv2.undistortPoints(points.reshape(-1, 1, 2), K,
                                   np.asarray(distortion, dtype=float)).reshape(-1, 2)
    return np.column_stack([(points[:, 0] - cx) / fx, (points[:, 1] - cy) / fy])


def intersect_plane(normalized: np.ndarray, X_WC: np.ndarray, z: float) -> np.ndarray | None:
    """(n, 2) world x-y where the rays through `normalized` points meet the plane z; None
    if a ray does not reach it in front of the camera."""
    rays = np.column_stack([normalized, np.ones(len(normalized))]) @ X_WC[:3, :3].T
    origin = X_WC[:3, 3]
    if np.any(np.abs(rays[:, 2]) < 1e-12):
        return None
    s = (z - origin[2]) / rays[:, 2]
    if np.any(s <= 0):
        return None
    return origin[:2] + s[:, None] * rays[:, :2]


def fit_planar(model: np.ndarray, measured: np.ndarray) -> tuple[float, np.ndarray, float]:
    """(yaw, t, rms): the rotation about z and translation taking the (n, 2) `model` points
    onto `measured` best in least squares, and the rms residual."""
    mm, mp = model.mean(axis=0), measured.mean(axis=0)
    a, b = model - mm, measured - mp
    yaw = math.atan2(float(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])),
                     float(np.sum(a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1])))
    R = rot_z(yaw)[:2, :2]
    t = mp - R @ mm
    residual = measured - (model @ R.T + t)
    return yaw, t, float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))


def tag_pose_plane(corners: np.ndarray, intrinsics, distortion, X_WC: np.ndarray,
                   z_tag: float, tag_size: float) -> tuple[np.ndarray, float] | None:
    """(X_WT, rms residual in m) from the corners intersected with the plane z_tag."""
    points = intersect_plane(normalized_points(corners, intrinsics, distortion), X_WC, z_tag)
    if points is None:
        return None
    yaw, t, rms = fit_planar(corner_points(tag_size), points)
    return transform(rot_z(yaw), [t[0], t[1], z_tag]), rms


def tag_pose_pnp(pose_R: np.ndarray, pose_t: np.ndarray, X_WC: np.ndarray, z_tag: float
                 ) -> np.ndarray:
    """X_WT from AprilTag's X_CT, made planar: the yaw of its x axis, z = z_tag."""
    X_WT = X_WC @ transform(np.asarray(pose_R), np.asarray(pose_t).ravel())
    x_axis = X_WT[:3, 0]
    yaw = math.atan2(x_axis[1], x_axis[0])
    return transform(rot_z(yaw), [X_WT[0, 3], X_WT[1, 3], z_tag])


def body_pose(X_WT: np.ndarray, X_TB: np.ndarray, z_body: float) -> np.ndarray:
    """X_WB = X_WT X_TB, made planar at the body's height z_body."""
    X_WB = X_WT @ X_TB
    yaw = math.atan2(X_WB[1, 0], X_WB[0, 0])
    return transform(rot_z(yaw), [X_WB[0, 3], X_WB[1, 3], z_body])
