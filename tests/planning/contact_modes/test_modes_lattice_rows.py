"""ModeLattice queries and the row conventions of contact_rows_from_points."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from planning.contact_modes import ContactRows, contact_rows_from_points, enumerate_modes
from tests.planning.contact_modes.contact_mode_scenes import BOX1, box_rows, realized_tokens


@pytest.fixture(scope="module")
def box1():
    return enumerate_modes(box_rows(BOX1))


def test_tokens_index_roundtrip(box1):
    for m in range(len(box1)):
        assert box1.index(box1.tokens(m)) == m
    assert box1.tokens(box1.index(["+"] * 4)) == ["+"] * 4
    modes = {tuple(m) for m in box1.mode_list()}
    tokens = ["0" + a + b for a in "+0-" for b in "+0-"]
    missing = next(list(c) for c in itertools.product(tokens, repeat=4) if c not in modes)
    with pytest.raises(ValueError, match="not a feasible"):
        box1.index(missing)
    with pytest.raises(ValueError, match="bad mode token"):
        box1.index(["0+", "+", "+", "+"])


def test_order_extremes_and_grading(box1):
    top = box1.index(["+"] * 4)
    bottom = box1.index(["000"] * 4)
    assert len(box1.subfaces(top)) == len(box1) - 1
    assert len(box1.superfaces(bottom)) == len(box1) - 1
    assert box1.dims[top] == 6 and box1.dims[bottom] == 0
    for v in range(len(box1)):
        for u in box1.subfaces(v):
            assert box1.is_subface(u, v) and not box1.is_subface(v, u)
            assert box1.dims[u] < box1.dims[v]


def test_subface_samples_are_limits(box1):
    """u <= v iff the segment from the sample of v towards the sample of u stays in v."""
    rows = box_rows(BOX1)
    for v in range(0, len(box1), 7):
        for u in box1.subfaces(v, immediate=True):
            x = 0.999 * box1.samples[u] + 0.001 * box1.samples[v]
            assert realized_tokens(rows, x) == box1.tokens(v)


def test_adjacency_and_covers(box1):
    edges = box1.cover_edges()
    assert np.all(box1.dims[edges[:, 1]] == box1.dims[edges[:, 0]] + 1)
    for m in (0, 5, 100):
        adj = box1.adjacent(m)
        assert all(abs(int(box1.dims[a]) - int(box1.dims[m])) == 1 for a in adj)


def test_rows_conventions_3d():
    rows = contact_rows_from_points(np.array([[1.0, 2.0, 3.0]]), np.array([[0.0, 0.0, 2.0]]))
    assert np.allclose(rows.normal, [[0, 0, 1, 2, -1, 0]])
    # k = 2: t_1 = t_y = n x t_x = y, t_2 = -t_x = -x
    assert np.allclose(rows.tangent[0, 0, :3], [0, 1, 0])
    assert np.allclose(rows.tangent[0, 1, :3], [-1, 0, 0])
    assert np.allclose(rows.tangent[0, 1, 3:], np.cross([1.0, 2.0, 3.0], [-1.0, 0, 0]))
    wall = contact_rows_from_points(np.zeros((1, 3)), np.array([[1.0, 0, 0]]), tangent_planes=1)
    assert np.allclose(wall.tangent[0, 0, :3], [0, -1, 0])  # t_x = y for an x normal


def test_rows_conventions_2d_and_given_tangent():
    rows = contact_rows_from_points(np.array([[1.0, 2.0]]), np.array([[0.0, 1.0]]), dimension=2)
    assert np.allclose(rows.normal, [[0, 1, 1]]) and np.allclose(rows.tangent, [[[-1, 0, 2]]])
    t = contact_rows_from_points(np.zeros((1, 3)), np.array([[0, 0, 1.0]]),
                                 tangents=np.array([[1.0, 1.0, 5.0]]), tangent_planes=1)
    assert np.allclose(t.tangent[0, 0, :3], -np.array([1, 1, 0]) / np.sqrt(2))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"points": np.zeros((2, 3)), "normals": np.zeros((1, 3))}, "normals"),
        ({"points": np.zeros((1, 3)), "normals": np.array([[0, 0, np.nan]])}, "NaN"),
        ({"points": np.zeros((1, 3)), "normals": np.zeros((1, 3))}, "nonzero"),
        ({"points": np.zeros((1, 2)), "normals": np.ones((1, 2)), "dimension": 2,
          "tangent_planes": 2}, "one tangent"),
        ({"points": np.zeros((1, 3)), "normals": np.ones((1, 3)), "gaps": np.array([-1.0])},
         "gap"),
    ],
)
def test_rows_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        contact_rows_from_points(**kwargs)


def test_contact_rows_validation():
    with pytest.raises(ValueError, match="tangent"):
        ContactRows(np.zeros((2, 3)), np.zeros((2, 1, 4)))
    with pytest.raises(ValueError, match="method"):
        enumerate_modes(ContactRows(np.ones((1, 3)), np.zeros((1, 1, 3))), method="bogus")
