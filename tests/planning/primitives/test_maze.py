"""The maze generator and the 2D rectangle geometry."""

import itertools

import numpy as np
import pytest

from planning.primitives.collision2d import (
    Rect,
    boundary_point,
    find_contacts,
    penetration,
    signed_distance,
)
from planning.primitives.maze import CELL, candidate_walls, generate_maze


@pytest.mark.parametrize("seed", range(8))
def test_maze_is_a_spanning_tree_with_16_walls(seed):
    maze = generate_maze(seed)
    assert len(candidate_walls((3, 3))) == 24
    assert len(maze.passages) == 8 and len(maze.walls) == 16
    # connected: every cell reachable from (0, 0) through passages
    adj = {}
    for a, b in maze.passages:
        assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1
        adj.setdefault(a, set()).add(b)
        adj.setdefault(b, set()).add(a)
    seen, todo = {(0, 0)}, [(0, 0)]
    while todo:
        for n in adj.get(todo.pop(), ()):
            if n not in seen:
                seen.add(n)
                todo.append(n)
    assert len(seen) == 9
    assert maze.start == (0, 0) and maze.goal != (0, 0)
    for w in maze.walls:
        assert sorted([w.w, w.h]) == [1.25, 5.5] and w.theta == 0.0


def test_maze_is_deterministic_per_seed():
    a, b, c = generate_maze(3), generate_maze(3), generate_maze(4)
    assert a == b
    assert [generate_maze(s).passages for s in range(6)].count(a.passages) == 1 or a != c


def test_corridors_are_3_wide_and_passages_open():
    maze = generate_maze(1)
    # between parallel walls on both sides of a cell: 4.25 - 1.25 = 3.0 of free space
    assert CELL - 1.25 == pytest.approx(3.0)
    block = (1.0, 1.0)
    for cell in itertools.product(range(3), range(3)):
        centre = Rect(*(CELL * np.array(cell)), 3.0 - 1e-6, 3.0 - 1e-6)
        assert all(penetration(centre, w) <= 1e-6 for w in maze.walls)  # 3 x 3 cell free
    for a, b in maze.passages:  # the block passes through every passage's midpoint
        mid = CELL * (np.array(a) + np.array(b)) / 2
        assert all(penetration(Rect(*mid, *block), w) < 0 for w in maze.walls)


def test_signed_distance_and_penetration():
    r = Rect(0, 0, 2, 1, 0)
    d, n = signed_distance([[2, 0], [0, 0.25], [1, 1.5]], r)
    np.testing.assert_allclose(d, [1.0, -0.25, 1.0])
    np.testing.assert_allclose(n, [[1, 0], [0, 1], [0, 1]])
    assert penetration(r, Rect(1.4, 0, 1, 1)) == pytest.approx(0.1)
    assert penetration(r, Rect(2.0, 0, 1, 1)) == pytest.approx(-0.5)
    # a diamond over the corner: SAT finds the separation a box test would miss
    assert penetration(Rect(1.0, 0.5, 2, 1), Rect(2.3, 1.8, 1, 1, np.pi / 4)) < 0


def test_contacts_face_face_and_corner():
    ground = Rect(0, -0.5, 10, 1)
    flat = find_contacts(Rect(0, 0.25, 1, 0.5), [ground])
    assert len(flat) == 2
    np.testing.assert_allclose(sorted(flat.points[:, 0]), [-0.5, 0.5])
    np.testing.assert_allclose(flat.normals, [[0, 1], [0, 1]])
    tilted = find_contacts(Rect(0, 0.25 + 0.3, 1, 0.5, 0.3), [ground])
    assert len(tilted) == 0
    th = 0.3
    corner = np.array([-0.5, -0.25]) @ np.array([[np.cos(th), np.sin(th)],
                                                 [-np.sin(th), np.cos(th)]])
    pivot = find_contacts(Rect(-corner[0], -corner[1], 1, 0.5, th), [ground])
    assert len(pivot) == 1 and np.allclose(pivot.points[0], [0, 0], atol=1e-9)
    # a wall corner against the object's face: the contact is on the face, normal into it
    wall = Rect(1.0, 0.0, 1, 1, np.pi / 4)
    face = find_contacts(Rect(-0.5 + 1.0 - np.sqrt(0.5) - 0.005, 0, 1, 1), [wall])
    assert len(face) == 1 and face.normals[0] == pytest.approx([-1, 0])


def test_boundary_points():
    p, n = boundary_point((1.0, 0.5), 0, 0.25)
    np.testing.assert_allclose(p, [-0.25, -0.25])
    np.testing.assert_allclose(n, [0, 1])
    p, n = boundary_point((1.0, 0.5), 2, 0.0)
    np.testing.assert_allclose(p, [0.5, 0.25])
    np.testing.assert_allclose(n, [0, -1])
