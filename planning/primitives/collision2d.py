"""Exact 2D geometry of rectangles for the planar planners (thesis section 5.6.2): corners,
signed distances of points, penetration depth between two rectangles (separating axes), and
the contact points between the object and the walls or the ground.

A rectangle is (cx, cy, w, h, theta): its centre, its size along its own x and y axes, and its
angle. Pure numpy (no shapely): every shape here is a rectangle, so the separating-axis test
is exact and a few microseconds.

Contact convention (as `planning.contact_modes.ContactRows`): a contact is a point p (world
frame), a unit normal n pointing INTO the object, and a signed distance (< 0: penetrating).
The public 2D code (DMP2D `contact_kinematics.py`) calls a pair whose distance is below 0.015 a
contact; that is `CONTACT_DISTANCE` here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

CONTACT_DISTANCE = 0.015  # a vertex this close to a surface is a contact (DMP2D value)
MERGE_DISTANCE = 1e-3  # contacts closer than this are one contact


def rotation(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class Rect:
    """A rectangle: centre (cx, cy), size (w, h) along its axes, angle theta (rad)."""

    cx: float
    cy: float
    w: float
    h: float
    theta: float = 0.0

    @classmethod
    def at(cls, pose, size) -> Rect:
        return cls(float(pose[0]), float(pose[1]), float(size[0]), float(size[1]),
                   float(pose[2]))

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.cx, self.cy])

    @property
    def half(self) -> np.ndarray:
        return np.array([self.w, self.h]) / 2.0

    def axes(self) -> np.ndarray:
        """(2, 2): rows are the rectangle's unit x and y axes in the world."""
        return self._axes

    def corners(self) -> np.ndarray:
        """(4, 2) counter-clockwise corners, starting at (-w/2, -h/2)."""
        return self._corners

    @cached_property
    def _axes(self) -> np.ndarray:
        return rotation(self.theta).T

    @cached_property
    def _corners(self) -> np.ndarray:
        local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * self.half
        return self.centre + local @ rotation(self.theta).T

    @cached_property
    def _projections(self) -> np.ndarray:
        """(2, 2) min and max of the corners along each own axis."""
        pr = self._corners @ self._axes.T
        return np.vstack([pr.min(axis=0), pr.max(axis=0)])

    def to_list(self) -> list[float]:
        return [self.cx, self.cy, self.w, self.h, self.theta]


def signed_distance(points: np.ndarray, rect: Rect) -> tuple[np.ndarray, np.ndarray]:
    """Signed distances (n,) of points to ``rect`` (< 0 inside) and the unit outward
    directions (n, 2) from the rectangle toward each point (the normal of the nearest face
    for points inside)."""
    pts = np.atleast_2d(np.asarray(points, float))
    rot = rotation(rect.theta)
    local = (pts - rect.centre) @ rot  # coordinates in the rectangle's frame
    half = rect.half
    q = np.abs(local) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
    inside = np.minimum(np.max(q, axis=1), 0.0)
    dist = outside + inside
    direction = np.zeros_like(local)
    out = np.any(q > 0, axis=1)
    clamped = np.clip(local, -half, half)
    delta = local - clamped
    norm = np.linalg.norm(delta, axis=1)
    ok = out & (norm > 1e-12)
    direction[ok] = delta[ok] / norm[ok, None]
    face = np.argmax(q, axis=1)  # inside (or on a face): the nearest face's normal
    rest = ~ok
    direction[rest, :] = 0.0
    direction[rest, face[rest]] = np.sign(local[rest, face[rest]]) + (
        local[rest, face[rest]] == 0)
    return dist, direction @ rot.T


def penetration(a: Rect, b: Rect) -> float:
    """Penetration depth of two rectangles by separating axes: > 0 the overlap along the
    best axis, <= 0 when they are apart (the negative gap along the best axis, a lower
    bound of the distance)."""
    pa = b.corners() @ a.axes().T  # b's corners along a's axes
    pb = a.corners() @ b.axes().T
    ra, rb = a._projections, b._projections
    over_a = np.minimum(ra[1] - pa.min(axis=0), pa.max(axis=0) - ra[0])
    over_b = np.minimum(rb[1] - pb.min(axis=0), pb.max(axis=0) - rb[0])
    return float(min(over_a.min(), over_b.min()))


def max_penetration(obj: Rect, walls: list[Rect]) -> float:
    """Largest penetration of ``obj`` into any wall (-inf without walls)."""
    return max((penetration(obj, w) for w in walls), default=-np.inf)


class WallSet:
    """Walls with their corners, axes and projections stacked, for the two checks a planner
    makes at every pose: the object's penetration into each wall (`penetration`, vectorised
    over walls) and the signed distances of points (fingers) to each wall (the distances of
    `signed_distance`). Same arithmetic as those functions, one numpy pass for all walls."""

    def __init__(self, walls: list[Rect]):
        self.walls = list(walls)
        k = len(self.walls)
        self.centres = np.array([[w.cx, w.cy] for w in self.walls]).reshape(k, 2)
        self.halves = np.array([w.half for w in self.walls]).reshape(k, 2)
        self.rots = np.array([rotation(w.theta) for w in self.walls]).reshape(k, 2, 2)
        self._centre_list = [(float(w.cx), float(w.cy)) for w in self.walls]
        self._half_list = [(float(w.w) / 2.0, float(w.h) / 2.0) for w in self.walls]
        self._cs_list = [(math.cos(w.theta), math.sin(w.theta)) for w in self.walls]
        self._corner_list = [[tuple(map(float, p)) for p in w.corners()] for w in self.walls]
        self._axis_list = [[tuple(map(float, a)) for a in w.axes()] for w in self.walls]
        self._proj_list = [[(float(p[0, i]), float(p[1, i])) for i in range(2)]
                           for p in (w._projections for w in self.walls)]

    def penetrations(self, pose, size, idx=None) -> list[float]:
        """`penetration(Rect.at(pose, size), wall)` for the walls ``idx`` (all by default):
        the same separating-axis arithmetic in plain floats (a rectangle has 4 corners, and
        numpy's per-call overhead is larger than the work)."""
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        c, s = math.cos(th), math.sin(th)
        hw, hh = float(size[0]) / 2.0, float(size[1]) / 2.0
        corners = [(x + c * a - s * b, y + s * a + c * b)
                   for a, b in ((-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh))]
        axes = ((c, s), (-s, c))
        own = [(ax[0] * x + ax[1] * y - r, ax[0] * x + ax[1] * y + r)
               for ax, r in zip(axes, (hw, hh), strict=True)]
        out = []
        for k in range(len(self.walls)) if idx is None else idx:
            best = math.inf
            for (ux, uy), (lo, hi) in zip(axes, own, strict=True):  # wall along object axes
                pr = [ux * px + uy * py for px, py in self._corner_list[k]]
                best = min(best, hi - min(pr), max(pr) - lo)
            for (ux, uy), (lo, hi) in zip(self._axis_list[k], self._proj_list[k],
                                          strict=True):  # object along wall axes
                pr = [ux * px + uy * py for px, py in corners]
                best = min(best, hi - min(pr), max(pr) - lo)
            out.append(best)
        return out

    def clear(self, points, idx, tol: float) -> bool:
        """Whether every point is at signed distance >= -tol from every wall ``idx``: the
        distances of `distances` in plain floats (a few fingers, a few walls)."""
        for px, py in points:
            for k in idx:
                (cx, cy), (hw, hh), (c, s) = self._centre_list[k], self._half_list[k], \
                    self._cs_list[k]
                dx, dy = px - cx, py - cy
                qx, qy = abs(dx * c + dy * s) - hw, abs(-dx * s + dy * c) - hh
                ox, oy = max(qx, 0.0), max(qy, 0.0)
                if math.sqrt(ox * ox + oy * oy) + min(max(qx, qy), 0.0) < -tol:
                    return False
        return True

    def distances(self, points: np.ndarray, idx=None) -> np.ndarray:
        """(k, n) signed distances of ``points`` to the walls ``idx`` (< 0 inside)."""
        sel = slice(None) if idx is None else np.asarray(idx, int)
        pts = np.asarray(points, float).reshape(-1, 2)
        local = np.einsum("kni,kij->knj", pts[None] - self.centres[sel][:, None],
                          self.rots[sel])
        q = np.abs(local) - self.halves[sel][:, None]
        outside = np.sqrt((np.maximum(q, 0.0) ** 2).sum(axis=2))
        return outside + np.minimum(q.max(axis=2), 0.0)


@dataclass(frozen=True)
class Contacts:
    """Contacts of the object: ``points`` (n, 2) world, ``normals`` (n, 2) into the object,
    ``distances`` (n,) signed, ``keys`` (n,) of (wall, feature) naming each contact (for
    'the contact set changed'): ('v', i) object vertex i on wall w, ('w', j) wall vertex j
    on the object."""

    points: np.ndarray
    normals: np.ndarray
    distances: np.ndarray
    keys: tuple

    def __len__(self) -> int:
        return int(self.points.shape[0])


def find_contacts(obj: Rect, walls: list[Rect], threshold: float = CONTACT_DISTANCE
                  ) -> Contacts:
    """Object vertices within ``threshold`` of a wall and wall vertices within it of the
    object (both directions cover vertex-face, face-face and corner-corner pairs)."""
    pts, nrm, dist, keys = [], [], [], []
    corners = obj.corners()
    for w, wall in enumerate(walls):
        if penetration(obj, wall) < -threshold:
            continue
        d, direction = signed_distance(corners, wall)
        for i in np.flatnonzero(d < threshold):
            pts.append(corners[i])
            nrm.append(direction[i])  # from the wall toward the object vertex: into it
            dist.append(d[i])
            keys.append((w, "v", int(i)))
        wc = wall.corners()
        d, direction = signed_distance(wc, obj)
        for j in np.flatnonzero(d < threshold):
            # the point on the object's surface nearest the wall's corner
            pts.append(wc[j] - d[j] * direction[j])
            nrm.append(-direction[j])  # from the wall corner into the object
            dist.append(d[j])
            keys.append((w, "w", int(j)))
    if not pts:
        return Contacts(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0), ())
    pts, nrm, dist = np.array(pts), np.array(nrm), np.array(dist)
    keep: list[int] = []
    for i in range(len(pts)):  # corner on corner: one contact
        if all(np.linalg.norm(pts[i] - pts[j]) > MERGE_DISTANCE for j in keep):
            keep.append(i)
    idx = np.array(keep)
    return Contacts(pts[idx], nrm[idx], dist[idx], tuple(keys[i] for i in idx))


def boundary_point(size, side: int, s: float) -> tuple[np.ndarray, np.ndarray]:
    """A point on the object's boundary in its body frame and the inward normal there:
    ``side`` 0 bottom (-y), 1 right (+x), 2 top (+y), 3 left (-x); ``s`` in [0, 1] along
    it (counter-clockwise)."""
    w, h = float(size[0]) / 2, float(size[1]) / 2
    s = float(np.clip(s, 0.0, 1.0))
    if side == 0:
        return np.array([-w + 2 * w * s, -h]), np.array([0.0, 1.0])
    if side == 1:
        return np.array([w, -h + 2 * h * s]), np.array([-1.0, 0.0])
    if side == 2:
        return np.array([w - 2 * w * s, h]), np.array([0.0, -1.0])
    if side == 3:
        return np.array([-w, h - 2 * h * s]), np.array([1.0, 0.0])
    raise ValueError(f"side must be 0..3, got {side}")
