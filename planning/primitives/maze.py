"""Random mazes for the Maze problem (thesis section 5.6.3): a rows x cols grid of cells whose
walls are removed along a uniform spanning tree drawn by Wilson's loop-erased random walk.

Facts from the authors' public 2D code (DMP2D `tests/wilson.py`, called as
`uniform_sample_maze((3, 3), 3, 1.25)`), not its code: cell centres at 4.25 (i, j); every wall
between two cells, and between a cell and the outside, is a candidate (24 for 3 x 3); the walk
starts its tree at cell (0, 0) and removes the walls its tree crosses (8 for 3 x 3, leaving 16);
each wall is 5.5 long and 1.25 thick, centred at 4.25 (c1 + c2) / 2, so corridors are
4.25 - 1.25 = 3.0 wide and walls meet exactly at the corners.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from planning.primitives.collision2d import Rect

CELL = 4.25  # distance between cell centres
THICKNESS = 1.25  # wall thickness
LENGTH = CELL + THICKNESS  # 5.5: a wall spans its cell side and half of each corner


@dataclass(frozen=True)
class Maze:
    """A maze: ``shape`` (rows, cols), the tree's ``passages`` (pairs of cells), its
    ``walls`` as rectangles, ``start`` and ``goal`` cells."""

    shape: tuple[int, int]
    passages: tuple[tuple[tuple[int, int], tuple[int, int]], ...]
    walls: tuple[Rect, ...]
    start: tuple[int, int]
    goal: tuple[int, int]

    def centre(self, cell) -> np.ndarray:
        return CELL * np.asarray(cell, float)


def _neighbours(cell, shape):
    i, j = cell
    for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        if 0 <= i + di < shape[0] and 0 <= j + dj < shape[1]:
            yield (i + di, j + dj)


def wilson_tree(shape: tuple[int, int], rng: np.random.Generator, root=(0, 0)) -> list:
    """Edges of a uniform spanning tree of the grid graph (Wilson's algorithm: loop-erased
    random walks from each cell not in the tree until they hit it), rooted at ``root``."""
    cells = [(i, j) for i in range(shape[0]) for j in range(shape[1])]
    in_tree = {root}
    edges = []
    for start in cells:
        if start in in_tree:
            continue
        nxt: dict = {}
        cell = start
        while cell not in in_tree:  # the walk; overwriting nxt erases its loops
            options = list(_neighbours(cell, shape))
            nxt[cell] = options[int(rng.integers(len(options)))]
            cell = nxt[cell]
        cell = start
        while cell not in in_tree:
            in_tree.add(cell)
            edges.append((cell, nxt[cell]))
            cell = nxt[cell]
    return edges


def candidate_walls(shape: tuple[int, int]) -> list[tuple[tuple, tuple]]:
    """Every cell side as a pair of cells (a cell outside the grid for the boundary)."""
    out = set()
    for i in range(shape[0]):
        for j in range(shape[1]):
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                pair = tuple(sorted([(i, j), (i + di, j + dj)]))
                out.add(pair)
    return sorted(out)


def wall_rect(c1, c2) -> Rect:
    """The wall between cells c1 and c2: 5.5 x 1.25 at 4.25 (c1 + c2) / 2, across their
    offset."""
    mid = CELL * (np.asarray(c1, float) + np.asarray(c2, float)) / 2.0
    vertical = c1[0] != c2[0]  # cells apart in x: the wall runs along y
    w, h = (THICKNESS, LENGTH) if vertical else (LENGTH, THICKNESS)
    return Rect(float(mid[0]), float(mid[1]), w, h, 0.0)


def farthest_cell(shape, passages, start) -> tuple[int, int]:
    """The cell farthest from ``start`` along the tree (first in row order on ties)."""
    adj: dict = {}
    for a, b in passages:
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    dist = {start: 0}
    queue = deque([start])
    while queue:
        c = queue.popleft()
        for n in adj.get(c, []):
            if n not in dist:
                dist[n] = dist[c] + 1
                queue.append(n)
    best = max(dist.values())
    return min(c for c, d in dist.items() if d == best)


def generate_maze(seed: int, shape: tuple[int, int] = (3, 3), start=(0, 0)) -> Maze:
    """The maze of ``seed`` (numpy's default generator): deterministic per seed."""
    rng = np.random.default_rng(seed)
    tree = wilson_tree(shape, rng, start)
    removed = {tuple(sorted(e)) for e in tree}
    walls = tuple(wall_rect(a, b) for a, b in candidate_walls(shape) if (a, b) not in removed)
    passages = tuple(tuple(sorted(e)) for e in tree)
    return Maze(shape, passages, walls, tuple(start), farthest_cell(shape, passages, start))
