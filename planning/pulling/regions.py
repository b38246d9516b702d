"""Planar support regions R of a pulled object (thesis section 2.3.1): polygons, ellipses, unions.

Every region offers what the bound computations need: area, centroid, perimeter, a point-in-region
test, arc-length boundary points, the largest distance to a point (Peshkin disk) and the chords
cut by a line through the origin (where the rotation centre is indeterminate, see `bounds.py`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

_ELLIPSE_SAMPLES = 4096


class Region(Protocol):
    """What a support region provides."""

    @property
    def area(self) -> float: ...

    @property
    def centroid(self) -> np.ndarray: ...

    @property
    def perimeter(self) -> float: ...

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]: ...

    def contains(self, points: np.ndarray) -> np.ndarray: ...

    def boundary_samples(self, step: float) -> np.ndarray: ...

    def max_distance(self, point: np.ndarray) -> float: ...

    def line_chords(self, direction: np.ndarray) -> list[tuple[float, float]]: ...

    def translated(self, offset: np.ndarray) -> Region: ...


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def merge_intervals(intervals: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Union of closed intervals, sorted and merged."""
    out: list[tuple[float, float]] = []
    for a, b in sorted(intervals):
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


@dataclass(frozen=True)
class Polygon:
    """Simple polygon (convex or not), vertices in order (either orientation)."""

    vertices: np.ndarray

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
            raise ValueError("a polygon needs at least 3 vertices of shape (k, 2)")
        object.__setattr__(self, "vertices", v)

    def _edges(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices, np.roll(self.vertices, -1, axis=0)

    @property
    def area(self) -> float:
        a, b = self._edges()
        return abs(0.5 * float(np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])))

    @property
    def centroid(self) -> np.ndarray:
        a, b = self._edges()
        cross = a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]
        signed = 0.5 * cross.sum()
        return ((a + b) * cross[:, None]).sum(axis=0) / (6.0 * signed)

    @property
    def perimeter(self) -> float:
        a, b = self._edges()
        return float(np.linalg.norm(b - a, axis=1).sum())

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Even-odd rule, vectorised over points and edges."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        a, b = self._edges()
        ay, by = a[None, :, 1], b[None, :, 1]
        py, px = p[:, 1:2], p[:, 0:1]
        straddle = (ay > py) != (by > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[None, :, 0] + (py - ay) * (b[None, :, 0] - a[None, :, 0]) / (by - ay)
        return (np.sum(straddle & (px < xc), axis=1) % 2) == 1

    def point_at(self, s: np.ndarray) -> np.ndarray:
        """Boundary points at arc lengths s (from vertex 0, along the vertex order)."""
        a, b = self._edges()
        lengths = np.linalg.norm(b - a, axis=1)
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        s = np.mod(np.asarray(s, dtype=float), cum[-1])
        k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(lengths) - 1)
        t = (s - cum[k]) / lengths[k]
        return a[k] + t[:, None] * (b[k] - a[k])

    def boundary_points(self, count: int) -> np.ndarray:
        """`count` points evenly spaced by arc length, the first at vertex 0."""
        return self.point_at(np.arange(count) * (self.perimeter / count))

    def boundary_samples(self, step: float) -> np.ndarray:
        """ceil(perimeter / step) evenly spaced boundary points (authors' protocol)."""
        return self.boundary_points(math.ceil(self.perimeter / step))

    def max_distance(self, point: np.ndarray) -> float:
        return float(np.linalg.norm(self.vertices - np.asarray(point), axis=1).max())

    def line_chords(self, direction: np.ndarray) -> list[tuple[float, float]]:
        """Intervals of t with t * direction inside the polygon (line through the origin)."""
        d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
        n = np.array([-d[1], d[0]])
        a, b = self._edges()
        ha, hb = a @ n, b @ n
        cross = (ha > 0) != (hb > 0)
        t = ((a @ d) + (ha / (ha - hb + 1e-300)) * ((b - a) @ d))[cross]
        t = np.sort(t)
        return [(float(t[i]), float(t[i + 1])) for i in range(0, len(t) - 1, 2)]

    def translated(self, offset: np.ndarray) -> Polygon:
        return Polygon(self.vertices + np.asarray(offset, dtype=float))


@dataclass(frozen=True)
class Ellipse:
    """Ellipse with centre, semi-axes a (along `angle`) and b."""

    center: np.ndarray
    a: float
    b: float
    angle: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", np.asarray(self.center, dtype=float).reshape(2))
        if self.a <= 0 or self.b <= 0:
            raise ValueError("ellipse semi-axes must be positive")

    @property
    def area(self) -> float:
        return math.pi * self.a * self.b

    @property
    def centroid(self) -> np.ndarray:
        return self.center.copy()

    def _arc(self) -> tuple[np.ndarray, np.ndarray]:
        t = np.linspace(0.0, 2.0 * math.pi, _ELLIPSE_SAMPLES + 1)
        speed = np.hypot(self.a * np.sin(t), self.b * np.cos(t))
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
        return t, cum

    @property
    def perimeter(self) -> float:
        return float(self._arc()[1][-1])

    def _local(self, points: np.ndarray) -> np.ndarray:
        return (np.atleast_2d(points) - self.center) @ _rot(self.angle)

    def _world(self, t: np.ndarray) -> np.ndarray:
        local = np.column_stack([self.a * np.cos(t), self.b * np.sin(t)])
        return local @ _rot(self.angle).T + self.center

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        c, s = math.cos(self.angle), math.sin(self.angle)
        half = np.array([math.hypot(self.a * c, self.b * s), math.hypot(self.a * s, self.b * c)])
        return self.center - half, self.center + half

    def contains(self, points: np.ndarray) -> np.ndarray:
        q = self._local(np.asarray(points, dtype=float))
        return (q[:, 0] / self.a) ** 2 + (q[:, 1] / self.b) ** 2 <= 1.0

    def boundary_points(self, count: int) -> np.ndarray:
        """`count` points evenly spaced by arc length, the first at the end of semi-axis a."""
        t, cum = self._arc()
        return self._world(np.interp(np.arange(count) * (cum[-1] / count), cum, t))

    def boundary_samples(self, step: float) -> np.ndarray:
        """ceil(perimeter / step) evenly spaced boundary points (authors' protocol)."""
        return self.boundary_points(math.ceil(self.perimeter / step))

    def max_distance(self, point: np.ndarray) -> float:
        t = np.linspace(0.0, 2.0 * math.pi, _ELLIPSE_SAMPLES, endpoint=False)
        return float(np.linalg.norm(self._world(t) - np.asarray(point), axis=1).max())

    def line_chords(self, direction: np.ndarray) -> list[tuple[float, float]]:
        d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
        r = _rot(self.angle)
        q0, qd = (-self.center) @ r, d @ r
        w = np.array([1.0 / self.a**2, 1.0 / self.b**2])
        qa, qb, qc = float(w @ qd**2), float(2.0 * w @ (q0 * qd)), float(w @ q0**2 - 1.0)
        disc = qb * qb - 4.0 * qa * qc
        if disc <= 0.0:
            return []
        root = math.sqrt(disc)
        return [((-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa))]

    def translated(self, offset: np.ndarray) -> Ellipse:
        return Ellipse(self.center + np.asarray(offset, dtype=float), self.a, self.b, self.angle)


@dataclass(frozen=True)
class Union:
    """Union of disjoint regions, e.g. the elliptical feet of an n-pod."""

    parts: tuple

    @property
    def area(self) -> float:
        return float(sum(p.area for p in self.parts))

    @property
    def centroid(self) -> np.ndarray:
        return sum(p.area * p.centroid for p in self.parts) / self.area

    @property
    def perimeter(self) -> float:
        return float(sum(p.perimeter for p in self.parts))

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        boxes = [p.bounding_box() for p in self.parts]
        return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)

    def contains(self, points: np.ndarray) -> np.ndarray:
        return np.any([p.contains(points) for p in self.parts], axis=0)

    def boundary_samples(self, step: float) -> np.ndarray:
        """ceil(perimeter / step) evenly spaced points on each part's boundary."""
        return np.vstack([p.boundary_samples(step) for p in self.parts])

    def max_distance(self, point: np.ndarray) -> float:
        return max(p.max_distance(point) for p in self.parts)

    def line_chords(self, direction: np.ndarray) -> list[tuple[float, float]]:
        return merge_intervals([c for p in self.parts for c in p.line_chords(direction)])

    def translated(self, offset: np.ndarray) -> Union:
        return Union(tuple(p.translated(offset) for p in self.parts))


def disk(center: np.ndarray, radius: float) -> Ellipse:
    """A disk as a circular ellipse."""
    return Ellipse(np.asarray(center, dtype=float), radius, radius, 0.0)
