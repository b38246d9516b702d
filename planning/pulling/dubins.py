"""Dubins CSC paths (curve, straight, curve) that initialise the pulling planner.

A pulled contact point with the body trailing it behaves like Dubins' simple car (thesis
section 2.5.3): the planner starts from the shortest of the four CSC words, LSL, RSR, LSR
and RSL, between the start and goal poses of the contact point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class DubinsPath:
    """A CSC path: turn, straight, turn. Turns are +1 (left) or -1 (right)."""

    start: np.ndarray  # (x, y, heading)
    radius: float
    turns: tuple[int, int]
    arcs: tuple[float, float]  # turning angles of the two curves, radians, >= 0
    straight: float  # length of the straight segment

    @property
    def word(self) -> str:
        names = {1: "L", -1: "R"}
        return f"{names[self.turns[0]]}S{names[self.turns[1]]}"

    @property
    def length(self) -> float:
        return self.radius * sum(self.arcs) + self.straight

    def sample(self, s: float) -> np.ndarray:
        """(x, y, heading) after travelling a distance s along the path."""
        pose = np.array(self.start, dtype=float)
        remaining = min(max(s, 0.0), self.length)
        pieces = [
            (self.turns[0], self.radius * self.arcs[0]),
            (0, self.straight),
            (self.turns[1], self.radius * self.arcs[1]),
        ]
        for turn, length in pieces:
            step = min(remaining, length)
            pose = _advance(pose, turn, step, self.radius)
            remaining -= step
        return pose


def _advance(pose: np.ndarray, turn: int, distance: float, radius: float) -> np.ndarray:
    x, y, h = pose
    if turn == 0:
        return np.array([x + distance * math.cos(h), y + distance * math.sin(h), h])
    dh = turn * distance / radius
    cx, cy = x - turn * radius * math.sin(h), y + turn * radius * math.cos(h)
    h1 = h + dh
    return np.array([cx + turn * radius * math.sin(h1), cy - turn * radius * math.cos(h1), h1])


def _center(pose: np.ndarray, turn: int, radius: float) -> np.ndarray:
    x, y, h = pose
    return np.array([x - turn * radius * math.sin(h), y + turn * radius * math.cos(h)])


def _csc(start: np.ndarray, goal: np.ndarray, turns: tuple[int, int], r: float):
    c0, c1 = _center(start, turns[0], r), _center(goal, turns[1], r)
    v = c1 - c0
    dist, psi = float(np.hypot(*v)), math.atan2(v[1], v[0])
    if turns[0] == turns[1]:  # outer tangent
        heading, straight = psi, dist
    else:  # inner tangent: needs the circles apart
        if dist < 2.0 * r:
            return None
        heading = psi + turns[0] * math.asin(2.0 * r / dist)
        straight = math.sqrt(max(dist * dist - 4.0 * r * r, 0.0))
    arc0 = (turns[0] * (heading - start[2])) % TWO_PI
    arc1 = (turns[1] * (goal[2] - heading)) % TWO_PI
    return DubinsPath(np.asarray(start, float), r, turns, (arc0, arc1), straight)


def csc_paths(start: np.ndarray, goal: np.ndarray, radius: float) -> list[DubinsPath]:
    """The feasible CSC paths (up to four words) from `start` to `goal`, both
    (x, y, heading), shortest first."""
    if radius <= 0:
        raise ValueError(f"the turning radius must be positive, got {radius}")
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    paths = [_csc(start, goal, t, radius) for t in ((1, 1), (-1, -1), (1, -1), (-1, 1))]
    return sorted((p for p in paths if p is not None), key=lambda p: p.length)


def shortest_csc(start: np.ndarray, goal: np.ndarray, radius: float) -> DubinsPath:
    """The shortest CSC path from `start` to `goal`, both (x, y, heading)."""
    return csc_paths(start, goal, radius)[0]


def discretize(path: DubinsPath, segments: int) -> tuple[np.ndarray, np.ndarray]:
    """N equal-length straight pulls approximating `path`: (points (N+1, 2), controls (N, 2)
    as [distance d_i, heading phi_i]) of the planner's dynamics (2.27-2.28)."""
    s = np.linspace(0.0, path.length, segments + 1)
    points = np.array([path.sample(si)[:2] for si in s])
    chords = np.diff(points, axis=0)
    d = np.hypot(chords[:, 0], chords[:, 1])
    phi = np.arctan2(chords[:, 1], chords[:, 0])
    return points, np.column_stack([d, np.unwrap(phi)])
